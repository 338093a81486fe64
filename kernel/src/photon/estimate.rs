//! The radiance estimate of a photon map at a diffuse point: the `k` nearest photons within a
//! radius, weighted by Jensen's cone filter.
//!
//! Reflected radiance `L = albedo / pi * sum(power_p * w_p) / ((1 - 2 / (3 c)) pi r^2)`, with
//! `w_p = 1 - d_p / (c r)`, `c = 1`, and `r` the distance of the farthest photon used (the
//! search radius when fewer than `k` are found). Photons that arrived from below the surface
//! (their incoming direction against the normal) are left out, so light does not leak through
//! thin walls.

use super::Photon;
use super::irradiance::NORMAL_AGREEMENT;
use super::kdtree::nearest_where;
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
    let Some((sum, r2)) = filtered_power(map, gather, p, n, |_| true) else {
        return Vec3::ZERO;
    };
    // (1 - 2 / 3) pi r^2 is the cone filter's normalisation.
    albedo * core::f32::consts::FRAC_1_PI * sum / (core::f32::consts::PI * r2 / 3.0)
}

/// The irradiance that `map` says arrives at `p` on a surface of unit normal `n`, from the
/// photons that landed on that surface alone: the `k` nearest whose stored normal agrees with `n`
/// ([`NORMAL_AGREEMENT`]), so that a point near a corner does not count the other wall's photons
/// as its own. Final gathering's estimate; [`radiance`] keeps the plain one.
pub fn irradiance(map: &[Photon], gather: Gather, p: Vec3, n: Vec3) -> Vec3 {
    let same_surface = |q: &Photon| q.normal().dot(n) >= NORMAL_AGREEMENT;
    let Some((sum, r2)) = filtered_power(map, gather, p, n, same_surface) else {
        return Vec3::ZERO;
    };
    sum / (core::f32::consts::PI * r2 / 3.0)
}

/// [`irradiance`] as the light a diffuse surface of `albedo` reflects.
pub fn radiance_on_surface(map: &[Photon], gather: Gather, p: Vec3, n: Vec3, albedo: Vec3) -> Vec3 {
    albedo * core::f32::consts::FRAC_1_PI * irradiance(map, gather, p, n)
}

/// The cone-filtered power of the photons (those `keep` accepts) an estimate at `p` uses and the squared radius it
/// spans, or `None` where it finds no photon.
fn filtered_power(
    map: &[Photon],
    gather: Gather,
    p: Vec3,
    n: Vec3,
    keep: impl Fn(&Photon) -> bool,
) -> Option<(Vec3, f32)> {
    if map.is_empty() || !(gather.radius > 0.0) {
        return None;
    }
    let k = (gather.k as usize).clamp(1, MAX_GATHER);
    let max2 = gather.radius * gather.radius;
    let found = nearest_where::<MAX_GATHER>(map, p, max2, k, keep);
    let farthest = found.last()?;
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
    Some((sum, r2))
}
