//! A built scene: the arrays the kernel's scene borrows, and its views of them.

use super::MotionParts;
use crate::error::{Error, Result};
use crate::photons::PhotonSettings;
use fuji_kernel::Vec3;
use fuji_kernel::accel::Accel;
use fuji_kernel::camera::Camera;
use fuji_kernel::grid::GridParams;
use fuji_kernel::light::Light;
use fuji_kernel::material::Material;
use fuji_kernel::motion::Motion;
use fuji_kernel::scene::{Scene, Settings, Shading};
use fuji_kernel::triangle::Triangle;

/// A scene ready for the kernel: it owns the arrays the kernel's [`Scene`] borrows.
#[derive(Clone, Debug)]
pub struct Built {
    /// Triangles, world space.
    pub triangles: Vec<Triangle>,
    /// One entry per triangle.
    pub shading: Vec<Shading>,
    /// Materials: the scene's, sorted by name, then the default grey, then those of meshes' MTL
    /// libraries.
    pub materials: Vec<Material>,
    /// Lights.
    pub lights: Vec<Light>,
    /// The camera.
    pub camera: Camera,
    /// Render settings.
    pub settings: Settings,
    /// How finely the grid divides space.
    pub grid: GridParams,
    /// Slabs of the shutter the moving triangles get a grid each for; `None`: from the motion's
    /// size.
    pub time_slabs: Option<u32>,
    /// Whether moving objects keyed by whole transforms are walked in their rest pose
    /// ([`fuji_kernel::motion::frame`]; settled when the scene is built, see
    /// [`Built::without_rest_poses`]); the image is the same either way.
    pub rest_poses: bool,
    /// Whether the first lights get grids of the static triangles that can block their shadow
    /// rays ([`fuji_kernel::casters`]); the image is the same either way.
    pub casters: bool,
    /// Photon maps to build.
    pub photons: PhotonSettings,
    /// Moving triangles; scene triangle `triangles.len() + i` is MB triangle `i`.
    pub motion: MotionParts,
    /// What the scene's files held that fuji does not use, one line each (for the user; no
    /// part of the image).
    pub warnings: Vec<String>,
    /// The most bytes the scene and its grids may hold ([`crate::memory::Budget`]).
    pub max_build_bytes: u64,
}

impl Built {
    /// The bytes its triangles, shading and moving triangles hold.
    pub fn bytes_held(&self) -> u64 {
        super::geometry::bytes_held(&self.triangles, &self.shading, &self.motion)
    }

    /// Twice the largest coordinate any ray of this scene can start from: its triangles at every
    /// key (and the control points that hold their paths), the camera's lens and the lights.
    pub fn reach(&self) -> Result<f32> {
        let motion = self.motion.motion()?;
        let mut far = self
            .triangles
            .iter()
            .flat_map(|t| t.v)
            .map(|v| v.abs().max_element())
            .fold(0.0f32, f32::max);
        for i in 0..motion.len() as u32 {
            motion.for_each_control(i, |v| far = far.max(v.abs().max_element()));
        }
        let camera = self.camera.position().abs().max_element() + self.camera.lens_radius();
        let lights = self
            .lights
            .iter()
            .map(|l| l.position.abs().max_element() + l.radius);
        Ok(2.0 * lights.fold(camera.max(far), f32::max))
    }

    /// The same scene with every moving object in the world-space grids (none walked in its rest
    /// pose): the same image.
    pub fn without_rest_poses(&self) -> Result<Built> {
        let mut out = self.clone();
        out.rest_poses = false;
        out.motion
            .settle(false, 0.0, crate::memory::Budget::new(self.max_build_bytes))?;
        Ok(out)
    }

    /// The kernel's view of this scene, static triangles traced with `accel`, moving ones by
    /// brute force.
    pub fn scene<'a>(&'a self, accel: Accel<'a>) -> Result<Scene<'a>> {
        self.scene_with(accel, Accel::Brute)
    }

    /// The kernel's view of this scene, static triangles traced with `accel`, moving ones with
    /// `motion_accel` (built over [`Built::motion`]).
    pub fn scene_with<'a>(
        &'a self,
        accel: Accel<'a>,
        motion_accel: Accel<'a>,
    ) -> Result<Scene<'a>> {
        let fail = |e| Error::Render(format!("{e}"));
        Scene::new(
            &self.triangles,
            &self.shading,
            &self.materials,
            &self.lights,
            self.camera,
            self.settings,
            accel,
        )
        .and_then(|s| {
            let m = &self.motion;
            let motion = Motion::from_slices(m.slices())
                .map_err(|_| fuji_kernel::scene::SceneError::TooManyMoving)?;
            s.with_motion(motion, motion_accel)
        })
        .map_err(fail)
    }

    /// The same scene frozen at frame time `time`: every MB triangle built at that time and
    /// appended, static, after the static triangles (so it keeps its scene index).
    pub fn posed(&self, time: f32) -> Result<Built> {
        let motion = self.motion.motion()?;
        let mut out = self.clone();
        out.motion = MotionParts::default();
        for (m, i) in motion.triangles().iter().zip(0u32..) {
            let tri = motion
                .triangle_at(i, time)
                .ok_or_else(|| Error::Render(format!("MB triangle {i} has no keys")))?;
            let normals = m.smooth.then(|| motion.normals_at(i, time)).flatten();
            out.triangles.push(tri);
            out.shading.push(Shading {
                normals: normals.unwrap_or([Vec3::ZERO; 3]),
                smooth: normals.is_some(),
                material: m.material,
            });
        }
        Ok(out)
    }
}
