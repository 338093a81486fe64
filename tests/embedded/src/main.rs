//! fuji's kernel on a Cortex-M4F, without an allocator: each golden scene the build generated
//! (`build.rs`) is rendered at 32x32 from static buffers (the camera and both grids built on the
//! device), and its SHA-256 over the little-endian `f32` RGB buffer — the golden tests' digest —
//! is printed through semihosting with the emulated time it took.
//!
//! Run under QEMU (`cargo run --release`, see `.cargo/config.toml`); `tests/tests/embedded.rs`
//! compares the hashes with the host's.

#![no_std]
#![no_main]

use core::sync::atomic::{AtomicU32, Ordering};
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::{entry, exception};
use cortex_m_semihosting::{debug, hprintln};
use fuji_kernel::Vec3;
use fuji_kernel::accel::Accel;
use fuji_kernel::camera::{Camera, CameraError};

use fuji_kernel::grid::{Cell, GridError, GridLevel, GridParams, GridStorage};
// The generated scenes name these only when a scene needs them.
#[allow(unused_imports)]
use fuji_kernel::integrator::{Integrator, PathSettings};
#[allow(unused_imports)]
use fuji_kernel::light::{DiscSampling, Light};
#[allow(unused_imports)]
use fuji_kernel::material::{Caustics, Material};
use fuji_kernel::motion::Stages;
#[cfg(feature = "motion")]
use fuji_kernel::motion::{Motion, MotionError, MotionTriangle, STORED, Span, Sphere};
use fuji_kernel::render::{RenderError, Tile, render_tile};
use fuji_kernel::scene::{Scene, SceneError, Settings, Shading};
use fuji_kernel::triangle::Triangle;
use panic_semihosting as _;
use sha2::{Digest, Sha256};

/// The camera as the scene file gives it; the device builds it.
pub struct CameraArgs {
    position: Vec3,
    look_at: Vec3,
    up: Vec3,
    fov: f32,
    shutter: [f32; 2],
    lens_radius: f32,
    focal_distance: f32,
}

/// A scene's moving triangles.
#[cfg(feature = "motion")]
pub struct MotionData {
    triangles: &'static [MotionTriangle],
    keys: &'static [Triangle],
    normals: &'static [[Vec3; 3]],
    spans: &'static [Span],
}

/// One golden scene, as generated.
pub struct SceneData {
    name: &'static str,
    triangles: &'static [Triangle],
    shading: &'static [Shading],
    materials: &'static [Material],
    lights: &'static [Light],
    camera: CameraArgs,
    settings: Settings,
    grid: GridParams,
    #[cfg(feature = "motion")]
    motion: MotionData,
}

include!(concat!(env!("OUT_DIR"), "/scenes.rs"));

const SIDE: u32 = 32;
const RGB_LEN: usize = (SIDE * SIDE * 3) as usize;

/// Why a scene could not be rendered.
enum Failure {
    Camera(CameraError),
    Grid(GridError),
    Scene(SceneError),
    #[cfg(feature = "motion")]
    Motion(MotionError),
    Render(RenderError),
}

impl core::fmt::Display for Failure {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Camera(e) => write!(f, "camera: {e}"),
            Self::Grid(e) => write!(f, "grid: {e}"),
            Self::Scene(e) => write!(f, "scene: {e}"),
            #[cfg(feature = "motion")]
            Self::Motion(e) => write!(f, "motion: {e}"),
            Self::Render(e) => write!(f, "render: {e}"),
        }
    }
}

impl From<CameraError> for Failure {
    fn from(e: CameraError) -> Self {
        Self::Camera(e)
    }
}
impl From<GridError> for Failure {
    fn from(e: GridError) -> Self {
        Self::Grid(e)
    }
}
impl From<SceneError> for Failure {
    fn from(e: SceneError) -> Self {
        Self::Scene(e)
    }
}
#[cfg(feature = "motion")]
impl From<MotionError> for Failure {
    fn from(e: MotionError) -> Self {
        Self::Motion(e)
    }
}
impl From<RenderError> for Failure {
    fn from(e: RenderError) -> Self {
        Self::Render(e)
    }
}

/// Storage for one grid.
struct GridStore<'a> {
    scratch: &'a mut [u32],
    levels: &'a mut [GridLevel],
    cells: &'a mut [Cell],
    refs: &'a mut [u32],
}

impl GridStore<'_> {
    /// Builds the grid over `p` in this storage.
    fn build<'s, P: fuji_kernel::primitives::Listing + ?Sized>(
        &'s mut self,
        p: &P,
        params: &GridParams,
    ) -> Result<fuji_kernel::grid::Grid<'s>, Failure> {
        let storage = GridStorage {
            scratch: &mut *self.scratch,
            levels: &mut *self.levels,
            cells: &mut *self.cells,
            refs: &mut *self.refs,
        };
        Ok(storage.build(p, params)?)
    }
}

/// Renders `data` into `rgb` with the grids built in the stores.
fn render(
    data: &SceneData,
    statics: &mut GridStore,
    #[cfg_attr(not(feature = "motion"), allow(unused_variables))] moving: &mut GridStore,
    rgb: &mut [f32],
) -> Result<(), Failure> {
    let c = &data.camera;
    let camera = Camera::look_at(c.position, c.look_at, c.up, c.fov, SIDE, SIDE, c.shutter)?
        .with_lens(c.lens_radius, c.focal_distance)?;
    let grid = statics.build(data.triangles, &data.grid)?;
    let scene = Scene::new(
        data.triangles,
        data.shading,
        data.materials,
        data.lights,
        camera,
        data.settings,
        Accel::Grid(grid),
    )?;
    #[cfg(feature = "motion")]
    let scene = {
        let m = &data.motion;
        let motion = Motion::new(m.triangles, m.keys, m.normals, m.spans)?;
        if motion.is_empty() {
            scene
        } else {
            let grid = moving.build(&motion, &data.grid)?;
            scene.with_motion(motion, Accel::Grid(grid))?
        }
    };
    let tile = Tile {
        x: 0,
        y: 0,
        width: SIDE,
        height: SIDE,
    };
    render_tile(&scene, tile, rgb)?;
    Ok(())
}

/// SysTick wraps, each of 2^24 ticks.
static WRAPS: AtomicU32 = AtomicU32::new(0);
const RELOAD: u32 = (1 << 24) - 1;

#[exception]
fn SysTick() {
    WRAPS.fetch_add(1, Ordering::Relaxed);
}

fn ticks(syst: &cortex_m::peripheral::SYST) -> u64 {
    loop {
        let before = WRAPS.load(Ordering::Relaxed);
        let current = cortex_m::peripheral::SYST::get_current();
        if WRAPS.load(Ordering::Relaxed) == before {
            let _ = syst;
            return u64::from(before) * u64::from(RELOAD + 1) + u64::from(RELOAD - current);
        }
    }
}

#[allow(clippy::too_many_arguments)] // cortex-m-rt turns each `static mut` into an argument
#[entry]
fn main() -> ! {
    static mut S_SCRATCH: [u32; STATIC_GRID[0]] = [0; STATIC_GRID[0]];
    static mut S_LEVELS: [GridLevel; STATIC_GRID[1]] = [GridLevel::EMPTY; STATIC_GRID[1]];
    static mut S_CELLS: [Cell; STATIC_GRID[2]] = [Cell { first: 0, count: 0 }; STATIC_GRID[2]];
    static mut S_REFS: [u32; STATIC_GRID[3]] = [0; STATIC_GRID[3]];
    static mut M_SCRATCH: [u32; MOTION_GRID[0]] = [0; MOTION_GRID[0]];
    static mut M_LEVELS: [GridLevel; MOTION_GRID[1]] = [GridLevel::EMPTY; MOTION_GRID[1]];
    static mut M_CELLS: [Cell; MOTION_GRID[2]] = [Cell { first: 0, count: 0 }; MOTION_GRID[2]];
    static mut M_REFS: [u32; MOTION_GRID[3]] = [0; MOTION_GRID[3]];
    static mut RGB: [f32; RGB_LEN] = [0.0; RGB_LEN];

    let mut statics = GridStore {
        scratch: S_SCRATCH,
        levels: S_LEVELS,
        cells: S_CELLS,
        refs: S_REFS,
    };
    let mut moving = GridStore {
        scratch: M_SCRATCH,
        levels: M_LEVELS,
        cells: M_CELLS,
        refs: M_REFS,
    };
    let mut failed = false;
    if let Some(mut p) = cortex_m::Peripherals::take() {
        p.SYST.set_clock_source(SystClkSource::Core);
        p.SYST.set_reload(RELOAD);
        p.SYST.clear_current();
        p.SYST.enable_interrupt();
        p.SYST.enable_counter();
        for data in SCENES {
            let start = ticks(&p.SYST);
            match render(data, &mut statics, &mut moving, RGB) {
                Ok(()) => {
                    let took = ticks(&p.SYST) - start;
                    let mut h = Sha256::new();
                    for v in RGB.iter() {
                        h.update(v.to_le_bytes());
                    }
                    let digest = h.finalize();
                    let mut hex = [0u8; 64];
                    for (i, b) in digest.iter().enumerate() {
                        const DIGITS: &[u8; 16] = b"0123456789abcdef";
                        hex[2 * i] = DIGITS[usize::from(b >> 4)];
                        hex[2 * i + 1] = DIGITS[usize::from(b & 15)];
                    }
                    let hex = core::str::from_utf8(&hex).unwrap_or("?");
                    hprintln!(
                        "scene {} {}x{} sha256 {} ticks {}",
                        data.name,
                        SIDE,
                        SIDE,
                        hex,
                        took
                    );
                }
                Err(e) => {
                    failed = true;
                    hprintln!("scene {} failed: {}", data.name, e);
                }
            }
        }
    } else {
        failed = true;
    }
    debug::exit(if failed {
        debug::EXIT_FAILURE
    } else {
        debug::EXIT_SUCCESS
    });
    #[allow(clippy::empty_loop)]
    loop {}
}
