//! Precomputed irradiance (Christensen 1999, "Faster photon map global illumination"): before
//! the render, the global map's irradiance estimate is made once at every `k`-th photon of the
//! built tree (its order is a function of the map, so the choice is too), and a final-gather
//! ray's landing point then reads the nearest of those points whose normal agrees with its own:
//! one nearest-neighbour query instead of a `k`-nearest estimate per gather ray.
//!
//! An irradiance point is stored as a [`Photon`]: its position and normal are the photon's, its
//! `power` holds the irradiance there (W/m^2 per channel), and the points form a kd-tree of their
//! own ([`kdtree::build`](super::kdtree::build)), in a slice the caller provides.

use super::Photon;
use super::estimate::{self, Gather};
use super::kdtree::within;
use glam::Vec3;

/// The least cosine between a lookup's normal and an irradiance point's for the point to stand
/// for the lookup's surface (about 26 degrees): points across a corner or on the other side of a
/// thin wall are passed over.
pub const NORMAL_AGREEMENT: f32 = 0.9;

/// The irradiance points a map of `photons` photons gives, one every `every` (at least 1).
pub const fn count(photons: usize, every: u32) -> usize {
    let every = if every == 0 { 1 } else { every as usize };
    photons.div_ceil(every)
}

/// Irradiance point `index` of the global map `global` (a built kd-tree) under lookup `gather`,
/// one every `every` photons: the photon `index * every` with the map's irradiance estimate at
/// its position and normal, or `None` past the map's end.
pub fn point(global: &[Photon], gather: Gather, every: u32, index: usize) -> Option<Photon> {
    let photon = global.get(index.checked_mul(every.max(1) as usize)?)?;
    let power = estimate::irradiance(global, gather, photon.position, photon.normal());
    Some(Photon {
        power,
        axis: 0,
        ..*photon
    })
}

/// Fills `out` with irradiance points `first, first + 1, ...` of `global` (see [`point`]),
/// leaving points past the map's end as they are; returns how many it wrote.
pub fn fill(
    global: &[Photon],
    gather: Gather,
    every: u32,
    first: usize,
    out: &mut [Photon],
) -> usize {
    let mut written = 0;
    for (slot, index) in out.iter_mut().zip(first..) {
        let Some(p) = point(global, gather, every, index) else {
            break;
        };
        *slot = p;
        written += 1;
    }
    written
}

/// The irradiance of the irradiance point (of the kd-tree `points`) nearest to `p` within
/// `radius` whose normal agrees with the unit normal `n`, the lower index on equal distances; or
/// `None` if there is none.
pub fn lookup(points: &[Photon], p: Vec3, n: Vec3, radius: f32) -> Option<Vec3> {
    if points.is_empty() || !(radius > 0.0) {
        return None;
    }
    let max2 = radius * radius;
    let mut best: Option<(f32, u32)> = None;
    within(points, p, max2, |index, d2| {
        let agrees = points
            .get(index as usize)
            .is_some_and(|q| q.normal().dot(n) >= NORMAL_AGREEMENT);
        let nearer = best.is_none_or(|(bd, bi)| d2 < bd || (d2 == bd && index < bi));
        if agrees && nearer {
            best = Some((d2, index));
        }
        // Points as far as the best may still win with a lower index.
        best.map_or(max2, |(bd, _)| {
            libm::nextafterf(bd, f32::INFINITY).min(max2)
        })
    });
    best.and_then(|(_, i)| points.get(i as usize))
        .map(|q| q.power)
}
