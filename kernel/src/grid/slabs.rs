//! Grids over slabs of time: long motion listed for one part of the frame at a time.
//!
//! A moving triangle that crosses many cells over the frame is listed in all of them, and every
//! ray that walks one of those cells tests it, whatever the ray's time. Cutting the frame into `n`
//! equal slabs and building one grid per slab over the moving geometry seen through the slab's
//! window ([`Window`](crate::motion::Window)) lists each triangle only along the part of its path
//! it sweeps during the slab; a ray walks the grid of the slab its time falls in. Every triangle a
//! ray can hit at its time is listed in that grid wherever the ray can meet it, so the walk finds
//! exactly the hit of one grid over the whole frame (and of brute force), bit for bit. Embree's
//! multi-segment motion blur BVH splits time the same way.
//!
//! The grids lie one after another in three caller-owned slices ([`GridParts`]).

use super::build::GridSizes;
use super::level::GridLevel;
use super::parts::GridParts;
use super::{Cell, Grid};

/// The most slabs a frame is cut into.
pub const MAX_SLABS: u32 = 64;

/// One grid per slab of a time interval (the shutter), over caller-owned storage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeSlabs<'a> {
    from: f32,
    to: f32,
    parts: GridParts<'a>,
}

impl<'a> TimeSlabs<'a> {
    /// Wraps the grids of `ends.len()` equal slabs of the frame times `[from, to]`, laid out one
    /// after another: slab `j`'s levels, cells and references end at `ends[j]` and start where
    /// slab `j - 1`'s end. Storage from elsewhere cannot make traversal panic: a part out of
    /// range reads as an empty grid.
    pub fn new(
        [from, to]: [f32; 2],
        levels: &'a [GridLevel],
        cells: &'a [Cell],
        refs: &'a [u32],
        ends: &'a [GridSizes],
    ) -> Self {
        Self {
            from,
            to,
            parts: GridParts::new(levels, cells, refs, ends),
        }
    }

    /// The number of slabs.
    pub fn len(&self) -> usize {
        self.parts.len()
    }

    /// Whether there are none (every ray is then left to brute force).
    pub fn is_empty(&self) -> bool {
        self.parts.is_empty()
    }

    /// The frame times of slab `j` of `n` equal slabs of `[from, to]`.
    pub fn window([from, to]: [f32; 2], j: u32, n: u32) -> (f32, f32) {
        let n = n.max(1) as f32;
        let d = to - from;
        (from + d * (j as f32 / n), from + d * ((j + 1) as f32 / n))
    }

    /// The slab that frame time `time` falls in, or `None` outside `[from, to]` (and for NaN).
    #[inline]
    pub fn slab_of(&self, time: f32) -> Option<usize> {
        if !(time >= self.from && time <= self.to) {
            return None;
        }
        let n = self.parts.len();
        let d = self.to - self.from;
        let x = if d > 0.0 {
            (time - self.from) / d * n as f32
        } else {
            0.0
        };
        // `as` saturates, and sends NaN to 0.
        Some((x as usize).min(n.saturating_sub(1)))
    }

    /// The grid of slab `j`.
    pub fn grid(&self, j: usize) -> Grid<'a> {
        self.parts.grid(j)
    }

    /// The grid that serves rays of frame time `time`, or `None` for a time outside the slabs
    /// (no render makes such rays; the caller tests them by brute force).
    #[inline]
    pub fn at(&self, time: f32) -> Option<Grid<'a>> {
        self.slab_of(time).map(|j| self.grid(j))
    }

    /// Bytes of storage the grids use.
    pub fn bytes(&self) -> usize {
        self.parts.bytes()
    }
}
