//! The ray tracer: Lambert diffuse under point lights (hard shadows) and ball lights (soft
//! shadows from the disc table), perfect and glossy mirrors, and dielectrics (Snell refraction
//! with a Fresnel reflection at every refraction hit, total internal reflection, nested media and
//! the seed's fake caustics on shadow rays), plus the photon maps' estimate where they are given,
//! read at each diffuse point or through its final-gather rays ([`final_gather`]).
//!
//! The path of one camera sample is followed iteratively (no recursion): at each hit the direct
//! light of every light is gathered through a shadow ray, then a mirror continues along the
//! reflected direction and a dielectric along the refracted one, its Fresnel reflection set aside
//! on a fixed stack of branches to be followed after. Surfaces are two-sided: normals are turned
//! to face the incoming ray.

use crate::basis::Basis;
use crate::contact::Contact;
use crate::disc;
use crate::final_gather::{self, GatherPoint};
use crate::fresnel;
use crate::light::{DiscSampling, Light};
use crate::media::Media;
use crate::offset::offset_origin;
use crate::ray::Ray;
use crate::rng::unit_f32;
use crate::sampler::{BOUNCE_DISC_JITTER, BOUNCE_DISC_ROTATION, PixelSampler};
use crate::scatter::{glossy, glossy_mirror, interface_normal, reflect};
use crate::scene::Scene;
use crate::stats::RayStats;
use crate::triangle::Hit;
use core::f32::consts::FRAC_1_PI;
use glam::Vec3;

/// The fraction of ball light `light` (index `index`) that `origin` sees, by `light.shadow_rays`
/// shadow rays to points of the disc facing `origin`, whose unit direction to the centre is `l`.
#[allow(clippy::too_many_arguments)]
fn ball_visibility(
    scene: &Scene,
    light: &Light,
    index: u32,
    origin: Vec3,
    l: Vec3,
    time: f32,
    depth: u32,
    sampler: &PixelSampler,
    stats: &mut RayStats,
) -> f32 {
    let n = light.shadow_rays;
    let frame = Basis::from_normal(-l);
    let stream = sampler.stream();
    let rotation = stream.bits_at(
        PixelSampler::bounce_dim(depth, BOUNCE_DISC_ROTATION),
        u64::from(index),
    );
    let jitter_dim = PixelSampler::bounce_dim(depth, BOUNCE_DISC_JITTER);
    // A random turn of the whole table per shading point: the table's even spread stays, and
    // no direction across the disc is favoured (the spiral alone is not symmetric about every
    // line through its centre, which biases half-occluded discs).
    let turn = 2.0 * core::f32::consts::PI * unit_f32(rotation);
    let (sin, cos) = (libm::sinf(turn), libm::cosf(turn));
    let spiral = disc::spiral_for(n);
    let mut visible = 0.0f32;
    for j in 0..n {
        let bits = stream.bits_at(jitter_dim, (u64::from(index) << 32) | u64::from(j));
        let (u, v) = (unit_f32(bits), unit_f32(bits << 24));
        let [x, y] = match scene.settings().disc_sampling {
            DiscSampling::Table => {
                let amount = scene.settings().disc_jitter;
                let [x, y] = disc::point_with_jitter(spiral, j, u, v, amount);
                [cos * x - sin * y, sin * x + cos * y]
            }
            DiscSampling::Random => disc::concentric(u, v),
        };
        let target = light.position + (frame.tangent * x + frame.bitangent * y) * light.radius;
        stats.shadow += 1;
        let shadow = Ray::new(origin, target - origin)
            .with_interval(0.0, 1.0)
            .at_time(time)
            .culling(true);
        visible += scene.light_transmission(index, &shadow, &mut stats.motion);
    }
    visible / n as f32
}

/// The most branches (Fresnel reflections set aside while their refraction is followed) per
/// camera sample, waiting or followed: a bound on the work of one sample, however many interfaces
/// its paths cross. A branch beyond it is dropped.
pub const MAX_BRANCHES: usize = 64;
/// A Fresnel reflection carrying less than this (largest channel of its throughput) is dropped
/// rather than followed.
pub const MIN_BRANCH_WEIGHT: f32 = 1e-4;
/// A ray still to be followed, with what it carries.
#[derive(Clone, Debug)]
struct Path {
    ray: Ray,
    throughput: Vec3,
    depth: u32,
    media: Media,
}

/// The radiance arriving along `ray` (a camera ray of the pixel sample `sampler`), counting the
/// secondary rays cast in `stats`.
///
/// Paths are followed in a loop; at a dielectric, the Fresnel reflection waits on a small fixed
/// stack while the refraction is followed, so no recursion and no allocation are needed.
pub fn radiance(scene: &Scene, ray: Ray, sampler: &PixelSampler, stats: &mut RayStats) -> Vec3 {
    radiance_after(scene, ray, None, sampler, stats)
}

/// [`radiance`] for a camera ray whose closest hit is already known (found by the scanline pass
/// and confirmed by the watertight test): bit for bit what [`radiance`] returns when the scene's
/// closest hit is `hit`.
pub fn radiance_from(
    scene: &Scene,
    ray: Ray,
    hit: Hit,
    sampler: &PixelSampler,
    stats: &mut RayStats,
) -> Vec3 {
    radiance_after(scene, ray, Some(hit), sampler, stats)
}

fn radiance_after(
    scene: &Scene,
    ray: Ray,
    first: Option<Hit>,
    sampler: &PixelSampler,
    stats: &mut RayStats,
) -> Vec3 {
    let mut first = first;
    let mut pending: heapless::Vec<Path, MAX_BRANCHES> = heapless::Vec::new();
    // Branches taken over the whole sample, waiting or followed: the stack alone would allow
    // more, since followed branches leave it.
    let mut budget = MAX_BRANCHES;
    let mut result = Vec3::ZERO;
    let mut next = Some(Path {
        ray,
        throughput: Vec3::ONE,
        depth: 0,
        media: Media::air(),
    });
    while let Some(path) = next.take() {
        follow(
            scene,
            path,
            first.take(),
            sampler,
            stats,
            &mut result,
            &mut |branch| {
                if budget == 0 || !(branch.throughput.max_element() >= MIN_BRANCH_WEIGHT) {
                    return false;
                }
                // A full stack refuses the branch, which is then not followed (nor counted).
                let taken = pending.push(branch).is_ok();
                budget -= usize::from(taken);
                taken
            },
        );
        next = pending.pop();
    }
    result
}

/// Follows one path until it leaves the scene, is absorbed or runs out of depth, adding what it
/// gathers to `result` and handing Fresnel reflections to `branch` (which says whether it took
/// them).
fn follow(
    scene: &Scene,
    path: Path,
    mut first: Option<Hit>,
    sampler: &PixelSampler,
    stats: &mut RayStats,
    result: &mut Vec3,
    branch: &mut dyn FnMut(Path) -> bool,
) {
    let settings = scene.settings();
    let Path {
        mut ray,
        mut throughput,
        mut depth,
        mut media,
    } = path;
    let mut passes = 0u32;
    while depth <= settings.max_depth {
        let found = match first.take() {
            Some(hit) => Some(hit),
            None => scene.trace(&ray, &mut stats.motion),
        };
        let Some(hit) = found else {
            *result += throughput * settings.background;
            return;
        };
        let Some(surface) = scene.surface(hit.index, ray.time) else {
            return;
        };
        let material = surface.material;
        let wo = -ray.dir;
        let contact = Contact::new(&surface, &hit, &ray, &media);
        if let Some(on) = contact.pass_through(material, &ray, hit.t, &mut media, &mut passes) {
            throughput *= material.transmission;
            ray = on;
            continue;
        }
        let Contact {
            p,
            ng,
            ns,
            origin,
            entering,
            n1,
            n2,
        } = contact;

        if material.diffuse.max_element() > 0.0 {
            for (light, index) in scene.lights().iter().zip(0u32..) {
                // Irradiance is measured at the surface point; only the shadow ray starts from
                // the offset origin.
                let to_light = light.position - p;
                let dist2 = to_light.length_squared();
                if !(dist2 > 0.0 && dist2.is_finite()) {
                    continue;
                }
                let l = to_light / libm::sqrtf(dist2);
                let cos = ns.dot(l);
                // Light below the geometric surface is blocked by the surface itself.
                if !(ng.dot(l) > 0.0 && cos > 0.0) {
                    continue;
                }
                if !light.is_point() {
                    let seen = ball_visibility(
                        scene, light, index, origin, l, ray.time, depth, sampler, stats,
                    );
                    *result += throughput
                        * material.diffuse
                        * light.intensity
                        * (FRAC_1_PI * cos / dist2)
                        * seen;
                    continue;
                }
                stats.shadow += 1;
                // Unnormalized direction: the light sits at t = 1.
                let shadow = Ray::new(origin, light.position - origin)
                    .with_interval(0.0, 1.0)
                    .at_time(ray.time)
                    .culling(true);
                let seen = scene.light_transmission(index, &shadow, &mut stats.motion);
                if !(seen > 0.0) {
                    continue;
                }
                let lit =
                    throughput * material.diffuse * light.intensity * (FRAC_1_PI * cos / dist2);
                // A caustic scales the light; full visibility keeps the point light's exact bits.
                *result += if seen == 1.0 { lit } else { lit * seen };
            }
            let maps = scene.photons();
            if !maps.is_empty() {
                *result += throughput
                    * match maps.final_gather {
                        None => maps.radiance(p, ng, material.diffuse),
                        Some(gather) => {
                            let at = GatherPoint {
                                origin,
                                ns,
                                ng,
                                time: ray.time,
                                depth,
                                media: media.clone(),
                            };
                            let indirect =
                                final_gather::incoming(scene, gather, &at, sampler, stats);
                            maps.caustic_radiance(p, ng, material.diffuse)
                                + material.diffuse * indirect
                        }
                    };
            }
        }

        if depth == settings.max_depth {
            return;
        }
        if material.is_dielectric() {
            let eta = n1 / n2;
            let (n, refracted) = interface_normal(ray.dir, ns, ng, eta);
            let cos_i = wo.dot(n).clamp(0.0, 1.0);
            let reflectance = match refracted {
                None => 1.0,
                Some(_) if material.schlick => fresnel::schlick(cos_i, eta),
                Some(_) => fresnel::exact(cos_i, eta),
            };
            let reflected = reflect(ray.dir, n).normalize_or_zero();
            let reflection = Path {
                // Inside a medium a reflection must see the inner faces.
                ray: Ray::new(origin, reflected)
                    .at_time(ray.time)
                    .culling(media.in_air()),
                throughput: throughput * reflectance,
                depth: depth + 1,
                media: media.clone(),
            };
            match refracted {
                Some(dir) => {
                    if reflectance > 0.0 && branch(reflection) {
                        stats.reflection += 1;
                    }
                    stats.refraction += 1;
                    throughput = throughput * material.transmission * (1.0 - reflectance);
                    media.cross(entering, material.ior);
                    // Below the surface: the side opposite the geometric normal.
                    let dir = glossy(dir.normalize_or_zero(), -ng, material, sampler, depth);
                    ray = Ray::new(offset_origin(p, -ng), dir).at_time(ray.time);
                }
                None => {
                    stats.reflection += 1;
                    throughput = reflection.throughput;
                    ray = reflection.ray;
                }
            }
            depth += 1;
            continue;
        }
        if !material.is_mirror() {
            return;
        }
        let dir = glossy_mirror(ray.dir, ns, ng, material, sampler, depth);
        throughput *= material.mirror;
        stats.reflection += 1;
        ray = Ray::new(origin, dir)
            .at_time(ray.time)
            .culling(media.in_air());
        depth += 1;
    }
}
