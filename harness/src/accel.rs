//! Building the Fuji grid in harness-owned storage: the kernel's counting pass sizes three
//! vectors, its fill pass writes them.

use crate::build::Built;
use crate::busy;
use crate::casters::{self, BuiltCasters};
use crate::error::{Error, Result};
use crate::memory::{self, Budget};
use crate::ordered::BuiltOrdered;
use crate::photons::BuiltPhotons;
use fuji_kernel::accel::{Accel, Framed, Rest};
use fuji_kernel::grid::MAX_SLABS;
use fuji_kernel::grid::{
    Cell, Grid, GridLevel, GridParams, GridParts, GridPlan, GridSizes, TimeSlabs,
};
use fuji_kernel::motion::frame::{FrameBoxes, Padded, Unframed, fill_controls};
use fuji_kernel::motion::{AffineKey, Frame, Frames, Motion, Window, slabs_for_where};
use fuji_kernel::primitives::Listing;
use fuji_kernel::scene::Scene;
use fuji_kernel::triangle::Triangle;
use glam::{DMat3, DVec3};
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// A grid and the storage it lives in, or one grid per slab of time laid out one after another.
#[derive(Clone, Debug)]
pub struct BuiltGrid {
    levels: Vec<GridLevel>,
    cells: Vec<Cell>,
    refs: Vec<u32>,
    /// Where each slab's part of the storage ends (one entry for a single grid).
    ends: Vec<GridSizes>,
    /// The frame times the slabs divide.
    shutter: [f32; 2],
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
    /// Root resolution per axis (of the first slab's grid when there are several).
    pub root_resolution: [u32; 3],
    /// Slabs of time with a grid each (1: one grid for all times).
    pub time_slabs: usize,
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
    pub fn build_over<P: Listing + Sync + ?Sized>(
        triangles: &P,
        params: &GridParams,
    ) -> Result<Self> {
        Self::build_within(triangles, params, "the grid", Budget::from_env())
    }

    /// Counts, allocates and fills the grid `name` over any primitives, refusing before it
    /// allocates a counting scratch or a storage that does not fit `budget`.
    pub fn build_within<P: Listing + Sync + ?Sized>(
        triangles: &P,
        params: &GridParams,
        name: &str,
        budget: Budget,
    ) -> Result<Self> {
        Self::build_parts(
            &[triangles],
            [0.0, 1.0],
            params,
            name,
            budget,
            Keep::IfTheyFit,
        )
    }

    /// One grid per slab of `slabs` over the MB triangles `unframed` lists (those outside the
    /// frames, which have grids of their own), each seen through the slab's window, counted and
    /// filled on all threads (each slab's bytes depend on nothing else), within `budget`. One
    /// slab of a shutter that covers the whole frame is the grid over the whole frame.
    pub fn build_unframed(
        unframed: &Unframed<Motion>,
        shutter: [f32; 2],
        slabs: u32,
        params: &GridParams,
        name: &str,
        budget: Budget,
    ) -> Result<Self> {
        let Unframed {
            inner: motion,
            hidden,
            listed,
        } = *unframed;
        // One slab of the whole frame is the grid of the whole frame; a shorter shutter (an
        // instant, say) gets its one slab.
        if slabs <= 1 && shutter[0] <= 0.0 && shutter[1] >= 1.0 {
            return Self::build_within(unframed, params, name, budget);
        }
        let slabs = slabs.max(1);
        let windows: Vec<Window> = (0..slabs)
            .map(|j| {
                let (from, to) = TimeSlabs::window(shutter, j, slabs);
                Window::new(motion, from, to)
            })
            .collect();
        let unframed: Vec<Unframed<Window>> = windows
            .iter()
            .map(|inner| Unframed {
                inner,
                hidden,
                listed,
            })
            .collect();
        let parts: Vec<&Unframed<Window>> = unframed.iter().collect();
        Self::build_parts(&parts, shutter, params, name, budget, Keep::IfTheyFit)
    }

    /// One grid per frame over its rest triangles, each listed within the frame's pad, laid out
    /// one after another: counted and filled on all threads, within `budget`.
    pub fn build_rest_poses(
        frames: &[(Frame, &[Triangle])],
        params: &GridParams,
        budget: Budget,
    ) -> Result<Self> {
        let padded: Vec<Padded> = frames
            .iter()
            .map(|(f, rest)| Padded {
                triangles: rest,
                pad: f.pad,
            })
            .collect();
        let parts: Vec<&Padded> = padded.iter().collect();
        Self::build_parts(
            &parts,
            [0.0, 1.0],
            params,
            "the rest poses' grids",
            budget,
            Keep::IfTheyFit,
        )
    }

    /// The grids of the rest poses, for traversal.
    pub fn parts(&self) -> GridParts<'_> {
        GridParts::new(&self.levels, &self.cells, &self.refs, &self.ends)
    }

    /// A grid over each of `parts`, laid out one after another: counted on all threads (each
    /// part refused before it allocates a counting scratch that does not fit `budget`), then,
    /// once the storage and the fill pass's scratches are known to fit, filled on all threads.
    /// Within a part, the root is counted and filled on one thread and its nested levels on all
    /// of them, each into the storage the counting pass set aside for it: the same bytes as the
    /// kernel's sequential fill, whatever the thread count.
    fn build_parts<P: Listing + Sync + ?Sized>(
        parts: &[&P],
        shutter: [f32; 2],
        params: &GridParams,
        name: &str,
        budget: Budget,
        keep: Keep,
    ) -> Result<Self> {
        let fail = |e| Error::Render(format!("grid build: {e}"));
        let start = Instant::now();
        let counting = format!("{name}'s counting pass");
        let plans = parts
            .par_iter()
            .map(|p| {
                let plan = GridPlan::new(*p, params).map_err(fail)?;
                Ok((plan, plan.count_scratch_len(*p)))
            })
            .collect::<Result<Vec<_>>>()?;
        // Each part's counting scratch is kept for its fill, which copies the root's runs from it.
        let kept = plans.iter().fold(0u64, |sum, (_, len)| {
            sum.saturating_add(memory::bytes_of::<u32>(*len))
        });
        budget.check(&counting, kept).map_err(Error::Render)?;
        let planned = parts
            .par_iter()
            .zip(plans)
            .map(|(p, (plan, scratch_len))| {
                let mut scratch = memory::zeroed::<u32>(scratch_len, &counting)?;
                // The root's cell tests on all threads, each on its share of the triangles; the
                // count and the scatter that read them take the same order on any number.
                let places = plan.root_places(&mut scratch).map_err(fail)?;
                places
                    .par_chunks_mut(PLACED_AT_ONCE)
                    .enumerate()
                    .for_each(|(k, share)| {
                        let first = u32::try_from(k * PLACED_AT_ONCE).unwrap_or(u32::MAX);
                        plan.place_root(*p, first, share);
                    });
                let root = plan.count_root_placed(*p, &mut scratch).map_err(fail)?;
                // Each nest's bound on its listing is taken while the triangles its level was
                // fitted to are still in the cache.
                let (nests, bounds): (Vec<_>, Vec<usize>) = plan
                    .counted_nests(*p, &scratch)
                    .map(|n| n.map(|n| (n, plan.nest_listing_len(*p, &n))))
                    .collect::<Result<Vec<_>, _>>()
                    .map_err(fail)?
                    .into_iter()
                    .unzip();
                // The nested levels' listings are kept for the fill, which then tests no cell
                // again, when they fit in the budget as if every part's were as long as this
                // one's; otherwise the fill lists them again.
                let listing = bounds.iter().fold(0u64, |sum, &b| {
                    sum.saturating_add(memory::bytes_of::<u32>(b))
                });
                let keep = keep == Keep::IfTheyFit
                    && budget
                        .check(
                            &counting,
                            kept.saturating_add(listing.saturating_mul(parts.len() as u64)),
                        )
                        .is_ok();
                let (nest_refs, listings): (Vec<usize>, Vec<Vec<u32>>) = nests
                    .par_iter()
                    .zip(&bounds)
                    .map(|(n, &bound)| {
                        if !keep {
                            return Ok((plan.count_nest(*p, n), Vec::new()));
                        }
                        // Room for the longest listing the level can have: the listing never
                        // grows its vector past what the budget was checked for.
                        let mut pairs = Vec::new();
                        pairs.try_reserve_exact(bound).map_err(|_| {
                            Error::Render(format!("{counting}: no memory to list a nested level"))
                        })?;
                        plan.list_nest(*p, n, |cell, t| pairs.extend_from_slice(&[cell, t]));
                        let len = pairs.len();
                        Ok((len / 2, pairs))
                    })
                    .collect::<Result<Vec<_>>>()?
                    .into_iter()
                    .unzip();
                let mut sizes = root;
                for (nest, &refs) in nests.iter().zip(&nest_refs) {
                    sizes = sizes.with_nest(&nest.level, refs).map_err(fail)?;
                }
                Ok(Planned {
                    plan,
                    root,
                    sizes,
                    nest_refs,
                    listings: keep.then_some(listings),
                    scratch,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let mut total = GridSizes::default();
        let mut ends = Vec::with_capacity(planned.len());
        for p in &planned {
            total.levels = total.levels.saturating_add(p.sizes.levels);
            total.cells = total.cells.saturating_add(p.sizes.cells);
            total.refs = total.refs.saturating_add(p.sizes.refs);
            ends.push(total);
        }
        // Beside the counting scratches and the listings kept, each thread lists a nested level
        // whose listing was not kept in one sweep in a scratch of twice its references.
        let widest = planned
            .iter()
            .filter(|p| p.listings.is_none())
            .filter_map(|p| p.nest_refs.iter().max())
            .max()
            .map_or(0, |&r| r.saturating_mul(2));
        let listed = planned
            .iter()
            .flat_map(|p| p.listings.iter().flatten())
            .fold(0u64, |sum, l| {
                sum.saturating_add(memory::bytes_of::<u32>(l.capacity()))
            });
        let threads = rayon::current_num_threads().max(1);
        let listing = memory::bytes_of::<u32>(widest)
            .saturating_mul(threads as u64)
            .saturating_add(kept)
            .saturating_add(listed);
        budget
            .check(
                name,
                storage_bytes(total.levels, total.cells, total.refs).saturating_add(listing),
            )
            .map_err(Error::Render)?;
        let count_ms = start.elapsed().as_secs_f64() * 1e3;
        let start = Instant::now();
        let mut levels = memory::filled(total.levels, GridLevel::EMPTY, "the grid's levels")?;
        let mut cells = memory::zeroed::<Cell>(total.cells, "the grid's cells")?;
        let mut refs = memory::zeroed::<u32>(total.refs, "the grid's references")?;
        // Each part's share of the three slices, split off in order.
        let mut shares = Vec::with_capacity(planned.len());
        let (mut l, mut c, mut r) = (&mut levels[..], &mut cells[..], &mut refs[..]);
        for p in &planned {
            let (lp, lr) = std::mem::take(&mut l).split_at_mut(p.sizes.levels);
            let (cp, cr) = std::mem::take(&mut c).split_at_mut(p.sizes.cells);
            let (rp, rr) = std::mem::take(&mut r).split_at_mut(p.sizes.refs);
            shares.push((lp, cp, rp));
            (l, c, r) = (lr, cr, rr);
        }
        shares
            .into_par_iter()
            .zip(planned.par_iter())
            .zip(parts.par_iter())
            .map(|(((lp, cp, rp), planned), p)| planned.fill(*p, lp, cp, rp, &counting))
            .collect::<Result<()>>()?;
        Ok(Self {
            levels,
            cells,
            refs,
            ends,
            shutter,
            count_ms,
            fill_ms: start.elapsed().as_secs_f64() * 1e3,
        })
    }

    /// The storage: levels, cells, references, and where each slab's part of them ends.
    pub fn storage(&self) -> (&[GridLevel], &[Cell], &[u32], &[GridSizes]) {
        (&self.levels, &self.cells, &self.refs, &self.ends)
    }

    /// The number of slabs of time (1 for a single grid).
    pub fn slabs(&self) -> usize {
        self.ends.len()
    }

    /// The accelerator over this storage: the grid, or the slabs' grids.
    pub fn accel(&self) -> Accel<'_> {
        if self.ends.len() > 1 || self.shutter != [0.0, 1.0] {
            Accel::Slabs(TimeSlabs::new(
                self.shutter,
                &self.levels,
                &self.cells,
                &self.refs,
                &self.ends,
            ))
        } else {
            Accel::Grid(self.grid())
        }
    }

    /// The bytes its storage holds.
    pub fn bytes_held(&self) -> u64 {
        storage_bytes(
            self.levels.capacity(),
            self.cells.capacity(),
            self.refs.capacity(),
        )
    }

    /// The grid, for traversal (of one grid; slabs are traversed through [`BuiltGrid::accel`]).
    pub fn grid(&self) -> Grid<'_> {
        Grid::new(&self.levels, &self.cells, &self.refs)
    }

    /// Statistics for `--stats`.
    pub fn stats(&self, triangles: usize) -> GridStats {
        // Depth of every level, slab by slab: children are listed by their parents' cells.
        let mut depth = vec![0usize; self.levels.len()];
        let mut first_level = 0;
        let mut words = 0usize;
        for end in &self.ends {
            let grid = self.slab(first_level);
            words += grid.reach_words();
            for (index, level) in grid.levels().iter().enumerate() {
                let first = level.first_cell as usize;
                let cells = grid
                    .cells()
                    .get(first..first + level.cell_count() as usize)
                    .unwrap_or(&[]);
                let below = depth[first_level + index] + 1;
                for child in cells.iter().filter_map(Cell::nested) {
                    if let Some(d) = depth.get_mut(first_level + child as usize) {
                        *d = below;
                    }
                }
            }
            first_level = end.levels;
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
            time_slabs: self.ends.len(),
            refs: self.refs.len().saturating_sub(words),
            refs_per_triangle: self.refs.len().saturating_sub(words) as f64
                / triangles.max(1) as f64,
            bytes: self.bytes(),
            build_ms: self.count_ms + self.fill_ms,
            count_ms: self.count_ms,
        }
    }

    /// The grid of the slab whose levels start at `first_level`.
    fn slab(&self, first_level: usize) -> Grid<'_> {
        let j = self.ends.partition_point(|e| e.levels <= first_level);
        match self.accel() {
            Accel::Slabs(slabs) => slabs.grid(j),
            _ => self.grid(),
        }
    }

    /// Bytes of storage the grids use.
    pub fn bytes(&self) -> usize {
        storage_bytes(self.levels.len(), self.cells.len(), self.refs.len()) as usize
    }
}

/// The bytes of a grid's storage of `levels` levels, `cells` cells and `refs` references.
/// Whether the counting pass keeps the nested levels' listings for the fill.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Keep {
    /// When they fit in the budget.
    IfTheyFit,
    /// Never: the fill lists them again.
    #[cfg_attr(not(test), allow(dead_code))]
    Never,
}

/// One grid's counting pass, for its fill pass.
struct Planned {
    plan: GridPlan,
    /// The root's storage.
    root: GridSizes,
    /// The whole grid's.
    sizes: GridSizes,
    /// Each nested level's references, in order.
    nest_refs: Vec<usize>,
    /// Each nested level's listing, when kept for the fill.
    listings: Option<Vec<Vec<u32>>>,
    /// The counting pass's scratch: the root's runs.
    scratch: Vec<u32>,
}

impl Planned {
    /// Fills the grid into `levels`, `cells` and `refs` (of the counted sizes): the root, then
    /// the nested levels on all threads, each in the share the count gave it, then the root's
    /// nested cells and reaches.
    fn fill<P: Listing + Sync + ?Sized>(
        &self,
        triangles: &P,
        levels: &mut [GridLevel],
        cells: &mut [Cell],
        refs: &mut [u32],
        counting: &str,
    ) -> Result<()> {
        let fail = |e| Error::Render(format!("grid build: {e}"));
        let differ = |what: &str, wrote: &dyn std::fmt::Debug, said: &dyn std::fmt::Debug| {
            Error::Render(format!(
                "grid build: the fill pass wrote {wrote:?} for {what}, the counting pass said \
                 {said:?}"
            ))
        };
        let plan = &self.plan;
        let root = plan
            .fill_root_counted(levels, cells, refs, &self.scratch)
            .map_err(fail)?;
        if root != self.root {
            return Err(differ("the root", &root, &self.root));
        }
        {
            let (root_cells, mut rest_cells) = cells.split_at_mut(root.cells);
            let (root_refs, mut rest_refs) = refs.split_at_mut(root.refs);
            let mut rest_levels = levels.get_mut(1..).unwrap_or(&mut []);
            let nests = plan
                .filled_nests(triangles, root_cells, root_refs)
                .collect::<std::result::Result<Vec<_>, _>>()
                .map_err(fail)?;
            if nests.len() != self.nest_refs.len() {
                return Err(differ(
                    "the nested levels",
                    &nests.len(),
                    &self.nest_refs.len(),
                ));
            }
            let mut shares = Vec::with_capacity(nests.len());
            let mut base = root.refs;
            for (nest, &n_refs) in nests.iter().zip(&self.nest_refs) {
                let n_cells = nest.level.cell_count() as usize;
                let too_small =
                    || Error::Render("grid build: a nested level's storage is short".into());
                let (slot, more_levels) = std::mem::take(&mut rest_levels)
                    .split_first_mut()
                    .ok_or_else(too_small)?;
                let (own_cells, more_cells) = std::mem::take(&mut rest_cells)
                    .split_at_mut_checked(n_cells)
                    .ok_or_else(too_small)?;
                let (own_refs, more_refs) = std::mem::take(&mut rest_refs)
                    .split_at_mut_checked(n_refs)
                    .ok_or_else(too_small)?;
                shares.push((slot, own_cells, own_refs, base));
                base += n_refs;
                (rest_levels, rest_cells, rest_refs) = (more_levels, more_cells, more_refs);
            }
            shares
                .into_par_iter()
                .zip(nests.par_iter())
                .enumerate()
                .map_init(
                    Vec::new,
                    |pairs: &mut Vec<u32>, (j, ((slot, c, r, base), nest))| {
                        let written = match self.listings.as_ref().and_then(|l| l.get(j)) {
                            Some(listed) => plan.fill_nest_listed(nest, slot, c, r, base, listed),
                            None => {
                                // Room to list the level in one sweep.
                                let want = r.len().saturating_mul(2);
                                pairs.clear();
                                pairs.try_reserve_exact(want).map_err(|_| {
                                    Error::Render(format!(
                                        "{counting}: no memory to list a nested level"
                                    ))
                                })?;
                                pairs.resize(want, 0);
                                plan.fill_nest(triangles, nest, slot, c, r, base, pairs)
                            }
                        }
                        .map_err(fail)?;
                        if written != r.len() {
                            return Err(differ("a nested level", &written, &r.len()));
                        }
                        Ok(())
                    },
                )
                .collect::<Result<()>>()?;
        }
        plan.finish_root(cells, refs).map_err(fail)
    }
}

fn storage_bytes(levels: usize, cells: usize, refs: usize) -> u64 {
    memory::bytes_of::<GridLevel>(levels)
        .saturating_add(memory::bytes_of::<Cell>(cells))
        .saturating_add(memory::bytes_of::<u32>(refs))
}

/// Triangles a thread places in the root's cells at a time ([`GridPlan::place_root`]).
const PLACED_AT_ONCE: usize = 4096;

/// The fewest frames that get a grid over their boxes: fewer are clipped one by one.
pub const TOP_FRAMES: usize = 4;

/// Cells per frame of the grid over the frames' boxes, which is one level: the boxes of parts
/// overlap, so a nested level would part them little; a fine root lists fewer per cell.
pub const TOP_DENSITY: f32 = 16.0;

/// The accelerators of a scene: one for its static triangles, one for its moving ones (none
/// when nothing moves); `None` means brute force.
#[derive(Clone, Debug, Default)]
pub struct Accels {
    /// The grid over the static triangles, built over a copy of them in the walk's order.
    pub static_grid: Option<BuiltOrdered>,
    /// The grid over the MB triangles (those outside the frames, when there are frames).
    pub motion_grid: Option<BuiltGrid>,
    /// The moving objects walked in their rest pose.
    pub frames: Vec<Frame>,
    /// The inner control points of their splines' segments, at their first keys' indices
    /// ([`fuji_kernel::motion::frame::fill_controls`]).
    pub frame_controls: Vec<[AffineKey; 2]>,
    /// Their rest poses' grids, one per frame.
    pub rest_pose_grids: Option<BuiltGrid>,
    /// The grid over the frames' boxes, when there are [`TOP_FRAMES`] or more.
    pub frame_grid: Option<BuiltGrid>,
    /// The photon maps (empty when the scene asks for none).
    pub photons: BuiltPhotons,
    /// The grids of the first lights' shadow casters (none without a static grid).
    pub casters: Vec<BuiltCasters>,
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
            let reach = built.reach()?;
            let params = GridParams {
                reach,
                ..built.grid
            };
            let static_grid = busy::step(show, &what, || {
                BuiltOrdered::build_within(built.triangles.as_slice(), &params, "the grid", budget)
            })?;
            let budget = budget.with(static_grid.bytes_held());
            accels.static_grid = Some(static_grid);
            if !motion.is_empty() {
                let frames = built.motion.framed();
                let mut budget = budget;
                if !frames.is_empty() {
                    let what = format!("building the grids of {} rest poses", frames.len());
                    let local = GridParams {
                        reach: frames.iter().map(|(f, _)| f.reach).fold(0.0, f32::max),
                        ..built.grid
                    };
                    let grids = busy::step(show, &what, || {
                        BuiltGrid::build_rest_poses(&frames, &local, budget)
                    })?;
                    budget = budget.with(grids.bytes_held());
                    accels.rest_pose_grids = Some(grids);
                    accels.frames = frames.iter().map(|(f, _)| *f).collect();
                    let affine = &built.motion.affine;
                    budget
                        .check(
                            "the rest poses' control points",
                            memory::bytes_of::<[AffineKey; 2]>(affine.len()),
                        )
                        .map_err(Error::Render)?;
                    let zero = AffineKey {
                        linear: DMat3::ZERO,
                        shift: DVec3::ZERO,
                    };
                    accels.frame_controls = vec![[zero; 2]; affine.len()];
                    fill_controls(&accels.frames, affine, &mut accels.frame_controls)
                        .ok_or_else(|| Error::Render("a rest pose's keys are missing".into()))?;
                    budget = budget.with(memory::bytes_of::<[AffineKey; 2]>(affine.len()));
                    if accels.frames.len() >= TOP_FRAMES {
                        let top = BuiltGrid::build_within(
                            &FrameBoxes(&accels.frames),
                            &GridParams {
                                density: TOP_DENSITY,
                                max_depth: 0,
                                ..params
                            },
                            "the grid over the rest poses",
                            budget,
                        )?;
                        budget = budget.with(top.bytes_held());
                        accels.frame_grid = Some(top);
                    }
                }
                let hidden = accels.frames.as_slice();
                let framed: u64 = hidden.iter().map(|f| u64::from(f.count)).sum();
                let others = built.motion.triangles.len() as u64 - framed.min(motion.len() as u64);
                if others > 0 {
                    let what = format!("building the grid over {others} moving triangles");
                    let shutter = built.camera.shutter();
                    let members = built.motion.listed()?;
                    let listed = Unframed {
                        inner: &motion,
                        hidden,
                        listed: &members,
                    };
                    let slabs = built.time_slabs.unwrap_or_else(|| {
                        slabs_for_where(&motion, shutter, MAX_SLABS, |i| !listed.framed(i))
                    });
                    accels.motion_grid = Some(busy::step(show, &what, || {
                        BuiltGrid::build_unframed(
                            &listed,
                            shutter,
                            slabs,
                            &params,
                            "the moving grid",
                            budget,
                        )
                    })?);
                }
            }
            if built.casters && !built.lights.is_empty() {
                let what = format!("choosing the casters of {} lights", built.lights.len());
                let origins = casters::origins_of(
                    &built.triangles,
                    accels.motion_grid.as_ref(),
                    &accels.frames,
                );
                let budget = budget.with(accels.moving_bytes());
                let per_pixel = built
                    .scene_with(Accel::Brute, Accel::Brute)
                    .map_or(1, |scene| fuji_kernel::render::rays_per_pixel(&scene));
                let s = &built.settings;
                let samples = f64::from(s.width) * f64::from(s.height) * f64::from(per_pixel);
                accels.casters = busy::step(show, &what, || {
                    Ok(BuiltCasters::build_all(
                        &built.triangles,
                        &built.lights,
                        origins,
                        &params,
                        budget,
                        samples,
                    ))
                })?;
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

    /// The bytes the moving triangles' grids and rest poses hold.
    fn moving_bytes(&self) -> u64 {
        let grid = |g: &Option<BuiltGrid>| g.as_ref().map_or(0, BuiltGrid::bytes_held);
        grid(&self.motion_grid)
            + grid(&self.rest_pose_grids)
            + grid(&self.frame_grid)
            + memory::bytes_of::<[AffineKey; 2]>(self.frame_controls.len())
    }

    /// Milliseconds spent building the static grid, the moving grid (when there are moving
    /// triangles) and the photon maps (tracing, kd-trees and precomputed irradiance; 0 without
    /// photons).
    pub fn build_ms(&self) -> (f64, Option<f64>, f64) {
        let grid_ms = |g: &BuiltGrid| g.count_ms + g.fill_ms;
        let moving = match (&self.motion_grid, &self.rest_pose_grids) {
            (None, None) => None,
            (a, b) => Some(
                a.as_ref().map_or(0.0, grid_ms)
                    + b.as_ref().map_or(0.0, grid_ms)
                    + self.frame_grid.as_ref().map_or(0.0, grid_ms),
            ),
        };
        (
            self.static_grid
                .as_ref()
                .map_or(0.0, BuiltOrdered::build_ms),
            moving,
            self.photons.trace_ms + self.photons.build_ms + self.photons.irradiance_ms,
        )
    }

    fn traced<'a>(&'a self, built: &'a Built) -> Result<Scene<'a>> {
        let of = |g: &'a Option<BuiltGrid>| g.as_ref().map_or(Accel::Brute, BuiltGrid::accel);
        let moving = match &self.rest_pose_grids {
            Some(grids) => Accel::Framed(Framed {
                frames: {
                    let frames = Frames::new(
                        &self.frames,
                        &built.motion.affine,
                        &built.motion.rest,
                        &built.motion.members,
                        grids.parts(),
                    )
                    .with_controls(&self.frame_controls);
                    match &self.frame_grid {
                        Some(top) => frames.with_top(top.grid()),
                        None => frames,
                    }
                },
                rest: match of(&self.motion_grid) {
                    Accel::Grid(grid) => Rest::Grid(grid),
                    Accel::Slabs(slabs) => Rest::Slabs(slabs),
                    _ => Rest::Nothing,
                },
            }),
            None => of(&self.motion_grid),
        };
        let fixed = self
            .static_grid
            .as_ref()
            .map_or(Accel::Brute, BuiltOrdered::accel);
        let mut scene = built.scene_with(fixed, moving)?;
        for c in &self.casters {
            scene = scene
                .with_casters(c.light, c.casters())
                .map_err(|e| Error::Render(format!("shadow casters: {e}")))?;
        }
        Ok(scene)
    }

    /// The kernel's scene of `built` traced with these accelerators and lit also by the photon
    /// maps.
    pub fn scene<'a>(&'a self, built: &'a Built) -> Result<Scene<'a>> {
        self.traced(built)?
            .with_photons(self.photons.maps())
            .map_err(|e| Error::Render(format!("photon maps: {e}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fuji_kernel::shapes::icosphere_triangle;

    /// Listing the nested levels again in the fill writes the bytes that filling them from the
    /// counting pass's listings writes, on one thread and on three, and the bytes of the
    /// kernel's own build in one sweep; the root's triangles placed in several shares.
    #[test]
    fn listings_kept_or_not_fill_the_same_grid() {
        let tris: Vec<Triangle> = (0..20_480)
            .filter_map(|k| icosphere_triangle(5, k))
            .collect();
        assert!(tris.len() > 3 * PLACED_AT_ONCE);
        let build = |keep: Keep, threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| {
                    BuiltGrid::build_parts(
                        &[&tris[..]],
                        [0.0, 1.0],
                        &GridParams::scaled(4.0),
                        "the grid",
                        Budget::new(1 << 30),
                        keep,
                    )
                    .unwrap()
                })
        };
        let kept = build(Keep::IfTheyFit, 1);
        assert!(kept.levels.len() > 1);
        let params = GridParams::scaled(4.0);
        let (plan, sizes) = GridPlan::sized(&tris[..], &params, |n| vec![0u32; n]).unwrap();
        let mut levels = vec![GridLevel::EMPTY; sizes.levels];
        let mut cells = vec![Cell::default(); sizes.cells];
        let mut refs = vec![0u32; sizes.refs];
        plan.fill(&tris[..], &mut levels, &mut cells, &mut refs)
            .unwrap();
        assert!(levels == kept.levels && cells == kept.cells && refs == kept.refs);
        for (keep, threads) in [(Keep::Never, 1), (Keep::Never, 3), (Keep::IfTheyFit, 3)] {
            let other = build(keep, threads);
            assert!(other.levels == kept.levels, "{keep:?} {threads}");
            assert!(other.cells == kept.cells, "{keep:?} {threads}");
            assert!(other.refs == kept.refs, "{keep:?} {threads}");
        }
    }
}
