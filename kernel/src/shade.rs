//! Shading: Lambert diffuse under point lights with hard shadows, plus mirror reflection.
//!
//! The path of one camera sample is followed iteratively (no recursion): at each hit the direct
//! light of every light is gathered through a shadow ray, then, if the material is a mirror and
//! the depth allows, the path continues along the reflected direction with its throughput scaled
//! by the mirror reflectance. Surfaces are two-sided: normals are turned to face the incoming ray.

use crate::offset::offset_origin;
use crate::ray::Ray;
use crate::scene::Scene;
use crate::stats::RayStats;
use crate::triangle::unit_normal;
use core::f32::consts::FRAC_1_PI;
use glam::Vec3;

/// The mirror image of direction `d` about the unit normal `n`.
pub fn reflect(d: Vec3, n: Vec3) -> Vec3 {
    d - n * (2.0 * d.dot(n))
}

/// The radiance arriving along `ray` (a camera ray), counting the secondary rays cast in `stats`.
pub fn radiance(scene: &Scene, ray: Ray, stats: &mut RayStats) -> Vec3 {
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
            for light in scene.lights() {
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
        throughput *= material.mirror;
        stats.reflection += 1;
        ray = Ray::new(origin, r.normalize_or_zero()).at_time(ray.time);
    }
    result
}
