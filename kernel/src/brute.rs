//! Brute-force closest-hit and any-hit queries: every triangle is tested.
//!
//! This is the oracle that every accelerator is checked against, bit for bit, and it stays.

use crate::primitives::{Intersector, Triangles};
use crate::ray::Ray;
use crate::triangle::{Hit, ShearedRay, Triangle};

/// The closest hit of `ray` among `triangles` under [`Hit::is_closer_than`], or `None`.
pub fn closest_hit(triangles: &[Triangle], ray: &Ray) -> Option<Hit> {
    closest_with(&mut Triangles::new(triangles), ray, None)
}

/// Whether `ray` hits any of `triangles` inside its interval.
pub fn any_hit(triangles: &[Triangle], ray: &Ray) -> bool {
    any_with(&mut Triangles::new(triangles), ray)
}

/// The closest hit of `ray` among all the primitives behind `prims` if it beats `best`;
/// otherwise `best`.
pub fn closest_with<I: Intersector>(prims: &mut I, ray: &Ray, best: Option<Hit>) -> Option<Hit> {
    let mut sheared = ShearedRay::beyond(ray, best);
    let mut best = best;
    for i in 0..u32::try_from(prims.count()).unwrap_or(u32::MAX) {
        // A hit at exactly the current best `t` with a lower index must still win, so the
        // interval is not shrunk below the best `t` (`with_tmax` is open at `tmax`): shrink it
        // to the next float above instead.
        if let Some(hit) = prims.intersect(&sheared, i) {
            if best.is_none_or(|b| hit.is_closer_than(&b)) {
                best = Some(hit);
                sheared = sheared.with_tmax(libm::nextafterf(hit.t, f32::INFINITY));
            }
        }
    }
    best
}

/// Whether `ray` hits any of the primitives behind `prims`.
pub fn any_with<I: Intersector>(prims: &mut I, ray: &Ray) -> bool {
    let sheared = ShearedRay::new(ray);
    (0..u32::try_from(prims.count()).unwrap_or(u32::MAX))
        .any(|i| prims.intersect(&sheared, i).is_some())
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn next_up_steps_one_ulp() {
        // What shrinking the interval past a hit relies on.
        let next_up = |x: f32| libm::nextafterf(x, f32::INFINITY);
        assert_eq!(next_up(1.0), 1.0 + f32::EPSILON);
        assert_eq!(next_up(-1.0), -1.0 + f32::EPSILON / 2.0);
        assert_eq!(next_up(0.0), f32::from_bits(1));
        assert_eq!(next_up(-0.0), f32::from_bits(1));
        assert_eq!(next_up(f32::INFINITY), f32::INFINITY);
        assert_eq!(next_up(f32::MAX), f32::INFINITY);
    }

    #[test]
    fn equal_t_prefers_lower_index() {
        let tri = Triangle::new(
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        );
        let ray = Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z);
        let tris = [tri, tri, tri];
        let first = closest_hit(&tris, &ray).unwrap();
        assert_eq!(first.index, 0);
        let second = Hit { index: 1, ..first };
        assert!(first.is_closer_than(&second) && !second.is_closer_than(&first));
        // A strictly smaller t wins whatever the index.
        let later = Hit {
            t: libm::nextafterf(first.t, f32::INFINITY),
            ..first
        };
        assert!(second.is_closer_than(&later));
    }
}
