//! Which grid cells a moving triangle must be listed in: the cells that meet the prism its
//! motion sweeps, span by span.
//!
//! Between the end triangles `a` and `b` of a span the chord motion `lerp(a_i, b_i, u)` moves each
//! point of the triangle along a straight line, so the swept solid lies in the convex hull of the
//! six vertices `a_0..a_2`, `b_0..b_2` (a triangular prism, twisted when the motion is not a
//! translation). The spline stays within [`Span::pad`](super::Span::pad) of that solid, so a cell
//! grown by the pad that misses the hull cannot meet the triangle at any time of the span. A
//! cheaper pre-check runs first: the span's two spheres hold it, so a cell outside their box is
//! missed ([`Motion::may_overlap`](super::Motion::may_overlap)).
//!
//! The test is a separating-axis test of the hull against the box. Any axis on which the
//! projections of the six vertices and of the box are disjoint proves the two disjoint, so testing
//! a subset of the hull's possible separating axes is conservative: it can list a cell that the
//! motion misses, never miss one it meets. The axes tried are the box normals, the normals of both
//! key triangles and of the lateral faces of a translating prism, and the cross products of the box
//! axes with the vertex paths. The cross products with the triangles' own edges are left out: the
//! start triangle's are already tried by the cheaper test below, which runs first, and on the
//! bunny moving by a third of its size they removed 0.5 % of the references for twice the build
//! time.
//!
//! A short path has a cheaper bound. A point of the triangle moves from `sum b_i a_i` to
//! `sum b_i a_i + w sum b_i m_i` with `m_i = b_i - a_i`, and `sum b_i m_i` lies in the box
//! `[-e, e]` of the largest path extents `e` per axis; so the swept solid lies in the start
//! triangle grown by `[-e, e]`, and the static triangle–box test against the box grown by `e` is
//! conservative too. [`Motion::may_overlap`](super::Motion::may_overlap) uses it when the
//! paths are short against the cell.

use glam::Vec3;

/// Whether a triangle moving from `a` to `b` (within `pad` of the chord motion between them) may
/// meet the closed box `centre ± half` on the way: the start triangle inside the box grown by the
/// pad, then (to reject) the start triangle against the box grown by the paths' extent too
/// (conservative, and tight enough alone when the paths are short against the box), then the end
/// triangle inside the grown box, then the prism.
#[inline]
pub fn may_meet(a: &[Vec3; 3], b: &[Vec3; 3], pad: f32, centre: Vec3, half: Vec3) -> bool {
    let grown = half + Vec3::splat(pad);
    // The start triangle inside the box settles it first (most listed cells). The box test only
    // grows with the box, in floating point too (its bounds are sums and products of
    // non-negative numbers), so this answers as the grown-box test below would.
    if crate::overlap::triangle_box(a, centre, grown) {
        return true;
    }
    let extent = (b[0] - a[0])
        .abs()
        .max((b[1] - a[1]).abs())
        .max((b[2] - a[2]).abs());
    if !crate::overlap::triangle_box(a, centre, grown + extent) {
        return false;
    }
    extent.cmple(half * 0.25).all()
        || crate::overlap::triangle_box(b, centre, grown)
        || prism_box(a, b, centre, grown)
}

/// Whether the hull of the key triangles `a` and `b` may meet the closed box of centre `centre`
/// and half-extent `half`. NaN answers `true`.
pub fn prism_box(a: &[Vec3; 3], b: &[Vec3; 3], centre: Vec3, half: Vec3) -> bool {
    let p = [
        a[0] - centre,
        a[1] - centre,
        a[2] - centre,
        b[0] - centre,
        b[1] - centre,
        b[2] - centre,
    ];
    let separates = |axis: Vec3| -> bool {
        let r = half.x * axis.x.abs() + half.y * axis.y.abs() + half.z * axis.z.abs();
        let mut lo = f32::INFINITY;
        let mut hi = f32::NEG_INFINITY;
        for v in &p {
            let d = axis.dot(*v);
            lo = lo.min(d);
            hi = hi.max(d);
        }
        // Written so that NaN does not separate.
        lo > r || hi < -r
    };
    for a in 0..3 {
        let lo = p.iter().fold(f32::INFINITY, |m, v| m.min(v[a]));
        let hi = p.iter().fold(f32::NEG_INFINITY, |m, v| m.max(v[a]));
        if lo > half[a] || hi < -half[a] {
            return false;
        }
    }
    let edges = |t: &[Vec3; 3]| [t[1] - t[0], t[2] - t[1], t[0] - t[2]];
    let (ea, eb) = (edges(a), edges(b));
    let paths = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    if separates(ea[0].cross(ea[1])) || separates(eb[0].cross(eb[1])) {
        return false;
    }
    for k in 0..3 {
        // Edge k runs from vertex k to vertex k + 1; a translating prism's side through it.
        if separates(ea[k].cross(paths[k])) || separates(eb[k].cross(paths[(k + 1) % 3])) {
            return false;
        }
    }
    for e in paths.iter() {
        for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
            if separates(axis.cross(*e)) {
                return false;
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn translating_triangle_sweeps_its_path() {
        let a = [Vec3::ZERO, Vec3::X, Vec3::Y].map(|v| v * 0.1);
        let b = a.map(|v| v + Vec3::new(10.0, 0.0, 0.0));
        let half = Vec3::splat(0.5);
        // Every box along the path meets the sweep; boxes off it do not.
        for x in 0..=10 {
            assert!(
                prism_box(&a, &b, Vec3::new(x as f32, 0.0, 0.0), half),
                "x = {x}"
            );
        }
        assert!(!prism_box(&a, &b, Vec3::new(5.0, 2.0, 0.0), half));
        assert!(!prism_box(&a, &b, Vec3::new(12.0, 0.0, 0.0), half));
        // A diagonal translation: a box beside the path, inside the path's bounding box.
        let d = a.map(|v| v + Vec3::new(10.0, 10.0, 0.0));
        assert!(prism_box(&a, &d, Vec3::splat(5.0).with_z(0.0), half));
        assert!(!prism_box(&a, &d, Vec3::new(8.0, 2.0, 0.0), half));
    }

    #[test]
    fn motionless_is_conservative_against_the_static_test() {
        let t = [
            Vec3::new(0.2, 0.1, 0.3),
            Vec3::new(1.7, 0.4, -0.2),
            Vec3::new(0.5, 1.9, 0.8),
        ];
        let (mut met, mut extra) = (0, 0);
        for i in 0..20_000u32 {
            let f = |k: u32| ((i.wrapping_mul(2654435761).wrapping_add(k * 40503)) % 1000) as f32;
            let c = Vec3::new(f(1), f(2), f(3)) / 400.0 - Vec3::splat(0.5);
            let h = Vec3::splat(0.05 + f(4) / 4000.0);
            let exact = crate::overlap::triangle_box(&t, c, h);
            let prism = prism_box(&t, &t, c, h);
            assert!(prism || !exact, "box {c} {h} missed");
            met += u32::from(exact);
            extra += u32::from(prism && !exact);
        }
        assert!(met > 1000);
        // Without the edge axes a few boxes off the triangle pass.
        assert!(extra < met / 10, "{extra} extra for {met}");
    }
}
