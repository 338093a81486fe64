//! The `--stats` report: what a render did and how long each phase took, as JSON.

use crate::accel::{Accels, BuiltGrid, GridStats};
use crate::casters::CastersStats;
use crate::ordered::BuiltOrdered;
use fuji_kernel::motion::{Motion, MotionStats};
use fuji_kernel::photon_tracing::PhotonStats;
use fuji_kernel::stats::RayStats;
use serde::{Deserialize, Serialize};

/// Rays by kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Rays {
    /// Camera rays.
    pub camera: u64,
    /// Shadow rays.
    pub shadow: u64,
    /// Mirror and Fresnel reflection rays.
    pub reflection: u64,
    /// Refraction rays.
    pub refraction: u64,
    /// Diffuse bounce rays (path tracer).
    pub diffuse: u64,
    /// Final-gather rays (one per segment).
    pub gather: u64,
    /// Gather rays' landing points answered by a precomputed irradiance point.
    pub irradiance_lookups: u64,
    /// Gather rays' landing points answered by a `k`-nearest estimate.
    pub gather_estimates: u64,
    /// Photon rays, traced before the render (0 without photon maps).
    pub photon: u64,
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
            diffuse: s.diffuse,
            gather: s.gather,
            irradiance_lookups: s.irradiance_lookups,
            gather_estimates: s.gather_estimates,
            photon: 0,
            total: s.total_rays(),
        }
    }
}

impl std::ops::Add for Rays {
    type Output = Rays;

    fn add(self, o: Rays) -> Rays {
        Rays {
            camera: self.camera + o.camera,
            shadow: self.shadow + o.shadow,
            reflection: self.reflection + o.reflection,
            refraction: self.refraction + o.refraction,
            diffuse: self.diffuse + o.diffuse,
            gather: self.gather + o.gather,
            irradiance_lookups: self.irradiance_lookups + o.irradiance_lookups,
            gather_estimates: self.gather_estimates + o.gather_estimates,
            photon: self.photon + o.photon,
            total: self.total + o.total,
        }
    }
}

impl Rays {
    /// These rays and the photon rays of `photons`.
    pub fn with_photons(self, photons: &PhotonStats) -> Self {
        Self {
            photon: photons.rays,
            total: self.total + photons.rays,
            ..self
        }
    }
}

/// What building the photon maps did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PhotonReport {
    /// Photons emitted.
    pub emitted: u64,
    /// Photons in the caustic map.
    pub caustic: u64,
    /// Photons in the global map.
    pub global: u64,
    /// Precomputed irradiance points (final gathering).
    pub irradiance_points: u64,
    /// Precomputing irradiance, milliseconds.
    pub irradiance_ms: f64,
    /// Bytes per stored photon.
    pub bytes_per_photon: usize,
    /// Emitted photons per second of tracing, millions.
    pub mphotons_per_second: f64,
    /// Tracing time, milliseconds.
    pub trace_ms: f64,
    /// Both kd-trees' build time, milliseconds.
    pub build_ms: f64,
    /// Power emitted, absorbed, escaped and cut at the bounce limit (W, summed over channels).
    pub power: [f64; 4],
}

impl PhotonReport {
    /// The report of `built`'s photon maps, if it has any.
    pub fn new(built: &crate::photons::BuiltPhotons) -> Option<Self> {
        let s = &built.stats;
        (s.emitted > 0).then(|| Self {
            emitted: s.emitted,
            caustic: built.caustic.len() as u64,
            global: built.global.len() as u64,
            irradiance_points: built.irradiance.len() as u64,
            irradiance_ms: built.irradiance_ms,
            bytes_per_photon: std::mem::size_of::<fuji_kernel::photon::Photon>(),
            mphotons_per_second: s.emitted as f64 / (built.trace_ms * 1e3).max(1e-9),
            trace_ms: built.trace_ms,
            build_ms: built.build_ms,
            power: [
                s.emitted_power.element_sum(),
                s.absorbed_power.element_sum(),
                s.escaped_power.element_sum(),
                s.truncated_power.element_sum(),
            ],
        })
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
    /// The region rendered, when not the whole image.
    pub region: Option<crate::region::Region>,
    /// The piece `K/N` rendered, when one was.
    pub piece: Option<crate::region::Piece>,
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
    /// The lights' shadow casters, for each light that has them.
    pub casters: Vec<CastersStats>,
    /// The moving triangles, when there are any.
    pub motion: Option<MotionReport>,
    /// The photon maps, when the scene has any.
    pub photons: Option<PhotonReport>,
    /// Bytes of each structure the render held.
    pub memory: Memory,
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
    /// The grid over them (those not walked in a rest pose), when one was built.
    pub grid: Option<GridStats>,
    /// Moving objects walked in their rest pose.
    pub rest_poses: usize,
    /// Their grids (one after another), when there are any.
    pub rest_pose_grids: Option<GridStats>,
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
    pub fn new(motion: &Motion, accels: &Accels, stats: MotionStats) -> Option<Self> {
        let framed: usize = accels.frames.iter().map(|f| f.count as usize).sum();
        (!motion.is_empty()).then(|| Self {
            triangles: motion.len(),
            bytes: motion.bytes(),
            grid: accels
                .motion_grid
                .as_ref()
                .map(|g| g.stats(motion.len() - framed.min(motion.len()))),
            rest_poses: accels.frames.len(),
            rest_pose_grids: accels.rest_pose_grids.as_ref().map(|g| g.stats(framed)),
            tests: stats.tests,
            rejected_by_whole_sphere: stats.rejected_whole,
            rejected_by_sphere_at_time: stats.rejected_at_time,
            missed_triangle: stats.missed,
            hits: stats.hits(),
        })
    }
}

/// Bytes per structure: what a scene costs, and what it does not use costs nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Memory {
    /// Static triangles.
    pub triangles: usize,
    /// Their shading data (normals, materials).
    pub shading: usize,
    /// Materials and lights.
    pub materials_and_lights: usize,
    /// MB triangles, keys, key normals, spans, the poses and rest triangles of posed ones, and
    /// the corners and vertex keys of indexed ones (0 without motion).
    pub motion: usize,
    /// The grid over the static triangles.
    pub grid: usize,
    /// The copy of the static triangles in the grid's order, and their indices in the scene.
    pub ordered_triangles: usize,
    /// The grid over the MB triangles (0 without motion).
    pub motion_grid: usize,
    /// The grids of moving objects' rest poses and what carries rays into them (0 without).
    pub rest_pose_grids: usize,
    /// The lights' shadow casters: their copies and grids (0 without).
    pub casters: usize,
    /// Both photon maps (0 without photons).
    pub photons: usize,
    /// The linear RGB frame.
    pub frame: usize,
}

impl Memory {
    /// The memory of `built` rendered with `accels`.
    pub fn of(built: &crate::build::Built, accels: &crate::accel::Accels) -> Self {
        let grid = |g: &Option<BuiltGrid>| g.as_ref().map_or(0, BuiltGrid::bytes);
        let m = &built.motion;
        Self {
            triangles: std::mem::size_of_val(built.triangles.as_slice()),
            shading: std::mem::size_of_val(built.shading.as_slice()),
            materials_and_lights: std::mem::size_of_val(built.materials.as_slice())
                + std::mem::size_of_val(built.lights.as_slice()),
            motion: std::mem::size_of_val(m.triangles.as_slice())
                + std::mem::size_of_val(m.keys.as_slice())
                + std::mem::size_of_val(m.normals.as_slice())
                + std::mem::size_of_val(m.spans.as_slice())
                + std::mem::size_of_val(m.poses.as_slice())
                + std::mem::size_of_val(m.rest.as_slice())
                + std::mem::size_of_val(m.corners.as_slice())
                + std::mem::size_of_val(m.vertices.as_slice())
                + std::mem::size_of_val(m.vertex_normals.as_slice()),
            grid: accels.static_grid.as_ref().map_or(0, |g| g.grid.bytes()),
            ordered_triangles: accels
                .static_grid
                .as_ref()
                .map_or(0, BuiltOrdered::copy_bytes),
            motion_grid: grid(&accels.motion_grid),
            rest_pose_grids: grid(&accels.rest_pose_grids)
                + grid(&accels.frame_grid)
                + std::mem::size_of_val(accels.frames.as_slice())
                + std::mem::size_of_val(accels.frame_controls.as_slice())
                + std::mem::size_of_val(m.affine.as_slice())
                + std::mem::size_of_val(m.members.as_slice()),
            casters: accels
                .casters
                .iter()
                .map(|c| c.grid.bytes_held() as usize)
                .sum(),
            photons: accels.photons.bytes(),
            frame: built.settings.width as usize * built.settings.height as usize * 12,
        }
    }
}
