//! The radiance estimate of a photon map at a diffuse point: the `k` nearest photons within a
//! radius, weighted by Jensen's cone filter.
//!
//! Reflected radiance `L = albedo / pi * sum(power_p * w_p) / ((1 - 2 / (3 c)) pi r^2)`, with
//! `w_p = 1 - d_p / (c r)`, `c = 1`, and `r` the distance of the farthest photon used (the
//! search radius when fewer than `k` are found). Photons that arrived from below the surface
//! (their incoming direction against the normal) are left out, so light does not leak through
//! thin walls.

use super::Photon;
use super::kdtree::nearest;
use glam::Vec3;

/// The most photons one estimate gathers.
pub const MAX_GATHER: usize = 256;

/// How a map is looked up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gather {
    /// Photons per estimate (at most [`MAX_GATHER`]).
    pub k: u32,
    /// The search radius.
    pub radius: f32,
}

/// The radiance that `map` says a diffuse surface of `albedo` at `p` with unit normal `n`
/// reflects.
pub fn radiance(map: &[Photon], gather: Gather, p: Vec3, n: Vec3, albedo: Vec3) -> Vec3 {
    if map.is_empty() || !(gather.radius > 0.0) {
        return Vec3::ZERO;
    }
    let k = (gather.k as usize).clamp(1, MAX_GATHER);
    let max2 = gather.radius * gather.radius;
    let found = nearest::<MAX_GATHER>(map, p, max2, k);
    let Some(farthest) = found.last() else {
        return Vec3::ZERO;
    };
    let r2 = if found.len() == k {
        farthest.dist2.max(f32::MIN_POSITIVE)
    } else {
        max2
    };
    let r = libm::sqrtf(r2);
    let mut sum = Vec3::ZERO;
    for f in &found {
        let Some(photon) = map.get(f.index as usize) else {
            continue;
        };
        if !(photon.incoming.dot(n) > 0.0) {
            continue;
        }
        let w = 1.0 - libm::sqrtf(f.dist2) / r;
        sum += photon.power * w.max(0.0);
    }
    // (1 - 2 / 3) pi r^2 is the cone filter's normalisation.
    albedo * core::f32::consts::FRAC_1_PI * sum / (core::f32::consts::PI * r2 / 3.0)
}
