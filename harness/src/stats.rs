//! The `--stats` report: what a render did and how long each phase took, as JSON.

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
    /// Triangles in the scene.
    pub triangles: usize,
    /// Lights in the scene.
    pub lights: usize,
    /// The grid, when one was built.
    pub grid: Option<crate::accel::GridStats>,
    /// Rays cast.
    pub rays: Rays,
    /// Samples whose radiance was not finite and was replaced by black.
    pub non_finite_samples: u64,
    /// Rays per second of render time, millions.
    pub mrays_per_second: f64,
    /// Time per phase.
    pub time: Times,
}
