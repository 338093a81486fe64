//! Axis-aligned bounding boxes and the slab test.

use crate::ray::Ray;
use glam::Vec3;

/// An axis-aligned box `[min, max]`. The empty box has `min > max` on every axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// The lower corner.
    pub min: Vec3,
    /// The upper corner.
    pub max: Vec3,
}

impl Aabb {
    /// The empty box: growing it by a point gives that point.
    pub const EMPTY: Self = Self {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };

    /// The box of the given corners.
    pub const fn new(min: Vec3, max: Vec3) -> Self {
        Self { min, max }
    }

    /// The smallest box that holds `self` and `p`.
    pub fn grow(self, p: Vec3) -> Self {
        Self {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }

    /// The smallest box that holds both boxes.
    pub fn union(self, other: Self) -> Self {
        Self {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// Whether the box holds no point.
    pub fn is_empty(&self) -> bool {
        !(self.min.x <= self.max.x && self.min.y <= self.max.y && self.min.z <= self.max.z)
    }

    /// The extent on each axis (negative for the empty box).
    pub fn extent(&self) -> Vec3 {
        self.max - self.min
    }

    /// Whether `p` lies in the closed box.
    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    /// The parametric interval of `ray` inside the closed box, clipped to the ray's own interval,
    /// or `None` if they do not meet.
    ///
    /// Zero direction components are handled: `1/0 = inf`, and the `0 * inf = NaN` that arises
    /// when the origin lies on a slab plane is discarded by the NaN-ignoring `min`/`max`.
    pub fn clip(&self, ray: &Ray) -> Option<(f32, f32)> {
        let inv = Vec3::ONE / ray.dir;
        let t0 = (self.min - ray.origin) * inv;
        let t1 = (self.max - ray.origin) * inv;
        let mut lo = ray.tmin;
        let mut hi = ray.tmax;
        for axis in 0..3 {
            let (a, b) = (t0[axis], t1[axis]);
            let (near, far) = if a <= b { (a, b) } else { (b, a) };
            // `f32::max` returns the other operand when one is NaN.
            lo = lo.max(near);
            hi = hi.min(far);
        }
        (lo <= hi).then_some((lo, hi))
    }
}
