//! Deforming objects cut into parts that each move nearly as one affine map, so that each part
//! is walked in a rest pose of its own ([`Frame`]), as an object moved by whole transforms is.
//!
//! A twist, a bend or a skinned limb is no affine map of time, but a small enough piece of it
//! nearly is. A part's rest pose is its triangles at the middle of the frame; its key maps are
//! the least-squares affine maps from its rest vertices to its vertices at each key, pulled
//! toward the identity (a ridge) so that flat and thin parts stay well defined. The kernel then
//! measures how far the keys and control points lie from those maps ([`Frame::measure`]) and
//! pads the part's rest-pose grid by that distance, so the hits are exactly the hits of the
//! world-space grids. A part whose pad is large against its triangles is cut in two at the
//! median of its longest axis, level by level (the candidates of a level fitted on all threads,
//! decided in order), while it has enough triangles and the object enough parts left; a part no
//! frame can hold stays in the world-space grids.

use crate::memory;
use fuji_kernel::motion::{AffineKey, Frame, Members, Motion};
use fuji_kernel::triangle::Triangle;
use glam::{DMat3, DVec3};
use rayon::prelude::*;

/// The largest pad a part keeps without being cut, in mean edge lengths of its triangles: a
/// wider pad lets more triangles past the prefilter, a narrower one makes more parts for a ray to
/// meet (measured in `docs/performance.md`).
pub const MAX_PAD_PER_EDGE: f64 = 1.0 / 64.0;

/// The fewest triangles a part is cut down to.
pub const MIN_TRIANGLES: usize = 32;

/// The most parts one object is cut into.
pub const MAX_PARTS: usize = 1024;

/// How many triangles of a part that may be cut are fitted first, to see whether it must be.
const SAMPLED: usize = 1024;

/// The ridge, as a fraction of the spread of a part's rest vertices.
const RIDGE: f64 = 1e-3;

/// One part of a deforming object, ready to be appended: its MB triangles (ascending), rest
/// triangles in their order, affine keys and frame (whose `listed`, `first_key` and
/// `first_rest` are to be set where they land).
pub struct Part {
    /// Its MB triangles, ascending.
    pub members: Vec<u32>,
    /// Their triangles at the middle of the frame.
    pub rest: Vec<Triangle>,
    /// The affine map from the rest pose to each key.
    pub keys: Vec<AffineKey>,
    /// Its frame as measured.
    pub frame: Frame,
    /// The mean edge of its rest triangles.
    pub edge: f64,
}

/// A deforming object as the fit reads it: MB triangles `first..`, each one's triangle at the
/// middle of the frame and at each key (`keys` consecutive per triangle), and its centroid there.
struct Object {
    first: u32,
    keys: usize,
    rest: Vec<Triangle>,
    keyed: Vec<Triangle>,
    centroids: Vec<DVec3>,
}

impl Object {
    fn of<K: Fn(u32, usize) -> Option<Triangle>>(
        motion: &Motion,
        key: K,
        (first, count): (u32, u32),
        keys: usize,
    ) -> Option<Self> {
        let ids = first..first.checked_add(count)?;
        let rest: Vec<Triangle> = ids
            .clone()
            .map(|i| motion.triangle_at(i, 0.5))
            .collect::<Option<_>>()?;
        let keyed: Vec<Triangle> = ids
            .flat_map(|i| (0..keys).map(move |k| (i, k)))
            .map(|(i, k)| key(i, k))
            .collect::<Option<_>>()?;
        let centroids = rest
            .iter()
            .map(|t| (t.v[0] + t.v[1] + t.v[2]).as_dvec3() / 3.0)
            .collect();
        Some(Self {
            first,
            keys,
            rest,
            keyed,
            centroids,
        })
    }

    /// The object's own index of MB triangle `i`.
    fn local(&self, i: u32) -> usize {
        i.wrapping_sub(self.first) as usize
    }
}

/// At most the bytes [`parts_of`] holds while it fits an object of `count` MB triangles with
/// `keys` keys each: the object's mid-frame triangles, keyed triangles and centroids, two lists
/// of its members (a level of candidates and the next) and its parts' rest triangles and
/// members.
pub fn fitting_bytes(count: u32, keys: usize) -> u64 {
    let per_triangle = memory::bytes_of::<Triangle>(keys.saturating_add(2))
        .saturating_add(memory::bytes_of::<DVec3>(1))
        .saturating_add(memory::bytes_of::<u32>(3));
    per_triangle.saturating_mul(u64::from(count))
}

/// The parts of the deforming object of MB triangles `first..first + count` of `motion`, whose
/// key `k` of MB triangle `i` is `key(i, k)` (every one with `keys` keys), measured for rays
/// from within `reach`, in the order they were found.
pub fn parts_of<K: Fn(u32, usize) -> Option<Triangle>>(
    motion: &Motion,
    key: K,
    (first, count): (u32, u32),
    keys: usize,
    reach: f32,
) -> Vec<Part> {
    let Some(object) = Object::of(motion, key, (first, count), keys) else {
        return Vec::new();
    };
    let mut level = vec![(first..first.saturating_add(count)).collect::<Vec<u32>>()];
    let mut parts = Vec::new();
    let mut planned = 1usize;
    while !level.is_empty() {
        // What becomes of each candidate is decided in order; the work runs on all threads.
        let room = MAX_PARTS.saturating_sub(planned);
        let fits: Vec<Fitted> = level
            .into_par_iter()
            .enumerate()
            .map(|(k, members)| {
                let cut = k < room && members.len() >= 2 * MIN_TRIANGLES;
                fitted(motion, &object, members, cut, reach)
            })
            .collect();
        let mut next = Vec::new();
        for fit in fits {
            let splits = |len: usize| len >= 2 * MIN_TRIANGLES && planned < MAX_PARTS;
            match fit {
                Fitted::Part(p) if !splits(p.members.len()) || tight(&p) => parts.push(p),
                Fitted::Part(Part { members, .. }) | Fitted::Loose(members) => {
                    // A part that cannot be cut and holds no frame stays in the world-space
                    // grids.
                    if splits(members.len()) {
                        planned += 1;
                        next.push(members);
                    }
                }
            }
        }
        level = next
            .into_par_iter()
            .flat_map_iter(|members| {
                let (a, b) = halves(&object, members);
                [a, b]
            })
            .collect();
    }
    parts
}

/// Whether `part`'s pad is small against its triangles.
fn tight(part: &Part) -> bool {
    f64::from(part.frame.pad) <= MAX_PAD_PER_EDGE * part.edge
}

/// A candidate part, measured, or its members given back: no frame holds them, or (when it may
/// be cut) its keys alone lie too far from the fit for it to be kept.
enum Fitted {
    Part(Part),
    Loose(Vec<u32>),
}

/// `members` of `object` fitted, and measured unless `cut` (it may be cut) and its keys alone
/// lie further from the fit than a kept part's pad may.
fn fitted(motion: &Motion, object: &Object, members: Vec<u32>, cut: bool, reach: f32) -> Fitted {
    // A large part that may be cut is judged by an even sample of its triangles first.
    let stride = if cut {
        members.len().div_ceil(SAMPLED).max(1)
    } else {
        1
    };
    if stride > 1 {
        let sample: Vec<u32> = members.iter().step_by(stride).copied().collect();
        match affine_fit(object, &sample) {
            Some((_, off, edge)) if off <= MAX_PAD_PER_EDGE * edge => {}
            _ => return Fitted::Loose(members),
        }
    }
    let Some((affine, off, edge)) = affine_fit(object, &members) else {
        return Fitted::Loose(members);
    };
    if cut && off > MAX_PAD_PER_EDGE * edge {
        return Fitted::Loose(members);
    }
    let rest: Vec<Triangle> = members
        .iter()
        .filter_map(|&i| object.rest.get(object.local(i)).copied())
        .collect();
    let listed = Members::Listed {
        at: 0,
        list: &members,
    };
    match Frame::measure(motion, listed, &rest, &affine, 0, 0, reach) {
        Some(frame) => Fitted::Part(Part {
            members,
            rest,
            keys: affine,
            frame,
            edge,
        }),
        None => Fitted::Loose(members),
    }
}

/// The affine maps that fit `members` of `object` at each key, the largest distance of a key
/// vertex from its map's image of the rest vertex, and the rest triangles' mean edge.
fn affine_fit(object: &Object, members: &[u32]) -> Option<(Vec<AffineKey>, f64, f64)> {
    let rest: Vec<Triangle> = members
        .iter()
        .map(|&i| object.rest.get(object.local(i)).copied())
        .collect::<Option<_>>()?;
    let at_rest: Vec<DVec3> = rest
        .iter()
        .flat_map(|t| t.v)
        .map(|v| v.as_dvec3())
        .collect();
    let mut affine = Vec::with_capacity(object.keys);
    let mut off = 0.0f64;
    for k in 0..object.keys {
        let points: Vec<DVec3> = members
            .iter()
            .map(|&i| object.keyed.get(object.local(i) * object.keys + k))
            .collect::<Option<Vec<&Triangle>>>()?
            .into_iter()
            .flat_map(|t| t.v)
            .map(|v| v.as_dvec3())
            .collect();
        let a = fit(&at_rest, &points);
        off = at_rest
            .iter()
            .zip(&points)
            .map(|(&r, &p)| (a.apply(r) - p).abs().max_element())
            .fold(off, f64::max);
        affine.push(a);
    }
    Some((affine, off, mean_edge(&rest)))
}

/// The affine map `v -> A v + b` nearest, in least squares, to taking each of `from` to the
/// point of `to` at the same place, with `A - I` held back by a ridge of [`RIDGE`] times the
/// points' spread.
fn fit(from: &[DVec3], to: &[DVec3]) -> AffineKey {
    let n = from.len().max(1) as f64;
    let c = from.iter().copied().sum::<DVec3>() / n;
    let m = to.iter().copied().sum::<DVec3>() / n;
    let outer = |a: DVec3, b: DVec3| DMat3::from_cols(a * b.x, a * b.y, a * b.z);
    let (mut spread, mut cross) = (DMat3::ZERO, DMat3::ZERO);
    for (&f, &t) in from.iter().zip(to) {
        let x = f - c;
        spread += outer(x, x);
        cross += outer(t - m - x, x);
    }
    let trace = spread.x_axis.x + spread.y_axis.y + spread.z_axis.z;
    let ridge = DMat3::from_diagonal(DVec3::splat(RIDGE * trace + f64::MIN_POSITIVE));
    let linear = DMat3::IDENTITY + cross * (spread + ridge).inverse();
    let linear = if linear.is_finite() {
        linear
    } else {
        DMat3::IDENTITY
    };
    AffineKey {
        linear,
        shift: m - linear * c,
    }
}

/// `members` of `object` cut at the median of their rest centroids along the longest axis of
/// those centroids' box, each half ascending.
fn halves(object: &Object, members: Vec<u32>) -> (Vec<u32>, Vec<u32>) {
    let centroid = |i: u32| {
        object
            .centroids
            .get(object.local(i))
            .copied()
            .unwrap_or(DVec3::ZERO)
    };
    let (lo, hi) = members.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), &i| (lo.min(centroid(i)), hi.max(centroid(i))),
    );
    let size = hi - lo;
    let axis = if size.x >= size.y && size.x >= size.z {
        0
    } else if size.y >= size.z {
        1
    } else {
        2
    };
    let mut keyed: Vec<(f64, u32)> = members.iter().map(|&i| (centroid(i)[axis], i)).collect();
    keyed.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut lower: Vec<u32> = keyed.iter().map(|&(_, i)| i).collect();
    let mut upper = lower.split_off(lower.len() / 2);
    lower.sort_unstable();
    upper.sort_unstable();
    (lower, upper)
}

/// The mean edge length of `triangles`.
fn mean_edge(triangles: &[Triangle]) -> f64 {
    let sum: f64 = triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.v.map(|v| v.as_dvec3());
            a.distance(b) + b.distance(c) + c.distance(a)
        })
        .sum();
    sum / (3 * triangles.len().max(1)) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deforming object whose fitting would pass the build's limit is left whole in the
    /// world-space grids, and settles without an error; with room for the fitting it gets the
    /// parts it gets without a limit.
    #[test]
    fn fitting_within_the_budget_or_not_at_all() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../golden/motion_deform.toml");
        let src = crate::build::Source::read(&path).unwrap();
        let overrides = crate::build::Overrides::default();
        let roomy = src.build_within(&overrides, u64::MAX).unwrap();
        assert!(!roomy.motion.framed().is_empty());
        let whole = roomy.without_rest_poses().unwrap();
        let held = whole.bytes_held();
        let fitting: u64 = roomy
            .motion
            .deforming
            .iter()
            .map(|&(first, count)| {
                let keys = roomy.motion.triangles[first as usize].keys as usize;
                fitting_bytes(count, keys)
            })
            .sum();
        assert!(fitting > 0);
        let reach = roomy.reach().unwrap();
        let settled = |limit: u64| {
            let mut motion = whole.motion.clone();
            let budget = memory::Budget::new(limit).with(held);
            motion.settle(true, reach, budget).unwrap();
            motion
        };
        assert!(settled(held + fitting / 2).framed().is_empty());
        let ample = settled(held + 2 * fitting);
        assert!(ample.framed() == roomy.motion.framed());
    }

    /// The fit of points under an affine map is that map; flat points (a plane) fit too.
    #[test]
    fn fits_recover_affine_maps() {
        let linear = DMat3::from_cols(
            DVec3::new(1.1, 0.2, 0.0),
            DVec3::new(-0.1, 0.9, 0.3),
            DVec3::new(0.0, 0.1, 1.2),
        );
        let shift = DVec3::new(0.5, -2.0, 3.0);
        let from: Vec<DVec3> = (0..50)
            .map(|k| {
                let k = f64::from(k);
                DVec3::new((k * 0.37).sin(), (k * 0.73).cos(), (k * 1.91).sin())
            })
            .collect();
        let to: Vec<DVec3> = from.iter().map(|&p| linear * p + shift).collect();
        let fitted = fit(&from, &to);
        for (&f, &t) in from.iter().zip(&to) {
            // The ridge holds the map back by about its share of the spread.
            assert!((fitted.apply(f) - t).length() < 5e-3, "{:?}", fitted);
        }
        let flat: Vec<DVec3> = from.iter().map(|p| DVec3::new(p.x, p.y, 0.0)).collect();
        let to: Vec<DVec3> = flat.iter().map(|&p| p + shift).collect();
        let fitted = fit(&flat, &to);
        assert!(fitted.linear.is_finite());
        for (&f, &t) in flat.iter().zip(&to) {
            assert!((fitted.apply(f) - t).length() < 1e-9);
        }
    }
}
