//! `fuji study`: every combination of the knobs given, rendered and timed (median of several
//! runs, interleaved so that the machine's drift hits all alike), its error measured against a
//! reference render of the same scene with every knob at its most accurate, written as a CSV and
//! an SVG plot of error against time with the Pareto front marked.
//!
//! The reference is rendered by fuji itself and cached under the output folder's `cache/`, named
//! by the SHA-256 of the versions, the scene text and the reference settings.

use crate::accel::Accels;
use crate::build::{self, Built, Overrides, Source};
use crate::compare::compare;
use crate::error::{Error, Result};
use crate::image;
use crate::knobs::{Knob, Vary, apply};
use crate::render::{self, Frame, Options};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use sha2::{Digest, Sha256};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What a study runs.
#[derive(Clone, Debug)]
pub struct Study {
    /// The scene file, or the built-in scene.
    pub scene: Option<PathBuf>,
    /// The knobs and their values.
    pub vary: Vec<Vary>,
    /// Reference values replacing the defaults ([`reference_value`]).
    pub reference: Vec<(Knob, String)>,
    /// Timed runs per combination.
    pub runs: usize,
    /// Size and seed overrides.
    pub overrides: Overrides,
    /// Where the CSV, the plot and the cached reference go.
    pub out: PathBuf,
    /// Worker threads.
    pub threads: Option<usize>,
}

/// One combination's result.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The knobs' values, in the order of [`Study::vary`].
    pub values: Vec<String>,
    /// Median render time, seconds.
    pub seconds: f64,
    /// Root-mean-square error against the reference.
    pub rmse: f64,
    /// Peak signal-to-noise ratio, dB (none for an exact match).
    pub psnr: Option<f64>,
    /// Largest absolute channel error.
    pub max_abs: f64,
    /// Whether it is on the Pareto front of (time, RMSE).
    pub pareto: bool,
}

/// The most accurate value of `knob` for a study that tries `values`.
pub fn reference_value(knob: Knob, values: &[String]) -> String {
    let most = |floor: u32, cap: u32| {
        let max = values
            .iter()
            .filter_map(|v| v.parse::<u32>().ok())
            .max()
            .unwrap_or(1);
        max.saturating_mul(4).max(floor).min(cap).to_string()
    };
    match knob {
        Knob::Spp => most(64, fuji_kernel::scene::MAX_SPP),
        Knob::ShadowRays => most(64, fuji_kernel::scene::MAX_SHADOW_RAYS),
        Knob::Disc => "table".into(),
        Knob::DiscJitter => "1".into(),
        Knob::Fresnel => "exact".into(),
        Knob::GridDensity => "1".into(),
        Knob::MotionStages => "all".into(),
        Knob::Primary => "ray".into(),
        Knob::Caustics => "true".into(),
        Knob::Integrator => "path".into(),
        Knob::LensSamples | Knob::TimeSamples => most(1, fuji_kernel::scene::MAX_SUBSAMPLES),
        // Photon maps are measured against the path tracer with interreflection (added below),
        // which traces no photons.
        Knob::Photons => "0".into(),
        Knob::PhotonGather => "64".into(),
        Knob::PhotonRadius => values
            .iter()
            .filter_map(|v| v.parse::<f32>().ok())
            .fold(f32::INFINITY, f32::min)
            .to_string(),
        // Final gathering is measured against the same path tracer; these only tune it.
        Knob::FinalGather => "off".into(),
        Knob::GatherRays => "64".into(),
        Knob::IrradianceEvery => "4".into(),
    }
}

fn render_built(built: &Built, options: &Options) -> Result<(Frame, f64)> {
    let accels = Accels::build(built, true)?;
    let scene = accels.scene(built)?;
    let start = Instant::now();
    let (frame, _) = render::render(&scene, options)?;
    // Photon maps and their irradiance are part of the render's cost (the grids, shared by every
    // setting, are not).
    let p = &accels.photons;
    let photons = (p.trace_ms + p.build_ms + p.irradiance_ms) / 1e3;
    Ok((frame, start.elapsed().as_secs_f64() + photons))
}

fn with(base: &Built, base_options: &Options, set: &[(Knob, String)]) -> (Built, Options) {
    let mut built = base.clone();
    let mut options = *base_options;
    for (k, v) in set {
        apply(*k, v, &mut built, &mut options);
    }
    (built, options)
}

/// Every combination of the values, the first knob varying slowest.
fn combinations(vary: &[Vary]) -> Vec<Vec<String>> {
    let mut out = vec![Vec::new()];
    for v in vary {
        out = out
            .into_iter()
            .flat_map(|prefix| {
                v.values.iter().map(move |x| {
                    let mut p = prefix.clone();
                    p.push(x.clone());
                    p
                })
            })
            .collect();
    }
    out
}

/// Runs the study; writes `study.csv` and `study.svg` into [`Study::out`].
pub fn run(study: &Study) -> Result<Vec<Row>> {
    if study.vary.is_empty() {
        return Err(Error::Argument {
            flag: "--vary",
            message: "give at least one knob to vary".into(),
        });
    }
    let src = match &study.scene {
        Some(p) => Source::read(p)?,
        None => Source::builtin(),
    };
    let base = build::build(&src.parse()?, &src, &study.overrides)?;
    let options = Options {
        threads: study.threads,
        ..Options::default()
    };
    let mut reference: Vec<(Knob, String)> = study
        .vary
        .iter()
        .map(|v| (v.knob, reference_value(v.knob, &v.values)))
        .collect();
    // Photon maps' global light is measured against the path tracer with interreflection.
    let photon_knobs = [
        Knob::Photons,
        Knob::PhotonGather,
        Knob::PhotonRadius,
        Knob::FinalGather,
        Knob::GatherRays,
        Knob::IrradianceEvery,
    ];
    if reference.iter().any(|(k, _)| photon_knobs.contains(k))
        && !reference
            .iter()
            .any(|(k, _)| *k == Knob::Integrator || *k == Knob::Caustics)
    {
        reference.push((Knob::Integrator, "gi".into()));
    }
    for (k, v) in &study.reference {
        match reference.iter_mut().find(|(r, _)| r == k) {
            Some(slot) => slot.1 = v.clone(),
            None => reference.push((*k, v.clone())),
        }
    }
    let combos = combinations(&study.vary);
    let bar = if std::io::stderr().is_terminal() {
        let bar = ProgressBar::with_draw_target(
            Some((combos.len() * study.runs.max(1) + 1) as u64),
            ProgressDrawTarget::stderr(),
        );
        if let Ok(style) =
            ProgressStyle::with_template("{spinner} {wide_bar} {pos}/{len} renders, ETA {eta}")
        {
            bar.set_style(style);
        }
        bar
    } else {
        ProgressBar::hidden()
    };

    let cache = study.out.join("cache").join(format!(
        "{}.exr",
        reference_key(&src, &reference, &study.overrides)
    ));
    let reference_frame = match image::read(&cache) {
        Ok(frame) => frame,
        Err(_) => {
            let (built, opts) = with(&base, &options, &reference);
            let (frame, _) = render_built(&built, &opts)?;
            std::fs::create_dir_all(cache.parent().unwrap_or(Path::new("."))).map_err(
                |source| Error::Write {
                    path: cache.clone(),
                    source,
                },
            )?;
            image::write(&cache, &frame)?;
            frame
        }
    };
    bar.inc(1);

    let settings: Vec<Vec<(Knob, String)>> = combos
        .iter()
        .map(|c| {
            study
                .vary
                .iter()
                .map(|v| v.knob)
                .zip(c.iter().cloned())
                .collect()
        })
        .collect();
    let mut times = vec![Vec::new(); combos.len()];
    let mut frames: Vec<Option<Frame>> = vec![None; combos.len()];
    for _ in 0..study.runs.max(1) {
        for (i, set) in settings.iter().enumerate() {
            let (built, opts) = with(&base, &options, set);
            let (frame, t) = render_built(&built, &opts)?;
            times[i].push(t);
            frames[i].get_or_insert(frame);
            bar.inc(1);
        }
    }
    bar.finish_and_clear();

    let mut rows = Vec::new();
    for ((values, t), frame) in combos.into_iter().zip(times).zip(frames) {
        let frame = frame.ok_or_else(|| Error::Render("no render".into()))?;
        let c = compare(&frame, &reference_frame).map_err(Error::Render)?;
        rows.push(Row {
            values,
            seconds: crate::study::median(t),
            rmse: c.rmse,
            psnr: c.psnr,
            max_abs: c.max_abs,
            pareto: false,
        });
    }
    let points: Vec<(f64, f64)> = rows.iter().map(|r| (r.seconds, r.rmse)).collect();
    for (r, on) in rows.iter_mut().zip(crate::pareto::front(&points)) {
        r.pareto = on;
    }
    write_outputs(study, &src, &rows, &points)?;
    Ok(rows)
}

fn write_outputs(study: &Study, src: &Source, rows: &[Row], points: &[(f64, f64)]) -> Result<()> {
    std::fs::create_dir_all(&study.out).map_err(|source| Error::Write {
        path: study.out.clone(),
        source,
    })?;
    let path = study.out.join("study.csv");
    let mut csv = csv::Writer::from_writer(Vec::new());
    let fail = |e: csv::Error| Error::Render(format!("{}: {e}", path.display()));
    let header = study.vary.iter().map(|v| v.knob.name().to_string());
    let columns = ["seconds", "rmse", "psnr", "max_abs", "pareto"].map(String::from);
    csv.write_record(header.chain(columns)).map_err(fail)?;
    for r in rows {
        let measured = [
            format!("{:.6}", r.seconds),
            format!("{:.6e}", r.rmse),
            r.psnr.map_or(String::new(), |p| format!("{p:.3}")),
            format!("{:.6e}", r.max_abs),
            u8::from(r.pareto).to_string(),
        ];
        csv.write_record(r.values.iter().cloned().chain(measured))
            .map_err(fail)?;
    }
    let bytes = csv
        .into_inner()
        .map_err(|e| Error::Render(format!("{}: {e}", path.display())))?;
    image::write_bytes(&path, &bytes)?;
    let front: Vec<bool> = rows.iter().map(|r| r.pareto).collect();
    let title = format!("{}: error against time", src.path.display());
    crate::plot::error_against_time(&study.out.join("study.svg"), &title, points, &front)
}

/// The name of the cached reference: SHA-256 (hex) of a canonical encoding of everything the
/// reference render depends on: the kernel's and the harness's versions, the scene text and
/// folder, the reference knob values and the overrides. Each field is its length then its bytes,
/// so no two inputs share an encoding, and nothing depends on the Rust release.
fn reference_key(src: &Source, reference: &[(Knob, String)], overrides: &Overrides) -> String {
    let mut h = Sha256::new();
    let mut field = |bytes: &[u8]| {
        h.update((bytes.len() as u64).to_le_bytes());
        h.update(bytes);
    };
    field(b"fuji study reference");
    field(fuji_kernel::VERSION.as_bytes());
    field(env!("CARGO_PKG_VERSION").as_bytes());
    field(src.text.as_bytes());
    field(src.dir.to_string_lossy().as_bytes());
    for (knob, value) in reference {
        field(knob.name().as_bytes());
        field(value.as_bytes());
    }
    let opt = |v: Option<u64>| v.map_or(String::from("-"), |v| v.to_string());
    let o = overrides;
    let stages = o.motion_stages.map_or(String::from("-"), |s| {
        format!("{}{}", u8::from(s.whole), u8::from(s.at_time))
    });
    for v in [
        opt(o.width.map(u64::from)),
        opt(o.height.map(u64::from)),
        opt(o.spp.map(u64::from)),
        opt(o.seed),
        o.grid_density
            .map_or(String::from("-"), |d| d.to_bits().to_string()),
        stages,
    ] {
        field(v.as_bytes());
    }
    crate::part::hex(&h.finalize())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The key tells apart what the reference depends on, and only that.
    #[test]
    fn reference_key_changes_with_each_input() {
        let src = Source::inline("a.toml", "[render]\n");
        let reference = vec![(Knob::Spp, "64".to_string())];
        let none = Overrides::default();
        let key = reference_key(&src, &reference, &none);
        assert_eq!(key.len(), 64);
        assert_eq!(key, reference_key(&src.clone(), &reference.clone(), &none));
        let other_text = Source::inline("a.toml", "[render]\nspp = 2\n");
        let other_value = vec![(Knob::Spp, "65".to_string())];
        let split = vec![(Knob::Spp, "6".to_string()), (Knob::Spp, "4".to_string())];
        let seeded = Overrides {
            seed: Some(1),
            ..none
        };
        for other in [
            reference_key(&other_text, &reference, &none),
            reference_key(&src, &other_value, &none),
            reference_key(&src, &split, &none),
            reference_key(&src, &reference, &seeded),
        ] {
            assert_ne!(other, key);
        }
    }
}
