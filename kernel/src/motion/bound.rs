//! Bounding spheres of a moving triangle, built so that they provably contain it, and the
//! conservative ray–sphere test that lets a ray skip it.
//!
//! ## The spheres
//! Segment `s` of the motion (between keys `s` and `s + 1`) gets a sphere at each end: centres
//! `c_0`, `c_1` at the key triangles' centroids, radii `r_0`, `r_1`. At parameter `w` of the
//! segment the *interpolated sphere* has centre `lerp(c_0, c_1, w)` and radius `lerp(r_0, r_1, w)`.
//! It holds the triangle at `w`:
//!
//! - the triangle's vertex `V_i(w)` lies within `delta` of the chord point
//!   `L_i(w) = lerp(P_{s,i}, P_{s+1,i}, w)` ([`deviation`](super::spline::deviation), 0 for linear
//!   motion);
//! - `|L_i(w) - c(w)| = |(1 - w)(P_{s,i} - c_0) + w (P_{s+1,i} - c_1)|
//!   <= (1 - w) |P_{s,i} - c_0| + w |P_{s+1,i} - c_1|` by the triangle inequality;
//! - so with `r_k = max_i |P_{s+k,i} - c_k| + delta` every vertex, and therefore the whole
//!   triangle (a sphere is convex), lies in the sphere at `w`.
//!
//! The *whole-motion sphere* has its centre `C` at the middle of the box of all end spheres and
//! radius `R = max over all ends (|c_k - C| + r_k)`: the interpolated sphere at `w` lies within
//! `|c(w) - C| + r(w) <= (1 - w)(|c_0 - C| + r_0) + w (|c_1 - C| + r_1) <= R` of `C`.
//!
//! ## Rounding
//! The bounds are computed in `f64` from the very `f32` keys and control points that the
//! triangle at a time is built from. Each radius is then widened by `2^-16` of the largest
//! coordinate in play (the `f32` evaluation of the curve errs by a few units in the last place of
//! that, at most about `2^-20` relative) and rounded up to the next `f32`; centres are rounded to
//! `f32` first and the radii measured from the rounded centres. The ray test adds its own margin
//! ([`may_meet`]), so that a ray the watertight test would find hitting the triangle is never
//! rejected by a sphere.

use super::spline;
use crate::triangle::Triangle;
use glam::Vec3;

/// A ball.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// The centre.
    pub centre: Vec3,
    /// The radius.
    pub radius: f32,
}

/// One motion segment between two keys: the inner Bézier control points of its vertices' paths,
/// its interpolated sphere given at its two ends, and the margin by which its path leaves the
/// straight prism between its key triangles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// The second and third Bézier control points of each vertex's path (with the two keys, the
    /// segment's cubic), precomputed so that building the triangle at a time reads two keys and
    /// this; unused by linear (two-key) motion.
    pub inner: [[Vec3; 3]; 2],
    /// Centres at the segment's start and end.
    pub centre: [Vec3; 2],
    /// Radii at the segment's start and end.
    pub radius: [f32; 2],
    /// How far the triangle can be from the prism swept by linear interpolation between the key
    /// triangles (the spline's overshoot plus rounding); the grid pads cells by it.
    pub pad: f32,
}

impl Segment {
    /// A segment at rest at the origin (to fill storage before [`bound_motion`] writes it).
    pub const ZERO: Self = Self {
        inner: [[Vec3::ZERO; 3]; 2],
        centre: [Vec3::ZERO; 2],
        radius: [0.0; 2],
        pad: 0.0,
    };

    /// The interpolated sphere at parameter `w` of the segment.
    #[inline]
    pub fn at(&self, w: f32) -> Sphere {
        Sphere {
            centre: spline::lerp(self.centre[0], self.centre[1], w),
            radius: spline::lerp1(self.radius[0], self.radius[1], w),
        }
    }
}

/// Relative margin for rounding (see the module documentation).
const MARGIN: f64 = 1.0 / 65_536.0;

fn f64s(v: Vec3) -> [f64; 3] {
    [f64::from(v.x), f64::from(v.y), f64::from(v.z)]
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    libm::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
}

fn max_abs(v: Vec3) -> f64 {
    f64::from(v.abs().max_element())
}

/// The smallest `f32` at or above `x` (finite `x >= 0`).
fn round_up(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) >= x {
        f
    } else {
        crate::brute::next_up(f)
    }
}

fn round_centre(c: [f64; 3]) -> (Vec3, f64) {
    let f = Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32);
    (f, dist(c, f64s(f)))
}

/// The Bézier control points of vertex `i` on segment `s` of `keys`.
pub(crate) fn vertex_controls(keys: &[Triangle], s: usize, i: usize) -> Option<[Vec3; 4]> {
    spline::controls(keys.len(), s, |k| keys[k].v[i])
}

/// Writes the bound of every segment of the motion through `keys` (at least two key triangles,
/// all finite) into `segments` (one per segment) and returns the whole-motion sphere; `None` if
/// the keys are too few, not finite, or `segments` has the wrong length.
pub fn bound_motion(keys: &[Triangle], segments: &mut [Segment]) -> Option<Sphere> {
    if keys.len() < 2 || segments.len() != keys.len() - 1 || !keys.iter().all(Triangle::is_finite) {
        return None;
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for (s, out) in segments.iter_mut().enumerate() {
        let ends = [&keys[s], &keys[s + 1]];
        let mut delta = 0.0f64;
        let mut magnitude = 0.0f64;
        let controls = [0, 1, 2].map(|i| vertex_controls(keys, s, i));
        let [Some(c0), Some(c1), Some(c2)] = controls else {
            return None;
        };
        let controls = [c0, c1, c2];
        let inner = [controls.map(|c| c[1]), controls.map(|c| c[2])];
        for (i, c) in controls.iter().enumerate() {
            if keys.len() > 2 {
                delta = delta.max(spline::deviation(c));
                magnitude = c.iter().fold(magnitude, |m, &p| m.max(max_abs(p)));
            } else {
                magnitude = magnitude
                    .max(max_abs(ends[0].v[i]))
                    .max(max_abs(ends[1].v[i]));
            }
        }
        let pad = delta + magnitude * MARGIN;
        let mut centre = [Vec3::ZERO; 2];
        let mut radius = [0.0f32; 2];
        for k in 0..2 {
            let v = ends[k].v.map(f64s);
            let exact = [0, 1, 2].map(|a| (v[0][a] + v[1][a] + v[2][a]) / 3.0);
            let (c, _) = round_centre(exact);
            let cf = f64s(c);
            let r = v.iter().map(|&p| dist(p, cf)).fold(0.0, f64::max) + pad;
            centre[k] = c;
            radius[k] = round_up(r);
            for a in 0..3 {
                lo[a] = lo[a].min(cf[a] - f64::from(radius[k]));
                hi[a] = hi[a].max(cf[a] + f64::from(radius[k]));
            }
        }
        *out = Segment {
            inner,
            centre,
            radius,
            pad: round_up(pad),
        };
    }
    let exact = [0, 1, 2].map(|a| (lo[a] + hi[a]) * 0.5);
    let (c, _) = round_centre(exact);
    let cf = f64s(c);
    let mut r = 0.0f64;
    for seg in segments.iter() {
        for k in 0..2 {
            r = r.max(dist(f64s(seg.centre[k]), cf) + f64::from(seg.radius[k]));
        }
    }
    let r = r + max_abs(c) * MARGIN;
    let sphere = Sphere {
        centre: c,
        radius: round_up(r),
    };
    (sphere.centre.is_finite() && sphere.radius.is_finite()).then_some(sphere)
}

/// Whether the segment `(tmin, tmax)` of the ray `origin + t dir` may come within `radius` of
/// `centre`: `false` only when it certainly does not, by more than the rounding of this test and
/// of the watertight triangle test. Any NaN answers `true`.
///
/// The closest point of the line to the centre is clamped into the interval, which is exact for
/// a segment (the distance is convex in `t`); the margin is `2^-16` of the magnitudes involved,
/// far above the few units in the last place by which either test can err.
#[inline]
pub fn may_meet(centre: Vec3, radius: f32, origin: Vec3, dir: Vec3, tmin: f32, tmax: f32) -> bool {
    let oc = origin - centre;
    let dd = dir.dot(dir);
    let s = -oc.dot(dir) / dd;
    if !s.is_finite() {
        return true;
    }
    let s = s.max(tmin).min(tmax);
    let ds = dir * s;
    let q = oc + ds;
    let scale = origin.abs().max_element()
        + centre.abs().max_element()
        + oc.abs().max_element()
        + ds.abs().max_element()
        + radius;
    let limit = radius + scale * (1.0 / 65_536.0);
    !(q.dot(q) > limit * limit)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ray_sphere_cases() {
        let c = Vec3::new(0.0, 0.0, 5.0);
        // Through the centre, tangent, and missing by a little.
        assert!(may_meet(c, 1.0, Vec3::ZERO, Vec3::Z, 0.0, f32::INFINITY));
        assert!(may_meet(c, 1.0, Vec3::X, Vec3::Z, 0.0, f32::INFINITY));
        assert!(!may_meet(
            c,
            1.0,
            Vec3::X * 1.01,
            Vec3::Z,
            0.0,
            f32::INFINITY
        ));
        // The interval ends before the sphere, or starts after it.
        assert!(!may_meet(c, 1.0, Vec3::ZERO, Vec3::Z, 0.0, 3.9));
        assert!(may_meet(c, 1.0, Vec3::ZERO, Vec3::Z, 0.0, 4.1));
        assert!(!may_meet(c, 1.0, Vec3::ZERO, Vec3::Z, 6.1, f32::INFINITY));
        // Away from the sphere.
        assert!(!may_meet(c, 1.0, Vec3::ZERO, -Vec3::Z, 0.0, f32::INFINITY));
        // Degenerate input is never rejected.
        assert!(may_meet(c, 1.0, Vec3::ZERO, Vec3::ZERO, 0.0, f32::INFINITY));
        assert!(may_meet(
            c,
            f32::NAN,
            Vec3::ZERO,
            Vec3::X,
            0.0,
            f32::INFINITY
        ));
    }

    #[test]
    fn static_keys_bound_the_triangle_tightly() {
        let t = Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y);
        let mut seg = [Segment::ZERO];
        let whole = bound_motion(&[t, t], &mut seg).unwrap();
        let c = Vec3::new(1.0 / 3.0, 1.0 / 3.0, 0.0);
        assert!((seg[0].centre[0] - c).length() < 1e-6);
        let r = (Vec3::X - c).length();
        assert!(seg[0].radius[0] >= r && seg[0].radius[0] < r * 1.001);
        assert!(whole.radius >= r && whole.radius < r * 1.001);
        assert!(bound_motion(&[t], &mut []).is_none());
        assert!(bound_motion(&[t, t], &mut []).is_none());
    }
}
