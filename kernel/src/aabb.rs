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
        // A product by an infinite `inv` would give an infinite bound, or `0 * inf`, where the
        // ray meets the slab at a finite, huge parameter. Such a ray, and an inverted box (the
        // empty one), take the careful path.
        let inverted = !(self.min.cmple(self.max).all());
        if reciprocal_overflows(ray.dir, inv) | inverted {
            return self.clip_divided(ray);
        }
        self.clip_finite(ray, inv)
    }

    /// [`clip_inv`](Self::clip_inv) for a box that is not inverted and a ray none of whose
    /// direction components is too small for its reciprocal: the walk's entry into a level,
    /// whose probe knows that of its ray once for all the levels it enters. A firmware keeps
    /// one copy, for both callers.
    #[cfg_attr(not(target_os = "none"), inline(always))]
    #[cfg_attr(target_os = "none", inline(never))]
    pub(crate) fn clip_finite(&self, ray: &Ray, inv: Vec3) -> Option<(f32, f32)> {
        // Axis by axis in named components: a loop over indices compiles to a jump table per
        // component, which made this the walk's costliest step.
        let (o, d) = (ray.origin, ray.dir);
        let (lo, hi) = (ray.tmin, ray.tmax);
        // Of a box that is not inverted, the bound met first is the smaller one: one
        // instruction each, where choosing by the direction's sign takes several.
        let order = |a: f32, b: f32| if a <= b { (a, b) } else { (b, a) };
        let per = |inv: f32| move |x: f32| x * inv;
        let (lo, hi) = slab(lo, hi, o.x, d.x, per(inv.x), order, self.min.x, self.max.x)?;
        let (lo, hi) = slab(lo, hi, o.y, d.y, per(inv.y), order, self.min.y, self.max.y)?;
        let (lo, hi) = slab(lo, hi, o.z, d.z, per(inv.z), order, self.min.z, self.max.z)?;
        (lo <= hi).then_some((lo, hi))
    }

    /// [`clip_inv`](Self::clip_inv) of a ray with a direction component too small for its
    /// reciprocal, or of an inverted box: each such bound divided by the direction (never NaN,
    /// the divisor not being zero), where the product by `1 / d` would be the same bits
    /// otherwise, and the bound met first chosen by the direction's sign, so that a NaN bound
    /// stays on its own side and an inverted box is met by nothing.
    #[cold]
    #[inline(never)]
    fn clip_divided(&self, ray: &Ray) -> Option<(f32, f32)> {
        let (mut lo, mut hi) = (ray.tmin, ray.tmax);
        // A loop over the axes: this path is rare, and a firmware keeps it small.
        for a in 0..3 {
            let d = ray.dir[a];
            let inv = 1.0 / d;
            let per = move |x: f32| if inv.is_infinite() { x / d } else { x * inv };
            let by_sign = move |p: f32, q: f32| if d > 0.0 { (p, q) } else { (q, p) };
            (lo, hi) = slab(
                lo,
                hi,
                ray.origin[a],
                d,
                per,
                by_sign,
                self.min[a],
                self.max[a],
            )?;
        }
        (lo <= hi).then_some((lo, hi))
    }
}

/// Whether a component of `dir` is too small for its reciprocal (below `2^-128`, not zero):
/// `d * inv`, with `inv = 1 / d`, is within an ulp of 1 for any other non-zero `d`, NaN for a
/// zero one, and infinite for such a one.
#[inline(always)]
pub(crate) fn reciprocal_overflows(dir: Vec3, inv: Vec3) -> bool {
    let over = |d: f32, inv: f32| d * inv > 2.0;
    over(dir.x, inv.x) | over(dir.y, inv.y) | over(dir.z, inv.z)
}

/// The interval `(lo, hi)` narrowed to where a ray with origin coordinate `o` and direction `d`
/// lies within `[min, max]` on one axis, `per(x)` being `x / d` and `order` putting the two
/// bounds in the order the ray meets them; `None` for a ray parallel to the slab outside it.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn slab(
    lo: f32,
    hi: f32,
    o: f32,
    d: f32,
    per: impl Fn(f32) -> f32,
    order: impl Fn(f32, f32) -> (f32, f32),
    min: f32,
    max: f32,
) -> Option<(f32, f32)> {
    if d == 0.0 {
        return (o >= min && o <= max).then_some((lo, hi));
    }
    let (near, far) = order(per(min - o), per(max - o));
    // A NaN slab bound (from a non-finite origin or box) narrows nothing, as `f32::max`/`min`
    // would have it; a NaN in the ray's own interval stays and makes the interval empty. Plain
    // comparisons, one instruction each, where those two are several.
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
    }

    #[test]
    fn clip_with_a_direction_too_small_for_its_reciprocal() {
        // `1 / 1e-45` is infinite: multiplied by it, the bound of the plane the origin lies on
        // would be `0 * inf`, NaN, and every other bound infinite.
        let at = |x: f32, dx: f32| Ray::new(Vec3::new(x, 0.5, -2.0), Vec3::new(dx, 0.0, 1.0));
        // On a face, moving into the slab: within it from the start.
        assert_eq!(unit().clip(&at(0.0, 1e-45)), Some((2.0, 3.0)));
        assert_eq!(unit().clip(&at(1.0, -1e-45)), Some((2.0, 3.0)));
        // On a face, moving out: it leaves at 0, before the other slabs let it in.
        assert_eq!(unit().clip(&at(0.0, -1e-45)), None);
        assert_eq!(unit().clip(&at(1.0, 1e-45)), None);
        // Inside the slab: infinite bounds narrow nothing.
        assert_eq!(unit().clip(&at(0.5, 1e-45)), Some((2.0, 3.0)));
        // Off the slab, moving away: never enters.
        assert_eq!(unit().clip(&at(1.5, 1e-45)), None);
        // Moving so slowly it crosses the slab at a finite but huge parameter.
        let slow = Ray::new(Vec3::new(-0.5, 0.5, 0.5), Vec3::new(2e-39, 0.0, 0.0));
        let (t0, t1) = unit().clip(&slow).unwrap();
        assert_eq!((t0, t1), (0.5 / 2e-39, 1.5 / 2e-39));
    }

    #[test]
    fn clip_of_the_empty_box_is_empty() {
        for dir in [Vec3::X, -Vec3::ONE, Vec3::new(0.3, -0.2, 0.9)] {
            let r = Ray::new(Vec3::splat(0.5), dir);
            assert_eq!(Aabb::EMPTY.clip(&r), None, "{dir}");
        }
    }

    #[test]
    fn flat_box() {
        let flat = Aabb::new(Vec3::ZERO, Vec3::new(1.0, 0.0, 1.0));
        let r = Ray::new(Vec3::new(0.5, 1.0, 0.5), -Vec3::Y);
        assert_eq!(flat.clip(&r), Some((1.0, 1.0)));
    }
}
