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

    /// The length of the scratch slice [`GridPlan::count`] needs: the root's counters and room
    /// for the root's references, bounded by the cells each triangle's padded box reaches (the
    /// overlap test only removes cells from those). One sweep over the triangles, no storage.
    pub fn count_scratch_len<P: Listing + ?Sized>(&self, triangles: &P) -> usize {
        let mut root_refs = 0usize;
        for b in (0..self.triangles).filter_map(|i| triangles.bounds(i)) {
            let (lo, hi) = self.root.box_range(&b);
            let span = |a: usize| (hi[a] - lo[a] + 1) as usize;
            root_refs = root_refs.saturating_add(span(0) * span(1) * span(2));
        }
        (self.root.cell_count() as usize).saturating_add(root_refs)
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
    /// slice, so a nested level finds its candidates in its root cell's run.
    pub fn count<P: Listing + ?Sized>(
        &self,
        triangles: &P,
        scratch: &mut [u32],
    ) -> Result<GridSizes, GridError> {
        if triangles.count() != self.triangles as usize {
            return Err(GridError::StorageTooSmall);
        }
        let root = &self.root;
        let n_cells = root.cell_count() as usize;
        let (ends, rest) = scratch
            .split_at_mut_checked(n_cells)
            .ok_or(GridError::StorageTooSmall)?;
        // Counts, then exclusive prefix sums, then the scatter turns each entry into its run's end.
        ends.fill(0);
        for t in 0..self.triangles {
            for_each_cell(root, triangles, t, |i| {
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
        for t in 0..self.triangles {
            for_each_cell(root, triangles, t, |i| {
                if let Some(e) = ends.get_mut(local_index(root, i)) {
                    if let Some(slot) = runs.get_mut(*e as usize) {
                        *slot = t;
                    }
                    *e += 1;
                }
            });
        }
        let mut sizes = GridSizes {
            levels: 1,
            cells: n_cells,
            refs: root_refs
                .checked_add(words)
                .filter(|&r| r <= u32::MAX as usize)
                .ok_or(GridError::TooLarge)?,
        };
        if self.params.max_depth == 0 {
            return Ok(sizes);
        }
        for c in 0..n_cells {
            let start = if c == 0 { 0 } else { ends[c - 1] as usize };
            let run = runs.get(start..ends[c] as usize).unwrap_or(&[]);
            if run.len() <= self.params.max_leaf as usize {
                continue;
            }
            let mut bounds = Aabb::EMPTY;
            for b in run.iter().filter_map(|&t| triangles.bounds(t)) {
                bounds = bounds.union(b);
            }
            let first = u32::try_from(sizes.cells).map_err(|_| GridError::TooLarge)?;
            let child =
                self.nested_level(root, cell_coords(root, c), bounds, run.len() as u32, first);
            sizes.levels += 1;
            sizes.cells = sizes
                .cells
                .checked_add(child.cell_count() as usize)
                .filter(|&c| c <= u32::MAX as usize)
                .ok_or(GridError::TooLarge)?;
            let mut refs = 0usize;
            for &t in run {
                for_each_cell(&child, triangles, t, |_| refs += 1);
            }
            sizes.refs = sizes
                .refs
                .checked_add(refs)
                .filter(|&r| r <= u32::MAX as usize)
                .ok_or(GridError::TooLarge)?;
        }
        Ok(sizes)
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
    pub fn fill_with<'a, P: Listing + ?Sized>(
        &self,
        triangles: &P,
        levels: &'a mut [GridLevel],
        cells: &'a mut [Cell],
        refs: &'a mut [u32],
        scratch: &mut [u32],
    ) -> Result<GridSizes, GridError> {
        if triangles.count() != self.triangles as usize || levels.is_empty() {
            return Err(GridError::StorageTooSmall);
        }
        let mut f = Filler {
            plan: self,
            triangles,
            levels,
            cells,
            refs,
            pairs: scratch,
            sizes: GridSizes {
                levels: 1,
                cells: self.root.cell_count() as usize,
                refs: 0,
            },
        };
        if f.cells.len() < f.sizes.cells {
            return Err(GridError::StorageTooSmall);
        }
        f.levels[0] = self.root;
        f.fill_level(0, Candidates::All, 0)?;
        Ok(f.sizes)
    }
}

/// Where a level's candidate triangles come from.
#[derive(Clone, Copy)]
enum Candidates {
    /// Every hittable triangle (the root).
    All,
    /// The run `refs[first .. first + count]` of the parent cell.
    Run { first: usize, count: usize },
}

struct Filler<'p, 't, 'a, P: Listing + ?Sized> {
    plan: &'p GridPlan,
    triangles: &'t P,
    levels: &'a mut [GridLevel],
    cells: &'a mut [Cell],
    refs: &'a mut [u32],
    /// Room for one level's listings, `(cell, triangle)` in listing order.
    pairs: &'a mut [u32],
    sizes: GridSizes,
}

impl<P: Listing + ?Sized> Filler<'_, '_, '_, P> {
    fn candidate(&self, from: Candidates, k: usize) -> Option<u32> {
        match from {
            // A triangle that cannot be hit has no shape, and is listed nowhere.
            Candidates::All => u32::try_from(k).ok(),
            Candidates::Run { first, .. } => self.refs.get(first + k).copied(),
        }
    }

    fn candidate_count(&self, from: Candidates) -> usize {
        match from {
            Candidates::All => self.triangles.count(),
            Candidates::Run { count, .. } => count,
        }
    }

    /// Lists the `n` candidates of `level` once into the pair scratch, `(cell within the level,
    /// triangle)` in the order the two-sweep fill visits them; the pairs' length, or `None` when
    /// they do not fit.
    fn list_once(&mut self, level: &GridLevel, from: Candidates, n: usize) -> Option<usize> {
        let mut len = 0usize;
        let mut fits = true;
        for k in 0..n {
            let Some(t) = self.candidate(from, k) else {
                continue;
            };
            let pairs = &mut *self.pairs;
            for_each_cell(level, self.triangles, t, |i| {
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

    fn fill_level(&mut self, index: usize, from: Candidates, depth: u32) -> Result<(), GridError> {
        let level = *self.levels.get(index).ok_or(GridError::StorageTooSmall)?;
        let first = level.first_cell as usize;
        let n_cells = level.cell_count() as usize;
        let region = first..first + n_cells;
        self.cells
            .get_mut(region.clone())
            .ok_or(GridError::StorageTooSmall)?
            .fill(Cell::default());
        let n = self.candidate_count(from);
        let listed = self.list_once(&level, from, n);
        // Count.
        if let Some(len) = listed {
            for pair in self.pairs[..len].chunks_exact(2) {
                if let Some(c) = self.cells.get_mut(first + pair[0] as usize) {
                    c.count += 1;
                }
            }
        } else {
            for k in 0..n {
                let Some(t) = self.candidate(from, k) else {
                    continue;
                };
                let cells = &mut *self.cells;
                for_each_cell(&level, self.triangles, t, |i| {
                    if let Some(c) = cells.get_mut(level.cell_index(i)) {
                        c.count += 1;
                    }
                });
            }
        }
        // Place the runs, each after its word of reaches in a level that keeps them.
        let words = super::reach::has_words(index, &level);
        let mut next = self.sizes.refs;
        for c in &mut self.cells[region.clone()] {
            if words && c.count != 0 {
                next += 1;
            }
            c.first = u32::try_from(next).map_err(|_| GridError::TooLarge)?;
            next += c.count as usize;
            c.count = 0;
        }
        if next > self.refs.len() || next > u32::MAX as usize {
            return Err(GridError::StorageTooSmall);
        }
        self.sizes.refs = next;
        // Write the references, in triangle order.
        if let Some(len) = listed {
            for pair in self.pairs[..len].chunks_exact(2) {
                if let Some(c) = self.cells.get_mut(first + pair[0] as usize) {
                    if let Some(slot) = self.refs.get_mut(c.first as usize + c.count as usize) {
                        *slot = pair[1];
                    }
                    c.count += 1;
                }
            }
        } else {
            for k in 0..n {
                let Some(t) = self.candidate(from, k) else {
                    continue;
                };
                let (cells, refs) = (&mut *self.cells, &mut *self.refs);
                for_each_cell(&level, self.triangles, t, |i| {
                    if let Some(c) = cells.get_mut(level.cell_index(i)) {
                        if let Some(slot) = refs.get_mut(c.first as usize + c.count as usize) {
                            *slot = t;
                        }
                        c.count += 1;
                    }
                });
            }
        }
        if depth < self.plan.params.max_depth {
            self.nest(&level, depth)?;
        }
        // After the nesting, so that a nested cell is known as one.
        let words = words.then_some(&mut *self.refs);
        super::reach::mark(&mut self.cells[region], level.res, words);
        Ok(())
    }

    /// Nests the crowded cells of `level` (at `depth`), depth first.
    fn nest(&mut self, level: &GridLevel, depth: u32) -> Result<(), GridError> {
        let first = level.first_cell as usize;
        let n_cells = level.cell_count() as usize;
        for c in 0..n_cells {
            let cell = self.cells[first + c];
            if cell.count <= self.plan.params.max_leaf {
                continue;
            }
            let i = cell_coords(level, c);
            let run = Candidates::Run {
                first: cell.first as usize,
                count: cell.count as usize,
            };
            let mut bounds = Aabb::EMPTY;
            for k in 0..cell.count as usize {
                if let Some(b) = self
                    .candidate(run, k)
                    .and_then(|t| self.triangles.bounds(t))
                {
                    bounds = bounds.union(b);
                }
            }
            let child_first = u32::try_from(self.sizes.cells).map_err(|_| GridError::TooLarge)?;
            let child = self
                .plan
                .nested_level(level, i, bounds, cell.count, child_first);
            let child_index = self.sizes.levels;
            let slot = self
                .levels
                .get_mut(child_index)
                .ok_or(GridError::StorageTooSmall)?;
            *slot = child;
            self.sizes.levels += 1;
            self.sizes.cells += child.cell_count() as usize;
            if self.sizes.cells > self.cells.len() {
                return Err(GridError::StorageTooSmall);
            }
            self.fill_level(child_index, run, depth + 1)?;
            self.cells[first + c] = Cell {
                first: u32::try_from(child_index).map_err(|_| GridError::TooLarge)?,
                count: Cell::NESTED,
            };
        }
        Ok(())
    }
}

/// Calls `f` with every cell of `level` that lists triangle `t` ([`GridLevel::for_each_listed`]);
/// a triangle that cannot be hit is listed nowhere.
#[inline]
fn for_each_cell<P: Listing + ?Sized>(
    level: &GridLevel,
    triangles: &P,
    t: u32,
    f: impl FnMut([u32; 3]),
) {
    if let Some((b, shape)) = triangles.shape(t) {
        level.for_each_listed(
            &b,
            |centre, half| triangles.overlaps(&shape, centre, half),
            f,
        );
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
        let filled = plan.fill_with(triangles, levels, cells, refs, self.scratch)?;
        Ok(Grid::new(
            &levels[..filled.levels],
            &cells[..filled.cells],
            &refs[..filled.refs],
        ))
    }
}
