//! Shading: Lambert diffuse under point lights (hard shadows) and ball lights (soft shadows), plus
//! mirror reflection, optionally glossy (the mirror direction jittered within a cone).
//!
//! The path of one camera sample is followed iteratively (no recursion): at each hit the direct
//! light of every light is gathered through a shadow ray, then, if the material is a mirror and
//! the depth allows, the path continues along the reflected direction with its throughput scaled
//! by the mirror reflectance. Surfaces are two-sided: normals are turned to face the incoming ray.

use crate::basis::Basis;
use crate::disc;
use crate::light::{DiscSampling, Light};
use crate::offset::offset_origin;
use crate::ray::Ray;
use crate::rng::unit_f32;
use crate::sampler::{BOUNCE_DISC_JITTER, BOUNCE_DISC_ROTATION, BOUNCE_GLOSS, PixelSampler};
use crate::scene::Scene;
use crate::stats::RayStats;
use crate::triangle::unit_normal;
use core::f32::consts::FRAC_1_PI;
use glam::Vec3;

/// The unit direction `d` tilted towards the point `p` of the unit disc placed on the plane
/// orthogonal to `d` and scaled by `tan_angle`: it lies within the cone of that half-angle around
/// `d` (angular jitter, for glossy reflection and refraction).
pub fn jitter_direction(d: Vec3, tan_angle: f32, p: [f32; 2]) -> Vec3 {
    if !(tan_angle > 0.0) {
        return d;
    }
    let frame = Basis::from_normal(d);
    (d + (frame.tangent * p[0] + frame.bitangent * p[1]) * tan_angle).normalize_or(d)
}

/// The mirror image of direction `d` about the unit normal `n`.
pub fn reflect(d: Vec3, n: Vec3) -> Vec3 {
    d - n * (2.0 * d.dot(n))
}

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
    let mut visible = 0u32;
    for j in 0..n {
        let bits = stream.bits_at(jitter_dim, (u64::from(index) << 32) | u64::from(j));
        let (u, v) = (unit_f32(bits), unit_f32(bits << 24));
        let [x, y] = match scene.settings().disc_sampling {
            DiscSampling::Table => {
                let [x, y] = disc::point(spiral, j, u, v);
                [cos * x - sin * y, sin * x + cos * y]
            }
            DiscSampling::Random => disc::concentric(u, v),
        };
        let target = light.position + (frame.tangent * x + frame.bitangent * y) * light.radius;
        stats.shadow += 1;
        let shadow = Ray::new(origin, target - origin)
            .with_interval(0.0, 1.0)
            .at_time(time);
        if !scene.any_hit(&shadow) {
            visible += 1;
        }
    }
    visible as f32 / n as f32
}

/// The radiance arriving along `ray` (a camera ray of the pixel sample `sampler`), counting the
/// secondary rays cast in `stats`.
pub fn radiance(scene: &Scene, ray: Ray, sampler: &PixelSampler, stats: &mut RayStats) -> Vec3 {
    let settings = scene.settings();
    let mut ray = ray;
    let mut throughput = Vec3::ONE;
    let mut result = Vec3::ZERO;
    for depth in 0..=settings.max_depth {
        let Some(hit) = scene.closest_hit(&ray) else {
            result += throughput * settings.background;
            break;
        };
        let Some((tri, shading, material)) = scene.surface(hit.index) else {
            break;
        };
        let wo = -ray.dir;
        let p = tri.point(hit.b);
        // A hit triangle has non-zero area along the ray, but its normal can still underflow.
        let ng = unit_normal(tri).unwrap_or(wo.normalize_or_zero());
        let ng = if ng.dot(wo) < 0.0 { -ng } else { ng };
        let ns = if shading.smooth {
            let n = shading.normals[0] * hit.b[0]
                + shading.normals[1] * hit.b[1]
                + shading.normals[2] * hit.b[2];
            let n = n.try_normalize().unwrap_or(ng);
            if n.dot(ng) < 0.0 { -n } else { n }
        } else {
            ng
        };
        let origin = offset_origin(p, ng);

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
                    result += throughput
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
                    .at_time(ray.time);
                if scene.any_hit(&shadow) {
                    continue;
                }
                result +=
                    throughput * material.diffuse * light.intensity * (FRAC_1_PI * cos / dist2);
            }
        }

        if depth == settings.max_depth || !material.is_mirror() {
            break;
        }
        let mut r = reflect(ray.dir, ns);
        if !(r.dot(ng) > 0.0) {
            r = reflect(ray.dir, ng);
        }
        let mut dir = r.normalize_or_zero();
        if material.gloss > 0.0 {
            let p = sampler.disc_point(PixelSampler::bounce_dim(depth, BOUNCE_GLOSS));
            let glossy = jitter_direction(dir, libm::tanf(material.gloss), p);
            // A perturbation below the surface falls back to the mirror direction.
            if glossy.dot(ng) > 0.0 {
                dir = glossy;
            }
        }
        throughput *= material.mirror;
        stats.reflection += 1;
        ray = Ray::new(origin, dir).at_time(ray.time);
    }
    result
}
