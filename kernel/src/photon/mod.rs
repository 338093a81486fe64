//! Photon maps: photons traced from the lights
//! ([`photon_tracing`](crate::photon_tracing)) and stored where they land, in a kd-tree built in
//! the caller's storage ([`kdtree`]). This module holds the maps and their lookup only, so the
//! scene can carry them without depending on the tracing, which needs the scene.
//!
//! The ray tracer adds the maps' radiance estimate ([`estimate`]) at every diffuse point it shades
//! ([`PhotonMaps`]).

pub mod estimate;
pub mod kdtree;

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

/// A scene's photon maps and how they are looked up: the caustic map read directly at every
/// diffuse point the ray tracer shades, and the global map read there too for the light that
/// reached the point after a diffuse bounce (the cheaper choice instead of final gathering:
/// see `docs/ARCHITECTURE.md`). Both are kd-trees built by [`kdtree::build`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhotonMaps<'a> {
    /// Photons that reached a diffuse surface through specular bounces only.
    pub caustic: &'a [Photon],
    /// Photons that reached a diffuse surface after a diffuse bounce.
    pub global: &'a [Photon],
    /// How the caustic map is looked up.
    pub caustic_gather: estimate::Gather,
    /// How the global map is looked up.
    pub global_gather: estimate::Gather,
}

impl PhotonMaps<'_> {
    /// No maps.
    pub const NONE: PhotonMaps<'static> = PhotonMaps {
        caustic: &[],
        global: &[],
        caustic_gather: estimate::Gather { k: 1, radius: 0.0 },
        global_gather: estimate::Gather { k: 1, radius: 0.0 },
    };

    /// Whether there is nothing to look up (always, without the `photons` feature).
    pub fn is_empty(&self) -> bool {
        !cfg!(feature = "photons") || (self.caustic.is_empty() && self.global.is_empty())
    }

    /// The light the maps say a diffuse surface of `albedo` at `p`, facing `n`, reflects.
    pub fn radiance(&self, p: Vec3, n: Vec3, albedo: Vec3) -> Vec3 {
        if self.is_empty() {
            return Vec3::ZERO;
        }
        estimate::radiance(self.caustic, self.caustic_gather, p, n, albedo)
            + estimate::radiance(self.global, self.global_gather, p, n, albedo)
    }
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
