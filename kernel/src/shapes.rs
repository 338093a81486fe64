//! Built-in primitives, generated triangle by triangle into caller storage.
//!
//! - `quad`: the unit square `[-0.5, 0.5]^2` in the plane `y = 0`, facing +y (2 triangles).
//! - `cube`: the unit cube `[-0.5, 0.5]^3`, facing outwards (12 triangles).
//! - `icosphere`: the unit sphere as an icosahedron whose faces are split into four, `level`
//!   times (`20 * 4^level` triangles), facing outwards.
//!
//! The icosphere is generated without an edge table: triangle `k` is found by following the base-4
//! digits of `k` down from its icosahedron face, and every new vertex is `normalize(a + b)` of an
//! edge's end points. Addition commutes exactly in floating point, so the two faces sharing an edge
//! compute bit-identical vertices on it, and the soup is as watertight as an indexed mesh.

use crate::triangle::Triangle;
use glam::Vec3;

/// The highest icosphere subdivision level (`20 * 4^10`, about 21 million triangles).
pub const MAX_ICOSPHERE_LEVEL: u32 = 10;

/// The two triangles of the unit quad.
pub fn quad() -> [Triangle; 2] {
    let a = Vec3::new(-0.5, 0.0, 0.5);
    let b = Vec3::new(0.5, 0.0, 0.5);
    let c = Vec3::new(0.5, 0.0, -0.5);
    let d = Vec3::new(-0.5, 0.0, -0.5);
    [Triangle::new(a, b, c), Triangle::new(a, c, d)]
}

/// The twelve triangles of the unit cube.
pub fn cube() -> [Triangle; 12] {
    // Each face: its centre `n / 2` and two half-axes with `u x v = n`.
    let faces = [
        (Vec3::X, Vec3::Y, Vec3::Z),
        (-Vec3::X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::Z, Vec3::X),
        (-Vec3::Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (-Vec3::Z, Vec3::Y, Vec3::X),
    ];
    let mut out = [Triangle::new(Vec3::ZERO, Vec3::ZERO, Vec3::ZERO); 12];
    for (i, (n, u, v)) in faces.into_iter().enumerate() {
        let c = n * 0.5;
        let (u, v) = (u * 0.5, v * 0.5);
        let p00 = c - u - v;
        let p10 = c + u - v;
        let p11 = c + u + v;
        let p01 = c - u + v;
        out[2 * i] = Triangle::new(p00, p10, p11);
        out[2 * i + 1] = Triangle::new(p00, p11, p01);
    }
    out
}

const PHI: f32 = 1.618_034;

const ICO_VERTICES: [[f32; 3]; 12] = [
    [-1.0, PHI, 0.0],
    [1.0, PHI, 0.0],
    [-1.0, -PHI, 0.0],
    [1.0, -PHI, 0.0],
    [0.0, -1.0, PHI],
    [0.0, 1.0, PHI],
    [0.0, -1.0, -PHI],
    [0.0, 1.0, -PHI],
    [PHI, 0.0, -1.0],
    [PHI, 0.0, 1.0],
    [-PHI, 0.0, -1.0],
    [-PHI, 0.0, 1.0],
];

const ICO_FACES: [[usize; 3]; 20] = [
    [0, 11, 5],
    [0, 5, 1],
    [0, 1, 7],
    [0, 7, 10],
    [0, 10, 11],
    [1, 5, 9],
    [5, 11, 4],
    [11, 10, 2],
    [10, 7, 6],
    [7, 1, 8],
    [3, 9, 4],
    [3, 4, 2],
    [3, 2, 6],
    [3, 6, 8],
    [3, 8, 9],
    [4, 9, 5],
    [2, 4, 11],
    [6, 2, 10],
    [8, 6, 7],
    [9, 8, 1],
];

/// The number of triangles of an icosphere of subdivision `level`, or `None` above
/// [`MAX_ICOSPHERE_LEVEL`].
pub const fn icosphere_len(level: u32) -> Option<usize> {
    if level > MAX_ICOSPHERE_LEVEL {
        None
    } else {
        Some(20usize << (2 * level))
    }
}

fn ico_vertex(i: usize) -> Vec3 {
    let [x, y, z] = ICO_VERTICES[i % 12];
    Vec3::new(x, y, z).normalize()
}

/// Triangle `k` of the icosphere of subdivision `level`, or `None` if `k` is out of range.
pub fn icosphere_triangle(level: u32, k: usize) -> Option<Triangle> {
    if k >= icosphere_len(level)? {
        return None;
    }
    let per_face = 1usize << (2 * level);
    let [i0, i1, i2] = ICO_FACES[k / per_face];
    let (mut a, mut b, mut c) = (ico_vertex(i0), ico_vertex(i1), ico_vertex(i2));
    let local = k % per_face;
    for depth in (0..level).rev() {
        let ab = (a + b).normalize();
        let bc = (b + c).normalize();
        let ca = (c + a).normalize();
        (a, b, c) = match (local >> (2 * depth)) & 3 {
            0 => (a, ab, ca),
            1 => (ab, b, bc),
            2 => (ca, bc, c),
            _ => (ab, bc, ca),
        };
    }
    Some(Triangle::new(a, b, c))
}

/// Writes the icosphere of subdivision `level` into `out`, which must hold exactly
/// [`icosphere_len`] triangles; returns whether it did.
pub fn icosphere(level: u32, out: &mut [Triangle]) -> bool {
    if icosphere_len(level) != Some(out.len()) {
        return false;
    }
    for (k, slot) in out.iter_mut().enumerate() {
        match icosphere_triangle(level, k) {
            Some(t) => *slot = t,
            None => return false,
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outward(tri: &Triangle) -> bool {
        let centroid = (tri.v[0] + tri.v[1] + tri.v[2]) / 3.0;
        tri.normal().dot(centroid) > 0.0
    }

    #[test]
    fn quad_faces_up() {
        for t in quad() {
            assert!(t.normal().normalize().abs_diff_eq(Vec3::Y, 1e-6));
        }
    }

    #[test]
    fn cube_faces_out_and_is_unit() {
        let tris = cube();
        assert!(tris.iter().all(outward));
        let area: f32 = tris.iter().map(|t| t.normal().length() / 2.0).sum();
        assert!((area - 6.0).abs() < 1e-5);
    }

    #[test]
    fn icosphere_faces_out_on_unit_sphere() {
        for level in 0..4 {
            let n = icosphere_len(level).unwrap();
            for k in 0..n {
                let t = icosphere_triangle(level, k).unwrap();
                assert!(outward(&t), "level {level} triangle {k}");
                for v in t.v {
                    assert!((v.length() - 1.0).abs() < 1e-6);
                }
            }
        }
    }

    #[test]
    fn icosphere_limits() {
        assert_eq!(icosphere_len(0), Some(20));
        assert_eq!(icosphere_len(3), Some(1280));
        assert_eq!(icosphere_len(MAX_ICOSPHERE_LEVEL + 1), None);
        assert!(icosphere_triangle(1, 80).is_none());
        let mut wrong = [Triangle::new(Vec3::ZERO, Vec3::ZERO, Vec3::ZERO); 3];
        assert!(!icosphere(0, &mut wrong));
    }
}
