//! Owned storage for moving triangles, shared by the motion tests.

use fuji_kernel::grid::{Cell, GridLevel, GridSizes};
use fuji_kernel::motion::{Motion, MotionTriangle, Span, bound_motion, spans_for};
use fuji_kernel::triangle::Triangle;

/// Grids laid out one after another, as `GridParts` and `TimeSlabs` read them.
#[derive(Debug, Default)]
pub struct Laid {
    pub levels: Vec<GridLevel>,
    pub cells: Vec<Cell>,
    pub refs: Vec<u32>,
    pub ends: Vec<GridSizes>,
}

impl Laid {
    /// Appends one grid's storage.
    pub fn push(&mut self, levels: Vec<GridLevel>, cells: Vec<Cell>, refs: Vec<u32>) {
        self.levels.extend(levels);
        self.cells.extend(cells);
        self.refs.extend(refs);
        self.ends.push(GridSizes {
            levels: self.levels.len(),
            cells: self.cells.len(),
            refs: self.refs.len(),
        });
    }

    /// The four slices' owners.
    pub fn into_parts(self) -> (Vec<GridLevel>, Vec<Cell>, Vec<u32>, Vec<GridSizes>) {
        (self.levels, self.cells, self.refs, self.ends)
    }
}

/// Owned storage for a [`Motion`].
#[derive(Debug, Default)]
pub struct Store {
    pub triangles: Vec<MotionTriangle>,
    pub keys: Vec<Triangle>,
    pub spans: Vec<Span>,
}

impl Store {
    /// One MB triangle per key list.
    pub fn of(key_lists: &[Vec<Triangle>]) -> Self {
        let mut s = Store::default();
        for keys in key_lists {
            let first_key = s.keys.len() as u32;
            let first_span = s.spans.len() as u32;
            let per = spans_for(keys);
            s.keys.extend_from_slice(keys);
            s.spans
                .resize(s.spans.len() + (keys.len() - 1) * per as usize, Span::ZERO);
            let bound = bound_motion(
                &s.keys[first_key as usize..],
                per,
                &mut s.spans[first_span as usize..],
            )
            .expect("finite keys");
            s.triangles.push(MotionTriangle {
                first_key,
                keys: keys.len() as u32,
                first_span,
                spans: per,
                bound,
                material: 0,
                smooth: false,
            });
        }
        s
    }

    /// The kernel's view.
    pub fn motion(&self) -> Motion<'_> {
        Motion::new(&self.triangles, &self.keys, &[], &self.spans).expect("valid")
    }
}
