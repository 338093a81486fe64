//! Building the Fuji grid in harness-owned storage: the kernel's counting pass sizes three
//! vectors, its fill pass writes them.

use crate::build::Built;
use crate::busy;
use crate::error::{Error, Result};
use crate::memory::{self, Budget};
use crate::photons::BuiltPhotons;
use fuji_kernel::accel::Accel;
use fuji_kernel::grid::{Cell, Grid, GridLevel, GridParams, GridPlan};
use fuji_kernel::primitives::Listing;
use fuji_kernel::scene::Scene;
use fuji_kernel::triangle::Triangle;
use serde::Serialize;
use std::time::Instant;

/// A grid and the storage it lives in.
#[derive(Clone, Debug)]
pub struct BuiltGrid {
    levels: Vec<GridLevel>,
    cells: Vec<Cell>,
    refs: Vec<u32>,
    /// Milliseconds spent in the counting pass.
    pub count_ms: f64,
    /// Milliseconds spent in the fill pass.
    pub fill_ms: f64,
}

/// What `--stats` reports about a grid.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GridStats {
    /// Grid levels (the root and every nested grid).
    pub levels: usize,
    /// Cells at each depth, the root's first.
    pub cells_per_depth: Vec<u64>,
    /// Nested grids at each depth, the root's first.
    pub grids_per_depth: Vec<u64>,
    /// Root resolution per axis.
    pub root_resolution: [u32; 3],
    /// Triangle references in leaf cells.
    pub refs: usize,
    /// References per triangle.
    pub refs_per_triangle: f64,
    /// Bytes of storage.
    pub bytes: usize,
    /// Build time, milliseconds (counting and fill passes).
    pub build_ms: f64,
    /// Of which the counting pass.
    pub count_ms: f64,
}

impl BuiltGrid {
    /// Counts, allocates and fills a grid over `triangles`, within the build's limit in force.
    pub fn build(triangles: &[Triangle], params: &GridParams) -> Result<Self> {
        Self::build_within(triangles, params, "the grid", Budget::from_env())
    }

    /// Counts, allocates and fills a grid over any primitives (static or moving triangles), within
    /// the build's limit in force.
    pub fn build_over<P: Listing + ?Sized>(triangles: &P, params: &GridParams) -> Result<Self> {
        Self::build_within(triangles, params, "the grid", Budget::from_env())
    }

    /// Counts, allocates and fills the grid `name` over any primitives, refusing before it
    /// allocates a counting scratch or a storage that does not fit `budget`.
    pub fn build_within<P: Listing + ?Sized>(
        triangles: &P,
        params: &GridParams,
        name: &str,
        budget: Budget,
    ) -> Result<Self> {
        let fail = |e| Error::Render(format!("grid build: {e}"));
        let start = Instant::now();
        let plan = GridPlan::new(triangles, params).map_err(fail)?;
        let scratch_len = plan.count_scratch_len(triangles);
        let counting = format!("{name}'s counting pass");
        budget
            .check(&counting, memory::bytes_of::<u32>(scratch_len))
            .map_err(Error::Render)?;
        let mut scratch = memory::zeroed::<u32>(scratch_len, &counting)?;
        let sizes = plan.count(triangles, &mut scratch).map_err(fail)?;
        let storage = storage_bytes(sizes.levels, sizes.cells, sizes.refs);
        budget.check(name, storage).map_err(Error::Render)?;
        drop(scratch);
        let count_ms = start.elapsed().as_secs_f64() * 1e3;
        let start = Instant::now();
        let mut levels = memory::filled(sizes.levels, GridLevel::EMPTY, "the grid's levels")?;
        let mut cells = memory::zeroed::<Cell>(sizes.cells, "the grid's cells")?;
        let mut refs = memory::zeroed::<u32>(sizes.refs, "the grid's references")?;
        let filled = plan
            .fill(triangles, &mut levels, &mut cells, &mut refs)
            .map_err(fail)?;
        if filled != sizes {
            return Err(Error::Render(format!(
                "grid build: the fill pass wrote {filled:?}, the counting pass said {sizes:?}"
            )));
        }
        Ok(Self {
            levels,
            cells,
            refs,
            count_ms,
            fill_ms: start.elapsed().as_secs_f64() * 1e3,
        })
    }

    /// The bytes its storage holds.
    pub fn bytes_held(&self) -> u64 {
        storage_bytes(
            self.levels.capacity(),
            self.cells.capacity(),
            self.refs.capacity(),
        )
    }

    /// The grid, for traversal.
    pub fn grid(&self) -> Grid<'_> {
        Grid::new(&self.levels, &self.cells, &self.refs)
    }

    /// Statistics for `--stats`.
    pub fn stats(&self, triangles: usize) -> GridStats {
        // Depth of every level: children are listed by their parents' cells.
        let mut depth = vec![0usize; self.levels.len()];
        for (index, level) in self.levels.iter().enumerate() {
            let first = level.first_cell as usize;
            let cells = self
                .cells
                .get(first..first + level.cell_count() as usize)
                .unwrap_or(&[]);
            let below = depth[index] + 1;
            for child in cells.iter().filter_map(Cell::nested) {
                if let Some(d) = depth.get_mut(child as usize) {
                    *d = below;
                }
            }
        }
        let deepest = depth.iter().copied().max().unwrap_or(0);
        let mut cells_per_depth = vec![0u64; deepest + 1];
        let mut grids_per_depth = vec![0u64; deepest + 1];
        for (level, &d) in self.levels.iter().zip(&depth) {
            cells_per_depth[d] += u64::from(level.cell_count());
            grids_per_depth[d] += 1;
        }
        GridStats {
            levels: self.levels.len(),
            cells_per_depth,
            grids_per_depth,
            root_resolution: self.levels.first().map_or([0; 3], |l| l.res),
            refs: self.refs.len(),
            refs_per_triangle: self.refs.len() as f64 / triangles.max(1) as f64,
            bytes: self.grid().bytes(),
            build_ms: self.count_ms + self.fill_ms,
            count_ms: self.count_ms,
        }
    }
}

/// The bytes of a grid's storage of `levels` levels, `cells` cells and `refs` references.
fn storage_bytes(levels: usize, cells: usize, refs: usize) -> u64 {
    memory::bytes_of::<GridLevel>(levels)
        .saturating_add(memory::bytes_of::<Cell>(cells))
        .saturating_add(memory::bytes_of::<u32>(refs))
}

/// The accelerators of a scene: one for its static triangles, one for its moving ones (none
/// when nothing moves); `None` means brute force.
#[derive(Clone, Debug, Default)]
pub struct Accels {
    /// The grid over the static triangles.
    pub static_grid: Option<BuiltGrid>,
    /// The grid over the MB triangles.
    pub motion_grid: Option<BuiltGrid>,
    /// The photon maps (empty when the scene asks for none).
    pub photons: BuiltPhotons,
}

impl Accels {
    /// Grids over the static and the moving triangles of `built` (`grid`), or brute force, and
    /// the photon maps the scene asks for (traced through them).
    pub fn build(built: &Built, grid: bool) -> Result<Self> {
        Self::build_showing(built, grid, false)
    }

    /// [`build`](Self::build), saying on the terminal what runs when a step takes over a second
    /// (`show`).
    pub fn build_showing(built: &Built, grid: bool, show: bool) -> Result<Self> {
        let mut accels = Self::default();
        if grid {
            let motion = built.motion.motion()?;
            let what = format!("building the grid over {} triangles", built.triangles.len());
            let budget = Budget::new(built.max_build_bytes).with(built.bytes_held());
            let static_grid = busy::step(show, &what, || {
                BuiltGrid::build_within(built.triangles.as_slice(), &built.grid, "the grid", budget)
            })?;
            let budget = budget.with(static_grid.bytes_held());
            accels.static_grid = Some(static_grid);
            if !motion.is_empty() {
                let what = format!(
                    "building the grid over {} moving triangles",
                    built.motion.triangles.len()
                );
                accels.motion_grid = Some(busy::step(show, &what, || {
                    BuiltGrid::build_within(&motion, &built.grid, "the moving grid", budget)
                })?);
            }
        }
        if built.photons.count > 0 {
            let what = format!("tracing {} photons", built.photons.count);
            let photons = {
                let scene = accels.traced(built)?;
                busy::step(show, &what, || BuiltPhotons::build(&scene, &built.photons))?
            };
            accels.photons = photons;
        }
        Ok(accels)
    }

    /// Milliseconds spent building the static grid, the moving grid (when there are moving
    /// triangles) and the photon maps (tracing, kd-trees and precomputed irradiance; 0 without
    /// photons).
    pub fn build_ms(&self) -> (f64, Option<f64>, f64) {
        let grid_ms = |g: &BuiltGrid| g.count_ms + g.fill_ms;
        (
            self.static_grid.as_ref().map_or(0.0, grid_ms),
            self.motion_grid.as_ref().map(grid_ms),
            self.photons.trace_ms + self.photons.build_ms + self.photons.irradiance_ms,
        )
    }

    fn traced<'a>(&'a self, built: &'a Built) -> Result<Scene<'a>> {
        let of =
            |g: &'a Option<BuiltGrid>| g.as_ref().map_or(Accel::Brute, |g| Accel::Grid(g.grid()));
        built.scene_with(of(&self.static_grid), of(&self.motion_grid))
    }

    /// The kernel's scene of `built` traced with these accelerators and lit also by the photon
    /// maps.
    pub fn scene<'a>(&'a self, built: &'a Built) -> Result<Scene<'a>> {
        self.traced(built)?
            .with_photons(self.photons.maps())
            .map_err(|e| Error::Render(format!("photon maps: {e}")))
    }
}
