//! The choice of acceleration structure behind the closest-hit and any-hit queries.
//!
//! A tagged union rather than a trait object: the kernel has no allocator, and every variant must
//! return exactly what [`brute`] returns.

use crate::brute;
use crate::grid::Grid;
use crate::primitives::Intersector;
use crate::ray::Ray;
use crate::triangle::{Hit, ShearedRay, Triangle};

/// An acceleration structure over a scene's triangle slice.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[non_exhaustive]
pub enum Accel<'a> {
    /// Test every triangle.
    #[default]
    Brute,
    /// Walk the Fuji grid built over the same triangles.
    Grid(Grid<'a>),
}

impl Accel<'_> {
    /// The closest hit of `ray` among `triangles`.
    pub fn closest_hit(&self, triangles: &[Triangle], ray: &Ray) -> Option<Hit> {
        match self {
            Accel::Brute => brute::closest_hit(triangles, ray),
            Accel::Grid(grid) => grid.closest_hit(triangles, ray),
        }
    }

    /// Whether `ray` hits anything among `triangles`.
    pub fn any_hit(&self, triangles: &[Triangle], ray: &Ray) -> bool {
        match self {
            Accel::Brute => brute::any_hit(triangles, ray),
            Accel::Grid(grid) => grid.any_hit(triangles, ray),
        }
    }

    /// The closest hit of `ray` among the primitives behind `prims` (those the accelerator was
    /// built over) if it beats `best`; otherwise `best`.
    pub fn closest_with<I: Intersector>(
        &self,
        prims: &mut I,
        ray: &Ray,
        best: Option<Hit>,
    ) -> Option<Hit> {
        match self {
            Accel::Brute => {
                let mut sheared = ShearedRay::beyond(ray, best);
                let mut best = best;
                for i in 0..u32::try_from(prims.count()).unwrap_or(u32::MAX) {
                    if let Some(hit) = prims.intersect(&sheared, i) {
                        if best.is_none_or(|b| hit.is_closer_than(&b)) {
                            best = Some(hit);
                            sheared = sheared.with_tmax(brute::next_up(hit.t));
                        }
                    }
                }
                best
            }
            Accel::Grid(grid) => grid.closest_with(prims, ray, best),
        }
    }

    /// Whether `ray` hits any of the primitives behind `prims`.
    pub fn any_with<I: Intersector>(&self, prims: &mut I, ray: &Ray) -> bool {
        match self {
            Accel::Brute => {
                let sheared = ShearedRay::new(ray);
                (0..u32::try_from(prims.count()).unwrap_or(u32::MAX))
                    .any(|i| prims.intersect(&sheared, i).is_some())
            }
            Accel::Grid(grid) => grid.any_with(prims, ray),
        }
    }
}
