//! Photon maps for a scene: photons traced in parallel, in chunks of consecutive indices whose
//! results are concatenated in index order, so the maps are the same bits whatever the thread
//! count; then each map built into a kd-tree by the kernel.

use crate::error::{Error, Result};
use fuji_kernel::photon::estimate::{Gather, MAX_GATHER};
use fuji_kernel::photon::kdtree;
use fuji_kernel::photon::{Photon, PhotonMaps};
use fuji_kernel::photon_tracing::{Map, PhotonStats, trace_photon};
use fuji_kernel::scene::Scene;
use rayon::prelude::*;
use std::time::Instant;

/// Photons per chunk of the parallel trace (the reduction order of the statistics).
const CHUNK: u32 = 4096;

/// How many photons a scene traces and how its maps are looked up (`[photons]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhotonSettings {
    /// Photons emitted; 0 for no maps.
    pub count: u32,
    /// Photons per estimate.
    pub gather: u32,
    /// The search radius of an estimate.
    pub radius: f32,
    /// The most bounces of a photon.
    pub max_bounces: u32,
    /// Whether the global map is kept (the caustic map always is).
    pub global: bool,
}

impl PhotonSettings {
    /// No photons.
    pub const NONE: Self = Self {
        count: 0,
        gather: 64,
        radius: 0.25,
        max_bounces: 16,
        global: true,
    };

    /// Checks the lookup.
    pub fn check(&self) -> Result<()> {
        let lookup_ok = (1..=MAX_GATHER as u32).contains(&self.gather)
            && self.radius > 0.0
            && self.radius.is_finite();
        if self.count > 0 && !lookup_ok {
            return Err(Error::Render(format!(
                "photons: gather must be 1 to {MAX_GATHER} and the radius positive"
            )));
        }
        Ok(())
    }
}

/// Built photon maps and what building them took.
#[derive(Clone, Debug, Default)]
pub struct BuiltPhotons {
    /// The caustic map, a kd-tree.
    pub caustic: Vec<Photon>,
    /// The global map, a kd-tree.
    pub global: Vec<Photon>,
    /// What tracing did.
    pub stats: PhotonStats,
    /// The lookup.
    pub gather: Option<Gather>,
    /// Tracing time, milliseconds.
    pub trace_ms: f64,
    /// kd-tree building time, milliseconds.
    pub build_ms: f64,
}

impl BuiltPhotons {
    /// Traces `settings.count` photons through `scene` (seeded by its seed) and builds both maps.
    pub fn build(scene: &Scene, settings: &PhotonSettings) -> Result<Self> {
        settings.check()?;
        if settings.count == 0 {
            return Ok(Self::default());
        }
        let start = Instant::now();
        let n = settings.count;
        let seed = scene.settings().seed;
        let chunks: Vec<(Vec<Photon>, Vec<Photon>, PhotonStats)> = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                let (mut caustic, mut global) = (Vec::new(), Vec::new());
                let mut stats = PhotonStats::default();
                for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                    trace_photon(
                        scene,
                        seed,
                        i,
                        n,
                        settings.max_bounces,
                        &mut stats,
                        &mut |map, p| match map {
                            Map::Caustic => caustic.push(p),
                            Map::Global if settings.global => global.push(p),
                            Map::Global => {}
                        },
                    );
                }
                (caustic, global, stats)
            })
            .collect();
        let mut out = Self {
            gather: Some(Gather {
                k: settings.gather,
                radius: settings.radius,
            }),
            ..Self::default()
        };
        for (caustic, global, s) in chunks {
            out.caustic.extend(caustic);
            out.global.extend(global);
            let t = &mut out.stats;
            t.emitted += s.emitted;
            t.rays += s.rays;
            t.caustic += s.caustic;
            t.global += s.global;
            t.emitted_power += s.emitted_power;
            t.absorbed_power += s.absorbed_power;
            t.escaped_power += s.escaped_power;
            t.truncated_power += s.truncated_power;
        }
        out.trace_ms = start.elapsed().as_secs_f64() * 1e3;
        let start = Instant::now();
        let (caustic, global) = (&mut out.caustic, &mut out.global);
        let (a, b) = rayon::join(|| kdtree::build(caustic), || kdtree::build(global));
        a.and(b)
            .map_err(|e| Error::Render(format!("photon maps: {e}")))?;
        out.build_ms = start.elapsed().as_secs_f64() * 1e3;
        Ok(out)
    }

    /// The kernel's view of the maps.
    pub fn maps(&self) -> PhotonMaps<'_> {
        match self.gather {
            None => PhotonMaps::NONE,
            Some(gather) => PhotonMaps {
                caustic: &self.caustic,
                global: &self.global,
                caustic_gather: gather,
                global_gather: gather,
            },
        }
    }

    /// Bytes the maps hold.
    pub fn bytes(&self) -> usize {
        (self.caustic.len() + self.global.len()) * std::mem::size_of::<Photon>()
    }
}
