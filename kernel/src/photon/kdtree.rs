//! A balanced kd-tree of photons built in place in the caller's slice, and its k-nearest and
//! radius queries, without an allocator.
//!
//! The tree is left-balanced: every subtree has the shape of a complete binary tree (all levels
//! full but the last, filled from the left), so its depth is `ceil(log2(n + 1))`. It is stored in
//! order: a subtree over `photons[lo..hi]` has its root at `lo + left_size(hi - lo)`, its left
//! subtree before and its right subtree after, so no index or pointer is stored and the tree is
//! the photon slice itself, permuted. Each root splits along the axis of largest extent of its
//! subtree's photons, at the photon of that rank under a total order (the coordinate along the
//! axis, then the others, then the power, direction and normal bits), so the permutation — and every
//! query's answer — is the same on every target.

use super::Photon;
use core::cmp::Ordering;
use glam::Vec3;
use heapless::binary_heap::{BinaryHeap, Max};

/// The deepest tree a query can walk: enough for any `u32` count of photons.
pub const MAX_DEPTH: usize = 40;

/// The size of the left subtree of a left-balanced tree of `n` nodes.
pub const fn left_size(n: usize) -> usize {
    let n = n as u64;
    if n <= 1 {
        return 0;
    }
    // Levels full above the last: `full` nodes; the last level holds `n - full`.
    let mut full_levels = 0u32;
    while full_levels < 63 && (1u64 << (full_levels + 1)) - 1 <= n {
        full_levels += 1;
    }
    let full = (1u64 << full_levels) - 1;
    let last = n - full;
    // The left subtree has the full levels' half, and the last level's left half at most.
    let half_last_capacity = 1u64 << (full_levels - 1);
    let left_full = (full - 1) / 2;
    let left = left_full
        + if last < half_last_capacity {
            last
        } else {
            half_last_capacity
        };
    left as usize
}

fn key(p: &Photon, axis: usize) -> [u32; 10] {
    let a = p.position.to_array();
    let order = [axis, (axis + 1) % 3, (axis + 2) % 3];
    let total = |v: f32| {
        // `f32::total_cmp`'s order, as an unsigned key.
        let b = v.to_bits();
        if b >> 31 == 1 { !b } else { b | 1 << 31 }
    };
    [
        total(a[order[0]]),
        total(a[order[1]]),
        total(a[order[2]]),
        p.power.x.to_bits(),
        p.power.y.to_bits(),
        p.power.z.to_bits(),
        p.incoming.x.to_bits(),
        p.incoming.y.to_bits(),
        p.incoming.z.to_bits(),
        u32::from_be_bytes([0, p.normal[0], p.normal[1], p.normal[2]]),
    ]
}

fn compare(a: &Photon, b: &Photon, axis: usize) -> Ordering {
    key(a, axis).cmp(&key(b, axis))
}

/// The most subranges a walk keeps waiting: a depth-first walk of a tree of depth `d` holds at
/// most `d + 1` (one sibling per level and the current range), and no slice is deeper than
/// `usize::BITS` levels, so a walk of this crate's trees never fills it.
const RANGES: usize = MAX_DEPTH * 2;

/// The subranges `[lo, hi)` still to visit, on a fixed stack of `N`.
struct Ranges<const N: usize> {
    stack: heapless::Vec<(usize, usize), N>,
}

impl<const N: usize> Ranges<N> {
    /// The whole slice of `len` photons, to visit first.
    fn new(len: usize) -> Self {
        let mut r = Self {
            stack: heapless::Vec::new(),
        };
        // An empty stack of any capacity above zero takes one range; with none, nothing is walked.
        let _ = r.push((0, len));
        r
    }

    /// Adds a subrange, or hands it back when the stack is full.
    fn push(&mut self, range: (usize, usize)) -> Result<(), (usize, usize)> {
        self.stack.push(range)
    }

    /// The next non-empty subrange to visit.
    fn pop(&mut self) -> Option<(usize, usize)> {
        while let Some((lo, hi)) = self.stack.pop() {
            if hi > lo {
                return Some((lo, hi));
            }
        }
        None
    }
}

/// Why a tree could not be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum KdTreeError {
    /// The tree is deeper than the build's fixed stack can walk (no slice of photons is).
    TooDeep,
}

impl core::fmt::Display for KdTreeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::TooDeep => write!(f, "the photon kd-tree is deeper than its build can walk"),
        }
    }
}

impl core::error::Error for KdTreeError {}

/// Builds the tree in place: permutes `photons` and sets each one's split axis. Non-finite
/// positions are not rejected here; they sort by their bits and a query never reaches them by
/// distance. [`KdTreeError::TooDeep`] cannot happen for a slice in memory: a walk holds one
/// subrange per level, and no slice is deeper than `usize::BITS` levels.
pub fn build(photons: &mut [Photon]) -> Result<(), KdTreeError> {
    build_with::<RANGES>(photons)
}

/// [`build`] with a stack of `N` subranges.
fn build_with<const N: usize>(photons: &mut [Photon]) -> Result<(), KdTreeError> {
    let mut ranges = Ranges::<N>::new(photons.len());
    while let Some((lo, hi)) = ranges.pop() {
        let range = &mut photons[lo..hi];
        let (mut min, mut max) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
        for p in range.iter() {
            if p.position.is_finite() {
                min = min.min(p.position);
                max = max.max(p.position);
            }
        }
        let extent = (max - min).max(Vec3::ZERO);
        let axis = if extent.x >= extent.y && extent.x >= extent.z {
            0
        } else if extent.y >= extent.z {
            1
        } else {
            2
        };
        let mid = left_size(hi - lo);
        range.select_nth_unstable_by(mid, |a, b| compare(a, b, axis));
        range[mid].axis = axis as u8;
        ranges
            .push((lo, lo + mid))
            .and_then(|()| ranges.push((lo + mid + 1, hi)))
            .map_err(|_| KdTreeError::TooDeep)?;
    }
    Ok(())
}

/// A photon found by a query: its index in the tree and its squared distance. Found photons are
/// ordered nearer first, the lower index on equal distances.
#[derive(Clone, Copy, Debug)]
pub struct Found {
    /// Index into the tree's slice.
    pub index: u32,
    /// Squared distance to the query point.
    pub dist2: f32,
}

impl Ord for Found {
    fn cmp(&self, other: &Self) -> Ordering {
        // A query finds only distances below its radius: never NaN, never -0.
        self.dist2
            .total_cmp(&other.dist2)
            .then(self.index.cmp(&other.index))
    }
}

impl PartialOrd for Found {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl PartialEq for Found {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Found {}

/// Calls `visit(index, dist2)` for every photon within `sqrt(max_dist2)` of `at` (strictly
/// closer), in the tree's order; `visit` returns the (possibly shrunk) squared radius to go on
/// with.
pub fn within(
    photons: &[Photon],
    at: Vec3,
    max_dist2: f32,
    mut visit: impl FnMut(u32, f32) -> f32,
) {
    within_with::<RANGES>(photons, at, max_dist2, &mut visit);
}

/// [`within`] with a stack of `N` subranges: a subrange that does not fit is visited photon by
/// photon, so the answer is the same, only slower.
fn within_with<const N: usize>(
    photons: &[Photon],
    at: Vec3,
    max_dist2: f32,
    visit: &mut impl FnMut(u32, f32) -> f32,
) {
    let mut radius2 = max_dist2;
    let mut ranges = Ranges::<N>::new(photons.len());
    // A subrange visited photon by photon, for a stack that cannot hold it.
    let scan =
        |(lo, hi): (usize, usize), radius2: &mut f32, visit: &mut dyn FnMut(u32, f32) -> f32| {
            for (p, i) in photons.get(lo..hi).unwrap_or(&[]).iter().zip(lo..) {
                let d2 = (p.position - at).length_squared();
                if d2 < *radius2 {
                    *radius2 = visit(i as u32, d2);
                }
            }
        };
    if N == 0 {
        scan((0, photons.len()), &mut radius2, visit);
        return;
    }
    while let Some((lo, hi)) = ranges.pop() {
        let mid = lo + left_size(hi - lo);
        let Some(p) = photons.get(mid) else {
            continue;
        };
        let d2 = (p.position - at).length_squared();
        if d2 < radius2 {
            radius2 = visit(mid as u32, d2);
        }
        let axis = usize::from(p.axis.min(2));
        let delta = at[axis] - p.position[axis];
        let (near, far) = if delta <= 0.0 {
            ((lo, mid), (mid + 1, hi))
        } else {
            ((mid + 1, hi), (lo, mid))
        };
        // The far side first on the stack, so the near side is walked first; the far side is
        // walked only if the splitting plane is within the radius (a NaN coordinate cannot
        // prune).
        if !(delta * delta >= radius2) {
            if let Err(far) = ranges.push(far) {
                scan(far, &mut radius2, visit);
            }
        }
        if let Err(near) = ranges.push(near) {
            scan(near, &mut radius2, visit);
        }
    }
}

/// The `k` (at most, and at most `N`) nearest photons to `at` within `sqrt(max_dist2)`, nearest
/// first, ties to the lower index. The candidates are kept in a max-heap (the farthest on top,
/// which bounds the search once it holds `k`) and sorted at the end.
pub fn nearest<const N: usize>(
    photons: &[Photon],
    at: Vec3,
    max_dist2: f32,
    k: usize,
) -> heapless::Vec<Found, N> {
    nearest_where(photons, at, max_dist2, k, |_| true)
}

/// [`nearest`] among the photons that `keep` accepts: the others are passed over as if absent.
pub fn nearest_where<const N: usize>(
    photons: &[Photon],
    at: Vec3,
    max_dist2: f32,
    k: usize,
    keep: impl Fn(&Photon) -> bool,
) -> heapless::Vec<Found, N> {
    let k = k.min(N);
    let mut heap = BinaryHeap::<Found, Max, N>::new();
    if k == 0 {
        return heap.into_vec();
    }
    within(photons, at, max_dist2, |index, dist2| {
        let f = Found { index, dist2 };
        // A photon `keep` refuses leaves the heap, and so the radius, as they were.
        if photons.get(index as usize).is_some_and(&keep) {
            if heap.len() < k {
                // Below `k <= N`: the push cannot fail.
                let _ = heap.push(f);
            } else if let Some(mut farthest) = heap.peek_mut() {
                if f < *farthest {
                    *farthest = f;
                }
            }
        }
        match heap.peek() {
            // Photons as far as the farthest kept may still enter with a lower index.
            Some(farthest) if heap.len() == k => {
                libm::nextafterf(farthest.dist2, f32::INFINITY).min(max_dist2)
            }
            _ => max_dist2,
        }
    });
    let mut found = heap.into_vec();
    found.sort_unstable();
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cloud(n: u32) -> [Photon; 64] {
        let mut photons = [Photon::ZERO; 64];
        for (p, i) in photons.iter_mut().zip(0..n) {
            let f = i as f32;
            p.position = Vec3::new(libm::sinf(f * 1.7), libm::cosf(f * 0.3), f * 0.05);
        }
        photons
    }

    /// A stack too small for the tree is an error of the build, never a half-built tree.
    #[test]
    fn a_build_deeper_than_its_stack_is_refused() {
        let mut photons = cloud(64);
        assert_eq!(build_with::<3>(&mut photons), Err(KdTreeError::TooDeep));
        assert_eq!(build_with::<RANGES>(&mut photons), Ok(()));
    }

    /// A query whose stack overflows visits the rest photon by photon: the same photons.
    #[test]
    fn a_query_beyond_its_stack_finds_the_same_photons() {
        let mut photons = cloud(64);
        build(&mut photons).unwrap();
        for q in 0..20 {
            let at = Vec3::new(q as f32 * 0.1 - 1.0, 0.2, q as f32 * 0.15);
            let collect = |small: bool| {
                let mut seen = [false; 64];
                let mut mark = |i: u32, _| {
                    seen[i as usize] = true;
                    0.5
                };
                if small {
                    within_with::<2>(&photons, at, 0.5, &mut mark);
                } else {
                    within(&photons, at, 0.5, &mut mark);
                }
                seen
            };
            assert_eq!(collect(true), collect(false));
            let mut none = [false; 64];
            within_with::<0>(&photons, at, 0.5, &mut |i, _| {
                none[i as usize] = true;
                0.5
            });
            assert_eq!(none, collect(false));
        }
    }
}
