//! Owned storage for moving triangles, shared by the motion tests.

use fuji_kernel::accel::Accel;
use fuji_kernel::grid::{Cell, GridLevel, GridSizes};
use fuji_kernel::motion::{
    Motion, MotionStats, MotionTriangle, STORED, Span, Sphere, Stages, bound_motion, posed_key,
    spans_for,
};
use fuji_kernel::primitives::MotionQuery;
use fuji_kernel::ray::Ray;
use fuji_kernel::transform::Transform;
use fuji_kernel::triangle::Triangle;
use proptest::prelude::*;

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
    pub poses: Vec<Transform>,
    pub rest: Vec<Triangle>,
}

impl Store {
    /// One MB triangle per key list.
    pub fn of(key_lists: &[Vec<Triangle>]) -> Self {
        let mut s = Store::default();
        for keys in key_lists {
            s.push(keys);
        }
        s
    }

    /// Appends one MB triangle of stored `keys`.
    pub fn push(&mut self, keys: &[Triangle]) {
        let first_key = self.keys.len() as u32;
        let (first_span, per, bound) = self.bound(keys, true);
        self.keys.extend_from_slice(keys);
        self.triangles.push(MotionTriangle {
            first_key,
            keys: keys.len() as u32,
            rest: STORED,
            first_normal: 0,
            first_span,
            spans: per,
            bound,
            material: 0,
            smooth: false,
        });
    }

    /// Appends one posed MB triangle per triangle of `rest` under `poses`, with its spans or,
    /// without `spans`, its whole sphere in their stead.
    pub fn push_posed(&mut self, rest: &[Triangle], poses: &[Transform], spans: bool) {
        let first_key = self.poses.len() as u32;
        self.poses.extend_from_slice(poses);
        for t in rest {
            let keys: Vec<Triangle> = poses.iter().map(|p| posed_key(p, t)).collect();
            let (first_span, per, bound) = self.bound(&keys, spans);
            self.triangles.push(MotionTriangle {
                first_key,
                keys: keys.len() as u32,
                rest: self.rest.len() as u32,
                first_normal: 0,
                first_span,
                spans: if spans { per } else { 0 },
                bound,
                material: 0,
                smooth: false,
            });
            self.rest.push(*t);
        }
    }

    /// Bounds `keys`, keeping the spans if `keep`: where they start, how many per segment, and
    /// the whole sphere.
    fn bound(&mut self, keys: &[Triangle], keep: bool) -> (u32, u32, Sphere) {
        let first_span = self.spans.len() as u32;
        let per = spans_for(keys);
        let mut spans = vec![Span::ZERO; (keys.len() - 1) * per as usize];
        let bound = bound_motion(keys, per, &mut spans).expect("finite keys");
        if keep {
            self.spans.extend(spans);
        }
        (first_span, per, bound)
    }

    /// The kernel's view.
    pub fn motion(&self) -> Motion<'_> {
        Motion::with_poses(
            &self.triangles,
            &self.keys,
            &[],
            &self.spans,
            &self.poses,
            &self.rest,
        )
        .expect("valid")
    }
}

/// `accel` over `motion` gives the oracle's closest hit for `ray` (every triangle built at the
/// ray's time) and its any-hit answer, with every sphere stage.
pub fn equals_oracle(accel: &Accel, motion: &Motion, ray: &Ray) -> Result<(), TestCaseError> {
    let expected = motion.brute_closest(ray, 0);
    let mut stats = MotionStats::default();
    let mut q = MotionQuery::new(motion, 0, Stages::ALL, &mut stats);
    prop_assert_eq!(accel.closest_with(&mut q, ray, None), expected);
    prop_assert_eq!(accel.any_with(&mut q, ray), expected.is_some());
    Ok(())
}
