//! Orthonormal bases around a unit vector.
//!
//! The branchless construction of Duff, Burgess, Christensen, Hery, Kensler, Liani and Villemin,
//! "Building an Orthonormal Basis, Revisited" (JCGT 2017). It is continuous everywhere except on
//! the plane `z = 0` it switches sign across, and never divides by a small number.

use glam::Vec3;

/// A right-handed orthonormal frame `(tangent, bitangent, normal)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Basis {
    /// First tangent.
    pub tangent: Vec3,
    /// Second tangent, `normal × tangent`.
    pub bitangent: Vec3,
    /// The unit vector the frame was built around.
    pub normal: Vec3,
}

impl Basis {
    /// The frame around the unit vector `n`. `n` must be normalized for the frame to be
    /// orthonormal; any finite input still yields finite output.
    pub fn from_normal(n: Vec3) -> Self {
        // glam's construction is this paper's, sign for sign.
        let (tangent, bitangent) = n.any_orthonormal_pair();
        Self {
            tangent,
            bitangent,
            normal: n,
        }
    }

    /// `v` given in frame coordinates, returned in world coordinates.
    pub fn to_world(&self, v: Vec3) -> Vec3 {
        self.tangent * v.x + self.bitangent * v.y + self.normal * v.z
    }

    /// `v` given in world coordinates, returned in frame coordinates.
    pub fn to_local(&self, v: Vec3) -> Vec3 {
        Vec3::new(
            self.tangent.dot(v),
            self.bitangent.dot(v),
            self.normal.dot(v),
        )
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig {
            failure_persistence: Some(std::boxed::Box::new(
                proptest::test_runner::FileFailurePersistence::Direct(concat!(env!("CARGO_MANIFEST_DIR"), "/../target/proptest-regressions/kernel-basis.txt")),
            )),
            ..ProptestConfig::default()
        })]
        #[test]
        fn orthonormal(x in -1.0f32..1.0, y in -1.0f32..1.0, z in -1.0f32..1.0) {
            let n = Vec3::new(x, y, z);
            prop_assume!(n.length() > 1e-3);
            let n = n.normalize();
            let b = Basis::from_normal(n);
            for v in [b.tangent, b.bitangent] {
                prop_assert!((v.length() - 1.0).abs() < 1e-5);
                prop_assert!(v.dot(n).abs() < 1e-5);
            }
            prop_assert!(b.tangent.dot(b.bitangent).abs() < 1e-5);
            prop_assert!((b.tangent.cross(b.bitangent) - n).length() < 1e-5);
        }
    }

    #[test]
    fn poles_and_axes() {
        for n in [Vec3::Z, -Vec3::Z, Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y] {
            let b = Basis::from_normal(n);
            assert!(b.tangent.is_finite() && b.bitangent.is_finite());
            assert!((b.tangent.cross(b.bitangent) - n).length() < 1e-6, "{n}");
        }
    }
}
