//! The reference integrator: an unbiased path tracer over the same scenes, for the effects the ray
//! tracer fakes.
//!
//! The ray tracer ([`shade`](crate::shade)) lights diffuse surfaces by shadow rays only: light
//! that reaches a surface through glass or off a mirror is either lost (a dark shadow) or faked
//! (the [caustic factor](crate::material::Material::caustic_factor)), ball lights are treated as
//! their centre seen from afar, and there is no light between diffuse surfaces. This integrator
//! computes that light transport without those shortcuts, so that `fuji study` can measure them:
//!
//! - **Lights are emissive balls** of radiance `intensity / (pi r^2)` (the intensity a ball of
//!   that radiance has from afar). At a diffuse vertex, every light is sampled by next-event
//!   estimation: a point light by its one shadow ray (exactly the ray tracer's term), a ball by
//!   `shadow_rays` directions drawn uniformly in the cone it subtends, each sampling the ball's
//!   true solid angle. Shadow rays are blocked by every surface, glass included.
//! - **Caustics are sampled, not faked**: from a diffuse vertex the path goes on in a
//!   cosine-distributed direction; when it then reaches a ball through at least one specular
//!   event (mirror, reflection or refraction at a dielectric, or an index-matched interface), the
//!   ball's radiance counts. Paths that reach a ball straight from a diffuse vertex are the
//!   next-event estimate's and do not count twice. A point light cannot be reached this way, so a
//!   point light casts no caustic (its caustics need photon maps).
//! - **The same model otherwise**: the same camera samples, materials (one lobe chosen per
//!   vertex in proportion to its largest channel; Fresnel chooses between reflection and
//!   refraction, always exact), media, culling and gloss. Lights are invisible to the eye and to
//!   specular chains before the first diffuse vertex, and the background is what rays leaving
//!   the scene see but lights nothing, as in the ray tracer.
//! - **Interreflection on request**: after [`PathSettings::diffuse_bounces`] diffuse bounces a
//!   path still gathers light (global illumination); 0 keeps the ray tracer's transport.
//!
//! Paths are at most [`PathSettings::max_bounces`] scattering events long, with Russian roulette
//! once their throughput falls below one. Every random decision is keyed by the pixel sample,
//! the bounce and the choice ([`sampler`](crate::sampler)), so path-traced renders are as
//! reproducible as the ray tracer's.
//!
//! Where the ray tracer makes no approximation (diffuse surfaces under point lights, nothing
//! specular), the two integrators return the same bits.

use crate::basis::Basis;
use crate::contact::Contact;
use crate::fresnel;
use crate::integrator::PathSettings;
use crate::light::Light;
use crate::media::Media;
use crate::offset::offset_origin;
use crate::ray::Ray;
use crate::rng::unit_f32;
use crate::sampler::{
    BOUNCE_PATH_DIRECTION, BOUNCE_PATH_FRESNEL, BOUNCE_PATH_LIGHT, BOUNCE_PATH_LOBE,
    BOUNCE_PATH_ROULETTE, PixelSampler,
};
use crate::scatter::{cosine_around, glossy, glossy_mirror, interface_normal, reflect};
use crate::scene::Scene;
use crate::stats::RayStats;
use core::f32::consts::FRAC_1_PI;
use glam::Vec3;

pub use crate::light::sphere_hit;

/// A direction drawn uniformly within the cone a ball light subtends from `p`, with the cone's
/// solid angle: `None` from inside the ball.
fn cone_sample(light: &Light, p: Vec3, u: f32, v: f32) -> Option<(Vec3, f32, f32)> {
    let to = light.position - p;
    let d2 = to.length_squared();
    let r2 = light.radius * light.radius;
    if !(d2 > r2 && d2.is_finite()) {
        return None;
    }
    let dist = libm::sqrtf(d2);
    let sin2_max = r2 / d2;
    let cos_max = libm::sqrtf(1.0 - sin2_max);
    // 1 - cos_max without cancellation, for small balls far away.
    let one_minus = sin2_max / (1.0 + cos_max);
    let w = u * one_minus;
    let cos = 1.0 - w;
    let sin = libm::sqrtf((w * (2.0 - w)).max(0.0));
    let phi = 2.0 * core::f32::consts::PI * v;
    let frame = Basis::from_normal(to / dist);
    let dir = frame.to_world(Vec3::new(sin * libm::cosf(phi), sin * libm::sinf(phi), cos));
    // Distance along `dir` to the sphere (the tangent point when rounding grazes it).
    let along = dist * cos - libm::sqrtf((r2 - d2 * sin * sin).max(0.0));
    Some((dir, along.max(0.0), 2.0 * core::f32::consts::PI * one_minus))
}

/// Next-event estimation at a diffuse point: the light every lamp sends to it, through shadow
/// rays from `origin` that any surface blocks, times `weight`, added to `result`.
#[allow(clippy::too_many_arguments)]
fn direct(
    scene: &Scene,
    p: Vec3,
    origin: Vec3,
    ng: Vec3,
    ns: Vec3,
    time: f32,
    bounce: u32,
    sampler: &PixelSampler,
    stats: &mut RayStats,
    weight: Vec3,
    result: &mut Vec3,
) {
    let dim = PixelSampler::bounce_dim(bounce, BOUNCE_PATH_LIGHT);
    for (light, index) in scene.lights().iter().zip(0u32..) {
        if light.is_point() {
            let to_light = light.position - p;
            let dist2 = to_light.length_squared();
            if !(dist2 > 0.0 && dist2.is_finite()) {
                continue;
            }
            let l = to_light / libm::sqrtf(dist2);
            let cos = ns.dot(l);
            if !(ng.dot(l) > 0.0 && cos > 0.0) {
                continue;
            }
            stats.shadow += 1;
            let shadow = Ray::new(origin, light.position - origin)
                .with_interval(0.0, 1.0)
                .at_time(time)
                .culling(true);
            if !scene.occluded_toward(index, &shadow, &mut stats.motion) {
                // The ray tracer's term, in its order of operations.
                *result += weight * light.intensity * (FRAC_1_PI * cos / dist2);
            }
            continue;
        }
        let n = light.shadow_rays;
        let radiance = light.ball_radiance();
        let mut seen = 0.0f32;
        for j in 0..n {
            let bits = sampler
                .stream()
                .bits_at(dim, (u64::from(index) << 32) | u64::from(j));
            let Some((dir, along, solid_angle)) =
                cone_sample(light, p, unit_f32(bits), unit_f32(bits << 24))
            else {
                continue;
            };
            let cos = ns.dot(dir);
            if !(ng.dot(dir) > 0.0 && cos > 0.0) {
                continue;
            }
            stats.shadow += 1;
            let target = p + dir * along;
            let shadow = Ray::new(origin, target - origin)
                .with_interval(0.0, 1.0)
                .at_time(time)
                .culling(true);
            if !scene.occluded_toward(index, &shadow, &mut stats.motion) {
                seen += cos * solid_angle;
            }
        }
        *result += weight * radiance * (FRAC_1_PI * seen / n as f32);
    }
}

/// The radiance of a ball light that `ray` meets before `t_surface`, if any (the nearest).
fn light_hit(scene: &Scene, ray: &Ray, t_surface: f32) -> Option<Vec3> {
    crate::light::ball_hit(scene.lights(), ray, t_surface).map(|light| light.ball_radiance())
}

/// The radiance arriving along the camera ray `ray` of the pixel sample `sampler`, path traced
/// with the limits `limits`.
pub fn radiance(
    scene: &Scene,
    ray: Ray,
    limits: PathSettings,
    sampler: &PixelSampler,
    stats: &mut RayStats,
) -> Vec3 {
    let settings = scene.settings();
    let mut ray = ray;
    let mut throughput = Vec3::ONE;
    let mut media = Media::air();
    let mut result = Vec3::ZERO;
    // Diffuse bounces taken: after one, lights are emitters and the background lights nothing;
    // after more than `diffuse_bounces`, no point gathers light.
    let mut diffuse_taken = 0u32;
    let mut specular_since = false;
    let max_bounces = limits.max_bounces.min(crate::scene::MAX_DEPTH);
    let mut bounce = 0u32;
    let mut passes = 0u32;
    loop {
        let hit = scene.trace(&ray, &mut stats.motion);
        if diffuse_taken > 0 {
            if let Some(le) = light_hit(scene, &ray, hit.map_or(f32::INFINITY, |h| h.t)) {
                if specular_since {
                    result += throughput * le;
                }
                return result;
            }
        }
        let Some(hit) = hit else {
            if diffuse_taken == 0 {
                result += throughput * settings.background;
            }
            return result;
        };
        let Some(surface) = scene.surface(hit.index, ray.time) else {
            return result;
        };
        let material = surface.material;
        let wo = -ray.dir;
        let contact = Contact::new(&surface, &hit, &ray, &media);
        if let Some(on) = contact.pass_through(material, &ray, hit.t, &mut media, &mut passes) {
            throughput *= material.transmission;
            specular_since = true;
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

        let diffuse = material.diffuse.max_element() > 0.0;
        if diffuse {
            if diffuse_taken > limits.diffuse_bounces {
                return result;
            }
            let weight = throughput * material.diffuse;
            direct(
                scene,
                p,
                origin,
                ng,
                ns,
                ray.time,
                bounce,
                sampler,
                stats,
                weight,
                &mut result,
            );
        }
        if bounce >= max_bounces {
            return result;
        }
        // A diffuse continuation can only matter if it may gather again or reach a light
        // through something specular.
        let wd = if diffuse && (diffuse_taken < limits.diffuse_bounces || scene.has_specular()) {
            material.diffuse.max_element()
        } else {
            0.0
        };
        let ws = if material.is_dielectric() {
            1.0
        } else {
            material.mirror.max_element()
        };
        if !(wd + ws > 0.0) {
            return result;
        }
        let stream = sampler.stream();
        let u = unit_f32(stream.bits(PixelSampler::bounce_dim(bounce, BOUNCE_PATH_LOBE)));
        if u * (wd + ws) < wd {
            let bits = stream.bits(PixelSampler::bounce_dim(bounce, BOUNCE_PATH_DIRECTION));
            let dir = cosine_around(ns, unit_f32(bits), unit_f32(bits << 24));
            if !(dir.dot(ng) > 0.0) {
                return result;
            }
            throughput *= material.diffuse * ((wd + ws) / wd);
            diffuse_taken += 1;
            specular_since = false;
            stats.diffuse += 1;
            ray = Ray::new(origin, dir)
                .at_time(ray.time)
                .culling(media.in_air());
        } else if material.is_dielectric() {
            let scale = (wd + ws) / ws;
            let eta = n1 / n2;
            let (n, refracted) = interface_normal(ray.dir, ns, ng, eta);
            let cos_i = wo.dot(n).clamp(0.0, 1.0);
            let reflectance = refracted.map_or(1.0, |_| fresnel::exact(cos_i, eta));
            let choice =
                unit_f32(stream.bits(PixelSampler::bounce_dim(bounce, BOUNCE_PATH_FRESNEL)));
            match refracted {
                Some(dir) if choice >= reflectance => {
                    stats.refraction += 1;
                    throughput *= material.transmission * scale;
                    media.cross(entering, material.ior);
                    let dir = glossy(dir.normalize_or_zero(), -ng, material, sampler, bounce);
                    ray = Ray::new(offset_origin(p, -ng), dir).at_time(ray.time);
                }
                _ => {
                    stats.reflection += 1;
                    throughput *= scale;
                    let reflected = reflect(ray.dir, n).normalize_or_zero();
                    ray = Ray::new(origin, reflected)
                        .at_time(ray.time)
                        .culling(media.in_air());
                }
            }
            specular_since = true;
        } else {
            let dir = glossy_mirror(ray.dir, ns, ng, material, sampler, bounce);
            throughput *= material.mirror * ((wd + ws) / ws);
            stats.reflection += 1;
            specular_since = true;
            ray = Ray::new(origin, dir)
                .at_time(ray.time)
                .culling(media.in_air());
        }
        bounce += 1;
        let survive = throughput.max_element();
        if !(survive > 0.0) {
            return result;
        }
        if survive < 1.0 {
            let u = unit_f32(stream.bits(PixelSampler::bounce_dim(bounce, BOUNCE_PATH_ROULETTE)));
            if u >= survive {
                return result;
            }
            throughput /= survive;
        }
    }
}
