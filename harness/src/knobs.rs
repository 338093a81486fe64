//! The knobs a speed–accuracy study turns: each names one approximation or cost of a render and
//! how to set it on a built scene, parsed from `NAME=V1,V2,...` on the command line.

use crate::build::Built;
use crate::error::{Error, Result};
use crate::render::{Options, Primary};
use fuji_kernel::grid::GridParams;
use fuji_kernel::integrator::{Integrator, PathSettings};
use fuji_kernel::light::DiscSampling;
use fuji_kernel::material::Caustics;
use fuji_kernel::motion::Stages;
use fuji_kernel::photon::Lookup;
use fuji_kernel::scene::{MAX_SHADOW_RAYS, MAX_SPP, MAX_SUBSAMPLES};

/// One knob.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Knob {
    /// Samples per pixel (pixel, lens and time samples alike).
    Spp,
    /// Shadow rays per ball light.
    ShadowRays,
    /// Ball lights' disc points: `table` or `random`.
    Disc,
    /// How far table points are jittered: 0 (none) to 4, 1 by default.
    DiscJitter,
    /// Dielectrics' Fresnel term: `exact` or `schlick`.
    Fresnel,
    /// A factor on the grid's cell densities (speed only).
    GridDensity,
    /// The MB triangles' sphere stages: `all`, `whole`, `none` (speed only).
    MotionStages,
    /// Primary visibility: `ray` or `scanline`.
    Primary,
    /// Caustics: the ray tracer's fake ones, `none`, `normal` (mode one) or `refracted` (mode
    /// two), or `true`, the path tracer's.
    Caustics,
    /// The integrator: `whitted` (the ray tracer), `path` (the reference path tracer) or `gi` (the
    /// path tracer with eight diffuse bounces).
    Integrator,
    /// Lens samples per pixel sample (depth of field).
    LensSamples,
    /// Time samples per pixel sample (motion blur).
    TimeSamples,
    /// Photons emitted for the photon maps (0 for none).
    Photons,
    /// Photons per radiance estimate.
    PhotonGather,
    /// The search radius of a photon estimate.
    PhotonRadius,
    /// Final gathering: `off`, `precomputed` (gather rays read precomputed irradiance) or
    /// `estimate` (gather rays make a `k`-nearest estimate).
    FinalGather,
    /// Final-gather rays per shaded diffuse point.
    GatherRays,
    /// Photons of the global map per precomputed irradiance point.
    IrradianceEvery,
}

/// Every knob with its command-line name.
pub const KNOBS: [(Knob, &str); 18] = [
    (Knob::Spp, "spp"),
    (Knob::ShadowRays, "shadow_rays"),
    (Knob::Disc, "disc"),
    (Knob::DiscJitter, "disc_jitter"),
    (Knob::Fresnel, "fresnel"),
    (Knob::GridDensity, "grid_density"),
    (Knob::MotionStages, "motion_stages"),
    (Knob::Primary, "primary"),
    (Knob::Caustics, "caustics"),
    (Knob::Integrator, "integrator"),
    (Knob::LensSamples, "lens_samples"),
    (Knob::TimeSamples, "time_samples"),
    (Knob::Photons, "photons"),
    (Knob::PhotonGather, "photon_gather"),
    (Knob::PhotonRadius, "photon_radius"),
    (Knob::FinalGather, "final_gather"),
    (Knob::GatherRays, "gather_rays"),
    (Knob::IrradianceEvery, "irradiance_every"),
];

impl Knob {
    /// The command-line name.
    pub fn name(self) -> &'static str {
        KNOBS
            .iter()
            .find(|(k, _)| *k == self)
            .map_or("?", |(_, n)| n)
    }

    fn parse_name(name: &str) -> Result<Self> {
        KNOBS
            .iter()
            .find(|(_, n)| *n == name)
            .map(|(k, _)| *k)
            .ok_or_else(|| Error::Argument {
                flag: "--vary",
                message: format!(
                    "unknown knob `{name}` (known: {})",
                    KNOBS.iter().map(|(_, n)| *n).collect::<Vec<_>>().join(", ")
                ),
            })
    }

    /// Checks one value of this knob.
    fn check(self, value: &str) -> Result<()> {
        let bad = |expected: &str| Error::Argument {
            flag: "--vary",
            message: format!("{}: expected {expected}, found `{value}`", self.name()),
        };
        let int = |max: u32| match value.parse::<u32>() {
            Ok(v) if v >= 1 && v <= max => Ok(()),
            _ => Err(bad(&format!("an integer from 1 to {max}"))),
        };
        let one_of = |options: &[&str]| {
            if options.contains(&value) {
                Ok(())
            } else {
                Err(bad(&options.join(" or ")))
            }
        };
        match self {
            Knob::Spp => int(MAX_SPP),
            Knob::ShadowRays => int(MAX_SHADOW_RAYS),
            Knob::Disc => one_of(&["table", "random"]),
            Knob::Fresnel => one_of(&["exact", "schlick"]),
            Knob::DiscJitter => match value.parse::<f32>() {
                Ok(v) if (0.0..=4.0).contains(&v) => Ok(()),
                _ => Err(bad("a number from 0 to 4")),
            },
            Knob::GridDensity => match value.parse::<f32>() {
                Ok(v) if v.is_finite() && v > 0.0 => Ok(()),
                _ => Err(bad("a positive number")),
            },
            Knob::MotionStages => one_of(&["all", "whole", "none"]),
            Knob::Primary => one_of(&["ray", "scanline"]),
            Knob::Caustics => one_of(&["none", "normal", "refracted", "true", "photons"]),
            Knob::Integrator => one_of(&["whitted", "path", "gi"]),
            Knob::LensSamples | Knob::TimeSamples => int(MAX_SUBSAMPLES),
            Knob::Photons => match value.parse::<u32>() {
                Ok(v) if v <= 100_000_000 => Ok(()),
                _ => Err(bad("an integer from 0 to 100000000")),
            },
            Knob::PhotonGather => int(fuji_kernel::photon::estimate::MAX_GATHER as u32),
            Knob::PhotonRadius => match value.parse::<f32>() {
                Ok(v) if v.is_finite() && v > 0.0 => Ok(()),
                _ => Err(bad("a positive number")),
            },
            Knob::FinalGather => one_of(&["off", "precomputed", "estimate"]),
            Knob::GatherRays => int(fuji_kernel::photon::MAX_GATHER_RAYS),
            Knob::IrradianceEvery => int(crate::photons::MAX_IRRADIANCE_EVERY),
        }
    }
}

/// A knob and the values a study tries.
#[derive(Clone, Debug, PartialEq)]
pub struct Vary {
    /// The knob.
    pub knob: Knob,
    /// Its values, in the order given.
    pub values: Vec<String>,
}

/// Parses `NAME=V1,V2,...`.
pub fn parse_vary(text: &str) -> Result<Vary> {
    let (name, values) = text.split_once('=').ok_or_else(|| Error::Argument {
        flag: "--vary",
        message: format!("expected NAME=V1,V2,..., found `{text}`"),
    })?;
    let knob = Knob::parse_name(name.trim())?;
    let values: Vec<String> = values.split(',').map(|v| v.trim().to_string()).collect();
    for v in &values {
        knob.check(v)?;
    }
    Ok(Vary { knob, values })
}

/// Sets `knob` to `value` (already checked) on `built` and `options`.
pub fn apply(knob: Knob, value: &str, built: &mut Built, options: &mut Options) {
    match knob {
        Knob::Spp => built.settings.spp = value.parse().unwrap_or(built.settings.spp),
        Knob::LensSamples => {
            built.settings.lens_samples = value.parse().unwrap_or(built.settings.lens_samples)
        }
        Knob::TimeSamples => {
            built.settings.time_samples = value.parse().unwrap_or(built.settings.time_samples)
        }
        Knob::Photons => built.photons.count = value.parse().unwrap_or(built.photons.count),
        Knob::PhotonGather => built.photons.gather = value.parse().unwrap_or(built.photons.gather),
        Knob::PhotonRadius => built.photons.radius = value.parse().unwrap_or(built.photons.radius),
        Knob::FinalGather => {
            built.photons.final_gather = match value {
                "precomputed" => Some(Lookup::Precomputed),
                "estimate" => Some(Lookup::Estimate),
                _ => None,
            }
        }
        Knob::GatherRays => {
            built.photons.gather_rays = value.parse().unwrap_or(built.photons.gather_rays)
        }
        Knob::IrradianceEvery => {
            built.photons.irradiance_every = value.parse().unwrap_or(built.photons.irradiance_every)
        }
        Knob::ShadowRays => {
            if let Ok(n) = value.parse() {
                built.lights.iter_mut().for_each(|l| l.shadow_rays = n);
            }
        }
        Knob::Disc => {
            built.settings.disc_sampling = if value == "random" {
                DiscSampling::Random
            } else {
                DiscSampling::Table
            }
        }
        Knob::DiscJitter => {
            if let Ok(a) = value.parse() {
                built.settings.disc_jitter = a;
            }
        }
        Knob::Fresnel => {
            let schlick = value == "schlick";
            built.materials.iter_mut().for_each(|m| m.schlick = schlick);
        }
        Knob::GridDensity => {
            if let Ok(f) = value.parse::<f32>() {
                built.grid = GridParams::scaled(f);
            }
        }
        Knob::MotionStages => {
            built.settings.motion_stages = match value {
                "whole" => Stages {
                    whole: true,
                    at_time: false,
                },
                "none" => Stages::NONE,
                _ => Stages::ALL,
            }
        }
        Knob::Primary => {
            options.primary = if value == "scanline" {
                Primary::Scanline
            } else {
                Primary::Ray
            }
        }
        Knob::Caustics => {
            let mode = match value {
                "normal" => Caustics::Normal,
                "refracted" => Caustics::Refracted,
                _ => Caustics::None,
            };
            built.materials.iter_mut().for_each(|m| m.caustics = mode);
            apply(
                Knob::Integrator,
                if value == "true" { "path" } else { "whitted" },
                built,
                options,
            );
            // Photon caustics: the caustic map alone (the path tracer they are measured against
            // has no interreflection), the scene's photon count or 200,000.
            if value == "photons" {
                if built.photons.count == 0 {
                    built.photons.count = 200_000;
                }
                built.photons.global = false;
            } else {
                built.photons.count = 0;
            }
        }
        Knob::Integrator => {
            built.settings.integrator = match value {
                "path" => match built.settings.integrator {
                    Integrator::Path(p) => Integrator::Path(p),
                    Integrator::Whitted => Integrator::Path(PathSettings::DEFAULT),
                },
                // Interreflection too: the reference of photon maps' global light.
                "gi" => Integrator::Path(PathSettings {
                    diffuse_bounces: 8,
                    max_bounces: 24,
                }),
                _ => Integrator::Whitted,
            };
            // The path tracer reads no photon map: trace none for it.
            if built.settings.integrator != Integrator::Whitted {
                built.photons.count = 0;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_refuses() {
        let v = parse_vary("spp=1,4, 16").unwrap();
        assert_eq!(v.knob, Knob::Spp);
        assert_eq!(v.values, ["1", "4", "16"]);
        assert!(parse_vary("spp").is_err());
        assert!(
            parse_vary("colour=1")
                .unwrap_err()
                .to_string()
                .contains("unknown knob")
        );
        assert!(parse_vary("spp=0").is_err());
        assert!(parse_vary("disc=table,spiral").is_err());
        assert!(parse_vary("grid_density=-1").is_err());
        assert!(parse_vary("fresnel=exact,schlick").is_ok());
        assert!(parse_vary("caustics=none,normal,refracted,true").is_ok());
        assert!(parse_vary("caustics=real").is_err());
        assert!(parse_vary("integrator=path,metropolis").is_err());
    }

    /// The caustics knob picks the integrator: the fakes are the ray tracer's, true caustics the
    /// path tracer's.
    #[test]
    fn caustics_choose_the_integrator() {
        let base = crate::build::Source::builtin()
            .build(&Default::default())
            .unwrap();
        let mut options = Options::default();
        let mut built = base.clone();
        apply(Knob::Caustics, "true", &mut built, &mut options);
        assert_eq!(
            built.settings.integrator,
            Integrator::Path(PathSettings::DEFAULT)
        );
        apply(Knob::Caustics, "refracted", &mut built, &mut options);
        assert_eq!(built.settings.integrator, Integrator::Whitted);
        assert!(
            built
                .materials
                .iter()
                .all(|m| m.caustics == Caustics::Refracted)
        );
    }
}
