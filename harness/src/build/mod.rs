//! From a parsed scene file to the kernel's flat arrays: triangles, shading, materials, lights,
//! camera and settings.
//!
//! Limits are checked here, before anything large is allocated: the image size
//! ([`MAX_PIXELS`]) and the triangle count ([`MAX_TRIANGLES`], counted before a primitive is
//! generated). Geometry is computed by the kernel (shapes, transforms, vertex normals) so that it
//! is bit-identical on every target.
//!
//! Each job in its own file: [`Source`] reads the text, [`Overrides`] checks the command line's
//! values, `geometry` turns objects into triangles, [`MotionParts`] holds moving ones, [`Built`]
//! is the result and the kernel's view of it; [`build`] and [`load`] tie them together.

mod built;
mod geometry;
mod motion;
mod overrides;
mod parts;
mod source;
mod welded;

pub use built::Built;
pub use motion::{MotionParts, PosedObject};
pub use overrides::Overrides;
pub use source::Source;

use geometry::Geometry;
use overrides::check_override;

use crate::error::{Error, Result};
use crate::format::{
    CausticsDef, DiscSamplingDef, FinalGatherDef, FresnelDef, IntegratorDef, MAX_SIDE, SceneFile,
};
use crate::memory;
use crate::photons::PhotonSettings;
use fuji_kernel::Vec3;
use fuji_kernel::camera::{Camera, CameraError};
use fuji_kernel::grid::GridParams;
use fuji_kernel::integrator::{Integrator, PathSettings};
use fuji_kernel::light::{DiscSampling, Light};
use fuji_kernel::material::{Caustics, Material};
use fuji_kernel::motion::Stages;
use fuji_kernel::photon::Lookup;
use fuji_kernel::scene::{MAX_SPP, Settings};
use std::path::Path;

/// The most pixels an image may have (64 Mi, a 768 MiB linear RGB buffer).
pub const MAX_PIXELS: u64 = 1 << 26;
/// The most triangles a scene may have.
pub const MAX_TRIANGLES: usize = 1 << 26;
/// The largest coordinate magnitude of a placed vertex: squares of coordinate differences must
/// stay finite in `f32` for the watertight triangle test (`(2e18)^2 = 4e36 < f32::MAX`).
pub const MAX_COORDINATE: f32 = 1e18;
/// The icosphere subdivision level used when a scene does not give one.
pub const DEFAULT_SUBDIVISIONS: u32 = 2;

pub(crate) fn vec3(p: [f32; 3]) -> Vec3 {
    Vec3::from_array(p)
}

/// Builds `file` (parsed from `src`) with `overrides` applied.
pub fn build(file: &SceneFile, src: &Source, overrides: &Overrides) -> Result<Built> {
    build_within(file, src, overrides, memory::max_build_bytes())
}

/// [`build`], the geometry and later its grids held to `max_bytes` ([`memory::Budget`]).
pub fn build_within(
    file: &SceneFile,
    src: &Source,
    overrides: &Overrides,
    max_bytes: u64,
) -> Result<Built> {
    check_override("--width", overrides.width, MAX_SIDE)?;
    check_override("--height", overrides.height, MAX_SIDE)?;
    check_override("--spp", overrides.spp, MAX_SPP)?;
    if let Some(d) = overrides.grid_density {
        if !(d.is_finite() && d > 0.0) {
            return Err(Error::Argument {
                flag: "--grid-density",
                message: format!("expected a positive number, found {d}"),
            });
        }
    }
    let r = &file.render;
    let width = overrides.width.unwrap_or(r.width.get_ref().0);
    let height = overrides.height.unwrap_or(r.height.get_ref().0);
    let pixels = u64::from(width) * u64::from(height);
    if pixels > MAX_PIXELS {
        let message = format!(
            "an image of {width} x {height} = {pixels} pixels exceeds the limit of {MAX_PIXELS}"
        );
        return Err(match (overrides.width, overrides.height) {
            (None, None) if !r.width.span().is_empty() => src.at(r.width.span(), message),
            (None, None) => src.whole(message),
            _ => Error::Argument {
                flag: "--width/--height",
                message,
            },
        });
    }
    let settings = Settings {
        width,
        height,
        spp: overrides.spp.unwrap_or(r.spp.0),
        seed: overrides.seed.unwrap_or(r.seed.0),
        max_depth: r.max_depth.0,
        background: vec3(r.background.0),
        disc_sampling: match r.disc_sampling {
            DiscSamplingDef::Table => DiscSampling::Table,
            DiscSamplingDef::Random => DiscSampling::Random,
        },
        motion_stages: overrides.motion_stages.unwrap_or(Stages::ALL),
        disc_jitter: 1.0,
        lens_samples: r.lens_samples.0,
        time_samples: r.time_samples.0,
        integrator: match r.integrator {
            IntegratorDef::Whitted => Integrator::Whitted,
            IntegratorDef::Path => Integrator::Path(PathSettings {
                diffuse_bounces: r.diffuse_bounces.0,
                max_bounces: r.path_bounces.0,
            }),
        },
    };

    let c = &file.camera;
    let far = |p: [f32; 3]| p.iter().any(|v| v.abs() > MAX_COORDINATE);
    let too_far = |what: &str| {
        src.whole(format!(
            "{what} is beyond the largest coordinate fuji traces, {MAX_COORDINATE:e} in \
             magnitude: scale the scene down"
        ))
    };
    if far(c.position.0) {
        return Err(too_far("camera: position"));
    }
    if far(c.look_at.0) {
        return Err(too_far("camera: look_at"));
    }
    if let Some(i) = file.lights.iter().position(|l| far(l.position.0)) {
        return Err(too_far(&format!("light {}: position", i + 1)));
    }
    let shutter = [c.shutter.get_ref()[0].0, c.shutter.get_ref()[1].0];
    let camera = Camera::look_at(
        vec3(c.position.0),
        vec3(c.look_at.0),
        vec3(c.up.0),
        c.fov.get_ref().0,
        width,
        height,
        shutter,
    )
    .map_err(|e| match e {
        CameraError::FieldOfView => src.at(
            c.fov.span(),
            format!(
                "field of view must be between 0 and 180 degrees, found {}",
                c.fov.get_ref().0
            ),
        ),
        CameraError::Shutter => src.at(
            c.shutter.span(),
            "the shutter closes before it opens".to_string(),
        ),
        CameraError::NoDirection => src.whole("camera: position and look_at are the same point"),
        CameraError::DegenerateUp => {
            src.whole("camera: up is zero or parallel to the viewing direction")
        }
        other => src.whole(format!("camera: {other}")),
    })?;
    let focal = c.focal_distance.as_ref().map_or_else(
        || (vec3(c.look_at.0) - vec3(c.position.0)).length(),
        |f| f.get_ref().0,
    );
    let camera = camera.with_lens(c.lens_radius.0, focal).map_err(|_| {
        src.whole(format!(
            "camera: a lens of radius {} cannot focus at distance {focal}",
            c.lens_radius.0
        ))
    })?;

    let names: Vec<&String> = file.materials.keys().collect();
    let mut materials: Vec<Material> = file
        .materials
        .values()
        .map(|m| Material {
            diffuse: vec3(m.diffuse.0),
            mirror: vec3(m.mirror.0),
            gloss: m.gloss.0.to_radians(),
            transmission: vec3(m.transmission.0),
            ior: m.ior.0,
            schlick: m.fresnel == FresnelDef::Schlick,
            caustics: match m.caustics {
                CausticsDef::None => Caustics::None,
                CausticsDef::One => Caustics::Normal,
                CausticsDef::Two => Caustics::Refracted,
            },
        })
        .collect();
    let default_material = materials.len() as u32;
    materials.push(Material::DEFAULT);

    check_primitive_count(file, src, max_bytes)?;
    let mut geometry = Geometry::within(max_bytes);
    geometry.mtl_base = materials.len() as u32;
    for object in &file.objects {
        let material = match &object.material {
            None => default_material,
            Some(name) => match names.iter().position(|n| *n == name.get_ref()) {
                Some(i) => i as u32,
                None => {
                    let known = if names.is_empty() {
                        "none are defined".to_string()
                    } else {
                        names
                            .iter()
                            .map(|n| n.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    };
                    return Err(src.at(
                        name.span(),
                        format!("unknown material '{}' (known: {known})", name.get_ref()),
                    ));
                }
            },
        };
        geometry.add(object, material, src)?;
    }

    let mut lights = Vec::with_capacity(file.lights.len());
    for l in &file.lights {
        let radius = l.radius.as_ref().map_or(0.0, |r| r.get_ref().0);
        let light = Light::ball(
            vec3(l.position.0),
            vec3(l.intensity.0),
            radius,
            l.shadow_rays.0,
        );
        let too_small = !light.ball_radiance().is_finite();
        if let (Some(r), true) = (&l.radius, too_small) {
            return Err(src.at(
                r.span(),
                format!(
                    "a ball light of radius {radius:e} is too small for its intensity: the \
                     radiance it emits, intensity / (pi radius^2), is beyond f32 (radius 0 \
                     makes it a point light)"
                ),
            ));
        }
        lights.push(light);
    }

    materials.extend(geometry.mtl_materials);
    let mut built = Built {
        warnings: geometry.warnings,
        max_build_bytes: max_bytes,
        triangles: geometry.triangles,
        shading: geometry.shading,
        materials,
        lights,
        camera,
        settings,
        grid: GridParams::scaled(overrides.grid_density.unwrap_or(file.grid.density.0)),
        time_slabs: match file.grid.time_slabs {
            crate::format::TimeSlabsDef::Auto => None,
            crate::format::TimeSlabsDef::Count(n) => Some(n),
        },
        rest_poses: file.grid.rest_poses,
        casters: file.grid.casters,
        motion: geometry.motion,
        photons: PhotonSettings {
            count: file.photons.count.0,
            gather: file.photons.gather.0,
            radius: file.photons.radius.0,
            max_bounces: file.photons.max_bounces.0,
            global: true,
            final_gather: match file.photons.final_gather {
                FinalGatherDef::Off => None,
                FinalGatherDef::Precomputed => Some(Lookup::Precomputed),
                FinalGatherDef::Estimate => Some(Lookup::Estimate),
            },
            gather_rays: file.photons.gather_rays.0,
            irradiance_every: file.photons.irradiance_every.0,
        },
    };
    let reach = built.reach()?;
    let budget = memory::Budget::new(built.max_build_bytes).with(built.bytes_held());
    built.motion.settle(built.rest_poses, reach, budget)?;
    Ok(built)
}

/// Refuses a scene whose built-in primitives alone (quads, cubes, icospheres, at every motion key)
/// pass [`MAX_TRIANGLES`] or, as static triangles, `max_bytes`, before any is generated; meshes
/// are counted as they are read.
fn check_primitive_count(file: &SceneFile, src: &Source, max_bytes: u64) -> Result<()> {
    use crate::format::Shape;
    let budget = memory::Budget::new(max_bytes);
    let mut total: u64 = 0;
    for object in &file.objects {
        let per_pose = match object.shape.get_ref() {
            Shape::Quad => 2,
            Shape::Cube => 12,
            Shape::Icosphere => {
                let level = object
                    .subdivisions
                    .as_ref()
                    .map_or(DEFAULT_SUBDIVISIONS, |s| s.get_ref().0);
                fuji_kernel::shapes::icosphere_len(level).map_or(u64::MAX, |n| n as u64)
            }
            Shape::Mesh => 0,
        };
        let poses = object.motion.as_ref().map_or(1, |m| {
            let m = m.get_ref();
            let keys = m
                .transforms
                .as_ref()
                .map(|t| t.get_ref().len())
                .or_else(|| m.twist.as_ref().map(|t| t.get_ref().len()))
                .unwrap_or(1);
            keys.max(1) as u64
        });
        total = total.saturating_add(per_pose.saturating_mul(poses));
        if total > MAX_TRIANGLES as u64 {
            return Err(src.at(
                object.shape.span(),
                format!(
                    "the scene's primitives would make {total} triangles or more, above the \
                     limit of {MAX_TRIANGLES} (checked before any is generated)"
                ),
            ));
        }
        budget
            .check(
                "the scene's primitives",
                total.saturating_mul(geometry::STATIC_BYTES),
            )
            .map_err(|m| {
                src.at(
                    object.shape.span(),
                    format!("{m}; checked before any is generated"),
                )
            })?;
    }
    Ok(())
}

/// Reads, parses and builds the scene at `path`, or the built-in scene for `None`.
pub fn load(path: Option<&Path>, overrides: &Overrides) -> Result<Built> {
    let src = match path {
        Some(p) => Source::read(p)?,
        None => Source::builtin(),
    };
    let file = src.parse()?;
    build(&file, &src, overrides)
}
