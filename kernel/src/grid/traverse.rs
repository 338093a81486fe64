//! Walking the grid: Amanatides and Woo, "A Fast Voxel Traversal Algorithm for Ray Tracing"
//! (Eurographics 1987).
//!
//! The ray is clipped to a level's padded box; the walk starts in the cell of the entry point and
//! steps, one axis at a time, across the boundary the ray crosses first. Each boundary's ray
//! parameter is computed afresh from the cell index (`(boundary - origin) / dir`) rather than
//! accumulated, so no error builds up over long walks. An axis along which the direction is zero
//! never steps. When two boundaries are crossed at the same parameter (a ray through a cell edge or
//! corner) the lower axis steps first and the cell in between is visited with zero length, which
//! costs a little and loses nothing.
//!
//! From a cell whose [reach](super::reach) in the ray's octant says the cells ahead of it list
//! nothing it does not list itself (nothing at all, ahead of an empty cell), the walk jumps to
//! where the ray leaves that box of cells, instead of stepping through them one by one; every
//! triangle listed in the cells it skips has been tested, so the hits are the same.
//!
//! The closest-hit walk tests every reference of each leaf cell against the full ray interval,
//! keeps the best hit under [`Hit::is_closer_than`], and stops once that hit lies strictly before
//! the current cell's exit. Nested levels are walked the same way inside their parent cell, to a
//! bounded depth.

use super::level::GridLevel;
use super::{Cell, Grid};
use crate::aabb::Aabb;
use crate::primitives::{Intersector, Triangles};
use crate::ray::Ray;
use crate::triangle::{Hit, ShearedRay, Triangle};
use glam::Vec3;
use heapless::HistoryBuffer;

/// Nesting deeper than the build makes is ignored by the walk, so storage from elsewhere (a
/// nested cell pointing at its own level, say) cannot make the walk's cost explode.
const MAX_WALK_DEPTH: u32 = super::build::MAX_NESTING;

/// How a ray meets a level ([`Grid::enter`]).
enum Entry<'g> {
    /// Not at all, or the level is not one to walk.
    Missed,
    /// Possibly, but the rounding at the ray's origin (the second field) exceeds the level's
    /// padding: every cell is visited.
    Rounded(&'g GridLevel, f32),
    /// From the first parameter to the second.
    Clipped(&'g GridLevel, f32, f32),
}

/// What a walk knows of its ray at every level: the ray, `1 / ray.dir`, the direction's step
/// along each axis (its sign, 0 where it is zero) and octant, and the size of its origin for
/// the rounding check ([`rounding_of`]), worked out once per ray.
///
/// A direction component too small for its reciprocal (below `2^-128`) is not zero, yet its
/// boundary parameters would be infinite, or `0 * inf`, a NaN, for an origin on a boundary: the
/// walk could not follow the ray across that axis. Such a ray counts as rounding past every
/// level's padding, so that every cell of each level it meets is visited (the box clip divides
/// where the reciprocal is infinite).
struct Probe<'r> {
    ray: &'r Ray,
    inv: Vec3,
    step: [i8; 3],
    octant: usize,
    /// The origin's largest coordinate magnitude, infinite for a ray the walk cannot follow.
    origin_size: f32,
}

impl<'r> Probe<'r> {
    #[inline]
    fn new(ray: &'r Ray) -> Self {
        // Built whole, as a value: filled an element at a time, `step` would be read back in a
        // wider load than its byte stores, which the processor cannot forward.
        let step: [i8; 3] = core::array::from_fn(|a| {
            let d = ray.dir[a];
            if d > 0.0 {
                1
            } else if d < 0.0 {
                -1
            } else {
                0
            }
        });
        let inv = Vec3::ONE / ray.dir;
        let origin_size = if crate::aabb::reciprocal_overflows(ray.dir, inv) {
            f32::INFINITY
        } else {
            ray.origin.abs().max_element()
        };
        Self {
            ray,
            inv,
            step,
            octant: super::reach::octant(step),
            origin_size,
        }
    }
}

/// What a visit tells the walk.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Flow {
    Continue,
    Stop,
}

impl Grid<'_> {
    fn level(&self, index: u32) -> Option<&GridLevel> {
        self.levels.get(index as usize)
    }

    /// The triangle references of a leaf cell (none for an empty or nested cell).
    pub fn run(&self, cell: &Cell) -> &[u32] {
        let first = cell.first as usize;
        self.refs
            .get(first..first.saturating_add(cell.count as usize))
            .unwrap_or(&[])
    }

    /// How far a walk in `octant` may jump from `cell` once it has been visited ([`mod@reach`]);
    /// `words`: the cell's level keeps the reaches of its listing cells.
    #[inline]
    fn reach(&self, cell: &Cell, octant: usize, words: bool) -> u32 {
        if cell.count == 0 {
            return cell.reach(octant);
        }
        if !words {
            return 0;
        }
        super::reach::word_index(cell)
            .and_then(|w| self.refs.get(w))
            .map_or(0, |&word| super::reach::of_word(word, octant))
    }

    /// The closest hit of `ray` among `triangles` (the slice the grid was built over).
    pub fn closest_hit(&self, triangles: &[Triangle], ray: &Ray) -> Option<Hit> {
        self.closest_with(&mut Triangles::new(triangles), ray, None)
    }

    /// Whether `ray` hits any of `triangles` (the slice the grid was built over).
    pub fn any_hit(&self, triangles: &[Triangle], ray: &Ray) -> bool {
        self.any_with(&mut Triangles::new(triangles), ray)
    }

    /// The closest hit of `ray` among the primitives the grid was built over, tested by `prims`,
    /// if it beats `best` (a hit found elsewhere, under [`Hit::is_closer_than`]); otherwise
    /// `best`. Primitives whose test is cheap ([`Intersector::RETESTS_CHEAP`], static
    /// triangles) are remembered four at a time, not sixteen: a second test repeats a miss, or a
    /// hit that cannot beat itself, so what the mailbox forgets costs a test and no bit.
    pub fn closest_with<I: Intersector>(
        &self,
        prims: &mut I,
        ray: &Ray,
        best: Option<Hit>,
    ) -> Option<Hit> {
        let mut search = Closest {
            prims,
            sheared: ShearedRay::beyond(ray, best),
            best,
            mailbox: Mailbox::new(),
            recent: Mailbox::new(),
        };
        self.walk(0, &Probe::new(ray), 0, &mut search);
        search.best
    }

    /// Whether `ray` hits any of the primitives the grid was built over, tested by `prims`.
    /// Primitives whose test is cheaper than the mailbox's bookkeeping
    /// ([`Intersector::RETESTS_CHEAP`], static triangles) are tested again in each cell that
    /// lists them: without a hit to improve, a second test can only repeat a miss.
    pub fn any_with<I: Intersector>(&self, prims: &mut I, ray: &Ray) -> bool {
        let mut search = Any {
            prims,
            sheared: ShearedRay::new(ray),
            mailbox: Mailbox::new(),
        };
        self.walk(0, &Probe::new(ray), 0, &mut search) == Flow::Stop
    }

    /// Walks level `index` along the probe's ray, handing `visit` the run of
    /// each leaf cell with its exit parameter in ray order ([`Visit::cell`]), and the end of
    /// each stretch of cells that list nothing untested ([`Visit::past`]), descending into
    /// nested levels. Boundary parameters use `inv` rather than a division: they only choose
    /// cells, and the padding absorbs the last-place difference.
    fn walk<V: Visit>(&self, index: u32, probe: &Probe<'_>, depth: u32, visit: &mut V) -> Flow {
        match self.enter(index, probe) {
            Entry::Missed => Flow::Continue,
            Entry::Rounded(level, rounding) => {
                self.visit_all(index, level, probe, depth, rounding, visit)
            }
            Entry::Clipped(level, t0, t1) => {
                self.walk_level(index, level, probe, (t0, t1), depth, visit)
            }
        }
    }

    /// How `ray` meets level `index`. Inlined into the walk of the parent level, so that a
    /// nested level whose box the ray misses costs no call. A firmware keeps one copy.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline(never))]
    fn enter(&self, index: u32, probe: &Probe<'_>) -> Entry<'_> {
        let Some(level) = self.level(index) else {
            return Entry::Missed;
        };
        if level.res.contains(&0) {
            return Entry::Missed;
        }
        let rounding = rounding_of(level, probe.origin_size);
        if !(rounding <= level.pad) {
            return Entry::Rounded(level, rounding);
        }
        match level.padded_bounds().clip_finite(probe.ray, probe.inv) {
            Some((t0, t1)) => Entry::Clipped(level, t0, t1),
            None => Entry::Missed,
        }
    }

    /// [`Grid::walk`] of level `index` (`level`), which `ray` meets from `t0` to `t1`.
    fn walk_level<V: Visit>(
        &self,
        index: u32,
        level: &GridLevel,
        probe: &Probe<'_>,
        (t0, t1): (f32, f32),
        depth: u32,
        visit: &mut V,
    ) -> Flow {
        let Probe {
            ray,
            inv,
            step,
            octant,
            ..
        } = *probe;
        let entry = ray.at(t0);
        // Built whole, as values, like the probe's steps.
        let mut i: [u32; 3] = core::array::from_fn(|a| level.index(a, entry[a]));
        let mut next: [f32; 3] = core::array::from_fn(|a| {
            if step[a] == 0 {
                f32::INFINITY
            } else {
                exit_of(level, ray, inv, a, i[a], step[a])
            }
        });
        let words = super::reach::has_words(index as usize, level);
        // Every step moves one index monotonically, so the walk ends within this many cells.
        let limit = level.res[0]
            .saturating_add(level.res[1])
            .saturating_add(level.res[2])
            .saturating_add(3);
        for _ in 0..limit {
            let t_exit = next[0].min(next[1]).min(next[2]).min(t1);
            let Some(cell) = self.cells.get(level.cell_index(i)) else {
                return Flow::Continue;
            };
            let flow = match cell.nested() {
                Some(child) if depth < MAX_WALK_DEPTH => {
                    let flow = match self.enter(child, probe) {
                        Entry::Missed => Flow::Continue,
                        Entry::Rounded(nested, rounding) => {
                            self.visit_all(child, nested, probe, depth + 1, rounding, visit)
                        }
                        Entry::Clipped(nested, t0, t1) => {
                            self.walk_level(child, nested, probe, (t0, t1), depth + 1, visit)
                        }
                    };
                    match flow {
                        Flow::Stop => Flow::Stop,
                        // The parent's stop rule, at the parent cell's exit.
                        Flow::Continue => visit.past(t_exit),
                    }
                }
                Some(_) => Flow::Continue,
                None => visit.cell(self.run(cell), t_exit),
            };
            if flow == Flow::Stop {
                return Flow::Stop;
            }
            if !(t_exit < t1) {
                break;
            }
            let r = self.reach(cell, octant, words);
            if r > 0 {
                match jump(level, ray, inv, &mut i, &mut next, step, r, t1) {
                    Jump::Landed(t) => {
                        // The stop rule at the end of the cells jumped over.
                        if visit.past(t) == Flow::Stop {
                            return Flow::Stop;
                        }
                        continue;
                    }
                    Jump::Out => break,
                    Jump::Stay => {}
                }
            }
            // Step across the nearest boundary; ties go to the lowest axis.
            let a = if next[0] <= next[1] && next[0] <= next[2] {
                0
            } else if next[1] <= next[2] {
                1
            } else {
                2
            };
            if step[a] > 0 {
                i[a] += 1;
                if i[a] >= level.res[a] {
                    break;
                }
            } else if step[a] < 0 {
                if i[a] == 0 {
                    break;
                }
                i[a] -= 1;
            } else {
                break;
            }
            next[a] = exit_of(level, ray, inv, a, i[a], step[a]);
        }
        Flow::Continue
    }
}

impl Grid<'_> {
    /// Every cell of level `index` (`level`), in storage order, nested levels walked in turn,
    /// for a ray whose `rounding` exceeds the level's padding: the cells the walk would choose
    /// along it could then miss a triangle the test hits. Only the level's box grown by the
    /// rounding rules the level out. No cell carries an exit parameter, so the closest-hit
    /// search never stops early.
    #[cold]
    fn visit_all<V: Visit>(
        &self,
        index: u32,
        level: &GridLevel,
        probe: &Probe<'_>,
        depth: u32,
        rounding: f32,
        visit: &mut V,
    ) -> Flow {
        let grow = Vec3::splat(rounding + level.pad);
        let grown = Aabb::new(level.bounds.min - grow, level.bounds.max + grow);
        if grown.clip_inv(probe.ray, probe.inv).is_none() {
            return Flow::Continue;
        }
        let first = level.first_cell as usize;
        let count = level.cell_count() as usize;
        let Some(cells) = self.cells.get(first..first.saturating_add(count)) else {
            return Flow::Continue;
        };
        for cell in cells {
            let flow = match cell.nested() {
                Some(child) if depth < MAX_WALK_DEPTH && child != index => {
                    self.walk(child, probe, depth + 1, visit)
                }
                Some(_) => Flow::Continue,
                None => visit.cell(self.run(cell), f32::NEG_INFINITY),
            };
            if flow == Flow::Stop {
                return Flow::Stop;
            }
        }
        Flow::Continue
    }
}

/// How far, in each coordinate, the watertight test and the walk may place a point of a ray
/// whose origin's largest coordinate is `origin_size` inside `level`: both round at the scale
/// of the ray's origin and of the level's coordinates, a few units in the last place each (16
/// allowed).
#[inline]
fn rounding_of(level: &GridLevel, origin_size: f32) -> f32 {
    let b = &level.bounds;
    let magnitude = b.min.abs().max(b.max.abs()).max_element();
    (origin_size + magnitude) * (8.0 * f32::EPSILON)
}

/// Where a jump over empty cells took the walk.
enum Jump {
    /// Into the cell now in the walk's indices, at this ray parameter.
    Landed(f32),
    /// Out of the level, or past the ray's end.
    Out,
    /// Nowhere: step as usual.
    Stay,
}

/// Moves the walk from cell `i` to the cell where the ray leaves the box of cells from `i` to `r`
/// cells beyond it along each axis in the ray's directions (none listing a triangle the walk has
/// not tested), updating `i` and the
/// boundary parameters `next`. The axis whose face the ray leaves by moves by `r + 1` exactly;
/// the others take the cell of the exit point, kept within the box and never behind `i`, so every
/// index still moves monotonically (the walk's bound on its steps holds) and a rounded exit point
/// at worst lands a cell early, which the next step corrects. A cell the ray grazes past lies
/// within the padding of the one it lands in. Inlined into the walk, where its state stays in
/// registers; a firmware keeps one copy, as each walk instance would carry its own.
#[allow(clippy::too_many_arguments)]
#[cfg_attr(not(target_os = "none"), inline(always))]
#[cfg_attr(target_os = "none", inline)]
fn jump(
    level: &GridLevel,
    ray: &Ray,
    inv: Vec3,
    i: &mut [u32; 3],
    next: &mut [f32; 3],
    step: [i8; 3],
    r: u32,
    t1: f32,
) -> Jump {
    // The far face of the box along each moving axis, and the parameter where the ray meets it.
    let mut face = [0u32; 3];
    let mut t_face = [f32::INFINITY; 3];
    for a in 0..3 {
        if step[a] > 0 {
            face[a] = i[a].saturating_add(r).saturating_add(1).min(level.res[a]);
        } else if step[a] < 0 {
            face[a] = i[a].saturating_sub(r);
        } else {
            continue;
        }
        t_face[a] = (level.boundary(a, face[a]) - ray.origin[a]) * inv[a];
    }
    let a = if t_face[0] <= t_face[1] && t_face[0] <= t_face[2] {
        0
    } else if t_face[1] <= t_face[2] {
        1
    } else {
        2
    };
    let t = t_face[a];
    if t.is_nan() {
        return Jump::Stay;
    }
    if !(t < t1) {
        return Jump::Out;
    }
    let landed = if step[a] > 0 {
        face[a] < level.res[a]
    } else {
        face[a] > 0
    };
    if !landed {
        return Jump::Out;
    }
    if !(t > next[0].min(next[1]).min(next[2])) {
        return Jump::Stay;
    }
    for b in 0..3 {
        if step[b] == 0 {
            continue;
        }
        let to = if b == a {
            if step[b] > 0 { face[b] } else { face[b] - 1 }
        } else {
            let at = level.index(b, ray.origin[b] + ray.dir[b] * t);
            if step[b] > 0 {
                at.clamp(i[b], face[b].saturating_sub(1).max(i[b]))
            } else {
                at.clamp(face[b].min(i[b]), i[b])
            }
        };
        i[b] = to;
        next[b] = exit_of(level, ray, inv, b, to, step[b]);
    }
    Jump::Landed(t)
}

/// The ray parameter at which a ray stepping `step` along `axis` leaves cell index `i` of that
/// axis: its upper boundary going up, its lower one going down.
#[inline(always)]
fn exit_of(level: &GridLevel, ray: &Ray, inv: Vec3, axis: usize, i: u32, step: i8) -> f32 {
    let boundary = if step > 0 { i + 1 } else { i };
    (level.boundary(axis, boundary) - ray.origin[axis]) * inv[axis]
}

/// The last few triangles a ray was tested against. A triangle listed in several cells is
/// tested once: a second test of the same ray could only repeat the first one's answer (or,
/// with the interval since shrunk, reject a hit that cannot win), so skipping it changes no bit.
/// The oldest entry makes way for a new one, which costs at most a repeated test.
///
/// The buffer starts full of `u32::MAX`, so that membership is one fixed-width comparison of all
/// `N` entries (the walk's hottest test); `u32::MAX` itself is never remembered, so no reference
/// is ever skipped for matching an empty entry.
struct Mailbox<const N: usize = 16> {
    recent: HistoryBuffer<u32, N>,
}

impl<const N: usize> Mailbox<N> {
    const EMPTY: u32 = u32::MAX;

    fn new() -> Self {
        Self {
            recent: HistoryBuffer::new_with(Self::EMPTY),
        }
    }

    /// Whether `r` is not among the recent triangles; remembers it.
    #[inline(always)]
    fn first_visit(&mut self, r: u32) -> bool {
        if r == Self::EMPTY {
            return true;
        }
        // Every entry compared, without an early exit: one branch on the answer, not one per
        // entry, and the comparisons go in vector lanes.
        let seen = match <&[u32; N]>::try_from(self.recent.as_slice()) {
            Ok(all) => all.iter().fold(false, |seen, &e| seen | (e == r)),
            Err(_) => self.recent.as_slice().contains(&r),
        };
        if seen {
            return false;
        }
        self.recent.write(r);
        true
    }
}

/// What a walk does in the leaf cells it passes, in ray order.
trait Visit {
    /// Tests the references of a leaf cell the ray leaves at `t_exit`; whether to go on.
    fn cell(&mut self, run: &[u32], t_exit: f32) -> Flow;

    /// Whether to go on past `t`, where the ray leaves cells that list nothing untested.
    fn past(&mut self, t: f32) -> Flow;
}

struct Closest<'p, I: Intersector> {
    prims: &'p mut I,
    sheared: ShearedRay,
    best: Option<Hit>,
    mailbox: Mailbox,
    /// The last few primitives tested, for those whose test is cheap
    /// ([`Intersector::RETESTS_CHEAP`]): a test costs about what a longer mailbox's lookup and
    /// write do, but a triangle spanning many cells in a row (a floor) is met in each of them.
    recent: Mailbox<4>,
}

impl<I: Intersector> Visit for Closest<'_, I> {
    #[inline(always)]
    fn cell(&mut self, run: &[u32], t_exit: f32) -> Flow {
        for &r in run {
            self.test(r);
        }
        self.past(t_exit)
    }

    #[inline(always)]
    fn past(&mut self, t: f32) -> Flow {
        match self.best {
            Some(b) if b.t < t => Flow::Stop,
            _ => Flow::Continue,
        }
    }
}

/// The any-hit search: stops at the first hit.
struct Any<'p, I: Intersector> {
    prims: &'p mut I,
    sheared: ShearedRay,
    mailbox: Mailbox,
}

impl<I: Intersector> Visit for Any<'_, I> {
    #[inline(always)]
    fn cell(&mut self, run: &[u32], _: f32) -> Flow {
        let found = run.iter().any(|&r| {
            (I::RETESTS_CHEAP || self.mailbox.first_visit(r))
                && self.prims.intersect(&self.sheared, r).is_some()
        });
        if found { Flow::Stop } else { Flow::Continue }
    }

    #[inline(always)]
    fn past(&mut self, _: f32) -> Flow {
        Flow::Continue
    }
}

impl<I: Intersector> Closest<'_, I> {
    #[inline]
    fn test(&mut self, r: u32) {
        let first = if I::RETESTS_CHEAP {
            self.recent.first_visit(r)
        } else {
            self.mailbox.first_visit(r)
        };
        if !first {
            return;
        }
        if let Some(hit) = self.prims.intersect(&self.sheared, r) {
            if self.best.is_none_or(|b| hit.is_closer_than(&b)) {
                self.best = Some(hit);
                self.sheared = self
                    .sheared
                    .with_tmax(libm::nextafterf(hit.t, f32::INFINITY));
            }
        }
    }
}
