//! Interpolating vertex keys over the frame: linear between two keys, a uniform Catmull-Rom
//! spline through three or more.
//!
//! Keys are spread evenly over the frame, time 0 to 1: key `k` of `K` sits at `k / (K - 1)`.
//! Times outside the frame hold the first or last key; NaN reads as 0.
//!
//! A Catmull-Rom segment between keys `P_s` and `P_{s+1}` is evaluated as the cubic Bézier curve of
//! control points `P_s`, `P_s + m_s / 3`, `P_{s+1} - m_{s+1} / 3`, `P_{s+1}`, where the tangent
//! `m_k = (P_{k+1} - P_{k-1}) / 2` (one-sided, `P_1 - P_0` and `P_{K-1} - P_{K-2}`, at the ends),
//! by de Casteljau's construction from `lerp(a, b, w) = a + (b - a) w`. That form returns `a`
//! exactly when `a == b`, so keys that are all equal give exactly that key at every time: an
//! object whose keys do not move is the static object, bit for bit.
//!
//! The Bézier form is also what bounds the curve: it stays in the convex hull of its control
//! points, and it deviates from the straight chord `lerp(P_s, P_{s+1}, w)` by at most
//! [`deviation`] — `3/4` of the larger distance of the inner control points from the chord's
//! thirds — which is how far a Catmull-Rom segment can overshoot.

use glam::{DVec3, Vec3};

/// `a + (b - a) * w`: exactly `a` when `a == b`.
#[inline]
pub fn lerp(a: Vec3, b: Vec3, w: f32) -> Vec3 {
    a + (b - a) * w
}

/// `a + (b - a) * w` for one number.
#[inline]
pub fn lerp1(a: f32, b: f32, w: f32) -> f32 {
    a + (b - a) * w
}

/// The segment and the parameter within it of frame time `time` for `keys` keys (at least 2):
/// `(s, w)` with `s` in `[0, keys - 2]` and `w` in `[0, 1]`.
#[inline]
pub fn segment_at(time: f32, keys: u32) -> (u32, f32) {
    let segments = keys.saturating_sub(1).max(1);
    // `!(time > 0)` also sends NaN to the first key.
    let u = if !(time > 0.0) {
        0.0
    } else if time >= 1.0 {
        1.0
    } else {
        time
    };
    if segments == 1 {
        return (0, u);
    }
    let x = u * segments as f32;
    let s = (x as u32).min(segments - 1);
    (s, (x - s as f32).clamp(0.0, 1.0))
}

/// The four Bézier control points of segment `s` of the Catmull-Rom spline through `n` keys
/// (at least two) given by `key`; `None` unless `s + 1 < n`. With two keys the segment is the
/// straight line, whose inner control points are the chord's thirds.
#[inline(always)]
pub fn controls(n: usize, s: usize, key: impl Fn(usize) -> Vec3) -> Option<[Vec3; 4]> {
    if s + 1 >= n {
        return None;
    }
    let last = n - 1;
    let tangent = |k: usize| -> Vec3 {
        if k == 0 {
            key(1) - key(0)
        } else if k == last {
            key(last) - key(last - 1)
        } else {
            (key(k + 1) - key(k - 1)) * 0.5
        }
    };
    let third = 1.0 / 3.0;
    let (p0, p1) = (key(s), key(s + 1));
    Some([p0, p0 + tangent(s) * third, p1 - tangent(s + 1) * third, p1])
}

/// The point at `w` of the cubic Bézier curve `c`, by de Casteljau's construction.
#[inline]
pub fn bezier(c: &[Vec3; 4], w: f32) -> Vec3 {
    let a = lerp(c[0], c[1], w);
    let b = lerp(c[1], c[2], w);
    let d = lerp(c[2], c[3], w);
    let e = lerp(a, b, w);
    let f = lerp(b, d, w);
    lerp(e, f, w)
}

/// An upper bound, in `f64`, on the distance between the Bézier curve `c` and the chord
/// `lerp(c[0], c[3], w)` at the same `w`.
///
/// The chord is the same cubic with control points at its thirds, `L_k = c_0 + (c_3 - c_0) k / 3`,
/// so the difference is `(c_1 - L_1) b_1(w) + (c_2 - L_2) b_2(w)` with the Bernstein weights
/// `b_1 + b_2 = 3 w (1 - w) <= 3/4`.
pub fn deviation(c: &[Vec3; 4]) -> f64 {
    deviation64(&c.map(Vec3::as_dvec3))
}

/// [`deviation`] for control points in `f64`.
pub fn deviation64(c: &[DVec3; 4]) -> f64 {
    let (c0, c1, c2, c3) = (c[0], c[1], c[2], c[3]);
    let l1 = c0 + (c3 - c0) / 3.0;
    let l2 = c0 + (c3 - c0) * 2.0 / 3.0;
    0.75 * libm::sqrt(c1.distance_squared(l1).max(c2.distance_squared(l2)))
}

/// The point at frame time `time` of the path through `keys`: linear for two keys, Catmull-Rom
/// for more, the first key for one. `None` for no keys.
pub fn point_at(keys: &[Vec3], time: f32) -> Option<Vec3> {
    let n = u32::try_from(keys.len()).ok()?;
    match n {
        0 => None,
        1 => Some(keys[0]),
        2 => {
            let (_, w) = segment_at(time, 2);
            Some(lerp(keys[0], keys[1], w))
        }
        _ => {
            let (s, w) = segment_at(time, n);
            Some(bezier(&controls(keys.len(), s as usize, |k| keys[k])?, w))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_cover_the_frame() {
        assert_eq!(segment_at(0.0, 2), (0, 0.0));
        assert_eq!(segment_at(0.25, 2), (0, 0.25));
        assert_eq!(segment_at(1.0, 2), (0, 1.0));
        assert_eq!(segment_at(0.5, 3), (1, 0.0));
        assert_eq!(segment_at(0.75, 3), (1, 0.5));
        assert_eq!(segment_at(1.0, 3), (1, 1.0));
        assert_eq!(segment_at(-3.0, 5), (0, 0.0));
        assert_eq!(segment_at(f32::NAN, 5), (0, 0.0));
        assert_eq!(segment_at(7.0, 5), (3, 1.0));
    }

    #[test]
    fn equal_keys_are_exact() {
        let p = Vec3::new(0.1, -3.7e5, 2.5e-7);
        for n in 1..6 {
            let keys = [p; 6];
            for t in [0.0, 0.123, 0.5, 0.777, 1.0] {
                assert_eq!(point_at(&keys[..n], t), Some(p));
            }
        }
    }

    #[test]
    fn spline_passes_through_keys_and_is_linear_on_a_line() {
        let keys = [Vec3::ZERO, Vec3::X, Vec3::X * 2.0, Vec3::X * 3.0];
        for (k, &p) in keys.iter().enumerate() {
            let got = point_at(&keys, k as f32 / 3.0).unwrap();
            assert!((got - p).length() < 1e-6, "key {k}: {got}");
        }
        // Evenly spaced keys on a line move uniformly: no overshoot, zero deviation.
        let mid = point_at(&keys, 0.5).unwrap();
        assert!((mid - Vec3::X * 1.5).length() < 1e-6);
        assert!(deviation(&controls(4, 1, |k| keys[k]).unwrap()) < 1e-6);
    }

    #[test]
    fn deviation_bounds_the_overshoot() {
        // A sharp turn: the middle key pulls the curve past the chord.
        let keys = [
            Vec3::ZERO,
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
        ];
        for s in 0..2 {
            let c = controls(3, s, |k| keys[k]).unwrap();
            let bound = deviation(&c);
            assert!(bound > 0.01);
            let mut worst = 0.0f64;
            for i in 0..=1000 {
                let w = i as f32 / 1000.0;
                let gap = (bezier(&c, w) - lerp(c[0], c[3], w)).length();
                worst = worst.max(f64::from(gap));
            }
            assert!(worst <= bound + 1e-6, "segment {s}: {worst} > {bound}");
            // The bound is not loose by more than its 3/4 factor allows.
            assert!(worst > bound * 0.3, "segment {s}: {worst} vs {bound}");
        }
    }
}
