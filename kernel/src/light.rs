//! Lights: points and balls.
//!
//! A light of radiant intensity `intensity` (W/sr per channel) produces at distance `d` the
//! irradiance `intensity * cos(theta) / d^2` on a surface whose normal makes the angle `theta` with
//! the direction to the light's centre, times the fraction of the light that the surface sees.
//!
//! A point light (`radius == 0`) is seen or not, through one shadow ray to its centre. A ball light
//! of radius `r` is seen in part: `shadow_rays` rays go to points of a disc of radius `r` centred
//! on the light and facing the shaded point, taken from the kernel's evenly spread
//! [disc table](crate::disc), and the fraction that arrives is the light's visibility. Its
//! irradiance is otherwise that of the point at its centre, so a ball's soft shadow is a pure
//! visibility effect, as in the seed renderer.

use crate::ray::Ray;
use glam::Vec3;

/// How a ball light's shadow rays choose their points on the disc.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DiscSampling {
    /// Points of the evenly spread disc table, rotated per pixel sample and jittered.
    #[default]
    Table,
    /// Independent uniform points of the disc (the alternative the table is measured against).
    Random,
}

/// A point or ball light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Where the light's centre is.
    pub position: Vec3,
    /// Radiant intensity per channel, W/sr.
    pub intensity: Vec3,
    /// The ball's radius; 0 for a point light.
    pub radius: f32,
    /// Shadow rays per shading point for a ball (a point light always casts one).
    pub shadow_rays: u32,
}

impl Light {
    /// A point light.
    pub const fn point(position: Vec3, intensity: Vec3) -> Self {
        Self {
            position,
            intensity,
            radius: 0.0,
            shadow_rays: 1,
        }
    }

    /// A ball light of `radius` sampled by `shadow_rays` rays.
    pub const fn ball(position: Vec3, intensity: Vec3, radius: f32, shadow_rays: u32) -> Self {
        Self {
            position,
            intensity,
            radius,
            shadow_rays,
        }
    }

    /// Whether the light is a point (one shadow ray to its centre).
    pub fn is_point(&self) -> bool {
        !(self.radius > 0.0) || self.shadow_rays == 0
    }

    /// The radiance a ball light emits: its intensity spread over the disc it shows from afar,
    /// `intensity / (pi radius^2)`. A point light has none (it cannot be hit).
    pub fn ball_radiance(&self) -> Vec3 {
        if self.is_point() {
            return Vec3::ZERO;
        }
        self.intensity * (core::f32::consts::FRAC_1_PI / (self.radius * self.radius))
    }
}

/// Where `ray` first meets the outside of the sphere (`centre`, `radius`) within its interval,
/// if it starts outside it (a ball emits outwards only).
pub fn sphere_hit(ray: &Ray, centre: Vec3, radius: f32) -> Option<f32> {
    let oc = ray.origin - centre;
    let a = ray.dir.length_squared();
    let c = oc.length_squared() - radius * radius;
    if !(a > 0.0 && c > 0.0) {
        return None;
    }
    let b = oc.dot(ray.dir);
    let h = b * b - a * c;
    if !(h >= 0.0) || !(b < 0.0) {
        return None;
    }
    // The nearer root without cancellation: q = -b + sqrt(h) has no subtraction for b < 0.
    let q = -b + libm::sqrtf(h);
    let t = c / q;
    (t > ray.tmin && t < ray.tmax).then_some(t)
}

/// The ball light of `lights` that `ray` meets first before `t_surface`, if any: the lowest
/// index on equal distances.
pub fn ball_hit<'a>(lights: &'a [Light], ray: &Ray, t_surface: f32) -> Option<&'a Light> {
    let mut best: Option<(f32, &Light)> = None;
    for light in lights.iter().filter(|l| !l.is_point()) {
        let bounded = Ray {
            tmax: t_surface.min(ray.tmax),
            ..*ray
        };
        if let Some(t) = sphere_hit(&bounded, light.position, light.radius) {
            if best.is_none_or(|(b, _)| t < b) {
                best = Some((t, light));
            }
        }
    }
    best.map(|(_, l)| l)
}
