//! Motion blur of deforming triangles.
//!
//! A moving triangle (an *MB triangle*, [`MotionTriangle`]) holds `K >= 2` vertex keys spread
//! evenly over the frame, time 0 to 1 ([`spline`]: linear for two keys, Catmull-Rom for more). A
//! ray carries its time; the triangle at that time is built by interpolating the keys
//! ([`Motion::triangle_at`]) and met by the same watertight test as a static triangle. Before that,
//! two cheap spheres ([`bound`]) reject most rays:
//!
//! 1. the whole-motion sphere, which holds the triangle at every time of the frame;
//! 2. the sphere interpolated at the ray's time (centre along a chord of the path, radius
//!    interpolated too), which holds the triangle at that time;
//! 3. the triangle built at the ray's time.
//!
//! [`MotionStats`] counts what each stage rejected; [`Stages`] turns the sphere stages off, for
//! the ablation in `docs/performance.md` and as the oracle that proves them conservative (with
//! or without them, every hit is bit-identical). The grid lists an MB triangle in every cell that
//! the prisms swept by its spans reach ([`sweep`]).
//!
//! Storage is the caller's, slices written once ([`bound_motion`]): the MB triangles; their
//! keys (`K` consecutive [`Triangle`]s each) and key normals; and their spans ([`Span`], `S` per
//! segment of the `K - 1`: the interpolated spheres and the prisms' pads). A segment's inner
//! Bézier control points are not stored: the triangle at a time computes them from the keys
//! around its segment ([`spline::controls`]), the same expression the bounds are measured from.
//! A deforming mesh need not store a key per corner either: an [`INDEXED`] MB triangle names
//! three vertices whose keys (and key normals) its neighbours share, the same `f32` values the
//! stored keys would hold: for a closed mesh, about a sixth of the keys' bytes, plus three
//! indices per triangle.
//!
//! An object moved by whole transforms need not store its keys either: a *posed* MB triangle
//! names its rest triangle and its object's key [`Transform`]s, and its key `k` is
//! [`posed_key`]`(pose k, rest)`, the very `f32` expression that places a static object's
//! vertices, so the caller that stored keys made that way gets the same keys, bit for bit. An MB
//! triangle may also have no spans (`spans == 0`), when only its rest pose's grid lists it
//! ([`frame`]): its whole-motion sphere then stands in for them, in boxes and cell tests alike,
//! which is loose but never wrong.
//!
//! Scene fragment (keys over the frame; the camera's `shutter` picks the part an image sees):
//! ```toml
//! [[objects]]
//! shape = "cube"
//! motion = { transforms = [
//!     { scale = 0.4, rotate = [0, 0, 0], translate = [0, 0.2, 0] },
//!     { scale = 0.4, rotate = [0, 60, 0], translate = [0, 0.6, 0] },
//!     { scale = 0.4, rotate = [0, 120, 0], translate = [0, 1.0, 0] },
//! ] }
//! ```

pub mod bound;
pub mod frame;
pub mod spline;
pub mod sweep;
pub mod window;

pub use bound::{MAX_SPANS, Span, Sphere, bound_motion, spans_for};
pub use frame::{AffineKey, Frame, Frames, Members};
pub use window::{SIZES_PER_SLAB, Window, slabs_for, slabs_for_where};

use crate::aabb::Aabb;
use crate::ray::Ray;
use crate::transform::Transform;
use crate::triangle::{Hit, ShearedRay, Triangle};
use bound::SphereRay;
use glam::Vec3;

/// The most keys one MB triangle may have.
pub const MAX_KEYS: u32 = 256;

/// [`MotionTriangle::rest`] of an MB triangle whose keys are stored.
pub const STORED: u32 = u32::MAX;

/// [`MotionTriangle::rest`] of an MB triangle whose keys are its corners' vertex keys: its
/// `first_key` indexes [`Slices::corners`], and each corner names the first of its vertex's
/// keys in [`Slices::vertices`] (and, when smooth, of its key normals in
/// [`Slices::vertex_normals`]).
pub const INDEXED: u32 = u32::MAX - 1;

/// Key `k` of a posed MB triangle: its rest triangle under the object's key transform `k`.
#[inline]
pub fn posed_key(pose: &Transform, rest: &Triangle) -> Triangle {
    Triangle {
        v: rest.v.map(|v| pose.point(v)),
    }
}

/// One moving triangle: where its keys and spans are, and its whole-motion sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionTriangle {
    /// The index of its first key in [`Motion`]'s key slice, or for a posed triangle of its
    /// first key transform in the pose slice.
    pub first_key: u32,
    /// Its number of keys, at least 2.
    pub keys: u32,
    /// [`STORED`], [`INDEXED`], or the index of its rest triangle: its keys are then
    /// [`posed_key`]s.
    pub rest: u32,
    /// The index of its first key normal (it has one per key when `smooth`; unused when
    /// [`INDEXED`]).
    pub first_normal: u32,
    /// The index of its first span; it has `spans` per segment.
    pub first_span: u32,
    /// Spans per segment, 0 (none: its whole sphere stands in) to [`MAX_SPANS`] ([`spans_for`]).
    pub spans: u32,
    /// The sphere that holds it at every time.
    pub bound: Sphere,
    /// Its material, an index into the scene's materials.
    pub material: u32,
    /// Whether the key normals are interpolated for shading.
    pub smooth: bool,
}

/// Why moving geometry was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum MotionError {
    /// MB triangle `0` has fewer than 2 or more than [`MAX_KEYS`] keys, or keys, poses, its
    /// rest triangle or spans outside their slices.
    Range(u32),
    /// MB triangle `0` has a non-finite key, key normal or bound.
    NonFinite(u32),
    /// MB triangle `0` is smooth and its key normals lie outside their slice.
    Normals(u32),
    /// More MB triangles than `u32` can index.
    TooMany,
    /// Moving triangles were given to a kernel built without the `motion` feature.
    Disabled,
}

impl core::fmt::Display for MotionError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Range(i) => write!(
                f,
                "moving triangle {i} has fewer than 2 or more than {MAX_KEYS} keys, or keys, \
                 poses, rest triangle or spans outside their slices"
            ),
            Self::NonFinite(i) => {
                write!(
                    f,
                    "moving triangle {i} has a non-finite key, key normal or bound"
                )
            }
            Self::Normals(i) => {
                write!(f, "moving triangle {i} has key normals outside their slice")
            }
            Self::TooMany => f.write_str("more moving triangles than 32-bit indices can count"),
            Self::Disabled => {
                f.write_str("motion blur is not in this kernel (feature `motion` off)")
            }
        }
    }
}

impl core::error::Error for MotionError {}

/// Which sphere stages run before the triangle test.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Stages {
    /// The whole-motion sphere.
    pub whole: bool,
    /// The sphere interpolated at the ray's time.
    pub at_time: bool,
}

impl Stages {
    /// Both spheres: the default.
    pub const ALL: Self = Self {
        whole: true,
        at_time: true,
    };
    /// No sphere: every test builds the triangle.
    pub const NONE: Self = Self {
        whole: false,
        at_time: false,
    };
}

impl Default for Stages {
    fn default() -> Self {
        Self::ALL
    }
}

/// What the MB triangle tests of a render did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MotionStats {
    /// Ray–MB-triangle tests.
    pub tests: u64,
    /// Tests the whole-motion sphere rejected.
    pub rejected_whole: u64,
    /// Tests the interpolated sphere rejected.
    pub rejected_at_time: u64,
    /// Tests that built the triangle at the ray's time and missed it.
    pub missed: u64,
}

impl MotionStats {
    /// Tests that hit.
    pub fn hits(&self) -> u64 {
        self.tests
            - self.rejected_whole.min(self.tests)
            - self.rejected_at_time.min(self.tests)
            - self.missed.min(self.tests)
    }
}

impl core::ops::Add for MotionStats {
    type Output = Self;

    fn add(self, o: Self) -> Self {
        Self {
            tests: self.tests + o.tests,
            rejected_whole: self.rejected_whole + o.rejected_whole,
            rejected_at_time: self.rejected_at_time + o.rejected_at_time,
            missed: self.missed + o.missed,
        }
    }
}

/// The caller-owned slices moving geometry is read from, as [`Motion::from_slices`] takes them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Slices<'a> {
    /// One per MB triangle.
    pub triangles: &'a [MotionTriangle],
    /// Stored keys, each MB triangle's consecutive.
    pub keys: &'a [Triangle],
    /// Key normals of stored and posed smooth MB triangles, each one's consecutive.
    pub normals: &'a [[Vec3; 3]],
    /// Span bounds, each MB triangle's consecutive.
    pub spans: &'a [Span],
    /// Key transforms of posed MB triangles.
    pub poses: &'a [Transform],
    /// Rest triangles of posed MB triangles.
    pub rest: &'a [Triangle],
    /// The three corners of each [`INDEXED`] MB triangle: where each vertex's keys start.
    pub corners: &'a [[u32; 3]],
    /// Vertex keys of indexed MB triangles, each vertex's consecutive: corners that share a
    /// vertex share its keys.
    pub vertices: &'a [Vec3],
    /// Their key normals, at the same indices.
    pub vertex_normals: &'a [Vec3],
}

/// Validated moving geometry over caller-owned slices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion<'a> {
    triangles: &'a [MotionTriangle],
    keys: &'a [Triangle],
    normals: &'a [[Vec3; 3]],
    spans: &'a [Span],
    poses: &'a [Transform],
    rest: &'a [Triangle],
    corners: &'a [[u32; 3]],
    vertices: &'a [Vec3],
    vertex_normals: &'a [Vec3],
}

/// Where one MB triangle's keys come from.
#[derive(Clone, Copy)]
pub(crate) enum Keys<'a> {
    /// Stored, one triangle per key.
    Stored(&'a [Triangle]),
    /// Its rest triangle under one transform per key ([`posed_key`]).
    Posed(&'a Triangle, &'a [Transform]),
    /// Each vertex's keys, all of one length.
    Indexed([&'a [Vec3]; 3]),
}

impl Keys<'_> {
    /// The number of keys.
    #[inline]
    pub(crate) fn len(&self) -> usize {
        match self {
            Self::Stored(keys) => keys.len(),
            Self::Posed(_, poses) => poses.len(),
            Self::Indexed([a, _, _]) => a.len(),
        }
    }

    /// Key `k`.
    #[inline]
    pub(crate) fn get(&self, k: usize) -> Option<Triangle> {
        match self {
            Self::Stored(keys) => keys.get(k).copied(),
            Self::Posed(rest, poses) => poses.get(k).map(|p| posed_key(p, rest)),
            Self::Indexed([a, b, c]) => Some(Triangle {
                v: [*a.get(k)?, *b.get(k)?, *c.get(k)?],
            }),
        }
    }

    /// The Bézier control points of each vertex's path on segment `s` ([`spline::controls`]),
    /// for three keys or more; `None` past the last segment.
    #[inline(always)]
    pub(crate) fn controls(&self, s: usize) -> Option<[[Vec3; 4]; 3]> {
        if let Self::Stored(keys) = self {
            let vertex = |i| bound::vertex_controls(keys, s, i);
            return Some([vertex(0)?, vertex(1)?, vertex(2)?]);
        }
        if let Self::Indexed([a, b, c]) = self {
            let vertex = |v: &[Vec3]| spline::controls(v.len(), s, |k| v[k]);
            return Some([vertex(a)?, vertex(b)?, vertex(c)?]);
        }
        // A posed segment's controls read the keys from `s - 1` to `s + 2` (those there are):
        // built once each.
        let n = self.len();
        let first = s.saturating_sub(1);
        let last = (s + 2).min(n.checked_sub(1)?);
        let mut near = [Triangle::new(Vec3::ZERO, Vec3::ZERO, Vec3::ZERO); 4];
        for (j, t) in near
            .iter_mut()
            .enumerate()
            .take((last + 1).saturating_sub(first))
        {
            *t = self.get(first + j)?;
        }
        let vertex =
            |i: usize| spline::controls(n, s, |k| near[k.saturating_sub(first).min(3)].v[i]);
        Some([vertex(0)?, vertex(1)?, vertex(2)?])
    }
}

/// Where one smooth MB triangle's key normals come from.
#[derive(Clone, Copy)]
enum KeyNormals<'a> {
    /// Stored, one triple per key.
    Stored(&'a [[Vec3; 3]]),
    /// Each vertex's, all of one length.
    Indexed([&'a [Vec3]; 3]),
}

impl KeyNormals<'_> {
    /// The number of keys.
    fn len(&self) -> usize {
        match self {
            Self::Stored(n) => n.len(),
            Self::Indexed([a, _, _]) => a.len(),
        }
    }

    /// Vertex `v`'s normal at key `k` (zero outside).
    fn get(&self, k: usize, v: usize) -> Vec3 {
        let n = match self {
            Self::Stored(n) => n.get(k).and_then(|t| t.get(v)),
            Self::Indexed(n) => n.get(v).and_then(|keys| keys.get(k)),
        };
        n.copied().unwrap_or(Vec3::ZERO)
    }

    fn all_finite(&self) -> bool {
        match self {
            Self::Stored(n) => n.iter().flatten().all(|v| v.is_finite()),
            Self::Indexed(n) => n.iter().copied().flatten().all(|v| v.is_finite()),
        }
    }
}

/// One MB triangle's slices.
#[derive(Clone, Copy)]
pub(crate) struct Parts<'a> {
    pub(crate) m: &'a MotionTriangle,
    pub(crate) keys: Keys<'a>,
    pub(crate) spans: &'a [Span],
}

impl<'a> Parts<'a> {
    /// The span and the parameter within it of segment `s` at parameter `w` (`None` without
    /// spans).
    #[inline]
    fn span(&self, s: u32, w: f32) -> Option<(&'a Span, f32)> {
        let per = self.m.spans;
        let x = w * per as f32;
        let j = (x as u32).min(per.checked_sub(1)?);
        let span = self.spans.get((s * per + j) as usize)?;
        Some((span, (x - j as f32).clamp(0.0, 1.0)))
    }

    /// The triangle at the start (`end == 0`) or end (`end == 1`) of span `k` (of all the
    /// triangle's spans).
    pub(crate) fn span_end(&self, k: usize, end: usize) -> Option<Triangle> {
        let per = (self.m.spans as usize).max(1);
        let (s, j) = (k / per, k % per + end);
        at(&self.keys, s, j as f32 / per as f32)
    }

    /// The box of the whole-motion sphere.
    fn sphere_box(&self) -> Aabb {
        let b = &self.m.bound;
        let r = Vec3::splat(b.radius);
        Aabb::new(b.centre - r, b.centre + r)
    }
}

impl<'a> Motion<'a> {
    /// No moving geometry.
    pub const EMPTY: Motion<'static> = Motion {
        triangles: &[],
        keys: &[],
        normals: &[],
        spans: &[],
        poses: &[],
        rest: &[],
        corners: &[],
        vertices: &[],
        vertex_normals: &[],
    };

    /// Checks every range and number once, so that queries never index out of range: MB
    /// triangles whose keys are stored (none posed).
    pub fn new(
        triangles: &'a [MotionTriangle],
        keys: &'a [Triangle],
        normals: &'a [[Vec3; 3]],
        spans: &'a [Span],
    ) -> Result<Self, MotionError> {
        Self::with_poses(triangles, keys, normals, spans, &[], &[])
    }

    /// [`new`](Self::new) with posed MB triangles, whose key transforms are in `poses` and rest
    /// triangles in `rest`. A smooth MB triangle has one entry of `normals` (three vertex
    /// normals) per key.
    pub fn with_poses(
        triangles: &'a [MotionTriangle],
        keys: &'a [Triangle],
        normals: &'a [[Vec3; 3]],
        spans: &'a [Span],
        poses: &'a [Transform],
        rest: &'a [Triangle],
    ) -> Result<Self, MotionError> {
        Self::from_slices(Slices {
            triangles,
            keys,
            normals,
            spans,
            poses,
            rest,
            ..Slices::default()
        })
    }

    /// Checks every range and number of `slices` once, so that queries never index out of
    /// range: MB triangles stored, posed and [`INDEXED`] alike.
    pub fn from_slices(slices: Slices<'a>) -> Result<Self, MotionError> {
        let Slices {
            triangles,
            keys,
            normals,
            spans,
            poses,
            rest,
            corners,
            vertices,
            vertex_normals,
        } = slices;
        if !cfg!(feature = "motion") && !triangles.is_empty() {
            return Err(MotionError::Disabled);
        }
        if u32::try_from(triangles.len()).is_err() {
            return Err(MotionError::TooMany);
        }
        let motion = Self {
            triangles,
            keys,
            normals,
            spans,
            poses,
            rest,
            corners,
            vertices,
            vertex_normals,
        };
        for (m, i) in triangles.iter().zip(0u32..) {
            let n = m.keys as usize;
            let p = m.first_span as usize;
            let in_range = (2..=MAX_KEYS).contains(&m.keys)
                && m.spans <= MAX_SPANS
                && p.checked_add((n - 1) * m.spans as usize)
                    .is_some_and(|e| e <= spans.len());
            let Some(parts) = motion.parts(i).filter(|_| in_range) else {
                return Err(MotionError::Range(i));
            };
            let key_normals = if m.smooth {
                match motion.key_normals(m) {
                    Some(ns) => ns,
                    None => return Err(MotionError::Normals(i)),
                }
            } else {
                KeyNormals::Stored(&[])
            };
            let finite = (0..n).all(|k| parts.keys.get(k).is_some_and(|t| t.is_finite()))
                && key_normals.all_finite()
                && parts.spans.iter().all(|b| {
                    b.centre.iter().all(|c| c.is_finite())
                        && b.radius.iter().all(|r| r.is_finite() && *r >= 0.0)
                        && b.pad.is_finite()
                })
                && m.bound.centre.is_finite()
                && m.bound.radius.is_finite()
                && m.bound.radius >= 0.0;
            if !finite {
                return Err(MotionError::NonFinite(i));
            }
        }
        Ok(motion)
    }

    /// The MB triangles.
    pub fn triangles(&self) -> &'a [MotionTriangle] {
        self.triangles
    }

    /// The number of MB triangles.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        // Without the feature every query's motion branch is dead code, and leaves the binary.
        !cfg!(feature = "motion") || self.triangles.is_empty()
    }

    /// Bytes of storage: MB triangles, keys, key normals, span bounds, poses, rest triangles,
    /// corners and vertex keys.
    pub fn bytes(&self) -> usize {
        core::mem::size_of_val(self.triangles)
            + core::mem::size_of_val(self.keys)
            + core::mem::size_of_val(self.normals)
            + core::mem::size_of_val(self.spans)
            + core::mem::size_of_val(self.poses)
            + core::mem::size_of_val(self.rest)
            + core::mem::size_of_val(self.corners)
            + core::mem::size_of_val(self.vertices)
            + core::mem::size_of_val(self.vertex_normals)
    }

    /// The `n` consecutive entries of `all` from each of `corners`.
    fn at_corners<T>(all: &'a [T], corners: &[u32; 3], n: usize) -> Option<[&'a [T]; 3]> {
        let run = |c: u32| all.get(c as usize..(c as usize).checked_add(n)?);
        Some([run(corners[0])?, run(corners[1])?, run(corners[2])?])
    }

    /// The key normals of MB triangle `m` (`None` outside their slices).
    #[inline]
    fn key_normals(&self, m: &MotionTriangle) -> Option<KeyNormals<'a>> {
        let n = m.keys as usize;
        if m.rest == INDEXED {
            let corners = self.corners.get(m.first_key as usize)?;
            return Some(KeyNormals::Indexed(Self::at_corners(
                self.vertex_normals,
                corners,
                n,
            )?));
        }
        let k = m.first_normal as usize;
        Some(KeyNormals::Stored(self.normals.get(k..k.checked_add(n)?)?))
    }

    #[inline]
    pub(crate) fn parts(&self, i: u32) -> Option<Parts<'a>> {
        let m = self.triangles.get(i as usize)?;
        let k = m.first_key as usize;
        let p = m.first_span as usize;
        let n = (m.keys as usize).checked_sub(1)?;
        let end = k.checked_add(n + 1)?;
        let keys = if m.rest == STORED {
            Keys::Stored(self.keys.get(k..end)?)
        } else if m.rest == INDEXED {
            Keys::Indexed(Self::at_corners(
                self.vertices,
                self.corners.get(k)?,
                n + 1,
            )?)
        } else {
            Keys::Posed(self.rest.get(m.rest as usize)?, self.poses.get(k..end)?)
        };
        Some(Parts {
            m,
            keys,
            spans: self.spans.get(p..p.checked_add(n * m.spans as usize)?)?,
        })
    }

    /// Key `k` of MB triangle `i`.
    pub fn key(&self, i: u32, k: usize) -> Option<Triangle> {
        self.parts(i)?.keys.get(k)
    }

    /// The spans of MB triangle `i`, segment by segment (none when its sphere stands in).
    pub fn spans(&self, i: u32) -> Option<&'a [Span]> {
        self.parts(i).map(|p| p.spans)
    }

    /// The span of MB triangle `i` at frame time `time`, and the parameter within it.
    pub fn span_at(&self, i: u32, time: f32) -> Option<(&'a Span, f32)> {
        let p = self.parts(i)?;
        let (s, w) = spline::segment_at(time, p.m.keys);
        p.span(s, w)
    }

    /// MB triangle `i` at frame time `time`: its keys interpolated.
    pub fn triangle_at(&self, i: u32, time: f32) -> Option<Triangle> {
        let p = self.parts(i)?;
        let (s, w) = spline::segment_at(time, p.m.keys);
        at(&p.keys, s as usize, w)
    }

    /// Calls `f` with every key and inner control point of MB triangle `i`: the points its
    /// paths stay among.
    pub fn for_each_control(&self, i: u32, mut f: impl FnMut(Vec3)) {
        let Some(p) = self.parts(i) else {
            return;
        };
        let n = p.keys.len();
        for k in 0..n {
            p.keys.get(k).into_iter().flat_map(|t| t.v).for_each(&mut f);
        }
        if n > 2 {
            for s in 0..n - 1 {
                p.keys
                    .controls(s)
                    .into_iter()
                    .flatten()
                    .for_each(|c| [c[1], c[2]].into_iter().for_each(&mut f));
            }
        }
    }

    /// The vertex normals of MB triangle `i` at `time`, interpolated like its vertices (not
    /// normalized), or `None` for a flat triangle.
    pub fn normals_at(&self, i: u32, time: f32) -> Option<[Vec3; 3]> {
        let m = self.triangles.get(i as usize)?;
        if !m.smooth {
            return None;
        }
        let normals = self.key_normals(m)?;
        let (s, w) = spline::segment_at(time, m.keys);
        let s = s as usize;
        let n = normals.len();
        let at = |k: usize, v: usize| normals.get(k, v);
        if n <= 2 {
            let last = n.checked_sub(1)?;
            return Some([0, 1, 2].map(|v| spline::lerp(at(0, v), at(last, v), w)));
        }
        Some([0, 1, 2].map(|v| {
            spline::controls(n, s, |k| at(k, v)).map_or(at(s, v), |c| spline::bezier(&c, w))
        }))
    }

    /// The box that holds MB triangle `i` at every time: the prisms of its spans grown by their
    /// pads (without spans, its sphere's box).
    pub fn bounds(&self, i: u32) -> Option<Aabb> {
        let p = self.parts(i)?;
        if p.spans.is_empty() {
            return Some(p.sphere_box());
        }
        let mut b = Aabb::EMPTY;
        // A span starts where the one before it ends (up to rounding, inside the pads).
        let mut start = p.span_end(0, 0)?;
        for (k, span) in p.spans.iter().enumerate() {
            let end = p.span_end(k, 1)?;
            let pad = Vec3::splat(span.pad);
            for v in start.v.iter().chain(&end.v) {
                b = b.grow(*v - pad).grow(*v + pad);
            }
            start = end;
        }
        (!b.is_empty()).then_some(b)
    }

    /// Whether MB triangle `i` may meet the box `centre ± half` at some time of the frame: one of
    /// its spans' prisms meets the box grown by the span's pad ([`sweep`]); without spans, its
    /// sphere's box meets it.
    pub fn may_overlap(&self, i: u32, centre: Vec3, half: Vec3) -> bool {
        let Some(p) = self.parts(i) else {
            return false;
        };
        if p.spans.is_empty() {
            let b = p.sphere_box();
            return !((b.min - centre).cmpgt(half).any() || (b.max - centre).cmplt(-half).any());
        }
        let mut carried: Option<(usize, Triangle)> = None;
        for (k, span) in p.spans.iter().enumerate() {
            // The span's spheres hold it: their box, against the cell, rejects most spans
            // before their end triangles are built.
            let (lo, hi) = span.sphere_box();
            if (lo - centre).cmpgt(half).any() || (hi - centre).cmplt(-half).any() {
                continue;
            }
            // A span starts where the one before it ends (up to rounding, inside the pads).
            let start = match carried {
                Some((j, t)) if j + 1 == k => Some(t),
                _ => p.span_end(k, 0),
            };
            let (Some(start), Some(end)) = (start, p.span_end(k, 1)) else {
                return true;
            };
            carried = Some((k, end));
            if sweep::may_meet(&start.v, &end.v, span.pad, centre, half) {
                return true;
            }
        }
        false
    }

    /// The hit of the prepared ray with MB triangle `i` at the ray's time, tagged `tag`, after the
    /// sphere `stages` (tested with `sphere_ray`, the same ray prepared for spheres; the one at
    /// the ray's time only where there are spans); `stats` counts what each stage did.
    #[inline]
    pub fn intersect(
        &self,
        ray: &ShearedRay,
        sphere_ray: &SphereRay,
        i: u32,
        tag: u32,
        stages: Stages,
        stats: &mut MotionStats,
    ) -> Option<Hit> {
        let p = self.parts(i)?;
        stats.tests += 1;
        let whole = &p.m.bound;
        if stages.whole && !sphere_ray.may_meet(whole.centre, whole.radius) {
            stats.rejected_whole += 1;
            return None;
        }
        let (s, w) = spline::segment_at(ray.time(), p.m.keys);
        if stages.at_time {
            if let Some((span, u)) = p.span(s, w) {
                let sphere = span.at(u);
                if !sphere_ray.may_meet(sphere.centre, sphere.radius) {
                    stats.rejected_at_time += 1;
                    return None;
                }
            }
        }
        let tri = at(&p.keys, s as usize, w)?;
        let hit = ray.intersect(&tri, tag);
        if hit.is_none() {
            stats.missed += 1;
        }
        hit
    }

    /// The closest hit among all MB triangles at the ray's time by building every triangle, no
    /// sphere and no grid: the oracle. Hits are tagged `base + i`.
    pub fn brute_closest(&self, ray: &Ray, base: u32) -> Option<Hit> {
        let mut sheared = ShearedRay::new(ray);
        let mut best: Option<Hit> = None;
        for i in 0..self.triangles.len() as u32 {
            let Some(tri) = self.triangle_at(i, ray.time) else {
                continue;
            };
            if let Some(hit) = sheared.intersect(&tri, base.wrapping_add(i)) {
                if best.is_none_or(|b| hit.is_closer_than(&b)) {
                    best = Some(hit);
                    sheared = sheared.with_tmax(libm::nextafterf(hit.t, f32::INFINITY));
                }
            }
        }
        best
    }
}

/// The triangle at parameter `w` of segment `s`: a lerp of the two keys for linear motion, the
/// segment's cubic Bézier ([`spline::controls`] of the keys around it) otherwise.
#[inline(always)]
fn at(keys: &Keys, s: usize, w: f32) -> Option<Triangle> {
    if keys.len() == 2 {
        let (a, b) = (keys.get(0)?, keys.get(1)?);
        return Some(Triangle {
            v: [0, 1, 2].map(|i| spline::lerp(a.v[i], b.v[i], w)),
        });
    }
    let [c0, c1, c2] = keys.controls(s)?;
    Some(Triangle {
        v: [
            spline::bezier(&c0, w),
            spline::bezier(&c1, w),
            spline::bezier(&c2, w),
        ],
    })
}
