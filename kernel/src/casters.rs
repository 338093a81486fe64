//! Shadow casters: for a light, the static triangles that can block a shadow ray toward it.
//!
//! Shadow rays cull: a triangle met from behind (`normal . dir >= 0`) is a miss. A shadow ray
//! starts at `o` and heads for a point `P` of the light (its centre, or a point of a ball); where
//! it meets a triangle, at `h`, its direction is a positive multiple of `P - h`. So it meets the
//! triangle from behind exactly when the triangle's plane faces `P` from `h`. A triangle whose
//! plane faces every point of the light from every point of it can block none of the light's
//! shadow rays: the lit side of a closed mesh, a floor under a lamp. Left out of a grid of their
//! own, they cost the light's shadow rays neither a test nor a cell, and any-hit is a yes or no,
//! so the grid of the others gives every such ray the answer all the triangles give.
//!
//! What "faces" must mean for that to hold in floating point, with `n` the triangle's `f32`
//! normal (the bits the test reads), `L` and `R` the light's centre and a bound on how far its
//! points lie from it, and `D` and `M` bounds on the distance from `L` to any origin and on every
//! coordinate's magnitude ([`Casting::new`]):
//!
//! - The stored direction `fl(P - o)` leads to a point `Q` within `2^-24 D` of `P`, and the test
//!   may report a hit up to a few units in the last place of `D + M` outside the triangle or past
//!   `Q`. Within such distances of the triangle, `n . (Q - h) > 0` still holds if
//!   `n . (L - v) > |n| (R + s)` at each vertex `v` (the expression is linear over the triangle),
//!   with a slack `s = 2^-14 (D + M)`, about a thousand times those roundings.
//! - The `f32` dot product the test computes errs by at most `3 * 2^-24 |n| |dir|`, far below
//!   that margin, so it is not negative: the test culls.
//! - A triangle near a point of the light never passes the margin, so a hit rounded past `Q`,
//!   where the direction would turn round, cannot concern a triangle left out.
//!
//! The margin is checked in `f64` from the `f32` inputs, exactly enough at that scale. A ray
//! that starts outside the origins' box the bound was worked out for is answered from all the
//! triangles instead ([`LightCasters::blocks`]).

use crate::aabb::Aabb;
use crate::accel::Accel;
use crate::light::Light;
use crate::ray::Ray;
use crate::triangle::Triangle;
use glam::DVec3;

/// The most lights of a scene that may have casters of their own ([`crate::scene::Scene`] holds
/// them by value).
pub const MAX_LIGHTS: usize = 4;

/// The slack of the margin as a share of the distances and coordinates involved.
const SLACK: f64 = 1.0 / 16_384.0;

/// The bound a light's casters are chosen by: which triangles can block its shadow rays from
/// origins in a box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Casting {
    centre: DVec3,
    /// How far past the centre the light's points lie, with the slack added.
    margin: f64,
}

impl Casting {
    /// The bound for shadow rays toward `light` from origins in `origins`; `None` for an empty or
    /// non-finite box, or a light with a non-finite place or radius.
    pub fn new(light: &Light, origins: &Aabb) -> Option<Self> {
        if origins.is_empty()
            || !origins.min.is_finite()
            || !origins.max.is_finite()
            || !light.position.is_finite()
            || !light.radius.is_finite()
        {
            return None;
        }
        let centre = light.position.as_dvec3();
        let (lo, hi) = (origins.min.as_dvec3(), origins.max.as_dvec3());
        let far = (centre - lo).abs().max((hi - centre).abs()).length();
        // A ball's points lie on its disc or sphere, a few roundings of the radius and of the
        // centre's coordinates out; the slack covers the latter.
        let radius = if light.is_point() {
            0.0
        } else {
            f64::from(light.radius) * (1.0 + 1.0 / 256.0)
        };
        let magnitude = lo.abs().max(hi.abs()).max(centre.abs()).max_element();
        let reach = far + radius;
        Some(Self {
            centre,
            margin: radius + SLACK * (reach + magnitude),
        })
    }

    /// Whether `tri` can block a shadow ray toward the light: unless its plane faces every point
    /// of the light from each of its vertices by the margin. A triangle no test can hit (no
    /// normal, a non-finite vertex) blocks nothing.
    pub fn can_block(&self, tri: &Triangle) -> bool {
        let n = tri.normal();
        if !tri.is_finite() || !n.is_finite() || n == glam::Vec3::ZERO {
            return false;
        }
        let n = n.as_dvec3();
        let limit = n.length() * self.margin;
        !tri.v
            .iter()
            .all(|v| n.dot(self.centre - v.as_dvec3()) > limit)
    }
}

/// A light's casters: an accelerator over the static triangles that can block its shadow rays
/// from origins in a box ([`Casting::can_block`]), and what they were chosen for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightCasters<'a> {
    light: Light,
    origins: Aabb,
    triangles: &'a [Triangle],
    accel: Accel<'a>,
}

impl<'a> LightCasters<'a> {
    /// `triangles`, those of a scene's static triangles that [`Casting::new`]`(&light,
    /// &origins)` says can block, traced with `accel` (built over them, or an ordered grid over a
    /// copy of them). Other triangles give wrong shadows, never a panic.
    pub fn new(light: Light, origins: Aabb, triangles: &'a [Triangle], accel: Accel<'a>) -> Self {
        Self {
            light,
            origins,
            triangles,
            accel,
        }
    }

    /// The light the casters were chosen for.
    pub fn light(&self) -> &Light {
        &self.light
    }

    /// Whether a static triangle blocks `ray`, a shadow ray toward a point of the light; `None`
    /// when the casters cannot tell (a ray that does not cull, or starts outside the box).
    #[inline]
    pub fn blocks(&self, ray: &Ray) -> Option<bool> {
        (ray.cull_back && self.origins.contains(ray.origin))
            .then(|| self.accel.any_hit(self.triangles, ray))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn origins() -> Aabb {
        Aabb::new(Vec3::splat(-1.0), Vec3::splat(1.0))
    }

    /// A triangle in the plane `y = 0` whose normal is `+y` (counter-clockwise seen from above).
    fn floor(y: f32) -> Triangle {
        Triangle::new(
            Vec3::new(-1.0, y, -1.0),
            Vec3::new(0.0, y, 1.0),
            Vec3::new(1.0, y, -1.0),
        )
    }

    #[test]
    fn a_floor_facing_the_light_casts_nothing_and_its_back_does() {
        let light = Light::point(Vec3::new(0.0, 2.0, 0.0), Vec3::ONE);
        let c = Casting::new(&light, &origins()).unwrap();
        let up = floor(0.0);
        assert!(up.normal().y > 0.0);
        assert!(!c.can_block(&up));
        let down = Triangle::new(up.v[0], up.v[2], up.v[1]);
        assert!(c.can_block(&down));
    }

    #[test]
    fn a_triangle_edge_on_to_the_light_or_near_it_casts() {
        // The light in the triangle's plane, and a hair above it.
        for y in [0.0, 1e-6, 1e-4] {
            let light = Light::point(Vec3::new(3.0, y, 0.0), Vec3::ONE);
            let c = Casting::new(&light, &origins()).unwrap();
            assert!(c.can_block(&floor(0.0)), "light at height {y}");
        }
        // Far enough above, it casts nothing.
        let light = Light::point(Vec3::new(3.0, 0.1, 0.0), Vec3::ONE);
        assert!(
            !Casting::new(&light, &origins())
                .unwrap()
                .can_block(&floor(0.0))
        );
    }

    #[test]
    fn a_ball_reaching_below_the_plane_casts() {
        let ball = |r: f32| Light::ball(Vec3::new(0.0, 0.5, 0.0), Vec3::ONE, r, 16);
        let c = |r| Casting::new(&ball(r), &origins()).unwrap();
        assert!(!c(0.4).can_block(&floor(0.0)));
        assert!(c(0.5).can_block(&floor(0.0)));
        assert!(c(0.6).can_block(&floor(0.0)));
        // A radius of zero is a point light, bit for bit the same bound.
        assert_eq!(
            Casting::new(&ball(0.0), &origins()),
            Casting::new(
                &Light::point(Vec3::new(0.0, 0.5, 0.0), Vec3::ONE),
                &origins()
            )
        );
    }

    /// An embedder's casters: chosen into a buffer, traced by brute force, they answer as all
    /// the triangles do for shadow rays from the cube's faces and from around it.
    #[test]
    fn casters_in_a_caller_buffer_answer_as_all_triangles() {
        let mut all = [Triangle::new(Vec3::ZERO, Vec3::ZERO, Vec3::ZERO); 14];
        all[..12].copy_from_slice(&crate::shapes::cube());
        all[12..].copy_from_slice(&[
            floor(-2.0),
            Triangle::new(
                Vec3::new(-1.0, -2.0, -1.0),
                Vec3::new(1.0, -2.0, -1.0),
                Vec3::new(1.0, -2.0, 1.0),
            ),
        ]);
        let origins = Aabb::new(Vec3::splat(-2.5), Vec3::splat(2.5));
        let light = Light::point(Vec3::new(0.7, 2.0, 0.4), Vec3::ONE);
        let casting = Casting::new(&light, &origins).unwrap();
        let mut chosen = [all[0]; 14];
        let mut n = 0;
        for t in all.iter().filter(|t| casting.can_block(t)) {
            chosen[n] = *t;
            n += 1;
        }
        assert!(n > 0 && n < all.len(), "{n} casters");
        let casters = LightCasters::new(light, origins, &chosen[..n], Accel::Brute);
        let (mut blocked, mut open) = (0, 0);
        for k in 0..400u32 {
            let s = crate::rng::Stream::new(5, k, 0);
            let o = Vec3::new(s.uniform(0), s.uniform(1), s.uniform(2)) * 4.8 - 2.4;
            let ray = Ray::new(o, light.position - o)
                .with_interval(0.0, 1.0)
                .culling(true);
            let any = crate::brute::any_hit(&all, &ray);
            assert_eq!(casters.blocks(&ray), Some(any), "{ray:?}");
            if any { blocked += 1 } else { open += 1 }
        }
        assert!(blocked > 20 && open > 20, "{blocked} blocked, {open} open");
    }

    #[test]
    fn triangles_no_test_hits_cast_nothing_and_bad_bounds_are_refused() {
        let light = Light::point(Vec3::new(0.0, -2.0, 0.0), Vec3::ONE);
        let c = Casting::new(&light, &origins()).unwrap();
        let needle = Triangle::new(Vec3::ZERO, Vec3::X, Vec3::X * 2.0);
        assert!(!c.can_block(&needle));
        let nan = Triangle::new(Vec3::NAN, Vec3::X, Vec3::Z);
        assert!(!c.can_block(&nan));
        assert!(Casting::new(&light, &Aabb::EMPTY).is_none());
        let bad = Light::point(Vec3::new(f32::INFINITY, 0.0, 0.0), Vec3::ONE);
        assert!(Casting::new(&bad, &origins()).is_none());
    }
}
