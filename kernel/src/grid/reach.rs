//! Space ahead of a cell that holds nothing new: how far a walk may jump without missing a listed
//! triangle.
//!
//! A cell's *reach* in an octant of directions, for the octant of signs `s`, is an `r` such that
//! every cell of the box `i + (a, b, c) * s`, `0 <= a, b, c <= r`, lists only triangles that cell
//! `i` lists itself (no triangle at all, for an empty cell; a nested cell counts as listing
//! everything; cells past the level's faces do not count). A ray whose direction lies in that
//! octant and which has been tested against cell `i`'s triangles may leave that box in one step
//! instead of crossing up to `3r` cells: every triangle listed there was already tested, so
//! skipping those cells changes no hit. These are the exit boundaries extended over empty
//! neighbours of the irregular grids of Pérard-Gayot, Kalojanov and Slusallek ("GPU ray tracing
//! using irregular grids", Eurographics 2017), per octant rather than per face, and a directed
//! form of the proximity clouds of Cohen and Sheffer (1994): a cell beside a surface still lets a
//! ray leaving the surface jump. Cells that list the same large triangles (a floor under many
//! cells) merge the same way, as those grids' merged cells do.
//!
//! A cell records its eight reaches in one word, three bits apiece, each as the largest of
//! [`REACHES`] (0, 1, 2, 4, ... 64) that the box allows: a smaller box is still a box of such
//! cells, and a jump of up to 64 cells crosses a floor or an empty hall in a few steps. An empty
//! cell keeps the word in its `first`, which no run needs. A root cell that lists triangles keeps
//! it just before its run in the reference slice ([`has_words`]): the root is where a large
//! triangle spans many cells, while a nested level is fitted to a crowded cell whose cells seldom
//! repeat one another's lists.
//!
//! The box of reach `r` at `i` lies within `i` together with the boxes of reach `r - 1` at its
//! seven neighbours `i + d * s` (`d` in `{0, 1}^3`, not zero), so one raster pass per octant,
//! visiting those neighbours first, gives every reach, the exact one kept in the word's top bits
//! for the neighbours until the pass ends: for an empty cell the largest box exactly (a property
//! test compares it with a brute-force search), for a listing cell the least over the neighbours
//! that list only what it lists, which is at least the largest box of cells listing exactly what
//! it lists.

use super::Cell;

/// The reaches a cell can record, three bits apiece: a reach is recorded as the largest of these
/// it attains, so that a jump can cross far more cells than three bits count.
pub const REACHES: [u32; 8] = [0, 1, 2, 4, 8, 16, 32, 64];

/// The largest reach a cell records.
pub const MAX_REACH: u32 = REACHES[7];

/// Bits of a word that hold the eight octants' reaches; the pass that computes them keeps the
/// current octant's exact reach in the bits above.
const CODE_BITS: u32 = 24;

/// The code of the largest recordable reach that `r` attains.
fn code(r: u32) -> u32 {
    (u32::BITS - r.leading_zeros()).min(7)
}

/// Levels of fewer cells record no reach (every reach is 0).
pub const MIN_CELLS: usize = 64;

/// The octant of a direction whose components have the signs of `step` (a zero counts as
/// positive): bit `a` set when axis `a` runs downwards.
pub fn octant(step: [i8; 3]) -> usize {
    usize::from(step[0] < 0) | usize::from(step[1] < 0) << 1 | usize::from(step[2] < 0) << 2
}

/// A listing cell's run is compared with its neighbours' only up to this length; a longer one
/// records no reach.
pub const MAX_COMPARED: usize = 32;

/// The reach of an empty cell in octant `octant` (0 for a cell that lists triangles).
#[inline]
pub fn reach(cell: &Cell, octant: usize) -> u32 {
    if cell.count != 0 {
        return 0;
    }
    of_word(cell.first, octant)
}

/// The reach in octant `octant` that a word of eight reaches holds.
#[inline]
pub fn of_word(word: u32, octant: usize) -> u32 {
    REACHES[((word >> (3 * (octant & 7))) & 7) as usize]
}

/// Whether level `index` of a grid (`level`) keeps the reaches of its listing cells, each in the
/// word just before the cell's run: the root, when it is large enough to record reaches at all.
#[inline]
pub fn has_words(index: usize, level: &super::GridLevel) -> bool {
    index == 0 && level.cell_count() as usize >= MIN_CELLS
}

/// Where a listing cell's word of reaches is, in a level that keeps them ([`has_words`]): just
/// before its run. `None` for an empty or nested cell.
#[inline]
pub fn word_index(cell: &Cell) -> Option<usize> {
    if cell.count == 0 || cell.count == Cell::NESTED {
        return None;
    }
    (cell.first as usize).checked_sub(1)
}

/// Writes reach `r` into `word` for `octant`: its code, and `r` itself in the bits above the
/// codes, for the neighbours later in the pass.
#[inline]
fn record(word: &mut u32, octant: usize, r: u32) {
    let codes = *word & ((1 << CODE_BITS) - 1);
    *word = codes | code(r) << (3 * octant) | r << CODE_BITS;
}

/// Whether every triangle of `inner` is in `outer` (both ascending, as runs are).
fn within(inner: &[u32], outer: &[u32]) -> bool {
    let mut rest = outer.iter();
    inner.iter().all(|t| rest.by_ref().any(|o| o == t))
}

/// Writes the reaches of every empty cell of a level of resolution `res` whose cells are `cells`
/// (row-major), and with `words` (the reference slice the runs are in, each listing cell's run
/// preceded by a word of its own) those of every listing cell. Cells of another length than `res`
/// says get reach 0 everywhere.
pub fn mark(cells: &mut [Cell], res: [u32; 3], mut words: Option<&mut [u32]>) {
    let word_of = |c: &Cell| word_index(c);
    for c in cells.iter() {
        if c.count == 0 {
            continue;
        }
        if let (Some(w), Some(refs)) = (word_of(c), words.as_deref_mut()) {
            if let Some(slot) = refs.get_mut(w) {
                *slot = 0;
            }
        }
    }
    for c in cells.iter_mut().filter(|c| c.count == 0) {
        c.first = 0;
    }
    let [rx, ry, rz] = res.map(|r| r as usize);
    if rx.checked_mul(ry).and_then(|n| n.checked_mul(rz)) != Some(cells.len()) {
        return;
    }
    // A walk across a level this small saves a step or two by jumping; the passes would cost more.
    if cells.len() < MIN_CELLS {
        return;
    }
    let dims = [rx, ry, rz];
    let run = |refs: &[u32], c: &Cell| -> Option<core::ops::Range<usize>> {
        let first = c.first as usize;
        let range = first..first.checked_add(c.count as usize)?;
        refs.get(range.clone()).map(|_| range)
    };
    for octant in 0..8 {
        let down = [octant & 1 != 0, octant & 2 != 0, octant & 4 != 0];
        // Each coordinate runs against its direction, so the neighbours come first.
        let order = |a: usize, k: usize| if down[a] { k } else { dims[a] - 1 - k };
        let stride = [1, rx as isize, (rx * ry) as isize];
        let offsets: [isize; 7] = core::array::from_fn(|d| {
            (0..3)
                .filter(|&a| (d + 1) >> a & 1 == 1)
                .map(|a| if down[a] { -stride[a] } else { stride[a] })
                .sum()
        });
        let inner = |a: usize, p: usize| if down[a] { p > 0 } else { p + 1 < dims[a] };
        for kz in 0..rz {
            let z = order(2, kz);
            for ky in 0..ry {
                let y = order(1, ky);
                let inner_row = inner(1, y) && inner(2, z);
                for kx in 0..rx {
                    let x = order(0, kx);
                    let k = x + rx * (y + ry * z);
                    let cell = cells[k];
                    // An empty cell with all its neighbours inside the level, the most common.
                    if cell.count == 0 && inner_row && inner(0, x) {
                        let mut r = MAX_REACH;
                        for off in offsets {
                            let Some(n) = k.checked_add_signed(off).and_then(|n| cells.get(n))
                            else {
                                continue;
                            };
                            if n.count != 0 {
                                r = 0;
                                break;
                            }
                            r = r.min((n.first >> CODE_BITS) + 1);
                        }
                        record(&mut cells[k].first, octant, r);
                        continue;
                    }
                    // What the cell lists, and where its reaches go; `None` records none.
                    let own = if cell.count == 0 {
                        Some(None)
                    } else {
                        match (word_of(&cell), words.as_deref()) {
                            (Some(w), Some(refs)) if (cell.count as usize) <= MAX_COMPARED => {
                                run(refs, &cell).filter(|_| w < refs.len()).map(Some)
                            }
                            _ => None,
                        }
                    };
                    let Some(own) = own else {
                        continue;
                    };
                    let here = [x, y, z];
                    let interior = (0..3).all(|a| {
                        if down[a] {
                            here[a] > 0
                        } else {
                            here[a] + 1 < dims[a]
                        }
                    });
                    // Neighbour `d` (its bits say which axes move), if inside the level.
                    let neighbour = |d: usize| -> Option<usize> {
                        if interior {
                            return k.checked_add_signed(offsets[d - 1]);
                        }
                        let mut at = here;
                        for (a, p) in at.iter_mut().enumerate() {
                            if d >> a & 1 == 1 {
                                *p = if down[a] { p.checked_sub(1)? } else { *p + 1 };
                                if *p >= dims[a] {
                                    return None;
                                }
                            }
                        }
                        Some(at[0] + rx * (at[1] + ry * at[2]))
                    };
                    let mut r = MAX_REACH;
                    for d in 1..8usize {
                        let Some(n) = neighbour(d).and_then(|n| cells.get(n)) else {
                            continue;
                        };
                        // The neighbour's reach, if it lists nothing the cell does not.
                        let theirs = if n.count == 0 {
                            Some(n.first >> CODE_BITS)
                        } else {
                            match (&own, word_of(n), words.as_deref()) {
                                (Some(mine), Some(w), Some(refs)) => run(refs, n)
                                    .filter(|theirs| {
                                        within(&refs[theirs.clone()], &refs[mine.clone()])
                                    })
                                    .and_then(|_| refs.get(w))
                                    .map(|&word| word >> CODE_BITS),
                                _ => None,
                            }
                        };
                        match theirs {
                            Some(t) => r = r.min(t + 1),
                            None => {
                                r = 0;
                                break;
                            }
                        }
                    }
                    match own {
                        None => record(&mut cells[k].first, octant, r),
                        Some(_) => {
                            if let Some(slot) = word_of(&cell)
                                .and_then(|w| words.as_deref_mut().and_then(|refs| refs.get_mut(w)))
                            {
                                record(slot, octant, r);
                            }
                        }
                    }
                }
            }
        }
    }
    let codes = (1u32 << CODE_BITS) - 1;
    for c in cells.iter_mut() {
        if c.count == 0 {
            c.first &= codes;
        } else if let (Some(w), Some(refs)) = (word_of(c), words.as_deref_mut()) {
            if let Some(slot) = refs.get_mut(w) {
                *slot &= codes;
            }
        }
    }
}
