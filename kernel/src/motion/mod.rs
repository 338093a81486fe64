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
//! Storage is the caller's, three slices written once ([`bound_motion`]): the MB triangles; their
//! keys (`K` consecutive [`Triangle`]s each) with optional key normals beside them; and their
//! spans ([`Span`], `S` per segment of the `K - 1`: the interpolated spheres and the prisms'
//! pads). A segment's inner Bézier control points are not stored: the triangle at a time
//! computes them from the keys around its segment ([`spline::controls`]), the same expression
//! the bounds are measured from.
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
pub use frame::{AffineKey, Frame, Frames};
pub use window::{SIZES_PER_SLAB, Window, slabs_for, slabs_for_where};

use crate::aabb::Aabb;
use crate::ray::Ray;
use crate::triangle::{Hit, ShearedRay, Triangle};
use bound::SphereRay;
use glam::Vec3;

/// The most keys one MB triangle may have.
pub const MAX_KEYS: u32 = 256;

/// One moving triangle: where its keys and spans are, and its whole-motion sphere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionTriangle {
    /// The index of its first key in [`Motion`]'s key slice.
    pub first_key: u32,
    /// Its number of keys, at least 2.
    pub keys: u32,
    /// The index of its first span; it has `spans` per segment.
    pub first_span: u32,
    /// Spans per segment, 1 to [`MAX_SPANS`] ([`spans_for`]).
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
    /// MB triangle `0` has fewer than 2 or more than [`MAX_KEYS`] keys, or keys or spans
    /// outside their slices.
    Range(u32),
    /// MB triangle `0` has a non-finite key, key normal or bound.
    NonFinite(u32),
    /// The key normals are neither absent nor one per key.
    NormalsLength,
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
                "moving triangle {i} has fewer than 2 or more than {MAX_KEYS} keys, or keys \
                 outside their slices"
            ),
            Self::NonFinite(i) => {
                write!(
                    f,
                    "moving triangle {i} has a non-finite key, key normal or bound"
                )
            }
            Self::NormalsLength => {
                f.write_str("the key normals are neither absent nor one per key")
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

/// Validated moving geometry over caller-owned slices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion<'a> {
    triangles: &'a [MotionTriangle],
    keys: &'a [Triangle],
    normals: &'a [[Vec3; 3]],
    spans: &'a [Span],
}

/// One MB triangle's slices.
#[derive(Clone, Copy)]
struct Parts<'a> {
    m: &'a MotionTriangle,
    keys: &'a [Triangle],
    spans: &'a [Span],
}

impl<'a> Parts<'a> {
    /// The span and the parameter within it of segment `s` at parameter `w`.
    #[inline]
    fn span(&self, s: u32, w: f32) -> Option<(&'a Span, f32)> {
        let per = self.m.spans;
        let x = w * per as f32;
        let j = (x as u32).min(per - 1);
        let span = self.spans.get((s * per + j) as usize)?;
        Some((span, (x - j as f32).clamp(0.0, 1.0)))
    }

    /// The triangle at the start (`end == 0`) or end (`end == 1`) of span `k` (of all the
    /// triangle's spans).
    fn span_end(&self, k: usize, end: usize) -> Option<Triangle> {
        let per = self.m.spans as usize;
        let (s, j) = (k / per, k % per + end);
        at(self.keys, s, j as f32 / per as f32)
    }
}

impl<'a> Motion<'a> {
    /// No moving geometry.
    pub const EMPTY: Motion<'static> = Motion {
        triangles: &[],
        keys: &[],
        normals: &[],
        spans: &[],
    };

    /// Checks every range and number once, so that queries never index out of range. `normals`
    /// is empty or holds one entry (three vertex normals) per key.
    pub fn new(
        triangles: &'a [MotionTriangle],
        keys: &'a [Triangle],
        normals: &'a [[Vec3; 3]],
        spans: &'a [Span],
    ) -> Result<Self, MotionError> {
        if !cfg!(feature = "motion") && !triangles.is_empty() {
            return Err(MotionError::Disabled);
        }
        if u32::try_from(triangles.len()).is_err() {
            return Err(MotionError::TooMany);
        }
        if !normals.is_empty() && normals.len() != keys.len() {
            return Err(MotionError::NormalsLength);
        }
        for (m, i) in triangles.iter().zip(0u32..) {
            let k = m.first_key as usize;
            let n = m.keys as usize;
            let p = m.first_span as usize;
            let in_range = (2..=MAX_KEYS).contains(&m.keys)
                && (1..=MAX_SPANS).contains(&m.spans)
                && k.checked_add(n).is_some_and(|e| e <= keys.len())
                && p.checked_add((n - 1) * m.spans as usize)
                    .is_some_and(|e| e <= spans.len());
            if !in_range {
                return Err(MotionError::Range(i));
            }
            let per = m.spans as usize;
            let finite = keys[k..k + n].iter().all(Triangle::is_finite)
                && normals
                    .get(k..k + n)
                    .is_none_or(|ns| ns.iter().flatten().all(|v| v.is_finite()))
                && spans[p..p + (n - 1) * per].iter().all(|b| {
                    b.centre.iter().all(|c| c.is_finite())
                        && b.radius.iter().all(|r| r.is_finite() && *r >= 0.0)
                        && b.pad.is_finite()
                })
                && m.bound.centre.is_finite()
                && m.bound.radius.is_finite();
            if !finite {
                return Err(MotionError::NonFinite(i));
            }
        }
        Ok(Self {
            triangles,
            keys,
            normals,
            spans,
        })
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

    /// Bytes of storage: MB triangles, keys, key normals and span bounds.
    pub fn bytes(&self) -> usize {
        core::mem::size_of_val(self.triangles)
            + core::mem::size_of_val(self.keys)
            + core::mem::size_of_val(self.normals)
            + core::mem::size_of_val(self.spans)
    }

    #[inline]
    fn parts(&self, i: u32) -> Option<Parts<'a>> {
        let m = self.triangles.get(i as usize)?;
        let k = m.first_key as usize;
        let p = m.first_span as usize;
        let n = (m.keys as usize).checked_sub(1)?;
        Some(Parts {
            m,
            keys: self.keys.get(k..k + n + 1)?,
            spans: self.spans.get(p..p + n * m.spans as usize)?,
        })
    }

    /// The keys of MB triangle `i`.
    pub fn keys(&self, i: u32) -> Option<&'a [Triangle]> {
        self.parts(i).map(|p| p.keys)
    }

    /// The spans of MB triangle `i`, segment by segment.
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
        at(p.keys, s as usize, w)
    }

    /// The vertex normals of MB triangle `i` at `time`, interpolated like its vertices (not
    /// normalized), or `None` without key normals.
    pub fn normals_at(&self, i: u32, time: f32) -> Option<[Vec3; 3]> {
        let m = self.triangles.get(i as usize)?;
        let k = m.first_key as usize;
        let normals = self.normals.get(k..k + m.keys as usize)?;
        let (s, w) = spline::segment_at(time, m.keys);
        let s = s as usize;
        if normals.len() <= 2 {
            let (a, b) = (normals.first()?, normals.last()?);
            return Some([0, 1, 2].map(|v| spline::lerp(a[v], b[v], w)));
        }
        Some([0, 1, 2].map(|v| {
            spline::controls(normals.len(), s, |k| normals[k][v])
                .map_or(normals[s][v], |c| spline::bezier(&c, w))
        }))
    }

    /// The box that holds MB triangle `i` at every time: the prisms of its spans grown by their
    /// pads.
    pub fn bounds(&self, i: u32) -> Option<Aabb> {
        let p = self.parts(i)?;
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
    /// its spans' prisms meets the box grown by the span's pad ([`sweep`]).
    pub fn may_overlap(&self, i: u32, centre: Vec3, half: Vec3) -> bool {
        let Some(p) = self.parts(i) else {
            return false;
        };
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
    /// sphere `stages` (tested with `sphere_ray`, the same ray prepared for spheres); `stats`
    /// counts what each stage did.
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
            let (span, u) = p.span(s, w)?;
            let sphere = span.at(u);
            if !sphere_ray.may_meet(sphere.centre, sphere.radius) {
                stats.rejected_at_time += 1;
                return None;
            }
        }
        let tri = at(p.keys, s as usize, w)?;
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
fn at(keys: &[Triangle], s: usize, w: f32) -> Option<Triangle> {
    let (a, b) = (keys.get(s)?, keys.get(s + 1)?);
    if keys.len() == 2 {
        return Some(Triangle {
            v: [0, 1, 2].map(|i| spline::lerp(a.v[i], b.v[i], w)),
        });
    }
    let [c0, c1, c2] = [0, 1, 2].map(|i| bound::vertex_controls(keys, s, i));
    Some(Triangle {
        v: [
            spline::bezier(&c0?, w),
            spline::bezier(&c1?, w),
            spline::bezier(&c2?, w),
        ],
    })
}
