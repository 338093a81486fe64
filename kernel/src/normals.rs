//! Vertex normals for indexed meshes that come without them.
//!
//! Each vertex gets the sum of the unnormalized geometric normals of the faces around it (so larger
//! faces weigh more), accumulated in face order, then normalized. Vertices of degenerate faces
//! only are left zero, and shading falls back to the geometric normal there.

use glam::Vec3;

/// Why normals could not be computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum NormalsError {
    /// `out` does not have one entry per position.
    OutputLength,
    /// Face `0` names a vertex that does not exist.
    IndexOutOfRange(usize),
}

impl core::fmt::Display for NormalsError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::OutputLength => f.write_str("the normals output has not one entry per position"),
            Self::IndexOutOfRange(i) => write!(f, "face {i} names a vertex that does not exist"),
        }
    }
}

impl core::error::Error for NormalsError {}

/// Area-weighted vertex normals of the mesh `(positions, faces)` into `out`.
pub fn vertex_normals(
    positions: &[Vec3],
    faces: &[[u32; 3]],
    out: &mut [Vec3],
) -> Result<(), NormalsError> {
    if out.len() != positions.len() {
        return Err(NormalsError::OutputLength);
    }
    out.fill(Vec3::ZERO);
    for (f, face) in faces.iter().enumerate() {
        let get = |i: u32| positions.get(i as usize).copied();
        let (Some(a), Some(b), Some(c)) = (get(face[0]), get(face[1]), get(face[2])) else {
            return Err(NormalsError::IndexOutOfRange(f));
        };
        let n = (b - a).cross(c - a);
        for &i in face {
            if let Some(slot) = out.get_mut(i as usize) {
                *slot += n;
            }
        }
    }
    for n in out.iter_mut() {
        *n = n.normalize_or_zero();
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tetrahedron_corner_normals_point_out() {
        let p = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
        let faces = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
        let mut n = [Vec3::ZERO; 4];
        vertex_normals(&p, &faces, &mut n).unwrap();
        assert!(n[0].abs_diff_eq(-Vec3::ONE.normalize(), 1e-6));
        for (i, v) in n.iter().enumerate().skip(1) {
            assert!(v.dot(p[i] - Vec3::splat(0.25)) > 0.0);
        }
    }

    #[test]
    fn bad_input() {
        let mut n = [Vec3::ZERO; 1];
        assert_eq!(
            vertex_normals(&[Vec3::ZERO; 2], &[], &mut n),
            Err(NormalsError::OutputLength)
        );
        assert_eq!(
            vertex_normals(&[Vec3::ZERO], &[[0, 0, 5]], &mut n),
            Err(NormalsError::IndexOutOfRange(0))
        );
    }
}
