//! Exact triangle–box overlap by separating axes.
//!
//! The test of Akenine-Möller, "Fast 3D Triangle-Box Overlap Testing" (JGT 2001): a triangle and
//! an axis-aligned box are disjoint exactly when one of 13 axes separates their projections — the
//! three box normals, the triangle's normal, and the nine cross products of a box edge direction
//! with a triangle edge. Used to fill grid cells with the triangles that truly reach into them,
//! rather than every triangle whose bounding box does.
//!
//! The box is closed, so touching counts as overlap. Any NaN makes the test answer "overlap",
//! which is the conservative answer for a spatial index.
//!
//! A grid build tests each triangle against several cells of a level, whose boxes differ only in
//! their centres. [`Screen`] computes the triangle's axes, its projections on them and the
//! cells' radius on each once ([`CellBound`]: the largest half-extent of the level's cells), then
//! tests a cell with the projections of its centre on the ten axes that are not box normals, in
//! lanes the compiler vectorizes. Its rounding differs from [`triangle_box`]'s, so it separates
//! only by more than a bound on that rounding (relative, and absolute among subnormals): it never
//! calls a triangle and a cell apart that meet, and calls them met at most a few millionths of
//! their coordinates' size beyond the cell. Past `2^40`, where its products could overflow, only
//! the box normals separate.

use glam::Vec3;

/// The lanes of a full [`Screen`]: the triangle's normal, its 9 edge axes and 2 that never
/// separate.
const LANES: usize = 12;

/// The lanes of a [`Screen`] of cells whose slabs along one axis each hold the whole triangle:
/// that axis cross each edge, and one that never separates.
pub const SLAB_LANES: usize = 4;

/// The rounding bound [`Screen`] separates by, per unit of an axis's 1-norm and of the
/// coordinates' size: `2^-20`, over three times the rounding of its three-term dot products
/// (`3 * 2^-24` each for the triangle's projection, the cell's centre and its radius) and of
/// the sums after them.
const SLACK: f32 = 1.0 / 1_048_576.0;

/// The largest coordinate magnitude, `2^40`, below which no product in the lanes overflows: a
/// normal's components are at most `8 size^2`, its projections `24 size^3 < 2^125`. Coordinates
/// beyond it are tested by the box normals alone, which only lists more.
const BOUNDED: f32 = (1u64 << 40) as f32;

/// The rounding bound's floor, `2^-140`: among subnormals rounding is absolute, at most `2^-150`
/// an operation, and [`SLACK`] times their size rounds to nothing.
const TINY: f32 = 1.0 / (1u128 << 70) as f32 / (1u128 << 70) as f32;

/// What a level's cells have in common for a test against them all: every cell box it is given
/// has half-extents at most `half` and a centre within `reach` of the origin in every coordinate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellBound {
    /// The largest half-extent per axis.
    pub half: Vec3,
    /// The largest magnitude of a centre's coordinates.
    pub reach: f32,
    /// An axis along which each cell's slab holds the whole primitive, if there is one: across
    /// that axis, only in-plane axes can separate them.
    pub slab: Option<usize>,
}

impl CellBound {
    /// The same cells, each grown by `pad` on every side.
    pub fn grown(self, pad: f32) -> Self {
        Self {
            half: self.half + Vec3::splat(pad),
            ..self
        }
    }
}

/// A triangle prepared for the cells of one [`CellBound`]: it tests a cell as the box of the
/// cell's centre and the bound's half-extent, which holds the cell, so that every term but the
/// centre's projections is worked out once, at the largest scale of the cells. `N` lanes of
/// axes: all ten that are not box normals ([`Screen::new`]), or, for cells whose slabs along
/// one axis hold the whole triangle, the three in the plane across it ([`Screen::in_slabs`]).
#[derive(Clone, Copy, Debug)]
pub struct Screen<const N: usize = LANES> {
    /// The triangle's bounding box grown by the cells' half-extent and the rounding bound.
    lo: Vec3,
    hi: Vec3,
    /// The axes' components.
    axis: [[f32; N]; 3],
    /// The least and largest projection of the triangle's vertices, less and plus the cells'
    /// radius on the axis and the rounding bound.
    below: [f32; N],
    above: [f32; N],
    /// Whether the lanes may separate: the cells' scale is below [`BOUNDED`].
    lanes: bool,
}

impl Screen {
    /// Triangle `v` prepared for the cells of `cells`, on all thirteen axes.
    pub fn new(v: &[Vec3; 3], cells: &CellBound) -> Self {
        let [e0, e1, e2] = [v[1] - v[0], v[2] - v[1], v[0] - v[2]];
        let n = e0.cross(e1);
        // Lane 0 the normal, then box axis x, y, z cross each edge in turn: x cross e is
        // (0, -e.z, e.y), y cross e (e.z, 0, -e.x), z cross e (-e.y, e.x, 0).
        #[rustfmt::skip]
        let axis = [
            [n.x, 0.0, e0.z, -e0.y, 0.0, e1.z, -e1.y, 0.0, e2.z, -e2.y, 0.0, 0.0],
            [n.y, -e0.z, 0.0, e0.x, -e1.z, 0.0, e1.x, -e2.z, 0.0, e2.x, 0.0, 0.0],
            [n.z, e0.y, -e0.x, 0.0, e1.y, -e1.x, 0.0, e2.y, -e2.x, 0.0, 0.0, 0.0],
        ];
        Self::with_axes(v, cells, axis)
    }
}

impl Screen<SLAB_LANES> {
    /// Triangle `v` prepared for the cells of `cells`, each of whose slabs along axis `slab`
    /// holds the whole triangle: the box normals and `slab` cross each edge, the three axes
    /// that separate a triangle's shadow on the plane across `slab` from a rectangle. Leaving
    /// out the other axes only lists more, and a cell whose slab holds the triangle meets it
    /// exactly when its rectangle meets that shadow, so it lists what all thirteen list, and
    /// more only at near ties.
    pub fn in_slabs(v: &[Vec3; 3], cells: &CellBound, slab: usize) -> Self {
        let e = [v[1] - v[0], v[2] - v[1], v[0] - v[2]];
        // Axis `slab` cross each edge: its component along `slab` is zero, the other two the
        // edge's, turned a quarter.
        let (p, q) = ((slab + 1) % 3, (slab + 2) % 3);
        let mut axis = [[0.0; SLAB_LANES]; 3];
        for (k, e) in e.iter().enumerate() {
            axis[p][k] = -e[q];
            axis[q][k] = e[p];
        }
        Self::with_axes(v, cells, axis)
    }
}

impl<const N: usize> Screen<N> {
    /// Triangle `v` prepared for the cells of `cells` on the separating axes `axis` besides the
    /// box normals.
    #[inline]
    fn with_axes(v: &[Vec3; 3], cells: &CellBound, axis: [[f32; N]; 3]) -> Self {
        let h = cells.half;
        let size = v[0].abs().max(v[1].abs()).max(v[2].abs()).max_element();
        let scale = size + cells.reach + h.abs().max_element();
        let grown = h + Vec3::splat(SLACK * scale + TINY);
        let mut below = [0.0; N];
        let mut above = [0.0; N];
        for k in 0..N {
            let a = [axis[0][k], axis[1][k], axis[2][k]];
            let [d0, d1, d2] = v.map(|x| a[0] * x.x + a[1] * x.y + a[2] * x.z);
            let slack = SLACK * (a[0].abs() + a[1].abs() + a[2].abs());
            let radius =
                a[0].abs() * h.x + a[1].abs() * h.y + a[2].abs() * h.z + (slack * scale + TINY);
            below[k] = d0.min(d1).min(d2) - radius;
            above[k] = d0.max(d1).max(d2) + radius;
        }
        Self {
            lo: v[0].min(v[1]).min(v[2]) - grown,
            hi: v[0].max(v[1]).max(v[2]) + grown,
            axis,
            below,
            above,
            lanes: scale < BOUNDED,
        }
    }

    /// Whether the triangle may meet the cell of centre `centre`: always when it meets the
    /// closed box of that centre and the bound's half-extent. Inlined where the lanes are vector
    /// registers; a firmware keeps one copy of its unrolled scalar lanes.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline(never))]
    pub fn meets(&self, centre: Vec3) -> bool {
        if centre.cmplt(self.lo).any() || centre.cmpgt(self.hi).any() {
            return false;
        }
        // Beyond it the lanes' products could overflow, and only the box normals decide.
        if !self.lanes {
            return true;
        }
        let c = centre.to_array();
        let mut apart = [false; N];
        for (k, apart) in apart.iter_mut().enumerate() {
            let at = self.axis[0][k] * c[0] + self.axis[1][k] * c[1] + self.axis[2][k] * c[2];
            *apart = (self.below[k] > at) | (self.above[k] < at);
        }
        !apart.iter().fold(false, |a, &b| a | b)
    }
}

/// A triangle's [`Screen`] for the cells of one [`CellBound`]: on the in-plane axes alone where
/// the bound names a slab axis, on all of them otherwise.
#[derive(Clone, Copy, Debug)]
pub enum TriangleScreen {
    /// All ten axes besides the box normals.
    All(Screen),
    /// The three across the bound's slab axis.
    InSlabs(Screen<SLAB_LANES>),
}

impl TriangleScreen {
    /// Triangle `v` prepared for the cells of `cells`.
    #[inline]
    pub fn new(v: &[Vec3; 3], cells: &CellBound) -> Self {
        match cells.slab {
            Some(axis) if axis < 3 => Self::InSlabs(Screen::in_slabs(v, cells, axis)),
            _ => Self::All(Screen::new(v, cells)),
        }
    }

    /// [`Screen::meets`] of the screen it holds.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    pub fn meets(&self, centre: Vec3) -> bool {
        match self {
            Self::All(s) => s.meets(centre),
            Self::InSlabs(s) => s.meets(centre),
        }
    }
}

/// Whether the triangle `v` meets the closed box of centre `centre` and half-extent `half`.
pub fn triangle_box(v: &[Vec3; 3], centre: Vec3, half: Vec3) -> bool {
    let v0 = v[0] - centre;
    let v1 = v[1] - centre;
    let v2 = v[2] - centre;

    // The box normals: the triangle's bounding box against the box.
    for a in 0..3 {
        let lo = v0[a].min(v1[a]).min(v2[a]);
        let hi = v0[a].max(v1[a]).max(v2[a]);
        if lo > half[a] || hi < -half[a] {
            return false;
        }
    }

    // The triangle's plane against the box.
    let e0 = v1 - v0;
    let e1 = v2 - v1;
    let e2 = v0 - v2;
    let n = e0.cross(e1);
    let r = half.x * n.x.abs() + half.y * n.y.abs() + half.z * n.z.abs();
    if n.dot(v0).abs() > r {
        return false;
    }

    // The nine edge cross products (box axis x triangle edge). An axis orthogonal to an edge
    // projects both of the edge's vertices to the same point, so two projections suffice: the
    // edge's first vertex and the vertex off the edge.
    for (e, on, off) in [(e0, v0, v2), (e1, v1, v0), (e2, v2, v1)] {
        let (ax, ay, az) = (e.x.abs(), e.y.abs(), e.z.abs());
        // x cross e = (0, -e.z, e.y)
        let (p, q) = (e.y * on.z - e.z * on.y, e.y * off.z - e.z * off.y);
        let r = half.y * az + half.z * ay;
        if p.min(q) > r || p.max(q) < -r {
            return false;
        }
        // y cross e = (e.z, 0, -e.x)
        let (p, q) = (e.z * on.x - e.x * on.z, e.z * off.x - e.x * off.z);
        let r = half.x * az + half.z * ax;
        if p.min(q) > r || p.max(q) < -r {
            return false;
        }
        // z cross e = (-e.y, e.x, 0)
        let (p, q) = (e.x * on.y - e.y * on.x, e.x * off.y - e.y * off.x);
        let r = half.x * ay + half.y * ax;
        if p.min(q) > r || p.max(q) < -r {
            return false;
        }
    }
    true
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    fn tri(a: [f32; 3], b: [f32; 3], c: [f32; 3]) -> [Vec3; 3] {
        [Vec3::from(a), Vec3::from(b), Vec3::from(c)]
    }

    /// The bound of the one box `centre ± half`.
    fn of_box(centre: Vec3, half: Vec3) -> CellBound {
        CellBound {
            half,
            reach: centre.abs().max_element(),
            slab: None,
        }
    }

    /// [`Screen`] of the one box `centre ± half`.
    fn meets(v: &[Vec3; 3], centre: Vec3, half: Vec3) -> bool {
        Screen::new(v, &of_box(centre, half)).meets(centre)
    }

    /// Both tests, which must agree away from ties.
    fn triangle_box(v: &[Vec3; 3], centre: Vec3, half: Vec3) -> bool {
        let exact = super::triangle_box(v, centre, half);
        assert_eq!(meets(v, centre, half), exact, "{v:?} {centre} {half}");
        exact
    }

    #[test]
    fn inside_outside_touching() {
        let half = Vec3::splat(0.5);
        assert!(triangle_box(
            &tri([0.0; 3], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0]),
            Vec3::ZERO,
            half
        ));
        assert!(!triangle_box(
            &tri([2.0, 0.0, 0.0], [3.0, 0.0, 0.0], [2.0, 1.0, 0.0]),
            Vec3::ZERO,
            half
        ));
        // Touches the face x = 0.5.
        assert!(triangle_box(
            &tri([0.5, 0.0, 0.0], [1.5, 0.0, 0.0], [1.0, 0.3, 0.0]),
            Vec3::ZERO,
            half
        ));
        // A big triangle whose plane passes through the box, no vertex inside.
        assert!(triangle_box(
            &tri([-5.0, -5.0, 0.1], [5.0, -5.0, 0.1], [0.0, 5.0, 0.1]),
            Vec3::ZERO,
            half
        ));
        // Its plane misses the box.
        assert!(!triangle_box(
            &tri([-5.0, -5.0, 0.6], [5.0, -5.0, 0.6], [0.0, 5.0, 0.6]),
            Vec3::ZERO,
            half
        ));
    }

    /// Against a dense sampling of the triangle: whenever a sample point lies in the box the test
    /// must say overlap (it may say overlap a little more often: it is conservative by design).
    #[test]
    fn never_misses_a_sampled_overlap() {
        let mut state = 0x1234_5678_u64;
        let mut next = || {
            state = crate::rng::mix64(state);
            crate::rng::unit_f32(state) * 4.0 - 2.0
        };
        for _ in 0..2000 {
            let t = [
                Vec3::new(next(), next(), next()),
                Vec3::new(next(), next(), next()),
                Vec3::new(next(), next(), next()),
            ];
            let half = Vec3::splat(0.5);
            let inside = (0..=20).any(|i| {
                (0..=20 - i).any(|j| {
                    let (a, b) = (i as f32 / 20.0, j as f32 / 20.0);
                    let p = t[0] * (1.0 - a - b) + t[1] * a + t[2] * b;
                    p.abs().cmple(half).all()
                })
            });
            if inside {
                assert!(triangle_box(&t, Vec3::ZERO, half), "{t:?}");
            }
        }
    }

    #[test]
    fn bounding_boxes_overlap_but_triangle_does_not() {
        // A thin diagonal triangle whose bounding box covers the box corner region but which
        // passes beside the box: only an edge axis separates them.
        let t = tri([1.4, -0.2, 0.0], [-0.2, 1.4, 0.0], [1.3, 1.3, 0.0]);
        // Each of the nine edge axes is the only one that separates in one of these.
        for turn in 0..3 {
            for swap in 0..3 {
                let t = [0, 1, 2].map(|k| {
                    let p = t[(k + turn) % 3].to_array();
                    Vec3::from([0, 1, 2].map(|a| p[(a + swap) % 3]))
                });
                assert!(!triangle_box(&t, Vec3::ZERO, Vec3::splat(0.5)));
                assert!(triangle_box(&t, Vec3::ZERO, Vec3::splat(0.65)));
            }
        }
    }

    /// Coordinates whose products overflow, or are subnormal, never make it miss a box at a
    /// vertex or at the centroid: an overflowed axis separates nothing.
    #[test]
    fn screen_meets_at_the_extremes() {
        for s in [3e38f32, 1e30, 1e20, 1e-20, 1e-38, 1e-44] {
            let v = tri([s, 0.0, 0.0], [-s, s, 0.5 * s], [0.0, -s, s]);
            let centroid = (v[0] + v[1] + v[2]) / 3.0;
            for c in v.iter().copied().chain([centroid]) {
                assert!(meets(&v, c, Vec3::ZERO), "{s} {c}");
                assert!(meets(&v, c, Vec3::splat(s)), "{s} {c}");
            }
            // Far off the triangle, by many times its size: apart unless the arithmetic overflowed.
            let far = Vec3::splat(4.0 * s);
            if far.is_finite() && (far * far).is_finite() && s > 1e-30 {
                assert!(!meets(&v, far * 2.0, Vec3::splat(0.1 * s)), "{s}");
            }
        }
    }

    /// The separating-axis test in `f64` over the same 13 axes, of `v` against the box grown
    /// by `grow`.
    pub(crate) fn meets_f64(v: &[Vec3; 3], centre: Vec3, half: Vec3, grow: f64) -> bool {
        let v = v.map(|p| p.as_dvec3());
        let (c, h) = (
            centre.as_dvec3(),
            half.as_dvec3() + glam::DVec3::splat(grow),
        );
        let e = [v[1] - v[0], v[2] - v[1], v[0] - v[2]];
        let units = [glam::DVec3::X, glam::DVec3::Y, glam::DVec3::Z];
        let mut axes = [glam::DVec3::ZERO; 13];
        axes[..3].copy_from_slice(&units);
        axes[3] = e[0].cross(e[1]);
        for (k, e) in e.iter().enumerate() {
            for (j, b) in units.iter().enumerate() {
                axes[4 + 3 * k + j] = b.cross(*e);
            }
        }
        axes.iter().all(|a| {
            let d = v.map(|p| a.dot(p));
            let (lo, hi) = (d[0].min(d[1]).min(d[2]), d[0].max(d[1]).max(d[2]));
            let (at, r) = (a.dot(c), a.abs().dot(h));
            !(lo > at + r || hi < at - r)
        })
    }

    /// A triangle at any scale and offset, some of them needles, slivers or points.
    fn any_triangle(
        scales: core::ops::Range<i32>,
    ) -> impl proptest::strategy::Strategy<Value = [Vec3; 3]> {
        use proptest::prelude::*;
        let point = || prop::array::uniform3(-1.0f32..1.0).prop_map(Vec3::from);
        (
            point(),
            point(),
            point(),
            scales,
            prop::array::uniform3(-1e6f32..1e6),
            0..4u8,
        )
            .prop_map(|(a, b, c, e, shift, kind)| {
                let s = libm::scalbnf(1.0, e);
                let c = match kind {
                    // A needle: the third vertex on the line of the first two.
                    0 => a + (b - a) * 0.37,
                    // Two vertices the same.
                    1 => b,
                    _ => c,
                };
                let shift = Vec3::from(shift) * if kind == 3 { 1.0 } else { 0.0 };
                [a * s + shift, b * s + shift, c * s + shift]
            })
    }

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config::with_cases(2048))]

        /// A box around a point of the triangle (a vertex, a point of an edge or of its inside),
        /// however small, even a single point, always meets it.
        #[test]
        fn screen_meets_every_box_round_a_point_of_the_triangle(
            v in any_triangle(-140..100),
            (a, b) in (0.0f32..=1.0, 0.0f32..=1.0),
            corner in 0..4usize,
            half in proptest::array::uniform3(0.0f32..1.0),
            place in proptest::array::uniform3(proptest::prop_oneof![
                proptest::strategy::Just(-1.0f32),
                proptest::strategy::Just(1.0f32),
                -1.0f32..=1.0,
            ]),
            tiny in proptest::bool::ANY,
        ) {
            let (a, b) = match corner {
                0 => (0.0, 0.0),
                1 => (1.0, 0.0),
                2 => (a, 0.0),
                _ => (a, b * (1.0 - a)),
            };
            let p = v[0] + (v[1] - v[0]) * a + (v[2] - v[0]) * b;
            let size = (v[1] - v[0]).abs().max((v[2] - v[0]).abs()).max_element().max(1e-30);
            let half = Vec3::from(half) * if tiny { 0.0 } else { size };
            let centre = p + half * Vec3::from(place);
            proptest::prop_assert!(meets(&v, centre, half), "{v:?} {centre} {half}");
        }

        /// It meets no box that a rounding bound's growth does not bring to the triangle.
        #[test]
        fn screen_is_tight(
            v in any_triangle(-40..36),
            (a, b) in (0.0f32..=1.0, 0.0f32..=1.0),
            off in proptest::array::uniform3(-1.0f32..1.0),
            half in proptest::array::uniform3(0.0f32..0.5),
        ) {
            let size = v[0].abs().max(v[1].abs()).max(v[2].abs()).max_element();
            let scale = (v[1] - v[0]).abs().max((v[2] - v[0]).abs()).max_element().max(1e-30);
            // Near a point of the triangle, where every axis may be the one that separates.
            let p = v[0] + (v[1] - v[0]) * a + (v[2] - v[0]) * (b * (1.0 - a));
            let centre = p + Vec3::from(off) * scale;
            let half = Vec3::from(half) * scale;
            let bound = f64::from(size + centre.abs().max_element() + half.max_element()) * 1e-5;
            if meets(&v, centre, half) {
                proptest::prop_assert!(meets_f64(&v, centre, half, bound), "{v:?} {centre} {half}");
            }
            if meets_f64(&v, centre, half, 0.0) {
                proptest::prop_assert!(meets(&v, centre, half), "{v:?} {centre} {half}");
            }
        }

        /// On the in-plane axes alone it meets every box the full screen meets, and, for a box
        /// whose slab holds the triangle, no box that a rounding bound's growth does not bring
        /// to it.
        #[test]
        fn in_slabs_lists_what_all_axes_list(
            v in any_triangle(-40..36),
            (a, b) in (0.0f32..=1.0, 0.0f32..=1.0),
            off in proptest::array::uniform3(-1.0f32..1.0),
            half in proptest::array::uniform3(0.0f32..0.5),
            axis in 0..3usize,
            hold in proptest::bool::ANY,
        ) {
            let size = v[0].abs().max(v[1].abs()).max(v[2].abs()).max_element();
            let scale = (v[1] - v[0]).abs().max((v[2] - v[0]).abs()).max_element().max(1e-30);
            let p = v[0] + (v[1] - v[0]) * a + (v[2] - v[0]) * (b * (1.0 - a));
            let mut centre = p + Vec3::from(off) * scale;
            let mut half = Vec3::from(half) * scale;
            if hold {
                // The box's slab along `axis` holds the triangle.
                let (lo, hi) = (v[0].min(v[1]).min(v[2]), v[0].max(v[1]).max(v[2]));
                centre[axis] = (lo[axis] + hi[axis]) * 0.5;
                half[axis] += (hi[axis] - lo[axis]) * 0.5 * (1.0 + 1e-6);
            }
            let cells = of_box(centre, half);
            let in_slabs = Screen::in_slabs(&v, &cells, axis).meets(centre);
            if Screen::new(&v, &cells).meets(centre) {
                proptest::prop_assert!(in_slabs, "{v:?} {centre} {half} {axis}");
            }
            let bound = f64::from(size + centre.abs().max_element() + half.max_element()) * 1e-5;
            if hold && in_slabs {
                proptest::prop_assert!(meets_f64(&v, centre, half, bound), "{v:?} {centre} {half} {axis}");
            }
        }
    }
}
