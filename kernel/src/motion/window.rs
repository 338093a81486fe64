//! Moving geometry seen through a time window of the frame: what the rays of one part of the
//! shutter can meet, for a grid that serves only those rays ([`TimeSlabs`](crate::grid::TimeSlabs)).
//!
//! A window `[from, to]` of frame time covers part of some spans. On span `[t_a, t_b]` with end
//! triangles `A` and `B` the triangle at parameter `u` lies within the span's pad of the chord
//! triangle `L(u) = lerp(A, B, u)` ([`bound`](super::bound)). For `u` in `[u_0, u_1]`, `L(u)` is
//! `lerp(L(u_0), L(u_1), (u - u_0) / (u_1 - u_0))`: the chord motion between the two sub-ends,
//! so the prism between `L(u_0)` and `L(u_1)`, grown by the same pad, holds the triangle over the
//! part of the span the window covers, and the sweep test of the whole frame
//! ([`sweep::may_meet`](super::sweep::may_meet)) applies to it unchanged. A window covering a whole
//! span uses the span's own ends and spheres, exactly as the whole frame does.
//!
//! ## Rounding
//! The sub-ends are computed in `f32`, a few units in the last place from the exact chord points:
//! their pad grows by `2^-20` of the largest coordinate in play (the span's pad already carries
//! `2^-16` of it for the rounding of the end triangles and of the ray's own evaluation). The
//! window itself is widened by `2^-16` of frame time on each side, far above the rounding by which
//! a ray's time becomes a segment parameter, so a ray whose time lies in the window builds its
//! triangle inside the part of the span listed.

use super::{Motion, Parts, Span};
use crate::aabb::Aabb;
use crate::primitives::Listing;
use crate::triangle::Triangle;
use glam::Vec3;

/// How far a window reaches past its ends, in frame time.
const WIDEN: f64 = 1.0 / 65_536.0;

/// The margin added to a sub-span's pad, relative to its largest coordinate.
const SUB_MARGIN: f32 = 1.0 / 1_048_576.0;

/// MB triangles over the frame times `[from, to]`: a [`Listing`] that lists each one where it
/// can be during the window only.
#[derive(Clone, Copy, Debug)]
pub struct Window<'m, 'a> {
    motion: &'m Motion<'a>,
    from: f64,
    to: f64,
}

/// The part of one span a window covers: the triangles at its ends, the pad around the chord
/// motion between them, and a box that holds it.
#[derive(Debug)]
pub struct Piece {
    start: Triangle,
    end: Triangle,
    pad: f32,
    lo: Vec3,
    hi: Vec3,
}

impl<'m, 'a> Window<'m, 'a> {
    /// The MB triangles of `motion` over frame times `[from, to]`.
    pub fn new(motion: &'m Motion<'a>, from: f32, to: f32) -> Self {
        Self {
            motion,
            from: f64::from(from) - WIDEN,
            to: f64::from(to) + WIDEN,
        }
    }

    /// Whether the window covers the whole frame: it then lists exactly what the frame does.
    fn whole(&self) -> bool {
        self.from <= 0.0 && self.to >= 1.0
    }

    /// Calls `f` with the part of every span of MB triangle `p` that the window covers, in
    /// span order; `false` (and an early stop) if an end triangle cannot be built, which the
    /// callers answer conservatively.
    fn pieces(&self, p: &Parts<'a>, mut f: impl FnMut(Piece) -> bool) -> bool {
        // A ray's time is clamped into the frame before it picks a segment.
        let (from, to) = (self.from.clamp(0.0, 1.0), self.to.clamp(0.0, 1.0));
        // Spans are equal in time: span `k` of `n` covers `[k / n, (k + 1) / n]`.
        let n = p.spans.len();
        if n == 0 {
            // Listed by its sphere instead (see `shape`).
            return true;
        }
        let time = |k: usize| k as f64 / n as f64;
        let first = (libm::floor(from * n as f64) as usize).min(n.saturating_sub(1));
        let last = (libm::ceil(to * n as f64) as usize).clamp(first + 1, n);
        for (k, span) in p.spans.iter().enumerate().take(last).skip(first) {
            let (ta, tb) = (time(k), time(k + 1));
            let (Some(a), Some(b)) = (p.span_end(k, 0), p.span_end(k, 1)) else {
                return false;
            };
            let piece = if from <= ta && to >= tb {
                let (lo, hi) = span.sphere_box();
                Piece {
                    start: a,
                    end: b,
                    pad: span.pad,
                    lo,
                    hi,
                }
            } else {
                let part = |t: f64| ((t - ta) / (tb - ta)).clamp(0.0, 1.0) as f32;
                sub_piece(span, &a, &b, part(from), part(to))
            };
            if !f(piece) {
                return true;
            }
        }
        true
    }
}

/// The part `[u0, u1]` of the span from `a` to `b`.
fn sub_piece(span: &Span, a: &Triangle, b: &Triangle, u0: f32, u1: f32) -> Piece {
    let at = |u: f32| Triangle {
        v: [0, 1, 2].map(|i| super::spline::lerp(a.v[i], b.v[i], u)),
    };
    let (start, end) = (at(u0), at(u1));
    let magnitude =
        a.v.iter()
            .chain(&b.v)
            .fold(0.0f32, |m, v| m.max(v.abs().max_element()));
    let margin = magnitude * SUB_MARGIN;
    let (s0, s1) = (span.at(u0), span.at(u1));
    let (r0, r1) = (
        Vec3::splat(s0.radius + margin),
        Vec3::splat(s1.radius + margin),
    );
    Piece {
        start,
        end,
        pad: span.pad + margin,
        lo: (s0.centre - r0).min(s1.centre - r1),
        hi: (s0.centre + r0).max(s1.centre + r1),
    }
}

/// The most pieces a window's cell test keeps at hand per triangle; a triangle with more
/// (a long motion of many spans in a wide window) builds them again for each cell.
const KEPT_PIECES: usize = 8;

/// An MB triangle as a window's cell test needs it: its pieces, when they are few enough to
/// keep.
#[derive(Debug)]
pub struct WindowShape {
    /// The MB triangle.
    index: u32,
    /// How it is tested against a cell.
    test: ShapeTest,
    /// The pieces the window covers, in span order, when `test` is [`ShapeTest::Kept`].
    pieces: heapless::Vec<Piece, KEPT_PIECES>,
}

/// How a [`WindowShape`] is tested.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum ShapeTest {
    /// By its kept pieces.
    Kept,
    /// By its pieces built again for each cell (too many to keep).
    Rebuilt,
    /// As the whole frame lists it.
    Whole,
}

impl Window<'_, '_> {
    fn piece_meets(piece: &Piece, centre: Vec3, half: Vec3) -> bool {
        let outside =
            (piece.lo - centre).cmpgt(half).any() || (piece.hi - centre).cmplt(-half).any();
        !outside && super::sweep::may_meet(&piece.start.v, &piece.end.v, piece.pad, centre, half)
    }
}

impl Listing for Window<'_, '_> {
    type Shape = WindowShape;

    fn count(&self) -> usize {
        self.motion.len()
    }

    fn bounds(&self, i: u32) -> Option<Aabb> {
        self.shape(i).map(|(b, _)| b)
    }

    fn shape(&self, i: u32) -> Option<(Aabb, WindowShape)> {
        let whole = |b| {
            let shape = WindowShape {
                index: i,
                test: ShapeTest::Whole,
                pieces: heapless::Vec::new(),
            };
            Some((b, shape))
        };
        let p = self.motion.parts(i)?;
        // Without spans, the whole sphere stands in at every time.
        if self.whole() || p.spans.is_empty() {
            return whole(self.motion.bounds(i)?);
        }
        let mut b = Aabb::EMPTY;
        let mut pieces = heapless::Vec::new();
        let mut all_kept = true;
        let complete = self.pieces(&p, |piece| {
            let pad = Vec3::splat(piece.pad);
            for v in piece.start.v.iter().chain(&piece.end.v) {
                b = b.grow(*v - pad).grow(*v + pad);
            }
            all_kept = all_kept && pieces.push(piece).is_ok();
            true
        });
        if !complete {
            // An end triangle that cannot be built: listed as the whole frame lists it.
            return whole(self.motion.bounds(i)?);
        }
        if b.is_empty() {
            return None;
        }
        let test = if all_kept {
            ShapeTest::Kept
        } else {
            pieces.clear();
            ShapeTest::Rebuilt
        };
        Some((
            b,
            WindowShape {
                index: i,
                test,
                pieces,
            },
        ))
    }

    fn overlaps(&self, shape: &WindowShape, centre: Vec3, half: Vec3) -> bool {
        match shape.test {
            ShapeTest::Kept => shape
                .pieces
                .iter()
                .any(|p| Self::piece_meets(p, centre, half)),
            ShapeTest::Whole => self.motion.may_overlap(shape.index, centre, half),
            ShapeTest::Rebuilt => {
                let Some(p) = self.motion.parts(shape.index) else {
                    return false;
                };
                let mut met = false;
                let complete = self.pieces(&p, |piece| {
                    met = Self::piece_meets(&piece, centre, half);
                    !met
                });
                met || !complete
            }
        }
    }
}

/// How far, in its own size, an MB triangle travels during one slab of the time that
/// [`slabs_for`] cuts.
pub const SIZES_PER_SLAB: f64 = 2.0;

/// How many equal slabs of the frame times `[from, to]` to cut for `motion`: the fewest for
/// which its MB triangles travel, on average, at most [`SIZES_PER_SLAB`] of their own size
/// (their longest edge) during one, up to `max`; 1 (one grid over the whole frame) for motion
/// that small, an empty or instantaneous interval, and no moving geometry.
pub fn slabs_for(motion: &Motion, shutter: [f32; 2], max: u32) -> u32 {
    slabs_for_where(motion, shutter, max, |_| true)
}

/// [`slabs_for`] counting only the MB triangles `i` for which `keep(i)` holds (1 for none).
pub fn slabs_for_where(
    motion: &Motion,
    [from, to]: [f32; 2],
    max: u32,
    keep: impl Fn(u32) -> bool,
) -> u32 {
    if !(to > from) || motion.is_empty() {
        return 1;
    }
    let window = Window::new(motion, from, to);
    let (mut sum, mut count) = (0.0f64, 0u32);
    for i in 0..u32::try_from(motion.len()).unwrap_or(u32::MAX) {
        if !keep(i) {
            continue;
        }
        let Some(p) = motion.parts(i) else {
            continue;
        };
        let mut path = [0.0f64; 3];
        let mut size = 0.0f64;
        window.pieces(&p, |piece| {
            for (v, l) in path.iter_mut().enumerate() {
                *l += f64::from((piece.end.v[v] - piece.start.v[v]).length());
            }
            let t = &piece.start.v;
            for (a, b) in [(0, 1), (1, 2), (2, 0)] {
                size = size.max(f64::from((t[a] - t[b]).length()));
            }
            true
        });
        let ratio = path.iter().copied().fold(0.0, f64::max) / size;
        if ratio.is_finite() {
            sum += ratio;
            count += 1;
        }
    }
    if count == 0 {
        return 1;
    }
    let slabs = libm::ceil(sum / f64::from(count) / SIZES_PER_SLAB);
    // `as` saturates (and sends NaN to 0).
    (slabs as u32).clamp(1, max.max(1))
}
