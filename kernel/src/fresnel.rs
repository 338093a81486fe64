//! Refraction and reflection at a dielectric interface: Snell's law, the exact unpolarized
//! Fresnel reflectance, and Schlick's approximation of it.
//!
//! `eta` is the ratio `n_incident / n_transmitted` of the indices on either side. With `cos_i`
//! the cosine between the incident direction (reversed) and the normal on the incident side,
//! Snell's law gives `sin_t = eta sin_i`; past the critical angle (`sin_t > 1`) all light is
//! reflected (total internal reflection).
//!
//! The exact reflectance averages the two polarizations:
//! `r_s = (eta cos_i - cos_t) / (eta cos_i + cos_t)`, `r_p = (cos_i - eta cos_t) / (cos_i + eta
//! cos_t)`, `R = (r_s^2 + r_p^2) / 2`. Schlick's approximation is
//! `R0 + (1 - R0)(1 - c)^5` with `R0 = ((1 - eta) / (1 + eta))^2`, where `c` is `cos_i` going
//! from the denser medium's outside and `cos_t` from inside (so that it, too, reaches 1 at the
//! critical angle). Its error against the exact term for glass (n = 1.5, either side) stays
//! below 0.04 at every angle of incidence; the largest, sampled every 0.01 degree, is 0.0357, at
//! 85 degrees from air.

use glam::Vec3;

/// The refracted unit direction of unit direction `d` through a surface of unit normal `n`
/// (facing against `d`), for the index ratio `eta`; `None` past the critical angle.
pub fn refract(d: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    // Equal indices: no interface at all, bit for bit.
    if eta == 1.0 {
        return Some(d);
    }
    let cos_i = -d.dot(n);
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    if !(sin2_t <= 1.0) {
        return None;
    }
    let cos_t = libm::sqrtf(1.0 - sin2_t);
    Some(d * eta + n * (eta * cos_i - cos_t))
}

/// The cosine of the transmitted angle for incidence cosine `cos_i` and ratio `eta`, or `None`
/// past the critical angle.
pub fn cos_transmitted(cos_i: f32, eta: f32) -> Option<f32> {
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    (sin2_t <= 1.0).then(|| libm::sqrtf(1.0 - sin2_t))
}

/// The s- and p-polarized amplitude reflection coefficients, or `None` past the critical angle.
pub fn amplitudes(cos_i: f32, eta: f32) -> Option<(f32, f32)> {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let cos_t = cos_transmitted(cos_i, eta)?;
    let rs = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let rp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    Some((rs, rp))
}

/// The exact unpolarized reflectance; 1 past the critical angle.
pub fn exact(cos_i: f32, eta: f32) -> f32 {
    if eta == 1.0 {
        return 0.0;
    }
    match amplitudes(cos_i, eta) {
        Some((rs, rp)) => 0.5 * (rs * rs + rp * rp),
        None => 1.0,
    }
}

/// Schlick's approximation of the reflectance; 1 past the critical angle.
pub fn schlick(cos_i: f32, eta: f32) -> f32 {
    if eta == 1.0 {
        return 0.0;
    }
    let cos_i = cos_i.clamp(0.0, 1.0);
    let Some(cos_t) = cos_transmitted(cos_i, eta) else {
        return 1.0;
    };
    let r0 = (1.0 - eta) / (1.0 + eta);
    let r0 = r0 * r0;
    // The cosine on the side of the less dense medium.
    let c = if eta > 1.0 { cos_t } else { cos_i };
    let m = 1.0 - c;
    r0 + (1.0 - r0) * (m * m * m * m * m)
}

#[cfg(test)]
mod tests {
    use super::*;

    const N: f32 = 1.5;

    fn deg(a: f32) -> f32 {
        libm::cosf(a * core::f32::consts::PI / 180.0)
    }

    #[test]
    fn normal_incidence_glass() {
        assert!((exact(1.0, 1.0 / N) - 0.04).abs() < 1e-6);
        assert!((exact(1.0, N) - 0.04).abs() < 1e-6);
        assert!((schlick(1.0, 1.0 / N) - 0.04).abs() < 1e-6);
    }

    #[test]
    fn brewster_angle_kills_p() {
        // tan(theta_B) = n: 56.31 degrees from air into glass.
        let theta_b = libm::atanf(N);
        let (rs, rp) = amplitudes(libm::cosf(theta_b), 1.0 / N).unwrap();
        assert!(rp.abs() < 1e-6, "{rp}");
        assert!(rs.abs() > 0.1);
        assert!((theta_b.to_degrees() - 56.31).abs() < 0.01);
    }

    #[test]
    fn total_internal_reflection_past_the_critical_angle() {
        // sin(theta_c) = 1/n: 41.81 degrees inside glass.
        let theta_c = libm::asinf(1.0 / N).to_degrees();
        assert!((theta_c - 41.81).abs() < 0.01);
        for a in [41.9f32, 45.0, 60.0, 89.9] {
            assert_eq!(exact(deg(a), N), 1.0, "{a}");
            assert_eq!(schlick(deg(a), N), 1.0, "{a}");
            assert!(
                refract(
                    Vec3::new(libm::sinf(a.to_radians()), -deg(a), 0.0),
                    Vec3::Y,
                    N
                )
                .is_none()
            );
        }
        assert!(exact(deg(41.7), N) < 1.0);
    }

    /// R from the reflected amplitudes and T from the transmitted ones (with the flux factor
    /// `n_t cos_t / (n_i cos_i)`) add up to one: energy is conserved at every angle.
    #[test]
    fn reflectance_and_transmittance_sum_to_one() {
        for k in 0..=89 {
            let c = deg(k as f32);
            for eta in [1.0 / N, N, 1.0 / 2.4, 1.0001] {
                let r = exact(c, eta);
                assert!((0.0..=1.0).contains(&r), "{k} {eta}: {r}");
                let Some(cos_t) = cos_transmitted(c, eta) else {
                    assert_eq!(r, 1.0);
                    continue;
                };
                let ts = 2.0 * eta * c / (eta * c + cos_t);
                let tp = 2.0 * eta * c / (c + eta * cos_t);
                let t = 0.5 * (ts * ts + tp * tp) * cos_t / (eta * c);
                assert!((r + t - 1.0).abs() < 1e-4, "{k} {eta}: R {r} T {t}");
            }
        }
    }

    #[test]
    fn snell_reverses() {
        let d = Vec3::new(0.6, -0.8, 0.0);
        let t = refract(d, Vec3::Y, 1.0 / N).unwrap();
        // sin_t = sin_i / n.
        assert!((t.x - 0.6 / N).abs() < 1e-6 && (t.length() - 1.0).abs() < 1e-6);
        // Going back out along -t returns along -d.
        let back = refract(-t, -Vec3::Y, N).unwrap();
        assert!((back + d).length() < 1e-5, "{back}");
    }

    #[test]
    fn index_one_goes_straight() {
        for d in [
            Vec3::new(0.6, -0.8, 0.0),
            Vec3::new(0.0, -1.0, 0.0),
            Vec3::new(0.999, -0.0447, 0.0).normalize(),
        ] {
            let t = refract(d, Vec3::Y, 1.0).unwrap();
            assert_eq!(
                t.to_array().map(f32::to_bits),
                d.to_array().map(f32::to_bits),
                "{d}"
            );
            assert_eq!(exact(-d.y, 1.0), 0.0);
        }
    }

    #[test]
    fn extremes_stay_finite() {
        for eta in [1.0 + 1e-6, 1.0 - 1e-6, 1.0 / 10.0, 10.0, 1.0 / 100.0] {
            for c in [0.0f32, 1e-7, 0.5, 1.0] {
                let r = exact(c, eta);
                assert!(r.is_finite() && (0.0..=1.0).contains(&r), "{eta} {c} {r}");
                let s = schlick(c, eta);
                assert!(s.is_finite() && (0.0..=1.0).contains(&s), "{eta} {c} {s}");
            }
        }
        // Grazing incidence reflects everything.
        assert!((exact(0.0, 1.0 / N) - 1.0).abs() < 1e-6);
        // At the critical angle (as close as f32 gets), R reaches 1. Its slope is infinite there,
        // so the last place of the cosine moves R by about 1e-3.
        let c = libm::sqrtf(1.0 - 1.0 / (N * N));
        assert!(exact(c, N) > 0.99, "{}", exact(c, N));
    }

    /// Schlick's largest error against the exact term, glass both ways, sampled finely.
    #[test]
    fn schlick_error_is_small() {
        let mut worst = 0.0f32;
        for k in 0..=9000 {
            let c = deg(k as f32 / 100.0);
            for eta in [1.0 / N, N] {
                worst = worst.max((schlick(c, eta) - exact(c, eta)).abs());
            }
        }
        // The bound the module promises (measured: 0.0357, from air at 85 degrees).
        assert!(worst < 0.04, "{worst}");
    }
}
