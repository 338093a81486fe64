//! Photon maps: photons traced from the lights
//! ([`photon_tracing`](crate::photon_tracing)) and stored where they land, in a kd-tree built in
//! the caller's storage ([`kdtree`]). This module holds the maps and their lookup only, so the
//! scene can carry them without depending on the tracing, which needs the scene.
//!
//! The ray tracer adds the maps' radiance estimate ([`estimate`]) at every diffuse point it shades
//! ([`PhotonMaps`]), or, with final gathering, the caustic map's there and the global map's where
//! the point's gather rays land, read from precomputed irradiance ([`irradiance`]) or estimated.

pub mod estimate;
pub mod irradiance;
pub mod kdtree;
pub mod normal;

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
    /// The surface's unit normal on the side the photon came from, in three bytes
    /// ([`normal::encode`]; [`Photon::normal`] decodes it).
    pub normal: [u8; 3],
}

/// A scene's photon maps and how they are looked up: the caustic map read directly at every
/// diffuse point the ray tracer shades; the global map read there too for the light that reached
/// the point after a diffuse bounce, or, with final gathering, read only where the point's gather
/// rays land (see `docs/ARCHITECTURE.md`). All are kd-trees built by [`kdtree::build`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhotonMaps<'a> {
    /// Photons that reached a diffuse surface through specular bounces only.
    pub caustic: &'a [Photon],
    /// Photons that reached a diffuse surface after a diffuse bounce; with final gathering, every
    /// photon that reached a diffuse surface after leaving its light, straight or not.
    pub global: &'a [Photon],
    /// How the caustic map is looked up.
    pub caustic_gather: estimate::Gather,
    /// How the global map is looked up.
    pub global_gather: estimate::Gather,
    /// Final gathering, or `None` to read the global map at the shaded points themselves.
    pub final_gather: Option<FinalGather>,
    /// The global map's precomputed irradiance points ([`irradiance`]), a kd-tree; empty unless
    /// final gathering reads them.
    pub irradiance: &'a [Photon],
}

/// Final gathering: how many rays a diffuse point sends and how their landing points read the
/// global map.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FinalGather {
    /// Gather rays per shaded diffuse point (1 to [`MAX_GATHER_RAYS`]).
    pub rays: u32,
    /// How a landing point reads the global map.
    pub lookup: Lookup,
}

/// The most gather rays one diffuse point sends.
pub const MAX_GATHER_RAYS: u32 = 4096;

/// How a gather ray's landing point reads the global map.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Lookup {
    /// The nearest precomputed irradiance point with an agreeing normal ([`irradiance::lookup`]),
    /// the estimate where there is none.
    #[default]
    Precomputed,
    /// The `k`-nearest estimate ([`estimate::radiance_on_surface`]) at every landing point.
    Estimate,
}

/// Which lookup answered at a gather ray's landing point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Answered {
    /// A precomputed irradiance point.
    Irradiance,
    /// A `k`-nearest estimate of the global map.
    Estimate,
}

impl PhotonMaps<'_> {
    /// No maps.
    pub const NONE: PhotonMaps<'static> = PhotonMaps {
        caustic: &[],
        global: &[],
        caustic_gather: estimate::Gather { k: 1, radius: 0.0 },
        global_gather: estimate::Gather { k: 1, radius: 0.0 },
        final_gather: None,
        irradiance: &[],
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

    /// The light the caustic map alone says a diffuse surface of `albedo` at `p`, facing `n`,
    /// reflects.
    pub fn caustic_radiance(&self, p: Vec3, n: Vec3, albedo: Vec3) -> Vec3 {
        if self.is_empty() {
            return Vec3::ZERO;
        }
        estimate::radiance(self.caustic, self.caustic_gather, p, n, albedo)
    }

    /// The light the global map says a diffuse surface of `albedo` at `p`, facing `n`, reflects,
    /// read by `lookup`, and which lookup answered.
    pub fn global_radiance(
        &self,
        p: Vec3,
        n: Vec3,
        albedo: Vec3,
        lookup: Lookup,
    ) -> (Vec3, Answered) {
        if self.is_empty() {
            return (Vec3::ZERO, Answered::Estimate);
        }
        if lookup == Lookup::Precomputed {
            let found = irradiance::lookup(self.irradiance, p, n, self.global_gather.radius);
            if let Some(e) = found {
                return (
                    albedo * core::f32::consts::FRAC_1_PI * e,
                    Answered::Irradiance,
                );
            }
        }
        let l = estimate::radiance_on_surface(self.global, self.global_gather, p, n, albedo);
        (l, Answered::Estimate)
    }
}

impl Photon {
    /// No photon: at the origin, no power.
    pub const ZERO: Self = Self {
        position: Vec3::ZERO,
        power: Vec3::ZERO,
        incoming: Vec3::ZERO,
        axis: 0,
        normal: [0; 3],
    };

    /// The surface's unit normal where the photon landed.
    pub fn normal(&self) -> Vec3 {
        normal::decode(self.normal)
    }
}
