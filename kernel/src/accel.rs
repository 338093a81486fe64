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

/// What one ray walks: a grid, or every primitive.
enum Walk<'a> {
    Brute,
    Grid(Grid<'a>),
}

impl<'a> Accel<'a> {
    /// The structure that serves a ray of frame time `time`: slabs give the grid of the time's
    /// slab, or brute force for a time outside them.
    #[inline]
    fn walk_at(&self, time: f32) -> Walk<'a> {
        match self {
            Accel::Brute => Walk::Brute,
            Accel::Grid(grid) => Walk::Grid(*grid),
            Accel::Slabs(slabs) => slabs.at(time).map_or(Walk::Brute, Walk::Grid),
        }
    }

    /// The closest hit of `ray` among `triangles`.
    pub fn closest_hit(&self, triangles: &[Triangle], ray: &Ray) -> Option<Hit> {
        match self.walk_at(ray.time) {
            Walk::Brute => brute::closest_hit(triangles, ray),
            Walk::Grid(grid) => grid.closest_hit(triangles, ray),
        }
    }

    /// Whether `ray` hits anything among `triangles`.
    pub fn any_hit(&self, triangles: &[Triangle], ray: &Ray) -> bool {
        match self.walk_at(ray.time) {
            Walk::Brute => brute::any_hit(triangles, ray),
            Walk::Grid(grid) => grid.any_hit(triangles, ray),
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
        match self.walk_at(ray.time) {
            Walk::Brute => brute::closest_with(prims, ray, best),
            Walk::Grid(grid) => grid.closest_with(prims, ray, best),
        }
    }

    /// Whether `ray` hits any of the primitives behind `prims`.
    pub fn any_with<I: Intersector>(&self, prims: &mut I, ray: &Ray) -> bool {
        match self.walk_at(ray.time) {
            Walk::Brute => brute::any_with(prims, ray),
            Walk::Grid(grid) => grid.any_with(prims, ray),
        }
    }
}
