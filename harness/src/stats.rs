//! The `--stats` report: what a render did and how long each phase took, as JSON.

use crate::accel::{BuiltGrid, GridStats};
use fuji_kernel::motion::{Motion, MotionStats};
use fuji_kernel::stats::RayStats;
use serde::Serialize;

/// Rays by kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Rays {
    /// Camera rays.
    pub camera: u64,
    /// Shadow rays.
    pub shadow: u64,
    /// Mirror and Fresnel reflection rays.
    pub reflection: u64,
    /// Refraction rays.
    pub refraction: u64,
    /// All rays.
    pub total: u64,
}

impl From<RayStats> for Rays {
    fn from(s: RayStats) -> Self {
        Self {
            camera: s.camera,
            shadow: s.shadow,
            reflection: s.reflection,
            refraction: s.refraction,
            total: s.total_rays(),
        }
    }
}

/// Wall-clock time per phase, milliseconds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Times {
    /// Reading and parsing the scene, loading meshes, building the kernel's arrays.
    pub load_ms: f64,
    /// Building the accelerator.
    pub accel_ms: f64,
    /// Rendering.
    pub render_ms: f64,
    /// Writing the image.
    pub write_ms: f64,
}

/// The whole report.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// The scene file, or `<built-in>`.
    pub scene: String,
    /// The output image.
    pub output: String,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Samples per pixel.
    pub spp: u32,
    /// Seed.
    pub seed: u64,
    /// Worker threads.
    pub threads: usize,
    /// Accelerator.
    pub accel: String,
    /// Triangles in the scene, static and moving.
    pub triangles: usize,
    /// Of which static.
    pub static_triangles: usize,
    /// Lights in the scene.
    pub lights: usize,
    /// The grid over the static triangles, when one was built.
    pub grid: Option<GridStats>,
    /// The moving triangles, when there are any.
    pub motion: Option<MotionReport>,
    /// Rays cast.
    pub rays: Rays,
    /// Samples whose radiance was not finite and was replaced by black.
    pub non_finite_samples: u64,
    /// Rays per second of render time, millions.
    pub mrays_per_second: f64,
    /// Time per phase.
    pub time: Times,
}

/// What the moving (MB) triangles cost and what their tests did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MotionReport {
    /// MB triangles.
    pub triangles: usize,
    /// Bytes of their keys, key normals, segment bounds and spheres.
    pub bytes: usize,
    /// The grid over them, when one was built.
    pub grid: Option<GridStats>,
    /// Ray–MB-triangle tests.
    pub tests: u64,
    /// Tests rejected by the whole-motion sphere.
    pub rejected_by_whole_sphere: u64,
    /// Tests rejected by the sphere interpolated at the ray's time.
    pub rejected_by_sphere_at_time: u64,
    /// Tests that built the triangle at the ray's time and missed it.
    pub missed_triangle: u64,
    /// Tests that hit.
    pub hits: u64,
}

impl MotionReport {
    /// The report of `motion`, or `None` when nothing moves.
    pub fn new(motion: &Motion, grid: Option<&BuiltGrid>, stats: MotionStats) -> Option<Self> {
        (!motion.is_empty()).then(|| Self {
            triangles: motion.len(),
            bytes: motion.bytes(),
            grid: grid.map(|g| g.stats(motion.len())),
            tests: stats.tests,
            rejected_by_whole_sphere: stats.rejected_whole,
            rejected_by_sphere_at_time: stats.rejected_at_time,
            missed_triangle: stats.missed,
            hits: stats.hits(),
        })
    }
}
