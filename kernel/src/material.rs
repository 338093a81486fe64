//! Surface materials: Lambert diffuse plus a mirror, perfect or glossy.
//!
//! A material reflects `diffuse` of the incident light diffusely and `mirror` specularly, per RGB
//! channel; `gloss` widens the mirror's reflection into a cone. Later materials (dielectrics, gloss) extend this struct with fields whose defaults
//! keep today's behaviour.

use glam::Vec3;

/// How a surface scatters light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Lambertian albedo per channel, in `[0, 1]`.
    pub diffuse: Vec3,
    /// Mirror reflectance per channel, in `[0, 1]`.
    pub mirror: Vec3,
    /// Gloss: the half-angle, in radians, of the cone around the mirror direction within which
    /// reflections are jittered; 0 is a perfect mirror, bit for bit.
    pub gloss: f32,
}

impl Material {
    /// A grey diffuse material of albedo 0.5.
    pub const DEFAULT: Self = Self {
        diffuse: Vec3::splat(0.5),
        mirror: Vec3::ZERO,
        gloss: 0.0,
    };

    /// A diffuse and mirror material without gloss.
    pub const fn new(diffuse: Vec3, mirror: Vec3) -> Self {
        Self {
            diffuse,
            mirror,
            gloss: 0.0,
        }
    }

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
