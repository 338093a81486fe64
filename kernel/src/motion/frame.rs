//! Moving objects that are one rest pose under an affine map of time: a grid that moves with them.
//!
//! An object keyed by whole transforms (`motion.transforms`) has every vertex key `P_k = A_k v +
//! b_k` for its rest-pose vertex `v`. The spline through the keys is linear in them, so in real
//! arithmetic every vertex follows `A(t) v + b(t)`, where `(A(t), b(t))` is the same spline
//! through the affine keys at the same parameter. Seen from the object, nothing moves: one grid
//! over the rest pose serves every time, however far the object travels or turns, with the
//! references and the build of a static object. A ray of time `t` is carried into the rest pose
//! by `(A(t), b(t))^-1` (in `f64`) and walks that grid; every triangle it finds is still tested
//! where it is, by the moving triangle's own test at the ray's time, so each hit is the hit of
//! the grid over the whole motion and of brute force, bit for bit.
//!
//! What makes the walk find every hit is a pad: the rest-pose grid lists each triangle in every
//! cell within [`Frame::pad`] of it, and a ray is carried into the rest pose only when everything
//! that separates its hits from the rest-pose triangles stays inside that pad:
//!
//! - how far the moving triangle, as the kernel interpolates it in `f32`, can be from the affine
//!   path ([`Frame::error`]: how far its keys and their inner control points are from the
//!   affine ones applied to the rest pose, measured in `f64`, plus the interpolation's rounding);
//! - how far a reported hit can lie from that triangle (the watertight test's rounding, relative
//!   to the coordinates seen from the ray's origin);
//! - both carried through `A(t)^-1` (its infinity norm), plus the rounding of the carried ray
//!   and of its walk in the rest pose.
//!
//! Each is bounded with a margin (16 units in the last place where a handful suffice), and the
//! pad is a few times the bound for rays from anywhere within the scene's reach (the keys'
//! measured distance from the affine path only 1.25 times: it is measured, not estimated). A
//! ray for which the bound does not hold (an origin much further away, a nearly singular
//! `A(t)`) is tested against the object's triangles one by one, which is never wrong. An object
//! whose affine keys turn out not to describe its triangles, or whose map is badly conditioned
//! somewhere in the frame, gets no frame at all ([`Frame::measure`]) and stays in the
//! world-space grids.
//!
//! Nothing asks the keys to be affine images of the rest pose, only the pad to hold how far
//! they are: a part of a deforming object, under the affine maps that fit it best, is a frame
//! too. Its MB triangles need not be consecutive; it lists them ([`Members::Listed`]). Many
//! frames are met through a grid over their boxes ([`Frames::with_top`]), a few in the order
//! the ray enters their boxes, and either way a frame that cannot hold a hit before the best
//! one so far is not carried.

use super::{Motion, spline};
use crate::aabb::Aabb;
use crate::grid::Grid;
use crate::primitives::{Intersector, Listing};
use crate::ray::Ray;
use crate::triangle::{Hit, ShearedRay, Triangle};
use glam::{DMat3, DVec3, Vec3};

/// The unit roundoff of `f32`.
const EPS: f64 = f32::EPSILON as f64 / 2.0;

/// The margin, in units of [`EPS`], on every rounding the pad must absorb.
const ROUNDINGS: f64 = 16.0;

/// The least pad of a rest-pose grid, as a fraction of the rest pose's largest coordinate.
const MIN_PAD: f64 = 1.0 / 65536.0;

/// How many times the largest rounding of a ray from within the scene's reach the pad holds.
const PAD_MARGIN: f64 = 4.0;

/// How many times the largest distance of the vertices from the affine path, through `A(t)^-1`
/// at the checked times, the pad holds: the distance is measured, not estimated, and only the
/// norm between the checked times can add to it.
const FIT_MARGIN: f64 = 1.25;

/// The largest condition number of `A(t)` a ray is carried through.
const MAX_CONDITION: f64 = 1e6;

/// The most frames one ray is sorted through ([`Frames::closest_with`]).
pub const MET: usize = 32;

/// How far past the best hit, relative to its parameter, a frame's entry must lie to be left
/// out.
const ENTRY_SLACK: f32 = 1.0 / 256.0;

/// Times of the frame at which [`Frame::measure`] checks the map's conditioning.
const CHECKS: u32 = 256;

/// One key of an object's motion: the affine map `v -> linear * v + shift` from its rest pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AffineKey {
    /// The linear part.
    pub linear: DMat3,
    /// The translation.
    pub shift: DVec3,
}

impl AffineKey {
    /// The image of `p`.
    pub fn apply(&self, p: DVec3) -> DVec3 {
        self.linear * p + self.shift
    }

    fn to_array(self) -> [f64; 12] {
        let m = self.linear.to_cols_array();
        let s = self.shift.to_array();
        core::array::from_fn(|i| if i < 9 { m[i] } else { s[i - 9] })
    }

    fn from_array(a: [f64; 12]) -> Self {
        let mut m = [0.0; 9];
        m.copy_from_slice(&a[..9]);
        Self {
            linear: DMat3::from_cols_array(&m),
            shift: DVec3::new(a[9], a[10], a[11]),
        }
    }
}

/// The affine map at frame time `time` of the spline through `keys` (at least two): the
/// real-number value of the very spline the kernel evaluates for vertices ([`spline`]), at the
/// same `f32` parameter, with the same coefficients (the `f32` third included).
pub fn affine_at(keys: &[AffineKey], time: f32) -> Option<AffineKey> {
    affine_at_with(keys, None, time)
}

/// [`affine_at`], with the inner control points of each segment of `keys` taken from `inner`
/// ([`fill_controls`]) when it has them: the same values, not computed again.
#[inline]
fn affine_at_with(
    keys: &[AffineKey],
    inner: Option<&[[AffineKey; 2]]>,
    time: f32,
) -> Option<AffineKey> {
    let n = keys.len();
    if n < 2 {
        return None;
    }
    let (s, w) = spline::segment_at(time, u32::try_from(n).ok()?);
    let (s, w) = (s as usize, f64::from(w));
    let lerp = |a: [f64; 12], b: [f64; 12], w: f64| -> [f64; 12] {
        core::array::from_fn(|i| a[i] + (b[i] - a[i]) * w)
    };
    if n == 2 {
        let (p0, p1) = (keys.get(s)?.to_array(), keys.get(s + 1)?.to_array());
        return Some(AffineKey::from_array(lerp(p0, p1, w)));
    }
    let [p0, c1, c2, p1] = match inner.and_then(|c| c.get(s)) {
        Some([c1, c2]) => [
            keys.get(s)?.to_array(),
            c1.to_array(),
            c2.to_array(),
            keys.get(s + 1)?.to_array(),
        ],
        None => controls(keys, s)?,
    };
    let (a, b, d) = (lerp(p0, c1, w), lerp(c1, c2, w), lerp(c2, p1, w));
    let (e, f) = (lerp(a, b, w), lerp(b, d, w));
    Some(AffineKey::from_array(lerp(e, f, w)))
}

/// Writes the inner control points of every segment of every frame's keys (`keys[first_key..]`)
/// at the index of the segment's first key in `out` (as long as `keys`), for
/// [`Frames::with_controls`]; frames of two keys have none. `None` if a frame's keys lie
/// outside `keys` or `out` is shorter.
pub fn fill_controls(
    frames: &[Frame],
    keys: &[AffineKey],
    out: &mut [[AffineKey; 2]],
) -> Option<()> {
    for f in frames {
        let k = f.first_key as usize;
        let end = k.checked_add(f.keys as usize)?;
        let run = keys.get(k..end)?;
        let slots = out.get_mut(k..end)?;
        if run.len() <= 2 {
            continue;
        }
        for (s, slot) in slots.iter_mut().enumerate().take(run.len() - 1) {
            let [_, c1, c2, _] = controls(run, s)?;
            *slot = [AffineKey::from_array(c1), AffineKey::from_array(c2)];
        }
    }
    Some(())
}

/// The Bézier control points of segment `s` of the spline through `keys`, as [`spline::controls`]
/// makes them for vertices (the same coefficients, the `f32` third included), in real numbers.
fn controls(keys: &[AffineKey], s: usize) -> Option<[[f64; 12]; 4]> {
    let n = keys.len();
    let key = |k: usize| keys.get(k).map(|k| k.to_array());
    let (p0, p1) = (key(s)?, key(s + 1)?);
    let last = n.checked_sub(1)?;
    let tangent = |k: usize| -> Option<[f64; 12]> {
        let (a, b, half) = if k == 0 {
            (key(1)?, key(0)?, 1.0)
        } else if k == last {
            (key(last)?, key(last - 1)?, 1.0)
        } else {
            (key(k + 1)?, key(k - 1)?, 0.5)
        };
        Some(core::array::from_fn(|i| (a[i] - b[i]) * half))
    };
    let third = f64::from(1.0f32 / 3.0);
    let (m0, m1) = (tangent(s)?, tangent(s + 1)?);
    let c1: [f64; 12] = core::array::from_fn(|i| p0[i] + m0[i] * third);
    let c2: [f64; 12] = core::array::from_fn(|i| p1[i] - m1[i] * third);
    Some([p0, c1, c2, p1])
}

/// What bounds how far, in the rest pose, the carried ray's point at the parameter of a hit can
/// be from the hit triangle.
struct Bound {
    /// The norm of `A(t)`.
    n: f64,
    /// The norm of `A(t)^-1`.
    n_inv: f64,
    /// How far the interpolated vertices can be from the affine path.
    error: f64,
    /// The largest coordinate of the object over the frame.
    world: f64,
    /// The largest coordinate of the ray's origin.
    origin: f64,
    /// The largest coordinate of the carried ray's origin.
    local: f64,
    /// The largest coordinate of the rest pose.
    extent: f64,
    /// The rest pose's pad.
    pad: f64,
}

impl Bound {
    /// The world error (the vertices' against the affine path, and the hit's rounding at
    /// coordinates up to `origin + world` from the ray's origin) through `A(t)^-1`, plus the
    /// rounding of the carried ray at points up to `extent + pad` and of the inverse itself.
    fn value(&self) -> f64 {
        let world_error = self.error + ROUNDINGS * EPS * (self.origin + self.world);
        let reach = self.local + self.extent + self.pad;
        self.n_inv * world_error + ROUNDINGS * EPS * reach + self.n * self.n_inv * 1e-12 * reach
    }
}

/// The infinity norm (largest row sum of magnitudes) of `m`.
fn norm(m: &DMat3) -> f64 {
    let t = m.transpose();
    [t.x_axis, t.y_axis, t.z_axis]
        .iter()
        .map(|r| r.abs().element_sum())
        .fold(0.0, f64::max)
}

/// The largest coordinate magnitude of `v`.
fn largest(v: DVec3) -> f64 {
    v.abs().max_element()
}

/// Rounds `x` up to an `f32` at least as large (`INFINITY` for NaN).
fn up(x: f64) -> f32 {
    let y = x as f32;
    if f64::from(y) >= x {
        y
    } else {
        libm::nextafterf(y, f32::INFINITY)
    }
}

/// Which MB triangles a frame holds, in the order of its rest triangles.
#[derive(Clone, Copy, Debug)]
pub enum Members<'a> {
    /// MB triangles `first..` (a whole object).
    Run(u32),
    /// The MB triangles `list`, which lie in the scene's slice of members from `at` (a part of
    /// a deforming object, whose triangles need not be consecutive).
    Listed {
        /// Where `list` starts in the members slice.
        at: u32,
        /// The MB triangles.
        list: &'a [u32],
    },
}

/// One moving object, or one part of it, seen from its rest pose: MB triangles `first..first +
/// count` (in that order the triangles of its rest pose), or when `listed`, the `count`
/// members from there, under the affine keys `first_key..first_key + keys`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Its first MB triangle.
    pub first: u32,
    /// Its number of MB triangles.
    pub count: u32,
    /// Where its MB triangles lie in the slice of members, when they are not `first..first +
    /// count` ([`Members::Listed`]; `first` is then the first of them).
    pub listed: Option<u32>,
    /// Its first affine key.
    pub first_key: u32,
    /// Its number of keys (those of its MB triangles).
    pub keys: u32,
    /// Its first rest triangle.
    pub first_rest: u32,
    /// The box that holds it at every time, grown by a margin for the clip's rounding.
    pub bounds: Aabb,
    /// The largest coordinate magnitude of its keys and control points.
    pub world: f32,
    /// How far its interpolated vertices can be from the affine path.
    pub error: f32,
    /// The largest coordinate magnitude of its rest pose.
    pub extent: f32,
    /// How far from each triangle its rest-pose grid lists it.
    pub pad: f32,
    /// The largest coordinate of a ray origin from within the reach it was measured for, carried
    /// into the rest pose at any of the checked times: the reach its grid's walk is padded for.
    pub reach: f32,
}

impl Frame {
    /// The frame of the MB triangles `members` of `motion` (as many as `rest`), whose rest pose
    /// is `rest` under the affine `keys`, or `None` if they do not describe those triangles (a
    /// different vertex order or key count, keys further from `A_k v + b_k` than the pad allows),
    /// or if the map is too badly conditioned at some time of the frame for rays to be carried
    /// through it. `first_key` and `first_rest` are where `keys` and `rest` will lie in the
    /// slices of keys and rest triangles.
    ///
    /// The pad is sized for rays whose origins lie within `reach` in every coordinate (the
    /// scene's extent and the camera's): four times their largest rounding at any of 257 times
    /// of the frame plus 1.25 times the vertices' largest distance from the affine path there,
    /// and at least `2^-16` of the rest pose's extent. Rays from further away may be tested one
    /// triangle after another.
    pub fn measure(
        motion: &Motion,
        members: Members,
        rest: &[Triangle],
        keys: &[AffineKey],
        first_key: u32,
        first_rest: u32,
        reach: f32,
    ) -> Option<Frame> {
        let count = u32::try_from(rest.len()).ok()?;
        let n = keys.len();
        if count == 0 || n < 2 {
            return None;
        }
        let (first, listed, list) = match members {
            Members::Run(first) => (first, None, None),
            Members::Listed { at, list } => {
                if list.len() != rest.len() {
                    return None;
                }
                (*list.first()?, Some(at), Some(list))
            }
        };
        let extent = rest
            .iter()
            .flat_map(|t| t.v)
            .map(|v| f64::from(v.abs().max_element()))
            .fold(0.0, f64::max);
        if !(extent > 0.0 && extent.is_finite()) {
            return None;
        }
        let (mut key_error, mut world) = (0.0f64, 0.0f64);
        let mut bounds = Aabb::EMPTY;
        let member = |j: usize| match list {
            Some(list) => list.get(j).copied(),
            None => first.checked_add(u32::try_from(j).ok()?),
        };
        for (j, local) in rest.iter().enumerate() {
            let i = member(j)?;
            let p = motion.parts(i)?;
            if p.keys.len() != n {
                return None;
            }
            for (k, affine) in keys.iter().enumerate() {
                let key = p.keys.get(k)?;
                for (v, l) in key.v.iter().zip(&local.v) {
                    let v = v.as_dvec3();
                    key_error = key_error.max(largest(v - affine.apply(l.as_dvec3())));
                    world = world.max(largest(v));
                }
            }
            bounds = bounds.union(motion.bounds(i)?);
        }
        // Three or more keys interpolate through the inner control points: measured against
        // the affine controls too (two keys interpolate the keys alone).
        for s in 0..if n > 2 { n - 1 } else { 0 } {
            let c = controls(keys, s)?;
            let models = [AffineKey::from_array(c[1]), AffineKey::from_array(c[2])];
            for (j, local) in rest.iter().enumerate() {
                let paths = motion.parts(member(j)?)?.keys.controls(s)?;
                for (path, l) in paths.iter().zip(&local.v) {
                    for (point, model) in path[1..3].iter().zip(&models) {
                        let point = point.as_dvec3();
                        key_error = key_error.max(largest(point - model.apply(l.as_dvec3())));
                        world = world.max(largest(point));
                    }
                }
            }
        }
        // The curve is a convex combination of its control points: no further than they are.
        let error = key_error + ROUNDINGS * EPS * world;
        let reach = f64::from(reach).max(world);
        if !reach.is_finite() {
            return None;
        }
        let (mut fit, mut rounding, mut local_reach) = (0.0f64, 0.0f64, 0.0f64);
        for q in 0..=CHECKS {
            let a = affine_at(keys, q as f32 / CHECKS as f32)?;
            let inv = a.linear.inverse();
            let (n, n_inv) = (norm(&a.linear), norm(&inv));
            if !(n * n_inv <= MAX_CONDITION) {
                return None;
            }
            let local = n_inv * (reach + largest(a.shift));
            // The bound is linear in the error: the measured distance, then the rest.
            let at = Bound {
                n,
                n_inv,
                error: error - key_error,
                world,
                origin: reach,
                local,
                extent,
                pad: 0.0,
            };
            fit = fit.max(n_inv * key_error);
            rounding = rounding.max(at.value());
            local_reach = local_reach.max(local);
        }
        let pad = (fit * FIT_MARGIN + rounding * PAD_MARGIN).max(extent * MIN_PAD);
        // A pad beyond a tenth of the rest pose lists every triangle nearly everywhere.
        if !(pad <= extent / 10.0) {
            return None;
        }
        let margin = Vec3::splat(up((world + 1.0) * ROUNDINGS * EPS));
        Some(Frame {
            first,
            count,
            listed,
            first_key,
            keys: n as u32,
            first_rest,
            bounds: Aabb::new(bounds.min - margin, bounds.max + margin),
            world: up(world),
            error: up(error),
            extent: up(extent),
            pad: pad as f32,
            reach: up(local_reach),
        })
    }

    /// `ray` carried into the rest pose at its time through `keys` (this frame's), with the
    /// same interval, time and culling, if every hit it can have on this object lies within the
    /// pad of the rest-pose triangle (see the module's account); `None` otherwise.
    pub fn carry(&self, keys: &[AffineKey], ray: &Ray) -> Option<Ray> {
        self.carry_within(keys, ray).map(|(local, _)| local)
    }

    /// [`carry`](Self::carry), with the ray's own bound (rounded up, at most the pad): how far
    /// from a hit triangle's rest pose the carried ray can pass.
    pub fn carry_within(&self, keys: &[AffineKey], ray: &Ray) -> Option<(Ray, f32)> {
        self.carry_within_with(keys, None, ray)
    }

    /// [`carry_within`](Self::carry_within), with the segments' inner control points from
    /// `inner` when it has them.
    #[inline]
    fn carry_within_with(
        &self,
        keys: &[AffineKey],
        inner: Option<&[[AffineKey; 2]]>,
        ray: &Ray,
    ) -> Option<(Ray, f32)> {
        self.carry_bounded_with(keys, inner, ray)
            .and_then(|(local, bound)| {
                (bound <= f64::from(self.pad)).then(|| (local, up(bound).min(self.pad)))
            })
    }

    /// `ray` carried into the rest pose at its time through `keys`, and a bound on how far,
    /// at the parameter of any hit the ray has on this object, the carried ray's point lies
    /// from the hit triangle's rest pose; `None` for a map that cannot be inverted safely.
    pub fn carry_bounded(&self, keys: &[AffineKey], ray: &Ray) -> Option<(Ray, f64)> {
        self.carry_bounded_with(keys, None, ray)
    }

    #[inline]
    fn carry_bounded_with(
        &self,
        keys: &[AffineKey],
        inner: Option<&[[AffineKey; 2]]>,
        ray: &Ray,
    ) -> Option<(Ray, f64)> {
        let a = affine_at_with(keys, inner, ray.time)?;
        let inv = a.linear.inverse();
        let (n, n_inv) = (norm(&a.linear), norm(&inv));
        if !(n * n_inv <= MAX_CONDITION) {
            return None;
        }
        let o = ray.origin.as_dvec3();
        let origin = inv * (o - a.shift);
        let dir = inv * ray.dir.as_dvec3();
        let local = Ray {
            origin: origin.as_vec3(),
            dir: dir.as_vec3(),
            ..*ray
        };
        if !(local.origin.is_finite() && local.dir.is_finite()) || local.dir == Vec3::ZERO {
            return None;
        }
        let bound = Bound {
            n,
            n_inv,
            error: f64::from(self.error),
            world: f64::from(self.world),
            origin: largest(o),
            local: largest(origin),
            extent: f64::from(self.extent),
            pad: f64::from(self.pad),
        };
        Some((local, bound.value()))
    }
}

/// The rest poses of moving objects, each with its grid, over caller-owned storage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frames<'a> {
    frames: &'a [Frame],
    keys: &'a [AffineKey],
    inner: &'a [[AffineKey; 2]],
    rest: &'a [Triangle],
    members: &'a [u32],
    grids: crate::grid::GridParts<'a>,
    top: Option<Grid<'a>>,
}

impl<'a> Frames<'a> {
    /// Frame `j` of `frames` with its keys in `keys`, its rest triangles in `rest`, the MB
    /// triangles of the listed ones in `members`, and its rest-pose grid `grids.grid(j)`.
    pub fn new(
        frames: &'a [Frame],
        keys: &'a [AffineKey],
        rest: &'a [Triangle],
        members: &'a [u32],
        grids: crate::grid::GridParts<'a>,
    ) -> Self {
        Self {
            frames,
            keys,
            inner: &[],
            rest,
            members,
            grids,
            top: None,
        }
    }

    /// The same frames carrying rays with their segments' inner control points taken from
    /// `inner` ([`fill_controls`], as long as the keys), not computed for each ray: the same
    /// maps, bit for bit. A slice of another length is not read.
    pub fn with_controls(self, inner: &'a [[AffineKey; 2]]) -> Self {
        Self { inner, ..self }
    }

    /// The same frames met through `top`, a grid over their boxes ([`FrameBoxes`]): a ray then
    /// meets only the frames whose cells it crosses, in the order it crosses them.
    pub fn with_top(self, top: Grid<'a>) -> Self {
        Self {
            top: Some(top),
            ..self
        }
    }

    /// The closest hit of `ray` among the framed MB triangles behind `prims` if it beats `best`;
    /// otherwise `best`.
    ///
    /// The frames the ray meets are walked in the order it enters their boxes, and once the
    /// best hit lies before the next entry (with a relative slack far beyond the rounding of
    /// either) no later frame can beat it. More than [`MET`] frames met are walked in their
    /// order instead, to the end: the same hit.
    pub fn closest_with<I: Intersector>(
        &self,
        prims: &mut I,
        ray: &Ray,
        mut best: Option<Hit>,
    ) -> Option<Hit> {
        if let Some(top) = &self.top {
            let mut search = FrameSearch::new(self, prims, ray, false);
            return top.closest_with(&mut search, ray, best);
        }
        let inv = Vec3::ONE / ray.dir;
        let mut met: heapless::Vec<(f32, u32), MET> = heapless::Vec::new();
        let mut all = false;
        for (j, frame) in (0u32..).zip(self.frames) {
            if let Some((entry, _)) = frame.bounds.clip_inv(ray, inv) {
                if met.push((entry, j)).is_err() {
                    all = true;
                    break;
                }
            }
        }
        if all {
            for (j, frame) in (0u32..).zip(self.frames) {
                if frame.bounds.clip_inv(ray, inv).is_some() {
                    best = self.closest_in(j, frame, prims, ray, best);
                }
            }
            return best;
        }
        // Insertion: a few frames, and far less code than a general sort.
        for k in 1..met.len() {
            let mut m = k;
            while m > 0 {
                let (Some(a), Some(b)) = (met.get(m - 1), met.get(m)) else {
                    break;
                };
                if a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).is_le() {
                    break;
                }
                met.swap(m - 1, m);
                m -= 1;
            }
        }
        for &(entry, j) in &met {
            if best.is_some_and(|b| entry > b.t + b.t.abs() * ENTRY_SLACK) {
                break;
            }
            if let Some(frame) = self.frames.get(j as usize) {
                best = self.closest_in(j, frame, prims, ray, best);
            }
        }
        best
    }

    /// [`closest_with`](Self::closest_with) within frame `j`, whose box the ray meets.
    #[inline]
    fn closest_in<I: Intersector>(
        &self,
        j: u32,
        frame: &Frame,
        prims: &mut I,
        ray: &Ray,
        best: Option<Hit>,
    ) -> Option<Hit> {
        let Some((keys, rest, members)) = self.parts_of(frame) else {
            return best;
        };
        match frame.carry_within_with(keys, self.inner_of(frame), ray) {
            Some((local, bound)) => {
                let mut mapped = Mapped::new(prims, frame, members, ray, Some((rest, bound)));
                self.grids
                    .grid(j as usize)
                    .closest_with(&mut mapped, &local, best)
            }
            None => crate::brute::closest_with(
                &mut Mapped::new(prims, frame, members, ray, None),
                ray,
                best,
            ),
        }
    }

    /// Whether `ray` hits any of the framed MB triangles behind `prims`.
    pub fn any_with<I: Intersector>(&self, prims: &mut I, ray: &Ray) -> bool {
        if let Some(top) = &self.top {
            let mut search = FrameSearch::new(self, prims, ray, true);
            return top.any_with(&mut search, ray);
        }
        let inv = Vec3::ONE / ray.dir;
        (0u32..).zip(self.frames).any(|(j, frame)| {
            frame.bounds.clip_inv(ray, inv).is_some() && self.any_in(j, frame, prims, ray)
        })
    }

    /// Whether `ray` hits any of frame `j`'s MB triangles.
    #[inline]
    fn any_in<I: Intersector>(&self, j: u32, frame: &Frame, prims: &mut I, ray: &Ray) -> bool {
        let Some((keys, rest, members)) = self.parts_of(frame) else {
            return false;
        };
        match frame.carry_within_with(keys, self.inner_of(frame), ray) {
            Some((local, bound)) => {
                let mut mapped = Mapped::new(prims, frame, members, ray, Some((rest, bound)));
                self.grids.grid(j as usize).any_with(&mut mapped, &local)
            }
            None => crate::brute::any_with(&mut Mapped::new(prims, frame, members, ray, None), ray),
        }
    }

    /// The inner control points of `frame`'s segments, when they were given.
    #[inline]
    fn inner_of(&self, frame: &Frame) -> Option<&'a [[AffineKey; 2]]> {
        let k = frame.first_key as usize;
        (self.inner.len() == self.keys.len())
            .then(|| self.inner.get(k..k.checked_add(frame.keys as usize)?))
            .flatten()
    }

    /// The keys, rest triangles and (when listed) MB triangles of `frame`.
    #[inline]
    #[allow(clippy::type_complexity)]
    fn parts_of(
        &self,
        frame: &Frame,
    ) -> Option<(&'a [AffineKey], &'a [Triangle], Option<&'a [u32]>)> {
        let k = frame.first_key as usize;
        let r = frame.first_rest as usize;
        let n = frame.count as usize;
        let members = match frame.listed {
            Some(m) => Some(self.members.get(m as usize..)?.get(..n)?),
            None => None,
        };
        Some((
            self.keys.get(k..k.checked_add(frame.keys as usize)?)?,
            self.rest.get(r..r.checked_add(n)?)?,
            members,
        ))
    }
}

/// Frames as the primitives of their top grid ([`Frames::with_top`]): frame `j`'s "hit" is
/// the closest hit among its MB triangles within the interval the walk has left (so the walk's
/// best is the best over all frames), or, for an any-hit walk (`any`), any hit of them.
struct FrameSearch<'f, 'a, 'p, I: Intersector> {
    frames: &'f Frames<'a>,
    prims: &'p mut I,
    ray: &'f Ray,
    /// `1 / ray.dir`, for the frames' boxes.
    inv: Vec3,
    any: bool,
}

impl<'f, 'a, 'p, I: Intersector> FrameSearch<'f, 'a, 'p, I> {
    fn new(frames: &'f Frames<'a>, prims: &'p mut I, ray: &'f Ray, any: bool) -> Self {
        Self {
            frames,
            prims,
            ray,
            inv: Vec3::ONE / ray.dir,
            any,
        }
    }
}

impl<I: Intersector> Intersector for FrameSearch<'_, '_, '_, I> {
    #[inline]
    fn intersect(&mut self, sheared: &ShearedRay, j: u32) -> Option<Hit> {
        let frame = self.frames.frames.get(j as usize)?;
        let ray = Ray {
            tmax: sheared.tmax(),
            ..*self.ray
        };
        // The top grid lists a frame in every cell its box meets, not only where the ray does.
        frame.bounds.clip_inv(&ray, self.inv)?;
        if self.any {
            // Only whether there is a hit is read.
            return self
                .frames
                .any_in(j, frame, self.prims, &ray)
                .then_some(Hit {
                    t: ray.tmin,
                    b: [0.0; 3],
                    facing: crate::triangle::Facing::Front,
                    index: j,
                });
        }
        self.frames.closest_in(j, frame, self.prims, &ray, None)
    }

    fn count(&self) -> usize {
        self.frames.frames.len()
    }
}

/// The boxes of frames, as the primitives a grid lists ([`Frames::with_top`]).
#[derive(Clone, Copy, Debug)]
pub struct FrameBoxes<'a>(pub &'a [Frame]);

impl Listing for FrameBoxes<'_> {
    type Shape = ();

    fn count(&self) -> usize {
        self.0.len()
    }

    fn bounds(&self, i: u32) -> Option<Aabb> {
        let b = self.0.get(i as usize)?.bounds;
        (b.min.is_finite() && b.max.is_finite() && b.min.cmple(b.max).all()).then_some(b)
    }

    fn shape(&self, i: u32) -> Option<(Aabb, ())> {
        Some((self.bounds(i)?, ()))
    }

    fn overlaps(&self, _: &(), _: Vec3, _: Vec3) -> bool {
        // A box meets every cell of the range its bounds give.
        true
    }
}

/// A frame's triangles as an [`Intersector`]: rest-pose triangle `r` is MB triangle `first +
/// r` (or member `r`, when listed), tested by the world ray at the interval of the ray it is
/// given. In a rest-pose walk (`near`: the rest triangles and the ray's bound, at most the pad)
/// the ray it is given is the carried one, and a triangle whose rest pose the carried line
/// passes further than the bound from cannot be hit (see the module's account): it is refused
/// before the world test.
struct Mapped<'p, 'r, I: Intersector> {
    prims: &'p mut I,
    world: ShearedRay,
    first: u32,
    count: u32,
    members: Option<&'r [u32]>,
    near: Option<(&'r [Triangle], f32)>,
}

impl<'p, 'r, I: Intersector> Mapped<'p, 'r, I> {
    fn new(
        prims: &'p mut I,
        frame: &Frame,
        members: Option<&'r [u32]>,
        ray: &Ray,
        near: Option<(&'r [Triangle], f32)>,
    ) -> Self {
        Self {
            prims,
            world: ShearedRay::new(ray),
            first: frame.first,
            count: frame.count,
            members,
            near,
        }
    }
}

impl<I: Intersector> Intersector for Mapped<'_, '_, I> {
    #[inline]
    fn intersect(&mut self, ray: &ShearedRay, r: u32) -> Option<Hit> {
        if r >= self.count {
            return None;
        }
        let world = self.world.with_tmax(ray.tmax());
        let i = match self.members {
            Some(m) => *m.get(r as usize)?,
            None => self.first.wrapping_add(r),
        };
        match self.near {
            Some((rest, pad)) => {
                if !rest
                    .get(r as usize)
                    .is_some_and(|t| ray.passes_near(t, pad))
                {
                    return None;
                }
                self.prims.intersect_near(&world, i)
            }
            None => self.prims.intersect(&world, i),
        }
    }

    fn count(&self) -> usize {
        self.count as usize
    }
}

/// Rest-pose triangles listed in every cell within `pad` of them (in each coordinate).
#[derive(Clone, Copy, Debug)]
pub struct Padded<'a> {
    /// The rest pose.
    pub triangles: &'a [Triangle],
    /// How far from each triangle it is listed.
    pub pad: f32,
}

impl Listing for Padded<'_> {
    type Shape = Triangle;
    // Each triangle grown by the padding, whose tight box its box is.
    const CONNECTED: bool = true;

    fn count(&self) -> usize {
        self.triangles.len()
    }

    fn bounds(&self, i: u32) -> Option<Aabb> {
        let b = self.triangles.bounds(i)?;
        let pad = Vec3::splat(self.pad);
        Some(Aabb::new(b.min - pad, b.max + pad))
    }

    fn shape(&self, i: u32) -> Option<(Aabb, Triangle)> {
        Some((self.bounds(i)?, *self.triangles.get(i as usize)?))
    }

    fn overlaps(&self, tri: &Triangle, centre: Vec3, half: Vec3) -> bool {
        // A point within `pad` of the box `centre ± half` lies in the box grown by `pad`.
        crate::overlap::triangle_box(&tri.v, centre, half + Vec3::splat(self.pad))
    }

    #[inline]
    fn cell_test<'s>(
        &'s self,
        tri: &'s Triangle,
        cells: crate::overlap::CellBound,
    ) -> impl crate::primitives::CellTest + 's {
        // A point within `pad` of a cell lies in the cell grown by `pad`.
        crate::overlap::TriangleScreen::new(&tri.v, &cells.grown(self.pad))
    }
}

/// Primitives of `inner` outside the frames `hidden` (sorted by first triangle): what the
/// world-space grids list once the framed objects have grids of their own.
#[derive(Clone, Copy, Debug)]
pub struct Unframed<'a, L: ?Sized> {
    /// All the primitives.
    pub inner: &'a L,
    /// The frames whose triangles are left out.
    pub hidden: &'a [Frame],
    /// The MB triangles of the listed frames among them, ascending.
    pub listed: &'a [u32],
}

impl<L: Listing + ?Sized> Unframed<'_, L> {
    /// Whether primitive `i` belongs to one of the hidden frames.
    pub fn framed(&self, i: u32) -> bool {
        if self.listed.binary_search(&i).is_ok() {
            return true;
        }
        let k = self.hidden.partition_point(|f| f.first <= i);
        self.hidden
            .get(..k)
            .and_then(|before| before.iter().rev().find(|f| f.listed.is_none()))
            .is_some_and(|f| i.checked_sub(f.first).is_some_and(|d| d < f.count))
    }
}

impl<L: Listing + ?Sized> Listing for Unframed<'_, L> {
    type Shape = L::Shape;
    const CONNECTED: bool = L::CONNECTED;

    fn count(&self) -> usize {
        self.inner.count()
    }

    fn bounds(&self, i: u32) -> Option<Aabb> {
        if self.framed(i) {
            return None;
        }
        self.inner.bounds(i)
    }

    fn shape(&self, i: u32) -> Option<(Aabb, L::Shape)> {
        if self.framed(i) {
            return None;
        }
        self.inner.shape(i)
    }

    fn overlaps(&self, shape: &L::Shape, centre: Vec3, half: Vec3) -> bool {
        self.inner.overlaps(shape, centre, half)
    }

    #[inline]
    fn cell_test<'s>(
        &'s self,
        shape: &'s L::Shape,
        cells: crate::overlap::CellBound,
    ) -> impl crate::primitives::CellTest + 's {
        self.inner.cell_test(shape, cells)
    }
}
