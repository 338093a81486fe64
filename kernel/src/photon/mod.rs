//! Photon maps (issue 9, in progress): photons traced from the lights ([`trace`]) and stored
//! where they land, in a kd-tree built in the caller's storage ([`kdtree`]).
//!
//! The radiance estimate and the renderer's use of the maps are still to come.

pub mod kdtree;
pub mod trace;

use glam::Vec3;

/// Light arriving at a point of a diffuse surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Photon {
    /// Where it landed.
    pub position: Vec3,
    /// The power it carries, per channel (W).
    pub power: Vec3,
    /// The unit direction it came from (pointing away from the surface).
    pub incoming: Vec3,
    /// The axis its kd-tree node splits (0, 1, 2; set by [`kdtree::build`]).
    pub axis: u8,
}

impl Photon {
    /// No photon: at the origin, no power.
    pub const ZERO: Self = Self {
        position: Vec3::ZERO,
        power: Vec3::ZERO,
        incoming: Vec3::ZERO,
        axis: 0,
    };
}
