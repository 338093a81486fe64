//! Object transforms: scale, then rotate about x, y and z (degrees, in that order), then
//! translate.
//!
//! Normals transform by the inverse transpose, which for `R * S` is `R * S^-1`.

use glam::{Mat3, Vec3};

/// Why a transform was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum TransformError {
    /// A component is NaN or infinite.
    NotFinite,
    /// A scale component is zero: the object would collapse.
    ZeroScale,
}

impl core::fmt::Display for TransformError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::NotFinite => f.write_str("a transform component is NaN or infinite"),
            Self::ZeroScale => f.write_str("a scale component is zero: the object would collapse"),
        }
    }
}

impl core::error::Error for TransformError {}

/// An affine transform `p -> R * (S * p) + t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    rotation: Mat3,
    scale: Vec3,
    translation: Vec3,
}

impl Transform {
    /// The identity.
    pub const IDENTITY: Self = Self {
        rotation: Mat3::IDENTITY,
        scale: Vec3::ONE,
        translation: Vec3::ZERO,
    };

    /// Scale by `scale`, rotate by `rotate_degrees` (about x, then y, then z), translate by
    /// `translate`.
    pub fn from_srt(
        scale: Vec3,
        rotate_degrees: Vec3,
        translate: Vec3,
    ) -> Result<Self, TransformError> {
        if !(scale.is_finite() && rotate_degrees.is_finite() && translate.is_finite()) {
            return Err(TransformError::NotFinite);
        }
        if scale.cmpeq(Vec3::ZERO).any() {
            return Err(TransformError::ZeroScale);
        }
        let r = rotate_degrees * (core::f32::consts::PI / 180.0);
        let rotation =
            Mat3::from_rotation_z(r.z) * Mat3::from_rotation_y(r.y) * Mat3::from_rotation_x(r.x);
        Ok(Self {
            rotation,
            scale,
            translation: translate,
        })
    }

    /// The image of point `p`.
    #[inline]
    pub fn point(&self, p: Vec3) -> Vec3 {
        self.rotation * (self.scale * p) + self.translation
    }

    /// The image of normal `n`, normalized (zero if `n` is zero).
    pub fn normal(&self, n: Vec3) -> Vec3 {
        (self.rotation * (n / self.scale)).normalize_or_zero()
    }

    /// The same map in `f64`, `p -> (R * diag(S)) p + t` with this transform's own `f32` factors
    /// (what [`Transform::point`] rounds).
    pub fn affine(&self) -> crate::motion::AffineKey {
        crate::motion::AffineKey {
            linear: self.rotation.as_dmat3() * glam::DMat3::from_diagonal(self.scale.as_dvec3()),
            shift: self.translation.as_dvec3(),
        }
    }

    /// Whether the transform mirrors space (an odd number of negative scales), which turns
    /// counter-clockwise triangles clockwise.
    pub fn flips_winding(&self) -> bool {
        self.scale.x * self.scale.y * self.scale.z < 0.0
    }
}

/// `p` twisted about the vertical line through `centre` by `rate` radians per unit of height:
/// turned by `rate * (p.y - centre.y)`.
pub fn twist(p: Vec3, centre: Vec3, rate: f32) -> Vec3 {
    let q = p - centre;
    let (sin, cos) = (libm::sinf(rate * q.y), libm::cosf(rate * q.y));
    Vec3::new(cos * q.x + sin * q.z, q.y, cos * q.z - sin * q.x) + centre
}

/// The normal `n` of a twisted surface at `p`, turned with it (the shear of the twist is
/// neglected: exact for normals along y, close for gentle twists).
pub fn twist_normal(n: Vec3, p: Vec3, centre: Vec3, rate: f32) -> Vec3 {
    twist(
        Vec3::new(n.x, p.y, n.z),
        Vec3::new(0.0, centre.y, 0.0),
        rate,
    )
    .with_y(n.y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_is_scale_rotate_translate() {
        let t = Transform::from_srt(Vec3::new(2.0, 1.0, 1.0), Vec3::new(0.0, 0.0, 90.0), Vec3::Z)
            .unwrap();
        // (1,0,0) -> scale (2,0,0) -> rotate z 90 (0,2,0) -> translate (0,2,1)
        assert!(t.point(Vec3::X).abs_diff_eq(Vec3::new(0.0, 2.0, 1.0), 1e-6));
        assert!(t.normal(Vec3::X).abs_diff_eq(Vec3::Y, 1e-6));
    }

    #[test]
    fn refuses_degenerate() {
        assert_eq!(
            Transform::from_srt(Vec3::new(1.0, 0.0, 1.0), Vec3::ZERO, Vec3::ZERO),
            Err(TransformError::ZeroScale)
        );
        assert_eq!(
            Transform::from_srt(Vec3::ONE, Vec3::NAN, Vec3::ZERO),
            Err(TransformError::NotFinite)
        );
        assert!(
            Transform::from_srt(-Vec3::X + Vec3::new(0.0, 1.0, 1.0), Vec3::ZERO, Vec3::ZERO)
                .unwrap()
                .flips_winding()
        );
    }
}
