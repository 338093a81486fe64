//! A unit normal in three bytes, so a photon carries the surface it landed on without growing
//! past the 40 bytes its other fields and split axis already round up to.
//!
//! The octahedral map (Meyer et al. 2010, "On floating-point normal vectors") folds the unit
//! sphere onto the square `[-1, 1]^2`; each coordinate is kept in 12 bits, so a decoded normal is
//! within a tenth of a degree of the original. Only plain arithmetic and `sqrt` are used: the
//! same bits on every target.

use glam::Vec3;

/// The most a coordinate's 12 bits hold.
const MAX: f32 = 4095.0;

fn sign(v: f32) -> f32 {
    if v < 0.0 { -1.0 } else { 1.0 }
}

fn quantize(v: f32) -> u32 {
    // `v` in [-1, 1]; `as` saturates a NaN to 0.
    ((v.clamp(-1.0, 1.0) * 0.5 + 0.5) * MAX + 0.5) as u32
}

/// `n` (unit) in three bytes; a zero or NaN vector gives the bytes of some unit vector.
pub fn encode(n: Vec3) -> [u8; 3] {
    let l1 = n.x.abs() + n.y.abs() + n.z.abs();
    if !(l1 > 0.0) {
        return [0; 3];
    }
    let (mut x, mut y) = (n.x / l1, n.y / l1);
    if n.z < 0.0 {
        (x, y) = ((1.0 - y.abs()) * sign(x), (1.0 - x.abs()) * sign(y));
    }
    let (u, v) = (quantize(x), quantize(y));
    [(u >> 4) as u8, ((u & 15) << 4 | v >> 8) as u8, v as u8]
}

/// The unit normal `bytes` hold.
pub fn decode(bytes: [u8; 3]) -> Vec3 {
    let [a, b, c] = bytes.map(u32::from);
    let u = a << 4 | b >> 4;
    let v = (b & 15) << 8 | c;
    let (mut x, mut y) = (u as f32 / MAX * 2.0 - 1.0, v as f32 / MAX * 2.0 - 1.0);
    let z = 1.0 - x.abs() - y.abs();
    if z < 0.0 {
        (x, y) = ((1.0 - y.abs()) * sign(x), (1.0 - x.abs()) * sign(y));
    }
    Vec3::new(x, y, z).normalize_or_zero()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every direction comes back within a tenth of a degree, the axes and diagonals included.
    #[test]
    fn round_trips_within_a_tenth_of_a_degree() {
        let mut worst = 0.0f64;
        let mut check = |n: Vec3| {
            let n = n.normalize();
            let back = decode(encode(n));
            // The angle from the cross product in f64: acos near 1 is too coarse in f32.
            let (a, b) = (n.as_dvec3(), back.as_dvec3());
            worst = worst.max(libm::atan2(a.cross(b).length(), a.dot(b)));
        };
        for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
            check(axis);
            check(-axis);
        }
        check(Vec3::ONE);
        check(-Vec3::ONE);
        for i in 0..20_000u32 {
            let f = i as f32;
            check(Vec3::new(
                libm::sinf(f * 1.37),
                libm::cosf(f * 0.71),
                libm::sinf(f * 0.193 + 1.0),
            ));
        }
        let degrees = worst.to_degrees();
        assert!(degrees < 0.1, "worst error {degrees} degrees");
        // A zero normal (none) decodes to a unit vector all the same, never to NaN.
        assert_eq!(decode(encode(Vec3::ZERO)).length(), 1.0);
    }
}
