//! Bounding spheres of a moving triangle, built so that they provably contain it, and the
//! conservative ray–sphere test that lets a ray skip it.
//!
//! ## Spans
//! Each segment of the motion (between keys `s` and `s + 1`, parameter `w` in `[0, 1]`) is cut
//! into `S` equal *spans* ([`spans_for`]: the fewest, a power of two up to [`MAX_SPANS`], for
//! which the spline strays from the chords of its spans by at most a quarter of the triangle's
//! size). On span `[a, b]` each vertex path is the cubic of control points
//! `P(a,a,a), P(a,a,b), P(a,b,b), P(b,b,b)` (the segment cubic's blossom), ending at the
//! vertex's places `E_{0,i}`, `E_{1,i}` at the span's ends. A curved path of few keys is thus
//! followed by short chords, and its spheres and prisms stay tight.
//!
//! ## The spheres
//! A span gets a sphere at each end: centres `c_0`, `c_1` at the end triangles' centroids, radii
//! `r_0`, `r_1`. At parameter `u` of the span the *interpolated sphere* has centre
//! `lerp(c_0, c_1, u)` and radius `lerp(r_0, r_1, u)`. It holds the triangle at `u`:
//!
//! - the triangle's vertex `V_i(u)` lies within `delta` of the chord point
//!   `L_i(u) = lerp(E_{0,i}, E_{1,i}, u)` ([`deviation`](super::spline::deviation) of the span's
//!   cubic, 0 for linear motion);
//! - `|L_i(u) - c(u)| = |(1 - u)(E_{0,i} - c_0) + u (E_{1,i} - c_1)|
//!   <= (1 - u) |E_{0,i} - c_0| + u |E_{1,i} - c_1|` by the triangle inequality;
//! - so with `r_k = max_i |E_{k,i} - c_k| + delta` every vertex, and therefore the whole
//!   triangle (a sphere is convex), lies in the sphere at `u`.
//!
//! The *whole-motion sphere* has its centre `C` at the middle of the box of all end spheres and
//! radius `R = max over all ends (|c_k - C| + r_k)`: the interpolated sphere at `u` lies within
//! `|c(u) - C| + r(u) <= (1 - u)(|c_0 - C| + r_0) + u (|c_1 - C| + r_1) <= R` of `C`.
//!
//! ## Rounding
//! The bounds are computed in `f64` (the spans' control points too) from the very `f32` keys and
//! control points that the triangle at a time is built from. Each radius is then widened by `2^-16` of the largest
//! coordinate in play (the `f32` evaluation of the curve errs by a few units in the last place of
//! that, at most about `2^-20` relative) and rounded up to the next `f32`; centres are rounded to
//! `f32` first and the radii measured from the rounded centres. The ray test adds its own margin
//! ([`may_meet`]), so that a ray the watertight test would find hitting the triangle is never
//! rejected by a sphere.

use super::spline;
use crate::triangle::Triangle;
use glam::{DVec3, Vec3};

/// A ball.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// The centre.
    pub centre: Vec3,
    /// The radius.
    pub radius: f32,
}

/// One span of a segment (segments are cut into equal spans, so that a curved path is close to
/// the chords of its spans): the interpolated sphere given at the span's two ends, and the margin
/// by which the triangle leaves the straight prism between the span's end triangles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Span {
    /// Centres at the span's start and end.
    pub centre: [Vec3; 2],
    /// Radii at the span's start and end.
    pub radius: [f32; 2],
    /// How far the triangle can be from the prism between the span's end triangles (the
    /// spline's deviation from the span's chords plus rounding); the grid pads cells by it.
    pub pad: f32,
}

impl Span {
    /// A span at rest at the origin (to fill storage before [`bound_motion`] writes it).
    pub const ZERO: Self = Self {
        centre: [Vec3::ZERO; 2],
        radius: [0.0; 2],
        pad: 0.0,
    };

    /// The box of the span's two end spheres, which holds every interpolated sphere between
    /// them (centre and radius are linear in the parameter).
    #[inline]
    pub fn sphere_box(&self) -> (Vec3, Vec3) {
        let (r, q) = (Vec3::splat(self.radius[0]), Vec3::splat(self.radius[1]));
        let lo = (self.centre[0] - r).min(self.centre[1] - q);
        let hi = (self.centre[0] + r).max(self.centre[1] + q);
        (lo, hi)
    }

    /// The interpolated sphere at parameter `w` of the span.
    #[inline]
    pub fn at(&self, w: f32) -> Sphere {
        Sphere {
            centre: spline::lerp(self.centre[0], self.centre[1], w),
            radius: spline::lerp1(self.radius[0], self.radius[1], w),
        }
    }
}

/// The most spans per segment.
pub const MAX_SPANS: u32 = 16;

/// Relative margin for rounding (see the module documentation).
const MARGIN: f64 = 1.0 / 65_536.0;

type P64 = DVec3;

fn f64s(v: Vec3) -> P64 {
    v.as_dvec3()
}

fn dist(a: P64, b: P64) -> f64 {
    a.distance(b)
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
        libm::nextafterf(f, f32::INFINITY)
    }
}

fn round_centre(c: P64) -> Vec3 {
    c.as_vec3()
}

/// The Bézier control points of vertex `i` on segment `s` of `keys`.
#[inline(always)]
pub(crate) fn vertex_controls(keys: &[Triangle], s: usize, i: usize) -> Option<[Vec3; 4]> {
    spline::controls(keys.len(), s, |k| keys[k].v[i])
}

/// The blossom (polar form) `P(u0, u1, u2)` of the cubic Bézier `c`: de Casteljau's construction
/// with a different parameter at each level. The sub-curve over `[a, b]` has control points
/// `P(a,a,a), P(a,a,b), P(a,b,b), P(b,b,b)`.
fn blossom(c: &[P64; 4], u: [f64; 3]) -> P64 {
    let lerp = |p: P64, q: P64, w: f64| p + (q - p) * w;
    let l1 = [
        lerp(c[0], c[1], u[0]),
        lerp(c[1], c[2], u[0]),
        lerp(c[2], c[3], u[0]),
    ];
    let l2 = [lerp(l1[0], l1[1], u[1]), lerp(l1[1], l1[2], u[1])];
    lerp(l2[0], l2[1], u[2])
}

/// The control points of the sub-curve of `c` over `[a, b]`.
fn sub_curve(c: &[P64; 4], a: f64, b: f64) -> [P64; 4] {
    [
        blossom(c, [a, a, a]),
        blossom(c, [a, a, b]),
        blossom(c, [a, b, b]),
        blossom(c, [b, b, b]),
    ]
}

/// Every vertex's path on every segment of `keys` as a cubic in `f64`: the segment's control
/// points, or for two keys the straight line (its thirds).
fn curves(keys: &[Triangle]) -> Option<impl Iterator<Item = [[P64; 4]; 3]> + '_> {
    let n = keys.len();
    for s in 0..n - 1 {
        for i in 0..3 {
            vertex_controls(keys, s, i)?;
        }
    }
    Some((0..n - 1).map(move |s| {
        [0, 1, 2].map(|i| {
            let c = vertex_controls(keys, s, i).unwrap_or([keys[s].v[i]; 4]);
            if n == 2 {
                let (p, q) = (f64s(c[0]), f64s(c[3]));
                let third = |w: f64| p + (q - p) * w;
                [p, third(1.0 / 3.0), third(2.0 / 3.0), q]
            } else {
                c.map(f64s)
            }
        })
    }))
}

/// The spans per segment [`bound_motion`] uses for `keys`: the fewest (a power of two up to
/// [`MAX_SPANS`]) for which the spline leaves the chords of its spans by at most a quarter of the
/// triangle's own size. Two keys (straight paths) need one.
pub fn spans_for(keys: &[Triangle]) -> u32 {
    if keys.len() <= 2 || !keys.iter().all(Triangle::is_finite) {
        return 1;
    }
    let size = keys
        .iter()
        .map(|t| {
            let c = (f64s(t.v[0]) + f64s(t.v[1]) + f64s(t.v[2])) / 3.0;
            t.v.iter().map(|&v| dist(f64s(v), c)).fold(0.0, f64::max)
        })
        .fold(f64::INFINITY, f64::min);
    let Some(all) = curves(keys) else {
        return 1;
    };
    // Motion of a few keys (the usual case) keeps its curves at hand for every span count; a
    // longer one computes them again for each.
    let mut few: heapless::Vec<[[P64; 4]; 3], CACHED_SEGMENTS> = heapless::Vec::new();
    let cached = keys.len() - 1 <= CACHED_SEGMENTS && all.into_iter().all(|c| few.push(c).is_ok());
    let worst_at = |spans: u32| {
        let h = 1.0 / f64::from(spans);
        let worst = |c: &[P64; 4]| {
            (0..spans)
                .map(|j| {
                    let (a, b) = (f64::from(j) * h, f64::from(j + 1) * h);
                    spline::deviation64(&sub_curve(c, a, b))
                })
                .fold(0.0, f64::max)
        };
        if cached {
            few.iter().flatten().map(worst).fold(0.0, f64::max)
        } else {
            curves(keys)
                .into_iter()
                .flatten()
                .flat_map(|seg| seg.into_iter())
                .map(|c| worst(&c))
                .fold(0.0, f64::max)
        }
    };
    let mut spans = 1;
    while spans < MAX_SPANS {
        if worst_at(spans) <= 0.25 * size {
            break;
        }
        spans *= 2;
    }
    spans
}

/// The most segments whose curves [`spans_for`] keeps at hand.
const CACHED_SEGMENTS: usize = 8;

/// Writes the bound of every span of the motion through `keys` (at least two key triangles, all
/// finite) into `spans` (`spans_per_segment` per segment, segment by segment), and returns the
/// whole-motion sphere; `None` if the keys are too few or not finite, or `spans` has the wrong
/// length.
pub fn bound_motion(
    keys: &[Triangle],
    spans_per_segment: u32,
    spans: &mut [Span],
) -> Option<Sphere> {
    let n = keys.len();
    let per = spans_per_segment as usize;
    if n < 2
        || !(1..=MAX_SPANS).contains(&spans_per_segment)
        || spans.len() != (n - 1) * per
        || !keys.iter().all(Triangle::is_finite)
    {
        return None;
    }
    let mut lo = DVec3::INFINITY;
    let mut hi = DVec3::NEG_INFINITY;
    let h = 1.0 / f64::from(spans_per_segment);
    for (s, paths) in curves(keys)?.enumerate() {
        // The largest coordinate among the control points: the scale of the rounding.
        let magnitude = paths
            .iter()
            .flatten()
            .flat_map(|p| p.to_array())
            .fold(0.0f64, |m, x| m.max(x.abs()));
        for j in 0..per {
            let (a, b) = (j as f64 * h, (j + 1) as f64 * h);
            let sub = paths.map(|c| sub_curve(&c, a, b));
            let delta = sub.iter().map(spline::deviation64).fold(0.0f64, f64::max);
            let pad = delta + magnitude * MARGIN;
            let mut centre = [Vec3::ZERO; 2];
            let mut radius = [0.0f32; 2];
            for (k, end) in [0, 3].into_iter().enumerate() {
                let v = [sub[0][end], sub[1][end], sub[2][end]];
                let exact = (v[0] + v[1] + v[2]) / 3.0;
                centre[k] = round_centre(exact);
                let cf = f64s(centre[k]);
                let r = v.iter().map(|&p| dist(p, cf)).fold(0.0, f64::max) + pad;
                radius[k] = round_up(r);
                lo = lo.min(cf - f64::from(radius[k]));
                hi = hi.max(cf + f64::from(radius[k]));
            }
            *spans.get_mut(s * per + j)? = Span {
                centre,
                radius,
                pad: round_up(pad),
            };
        }
    }
    let centre = round_centre((lo + hi) * 0.5);
    let cf = f64s(centre);
    let mut r = 0.0f64;
    for span in spans.iter() {
        for k in 0..2 {
            r = r.max(dist(f64s(span.centre[k]), cf) + f64::from(span.radius[k]));
        }
    }
    let sphere = Sphere {
        centre,
        radius: round_up(r + max_abs(centre) * MARGIN),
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
    SphereRay::new(origin, dir, tmin, tmax).may_meet(centre, radius)
}

/// A ray prepared for many sphere tests: the reciprocal of its squared length and the magnitude
/// of its origin, computed once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SphereRay {
    origin: Vec3,
    dir: Vec3,
    inv_len2: f32,
    origin_mag: f32,
    tmin: f32,
    tmax: f32,
}

impl SphereRay {
    /// Prepares the segment `(tmin, tmax)` of `origin + t dir`.
    #[inline]
    pub fn new(origin: Vec3, dir: Vec3, tmin: f32, tmax: f32) -> Self {
        Self {
            origin,
            dir,
            inv_len2: 1.0 / dir.dot(dir),
            origin_mag: origin.abs().max_element(),
            tmin,
            tmax,
        }
    }

    /// The same ray with another interval end.
    #[inline]
    pub fn with_tmax(self, tmax: f32) -> Self {
        Self { tmax, ..self }
    }

    /// Whether this was prepared from the ray `origin + t dir` starting at `tmin` (bit for bit).
    #[inline(always)]
    pub fn is_for(&self, origin: Vec3, dir: Vec3, tmin: f32) -> bool {
        let bits = |v: Vec3| v.to_array().map(f32::to_bits);
        bits(self.origin) == bits(origin)
            && bits(self.dir) == bits(dir)
            && self.tmin.to_bits() == tmin.to_bits()
    }

    /// [`may_meet`] for this ray. The closest parameter is found with the reciprocal rather than
    /// a division: an error of a few units in the last place in it raises the distance only by
    /// their square, far inside the margin.
    #[inline]
    pub fn may_meet(&self, centre: Vec3, radius: f32) -> bool {
        let oc = self.origin - centre;
        let s = -oc.dot(self.dir) * self.inv_len2;
        if !s.is_finite() {
            return true;
        }
        let s = s.max(self.tmin).min(self.tmax);
        let ds = self.dir * s;
        let q = oc + ds;
        let scale = self.origin_mag
            + centre.abs().max_element()
            + oc.abs().max_element()
            + ds.abs().max_element()
            + radius;
        let limit = radius + scale * (1.0 / 65_536.0);
        !(q.dot(q) > limit * limit)
    }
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
        let mut span = [Span::ZERO];
        let whole = bound_motion(&[t, t], 1, &mut span).unwrap();
        let c = Vec3::new(1.0 / 3.0, 1.0 / 3.0, 0.0);
        assert!((span[0].centre[0] - c).length() < 1e-6);
        let r = (Vec3::X - c).length();
        assert!(span[0].radius[0] >= r && span[0].radius[0] < r * 1.001);
        assert!(whole.radius >= r && whole.radius < r * 1.001);
        assert!(bound_motion(&[t], 1, &mut []).is_none());
        assert!(bound_motion(&[t, t], 1, &mut []).is_none());
        assert!(bound_motion(&[t, t], 2, &mut span).is_none());
        assert_eq!(spans_for(&[t, t, t]), 1);
    }

    #[test]
    fn curved_paths_get_more_spans() {
        let t = Triangle::new(Vec3::ZERO, Vec3::X * 0.01, Vec3::Y * 0.01);
        let moved = |p: Vec3| Triangle {
            v: t.v.map(|v| v + p),
        };
        // A sharp turn, far against the triangle's size.
        let keys = [
            moved(Vec3::ZERO),
            moved(Vec3::X),
            moved(Vec3::new(1.0, 1.0, 0.0)),
        ];
        let n = spans_for(&keys);
        assert_eq!(n, MAX_SPANS);
        let mut spans = [Span::ZERO; 2 * MAX_SPANS as usize];
        bound_motion(&keys, n, &mut spans).unwrap();
        let mut one = [Span::ZERO; 2];
        bound_motion(&keys, 1, &mut one).unwrap();
        // Sixteen spans leave the chords 256 times less.
        assert!(spans.iter().all(|s| s.pad < one[0].pad / 100.0));
    }
}
