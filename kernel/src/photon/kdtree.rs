//! A balanced kd-tree of photons built in place in the caller's slice, and its k-nearest and
//! radius queries, without an allocator.
//!
//! The tree is left-balanced: every subtree has the shape of a complete binary tree (all levels
//! full but the last, filled from the left), so its depth is `ceil(log2(n + 1))`. It is stored in
//! order: a subtree over `photons[lo..hi]` has its root at `lo + left_size(hi - lo)`, its left
//! subtree before and its right subtree after, so no index or pointer is stored and the tree is
//! the photon slice itself, permuted. Each root splits along the axis of largest extent of its
//! subtree's photons, at the photon of that rank under a total order (the coordinate along the
//! axis, then the others, then the power and direction bits), so the permutation — and every
//! query's answer — is the same on every target.

use super::Photon;
use core::cmp::Ordering;
use glam::Vec3;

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

fn key(p: &Photon, axis: usize) -> [u32; 9] {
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
    ]
}

fn compare(a: &Photon, b: &Photon, axis: usize) -> Ordering {
    key(a, axis).cmp(&key(b, axis))
}

/// The subranges `[lo, hi)` still to visit, on a fixed stack: a walk of the tree's in-order
/// layout needs at most two entries per level.
struct Ranges {
    stack: [(usize, usize); MAX_DEPTH * 2],
    top: usize,
}

impl Ranges {
    /// The whole slice of `len` photons, to visit first.
    fn new(len: usize) -> Self {
        let mut r = Self {
            stack: [(0, 0); MAX_DEPTH * 2],
            top: 0,
        };
        r.push((0, len));
        r
    }

    /// Adds a subrange; one beyond the stack (deeper than any `u32` count of photons makes) is
    /// dropped.
    fn push(&mut self, range: (usize, usize)) {
        if let Some(slot) = self.stack.get_mut(self.top) {
            *slot = range;
            self.top += 1;
        }
    }

    /// The next non-empty subrange to visit.
    fn pop(&mut self) -> Option<(usize, usize)> {
        while self.top > 0 {
            self.top -= 1;
            let (lo, hi) = self.stack[self.top];
            if hi > lo {
                return Some((lo, hi));
            }
        }
        None
    }
}

/// Builds the tree in place: permutes `photons` and sets each one's split axis. Non-finite
/// positions are not rejected here; they sort by their bits and a query never reaches them by
/// distance.
pub fn build(photons: &mut [Photon]) {
    let mut ranges = Ranges::new(photons.len());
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
        ranges.push((lo, lo + mid));
        ranges.push((lo + mid + 1, hi));
    }
}

/// A photon found by a query: its index in the tree and its squared distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Found {
    /// Index into the tree's slice.
    pub index: u32,
    /// Squared distance to the query point.
    pub dist2: f32,
}

impl Found {
    /// The total order of results: nearer first, the lower index on equal distances.
    fn before(&self, other: &Found) -> bool {
        (self.dist2, self.index) < (other.dist2, other.index)
    }
}

/// Calls `visit(index, dist2)` for every photon within `sqrt(max_dist2)` of `at` (strictly
/// closer), in the tree's order; `visit` returns the (possibly shrunk) squared radius to go on
/// with.
pub fn within(
    photons: &[Photon],
    at: Vec3,
    max_dist2: f32,
    mut visit: impl FnMut(u32, f32) -> f32,
) {
    let mut radius2 = max_dist2;
    let mut ranges = Ranges::new(photons.len());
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
            ranges.push(far);
        }
        ranges.push(near);
    }
}

/// The `out.len()` (at most) nearest photons to `at` within `sqrt(max_dist2)`, nearest first,
/// ties to the lower index, in `out`; returns how many were found. The candidates are kept in a
/// max-heap in `out` (the farthest on top, which bounds the search once `out` is full) and sorted
/// at the end.
pub fn nearest(photons: &[Photon], at: Vec3, max_dist2: f32, out: &mut [Found]) -> usize {
    let k = out.len();
    if k == 0 {
        return 0;
    }
    let mut len = 0usize;
    within(photons, at, max_dist2, |index, dist2| {
        let f = Found { index, dist2 };
        if len < k {
            // Sift up.
            let mut i = len;
            out[i] = f;
            len += 1;
            while i > 0 {
                let parent = (i - 1) / 2;
                if out[parent].before(&out[i]) {
                    out.swap(parent, i);
                    i = parent;
                } else {
                    break;
                }
            }
        } else if f.before(&out[0]) {
            // Replace the farthest and sift down.
            out[0] = f;
            let mut i = 0;
            loop {
                let (l, r) = (2 * i + 1, 2 * i + 2);
                let mut top = i;
                if l < k && out[top].before(&out[l]) {
                    top = l;
                }
                if r < k && out[top].before(&out[r]) {
                    top = r;
                }
                if top == i {
                    break;
                }
                out.swap(i, top);
                i = top;
            }
        }
        if len == k {
            // Photons as far as the farthest kept may still enter with a lower index.
            libm::nextafterf(out[0].dist2, f32::INFINITY).min(max_dist2)
        } else {
            max_dist2
        }
    });
    out[..len].sort_unstable_by(|a, b| {
        if a.before(b) {
            Ordering::Less
        } else if b.before(a) {
            Ordering::Greater
        } else {
            Ordering::Equal
        }
    });
    len
}
