//! What an accelerator needs of the primitives it holds: boxes and cell overlap to be built
//! ([`Listing`]), a hit test to be walked ([`Intersector`]).
//!
//! Static triangles and moving (MB) triangles both implement them, so one grid build and one
//! walk serve both, each monomorphized: the static path is exactly the code it was before
//! motion blur existed, and pays nothing for it.

use crate::aabb::Aabb;
use crate::grid::order::Ordered;
use crate::motion::bound::SphereRay;
use crate::motion::{Motion, MotionStats, Stages};
use crate::overlap::{CellBound, TriangleScreen};
use crate::triangle::{Hit, ShearedRay, Triangle};
use glam::Vec3;

/// Primitives a spatial index can list in its cells.
pub trait Listing {
    /// What the cell test needs of one primitive, worked out once for all the cells it is
    /// tested against.
    type Shape;
    /// Whether each primitive is one connected set and its box ([`Listing::bounds`]) its tight
    /// bounding box, so that a level may list it without tests in a range of cells one cell
    /// across on two axes ([`GridLevel::for_each_listed_at`](crate::grid::GridLevel::for_each_listed_at)).
    const CONNECTED: bool = false;
    /// How many there are.
    fn count(&self) -> usize;
    /// The box of primitive `i`, or `None` if no ray can ever hit it (it is then listed nowhere).
    fn bounds(&self, i: u32) -> Option<Aabb>;
    /// Primitive `i`'s box (as [`Listing::bounds`] gives it) and its shape for the cell test, or
    /// `None` if no ray can ever hit it.
    fn shape(&self, i: u32) -> Option<(Aabb, Self::Shape)>;
    /// [`Listing::bounds`] of a primitive a coarser level already listed, so known to be
    /// hittable: the same answer, which may skip that check.
    #[inline]
    fn listed_bounds(&self, i: u32) -> Option<Aabb> {
        self.bounds(i)
    }
    /// [`Listing::shape`] of a primitive a coarser level already listed, so known to be
    /// hittable: the same answer, which may skip that check.
    #[inline]
    fn listed_shape(&self, i: u32) -> Option<(Aabb, Self::Shape)> {
        self.shape(i)
    }
    /// Whether the primitive of `shape` may meet the closed box `centre ± half`; `true` must hold
    /// whenever it does.
    fn overlaps(&self, shape: &Self::Shape, centre: Vec3, half: Vec3) -> bool;
    /// A test of the primitive of `shape` against many boxes, set up once when a level tests it
    /// against more than one cell (a triangle's axes); like [`Listing::overlaps`], `true`
    /// whenever it meets the box. Every box it is given lies within the level's bound (its
    /// centre within the bound's reach, its half-extent at most the bound's), so it may test the
    /// box of the bound's half-extent in its place; this one tests each box itself.
    #[inline]
    fn cell_test<'s>(&'s self, shape: &'s Self::Shape, _cells: CellBound) -> impl CellTest + 's {
        Overlaps {
            listing: self,
            shape,
        }
    }
}

/// A primitive's test against many boxes ([`Listing::cell_test`]).
pub trait CellTest {
    /// Whether the primitive may meet the closed box `centre ± half`: `true` whenever it does.
    fn meets(&self, centre: Vec3, half: Vec3) -> bool;
}

/// [`Listing::overlaps`] of one primitive, as its [`CellTest`].
struct Overlaps<'s, L: Listing + ?Sized> {
    listing: &'s L,
    shape: &'s L::Shape,
}

impl<L: Listing + ?Sized> CellTest for Overlaps<'_, L> {
    #[inline]
    fn meets(&self, centre: Vec3, half: Vec3) -> bool {
        self.listing.overlaps(self.shape, centre, half)
    }
}

impl CellTest for TriangleScreen {
    /// The cell of centre `centre`, whose half-extent is within the screen's bound.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    fn meets(&self, centre: Vec3, _half: Vec3) -> bool {
        TriangleScreen::meets(self, centre)
    }
}

/// The hit test a walk runs on the primitives it finds.
pub trait Intersector {
    /// Whether these primitives may be walked in rest poses ([`Frames`](crate::motion::Frames)):
    /// moving triangles. A framed accelerator tests every primitive of any other kind.
    const FRAMED: bool = false;
    /// Whether testing a primitive again costs about what remembering which were tested does:
    /// an any-hit walk then tests each in every cell that lists it, and a closest-hit walk
    /// remembers only the last four.
    const RETESTS_CHEAP: bool = false;
    /// The hit of the prepared ray with primitive `i`.
    fn intersect(&mut self, ray: &ShearedRay, i: u32) -> Option<Hit>;
    /// [`Intersector::intersect`] of a primitive already known to pass near the ray at its
    /// time (a rest pose's prefilter let it through), so that pre-tests which only bound where
    /// it may be are not worth their cost: the same hit.
    #[inline]
    fn intersect_near(&mut self, ray: &ShearedRay, i: u32) -> Option<Hit> {
        self.intersect(ray, i)
    }
    /// How many there are (for a brute-force loop).
    fn count(&self) -> usize;
}

/// Whether a triangle can ever be hit: finite, with a non-zero normal (see
/// [`ShearedRay::intersect`]).
fn hittable(tri: &Triangle) -> bool {
    tri.is_finite() && tri.normal() != Vec3::ZERO
}

impl Listing for [Triangle] {
    type Shape = Triangle;
    const CONNECTED: bool = true;

    fn count(&self) -> usize {
        self.len()
    }

    #[inline]
    fn bounds(&self, i: u32) -> Option<Aabb> {
        self.get(i as usize).filter(|t| hittable(t))?;
        self.listed_bounds(i)
    }

    #[inline]
    fn shape(&self, i: u32) -> Option<(Aabb, Triangle)> {
        Some((self.bounds(i)?, *self.get(i as usize)?))
    }

    #[inline]
    fn listed_bounds(&self, i: u32) -> Option<Aabb> {
        let tri = self.get(i as usize)?;
        Some(Aabb::new(
            tri.v[0].min(tri.v[1]).min(tri.v[2]),
            tri.v[0].max(tri.v[1]).max(tri.v[2]),
        ))
    }

    #[inline]
    fn listed_shape(&self, i: u32) -> Option<(Aabb, Triangle)> {
        Some((self.listed_bounds(i)?, *self.get(i as usize)?))
    }

    #[inline]
    fn overlaps(&self, tri: &Triangle, centre: Vec3, half: Vec3) -> bool {
        crate::overlap::triangle_box(&tri.v, centre, half)
    }

    #[inline]
    fn cell_test<'s>(&'s self, tri: &'s Triangle, cells: CellBound) -> impl CellTest + 's {
        TriangleScreen::new(&tri.v, &cells)
    }
}

/// Static triangles as an [`Intersector`]: hits are tagged with each triangle's index in the
/// scene, its position in the slice, or for a copy in another order
/// ([`grid::order`](crate::grid::order)) the index the copy keeps for it. One type serves both,
/// so that a kernel carries one instance of each walk over static triangles.
#[derive(Clone, Copy, Debug)]
pub struct Triangles<'a>(Slice<'a>);

/// Which slice [`Triangles`] tests.
#[derive(Clone, Copy, Debug)]
enum Slice<'a> {
    Scene(&'a [Triangle]),
    Copy(Ordered<'a>),
}

impl<'a> Triangles<'a> {
    /// The scene's triangles themselves.
    pub const fn new(triangles: &'a [Triangle]) -> Self {
        Self(Slice::Scene(triangles))
    }

    /// A copy of the scene's triangles in another order ([`Ordered`]): its triangle `k` is the
    /// scene's triangle `index[k]`, and `normals[k]` its [`Triangle::normal`] (for the side a ray
    /// meets it from, without working it out); a copy past the end of either is never hit.
    pub const fn ordered(copy: Ordered<'a>) -> Self {
        Self(Slice::Copy(copy))
    }
}

impl Intersector for Triangles<'_> {
    const RETESTS_CHEAP: bool = true;

    #[inline(always)]
    fn intersect(&mut self, ray: &ShearedRay, i: u32) -> Option<Hit> {
        let k = i as usize;
        // One test for both kinds, so that each walk carries one copy of it.
        let (tri, normal, index) = match self.0 {
            Slice::Scene(triangles) => {
                let tri = triangles.get(k)?;
                (tri, tri.normal(), None)
            }
            Slice::Copy(copy) => (
                copy.triangles.get(k)?,
                *copy.normals.get(k)?,
                Some(copy.index),
            ),
        };
        let hit = ray.intersect_with_normal(tri, normal, i)?;
        match index {
            None => Some(hit),
            Some(index) => Some(Hit {
                index: *index.get(k)?,
                ..hit
            }),
        }
    }

    fn count(&self) -> usize {
        match self.0 {
            Slice::Scene(triangles) => triangles.len(),
            Slice::Copy(copy) => copy.triangles.len(),
        }
    }
}

impl Listing for Motion<'_> {
    type Shape = u32;

    fn count(&self) -> usize {
        self.len()
    }

    fn bounds(&self, i: u32) -> Option<Aabb> {
        Motion::bounds(self, i)
    }

    fn shape(&self, i: u32) -> Option<(Aabb, u32)> {
        Some((Motion::bounds(self, i)?, i))
    }

    fn overlaps(&self, &i: &u32, centre: Vec3, half: Vec3) -> bool {
        self.may_overlap(i, centre, half)
    }
}

/// MB triangles as an [`Intersector`] at each ray's time: hits are tagged `base + i`, so that
/// they follow the static triangles in the scene's order.
#[derive(Debug)]
pub struct MotionQuery<'m, 's> {
    /// The moving geometry.
    pub motion: &'m Motion<'m>,
    /// The index of the first MB triangle in the scene.
    pub base: u32,
    /// The sphere stages to run.
    pub stages: Stages,
    /// Where the stages' counts go.
    pub stats: &'s mut MotionStats,
    /// The last ray prepared for sphere tests: a query meets many MB triangles per ray, and
    /// static scenes prepare none.
    sphere: Option<SphereRay>,
}

impl<'m, 's> MotionQuery<'m, 's> {
    /// The query of `motion`'s MB triangles, tagged from `base`, after the sphere `stages`.
    pub fn new(
        motion: &'m Motion<'m>,
        base: u32,
        stages: Stages,
        stats: &'s mut MotionStats,
    ) -> Self {
        Self {
            motion,
            base,
            stages,
            stats,
            sphere: None,
        }
    }

    #[inline(always)]
    fn sphere_ray(&mut self, ray: &ShearedRay) -> SphereRay {
        let sphere = match self.sphere {
            Some(s) if s.is_for(ray.origin(), ray.dir(), ray.tmin()) => s.with_tmax(ray.tmax()),
            _ => SphereRay::new(ray.origin(), ray.dir(), ray.tmin(), ray.tmax()),
        };
        self.sphere = Some(sphere);
        sphere
    }
}

impl Intersector for MotionQuery<'_, '_> {
    const FRAMED: bool = true;

    #[inline]
    fn intersect(&mut self, ray: &ShearedRay, i: u32) -> Option<Hit> {
        let sphere = self.sphere_ray(ray);
        let tag = self.base.wrapping_add(i);
        self.motion
            .intersect(ray, &sphere, i, tag, self.stages, self.stats)
    }

    /// Without the sphere stages: a primitive near the ray at its time is inside both spheres
    /// nearly always.
    #[inline]
    fn intersect_near(&mut self, ray: &ShearedRay, i: u32) -> Option<Hit> {
        let sphere = self.sphere_ray(ray);
        let tag = self.base.wrapping_add(i);
        self.motion
            .intersect(ray, &sphere, i, tag, Stages::NONE, self.stats)
    }

    fn count(&self) -> usize {
        self.motion.len()
    }
}
