//! The Fuji grid: a hierarchical uniform grid walked with a 3D digital differential analyzer.
//!
//! The uniform grid of Fujimoto, Tanaka and Iwata ("ARTS: Accelerated Ray-Tracing System", IEEE
//! CG&A 1986), made hierarchical: a root cell holding more than [`GridParams::max_leaf`]
//! triangles gets a nested grid of its own, fitted to the triangles it holds and sized by the same
//! density rule, so that a teapot in a stadium gets fine cells where the teapot is. Nesting is one
//! level deep ([`build::MAX_NESTING`]): a two-level grid in the sense of Kalojanov, Billeter and
//! Slusallek ("Two-Level Grids for Ray Tracing on GPUs", Eurographics 2011). The walk and the fill
//! pass handle any depth; the counting pass is what bounds it.
//!
//! - [`level`]: one grid level — bounds, resolution (the cube-root density rule) and cell
//!   geometry shared by the build and the walk.
//! - [`build`]: the counting pass and the fill pass into caller-provided slices.
//! - [`traverse`]: closest-hit and any-hit by Amanatides–Woo stepping.
//! - [`reach`]: how far a walk may jump from an empty cell, per octant of directions.
//! - [`slabs`]: one grid per slab of the frame's time, for moving geometry that travels far.
//! - [`parts`]: several grids laid out one after another in one set of storage.
//! - [`order`]: a copy of the triangles in the order a walk meets them, answering in the
//!   scene's indices.
//!
//! ## Exactness
//! Cells are filled by the exact triangle–box test ([`overlap`](crate::overlap)) against cells
//! *padded* by a margin larger than any rounding of hit points and cell boundaries, so every
//! triangle that a ray can hit inside a cell is listed in it. The walk keeps the best hit under the
//! same total order as brute force and stops only once that hit lies strictly before the current
//! cell's exit: any better hit would lie in a cell already visited, where it was tested. Both
//! queries therefore return exactly what [`brute`](crate::brute) returns, bit for bit.
//!
//! ## Storage
//! Three flat slices the caller owns: the levels, the cells of all levels, and the triangle
//! references of all leaf cells (with, before each run of a large root's listing cells, a word of
//! its [reaches](reach)). [`GridPlan::count`] gives their lengths; [`GridPlan::fill`] writes
//! them; [`Grid::new`] wraps them for traversal. The build is deterministic: triangles are visited
//! in index order, cells in row-major order, nested grids depth first.

pub mod build;
pub mod level;
pub mod order;
pub mod parts;
pub mod reach;
pub mod slabs;
pub mod traverse;

pub use build::{GridError, GridPlan, GridSizes, GridStorage};
pub use level::GridLevel;
pub use order::OrderedGrid;
pub use parts::GridParts;
pub use slabs::{MAX_SLABS, TimeSlabs};

/// How finely to divide space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridParams {
    /// Root cells per triangle (lambda of the cube-root rule).
    pub density: f32,
    /// Cells per triangle of a nested grid.
    pub nested_density: f32,
    /// A cell with more triangles than this gets a nested grid.
    pub max_leaf: u32,
    /// Nesting levels below the root: 0 (a uniform grid) or 1 (two levels); larger values act
    /// as 1.
    pub max_depth: u32,
    /// Largest resolution of the root per axis.
    pub max_root_resolution: u32,
    /// Largest resolution of a nested grid per axis.
    pub max_nested_resolution: u32,
    /// The largest coordinate magnitude of the ray origins the walk must serve: every level's
    /// padding holds the rounding of a ray from that far ([`GridLevel::pad`]). A ray from
    /// further away than its level's padding allows is tested against every cell of the level it
    /// may meet. 0: the levels' own coordinates.
    pub reach: f32,
}

impl GridParams {
    /// The measured defaults (see `docs/performance.md`).
    pub const DEFAULT: Self = Self {
        density: 0.5,
        nested_density: 0.5,
        max_leaf: 4,
        max_depth: 1,
        max_root_resolution: 256,
        max_nested_resolution: 64,
        reach: 0.0,
    };

    /// The defaults with both densities scaled by `factor`.
    pub fn scaled(factor: f32) -> Self {
        Self {
            density: Self::DEFAULT.density * factor,
            nested_density: Self::DEFAULT.nested_density * factor,
            ..Self::DEFAULT
        }
    }
}

impl Default for GridParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A grid cell: a run of triangle references, or a nested grid.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Cell {
    /// First reference of the run, the index of the nested level, or for an empty cell its
    /// reach in each octant of directions ([`reach`]).
    pub first: u32,
    /// Number of references, or [`Cell::NESTED`].
    pub count: u32,
}

impl Cell {
    /// The `count` of a cell that holds a nested grid.
    pub const NESTED: u32 = u32::MAX;

    /// The nested level this cell holds, if any.
    pub fn nested(&self) -> Option<u32> {
        (self.count == Self::NESTED).then_some(self.first)
    }

    /// How many cells beyond this one, along each axis in the directions of `octant`, the box of
    /// empty cells starting here extends ([`mod@reach`]); 0 for a cell that lists triangles.
    pub fn reach(&self, octant: usize) -> u32 {
        reach::reach(self, octant)
    }
}

/// A built grid over caller-owned storage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid<'a> {
    levels: &'a [GridLevel],
    cells: &'a [Cell],
    refs: &'a [u32],
}

impl<'a> Grid<'a> {
    /// Wraps storage written by [`GridPlan::fill`]. Storage from elsewhere cannot make traversal
    /// panic: an index out of range reads as an empty cell.
    pub fn new(levels: &'a [GridLevel], cells: &'a [Cell], refs: &'a [u32]) -> Self {
        Self {
            levels,
            cells,
            refs,
        }
    }

    /// The levels; the root first.
    pub fn levels(&self) -> &'a [GridLevel] {
        self.levels
    }

    /// The cells of all levels.
    pub fn cells(&self) -> &'a [Cell] {
        self.cells
    }

    /// The triangle references of all leaf cells, each run of the root's listing cells after its
    /// word of reaches ([`reach::has_words`]).
    pub fn refs(&self) -> &'a [u32] {
        self.refs
    }

    /// How many of [`Grid::refs`] are words of reaches rather than triangle references.
    pub fn reach_words(&self) -> usize {
        let Some(root) = self.levels.first() else {
            return 0;
        };
        if !reach::has_words(0, root) {
            return 0;
        }
        let first = root.first_cell as usize;
        self.cells
            .get(first..first.saturating_add(root.cell_count() as usize))
            .map_or(0, |cells| cells.iter().filter(|c| c.count != 0).count())
    }

    /// Bytes of storage the grid uses.
    pub fn bytes(&self) -> usize {
        core::mem::size_of_val(self.levels)
            + core::mem::size_of_val(self.cells)
            + core::mem::size_of_val(self.refs)
    }
}
