//! Several grids in one set of storage: laid out one after another in three caller-owned slices,
//! each grid's indices relative to its own part, with `ends` saying where each part ends. The
//! slabs of time and the rest poses of moving objects keep their grids this way, so that a
//! caller allocates three vectors however many grids there are.

use super::build::GridSizes;
use super::level::GridLevel;
use super::{Cell, Grid};

/// Grids laid out one after another over caller-owned storage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridParts<'a> {
    levels: &'a [GridLevel],
    cells: &'a [Cell],
    refs: &'a [u32],
    ends: &'a [GridSizes],
}

impl<'a> GridParts<'a> {
    /// Wraps `ends.len()` grids: grid `j`'s levels, cells and references end at `ends[j]` and
    /// start where grid `j - 1`'s end. Storage from elsewhere cannot make traversal panic: a part
    /// out of range reads as an empty grid.
    pub fn new(
        levels: &'a [GridLevel],
        cells: &'a [Cell],
        refs: &'a [u32],
        ends: &'a [GridSizes],
    ) -> Self {
        Self {
            levels,
            cells,
            refs,
            ends,
        }
    }

    /// The number of grids.
    pub fn len(&self) -> usize {
        self.ends.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.ends.is_empty()
    }

    /// Grid `j` (an empty grid when `j` or its part is out of range).
    pub fn grid(&self, j: usize) -> Grid<'a> {
        let start = match j.checked_sub(1) {
            Some(i) => self.ends.get(i).copied(),
            None => Some(GridSizes::default()),
        };
        let part = start.zip(self.ends.get(j).copied()).and_then(|(a, b)| {
            Some(Grid::new(
                self.levels.get(a.levels..b.levels)?,
                self.cells.get(a.cells..b.cells)?,
                self.refs.get(a.refs..b.refs)?,
            ))
        });
        part.unwrap_or(Grid::new(&[], &[], &[]))
    }

    /// Bytes of storage the grids use.
    pub fn bytes(&self) -> usize {
        core::mem::size_of_val(self.levels)
            + core::mem::size_of_val(self.cells)
            + core::mem::size_of_val(self.refs)
    }
}
