//! `fuji study`: every combination of the knobs given, rendered and timed (median of several
//! runs, interleaved so that the machine's drift hits all alike), its error measured against a
//! reference render of the same scene with every knob at its most accurate, written as a CSV and
//! an SVG plot of error against time with the Pareto front marked.
//!
//! The reference is rendered by fuji itself and cached under the output folder's `cache/`, keyed
//! by the scene text and the reference settings.

use crate::accel::Accels;
use crate::build::{self, Built, Overrides, Source};
use crate::compare::compare;
use crate::error::{Error, Result};
use crate::image;
use crate::knobs::{Knob, Vary, apply};
use crate::render::{self, Frame, Options};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::hash::{Hash, Hasher};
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
    }
}

fn render_built(built: &Built, options: &Options) -> Result<(Frame, f64)> {
    let accels = Accels::build(built, true)?;
    let scene = accels.scene(built)?;
    let start = Instant::now();
    let (frame, _) = render::render(&scene, options)?;
    // Photon maps are part of the render's cost (the grids, shared by every setting, are not).
    let photons = (accels.photons.trace_ms + accels.photons.build_ms) / 1e3;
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
    let photon_knobs = [Knob::Photons, Knob::PhotonGather, Knob::PhotonRadius];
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

    // The reference, cached by scene text and reference settings.
    let mut key = std::collections::hash_map::DefaultHasher::new();
    (
        &src.text,
        src.dir.to_string_lossy(),
        format!("{reference:?}"),
        format!("{:?}", study.overrides),
    )
        .hash(&mut key);
    let cache = study
        .out
        .join("cache")
        .join(format!("{:016x}.exr", key.finish()));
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
    let mut csv = String::new();
    for v in &study.vary {
        csv += v.knob.name();
        csv += ",";
    }
    csv += "seconds,rmse,psnr,max_abs,pareto\n";
    for r in rows {
        for v in &r.values {
            csv += v;
            csv += ",";
        }
        csv += &format!(
            "{:.6},{:.6e},{},{:.6e},{}\n",
            r.seconds,
            r.rmse,
            r.psnr.map_or(String::new(), |p| format!("{p:.3}")),
            r.max_abs,
            u8::from(r.pareto)
        );
    }
    image::write_bytes(&study.out.join("study.csv"), csv.as_bytes())?;
    let front: Vec<bool> = rows.iter().map(|r| r.pareto).collect();
    let title = format!("{}: error against time", src.path.display());
    crate::plot::error_against_time(&study.out.join("study.svg"), &title, points, &front)
}
