//! Self-intersection avoidance for secondary rays.
//!
//! The method of Wächter and Binder, "A Fast and Robust Method for Avoiding Self-Intersection"
//! (Ray Tracing Gems, chapter 6, 2019): the hit point is moved along the geometric normal by a few
//! units in the last place of its own coordinates, so the offset scales with the point's magnitude
//! and works for scenes at `1e6` as well as near the origin, where a fixed absolute offset takes
//! over.

use glam::Vec3;

const ORIGIN: f32 = 1.0 / 32.0;
const FLOAT_SCALE: f32 = 1.0 / 65_536.0;
const INT_SCALE: f32 = 256.0;

/// `p` moved off its surface to the side of the unit normal `n`.
pub fn offset_origin(p: Vec3, n: Vec3) -> Vec3 {
    let axis = |p: f32, n: f32| -> f32 {
        if p.abs() < ORIGIN {
            return p + FLOAT_SCALE * n;
        }
        // `as` saturates; |n| <= 1 keeps the step within 256 ulps anyway.
        let step = (INT_SCALE * n) as i32;
        let step = if p < 0.0 { -step } else { step };
        let moved = f32::from_bits((p.to_bits() as i32).wrapping_add(step) as u32);
        if moved.is_finite() { moved } else { p }
    };
    Vec3::new(axis(p.x, n.x), axis(p.y, n.y), axis(p.z, n.z))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moves_to_the_normal_side() {
        for p in [
            Vec3::ZERO,
            Vec3::splat(1.0),
            Vec3::splat(-1e6),
            Vec3::new(3.0, -1e-3, 1e6),
        ] {
            for n in [Vec3::X, -Vec3::Y, Vec3::new(0.6, 0.0, -0.8)] {
                let q = offset_origin(p, n);
                assert!((q - p).dot(n) > 0.0, "p {p} n {n} q {q}");
                assert!(
                    (q - p).length() <= 1e-3 * p.length().max(1.0),
                    "p {p} q {q}"
                );
            }
        }
    }
}
