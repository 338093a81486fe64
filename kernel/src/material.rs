//! Surface materials: Lambert diffuse, a mirror (perfect or glossy) and a dielectric.
//!
//! A material reflects `diffuse` of the incident light diffusely and `mirror` specularly, per RGB
//! channel; `gloss` widens the specular direction into a cone. A material with `transmission`
//! is a dielectric of index `ior`: it refracts by Snell's law with a Fresnel reflection (exact
//! or Schlick's), and may cast the seed's fake caustics on shadow rays (`caustics`).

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
    /// Transmittance per channel of a dielectric, in `[0, 1]`; 0 for an opaque surface.
    pub transmission: Vec3,
    /// Index of refraction of a dielectric (used when `transmission` is not zero).
    pub ior: f32,
    /// Whether a dielectric's reflectance uses Schlick's approximation instead of the exact
    /// Fresnel term.
    pub schlick: bool,
    /// The fake caustic a dielectric casts into its own ray-traced shadow.
    pub caustics: Caustics,
}

/// Fake caustics (the seed's recipe): inside the shadow a refractor casts, the light is scaled by a
/// caustic intensity instead of being blocked.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Caustics {
    /// An ordinary shadow.
    #[default]
    None,
    /// Mode one: the cosine between the shadow ray and the refractor's surface normal where the
    /// shadow ray meets it.
    Normal,
    /// Mode two: the cosine between the true shadow ray and the shadow ray refracted there.
    Refracted,
}

impl Material {
    /// A grey diffuse material of albedo 0.5.
    pub const DEFAULT: Self = Self {
        diffuse: Vec3::splat(0.5),
        mirror: Vec3::ZERO,
        gloss: 0.0,
        transmission: Vec3::ZERO,
        ior: 1.5,
        schlick: false,
        caustics: Caustics::None,
    };

    /// A diffuse and mirror material without gloss.
    pub const fn new(diffuse: Vec3, mirror: Vec3) -> Self {
        Self {
            diffuse,
            mirror,
            ..Self::DEFAULT
        }
    }

    /// A clear dielectric of index `ior` (transmission 1, no diffuse, no mirror).
    pub const fn glass(ior: f32) -> Self {
        Self {
            diffuse: Vec3::ZERO,
            mirror: Vec3::ZERO,
            gloss: 0.0,
            transmission: Vec3::ONE,
            ior,
            schlick: false,
            caustics: Caustics::None,
        }
    }

    /// How much light a shadow ray of unit direction `d` keeps where it meets this material with
    /// unit normal `n` (facing against `d`): 0 for an opaque surface or a refractor without
    /// caustics, the caustic intensity otherwise.
    pub fn caustic_factor(&self, d: Vec3, n: Vec3) -> f32 {
        if !self.is_dielectric() {
            return 0.0;
        }
        match self.caustics {
            Caustics::None => 0.0,
            Caustics::Normal => (-d.dot(n)).clamp(0.0, 1.0),
            Caustics::Refracted => crate::fresnel::refract(d, n, 1.0 / self.ior)
                .map_or(0.0, |t| d.dot(t).clamp(0.0, 1.0)),
        }
    }

    /// Whether light passes through the surface (refraction and Fresnel reflection).
    pub fn is_dielectric(&self) -> bool {
        self.transmission.max_element() > 0.0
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
