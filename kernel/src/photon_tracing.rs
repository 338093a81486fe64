//! Photon tracing: light followed from the lights before the render, each photon a pure function
//! of (seed, photon index), so the maps are the same whatever the threads that trace them.
//!
//! Photon `i` of `n` leaves the light whose share of the total power holds `(i + 1/2) / n`, so
//! each light gets photons in proportion to its power and every photon carries `power / (n p)`
//! of its light (`p` the light's share): the photons' powers sum to the lights' powers. A point
//! light of intensity `I` emits `4 pi I` in all directions alike; a ball light (an emitter of
//! radiance `I / (pi r^2)`, as the path tracer has it) the same power, from a uniform point of its
//! sphere in a cosine-distributed direction. Photons see both sides of every surface, are absorbed by the ball
//! lights they meet, pass index-matched interfaces, and at each hit choose a lobe by Russian roulette: diffuse with
//! probability the largest channel of the diffuse albedo, specular with that of the mirror (or 1
//! for a dielectric, where Fresnel then chooses reflection or refraction), absorption otherwise;
//! a surviving photon's power is scaled by the lobe's albedo over its probability. Each photon is
//! traced at an instant of the camera's shutter drawn from its own stream, through the moving
//! triangles where they are then, so a moving scene's maps hold the light of the whole shutter;
//! static geometry does not look at the instant, so a static scene's maps do not change with it.
//!
//! Where a photon lands on a diffuse surface it is handed to the caller's store, classed by how
//! it came: straight from the light ([`Map::Direct`]), through specular bounces only
//! ([`Map::Caustic`]), or after a diffuse bounce ([`Map::Global`]). The caustic map keeps the
//! second kind and the global map the third; with final gathering the global map keeps all three,
//! since the light leaving a gather ray's landing point includes the direct light there. Direct
//! light at a camera path's own points is the shadow rays' either way.

use crate::contact::Contact;
use crate::fresnel;
use crate::light::{Light, ball_hit};
use crate::media::Media;
use crate::offset::offset_origin;
use crate::photon::{Photon, normal};
use crate::ray::Ray;
use crate::rng::{Stream, unit_f32};
use crate::sampler::{
    PHOTON_BOUNCE_DIRECTION, PHOTON_BOUNCE_FRESNEL, PHOTON_BOUNCE_LOBE, PHOTON_EMIT_DIRECTION,
    PHOTON_EMIT_POINT, PHOTON_EMIT_TIME, photon_dim, photon_stream,
};
use crate::scatter::{cosine_around, interface_normal, mirror, reflect};
use crate::scene::Scene;
use glam::{DVec3, Vec3};

/// How a photon that landed on a diffuse surface came there, which says the maps it goes to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Map {
    /// Straight from its light: only final gathering's global map keeps it.
    Direct,
    /// Through specular bounces only: the caustic map (and final gathering's global map).
    Caustic,
    /// After a diffuse bounce: the global map.
    Global,
}

/// What photon tracing did, in power per channel (`f64`, summed in photon order).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhotonStats {
    /// Photons emitted.
    pub emitted: u64,
    /// Rays cast (one per segment of a photon's path).
    pub rays: u64,
    /// Photons that landed on a diffuse surface through specular bounces only.
    pub caustic: u64,
    /// Photons that landed on a diffuse surface after a diffuse bounce.
    pub global: u64,
    /// Photons that landed on a diffuse surface straight from their light.
    pub direct: u64,
    /// Power emitted.
    pub emitted_power: DVec3,
    /// Power absorbed: at each surface a photon meets, the part of its power that the surface
    /// does not reflect or transmit (the expectation; Russian roulette only samples it).
    pub absorbed_power: DVec3,
    /// Power that left the scene.
    pub escaped_power: DVec3,
    /// Power still carried when a photon reached the bounce limit.
    pub truncated_power: DVec3,
}

fn add(sum: &mut DVec3, v: Vec3) {
    *sum += v.as_dvec3();
}

/// The power a light emits, per channel.
pub fn light_power(light: &Light) -> Vec3 {
    light.intensity * (4.0 * core::f32::consts::PI)
}

/// A unit vector uniform on the sphere.
fn sphere_point(u: f32, v: f32) -> Vec3 {
    let z = 1.0 - 2.0 * u;
    let r = libm::sqrtf((1.0 - z * z).max(0.0));
    let phi = 2.0 * core::f32::consts::PI * v;
    Vec3::new(r * libm::cosf(phi), r * libm::sinf(phi), z)
}

/// Traces photon `index` of `count` (of `seed`) through `scene` for at most `max_bounces`
/// bounces, handing every photon that lands on a diffuse surface to `store` and counting into
/// `stats`.
pub fn trace_photon(
    scene: &Scene,
    seed: u64,
    index: u32,
    count: u32,
    max_bounces: u32,
    stats: &mut PhotonStats,
    store: &mut impl FnMut(Map, Photon),
) {
    let lights = scene.lights();
    let total: f32 = lights.iter().map(|l| light_power(l).element_sum()).sum();
    if !(total > 0.0 && total.is_finite()) || count == 0 {
        return;
    }
    // The light whose share of the power holds the photon's stratum.
    let u = (index as f32 + 0.5) / count as f32;
    let mut acc = 0.0f32;
    let mut chosen = None;
    for light in lights {
        let share = light_power(light).element_sum() / total;
        acc += share;
        if share > 0.0 {
            // The last light with power takes what rounding leaves above the final sum.
            chosen = Some((light, share));
            if u < acc {
                break;
            }
        }
    }
    let Some((light, share)) = chosen else {
        return;
    };
    let stream = photon_stream(seed, index);
    let r = |dim: u32| unit_f32(stream.bits(dim));
    let power = light_power(light) / (count as f32 * share);
    stats.emitted += 1;
    add(&mut stats.emitted_power, power);
    let (e, d) = (PHOTON_EMIT_POINT, PHOTON_EMIT_DIRECTION);
    let (origin, dir) = if light.is_point() {
        (light.position, sphere_point(r(e), r(e + 1)))
    } else {
        let m = sphere_point(r(e), r(e + 1));
        let p = light.position + m * light.radius;
        (offset_origin(p, m), cosine_around(m, r(d), r(d + 1)))
    };
    // Traced through the moving geometry at its own instant of the shutter, as camera rays are;
    // a closed shutter gives every photon its opening instant.
    let time = scene.camera().time(r(PHOTON_EMIT_TIME));
    follow_photon(
        scene,
        Ray::new(origin, dir).at_time(time),
        power,
        &stream,
        max_bounces,
        stats,
        store,
    );
}

/// Follows a photon of `power` leaving along `ray` (in air) with the random numbers of
/// `stream`, storing where it lands: the part of [`trace_photon`] after the emission, for
/// photons a caller emits itself (a beam in a test, say). Counts its rays and power fates in
/// `stats` but not an emission.
pub fn follow_photon(
    scene: &Scene,
    ray: Ray,
    power: Vec3,
    stream: &Stream,
    max_bounces: u32,
    stats: &mut PhotonStats,
    store: &mut impl FnMut(Map, Photon),
) {
    let r = |dim: u32| unit_f32(stream.bits(dim));
    let mut power = power;
    let mut ray = ray.culling(false);
    let mut media = Media::air();
    let (mut diffuse_bounces, mut specular_bounces) = (0u32, 0u32);
    let mut passes = 0u32;
    let mut bounce = 0u32;
    loop {
        stats.rays += 1;
        let found = scene.trace(&ray, &mut Default::default());
        // A ball light is an opaque emitter that reflects nothing, as the path tracer's paths
        // end on one: a photon that meets one is absorbed.
        if ball_hit(scene.lights(), &ray, found.map_or(f32::INFINITY, |h| h.t)).is_some() {
            add(&mut stats.absorbed_power, power);
            return;
        }
        let Some(hit) = found else {
            add(&mut stats.escaped_power, power);
            return;
        };
        let Some(surface) = scene.surface(hit.index, ray.time) else {
            return;
        };
        let material = surface.material;
        let contact = Contact::new(&surface, &hit, &ray, &media);
        if let Some(on) = contact.pass_through(material, &ray, hit.t, &mut media, &mut passes) {
            power *= material.transmission;
            ray = on;
            continue;
        }
        let wd = material.diffuse.max_element();
        if wd > 0.0 {
            let map = if diffuse_bounces > 0 {
                Map::Global
            } else if specular_bounces > 0 {
                Map::Caustic
            } else {
                Map::Direct
            };
            match map {
                Map::Direct => stats.direct += 1,
                Map::Caustic => stats.caustic += 1,
                Map::Global => stats.global += 1,
            }
            store(
                map,
                Photon {
                    position: contact.p,
                    power,
                    incoming: (-ray.dir).normalize_or_zero(),
                    axis: 0,
                    normal: normal::encode(contact.ng),
                },
            );
        }
        if bounce >= max_bounces {
            add(&mut stats.truncated_power, power);
            return;
        }
        let ws = if material.is_dielectric() {
            1.0
        } else {
            material.mirror.max_element()
        };
        // Probabilities of the lobes, scaled down together if they exceed 1.
        let scale = (wd.max(0.0) + ws.max(0.0)).max(1.0);
        let (pd, ps) = (wd.max(0.0) / scale, ws.max(0.0) / scale);
        let dim = |k| photon_dim(bounce, k);
        let choice = r(dim(PHOTON_BOUNCE_LOBE));
        let (ng, ns, p) = (contact.ng, contact.ns, contact.p);
        let eta = contact.n1 / contact.n2;
        let (n, refracted) = interface_normal(ray.dir, ns, ng, eta);
        let cos_i = (-ray.dir.normalize_or_zero()).dot(n).clamp(0.0, 1.0);
        let reflectance = refracted.map_or(1.0, |_| fresnel::exact(cos_i, eta));
        let kept = material.diffuse
            + if material.is_dielectric() {
                Vec3::splat(reflectance) + material.transmission * (1.0 - reflectance)
            } else {
                material.mirror
            };
        add(
            &mut stats.absorbed_power,
            power * (Vec3::ONE - kept).max(Vec3::ZERO),
        );
        if choice < pd {
            let k = PHOTON_BOUNCE_DIRECTION;
            let d = cosine_around(ns, r(dim(k)), r(dim(k + 1)));
            if !(d.dot(ng) > 0.0) {
                return;
            }
            power *= material.diffuse / pd;
            diffuse_bounces += 1;
            ray = Ray::new(contact.origin, d).at_time(ray.time);
        } else if choice < pd + ps {
            specular_bounces += 1;
            if material.is_dielectric() {
                power /= ps;
                match refracted {
                    Some(t) if r(dim(PHOTON_BOUNCE_FRESNEL)) >= reflectance => {
                        power *= material.transmission;
                        media.cross(contact.entering, material.ior);
                        ray = Ray::new(offset_origin(p, -ng), t.normalize_or_zero())
                            .at_time(ray.time);
                    }
                    _ => {
                        ray = Ray::new(contact.origin, reflect(ray.dir, n).normalize_or_zero())
                            .at_time(ray.time);
                    }
                }
            } else {
                power *= material.mirror / ps;
                let m = mirror(ray.dir, ns, ng).normalize_or_zero();
                ray = Ray::new(contact.origin, m).at_time(ray.time);
            }
        } else {
            return;
        }
        bounce += 1;
    }
}
