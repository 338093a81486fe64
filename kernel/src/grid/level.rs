//! One level of the grid: its box, its resolution and the geometry of its cells.
//!
//! ## The resolution rule
//! Cleary and Wyvill ("Analysis of an algorithm for fast ray tracing using uniform space
//! subdivision", The Visual Computer 1988) show that the cost of a uniform grid is lowest when the
//! number of cells grows linearly with the number of objects. Ize, Shirley and Parker ("Grid
//! Creation Strategies for Efficient Ray Tracing", IEEE RT 2007) measure the constant for root and
//! nested grids. With `n` triangles in a box of extents `E` and a density `lambda` (cells per
//! triangle), cubic cells of side `s = cbrt(E.x E.y E.z / (lambda n))` give `round(E_i / s)` cells
//! along axis `i`. Axes of zero extent (a flat scene) get one cell, and the rule runs over the
//! remaining axes with the matching root (square root for a plane, the length itself for a line).
//!
//! ## Padding
//! Cells are filled as if they were larger by [`GridLevel::pad`] on every side: `1e-3` of the
//! cell's largest side plus `2^-18` of the largest coordinate of the level's box, plus `2^-20` of
//! the reach of the rays it serves ([`GridParams::reach`](super::GridParams::reach)), at most a
//! quarter of a cell. The watertight
//! test and the walk round a ray's points at the scale of its origin and of the coordinates (a
//! few units in the last place, about `2^-22` relative, of each): the walk trusts its choice of
//! cells when `16` units in the last place of both, `2^-20` of their sum, fit in the padding, so
//! that a triangle hit anywhere in a cell, as the walk computes cells, is listed in it, and tests
//! every cell of the level otherwise. A level has no more cells along an axis than four times that
//! share of the coordinates fits in its extent: a scene far from the origin, small against its
//! coordinates, gets coarser cells rather than every triangle listed in ever more of them.

use crate::aabb::Aabb;
use crate::overlap::CellBound;
use crate::primitives::CellTest;
use crate::triangle::Triangle;
use glam::Vec3;

/// The share of a level's largest coordinate magnitude in its padding, `2^-18`.
const COORDINATE_SHARE: f32 = 1.0 / 262_144.0;

/// The most cells any one level may have.
pub const MAX_LEVEL_CELLS: u64 = 1 << 24;

/// One grid level.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridLevel {
    /// The box the cells divide.
    pub bounds: Aabb,
    /// Cells per axis, each at least 1.
    pub res: [u32; 3],
    /// The index of this level's first cell in the cell slice.
    pub first_cell: u32,
    /// The side of a cell per axis.
    pub cell: Vec3,
    /// `1 / cell`, or 0 on an axis of zero extent.
    pub inv_cell: Vec3,
    /// The margin by which cells are enlarged when filled.
    pub pad: f32,
}

impl GridLevel {
    /// An empty placeholder, for initializing storage.
    pub const EMPTY: Self = Self {
        bounds: Aabb::new(Vec3::ZERO, Vec3::ZERO),
        res: [1; 3],
        first_cell: 0,
        cell: Vec3::ZERO,
        inv_cell: Vec3::ZERO,
        pad: 0.0,
    };

    /// The level over `bounds` for `n` triangles at `density` cells per triangle, at most
    /// `max_res` cells per axis and [`MAX_LEVEL_CELLS`] in all, padded for rays from origins
    /// within `reach` in every coordinate.
    pub fn new(
        bounds: Aabb,
        n: u32,
        density: f32,
        max_res: u32,
        first_cell: u32,
        reach: f32,
    ) -> Self {
        let extent = bounds.extent().max(Vec3::ZERO);
        let magnitude = bounds.min.abs().max(bounds.max.abs()).max_element();
        // Cells at least four times the coordinates' share of the padding: past that, far from
        // the origin, every triangle would be listed in ever more cells, and the nested levels
        // of those cells in ever more again.
        let finest = magnitude * COORDINATE_SHARE * 4.0;
        let res = resolution(bounds.extent(), n, density, max_res);
        let res: [u32; 3] = core::array::from_fn(|a| {
            let cells = extent[a] / finest;
            if cells < res[a] as f32 {
                (cells as u32).max(1)
            } else {
                res[a]
            }
        });
        let r = Vec3::new(res[0] as f32, res[1] as f32, res[2] as f32);
        let cell = extent / r;
        let inv_cell = Vec3::select(cell.cmpgt(Vec3::ZERO), Vec3::ONE / cell, Vec3::ZERO);
        // The reach's share stops at a quarter of a cell, where every triangle would be listed
        // in ever more cells: rays from further away test the whole level instead.
        let far = (reach.abs() * (1.0 / 1_048_576.0)).min(cell.max_element() * 0.25);
        let pad = cell.max_element() * 1e-3 + magnitude * COORDINATE_SHARE + far;
        Self {
            bounds,
            res,
            first_cell,
            cell,
            inv_cell,
            pad,
        }
    }

    /// The number of cells.
    pub fn cell_count(&self) -> u32 {
        self.res[0]
            .saturating_mul(self.res[1])
            .saturating_mul(self.res[2])
    }

    /// The cell index along `axis` of coordinate `x`, clamped into the grid.
    #[inline]
    pub fn index(&self, axis: usize, x: f32) -> u32 {
        let f = (x - self.bounds.min[axis]) * self.inv_cell[axis];
        if !(f > 0.0) {
            return 0;
        }
        // `as` saturates; clamp to the last cell.
        (f as u32).min(self.res[axis].saturating_sub(1))
    }

    /// The coordinate of the boundary below cell `i` along `axis` (`i == res` gives the top).
    #[inline]
    pub fn boundary(&self, axis: usize, i: u32) -> f32 {
        if i >= self.res[axis] {
            self.bounds.max[axis]
        } else {
            self.bounds.min[axis] + self.cell[axis] * i as f32
        }
    }

    /// The global index of cell `(x, y, z)`.
    #[inline]
    pub fn cell_index(&self, i: [u32; 3]) -> usize {
        self.first_cell as usize
            + i[0] as usize
            + self.res[0] as usize * (i[1] as usize + self.res[1] as usize * i[2] as usize)
    }

    /// The unpadded box of cell `(x, y, z)`.
    pub fn cell_box(&self, i: [u32; 3]) -> Aabb {
        let lo = Vec3::new(
            self.boundary(0, i[0]),
            self.boundary(1, i[1]),
            self.boundary(2, i[2]),
        );
        let hi = Vec3::new(
            self.boundary(0, i[0] + 1),
            self.boundary(1, i[1] + 1),
            self.boundary(2, i[2] + 1),
        );
        Aabb::new(lo, hi)
    }

    /// The range of cells `[lo, hi]` (inclusive) that the padded bounding box of `tri` reaches.
    pub fn cell_range(&self, tri: &Triangle) -> ([u32; 3], [u32; 3]) {
        self.box_range(&Aabb::new(
            tri.v[0].min(tri.v[1]).min(tri.v[2]),
            tri.v[0].max(tri.v[1]).max(tri.v[2]),
        ))
    }

    /// The range of cells `[lo, hi]` (inclusive) that the box `b`, padded, reaches.
    #[inline]
    pub fn box_range(&self, b: &Aabb) -> ([u32; 3], [u32; 3]) {
        let lo = b.min - Vec3::splat(self.pad);
        let hi = b.max + Vec3::splat(self.pad);
        let mut a = [0; 3];
        let mut b = [0; 3];
        for axis in 0..3 {
            a[axis] = self.index(axis, lo[axis]);
            b[axis] = self.index(axis, hi[axis]);
        }
        (a, b)
    }

    /// Calls `f` with every cell that lists `tri`, in row-major order: the cells of the
    /// triangle's padded cell range that the triangle meets once padded — or, when that range is
    /// a single cell, that cell without further test, and when it is one cell across on two
    /// axes, each of its cells without test (see [`GridLevel::for_each_listed_at`]). Both build
    /// passes list triangles by this one rule.
    #[inline]
    pub fn for_each_listed_cell(&self, tri: &Triangle, f: impl FnMut([u32; 3])) {
        let bounds = Aabb::new(
            tri.v[0].min(tri.v[1]).min(tri.v[2]),
            tri.v[0].max(tri.v[1]).max(tri.v[2]),
        );
        self.for_each_listed(
            &bounds,
            true,
            |cells| crate::overlap::TriangleScreen::new(&tri.v, &cells),
            f,
        );
    }

    /// Calls `f` with every cell that lists a primitive of box `bounds` which the test that
    /// `prepare` makes for the level's cells ([`GridLevel::cell_bound`]) says meets a given box
    /// (centre, half-extent), by the rule of [`GridLevel::for_each_listed_cell`]: `prepare` is
    /// called only for a range of more than one cell that the shortcut for `connected`
    /// primitives does not list.
    #[inline]
    pub fn for_each_listed<T: CellTest>(
        &self,
        bounds: &Aabb,
        connected: bool,
        prepare: impl FnOnce(CellBound) -> T,
        mut f: impl FnMut([u32; 3]),
    ) {
        self.for_each_listed_at(bounds, connected, prepare, |i, _| f(i));
    }

    /// [`GridLevel::for_each_listed`], with each cell's place in the range (row-major, from 0).
    ///
    /// A `connected` primitive is one connected set whose tight box is `bounds`
    /// ([`Listing::CONNECTED`](crate::primitives::Listing::CONNECTED)). Where its range is one
    /// cell across on two axes and its box lies within the padded level, it meets every cell of
    /// the range, which is listed without test: along those two axes the whole primitive lies
    /// within the cell's padded slab (the padding is over sixteen times the rounding of
    /// [`GridLevel::index`] and of the boundaries), and along the third, reaching from the first
    /// cell's slab to the last, it crosses each slab in between. At worst a rounded index lists
    /// it in a cell it misses by a few units in the last place of the level's coordinates, which
    /// changes no hit.
    #[inline(always)]
    pub fn for_each_listed_at<T: CellTest>(
        &self,
        bounds: &Aabb,
        connected: bool,
        prepare: impl FnOnce(CellBound) -> T,
        mut f: impl FnMut([u32; 3], u32),
    ) {
        let (lo, hi, slab) = match self.listing(bounds, connected) {
            Listed::One(i) => return f(i, 0),
            Listed::Along { from, axis, last } => {
                let mut i = from;
                for (at, k) in (from[axis]..=last).enumerate() {
                    i[axis] = k;
                    f(i, at as u32);
                }
                return;
            }
            Listed::Tested { lo, hi, slab } => (lo, hi, slab),
        };
        let overlaps = prepare(CellBound {
            slab,
            ..self.cell_bound()
        });
        let pad = Vec3::splat(self.pad);
        let mut at = 0u32;
        for z in lo[2]..=hi[2] {
            let (z0, z1) = (self.boundary(2, z), self.boundary(2, z + 1));
            for y in lo[1]..=hi[1] {
                let (y0, y1) = (self.boundary(1, y), self.boundary(1, y + 1));
                for x in lo[0]..=hi[0] {
                    let (x0, x1) = (self.boundary(0, x), self.boundary(0, x + 1));
                    let centre = Vec3::new(x0 + x1, y0 + y1, z0 + z1) * 0.5;
                    let half = Vec3::new(x1 - x0, y1 - y0, z1 - z0) * 0.5 + pad;
                    if overlaps.meets(centre, half) {
                        f([x, y, z], at);
                    }
                    at = at.wrapping_add(1);
                }
            }
        }
    }

    /// How [`GridLevel::for_each_listed_at`] lists a primitive of box `bounds`. One copy on a
    /// firmware, shared by every listing loop.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline(never))]
    fn listing(&self, bounds: &Aabb, connected: bool) -> Listed {
        let (lo, hi) = self.box_range(bounds);
        if lo == hi {
            return Listed::One(lo);
        }
        let padded = self.padded_bounds();
        let inside = padded.contains(bounds.min) && padded.contains(bounds.max);
        let single = [0, 1, 2].map(|a| lo[a] == hi[a]);
        if connected && inside && single.iter().filter(|&&s| s).count() == 2 {
            let axis = single.iter().position(|&s| !s).unwrap_or(0);
            return Listed::Along {
                from: lo,
                axis,
                last: hi[axis],
            };
        }
        // Along an axis the range is one cell across, each cell's padded slab holds the box.
        let slab = (0..3).find(|&a| inside && single[a]);
        Listed::Tested { lo, hi, slab }
    }

    /// Calls `f` with the cells of the range of box `bounds` whose places in it
    /// ([`GridLevel::for_each_listed_at`]) are the set bits of `places`, in row-major order.
    #[inline]
    pub fn for_each_placed(&self, bounds: &Aabb, places: u32, mut f: impl FnMut([u32; 3])) {
        let (lo, hi) = self.box_range(bounds);
        let mut at = 0u32;
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                for x in lo[0]..=hi[0] {
                    if at >= u32::BITS || places >> at == 0 {
                        return;
                    }
                    if places >> at & 1 == 1 {
                        f([x, y, z]);
                    }
                    at += 1;
                }
            }
        }
    }

    /// A bound on the padded boxes of the cells, as [`GridLevel::for_each_listed_at`] computes
    /// them from their boundaries: each of those, rounded at most a few units in the last place
    /// of the level's largest coordinate `m`, lies within `m 2^-21` of where the cell side puts
    /// it, so a cell's half-extent is at most half a side, the padding and that.
    #[inline]
    pub fn cell_bound(&self) -> CellBound {
        let magnitude = self
            .bounds
            .min
            .abs()
            .max(self.bounds.max.abs())
            .max_element();
        let half = self.cell * 0.5 + Vec3::splat(self.pad + magnitude * (1.0 / 2_097_152.0));
        CellBound {
            half,
            reach: magnitude + half.max_element(),
            slab: None,
        }
    }

    /// The box in which rays are walked: the bounds grown by the padding.
    pub fn padded_bounds(&self) -> Aabb {
        Aabb::new(
            self.bounds.min - Vec3::splat(self.pad),
            self.bounds.max + Vec3::splat(self.pad),
        )
    }
}

/// How a level lists a primitive ([`GridLevel::for_each_listed_at`]).
enum Listed {
    /// In the one cell of its range.
    One([u32; 3]),
    /// In every cell of its range, which runs along `axis` from cell `from` to index `last`.
    Along {
        from: [u32; 3],
        axis: usize,
        last: u32,
    },
    /// In the cells of the range `lo..=hi` that the test says it meets, prepared for cells whose
    /// slabs along `slab` hold the primitive ([`CellBound::slab`]).
    Tested {
        lo: [u32; 3],
        hi: [u32; 3],
        slab: Option<usize>,
    },
}

/// Cells per axis by the cube-root rule (see the module documentation).
pub fn resolution(extent: Vec3, n: u32, density: f32, max_res: u32) -> [u32; 3] {
    let max_res = max_res.max(1);
    let largest = extent.max_element();
    if !(largest > 0.0) || !extent.is_finite() {
        return [1; 3];
    }
    // Axes thinner than a millionth of the largest count as flat.
    let live = extent.cmpgt(Vec3::splat(largest * 1e-6));
    let dims = [live.x, live.y, live.z].iter().filter(|&&l| l).count() as f32;
    let volume = (0..3)
        .filter(|&a| live.test(a))
        .fold(1.0f64, |v, a| v * f64::from(extent[a]));
    let target = f64::from((density * n as f32).max(1.0));
    let side = libm::pow(volume / target, 1.0 / f64::from(dims)) as f32;
    let mut res = [1u32; 3];
    for (a, r) in res.iter_mut().enumerate() {
        if live.test(a) && side > 0.0 {
            let cells = libm::roundf(extent[a] / side);
            *r = if cells.is_finite() {
                (cells as u32).clamp(1, max_res)
            } else {
                max_res
            };
        }
    }
    // Keep the level within MAX_LEVEL_CELLS by shrinking every axis alike.
    while u64::from(res[0]) * u64::from(res[1]) * u64::from(res[2]) > MAX_LEVEL_CELLS {
        for r in res.iter_mut() {
            *r = (*r / 2).max(1);
        }
    }
    res
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_coarsen_far_from_the_origin() {
        let near = Aabb::new(Vec3::ZERO, Vec3::splat(6.0));
        let level = GridLevel::new(near, 6000, 1.0, 256, 0, 0.0);
        assert_eq!(level.res, resolution(near.extent(), 6000, 1.0, 256));
        // A million units out, the coordinates' share of the padding is about 15 units: one
        // cell across a box of 6.
        let far = Aabb::new(Vec3::splat(1e6), Vec3::splat(1e6 + 6.0));
        let level = GridLevel::new(far, 6000, 1.0, 256, 0, 0.0);
        assert_eq!(level.res, [1, 1, 1]);
        // Ten thousand out, a share of 0.15: 40 cells at most, against the rule's 18.
        let mid = Aabb::new(Vec3::splat(1e4), Vec3::splat(1e4 + 6.0));
        let level = GridLevel::new(mid, 6000, 1.0, 256, 0, 0.0);
        assert_eq!(level.res, resolution(mid.extent(), 6000, 1.0, 256));
        let level = GridLevel::new(mid, 600_000, 1.0, 256, 0, 0.0);
        assert!(level.res.iter().all(|&r| r <= 40), "{:?}", level.res);
        assert!(level.pad * 4.0 <= level.cell.min_element() * 1.01);
    }

    #[test]
    fn cube_root_rule() {
        // 1000 triangles at density 1 in a unit cube: 10 cells per axis.
        assert_eq!(resolution(Vec3::ONE, 1000, 1.0, 256), [10, 10, 10]);
        // Twice as long on x: twice the cells there, the same cell side.
        let r = resolution(Vec3::new(2.0, 1.0, 1.0), 2000, 1.0, 256);
        assert_eq!(r, [20, 10, 10]);
        // A flat scene: square-root rule over the plane.
        assert_eq!(
            resolution(Vec3::new(1.0, 0.0, 1.0), 100, 1.0, 256),
            [10, 1, 10]
        );
        // Capped per axis.
        assert_eq!(resolution(Vec3::ONE, 1 << 30, 1.0, 64), [64, 64, 64]);
        // Degenerate boxes.
        assert_eq!(resolution(Vec3::ZERO, 10, 1.0, 64), [1, 1, 1]);
        assert_eq!(resolution(Vec3::NAN, 10, 1.0, 64), [1, 1, 1]);
    }

    #[test]
    fn indices_clamp() {
        let l = GridLevel::new(Aabb::new(Vec3::ZERO, Vec3::ONE), 1000, 1.0, 256, 0, 0.0);
        assert_eq!(l.index(0, -5.0), 0);
        assert_eq!(l.index(0, 0.55), 5);
        assert_eq!(l.index(0, 1.0), 9);
        assert_eq!(l.index(0, f32::NAN), 0);
        assert_eq!(l.index(0, f32::INFINITY), 9);
        assert_eq!(l.boundary(0, 10), 1.0);
    }

    /// A level over a box at any scale and offset, for up to a few thousand triangles.
    fn any_level() -> impl proptest::strategy::Strategy<Value = GridLevel> {
        use proptest::prelude::*;
        (
            prop::array::uniform3(-1.0f32..1.0),
            prop::array::uniform3(0.0f32..1.0),
            -60i32..60,
            prop::array::uniform3(-1e6f32..1e6),
            any::<bool>(),
            1u32..4000,
            0.0f32..1e4,
        )
            .prop_map(|(lo, size, e, shift, shifted, n, reach)| {
                let s = libm::scalbnf(1.0, e);
                let shift = Vec3::from(shift) * if shifted { 1.0 } else { 0.0 };
                let lo = Vec3::from(lo) * s + shift;
                let hi = lo + Vec3::from(size) * s;
                GridLevel::new(Aabb::new(lo, hi), n, 1.0, 64, 0, reach)
            })
    }

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config::with_cases(1024))]

        /// Each cell's padded box, from the boundaries the fill computes, lies within its centre
        /// (as the fill computes it) plus or minus the level's cell bound, and that centre within
        /// the bound's reach.
        #[test]
        fn every_cell_lies_within_the_cell_bound(level in any_level()) {
            let bound = level.cell_bound();
            let pad = f64::from(level.pad);
            for a in 0..3 {
                for i in 0..level.res[a] {
                    let (x0, x1) = (level.boundary(a, i), level.boundary(a, i + 1));
                    let centre = Vec3::splat(x0 + x1) * 0.5;
                    let (c, h) = (f64::from(centre.x), f64::from(bound.half[a]));
                    proptest::prop_assert!(f64::from(x0) - pad >= c - h, "{level:?} {a} {i}");
                    proptest::prop_assert!(f64::from(x1) + pad <= c + h, "{level:?} {a} {i}");
                    proptest::prop_assert!(c.abs() <= f64::from(bound.reach), "{level:?} {a} {i}");
                }
            }
        }

        /// A triangle is listed in every cell whose padded box holds a point of it: a vertex, a
        /// point of an edge or one inside.
        #[test]
        fn a_triangle_is_listed_where_its_points_are(
            level in any_level(),
            v in proptest::array::uniform3(proptest::array::uniform3(0.0f32..1.0)),
            points in proptest::collection::vec((0.0f32..=1.0, 0.0f32..=1.0), 1..24),
        ) {
            let (lo, extent) = (level.bounds.min, level.bounds.extent());
            let v = v.map(|p| lo + Vec3::from(p) * extent);
            let tri = Triangle::new(v[0], v[1], v[2]);
            let mut listed = heapless::Vec::<[u32; 3], 512>::new();
            let mut fits = true;
            level.for_each_listed_cell(&tri, |i| fits &= listed.push(i).is_ok());
            proptest::prop_assume!(fits);
            let corners = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (0.5, 0.0), (0.0, 0.5), (0.5, 0.5)];
            for (a, b) in points.into_iter().chain(corners) {
                let (a, b) = (a, b * (1.0 - a));
                let p = v[0] + (v[1] - v[0]) * a + (v[2] - v[0]) * b;
                let (cl, ch) = level.cell_range(&Triangle::new(p, p, p));
                for x in cl[0]..=ch[0] {
                    for y in cl[1]..=ch[1] {
                        for z in cl[2]..=ch[2] {
                            let i = [x, y, z];
                            let cell = level.cell_box(i);
                            let pad = Vec3::splat(level.pad);
                            let inside = p.cmpge(cell.min - pad).all() && p.cmple(cell.max + pad).all();
                            let in_range = {
                                let (tl, th) = level.cell_range(&tri);
                                (0..3).all(|k| tl[k] <= i[k] && i[k] <= th[k])
                            };
                            if inside && in_range {
                                proptest::prop_assert!(listed.contains(&i), "{level:?} {v:?} {p} {i:?}");
                            }
                        }
                    }
                }
            }
        }
    }

    proptest::proptest! {
        // Most levels pad their cells by a tiny fraction of a side; some by up to a quarter, and
        // then many of these triangles reach a second cell across and are set aside.
        #![proptest_config(proptest::test_runner::Config {
            cases: 1024,
            max_global_rejects: 1 << 16,
            ..proptest::test_runner::Config::default()
        })]

        /// A triangle whose range is one cell across on two axes meets each of its cells (in
        /// `f64`, once the padded cell grows by `2^-20` of the level's largest coordinate), so
        /// that listing them all without test lists none that the test leaves out but near ties.
        #[test]
        fn a_range_one_cell_across_on_two_axes_meets_each_cell(
            level in any_level(),
            long in 0..3usize,
            cell in proptest::array::uniform2(0.0f32..1.0),
            v in proptest::array::uniform3(proptest::array::uniform3(0.0f32..1.0)),
        ) {
            // The two short axes inside one cell of the level, the long one anywhere in it.
            let (lo, extent) = (level.bounds.min, level.bounds.extent());
            let short = [(long + 1) % 3, (long + 2) % 3];
            let mut corner = Vec3::ZERO;
            for (k, &a) in short.iter().enumerate() {
                let i = (cell[k] * level.res[a] as f32) as u32;
                corner[a] = level.boundary(a, i.min(level.res[a] - 1));
            }
            let v = v.map(|p| {
                let p = Vec3::from(p);
                let mut q = lo + p * extent;
                // Away from the cell's sides, which most paddings then do not reach.
                for a in short {
                    q[a] = corner[a] + (0.3 + 0.4 * p[a]) * level.cell[a];
                }
                q
            });
            let tri = Triangle::new(v[0], v[1], v[2]);
            let (rl, rh) = level.cell_range(&tri);
            let padded = level.padded_bounds();
            let inside = v.iter().all(|&p| padded.contains(p));
            proptest::prop_assume!(inside && (0..3).filter(|&a| rl[a] != rh[a]).count() == 1);
            let magnitude = level.bounds.min.abs().max(level.bounds.max.abs()).max_element();
            let grow = f64::from(magnitude) * f64::from(f32::EPSILON) / 8.0;
            let pad = Vec3::splat(level.pad);
            for z in rl[2]..=rh[2] {
                for y in rl[1]..=rh[1] {
                    for x in rl[0]..=rh[0] {
                        let b = level.cell_box([x, y, z]);
                        let (min, max) = (b.min - pad, b.max + pad);
                        let met = crate::overlap::tests::meets_f64(
                            &v,
                            (min + max) * 0.5,
                            (max - min) * 0.5,
                            grow,
                        );
                        proptest::prop_assert!(met, "{level:?} {v:?} {x} {y} {z}");
                    }
                }
            }
        }
    }
}
