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

    // The nine edge cross products (box axis x triangle edge).
    for e in [e0, e1, e2] {
        let axes = [
            Vec3::new(0.0, -e.z, e.y),
            Vec3::new(e.z, 0.0, -e.x),
            Vec3::new(-e.y, e.x, 0.0),
        ];
        for a in axes {
            let p0 = a.dot(v0);
            let p1 = a.dot(v1);
            let p2 = a.dot(v2);
            let r = half.x * a.x.abs() + half.y * a.y.abs() + half.z * a.z.abs();
            if p0.min(p1).min(p2) > r || p0.max(p1).max(p2) < -r {
                return false;
            }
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

    #[test]
    fn bounding_boxes_overlap_but_triangle_does_not() {
        // A thin diagonal triangle whose bounding box covers the box corner region but which
        // passes beside the box: only an edge axis separates them.
        let t = tri([1.4, -0.2, 0.0], [-0.2, 1.4, 0.0], [1.3, 1.3, 0.0]);
        assert!(!triangle_box(&t, Vec3::ZERO, Vec3::splat(0.5)));
        assert!(triangle_box(&t, Vec3::ZERO, Vec3::splat(0.65)));
    }
}
