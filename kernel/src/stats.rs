//! Counters of the work a render did.

use crate::motion::MotionStats;

/// Rays cast by kind, and samples discarded for being non-finite.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RayStats {
    /// Primary rays from the camera.
    pub camera: u64,
    /// Shadow rays towards lights.
    pub shadow: u64,
    /// Mirror and Fresnel reflection rays.
    pub reflection: u64,
    /// Refraction rays.
    pub refraction: u64,
    /// Diffuse bounce rays (path tracing only).
    pub diffuse: u64,
    /// Final-gather rays, one per segment (a gather ray goes on through mirrors and glass).
    pub gather: u64,
    /// Gather rays' landing points answered by a precomputed irradiance point.
    pub irradiance_lookups: u64,
    /// Gather rays' landing points answered by a `k`-nearest estimate of the global map.
    pub gather_estimates: u64,
    /// Samples whose radiance was NaN or infinite and was replaced by black.
    pub non_finite_samples: u64,
    /// What the MB triangle tests did.
    pub motion: MotionStats,
}

impl core::ops::Add for RayStats {
    type Output = Self;

    /// The sum of two counters (integer addition: the order of summation does not matter).
    fn add(self, other: Self) -> Self {
        Self {
            camera: self.camera + other.camera,
            shadow: self.shadow + other.shadow,
            reflection: self.reflection + other.reflection,
            refraction: self.refraction + other.refraction,
            diffuse: self.diffuse + other.diffuse,
            gather: self.gather + other.gather,
            irradiance_lookups: self.irradiance_lookups + other.irradiance_lookups,
            gather_estimates: self.gather_estimates + other.gather_estimates,
            non_finite_samples: self.non_finite_samples + other.non_finite_samples,
            motion: self.motion + other.motion,
        }
    }
}

impl RayStats {
    /// All rays cast.
    pub fn total_rays(&self) -> u64 {
        self.camera + self.shadow + self.reflection + self.refraction + self.diffuse + self.gather
    }
}
