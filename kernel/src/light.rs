//! Lights.
//!
//! A point light of radiant intensity `intensity` (W/sr per channel) produces at distance `d` the
//! irradiance `intensity * cos(theta) / d^2` on a surface whose normal makes the angle `theta` with
//! the direction to the light. Ball lights (a radius) extend this struct later; radius zero will
//! remain exactly this point light.

use glam::Vec3;

/// A point light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Where the light is.
    pub position: Vec3,
    /// Radiant intensity per channel, W/sr.
    pub intensity: Vec3,
}
