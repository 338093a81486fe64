//! Which integrator renders: the ray tracer or the reference path tracer, and the path tracer's
//! limits. Kept apart from [`path`](crate::path) so that a kernel built without the `path`
//! feature still names the choice (and refuses the path tracer).

/// Which integrator a render uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Integrator {
    /// The ray tracer ([`shade`](crate::shade)): shadow rays, mirrors, glass, fake caustics.
    #[default]
    Whitted,
    /// The reference path tracer ([`path`](crate::path)).
    Path(PathSettings),
}

/// The path tracer's limits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PathSettings {
    /// Diffuse bounces after which a path still gathers light: 0 is the ray tracer's transport
    /// (direct light, specular chains, true caustics), more adds interreflection.
    pub diffuse_bounces: u32,
    /// The most scattering events of one path (at most [`MAX_DEPTH`](crate::scene::MAX_DEPTH)).
    pub max_bounces: u32,
}

impl PathSettings {
    /// No interreflection, paths of up to 16 events.
    pub const DEFAULT: Self = Self {
        diffuse_bounces: 0,
        max_bounces: 16,
    };
}

impl Default for PathSettings {
    fn default() -> Self {
        Self::DEFAULT
    }
}
