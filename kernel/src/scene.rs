//! A validated scene: geometry, shading data, materials, lights, camera and render settings, all
//! borrowed from caller-owned storage.
//!
//! [`Scene::new`] checks everything once (lengths, indices, finiteness, limits), so the hot paths
//! never meet an index out of range or a NaN that came from the input.

use crate::accel::Accel;
use crate::camera::Camera;
use crate::casters::{self, LightCasters};
use crate::integrator::Integrator;
use crate::light::{DiscSampling, Light};
use crate::material::Material;
use crate::motion::{Motion, MotionStats, Stages};
use crate::photon::PhotonMaps;
use crate::primitives::MotionQuery;
use crate::ray::Ray;
use crate::triangle::{Hit, Triangle};
use glam::Vec3;

/// The deepest mirror recursion a scene may ask for.
pub const MAX_DEPTH: u32 = 64;
/// The most samples per pixel a scene may ask for.
pub const MAX_SPP: u32 = crate::sampler::MAX_CAMERA_SAMPLES;
/// The most shadow rays a ball light may ask for per shading point.
pub const MAX_SHADOW_RAYS: u32 = 4096;
/// The most lens or time samples per pixel sample.
pub const MAX_SUBSAMPLES: u32 = 256;

/// Per-triangle shading data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shading {
    /// Vertex normals, interpolated when `smooth` is set.
    pub normals: [Vec3; 3],
    /// Whether to interpolate `normals`; otherwise the geometric normal shades.
    pub smooth: bool,
    /// Index into the scene's material slice.
    pub material: u32,
}

impl Shading {
    /// Flat shading with material `material`.
    pub const fn flat(material: u32) -> Self {
        Self {
            normals: [Vec3::ZERO; 3],
            smooth: false,
            material,
        }
    }

    /// The shading normal at barycentrics `b` of a triangle whose unit geometric normal, turned to
    /// the side that matters, is `ng`: the interpolated vertex normal flipped into `ng`'s
    /// hemisphere when smooth (`ng` where it cannot be normalized), `ng` itself when flat.
    pub fn normal_at(&self, b: [f32; 3], ng: Vec3) -> Vec3 {
        if !self.smooth {
            return ng;
        }
        let n = self.normals[0] * b[0] + self.normals[1] * b[1] + self.normals[2] * b[2];
        let n = n.try_normalize().unwrap_or(ng);
        if n.dot(ng) < 0.0 { -n } else { n }
    }
}

/// Render settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Samples per pixel.
    pub spp: u32,
    /// The seed every random number is keyed by.
    pub seed: u64,
    /// Mirror bounces after the primary hit.
    pub max_depth: u32,
    /// Radiance of rays that leave the scene.
    pub background: Vec3,
    /// How ball lights choose their shadow rays' points.
    pub disc_sampling: DiscSampling,
    /// How far ball lights' disc-table points are jittered, as a share of the default: 0 keeps the bare
    /// table, 1 (the default) is the measured setting; at most 4.
    pub disc_jitter: f32,
    /// Which bounding-sphere stages MB triangles run before their triangle test.
    pub motion_stages: Stages,
    /// The ray tracer, or the reference path tracer.
    pub integrator: Integrator,
    /// Lens samples per pixel sample (with depth of field; at most [`MAX_SUBSAMPLES`]).
    pub lens_samples: u32,
    /// Time samples per pixel sample (with motion blur; at most [`MAX_SUBSAMPLES`]).
    pub time_samples: u32,
}

impl Settings {
    /// 320 x 180 pixels, 8 samples, seed 0, four bounces, black background, table sampling.
    pub const DEFAULT: Self = Self {
        width: 320,
        height: 180,
        spp: 8,
        seed: 0,
        max_depth: 4,
        background: Vec3::ZERO,
        disc_sampling: DiscSampling::Table,
        disc_jitter: 1.0,
        motion_stages: Stages::ALL,
        integrator: Integrator::Whitted,
        lens_samples: 1,
        time_samples: 1,
    };
}

/// Why a scene was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum SceneError {
    /// Width or height is zero, or `width * height` exceeds `u32::MAX`.
    ImageSize,
    /// `spp` is zero, a lens or time sample count is outside `1..=`[`MAX_SUBSAMPLES`], or the
    /// camera rays per pixel exceed [`MAX_SPP`]: `spp` times the lens samples (with a lens) times
    /// the time samples (once the scene moves).
    SampleCount,
    /// `max_depth`, or the path tracer's `max_bounces`, is above [`MAX_DEPTH`].
    Depth,
    /// More triangles than `u32` can index.
    TooManyTriangles,
    /// `shading` does not have one entry per triangle.
    ShadingLength,
    /// Triangle `0` has a non-finite vertex or normal.
    NonFiniteTriangle(u32),
    /// Triangle `0` names a material that does not exist.
    MaterialIndex(u32),
    /// Material `0` has a non-finite or negative component, or a gloss angle outside
    /// `[0, pi/2)`.
    BadMaterial(u32),
    /// Light `0` has a non-finite position, a non-finite or negative intensity or radius, or a
    /// shadow-ray count of 0 or above [`MAX_SHADOW_RAYS`].
    BadLight(u32),
    /// Ball light `0` is so small for its intensity that the radiance it emits,
    /// `intensity / (pi radius^2)`, is beyond `f32` (radius 0 makes it a point light).
    BallTooSmall(u32),
    /// The background is non-finite or negative.
    BadBackground,
    /// The disc jitter is not a number from 0 to 4.
    BadJitter,
    /// Static and moving triangles together are more than `u32` can index.
    TooManyMoving,
    /// MB triangle `0` names a material that does not exist.
    MotionMaterialIndex(u32),
    /// The path tracer was asked of a kernel built without the `path` feature.
    PathDisabled,
    /// Photon maps were given to a kernel built without the `photons` feature.
    PhotonsDisabled,
    /// A photon lookup gathers no photons, more than the estimate can hold, or has a radius
    /// that is not a positive number.
    BadPhotonGather,
    /// Final gathering asks for no gather rays or more than
    /// [`MAX_GATHER_RAYS`](crate::photon::MAX_GATHER_RAYS).
    BadFinalGather,
    /// Casters were given for light `0`, which is past the first
    /// [`MAX_LIGHTS`](casters::MAX_LIGHTS) or not the light they were chosen for.
    CastersLight(u32),
    /// The camera was made for another image size than the settings'.
    CameraSize {
        /// The camera's width and height.
        camera: [u32; 2],
        /// The settings' width and height.
        settings: [u32; 2],
    },
}

impl core::fmt::Display for SceneError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::ImageSize => f.write_str(
                "the image is empty, or its width times height exceeds 4,294,967,295 pixels",
            ),
            Self::SampleCount => write!(
                f,
                "samples per pixel must be at least 1, lens and time samples from 1 to \
                 {MAX_SUBSAMPLES}, and the camera rays per pixel (samples times the lens and \
                 time samples in use) at most {MAX_SPP}"
            ),
            Self::Depth => write!(f, "a bounce limit is above {MAX_DEPTH}"),
            Self::TooManyTriangles => f.write_str("more triangles than 32-bit indices can count"),
            Self::ShadingLength => f.write_str("the shading data has not one entry per triangle"),
            Self::NonFiniteTriangle(i) => {
                write!(f, "triangle {i} has a non-finite vertex or normal")
            }
            Self::MaterialIndex(i) => {
                write!(f, "triangle {i} names a material that does not exist")
            }
            Self::BadMaterial(i) => write!(
                f,
                "material {i} has a non-finite or negative component, an index of refraction \
                 that is not positive, or a gloss angle outside [0, pi/2)"
            ),
            Self::BadLight(i) => write!(
                f,
                "light {i} has a non-finite position, a negative or non-finite intensity or \
                 radius, or a shadow-ray count outside 1..={MAX_SHADOW_RAYS}"
            ),
            Self::BallTooSmall(i) => write!(
                f,
                "light {i} is a ball too small for its intensity: the radiance it emits, \
                 intensity / (pi radius^2), is beyond f32 (radius 0 makes it a point light)"
            ),
            Self::BadBackground => f.write_str("the background is non-finite or negative"),
            Self::BadJitter => f.write_str("the disc jitter is not a number from 0 to 4"),
            Self::TooManyMoving => f.write_str(
                "static and moving triangles together are more than 32-bit indices can count",
            ),
            Self::MotionMaterialIndex(i) => {
                write!(
                    f,
                    "moving triangle {i} names a material that does not exist"
                )
            }
            Self::PathDisabled => {
                f.write_str("the path tracer is not in this kernel (feature `path` off)")
            }
            Self::PhotonsDisabled => {
                f.write_str("photon maps are not in this kernel (feature `photons` off)")
            }
            Self::BadPhotonGather => write!(
                f,
                "a photon lookup must gather 1 to {} photons within a positive radius",
                crate::photon::estimate::MAX_GATHER
            ),
            Self::BadFinalGather => write!(
                f,
                "final gathering must send 1 to {} gather rays per point",
                crate::photon::MAX_GATHER_RAYS
            ),
            Self::CastersLight(i) => write!(
                f,
                "shadow casters were given for light {i}, which is past the first {} or not \
                 the light they were chosen for",
                casters::MAX_LIGHTS
            ),
            Self::CameraSize { camera, settings } => write!(
                f,
                "the camera was made for a {} x {} image but the settings ask for {} x {}",
                camera[0], camera[1], settings[0], settings[1]
            ),
        }
    }
}

impl core::error::Error for SceneError {}

/// What a hit surface is at the hit's time: the triangle (built at that time if it moves), its
/// shading data and its material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surface<'a> {
    /// The triangle.
    pub triangle: Triangle,
    /// Its shading data (vertex normals at that time if it moves).
    pub shading: Shading,
    /// Its material.
    pub material: &'a Material,
}

/// Everything a render needs, validated.
#[derive(Clone, Copy, Debug)]
pub struct Scene<'a> {
    triangles: &'a [Triangle],
    shading: &'a [Shading],
    materials: &'a [Material],
    lights: &'a [Light],
    camera: Camera,
    settings: Settings,
    accel: Accel<'a>,
    caustics: bool,
    specular: bool,
    photons: PhotonMaps<'a>,
    motion: Motion<'a>,
    motion_accel: Accel<'a>,
    casters: [Option<LightCasters<'a>>; casters::MAX_LIGHTS],
}

fn non_negative(v: Vec3) -> bool {
    v.is_finite() && v.cmpge(Vec3::ZERO).all()
}

impl<'a> Scene<'a> {
    /// Validates and assembles a scene.
    pub fn new(
        triangles: &'a [Triangle],
        shading: &'a [Shading],
        materials: &'a [Material],
        lights: &'a [Light],
        camera: Camera,
        settings: Settings,
        accel: Accel<'a>,
    ) -> Result<Self, SceneError> {
        let pixels = u64::from(settings.width) * u64::from(settings.height);
        if pixels == 0 || pixels > u64::from(u32::MAX) {
            return Err(SceneError::ImageSize);
        }
        let size = [settings.width, settings.height];
        if camera.pixels() != size {
            return Err(SceneError::CameraSize {
                camera: camera.pixels(),
                settings: size,
            });
        }
        let subsamples = (1..=MAX_SUBSAMPLES).contains(&settings.lens_samples)
            && (1..=MAX_SUBSAMPLES).contains(&settings.time_samples);
        // Lens samples count only with a lens, time samples only once the scene moves
        // (`with_motion`): elsewhere they are ignored, and so is their product.
        let lens = if camera.has_lens() {
            settings.lens_samples
        } else {
            1
        };
        let rays = u64::from(settings.spp) * u64::from(lens);
        if settings.spp == 0 || !subsamples || rays > u64::from(MAX_SPP) {
            return Err(SceneError::SampleCount);
        }
        if settings.max_depth > MAX_DEPTH {
            return Err(SceneError::Depth);
        }
        if !non_negative(settings.background) {
            return Err(SceneError::BadBackground);
        }
        if !(settings.disc_jitter >= 0.0 && settings.disc_jitter <= 4.0) {
            return Err(SceneError::BadJitter);
        }
        if let Integrator::Path(p) = settings.integrator {
            if !cfg!(feature = "path") {
                return Err(SceneError::PathDisabled);
            }
            if p.max_bounces > MAX_DEPTH {
                return Err(SceneError::Depth);
            }
        }
        if u32::try_from(triangles.len()).is_err() {
            return Err(SceneError::TooManyTriangles);
        }
        if shading.len() != triangles.len() {
            return Err(SceneError::ShadingLength);
        }
        for ((tri, sh), i) in triangles.iter().zip(shading).zip(0u32..) {
            if !tri.is_finite() || !sh.normals.iter().all(|n| n.is_finite()) {
                return Err(SceneError::NonFiniteTriangle(i));
            }
            if sh.material as usize >= materials.len() {
                return Err(SceneError::MaterialIndex(i));
            }
        }
        for (m, i) in materials.iter().zip(0u32..) {
            let gloss_ok =
                m.gloss.is_finite() && (0.0..core::f32::consts::FRAC_PI_2).contains(&m.gloss);
            let ior_ok = m.ior.is_finite() && m.ior > 0.0;
            if !non_negative(m.diffuse)
                || !non_negative(m.mirror)
                || !non_negative(m.transmission)
                || !gloss_ok
                || !ior_ok
            {
                return Err(SceneError::BadMaterial(i));
            }
        }
        for (l, i) in lights.iter().zip(0u32..) {
            let radius_ok = l.radius.is_finite() && l.radius >= 0.0;
            let rays_ok = l.shadow_rays >= 1 && l.shadow_rays <= MAX_SHADOW_RAYS;
            if !l.position.is_finite() || !non_negative(l.intensity) || !radius_ok || !rays_ok {
                return Err(SceneError::BadLight(i));
            }
            if !l.is_point() && !l.ball_radiance().is_finite() {
                return Err(SceneError::BallTooSmall(i));
            }
        }
        let caustics = materials
            .iter()
            .any(|m| m.is_dielectric() && m.caustics != crate::material::Caustics::None);
        Ok(Self {
            triangles,
            shading,
            materials,
            lights,
            camera,
            settings,
            accel,
            caustics,
            specular: materials.iter().any(|m| m.is_dielectric() || m.is_mirror()),
            photons: PhotonMaps::NONE,
            motion: Motion::EMPTY,
            motion_accel: Accel::Brute,
            casters: [None; casters::MAX_LIGHTS],
        })
    }

    /// The same scene with moving geometry `motion`, traced with `accel` (built over `motion`),
    /// after the static triangles: MB triangle `i` is scene triangle `triangles().len() + i`.
    pub fn with_motion(self, motion: Motion<'a>, accel: Accel<'a>) -> Result<Self, SceneError> {
        let total = self.triangles.len() as u64 + motion.len() as u64;
        if total > u64::from(u32::MAX) {
            return Err(SceneError::TooManyMoving);
        }
        for (m, i) in motion.triangles().iter().zip(0u32..) {
            if m.material as usize >= self.materials.len() {
                return Err(SceneError::MotionMaterialIndex(i));
            }
        }
        if !motion.is_empty() {
            let s = &self.settings;
            let lens = if self.camera.has_lens() {
                s.lens_samples
            } else {
                1
            };
            let rays = u64::from(s.spp) * u64::from(lens) * u64::from(s.time_samples);
            if rays > u64::from(MAX_SPP) {
                return Err(SceneError::SampleCount);
            }
        }
        Ok(Self {
            motion,
            motion_accel: accel,
            ..self
        })
    }

    /// The same scene with `casters` answering the shadow rays of light `light`: refused unless
    /// the light is among the first [`casters::MAX_LIGHTS`] and is the one they were chosen for.
    pub fn with_casters(self, light: u32, casters: LightCasters<'a>) -> Result<Self, SceneError> {
        let index = light as usize;
        if index >= casters::MAX_LIGHTS || self.lights.get(index) != Some(casters.light()) {
            return Err(SceneError::CastersLight(light));
        }
        let mut all = self.casters;
        all[index] = Some(casters);
        Ok(Self {
            casters: all,
            ..self
        })
    }

    /// Whether any material reflects or refracts specularly (a mirror or a dielectric).
    pub fn has_specular(&self) -> bool {
        self.specular
    }

    /// The same scene lit also by photon maps `maps` (built kd-trees). Refused without the
    /// `photons` feature, or with a lookup of no photons or a radius that is not a positive
    /// number, or final gathering of no rays or too many.
    pub fn with_photons(self, maps: PhotonMaps<'a>) -> Result<Self, SceneError> {
        if maps.caustic.is_empty() && maps.global.is_empty() {
            return Ok(self);
        }
        if !cfg!(feature = "photons") {
            return Err(SceneError::PhotonsDisabled);
        }
        for g in [maps.caustic_gather, maps.global_gather] {
            let k_ok = g.k >= 1 && g.k as usize <= crate::photon::estimate::MAX_GATHER;
            if !(k_ok && g.radius > 0.0 && g.radius.is_finite()) {
                return Err(SceneError::BadPhotonGather);
            }
        }
        if let Some(gather) = maps.final_gather {
            if !(1..=crate::photon::MAX_GATHER_RAYS).contains(&gather.rays) {
                return Err(SceneError::BadFinalGather);
            }
        }
        Ok(Self {
            photons: maps,
            ..self
        })
    }

    /// The photon maps.
    pub fn photons(&self) -> &PhotonMaps<'a> {
        &self.photons
    }

    /// The moving geometry.
    pub fn motion(&self) -> &Motion<'a> {
        &self.motion
    }

    /// The accelerator of the moving geometry.
    pub fn motion_accel(&self) -> Accel<'a> {
        self.motion_accel
    }

    /// How much light arrives along the shadow ray `ray` (unit direction not required): 0 when
    /// something opaque blocks it, 1 when nothing does, and the product of the caustic factors of
    /// the caustic-casting refractors it passes otherwise. Without such materials in the scene
    /// this is the plain any-hit test.
    pub fn shadow_transmission(&self, ray: &Ray, stats: &mut MotionStats) -> f32 {
        self.transmission(None, ray, stats)
    }

    /// [`Scene::shadow_transmission`] of a shadow ray toward a point of light `light` (its
    /// centre, or a point of its ball), which that light's casters may answer: the same value.
    #[inline]
    pub fn light_transmission(&self, light: u32, ray: &Ray, stats: &mut MotionStats) -> f32 {
        self.transmission(Some(light), ray, stats)
    }

    #[inline]
    fn transmission(&self, light: Option<u32>, ray: &Ray, stats: &mut MotionStats) -> f32 {
        if !self.caustics {
            return if self.blocked(light, ray, stats) {
                0.0
            } else {
                1.0
            };
        }
        let d = ray.dir.normalize_or_zero();
        let mut ray = *ray;
        let mut factor = 1.0;
        // Each refractor passed moves the interval's start beyond it; a few suffice.
        for _ in 0..8 {
            let Some(hit) = self.trace(&ray, stats) else {
                return factor;
            };
            let Some(surface) = self.surface(hit.index, ray.time) else {
                return 0.0;
            };
            let material = surface.material;
            let n = crate::triangle::unit_normal(&surface.triangle).unwrap_or(-d);
            let n = if n.dot(d) > 0.0 { -n } else { n };
            factor *= material.caustic_factor(d, surface.shading.normal_at(hit.b, n));
            if !(factor > 0.0) {
                return 0.0;
            }
            ray = Ray { tmin: hit.t, ..ray };
        }
        0.0
    }

    /// The same scene traced with another accelerator.
    pub fn with_accel(self, accel: Accel<'a>) -> Self {
        Self { accel, ..self }
    }

    /// The same scene with other settings, if they are valid.
    pub fn with_settings(self, settings: Settings) -> Result<Self, SceneError> {
        let scene = Self::new(
            self.triangles,
            self.shading,
            self.materials,
            self.lights,
            self.camera,
            settings,
            self.accel,
        )?;
        let scene = scene
            .with_motion(self.motion, self.motion_accel)?
            .with_photons(self.photons)?;
        Ok(Self {
            casters: self.casters,
            ..scene
        })
    }

    /// The triangles.
    pub fn triangles(&self) -> &'a [Triangle] {
        self.triangles
    }

    /// The lights.
    pub fn lights(&self) -> &'a [Light] {
        self.lights
    }

    /// The camera.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The render settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The accelerator.
    pub fn accel(&self) -> Accel<'a> {
        self.accel
    }

    /// The surface of scene triangle `index` at `time` (static triangles ignore it), if it
    /// exists.
    #[inline]
    pub fn surface(&self, index: u32, time: f32) -> Option<Surface<'a>> {
        let i = index as usize;
        if let Some(triangle) = self.triangles.get(i) {
            let shading = *self.shading.get(i)?;
            let material = self.materials.get(shading.material as usize)?;
            return Some(Surface {
                triangle: *triangle,
                shading,
                material,
            });
        }
        if self.motion.is_empty() {
            return None;
        }
        let m = u32::try_from(i - self.triangles.len()).ok()?;
        let mb = self.motion.triangles().get(m as usize)?;
        let triangle = self.motion.triangle_at(m, time)?;
        let normals = if mb.smooth {
            self.motion.normals_at(m, time)
        } else {
            None
        };
        let shading = Shading {
            normals: normals.unwrap_or([Vec3::ZERO; 3]),
            smooth: normals.is_some(),
            material: mb.material,
        };
        let material = self.materials.get(mb.material as usize)?;
        Some(Surface {
            triangle,
            shading,
            material,
        })
    }

    fn motion_query<'s>(&'s self, stats: &'s mut MotionStats) -> MotionQuery<'s, 's> {
        MotionQuery::new(
            &self.motion,
            self.triangles.len() as u32,
            self.settings.motion_stages,
            stats,
        )
    }

    /// The closest hit of `ray` among static and moving triangles; `stats` counts the MB
    /// triangle tests.
    #[inline]
    pub fn trace(&self, ray: &Ray, stats: &mut MotionStats) -> Option<Hit> {
        let best = self.accel.closest_hit(self.triangles, ray);
        if self.motion.is_empty() {
            return best;
        }
        self.motion_accel
            .closest_with(&mut self.motion_query(stats), ray, best)
    }

    /// Whether `ray` hits anything, static or moving; `stats` counts the MB triangle tests.
    #[inline]
    pub fn occluded(&self, ray: &Ray, stats: &mut MotionStats) -> bool {
        self.blocked(None, ray, stats)
    }

    /// [`Scene::occluded`] of a shadow ray toward a point of light `light`, which that light's
    /// casters may answer: the same answer.
    #[inline]
    pub fn occluded_toward(&self, light: u32, ray: &Ray, stats: &mut MotionStats) -> bool {
        self.blocked(Some(light), ray, stats)
    }

    #[inline]
    fn blocked(&self, light: Option<u32>, ray: &Ray, stats: &mut MotionStats) -> bool {
        let casters = light.and_then(|l| self.casters.get(l as usize)?.as_ref());
        let fixed = match casters.and_then(|c| c.blocks(ray)) {
            Some(blocked) => blocked,
            None => self.accel.any_hit(self.triangles, ray),
        };
        if fixed {
            return true;
        }
        !self.motion.is_empty()
            && self
                .motion_accel
                .any_with(&mut self.motion_query(stats), ray)
    }

    /// The closest hit of `ray` ([`Scene::trace`] without counters).
    pub fn closest_hit(&self, ray: &Ray) -> Option<Hit> {
        self.trace(ray, &mut MotionStats::default())
    }

    /// Whether `ray` hits anything ([`Scene::occluded`] without counters).
    pub fn any_hit(&self, ray: &Ray) -> bool {
        self.occluded(ray, &mut MotionStats::default())
    }
}
