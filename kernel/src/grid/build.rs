//! Building the grid: a counting pass that sizes the storage, then a fill pass that writes it.
//!
//! Both passes run the same recursion and take the same decisions in the same order, so the fill
//! pass uses exactly the sizes the counting pass reported:
//!
//! 1. The root covers the bounds of all triangles that can be hit (non-degenerate ones).
//! 2. For a level, every candidate triangle is counted into each cell it is listed in (padded
//!    cell range, then the exact overlap test), a prefix sum places the runs, and a second sweep
//!    writes the references; runs are therefore sorted by triangle index.
//! 3. A root cell holding more than `max_leaf` triangles becomes a nested level over the part of
//!    the cell its triangles occupy (the cell's box intersected with their bounds), built the same
//!    way from the cell's run, in cell order.
//!
//! Both passes take a nested level's candidates from its cell's run in the root: the fill pass
//! from the reference slice it has written, the counting pass from the same runs laid out in a
//! caller scratch slice of [`GridPlan::count_scratch_len`] values.

use super::level::GridLevel;
use super::{Cell, Grid, GridParams};
use crate::aabb::Aabb;
use crate::primitives::Listing;

/// Why a grid could not be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum GridError {
    /// More triangles, cells or references than `u32` can index.
    TooLarge,
    /// A storage or scratch slice is shorter than the counting pass said.
    StorageTooSmall,
    /// A parameter is not a positive finite number.
    BadParams,
}

impl core::fmt::Display for GridError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::TooLarge => {
                f.write_str("the grid needs more triangles, cells or references than 32 bits count")
            }
            Self::StorageTooSmall => {
                f.write_str("a grid storage or scratch slice is shorter than the plan says")
            }
            Self::BadParams => f.write_str("a grid parameter is not a positive finite number"),
        }
    }
}

impl core::error::Error for GridError {}

/// The lengths of the three storage slices.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GridSizes {
    /// Levels, the root included.
    pub levels: usize,
    /// Cells of all levels.
    pub cells: usize,
    /// Triangle references of all leaf cells.
    pub refs: usize,
}

/// The root level and parameters of a grid over a triangle slice.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridPlan {
    root: GridLevel,
    params: GridParams,
    triangles: u32,
}

/// The top bit of a root triangle's word in the counting scratch: set when the bits below say
/// at which places of its cell range ([`GridLevel::for_each_listed_at`]) it is listed; clear
/// for a triangle listed past the 31st place, or nowhere, which the scatter lists again.
const PLACED: u32 = 1 << 31;

/// The deepest nesting below the root: nested grids are leaves (a two-level grid).
///
/// The counting pass finds a nested level's candidates in the root's runs, which it lays out in
/// its scratch; a level below that would need the nested runs too, whose size the counting pass
/// cannot know before it has counted them.
pub const MAX_NESTING: u32 = 1;

impl GridPlan {
    /// Plans a grid over `triangles` (static or moving): one sweep for the bounds, no storage.
    pub fn new<P: Listing + ?Sized>(triangles: &P, params: &GridParams) -> Result<Self, GridError> {
        let positive = |x: f32| x.is_finite() && x > 0.0;
        if !positive(params.density) || !positive(params.nested_density) {
            return Err(GridError::BadParams);
        }
        let n = u32::try_from(triangles.count()).map_err(|_| GridError::TooLarge)?;
        let mut bounds = Aabb::EMPTY;
        let mut live = 0u32;
        for b in (0..n).filter_map(|i| triangles.bounds(i)) {
            bounds = bounds.union(b);
            live += 1;
        }
        if bounds.is_empty() {
            bounds = Aabb::new(glam::Vec3::ZERO, glam::Vec3::ZERO);
        }
        let root = GridLevel::new(
            bounds,
            live,
            params.density,
            params.max_root_resolution,
            0,
            params.reach,
        );
        Ok(Self {
            root,
            params: GridParams {
                max_depth: params.max_depth.min(MAX_NESTING),
                ..*params
            },
            triangles: n,
        })
    }

    /// Plans a grid over `triangles` and counts the storage it needs, the counting pass's scratch
    /// made by `scratch(len)` (a `Vec`, for a caller that allocates): the plan, and the slice
    /// lengths that [`GridPlan::fill`] and [`build_into`] then take. A caller with fixed buffers
    /// uses [`GridStorage`] instead.
    pub fn sized<P: Listing + ?Sized, S: AsMut<[u32]>>(
        triangles: &P,
        params: &GridParams,
        scratch: impl FnOnce(usize) -> S,
    ) -> Result<(Self, GridSizes), GridError> {
        let plan = Self::new(triangles, params)?;
        let mut scratch = scratch(plan.count_scratch_len(triangles));
        let sizes = plan.count(triangles, scratch.as_mut())?;
        Ok((plan, sizes))
    }

    /// The root level.
    pub fn root(&self) -> &GridLevel {
        &self.root
    }

    /// The length of the scratch slice [`GridPlan::count`] needs: the root's counters, room for
    /// the root's references, bounded by the cells each triangle's padded box reaches (the
    /// overlap test only removes cells from those), and a word per triangle. One sweep over the
    /// triangles, no storage.
    pub fn count_scratch_len<P: Listing + ?Sized>(&self, triangles: &P) -> usize {
        let mut root_refs = 0usize;
        for b in (0..self.triangles).filter_map(|i| triangles.bounds(i)) {
            let (lo, hi) = self.root.box_range(&b);
            let span = |a: usize| (hi[a] - lo[a] + 1) as usize;
            root_refs = root_refs.saturating_add(span(0) * span(1) * span(2));
        }
        (self.root.cell_count() as usize)
            .saturating_add(self.triangles as usize)
            .saturating_add(root_refs)
    }

    fn nested_level(
        &self,
        parent: &GridLevel,
        cell: [u32; 3],
        bounds: Aabb,
        n: u32,
        first: u32,
    ) -> GridLevel {
        // The part of the cell that the triangles occupy.
        let cell_box = parent.cell_box(cell);
        let lo = bounds.min.max(cell_box.min);
        let hi = bounds.max.min(cell_box.max).max(lo);
        GridLevel::new(
            Aabb::new(lo, hi),
            n,
            self.params.nested_density,
            self.params.max_nested_resolution,
            first,
            self.params.reach,
        )
    }

    /// The counting pass: the storage lengths [`GridPlan::fill`] needs. `scratch` must hold
    /// [`GridPlan::count_scratch_len`] values.
    ///
    /// It lays out the root's runs in `scratch` as the fill pass lays them out in the reference
    /// slice, so a nested level finds its candidates in its root cell's run. It is
    /// [`GridPlan::count_root`] and then [`GridPlan::count_nest`] for each of
    /// [`GridPlan::counted_nests`], in order; a caller may count the nests on several threads
    /// instead.
    pub fn count<P: Listing + ?Sized>(
        &self,
        triangles: &P,
        scratch: &mut [u32],
    ) -> Result<GridSizes, GridError> {
        let mut sizes = self.count_root(triangles, scratch)?;
        for nest in self.counted_nests(triangles, scratch) {
            let nest = nest?;
            sizes = sizes.with_nest(&nest.level, self.count_nest(triangles, &nest))?;
        }
        Ok(sizes)
    }

    /// The root's part of the counting pass: its storage lengths, the root's runs laid out in
    /// `scratch` (of [`GridPlan::count_scratch_len`] values) for [`GridPlan::counted_nests`].
    /// It is [`GridPlan::place_root`] over every triangle, then
    /// [`GridPlan::count_root_placed`]; a caller may place the triangles on several threads.
    pub fn count_root<P: Listing + ?Sized>(
        &self,
        triangles: &P,
        scratch: &mut [u32],
    ) -> Result<GridSizes, GridError> {
        self.place_root(triangles, 0, self.root_places(scratch)?);
        self.count_root_placed(triangles, scratch)
    }

    /// The words of `scratch` (of [`GridPlan::count_scratch_len`] values) that say where in its
    /// root cell range each triangle is listed: the last, one per triangle.
    pub fn root_places<'s>(&self, scratch: &'s mut [u32]) -> Result<&'s mut [u32], GridError> {
        self.split_scratch(scratch).map(|(_, _, places)| places)
    }

    /// The counting scratch cut into the root's counters, the room for its runs and the
    /// triangles' places.
    #[allow(clippy::type_complexity)]
    fn split_scratch<'s>(
        &self,
        scratch: &'s mut [u32],
    ) -> Result<(&'s mut [u32], &'s mut [u32], &'s mut [u32]), GridError> {
        let (ends, rest) = scratch
            .split_at_mut_checked(self.root.cell_count() as usize)
            .ok_or(GridError::StorageTooSmall)?;
        let (runs, places) = rest
            .len()
            .checked_sub(self.triangles as usize)
            .map(|at| rest.split_at_mut(at))
            .ok_or(GridError::StorageTooSmall)?;
        Ok((ends, runs, places))
    }

    /// Tests triangles `first..first + places.len()` against the root cells their boxes reach
    /// and writes, for each, where in that range it is listed: the top bit and a bit per place,
    /// or 0 for a triangle listed past the 31st place (or nowhere), which the count lists again.
    pub fn place_root<P: Listing + ?Sized>(&self, triangles: &P, first: u32, places: &mut [u32]) {
        for (t, placed) in (first..=u32::MAX).zip(places.iter_mut()) {
            let mut bits = PLACED;
            if let Some((b, shape)) = triangles.shape(t) {
                let last = PLACED.trailing_zeros();
                self.root.for_each_listed_at(
                    &b,
                    P::CONNECTED,
                    |cells| triangles.cell_test(&shape, cells),
                    |_, at| bits = if at < last { bits | 1 << at } else { 0 },
                );
            } else {
                bits = 0;
            }
            *placed = bits;
        }
    }

    /// [`GridPlan::count_root`] once [`GridPlan::place_root`] has placed every triangle in
    /// [`GridPlan::root_places`]: no cell is tested again but those of the triangles it could
    /// not place.
    pub fn count_root_placed<P: Listing + ?Sized>(
        &self,
        triangles: &P,
        scratch: &mut [u32],
    ) -> Result<GridSizes, GridError> {
        if triangles.count() != self.triangles as usize {
            return Err(GridError::StorageTooSmall);
        }
        let root = &self.root;
        let n_cells = root.cell_count() as usize;
        let (ends, rest, places) = self.split_scratch(scratch)?;
        // Counts, then exclusive prefix sums, then the scatter turns each entry into its run's end.
        ends.fill(0);
        for (t, &placed) in (0..self.triangles).zip(places.iter()) {
            for_each_placed(root, triangles, t, placed, |i| {
                if let Some(e) = ends.get_mut(local_index(root, i)) {
                    *e += 1;
                }
            });
        }
        let mut total = 0u64;
        let mut listing = 0usize;
        for e in ends.iter_mut() {
            let count = u64::from(*e);
            *e = u32::try_from(total).map_err(|_| GridError::TooLarge)?;
            total += count;
            listing += usize::from(count != 0);
        }
        let root_refs = usize::try_from(total).map_err(|_| GridError::TooLarge)?;
        let words = if super::reach::has_words(0, root) {
            listing
        } else {
            0
        };
        let runs = rest
            .get_mut(..root_refs)
            .ok_or(GridError::StorageTooSmall)?;
        for (t, &placed) in (0..self.triangles).zip(places.iter()) {
            for_each_placed(root, triangles, t, placed, |i| {
                if let Some(e) = ends.get_mut(local_index(root, i)) {
                    if let Some(slot) = runs.get_mut(*e as usize) {
                        *slot = t;
                    }
                    *e += 1;
                }
            });
        }
        Ok(GridSizes {
            levels: 1,
            cells: n_cells,
            refs: root_refs
                .checked_add(words)
                .filter(|&r| r <= u32::MAX as usize)
                .ok_or(GridError::TooLarge)?,
        })
    }

    /// The nested levels the counting pass found, in order, from the `scratch` that
    /// [`GridPlan::count_root`] filled; none for a grid of one level.
    pub fn counted_nests<'s, P: Listing + ?Sized>(
        &'s self,
        triangles: &'s P,
        scratch: &'s [u32],
    ) -> Nests<'s, P, impl Fn(usize) -> &'s [u32] + 's> {
        let n_cells = self.root.cell_count() as usize;
        let (ends, runs) = scratch.split_at(n_cells.min(scratch.len()));
        let run = move |c: usize| {
            let start = c
                .checked_sub(1)
                .and_then(|p| ends.get(p))
                .map_or(0, |&e| e as usize);
            let end = ends.get(c).map_or(start, |&e| e as usize);
            runs.get(start..end).unwrap_or(&[])
        };
        Nests::new(self, triangles, run)
    }

    /// The references of a nested level: one sweep over its candidates.
    pub fn count_nest<P: Listing + ?Sized>(&self, triangles: &P, nest: &Nest<'_>) -> usize {
        let mut refs = 0usize;
        for &t in nest.candidates {
            for_each_cell(&nest.level, triangles, t, true, |_| refs += 1);
        }
        refs
    }

    /// At most how many values [`GridPlan::list_nest`] writes for `nest`: two for each cell of
    /// each candidate's padded cell range (the cell test only removes cells from those). One
    /// sweep over the candidates' boxes, no cell test.
    pub fn nest_listing_len<P: Listing + ?Sized>(&self, triangles: &P, nest: &Nest<'_>) -> usize {
        let mut len = 0usize;
        for b in nest
            .candidates
            .iter()
            .filter_map(|&t| triangles.listed_bounds(t))
        {
            let (lo, hi) = nest.level.box_range(&b);
            let span = |a: usize| (hi[a] - lo[a] + 1) as usize;
            len = len.saturating_add(2 * span(0) * span(1) * span(2));
        }
        len
    }

    /// Lists `nest`: calls `each(cell within the level, triangle)` in the order its fill lists
    /// it. Those values, in pairs, are what [`GridPlan::fill_nest_listed`] takes (its references
    /// are as many as the calls).
    pub fn list_nest<P: Listing + ?Sized>(
        &self,
        triangles: &P,
        nest: &Nest<'_>,
        mut each: impl FnMut(u32, u32),
    ) {
        let level = &nest.level;
        for &t in nest.candidates {
            for_each_cell(level, triangles, t, true, |i| {
                each(local_index(level, i) as u32, t)
            });
        }
    }

    /// The fill pass: writes the grid into slices of exactly (or at least) the counted lengths.
    pub fn fill<'a, P: Listing + ?Sized>(
        &self,
        triangles: &P,
        levels: &'a mut [GridLevel],
        cells: &'a mut [Cell],
        refs: &'a mut [u32],
    ) -> Result<GridSizes, GridError> {
        self.fill_with(triangles, levels, cells, refs, &mut [])
    }

    /// [`GridPlan::fill`] with a scratch slice of any length (the counting pass's, say): a level
    /// whose listings (two values each) fit in it is listed in one sweep over its triangles
    /// instead of two, so each cell test runs once. The grid written is the same, byte for byte,
    /// whatever the scratch.
    ///
    /// It is [`GridPlan::fill_root`], [`GridPlan::fill_nest`] for each of
    /// [`GridPlan::filled_nests`] in its share of the storage, and [`GridPlan::finish_root`]; a
    /// caller that knows each nest's references (from [`GridPlan::count_nest`]) may fill the
    /// nests on several threads instead, with the same bytes.
    pub fn fill_with<'a, P: Listing + ?Sized>(
        &self,
        triangles: &P,
        levels: &'a mut [GridLevel],
        cells: &'a mut [Cell],
        refs: &'a mut [u32],
        scratch: &mut [u32],
    ) -> Result<GridSizes, GridError> {
        let root = self.fill_root(triangles, levels, cells, refs, scratch)?;
        self.fill_after_root(triangles, levels, cells, refs, root, scratch)
    }

    /// The rest of the fill pass once the root (of `root`'s sizes) is written: every nest in
    /// turn, then [`GridPlan::finish_root`].
    fn fill_after_root<P: Listing + ?Sized>(
        &self,
        triangles: &P,
        levels: &mut [GridLevel],
        cells: &mut [Cell],
        refs: &mut [u32],
        root: GridSizes,
        scratch: &mut [u32],
    ) -> Result<GridSizes, GridError> {
        let mut sizes = root;
        let n_root = sizes.cells;
        let (root_refs, rest) = refs.split_at_mut(sizes.refs.min(refs.len()));
        let (root_cells, mut rest_cells) = cells.split_at_mut(n_root.min(cells.len()));
        let mut rest_levels = levels.get_mut(1..).unwrap_or(&mut []);
        let mut rest_refs = rest;
        for nest in self.filled_nests(triangles, root_cells, root_refs) {
            let nest = nest?;
            let n = nest.level.cell_count() as usize;
            let (slot, more_levels) = core::mem::take(&mut rest_levels)
                .split_first_mut()
                .ok_or(GridError::StorageTooSmall)?;
            let (own_cells, more_cells) = core::mem::take(&mut rest_cells)
                .split_at_mut_checked(n)
                .ok_or(GridError::StorageTooSmall)?;
            let written = self.fill_nest(
                triangles,
                &nest,
                slot,
                own_cells,
                &mut *rest_refs,
                sizes.refs,
                scratch,
            )?;
            let (_, more_refs) = core::mem::take(&mut rest_refs).split_at_mut(written);
            (rest_levels, rest_cells, rest_refs) = (more_levels, more_cells, more_refs);
            sizes = sizes.with_nest(&nest.level, written)?;
        }
        self.finish_root(cells, refs)?;
        Ok(sizes)
    }

    /// The root's part of the fill pass: the root level, its cells and its runs (the nested
    /// cells' among them, which their nests take their candidates from), written into the start
    /// of each slice; its storage lengths. The nested cells are marked, and the root's reaches
    /// recorded, by [`GridPlan::finish_root`] once every nest is filled.
    pub fn fill_root<P: Listing + ?Sized>(
        &self,
        triangles: &P,
        levels: &mut [GridLevel],
        cells: &mut [Cell],
        refs: &mut [u32],
        scratch: &mut [u32],
    ) -> Result<GridSizes, GridError> {
        if triangles.count() != self.triangles as usize || levels.is_empty() {
            return Err(GridError::StorageTooSmall);
        }
        let n_cells = self.root.cell_count() as usize;
        let cells = cells.get_mut(..n_cells).ok_or(GridError::StorageTooSmall)?;
        levels[0] = self.root;
        let mut f = Filler {
            triangles,
            cells,
            refs,
            base: 0,
            pairs: scratch,
        };
        let words = super::reach::has_words(0, &self.root);
        let written = f.fill_level(&self.root, Candidates::All, words)?;
        Ok(GridSizes {
            levels: 1,
            cells: n_cells,
            refs: written,
        })
    }

    /// [`GridPlan::fill_root`] from the root's runs that [`GridPlan::count_root`] laid out in
    /// `counted`, instead of listing the triangles again: the same bytes, when `counted` is that
    /// scratch (anything else gives a grid that misses hits, never a panic).
    pub fn fill_root_counted(
        &self,
        levels: &mut [GridLevel],
        cells: &mut [Cell],
        refs: &mut [u32],
        counted: &[u32],
    ) -> Result<GridSizes, GridError> {
        let n_cells = self.root.cell_count() as usize;
        let (Some(slot), Some(cells), Some((ends, runs))) = (
            levels.first_mut(),
            cells.get_mut(..n_cells),
            counted.split_at_checked(n_cells),
        ) else {
            return Err(GridError::StorageTooSmall);
        };
        *slot = self.root;
        let words = super::reach::has_words(0, &self.root);
        let mut next = 0usize;
        let mut start = 0usize;
        for (cell, &end) in cells.iter_mut().zip(ends) {
            let run = runs
                .get(start..end as usize)
                .ok_or(GridError::StorageTooSmall)?;
            start = end as usize;
            if words && !run.is_empty() {
                *refs.get_mut(next).ok_or(GridError::StorageTooSmall)? = 0;
                next += 1;
            }
            let own = refs
                .get_mut(next..next + run.len())
                .ok_or(GridError::StorageTooSmall)?;
            own.copy_from_slice(run);
            *cell = Cell {
                first: u32::try_from(next).map_err(|_| GridError::TooLarge)?,
                count: run.len() as u32,
            };
            next += run.len();
        }
        Ok(GridSizes {
            levels: 1,
            cells: n_cells,
            refs: next,
        })
    }

    /// The nested levels of a grid whose root [`GridPlan::fill_root`] wrote into `cells` and
    /// `refs`, in order: the same as [`GridPlan::counted_nests`] gives.
    pub fn filled_nests<'s, P: Listing + ?Sized>(
        &'s self,
        triangles: &'s P,
        cells: &'s [Cell],
        refs: &'s [u32],
    ) -> Nests<'s, P, impl Fn(usize) -> &'s [u32] + 's> {
        let run = move |c: usize| {
            cells.get(c).map_or(&[][..], |cell| {
                let first = cell.first as usize;
                refs.get(first..first.saturating_add(cell.count as usize))
                    .unwrap_or(&[])
            })
        };
        Nests::new(self, triangles, run)
    }

    /// Fills `nest` into its level slot, its cells (exactly its level's count) and its share of
    /// the references, `refs`, which start at index `base` of the grid's reference slice; the
    /// references it wrote. `scratch` as for [`GridPlan::fill_with`].
    #[allow(clippy::too_many_arguments)]
    pub fn fill_nest<P: Listing + ?Sized>(
        &self,
        triangles: &P,
        nest: &Nest<'_>,
        slot: &mut GridLevel,
        cells: &mut [Cell],
        refs: &mut [u32],
        base: usize,
        scratch: &mut [u32],
    ) -> Result<usize, GridError> {
        if cells.len() != nest.level.cell_count() as usize {
            return Err(GridError::StorageTooSmall);
        }
        *slot = nest.level;
        let mut f = Filler {
            triangles,
            cells,
            refs,
            base,
            pairs: scratch,
        };
        let written = f.fill_level(&nest.level, Candidates::Run(nest.candidates), false)?;
        super::reach::mark(cells, nest.level.res, None);
        Ok(written)
    }

    /// [`GridPlan::fill_nest`] from the listing [`GridPlan::list_nest`] wrote into `pairs`,
    /// without testing a cell again: the same bytes.
    pub fn fill_nest_listed(
        &self,
        nest: &Nest<'_>,
        slot: &mut GridLevel,
        cells: &mut [Cell],
        refs: &mut [u32],
        base: usize,
        pairs: &[u32],
    ) -> Result<usize, GridError> {
        if cells.len() != nest.level.cell_count() as usize {
            return Err(GridError::StorageTooSmall);
        }
        *slot = nest.level;
        let written = write_pairs(cells, refs, base, pairs, false)?;
        super::reach::mark(cells, nest.level.res, None);
        Ok(written)
    }

    /// The end of the fill pass: each nested root cell made to point at its level, then the
    /// root's reaches recorded (a nested cell known as one).
    pub fn finish_root(&self, cells: &mut [Cell], refs: &mut [u32]) -> Result<(), GridError> {
        let n_cells = self.root.cell_count() as usize;
        let cells = cells.get_mut(..n_cells).ok_or(GridError::StorageTooSmall)?;
        if self.params.max_depth > 0 {
            let mut index = 1u32;
            for cell in cells.iter_mut() {
                if cell.count > self.params.max_leaf {
                    *cell = Cell {
                        first: index,
                        count: Cell::NESTED,
                    };
                    index = index.checked_add(1).ok_or(GridError::TooLarge)?;
                }
            }
        }
        let words = super::reach::has_words(0, &self.root).then_some(refs);
        super::reach::mark(cells, self.root.res, words);
        Ok(())
    }
}

impl GridSizes {
    /// These sizes with one more level, `level`, of `refs` references.
    pub fn with_nest(self, level: &GridLevel, refs: usize) -> Result<Self, GridError> {
        let fits = |n: usize| n <= u32::MAX as usize;
        Ok(Self {
            levels: self.levels + 1,
            cells: self
                .cells
                .checked_add(level.cell_count() as usize)
                .filter(|&n| fits(n))
                .ok_or(GridError::TooLarge)?,
            refs: self
                .refs
                .checked_add(refs)
                .filter(|&n| fits(n))
                .ok_or(GridError::TooLarge)?,
        })
    }
}

/// A nested level to build: its level (its first cell placed after those before it) and its
/// candidates, the run of its root cell.
#[derive(Clone, Copy, Debug)]
pub struct Nest<'s> {
    /// The nested level.
    pub level: GridLevel,
    /// Its candidate triangles.
    pub candidates: &'s [u32],
}

/// The nested levels of a grid in order, each placed after the ones before it: the root cells
/// holding more than [`GridParams::max_leaf`] triangles, whose runs `run` gives.
pub struct Nests<'s, P: Listing + ?Sized, R> {
    plan: &'s GridPlan,
    triangles: &'s P,
    run: R,
    cell: usize,
    next_cell: usize,
    failed: bool,
}

impl<'s, P: Listing + ?Sized, R: Fn(usize) -> &'s [u32]> Nests<'s, P, R> {
    fn new(plan: &'s GridPlan, triangles: &'s P, run: R) -> Self {
        let nests = plan.params.max_depth > 0;
        let n_cells = plan.root.cell_count() as usize;
        Self {
            plan,
            triangles,
            run,
            cell: if nests { 0 } else { n_cells },
            next_cell: n_cells,
            failed: false,
        }
    }
}

impl<'s, P: Listing + ?Sized, R: Fn(usize) -> &'s [u32]> Iterator for Nests<'s, P, R> {
    type Item = Result<Nest<'s>, GridError>;

    fn next(&mut self) -> Option<Self::Item> {
        let root = &self.plan.root;
        let n_cells = root.cell_count() as usize;
        while !self.failed && self.cell < n_cells {
            let c = self.cell;
            self.cell += 1;
            let run = (self.run)(c);
            if run.len() <= self.plan.params.max_leaf as usize {
                continue;
            }
            let mut bounds = Aabb::EMPTY;
            for b in run.iter().filter_map(|&t| self.triangles.listed_bounds(t)) {
                bounds = bounds.union(b);
            }
            let Ok(first) = u32::try_from(self.next_cell) else {
                self.failed = true;
                return Some(Err(GridError::TooLarge));
            };
            let level =
                self.plan
                    .nested_level(root, cell_coords(root, c), bounds, run.len() as u32, first);
            match self
                .next_cell
                .checked_add(level.cell_count() as usize)
                .filter(|&n| n <= u32::MAX as usize)
            {
                Some(n) => self.next_cell = n,
                None => {
                    self.failed = true;
                    return Some(Err(GridError::TooLarge));
                }
            }
            return Some(Ok(Nest {
                level,
                candidates: run,
            }));
        }
        None
    }
}

/// Where a level's candidate triangles come from.
#[derive(Clone, Copy)]
enum Candidates<'s> {
    /// Every hittable triangle (the root).
    All,
    /// The run of the parent cell.
    Run(&'s [u32]),
}

/// Fills one level into its cells and its share of the references.
struct Filler<'t, 'a, P: Listing + ?Sized> {
    triangles: &'t P,
    /// The level's cells.
    cells: &'a mut [Cell],
    /// The references from the level's first on.
    refs: &'a mut [u32],
    /// The index in the grid's reference slice of `refs[0]`.
    base: usize,
    /// Room for one level's listings, `(cell, triangle)` in listing order.
    pairs: &'a mut [u32],
}

impl<P: Listing + ?Sized> Filler<'_, '_, P> {
    fn candidate(&self, from: Candidates, k: usize) -> Option<u32> {
        match from {
            // A triangle that cannot be hit has no shape, and is listed nowhere.
            Candidates::All => u32::try_from(k).ok(),
            Candidates::Run(run) => run.get(k).copied(),
        }
    }

    fn candidate_count(&self, from: Candidates) -> usize {
        match from {
            Candidates::All => self.triangles.count(),
            Candidates::Run(run) => run.len(),
        }
    }

    /// Lists the `n` candidates of `level` once into the pair scratch, `(cell within the level,
    /// triangle)` in the order the two-sweep fill visits them; the pairs' length, or `None` when
    /// they do not fit.
    fn list_once(&mut self, level: &GridLevel, from: Candidates, n: usize) -> Option<usize> {
        let known = matches!(from, Candidates::Run(_));
        let mut len = 0usize;
        let mut fits = true;
        for k in 0..n {
            let Some(t) = self.candidate(from, k) else {
                continue;
            };
            let pairs = &mut *self.pairs;
            for_each_cell(level, self.triangles, t, known, |i| {
                match pairs.get_mut(len..len + 2) {
                    Some(pair) if fits => {
                        pair[0] = local_index(level, i) as u32;
                        pair[1] = t;
                        len += 2;
                    }
                    _ => fits = false,
                }
            });
            if !fits {
                return None;
            }
        }
        Some(len)
    }

    /// Fills `level` (its cells are all of `self.cells`) from `from`, each listing cell's run
    /// after a word of reaches when `words`; the references written. The reaches are recorded
    /// afterwards ([`super::reach::mark`]).
    fn fill_level(
        &mut self,
        level: &GridLevel,
        from: Candidates,
        words: bool,
    ) -> Result<usize, GridError> {
        self.cells.fill(Cell::default());
        let known = matches!(from, Candidates::Run(_));
        let n = self.candidate_count(from);
        if let Some(len) = self.list_once(level, from, n) {
            let pairs = &self.pairs[..len];
            return write_pairs(self.cells, self.refs, self.base, pairs, words);
        }
        // Count.
        for k in 0..n {
            let Some(t) = self.candidate(from, k) else {
                continue;
            };
            let cells = &mut *self.cells;
            for_each_cell(level, self.triangles, t, known, |i| {
                if let Some(c) = cells.get_mut(local_index(level, i)) {
                    c.count += 1;
                }
            });
        }
        let next = place_runs(self.cells, self.refs, self.base, words)?;
        // Write the references, in triangle order.
        let base = self.base;
        for k in 0..n {
            let Some(t) = self.candidate(from, k) else {
                continue;
            };
            let (cells, refs) = (&mut *self.cells, &mut *self.refs);
            for_each_cell(level, self.triangles, t, known, |i| {
                append(cells.get_mut(local_index(level, i)), refs, base, t);
            });
        }
        Ok(next)
    }
}

/// Counts, places and writes a level's runs from its listing `pairs` (`(cell, triangle)` in
/// listing order) into its `cells` (zeroed) and its share `refs` of the references, which start
/// at index `base` of the grid's; the references written.
fn write_pairs(
    cells: &mut [Cell],
    refs: &mut [u32],
    base: usize,
    pairs: &[u32],
    words: bool,
) -> Result<usize, GridError> {
    for pair in pairs.chunks_exact(2) {
        if let Some(c) = cells.get_mut(pair[0] as usize) {
            c.count += 1;
        }
    }
    let next = place_runs(cells, refs, base, words)?;
    for pair in pairs.chunks_exact(2) {
        append(cells.get_mut(pair[0] as usize), refs, base, pair[1]);
    }
    Ok(next)
}

/// Writes triangle `t` after the references the run of `cell` holds so far (its count), in
/// `refs`, which start at index `base` of the grid's references.
#[inline]
fn append(cell: Option<&mut Cell>, refs: &mut [u32], base: usize, t: u32) {
    if let Some(c) = cell {
        let at = (c.first as usize + c.count as usize).wrapping_sub(base);
        if let Some(slot) = refs.get_mut(at) {
            *slot = t;
        }
        c.count += 1;
    }
}

/// Places the runs of `cells`, whose counts are set, one after another in `refs` (which starts
/// at index `base` of the grid's references), each after a zeroed word of reaches when `words`,
/// and sets the counts back to 0 for the writing; the references the runs take.
fn place_runs(
    cells: &mut [Cell],
    refs: &mut [u32],
    base: usize,
    words: bool,
) -> Result<usize, GridError> {
    let mut next = 0usize;
    for c in cells.iter_mut() {
        if words && c.count != 0 {
            if let Some(word) = refs.get_mut(next) {
                *word = 0;
            }
            next += 1;
        }
        c.first = u32::try_from(base + next).map_err(|_| GridError::TooLarge)?;
        next += c.count as usize;
        c.count = 0;
    }
    if next > refs.len() || base + next > u32::MAX as usize {
        return Err(GridError::StorageTooSmall);
    }
    Ok(next)
}

/// Calls `f` with every cell of `level` that lists triangle `t` ([`GridLevel::for_each_listed`]);
/// a triangle that cannot be hit is listed nowhere. `listed`: a coarser level listed it
/// ([`Listing::listed_shape`]).
#[inline]
fn for_each_cell<P: Listing + ?Sized>(
    level: &GridLevel,
    triangles: &P,
    t: u32,
    listed: bool,
    f: impl FnMut([u32; 3]),
) {
    let shape = if listed {
        triangles.listed_shape(t)
    } else {
        triangles.shape(t)
    };
    if let Some((b, shape)) = shape {
        level.for_each_listed(
            &b,
            P::CONNECTED,
            |cells| triangles.cell_test(&shape, cells),
            f,
        );
    }
}

/// [`for_each_cell`] of the root for triangle `t`, from where [`GridPlan::place_root`] placed
/// it (`placed`): without a cell test, unless it could not be placed.
#[inline]
fn for_each_placed<P: Listing + ?Sized>(
    root: &GridLevel,
    triangles: &P,
    t: u32,
    placed: u32,
    f: impl FnMut([u32; 3]),
) {
    match triangles.listed_bounds(t) {
        Some(b) if placed & PLACED != 0 => root.for_each_placed(&b, placed & !PLACED, f),
        _ => for_each_cell(root, triangles, t, false, f),
    }
}

fn local_index(level: &GridLevel, i: [u32; 3]) -> usize {
    i[0] as usize + level.res[0] as usize * (i[1] as usize + level.res[1] as usize * i[2] as usize)
}

fn cell_coords(level: &GridLevel, c: usize) -> [u32; 3] {
    let rx = level.res[0] as usize;
    let ry = level.res[1] as usize;
    [
        (c % rx) as u32,
        ((c / rx) % ry) as u32,
        (c / (rx * ry)) as u32,
    ]
}

/// Plans, counts and fills in one call for callers that already hold storage of the right size;
/// returns the grid over it.
pub fn build_into<'a, P: Listing + ?Sized>(
    plan: &GridPlan,
    triangles: &P,
    levels: &'a mut [GridLevel],
    cells: &'a mut [Cell],
    refs: &'a mut [u32],
) -> Result<Grid<'a>, GridError> {
    let sizes = plan.fill(triangles, levels, cells, refs)?;
    Ok(Grid::new(
        &levels[..sizes.levels],
        &cells[..sizes.cells],
        &refs[..sizes.refs],
    ))
}

/// Caller-owned storage for one grid: the counting pass's scratch and the three slices the grid
/// lives in. [`GridStorage::build`] plans, counts and fills in one call; storage shorter than the
/// counting pass asks for is refused ([`GridError::StorageTooSmall`]), never overrun. Callers that
/// size their storage from the count instead use [`GridPlan`] step by step, as this does.
///
/// A grid over a cube, in fixed arrays, without an allocator:
/// ```
/// use fuji_kernel::prelude::*;
///
/// let tris = fuji_kernel::shapes::cube();
/// let (mut scratch, mut levels) = ([0u32; 4096], [GridLevel::EMPTY; 16]);
/// let (mut cells, mut refs) = ([Cell::default(); 4096], [0u32; 8192]);
/// let storage = GridStorage {
///     scratch: &mut scratch,
///     levels: &mut levels,
///     cells: &mut cells,
///     refs: &mut refs,
/// };
/// let grid = storage.build(&tris[..], &GridParams::DEFAULT)?;
/// let ray = Ray::new(Vec3::new(0.1, 0.2, 5.0), Vec3::NEG_Z);
/// let hit = grid.closest_hit(&tris, &ray);
/// assert_eq!(hit, fuji_kernel::brute::closest_hit(&tris, &ray));
/// assert!(hit.is_some());
/// # Ok::<(), GridError>(())
/// ```
#[derive(Debug)]
pub struct GridStorage<'a> {
    /// The counting pass's scratch ([`GridPlan::count_scratch_len`] values at least).
    pub scratch: &'a mut [u32],
    /// The levels.
    pub levels: &'a mut [GridLevel],
    /// The cells of all levels.
    pub cells: &'a mut [Cell],
    /// The triangle references of all leaf cells.
    pub refs: &'a mut [u32],
}

impl<'a> GridStorage<'a> {
    /// The grid over `triangles` (static or moving) with `params`, in this storage.
    pub fn build<P: Listing + ?Sized>(
        self,
        triangles: &P,
        params: &GridParams,
    ) -> Result<Grid<'a>, GridError> {
        let plan = GridPlan::new(triangles, params)?;
        let scratch = self
            .scratch
            .get_mut(..plan.count_scratch_len(triangles))
            .ok_or(GridError::StorageTooSmall)?;
        let sizes = plan.count(triangles, scratch)?;
        let too_small = GridError::StorageTooSmall;
        let (levels, cells, refs) = (
            self.levels.get_mut(..sizes.levels).ok_or(too_small)?,
            self.cells.get_mut(..sizes.cells).ok_or(too_small)?,
            self.refs.get_mut(..sizes.refs).ok_or(too_small)?,
        );
        // The root's runs are in the counting scratch still.
        let root = plan.fill_root_counted(levels, cells, refs, self.scratch)?;
        let filled = plan.fill_after_root(triangles, levels, cells, refs, root, self.scratch)?;
        Ok(Grid::new(
            &levels[..filled.levels],
            &cells[..filled.cells],
            &refs[..filled.refs],
        ))
    }
}
