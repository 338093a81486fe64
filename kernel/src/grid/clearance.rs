//! Empty space around a cell: how far a walk may jump without missing a listed triangle.
//!
//! An empty cell's `first` (which no run needs) holds its *clearance*: the distance, in cells and
//! in the maximum norm, to the nearest non-empty cell of its level (a nested cell counts as
//! non-empty). Every cell closer than that is empty, so a ray in a cell of clearance `d` may leave
//! the cube of `2d - 1` cells around it in one step instead of `d - 1` or more: the proximity
//! clouds of Cohen and Sheffer ("Proximity clouds — an acceleration technique for 3D grid
//! traversal", The Visual Computer 1994), in the exact form the irregular grids of Pérard-Gayot,
//! Kalojanov and Slusallek (2017) use for their exit boundaries. Skipping empty cells changes no
//! hit: no triangle is listed in them.
//!
//! The distances come from the two-pass chessboard distance transform of Rosenfeld and Pfaltz
//! ("Sequential operations in digital picture processing", JACM 1966) in three dimensions: a
//! forward raster pass takes each cell's distance from its 13 neighbours already visited, a
//! backward pass from the other 13. Shortest chessboard paths can always be ordered as forward
//! steps followed by backward ones, so the two passes give the exact distance (a property test
//! compares them with a brute-force search). A level without any non-empty cell gets
//! [`FAR`] everywhere.

use super::Cell;

/// The clearance of a cell whose level has no non-empty cell.
pub const FAR: u32 = u32::MAX;

/// The 13 neighbour offsets `(dx, dy, dz)` that come before a cell in row-major order.
const BEFORE: [[i32; 3]; 13] = [
    [-1, -1, -1],
    [0, -1, -1],
    [1, -1, -1],
    [-1, 0, -1],
    [0, 0, -1],
    [1, 0, -1],
    [-1, 1, -1],
    [0, 1, -1],
    [1, 1, -1],
    [-1, -1, 0],
    [0, -1, 0],
    [1, -1, 0],
    [-1, 0, 0],
];

/// Writes the clearance of every empty cell of a level of resolution `res` whose cells are
/// `cells` (row-major). Cells of other lengths are left as they are.
pub fn mark(cells: &mut [Cell], res: [u32; 3]) {
    let [rx, ry, rz] = res.map(|r| r as usize);
    if rx.checked_mul(ry).and_then(|n| n.checked_mul(rz)) != Some(cells.len()) {
        return;
    }
    for c in cells.iter_mut().filter(|c| c.count == 0) {
        c.first = FAR;
    }
    let dims = [rx, ry, rz];
    let linear =
        BEFORE.map(|o| o[0] as isize + rx as isize * (o[1] as isize + ry as isize * o[2] as isize));
    let distance = |c: &Cell| if c.count == 0 { c.first } else { 0 };
    let mut relax = |here: [usize; 3], sign: isize| {
        let k = here[0] + rx * (here[1] + ry * here[2]);
        if cells[k].count != 0 {
            return;
        }
        let mut d = cells[k].first;
        // Away from the faces every neighbour exists.
        let z_inside = if sign > 0 {
            here[2] > 0
        } else {
            here[2] + 1 < rz
        };
        if z_inside && here[0] > 0 && here[0] + 1 < rx && here[1] > 0 && here[1] + 1 < ry {
            for o in linear {
                if let Some(n) = k.checked_add_signed(o * sign).and_then(|n| cells.get(n)) {
                    d = d.min(distance(n).saturating_add(1));
                }
            }
            cells[k].first = d;
            return;
        }
        for o in BEFORE {
            let mut at = [0usize; 3];
            let mut inside = true;
            for a in 0..3 {
                match here[a].checked_add_signed(o[a] as isize * sign) {
                    Some(n) if n < dims[a] => at[a] = n,
                    _ => inside = false,
                }
            }
            if inside {
                let near = distance(&cells[at[0] + rx * (at[1] + ry * at[2])]);
                d = d.min(near.saturating_add(1));
            }
        }
        cells[k].first = d;
    };
    for z in 0..rz {
        for y in 0..ry {
            for x in 0..rx {
                relax([x, y, z], 1);
            }
        }
    }
    for z in (0..rz).rev() {
        for y in (0..ry).rev() {
            for x in (0..rx).rev() {
                relax([x, y, z], -1);
            }
        }
    }
}
