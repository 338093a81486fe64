//! Empty space ahead of a cell: how far a walk may jump without missing a listed triangle.
//!
//! An empty cell's `first` (which no run needs) holds its *reach* in each of the eight octants of
//! directions, four bits apiece: for the octant of signs `s`, the largest `r` (at most
//! [`MAX_REACH`]) such that the box of cells `i + (a, b, c) * s`, `0 <= a, b, c <= r`, holds no
//! listed triangle (a nested cell counts as listed; cells past the level's faces do not count). A
//! ray whose direction lies in that octant and which is in the cell may leave that box in one step
//! instead of crossing up to `3r` cells, and skipping empty cells changes no hit. These are the
//! exit boundaries extended over empty neighbours of the irregular grids of Pérard-Gayot,
//! Kalojanov and Slusallek ("GPU ray tracing using irregular grids", Eurographics 2017), per octant
//! rather than per face, and a directed form of the proximity clouds of Cohen and Sheffer (1994):
//! a cell beside a surface still lets a ray leaving the surface jump.
//!
//! The box of reach `r` at `i` is `i` itself together with the boxes of reach `r - 1` at its seven
//! neighbours `i + d * s` (`d` in `{0, 1}^3`, not zero), so one raster pass per octant, visiting
//! those neighbours first, gives every reach exactly (a property test compares it with a
//! brute-force search).

use super::Cell;

/// The largest reach a cell records: what four bits hold.
pub const MAX_REACH: u32 = 15;

/// Levels of fewer cells record no reach (every reach is 0).
pub const MIN_CELLS: usize = 64;

/// The octant of a direction whose components have the signs of `step` (a zero counts as
/// positive): bit `a` set when axis `a` runs downwards.
pub fn octant(step: [i8; 3]) -> usize {
    usize::from(step[0] < 0) | usize::from(step[1] < 0) << 1 | usize::from(step[2] < 0) << 2
}

/// The reach of an empty cell in octant `octant` (0 for a cell that lists triangles).
#[inline]
pub fn reach(cell: &Cell, octant: usize) -> u32 {
    if cell.count != 0 {
        return 0;
    }
    (cell.first >> (4 * (octant & 7))) & MAX_REACH
}

/// Writes the reaches of every empty cell of a level of resolution `res` whose cells are `cells`
/// (row-major). Cells of another length than `res` says get reach 0 everywhere.
pub fn mark(cells: &mut [Cell], res: [u32; 3]) {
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
        for kz in 0..rz {
            let z = order(2, kz);
            for ky in 0..ry {
                let y = order(1, ky);
                for kx in 0..rx {
                    let x = order(0, kx);
                    let k = x + rx * (y + ry * z);
                    if cells[k].count != 0 {
                        continue;
                    }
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
                        if n.count != 0 {
                            r = 0;
                            break;
                        }
                        r = r.min(reach(n, octant) + 1);
                    }
                    cells[k].first |= r << (4 * octant);
                }
            }
        }
    }
}
