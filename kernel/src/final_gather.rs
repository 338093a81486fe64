//! Final gathering (Jensen, "Global illumination using photon maps", 1996; Christensen 1999):
//! the light that reaches a diffuse point of a camera path after a diffuse bounce, found by rays
//! rather than read from the global map at the point itself, whose blotches it hides.
//!
//! A shaded diffuse point sends `rays` gather rays, stratified over the cosine-weighted
//! hemisphere of its shading normal (one correlated multi-jittered pattern over the rays,
//! scrambled per camera sample). Where a ray lands on a diffuse surface, the global map says
//! what leaves it towards the point (precomputed irradiance or a `k`-nearest estimate,
//! [`Lookup`]); through mirrors and glass the ray goes on (glass reflects or refracts by its
//! exact Fresnel term, one random choice per step), carrying what the surfaces keep; a ray that
//! leaves the scene brings nothing, since the background lights nothing, and a ray that meets a
//! ball light stops there, bringing nothing either: direct light is the shadow rays', and caustics at the point are the caustic map's, so the
//! global map, which then holds every diffuse photon, is never read at the camera path's own
//! points. The mean of the rays' radiance is the irradiance over `pi`, to be multiplied by the
//! point's albedo.

use crate::contact::Contact;
use crate::fresnel;
use crate::light::ball_hit;
use crate::media::Media;
use crate::offset::offset_origin;
use crate::photon::{Answered, FinalGather, Lookup};
use crate::ray::Ray;
use crate::rng::unit_f32;
use crate::sampler::{BOUNCE_GATHER_DIRECTION, BOUNCE_GATHER_FRESNEL, Cmj, PixelSampler};
use crate::scatter::{cosine_around, interface_normal, mirror, reflect};
use crate::scene::Scene;
use crate::stats::RayStats;
use glam::Vec3;

/// Where gathering starts: a shaded diffuse point of a camera path.
#[derive(Clone, Debug)]
pub struct GatherPoint {
    /// The offset origin of rays leaving the point.
    pub origin: Vec3,
    /// The shading normal, on the side the camera path arrived from.
    pub ns: Vec3,
    /// The geometric normal, on that side.
    pub ng: Vec3,
    /// The path's instant of the shutter.
    pub time: f32,
    /// The path's depth (which bounce's dimensions the gather uses).
    pub depth: u32,
    /// The media the path is in.
    pub media: Media,
}

/// The mean radiance `gather.rays` gather rays bring to `at`: multiplied by a diffuse albedo, the
/// light the point reflects after a diffuse bounce.
pub fn incoming(
    scene: &Scene,
    gather: FinalGather,
    at: &GatherPoint,
    sampler: &PixelSampler,
    stats: &mut RayStats,
) -> Vec3 {
    let n = gather.rays.max(1);
    let stream = sampler.stream();
    let key =
        (stream.bits(PixelSampler::bounce_dim(at.depth, BOUNCE_GATHER_DIRECTION)) >> 32) as u32;
    let pattern = Cmj::new(n).scrambled(key);
    let mut sum = Vec3::ZERO;
    for j in 0..n {
        let [u, v] = pattern.point(j);
        let dir = cosine_around(at.ns, u, v);
        if !(dir.dot(at.ng) > 0.0) {
            continue;
        }
        let ray = Ray::new(at.origin, dir)
            .at_time(at.time)
            .culling(at.media.in_air());
        sum += landing(scene, gather.lookup, ray, at, j, sampler, stats);
    }
    sum / n as f32
}

/// What gather ray `j`, leaving along `ray`, brings back.
fn landing(
    scene: &Scene,
    lookup: Lookup,
    ray: Ray,
    at: &GatherPoint,
    j: u32,
    sampler: &PixelSampler,
    stats: &mut RayStats,
) -> Vec3 {
    let maps = scene.photons();
    let fresnel_dim = PixelSampler::bounce_dim(at.depth, BOUNCE_GATHER_FRESNEL);
    let steps = scene.settings().max_depth.saturating_sub(at.depth);
    let mut ray = ray;
    let mut media = at.media.clone();
    let mut throughput = Vec3::ONE;
    let mut result = Vec3::ZERO;
    let mut passes = 0u32;
    for step in 0..=steps {
        stats.gather += 1;
        let found = scene.trace(&ray, &mut stats.motion);
        // A ball light in the way blocks what lies behind it; its own light is direct light.
        if ball_hit(scene.lights(), &ray, found.map_or(f32::INFINITY, |h| h.t)).is_some() {
            return result;
        }
        let Some(hit) = found else {
            return result;
        };
        let Some(surface) = scene.surface(hit.index, ray.time) else {
            return result;
        };
        let material = surface.material;
        let contact = Contact::new(&surface, &hit, &ray, &media);
        if let Some(on) = contact.pass_through(material, &ray, hit.t, &mut media, &mut passes) {
            throughput *= material.transmission;
            ray = on;
            continue;
        }
        if material.diffuse.max_element() > 0.0 {
            let (l, answered) =
                maps.global_radiance(contact.p, contact.ng, material.diffuse, lookup);
            match answered {
                Answered::Irradiance => stats.irradiance_lookups += 1,
                Answered::Estimate => stats.gather_estimates += 1,
            }
            result += throughput * l;
        }
        if material.is_dielectric() {
            let eta = contact.n1 / contact.n2;
            let (n, refracted) = interface_normal(ray.dir, contact.ns, contact.ng, eta);
            let cos_i = (-ray.dir.normalize_or_zero()).dot(n).clamp(0.0, 1.0);
            let reflectance = refracted.map_or(1.0, |_| fresnel::exact(cos_i, eta));
            let item = (u64::from(j) << 32) | u64::from(step);
            let choice = unit_f32(sampler.stream().bits_at(fresnel_dim, item));
            match refracted {
                Some(t) if choice >= reflectance => {
                    throughput *= material.transmission;
                    media.cross(contact.entering, material.ior);
                    ray = Ray::new(offset_origin(contact.p, -contact.ng), t.normalize_or_zero())
                        .at_time(ray.time);
                }
                _ => {
                    ray = Ray::new(contact.origin, reflect(ray.dir, n).normalize_or_zero())
                        .at_time(ray.time)
                        .culling(media.in_air());
                }
            }
        } else if material.is_mirror() {
            throughput *= material.mirror;
            let m = mirror(ray.dir, contact.ns, contact.ng).normalize_or_zero();
            ray = Ray::new(contact.origin, m)
                .at_time(ray.time)
                .culling(media.in_air());
        } else {
            return result;
        }
        if !(throughput.max_element() > 0.0) {
            return result;
        }
    }
    result
}
