//! The choice of acceleration structure behind the closest-hit and any-hit queries.
//!
//! A tagged union rather than a trait object: the kernel has no allocator, and every variant must
//! return exactly what [`brute`] returns.

use crate::brute;
use crate::grid::{Grid, OrderedGrid, TimeSlabs};
use crate::motion::Frames;
use crate::primitives::{Intersector, Triangles};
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
    /// Walk the Fuji grid built over a copy of the triangles in the order a walk meets them
    /// ([`crate::grid::order`]). It serves [`Accel::closest_hit`] and [`Accel::any_hit`] of the
    /// triangles it copies; other primitives are tested one by one.
    Ordered(OrderedGrid<'a>),
    /// Walk the grid of the ray's slab of time, each built over the same moving triangles seen
    /// through its slab.
    Slabs(TimeSlabs<'a>),
    /// Walk the rest-pose grid of each moving object that has one ([`Frames`]), then the
    /// grids of the other moving triangles.
    Framed(Framed<'a>),
}

/// Moving objects walked in their rest poses, and the world-space grids of the other moving
/// triangles (built over all of them, the framed ones listed nowhere).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Framed<'a> {
    /// The objects with a rest pose.
    pub frames: Frames<'a>,
    /// The other moving triangles.
    pub rest: Rest<'a>,
}

/// What serves the moving triangles that have no rest pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rest<'a> {
    /// There are none.
    Nothing,
    /// One grid.
    Grid(Grid<'a>),
    /// One grid per slab of time.
    Slabs(TimeSlabs<'a>),
}

/// What one ray walks: a grid, or every primitive.
enum Walk<'a> {
    Brute,
    Grid(Grid<'a>),
    Nothing,
}

impl<'a> Accel<'a> {
    /// The structure that serves a ray of frame time `time` among primitives `I`: slabs give
    /// the grid of the time's slab, or brute force for a time outside them. Rest poses serve only
    /// primitives that say they may be framed ([`Intersector::FRAMED`]), in a kernel with
    /// motion blur; for others a framed accelerator tests every primitive.
    #[inline]
    fn walk_at<I: Intersector>(&self, time: f32) -> Walk<'a> {
        match self {
            Accel::Brute => Walk::Brute,
            Accel::Grid(grid) => Walk::Grid(*grid),
            Accel::Ordered(_) => Walk::Brute,
            Accel::Slabs(slabs) => slabs.at(time).map_or(Walk::Brute, Walk::Grid),
            Accel::Framed(_) if !Self::framed::<I>() => Walk::Brute,
            Accel::Framed(framed) => match framed.rest {
                Rest::Nothing => Walk::Nothing,
                Rest::Grid(grid) => Walk::Grid(grid),
                Rest::Slabs(slabs) => slabs.at(time).map_or(Walk::Brute, Walk::Grid),
            },
        }
    }

    /// Whether rest poses serve primitives `I` (a constant: the frames' code is left out of
    /// every other query, and of kernels without motion blur).
    #[inline]
    const fn framed<I: Intersector>() -> bool {
        I::FRAMED && cfg!(feature = "motion")
    }

    /// The frames walked before the rest, if any.
    #[inline]
    fn frames<I: Intersector>(&self) -> Option<&Frames<'a>> {
        match self {
            Accel::Framed(framed) if Self::framed::<I>() => Some(&framed.frames),
            _ => None,
        }
    }

    /// The closest hit of `ray` among `triangles`. An ordered grid answers from its own copy of them.
    pub fn closest_hit(&self, triangles: &[Triangle], ray: &Ray) -> Option<Hit> {
        match self {
            Accel::Ordered(ordered) => ordered.closest_hit(ray),
            _ => self.closest_with(&mut Triangles::new(triangles), ray, None),
        }
    }

    /// Whether `ray` hits anything among `triangles`. An ordered grid answers from its own copy
    /// of them.
    pub fn any_hit(&self, triangles: &[Triangle], ray: &Ray) -> bool {
        match self {
            Accel::Ordered(ordered) => ordered.any_hit(ray),
            _ => self.any_with(&mut Triangles::new(triangles), ray),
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
        let best = match self.frames::<I>() {
            Some(frames) => frames.closest_with(prims, ray, best),
            None => best,
        };
        match self.walk_at::<I>(ray.time) {
            Walk::Brute => brute::closest_with(prims, ray, best),
            Walk::Grid(grid) => grid.closest_with(prims, ray, best),
            Walk::Nothing => best,
        }
    }

    /// Whether `ray` hits any of the primitives behind `prims`.
    pub fn any_with<I: Intersector>(&self, prims: &mut I, ray: &Ray) -> bool {
        if self
            .frames::<I>()
            .is_some_and(|frames| frames.any_with(prims, ray))
        {
            return true;
        }
        match self.walk_at::<I>(ray.time) {
            Walk::Brute => brute::any_with(prims, ray),
            Walk::Grid(grid) => grid.any_with(prims, ray),
            Walk::Nothing => false,
        }
    }
}
