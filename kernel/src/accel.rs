//! The choice of acceleration structure behind the closest-hit and any-hit queries.
//!
//! A tagged union rather than a trait object: the kernel has no allocator, and every variant must
//! return exactly what [`brute`] returns.

use crate::brute;
use crate::grid::{Grid, TimeSlabs};
use crate::primitives::Intersector;
use crate::ray::Ray;
use crate::triangle::{Hit, Triangle};

/// An acceleration structure over a scene's triangle slice.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[non_exhaustive]
pub enum Accel<'a> {
    /// Test every triangle.
    #[default]
    Brute,
    /// Walk the Fuji grid built over the same triangles.
    Grid(Grid<'a>),
    /// Walk the grid of the ray's slab of time, each built over the same moving triangles seen
    /// through its slab.
    Slabs(TimeSlabs<'a>),
}

impl Accel<'_> {
    /// The closest hit of `ray` among `triangles`.
    pub fn closest_hit(&self, triangles: &[Triangle], ray: &Ray) -> Option<Hit> {
        match self {
            Accel::Brute => brute::closest_hit(triangles, ray),
            Accel::Grid(grid) => grid.closest_hit(triangles, ray),
            Accel::Slabs(slabs) => match slabs.at(ray.time) {
                Some(grid) => grid.closest_hit(triangles, ray),
                None => brute::closest_hit(triangles, ray),
            },
        }
    }

    /// Whether `ray` hits anything among `triangles`.
    pub fn any_hit(&self, triangles: &[Triangle], ray: &Ray) -> bool {
        match self {
            Accel::Brute => brute::any_hit(triangles, ray),
            Accel::Grid(grid) => grid.any_hit(triangles, ray),
            Accel::Slabs(slabs) => match slabs.at(ray.time) {
                Some(grid) => grid.any_hit(triangles, ray),
                None => brute::any_hit(triangles, ray),
            },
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
            Accel::Brute => brute::closest_with(prims, ray, best),
            Accel::Grid(grid) => grid.closest_with(prims, ray, best),
            Accel::Slabs(slabs) => match slabs.at(ray.time) {
                Some(grid) => grid.closest_with(prims, ray, best),
                None => brute::closest_with(prims, ray, best),
            },
        }
    }

    /// Whether `ray` hits any of the primitives behind `prims`.
    pub fn any_with<I: Intersector>(&self, prims: &mut I, ray: &Ray) -> bool {
        match self {
            Accel::Brute => brute::any_with(prims, ray),
            Accel::Grid(grid) => grid.any_with(prims, ray),
            Accel::Slabs(slabs) => match slabs.at(ray.time) {
                Some(grid) => grid.any_with(prims, ray),
                None => brute::any_with(prims, ray),
            },
        }
    }
}
