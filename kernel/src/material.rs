//! Surface materials: Lambert diffuse plus a perfect mirror.
//!
//! A material reflects `diffuse` of the incident light diffusely and `mirror` specularly, per RGB
//! channel. Later materials (dielectrics, gloss) extend this struct with fields whose defaults
//! keep today's behaviour.

use glam::Vec3;

/// How a surface scatters light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Lambertian albedo per channel, in `[0, 1]`.
    pub diffuse: Vec3,
    /// Mirror reflectance per channel, in `[0, 1]`.
    pub mirror: Vec3,
}

impl Material {
    /// A grey diffuse material of albedo 0.5.
    pub const DEFAULT: Self = Self {
        diffuse: Vec3::splat(0.5),
        mirror: Vec3::ZERO,
    };

    /// Whether the material reflects any light as a mirror.
    pub fn is_mirror(&self) -> bool {
        self.mirror.max_element() > 0.0
    }
}

impl Default for Material {
    fn default() -> Self {
        Self::DEFAULT
    }
}
