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

use glam::Vec3;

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
mod tests {
    use super::*;

    fn tri(a: [f32; 3], b: [f32; 3], c: [f32; 3]) -> [Vec3; 3] {
        [Vec3::from(a), Vec3::from(b), Vec3::from(c)]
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
        assert!(!triangle_box(&t, Vec3::ZERO, Vec3::splat(0.5)));
        assert!(triangle_box(&t, Vec3::ZERO, Vec3::splat(0.65)));
    }
}
