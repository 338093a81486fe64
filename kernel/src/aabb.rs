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
    /// An axis on which the direction is zero constrains nothing when the origin lies within the
    /// slab (boundary included) and excludes everything otherwise; this avoids the `0 * inf = NaN`
    /// that the division would give for an origin on a slab plane. A ray whose interval holds a
    /// NaN meets nothing (as the triangle test has it).
    pub fn clip(&self, ray: &Ray) -> Option<(f32, f32)> {
        self.clip_inv(ray, Vec3::ONE / ray.dir)
    }

    /// [`clip`](Self::clip) with `1 / ray.dir` given: the same bits, for a ray clipped to many
    /// boxes.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline(never))]
    pub fn clip_inv(&self, ray: &Ray, inv: Vec3) -> Option<(f32, f32)> {
        // Axis by axis in named components: a loop over indices compiles to a jump table per
        // component, which made this the walk's costliest step.
        let (o, d) = (ray.origin, ray.dir);
        let (lo, hi) = (ray.tmin, ray.tmax);
        let (lo, hi) = slab(lo, hi, o.x, d.x, inv.x, self.min.x, self.max.x)?;
        let (lo, hi) = slab(lo, hi, o.y, d.y, inv.y, self.min.y, self.max.y)?;
        let (lo, hi) = slab(lo, hi, o.z, d.z, inv.z, self.min.z, self.max.z)?;
        (lo <= hi).then_some((lo, hi))
    }
}

/// The interval `(lo, hi)` narrowed to where a ray with origin coordinate `o`, direction `d` and
/// `inv = 1 / d` lies within `[min, max]` on one axis; `None` for a ray parallel to the slab
/// outside it.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn slab(lo: f32, hi: f32, o: f32, d: f32, inv: f32, min: f32, max: f32) -> Option<(f32, f32)> {
    if d == 0.0 {
        return (o >= min && o <= max).then_some((lo, hi));
    }
    let (a, b) = ((min - o) * inv, (max - o) * inv);
    let (near, far) = if a <= b { (a, b) } else { (b, a) };
    // A NaN slab bound (`0 * inf`, from a direction too small for its reciprocal) narrows
    // nothing, as `f32::max`/`min` would have it; a NaN in the ray's own interval stays and
    // makes the interval empty. Plain comparisons, one instruction each, where those two are
    // several.
    let lo = if near > lo { near } else { lo };
    let hi = if far < hi { far } else { hi };
    Some((lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit() -> Aabb {
        Aabb::new(Vec3::ZERO, Vec3::ONE)
    }

    #[test]
    fn grow_and_union() {
        assert!(Aabb::EMPTY.is_empty());
        let b = Aabb::EMPTY.grow(Vec3::new(1.0, 2.0, 3.0));
        assert_eq!(
            b,
            Aabb::new(Vec3::new(1.0, 2.0, 3.0), Vec3::new(1.0, 2.0, 3.0))
        );
        assert!(!b.is_empty());
        assert_eq!(Aabb::EMPTY.union(unit()), unit());
        assert!(unit().contains(Vec3::splat(0.5)) && !unit().contains(Vec3::splat(1.5)));
    }

    #[test]
    fn clip_through_and_past() {
        let r = Ray::new(Vec3::new(-1.0, 0.5, 0.5), Vec3::X);
        assert_eq!(unit().clip(&r), Some((1.0, 2.0)));
        let away = Ray::new(Vec3::new(-1.0, 0.5, 0.5), -Vec3::X);
        assert_eq!(unit().clip(&away), None);
        let short = r.with_interval(0.0, 0.5);
        assert_eq!(unit().clip(&short), None);
        let inside = Ray::new(Vec3::splat(0.5), Vec3::Y);
        assert_eq!(unit().clip(&inside), Some((0.0, 0.5)));
    }

    #[test]
    fn clip_with_zero_direction_components() {
        // Parallel to two slabs, inside them.
        let r = Ray::new(Vec3::new(0.5, 0.5, -2.0), Vec3::Z);
        assert_eq!(unit().clip(&r), Some((2.0, 3.0)));
        // Parallel, outside a slab: never enters.
        let r = Ray::new(Vec3::new(1.5, 0.5, -2.0), Vec3::Z);
        assert_eq!(unit().clip(&r), None);
        // Parallel and exactly on a face plane: 0 * inf = NaN must not poison the interval.
        let r = Ray::new(Vec3::new(1.0, 0.5, -2.0), Vec3::Z);
        assert_eq!(unit().clip(&r), Some((2.0, 3.0)));
        let r = Ray::new(Vec3::new(0.0, 0.0, -2.0), Vec3::Z);
        assert_eq!(unit().clip(&r), Some((2.0, 3.0)));
    }

    #[test]
    fn clip_of_a_nan_interval_is_empty() {
        let r = Ray::new(Vec3::new(-1.0, 0.5, 0.5), Vec3::X);
        assert_eq!(unit().clip(&r.with_interval(f32::NAN, 5.0)), None);
        assert_eq!(unit().clip(&r.with_interval(0.0, f32::NAN)), None);
        // A direction too small for its reciprocal: infinite slab bounds narrow nothing.
        let tiny = Ray::new(Vec3::new(0.5, 0.5, -2.0), Vec3::new(1e-45, 0.0, 1.0));
        assert_eq!(unit().clip(&tiny), Some((2.0, 3.0)));
    }

    #[test]
    fn flat_box() {
        let flat = Aabb::new(Vec3::ZERO, Vec3::new(1.0, 0.0, 1.0));
        let r = Ray::new(Vec3::new(0.5, 1.0, 0.5), -Vec3::Y);
        assert_eq!(flat.clip(&r), Some((1.0, 1.0)));
    }
}
