//! Photon maps for a scene: photons traced in parallel, in chunks of consecutive indices whose
//! results are concatenated in index order, so the maps are the same bits whatever the thread
//! count; then each map built into a kd-tree by the kernel, and, for final gathering, the global
//! map's irradiance precomputed at every `k`-th photon of its tree, in parallel chunks of
//! points each a pure function of the map, and built into a kd-tree of its own.
//!
//! The maps hold at most [`DEFAULT_MAX_PHOTON_BYTES`] (4 GiB) unless `FUJI_MAX_PHOTON_BYTES`
//! says otherwise: chunks stop being traced once the photons stored pass it, and the build
//! fails with a line naming the limit. The decision does not depend on the threads: the count
//! only grows, so it passes the limit exactly when the whole trace would.

use crate::error::{Error, Result};
use fuji_kernel::photon::estimate::{Gather, MAX_GATHER};
use fuji_kernel::photon::{
    FinalGather, Lookup, MAX_GATHER_RAYS, Photon, PhotonMaps, irradiance, kdtree,
};
use fuji_kernel::photon_tracing::{Map, PhotonStats, trace_photon};
use fuji_kernel::scene::Scene;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// Photons per chunk of the parallel trace (the reduction order of the statistics).
const CHUNK: u32 = 4096;

/// What one chunk of the trace stored (caustic, global) and counted.
type Chunk = (Vec<Photon>, Vec<Photon>, PhotonStats);

/// The most bytes the photon maps hold without `FUJI_MAX_PHOTON_BYTES`.
pub const DEFAULT_MAX_PHOTON_BYTES: u64 = 4 << 30;

/// The environment variable that overrides [`DEFAULT_MAX_PHOTON_BYTES`].
pub const MAX_PHOTON_BYTES_VARIABLE: &str = "FUJI_MAX_PHOTON_BYTES";

/// The limit on the photon maps' bytes in force: the environment's whole number, else the default.
pub fn max_photon_bytes() -> u64 {
    crate::memory::limit_from_env(MAX_PHOTON_BYTES_VARIABLE, DEFAULT_MAX_PHOTON_BYTES)
}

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
    /// Final gathering's lookup at its rays' landing points, or `None` to read the global map at
    /// the shaded points.
    pub final_gather: Option<Lookup>,
    /// Final-gather rays per shaded diffuse point.
    pub gather_rays: u32,
    /// Irradiance is precomputed at every this many photons of the global map.
    pub irradiance_every: u32,
}

/// The most photons between two precomputed irradiance points.
pub const MAX_IRRADIANCE_EVERY: u32 = 1024;

/// Irradiance points per chunk of the parallel precomputation.
const IRRADIANCE_CHUNK: usize = 1024;

impl PhotonSettings {
    /// No photons.
    pub const NONE: Self = Self {
        count: 0,
        gather: 64,
        radius: 0.25,
        max_bounces: 16,
        global: true,
        final_gather: None,
        gather_rays: 64,
        irradiance_every: 4,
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
        if self.final_gather.is_some() {
            if !(1..=MAX_GATHER_RAYS).contains(&self.gather_rays) {
                return Err(Error::Render(format!(
                    "photons: gather_rays must be 1 to {MAX_GATHER_RAYS}"
                )));
            }
            if !(1..=MAX_IRRADIANCE_EVERY).contains(&self.irradiance_every) {
                return Err(Error::Render(format!(
                    "photons: irradiance_every must be 1 to {MAX_IRRADIANCE_EVERY}"
                )));
            }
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
    /// The global map's precomputed irradiance points, a kd-tree (final gathering only).
    pub irradiance: Vec<Photon>,
    /// Final gathering, as the maps were built for it.
    pub final_gather: Option<FinalGather>,
    /// What tracing did.
    pub stats: PhotonStats,
    /// The lookup.
    pub gather: Option<Gather>,
    /// Tracing time, milliseconds.
    pub trace_ms: f64,
    /// kd-tree building time, milliseconds.
    pub build_ms: f64,
    /// Irradiance precomputation time (estimates and their kd-tree), milliseconds.
    pub irradiance_ms: f64,
}

impl BuiltPhotons {
    /// Traces `settings.count` photons through `scene` (seeded by its seed) and builds both maps,
    /// within [`max_photon_bytes`].
    pub fn build(scene: &Scene, settings: &PhotonSettings) -> Result<Self> {
        Self::build_within(scene, settings, max_photon_bytes())
    }

    /// [`build`](Self::build) with the maps held to `max_bytes`.
    pub fn build_within(scene: &Scene, settings: &PhotonSettings, max_bytes: u64) -> Result<Self> {
        settings.check()?;
        if settings.count == 0 {
            return Ok(Self::default());
        }
        let start = Instant::now();
        let n = settings.count;
        let seed = scene.settings().seed;
        let most = max_bytes / std::mem::size_of::<Photon>() as u64;
        let stored = AtomicU64::new(0);
        // Final gathering's global map holds every diffuse landing: its gather rays need the
        // light leaving the points they reach, direct light included.
        let gathering = settings.final_gather.is_some();
        let chunks: Vec<Chunk> = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                let (mut caustic, mut global) = (Vec::new(), Vec::new());
                let mut stats = PhotonStats::default();
                if stored.load(Ordering::Relaxed) > most {
                    return (caustic, global, stats);
                }
                for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                    trace_photon(
                        scene,
                        seed,
                        i,
                        n,
                        settings.max_bounces,
                        &mut stats,
                        &mut |map, p| match map {
                            Map::Direct if gathering && settings.global => global.push(p),
                            Map::Direct => {}
                            Map::Caustic => {
                                caustic.push(p);
                                if gathering && settings.global {
                                    global.push(p);
                                }
                            }
                            Map::Global if settings.global => global.push(p),
                            Map::Global => {}
                        },
                    );
                }
                let here = (caustic.len() + global.len()) as u64;
                stored.fetch_add(here, Ordering::Relaxed);
                (caustic, global, stats)
            })
            .collect();
        if stored.into_inner() > most {
            return Err(Error::Render(format!(
                "photon maps: {n} photons store more than {max_bytes} bytes ({MAX_PHOTON_BYTES_VARIABLE}); \
                 emit fewer photons, lower max_bounces, or raise the limit"
            )));
        }
        let total = |map: fn(&Chunk) -> usize| chunks.iter().map(map).sum::<usize>();
        let (caustic_len, global_len) = (total(|c| c.0.len()), total(|c| c.1.len()));
        let gather = Gather {
            k: settings.gather,
            radius: settings.radius,
        };
        let mut out = Self {
            gather: Some(gather),
            ..Self::default()
        };
        let reserve = |map: &mut Vec<Photon>, len: usize| {
            map.try_reserve_exact(len).map_err(|_| {
                Error::Render(format!(
                    "photon maps: no memory for {len} photons ({} bytes)",
                    len * std::mem::size_of::<Photon>()
                ))
            })
        };
        reserve(&mut out.caustic, caustic_len)?;
        reserve(&mut out.global, global_len)?;
        for (caustic, global, s) in chunks {
            out.caustic.extend(caustic);
            out.global.extend(global);
            let t = &mut out.stats;
            t.emitted += s.emitted;
            t.rays += s.rays;
            t.caustic += s.caustic;
            t.global += s.global;
            t.direct += s.direct;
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
        if let Some(lookup) = settings.final_gather {
            let start = Instant::now();
            let every = settings.irradiance_every;
            out.final_gather = Some(FinalGather {
                rays: settings.gather_rays,
                lookup,
            });
            if lookup == Lookup::Precomputed {
                let points = irradiance::count(out.global.len(), every) as u64;
                let size = std::mem::size_of::<Photon>() as u64;
                if out.bytes() as u64 + points * size > max_bytes {
                    return Err(Error::Render(format!(
                        "photon maps: {n} photons and their {points} irradiance points store more \
                         than {max_bytes} bytes ({MAX_PHOTON_BYTES_VARIABLE}); emit fewer photons, \
                         raise irradiance_every, or raise the limit"
                    )));
                }
                out.irradiance = precompute(&out.global, gather, every)?;
            }
            out.irradiance_ms = start.elapsed().as_secs_f64() * 1e3;
        }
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
                final_gather: self.final_gather,
                irradiance: &self.irradiance,
            },
        }
    }

    /// Bytes the maps hold.
    pub fn bytes(&self) -> usize {
        (self.caustic.len() + self.global.len() + self.irradiance.len())
            * std::mem::size_of::<Photon>()
    }
}

/// The irradiance points of the global map `global` (a built kd-tree), one every `every`
/// photons, as a kd-tree: computed in parallel chunks, each point a function of the map alone.
fn precompute(global: &[Photon], gather: Gather, every: u32) -> Result<Vec<Photon>> {
    let len = irradiance::count(global.len(), every);
    let mut points = Vec::new();
    points.try_reserve_exact(len).map_err(|_| {
        Error::Render(format!(
            "photon maps: no memory for {len} irradiance points ({} bytes)",
            len * std::mem::size_of::<Photon>()
        ))
    })?;
    points.resize(len, Photon::ZERO);
    points
        .par_chunks_mut(IRRADIANCE_CHUNK)
        .enumerate()
        .for_each(|(c, chunk)| {
            irradiance::fill(global, gather, every, c * IRRADIANCE_CHUNK, chunk);
        });
    kdtree::build(&mut points).map_err(|e| Error::Render(format!("irradiance points: {e}")))?;
    Ok(points)
}
