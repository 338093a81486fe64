//! A ray with its parametric interval and its time in the shutter interval.

use glam::Vec3;

/// A ray `origin + t * dir` restricted to the open interval `(tmin, tmax)`.
///
/// `dir` need not be normalized; intersection routines report `t` in units of `dir`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Where the ray starts.
    pub origin: Vec3,
    /// Its direction.
    pub dir: Vec3,
    /// Hits at `t <= tmin` are ignored.
    pub tmin: f32,
    /// Hits at `t >= tmax` are ignored.
    pub tmax: f32,
    /// The instant within the shutter interval that this ray samples.
    pub time: f32,
    /// Whether back faces are ignored (camera, reflection and shadow rays); refraction rays see
    /// both sides.
    pub cull_back: bool,
}

impl Ray {
    /// A ray over `(0, +inf)` at time 0.
    pub const fn new(origin: Vec3, dir: Vec3) -> Self {
        Self {
            origin,
            dir,
            tmin: 0.0,
            tmax: f32::INFINITY,
            time: 0.0,
            cull_back: false,
        }
    }

    /// The same ray, ignoring back faces or not.
    pub const fn culling(self, cull_back: bool) -> Self {
        Self { cull_back, ..self }
    }

    /// The same ray over the interval `(tmin, tmax)`.
    pub const fn with_interval(self, tmin: f32, tmax: f32) -> Self {
        Self { tmin, tmax, ..self }
    }

    /// The same ray at another instant.
    pub const fn at_time(self, time: f32) -> Self {
        Self { time, ..self }
    }

    /// The point at parameter `t`.
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + self.dir * t
    }
}
