//! `fuji`: render scenes, print the default scene, compare images.

use clap::{Args, Parser, Subcommand, ValueEnum};
use fuji_harness::accel::Accels;
use fuji_harness::build::{self, Overrides};
use fuji_harness::casters::BuiltCasters;
use fuji_harness::error::{Error, Result};
use fuji_harness::part::{self, PartMeta, PartSettings, PartStats};
use fuji_harness::region::{self, Piece, Region};
use fuji_harness::render::{self, Options, Primary};
use fuji_harness::stats::{Memory, MotionReport, PhotonReport, Rays, Report, Times};
use fuji_harness::sweep::{self, Study};
use fuji_harness::{DEFAULT_SCENE, compare, farm, image, knobs, merge};
use fuji_kernel::accel::Accel;
use fuji_kernel::motion::Stages;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// fuji: a deterministic ray tracer. Without a command, renders the built-in scene to fuji.png.
#[derive(Parser, Debug)]
#[command(name = "fuji", version, about, args_conflicts_with_subcommands = true)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    render: RenderArgs,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Render a scene file (or the built-in scene) to an image.
    Render(RenderArgs),
    /// Print the built-in default scene as TOML, a starting point for your own.
    Example,
    /// Compare two images; print rmse, psnr, max_abs and differing pixels as one JSON line.
    Compare(CompareArgs),
    /// Measure the speed–accuracy trade: render every combination of the knobs, time it, measure
    /// its error against a converged reference; write study.csv and study.svg (Pareto front).
    Study(StudyArgs),
    /// Merge the parts of a render (--region, --tile) into the whole image.
    Merge(MergeArgs),
    /// Render on a cluster: write and submit array jobs.
    #[command(subcommand)]
    Farm(FarmCommand),
    /// Trace the rays of a NumPy array through a mesh or a scene's static triangles; print rays
    /// per second, the hit rate and the build time; write the hits as NPZ.
    Rays(RaysArgs),
}

#[derive(Args, Debug)]
struct RaysArgs {
    /// The geometry: a Wavefront OBJ mesh, or a scene file (.toml) whose static triangles are
    /// traced in world space.
    geometry: PathBuf,
    /// The rays: a float32 .npy of shape (n, 6) (origin, direction) or (n, 8) (plus tmin, tmax).
    #[arg(long, value_name = "RAYS.npy")]
    rays: PathBuf,
    /// Whether each ray hits anything (occlusion), rather than its closest hit.
    #[arg(long)]
    any: bool,
    /// Write the answers: index (int32, -1 for a miss), t, u, v (float32); with --any, hit
    /// (uint8).
    #[arg(long, value_name = "HITS.npz")]
    out: Option<PathBuf>,
    /// Worker threads (default: one per core). The answers do not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
}

#[derive(Args, Debug)]
struct StudyArgs {
    /// The scene file (TOML); the built-in scene if omitted.
    scene: Option<PathBuf>,
    /// A knob and its values, `NAME=V1,V2,...`; repeat for more knobs. Knobs: spp, shadow_rays,
    /// disc (table|random), disc_jitter (0 to 4), fresnel (exact|schlick), grid_density, motion_stages
    /// (all|whole|none), primary (ray|scanline), caustics (none|normal|refracted: the ray tracer's
    /// fakes; true: the path tracer's), integrator (whitted|path), lens_samples and time_samples (per
    /// pixel sample), photons, photon_gather, photon_radius, final_gather (off|precomputed|estimate), gather_rays, irradiance_every; caustics=photons uses photon maps.
    #[arg(long, value_name = "KNOB=VALUES", required = true)]
    vary: Vec<String>,
    /// A reference value replacing the default (the most accurate), `NAME=VALUE`.
    #[arg(long, value_name = "KNOB=VALUE")]
    reference: Vec<String>,
    /// Timed renders per combination (the median is kept).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u16).range(1..))]
    runs: u16,
    /// The folder for study.csv, study.svg and the cached reference (default:
    /// target/study/SCENE).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Image width, replacing the scene's.
    #[arg(long)]
    width: Option<u32>,
    /// Image height, replacing the scene's.
    #[arg(long)]
    height: Option<u32>,
    /// Seed, replacing the scene's.
    #[arg(long)]
    seed: Option<u64>,
    /// Worker threads (default: one per core).
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum AccelArg {
    /// Test every triangle (the reference).
    Brute,
    /// The Fuji grid.
    Grid,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum MotionStagesArg {
    /// The whole-motion sphere, then the sphere at the ray's time, then the triangle.
    All,
    /// The whole-motion sphere, then the triangle.
    Whole,
    /// The triangle at the ray's time alone.
    None,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum PrimaryArg {
    /// The scanline pass for a pinhole camera on a static scene, tracing otherwise.
    Auto,
    /// The scanline pass (scenes it cannot render are traced).
    Scanline,
    /// Trace every camera ray.
    Ray,
}

/// What decides the image beside the scene file: every render task of a farm gets the same.
#[derive(Args, Debug, Clone)]
struct ImageArgs {
    /// Samples per pixel, replacing the scene's.
    #[arg(long)]
    spp: Option<u32>,
    /// Seed, replacing the scene's.
    #[arg(long)]
    seed: Option<u64>,
    /// Image width, replacing the scene's.
    #[arg(long)]
    width: Option<u32>,
    /// Image height, replacing the scene's.
    #[arg(long)]
    height: Option<u32>,
    /// Acceleration structure; both give the same image, bit for bit.
    #[arg(long, value_enum, default_value_t = AccelArg::Grid)]
    accel: AccelArg,
    /// A factor on the grid's cell densities, replacing the scene's `[grid] density`.
    #[arg(long, value_name = "FACTOR")]
    grid_density: Option<f32>,
    /// Which bounding spheres moving triangles test before the triangle; all give the same
    /// image, bit for bit.
    #[arg(long, value_enum, default_value_t = MotionStagesArg::All)]
    motion_stages: MotionStagesArg,
    /// How primary visibility is found: rasterized (the hybrid engine) or traced.
    #[arg(long, value_enum, default_value_t = PrimaryArg::Auto)]
    primary: PrimaryArg,
}

impl ImageArgs {
    fn overrides(&self) -> Overrides {
        Overrides {
            width: self.width,
            height: self.height,
            spp: self.spp,
            seed: self.seed,
            grid_density: self.grid_density,
            motion_stages: Some(match self.motion_stages {
                MotionStagesArg::All => Stages::ALL,
                MotionStagesArg::Whole => Stages {
                    whole: true,
                    at_time: false,
                },
                MotionStagesArg::None => Stages::NONE,
            }),
        }
    }

    fn primary(&self) -> Primary {
        match self.primary {
            PrimaryArg::Auto => Primary::Auto,
            PrimaryArg::Scanline => Primary::Scanline,
            PrimaryArg::Ray => Primary::Ray,
        }
    }

    /// The flags that give a `fuji render` these values.
    fn flags(&self) -> Vec<String> {
        let mut f = Vec::new();
        let mut push = |flag: &str, v: Option<String>| {
            if let Some(v) = v {
                f.push(flag.to_string());
                f.push(v);
            }
        };
        push("--spp", self.spp.map(|v| v.to_string()));
        push("--seed", self.seed.map(|v| v.to_string()));
        push("--width", self.width.map(|v| v.to_string()));
        push("--height", self.height.map(|v| v.to_string()));
        push("--grid-density", self.grid_density.map(|v| v.to_string()));
        let name = |v: &dyn ValueEnumName| v.name();
        push("--accel", Some(name(&self.accel)));
        push("--motion-stages", Some(name(&self.motion_stages)));
        push("--primary", Some(name(&self.primary)));
        f
    }
}

/// The command-line name of a value.
trait ValueEnumName {
    fn name(&self) -> String;
}

impl<T: ValueEnum> ValueEnumName for T {
    fn name(&self) -> String {
        self.to_possible_value()
            .map_or_else(String::new, |v| v.get_name().to_string())
    }
}

#[derive(Args, Debug, Clone)]
struct RenderArgs {
    /// The scene file (TOML); the built-in scene if omitted.
    scene: Option<PathBuf>,
    /// The output image, .png (8-bit sRGB) or .exr (linear float); a part (--region, --tile) is
    /// an .exr.
    #[arg(short, long, default_value = "fuji.png")]
    output: PathBuf,
    #[command(flatten)]
    image: ImageArgs,
    /// Worker threads (default: one per core). The image does not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
    /// Render only columns X0..X1 and rows Y0..Y1 (X1, Y1 excluded) into an EXR part for
    /// `fuji merge`.
    #[arg(long, value_name = "X0,Y0,X1,Y1", conflicts_with = "tile")]
    region: Option<Region>,
    /// Render only piece K (from 0) of the image cut into N balanced pieces, into an EXR part
    /// for `fuji merge`. A part already rendered, and verified, is skipped.
    #[arg(long, value_name = "K/N")]
    tile: Option<Piece>,
    /// Write statistics (rays by kind, triangles, time per phase) as JSON to this file.
    #[arg(long, value_name = "FILE.json")]
    stats: Option<PathBuf>,
}

#[derive(Args, Debug)]
struct MergeArgs {
    /// The parts (EXR files written with --region or --tile), or folders of them.
    #[arg(required = true)]
    parts: Vec<PathBuf>,
    /// The whole image, .exr or .png: the bytes `fuji render` writes for the same scene.
    #[arg(short, long, required_unless_present = "missing")]
    output: Option<PathBuf>,
    /// The parts are the N pieces of --tile K/N: any other part is an error, and a missing
    /// piece is named.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    tiles: Option<u32>,
    /// List what is still to render, one line each (`K/N X0,Y0,X1,Y1` for pieces, else
    /// `X0,Y0,X1,Y1`), instead of merging; a part that does not verify counts as missing.
    #[arg(long, conflicts_with_all = ["output", "stats"])]
    missing: bool,
    /// Write the parts' statistics and their sums as JSON to this file.
    #[arg(long, value_name = "FILE.json")]
    stats: Option<PathBuf>,
}

#[derive(Subcommand, Debug)]
enum FarmCommand {
    /// Write (and with --submit, submit) Slurm array jobs: one task per frame and piece, then
    /// one merge per frame once they all succeeded.
    Slurm(SlurmArgs),
}

#[derive(Args, Debug)]
struct SlurmArgs {
    /// The scene files, one per frame.
    #[arg(required = true)]
    scenes: Vec<PathBuf>,
    /// Pieces per frame (array tasks per frame).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    tasks: u32,
    /// The merged image, .exr or .png; with several scenes it holds `{frame}` (the frame
    /// number, four digits) or `{scene}` (the scene file's stem).
    #[arg(short, long)]
    output: PathBuf,
    #[command(flatten)]
    image: ImageArgs,
    /// The folder for the scripts, the parts and the logs (default: the output's path with
    /// `.farm` for its extension).
    #[arg(long)]
    dir: Option<PathBuf>,
    /// Slurm partition.
    #[arg(long)]
    partition: Option<String>,
    /// Slurm time limit per task (`--time` of sbatch).
    #[arg(long)]
    time: Option<String>,
    /// CPUs per render task; each task renders on that many threads.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..))]
    cpus_per_task: u16,
    /// Submit with sbatch and print the job ids.
    #[arg(long)]
    submit: bool,
    /// With --submit: wait for the merge to end, and fail unless it wrote every image.
    #[arg(long, requires = "submit")]
    wait: bool,
}

#[derive(Args, Debug)]
struct CompareArgs {
    /// The first image.
    a: PathBuf,
    /// The second image.
    b: PathBuf,
    /// Write a heat-map PNG of where they differ.
    #[arg(long, value_name = "OUT.png")]
    diff: Option<PathBuf>,
}

/// Where a render's time went, for its summary line: the total, then load, each build step
/// that ran (the static grid, the moving grid, the photon maps), render and write, in seconds.
fn phases(
    accels: &Accels,
    photons: bool,
    [load_ms, accel_ms, render_ms, write_ms]: [f64; 4],
) -> String {
    let (static_ms, moving_ms, photon_ms) = accels.build_ms();
    let total = load_ms + accel_ms + render_ms + write_ms;
    let mut parts = vec![format!("load {:.2} s", load_ms / 1e3)];
    if accels.static_grid.is_some() {
        parts.push(format!("grid {:.2} s", static_ms / 1e3));
    }
    if let Some(moving_ms) = moving_ms {
        parts.push(format!("moving grid {:.2} s", moving_ms / 1e3));
    }
    if photons {
        parts.push(format!("photons {:.2} s", photon_ms / 1e3));
    }
    parts.push(format!("render {:.2} s", render_ms / 1e3));
    parts.push(format!("write {:.2} s", write_ms / 1e3));
    format!("{:.2} s ({})", total / 1e3, parts.join(", "))
}

fn ms(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}

/// What a part render writes beside its pixels, and whether an existing file already is it.
struct PartPlan {
    meta: PartMeta,
}

impl PartPlan {
    /// Whether `path` already holds this part, complete and verified; says why not when it
    /// exists but does not.
    fn done(&self, path: &Path) -> bool {
        if !path.exists() {
            return false;
        }
        match part::read(path) {
            Ok((meta, _)) => {
                let m = &self.meta;
                let same = meta.fuji == m.fuji
                    && meta.digest == m.digest
                    && meta.settings == m.settings
                    && meta.region == m.region
                    && meta.piece == m.piece;
                if !same {
                    eprintln!(
                        "fuji: {} holds another part (region {}): rendering it again",
                        path.display(),
                        meta.region
                    );
                }
                same
            }
            Err(e) => {
                eprintln!("fuji: {e}: rendering it again");
                false
            }
        }
    }
}

fn run_render(args: &RenderArgs) -> Result<()> {
    let is_part = args.region.is_some() || args.tile.is_some();
    // Refuse an unknown extension or an output that cannot be written, or would overwrite an
    // input, before spending time on the render.
    let format = image::Format::of(&args.output)?;
    if is_part && format != image::Format::Exr {
        return Err(Error::Argument {
            flag: "--output",
            message: format!(
                "{}: a part (--region, --tile) is an EXR holding its region: name it .exr",
                args.output.display()
            ),
        });
    }
    let mut outs: Vec<(&'static str, &Path)> = vec![("--output", &args.output)];
    if let Some(stats) = &args.stats {
        outs.push(("--stats", stats));
    }
    let inputs: Vec<&Path> = args.scene.iter().map(PathBuf::as_path).collect();
    fuji_harness::outputs::check(&outs, &inputs)?;
    let overrides = args.image.overrides();
    let start = Instant::now();
    let built = build::load(args.scene.as_deref(), &overrides)?;
    let load_ms = ms(start);
    for w in &built.warnings {
        eprintln!("fuji: warning: {w}");
    }
    let scene_name = args
        .scene
        .as_deref()
        .map_or_else(|| "<built-in>".to_string(), |p| p.display().to_string());

    let (width, height) = (built.settings.width, built.settings.height);
    let region = match (args.region, args.tile) {
        (Some(r), _) => {
            r.check(width, height).map_err(|message| Error::Argument {
                flag: "--region",
                message,
            })?;
            Some(r)
        }
        (None, Some(piece)) => {
            Some(
                piece
                    .region(width, height)
                    .map_err(|message| Error::Argument {
                        flag: "--tile",
                        message,
                    })?,
            )
        }
        (None, None) => None,
    };
    let primary = args.image.primary();
    let part_plan = match region {
        None => None,
        Some(region) => {
            let uses_scanline = primary.uses_scanline(&built.scene(Accel::Brute)?);
            Some(PartPlan {
                meta: PartMeta {
                    format: part::FORMAT.to_string(),
                    fuji: fuji_kernel::VERSION.to_string(),
                    scene: scene_name.clone(),
                    digest: part::scene_digest(&built),
                    settings: PartSettings {
                        width,
                        height,
                        spp: built.settings.spp,
                        seed: built.settings.seed,
                        primary: if uses_scanline { "scanline" } else { "ray" }.to_string(),
                    },
                    region,
                    piece: args.tile,
                    stats: PartStats::default(),
                },
            })
        }
    };
    if let Some(plan) = &part_plan {
        if plan.done(&args.output) {
            println!(
                "{} already holds region {} of {scene_name}, verified: skipped",
                args.output.display(),
                plan.meta.region
            );
            return Ok(());
        }
    }

    let start = Instant::now();
    let accels = Accels::build_showing(&built, args.image.accel == AccelArg::Grid, true)?;
    let scene = accels.scene(&built)?;
    let accel_ms = ms(start);

    let threads = args
        .threads
        .map(usize::from)
        .unwrap_or_else(rayon::current_num_threads);
    let start = Instant::now();
    let (frame, ray_stats) = render::render(
        &scene,
        &Options {
            threads: Some(threads),
            progress: true,
            primary,
            region,
            ..Options::default()
        },
    )?;
    let render_ms = ms(start);
    let rays = Rays::from(ray_stats).with_photons(&accels.photons.stats);

    let start = Instant::now();
    match part_plan {
        Some(mut plan) => {
            plan.meta.stats = PartStats {
                rays,
                non_finite_samples: ray_stats.non_finite_samples,
                threads,
                load_ms,
                accel_ms,
                photon_ms: accels.photons.trace_ms + accels.photons.build_ms,
                render_ms,
            };
            part::write(&args.output, &plan.meta, &frame)?;
        }
        None => image::write(&args.output, &frame)?,
    }
    let write_ms = ms(start);

    let s = scene.settings();
    let what = match (args.tile, region) {
        (Some(piece), Some(r)) => format!(" piece {piece} ({r})"),
        (None, Some(r)) => format!(" region {r}"),
        _ => String::new(),
    };
    println!(
        "rendered {scene_name}{what} ({}x{}, {} spp, {} triangles) to {} in {}",
        s.width,
        s.height,
        s.spp,
        built.triangles.len() + built.motion.triangles.len(),
        args.output.display(),
        phases(
            &accels,
            built.photons.count > 0,
            [load_ms, accel_ms, render_ms, write_ms]
        )
    );
    if ray_stats.non_finite_samples > 0 {
        eprintln!(
            "fuji: warning: {} of {} camera samples carried no finite radiance (overflow or NaN) \
             and count as black",
            ray_stats.non_finite_samples, ray_stats.camera
        );
    }
    if let Some(path) = &args.stats {
        let report = Report {
            scene: scene_name,
            output: args.output.display().to_string(),
            width: s.width,
            height: s.height,
            region,
            piece: args.tile,
            spp: s.spp,
            seed: s.seed,
            threads,
            accel: args.image.accel.name(),
            triangles: built.triangles.len() + built.motion.triangles.len(),
            static_triangles: built.triangles.len(),
            lights: built.lights.len(),
            grid: accels
                .static_grid
                .as_ref()
                .map(|g| g.stats(built.triangles.len())),
            casters: accels.casters.iter().map(BuiltCasters::stats).collect(),
            motion: MotionReport::new(scene.motion(), &accels, ray_stats.motion),
            photons: PhotonReport::new(&accels.photons),
            memory: Memory::of(&built, &accels),
            rays,
            non_finite_samples: ray_stats.non_finite_samples,
            mrays_per_second: ray_stats.total_rays() as f64 / (render_ms * 1e3).max(1e-9),
            time: Times {
                load_ms,
                accel_ms,
                render_ms,
                write_ms,
            },
        };
        write_json(path, &report)?;
    }
    Ok(())
}

fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<()> {
    let json = serde_json::to_string_pretty(value)
        .map_err(|e| Error::Render(format!("cannot encode statistics: {e}")))?;
    image::write_bytes(path, format!("{json}\n").as_bytes())
}

fn run_merge(args: &MergeArgs) -> Result<()> {
    let paths = merge::expand(&args.parts)?;
    if args.missing {
        let set = merge::Parts::read(&paths, args.tiles, true, |e| {
            eprintln!("fuji: {e} (counted as missing)");
        })?;
        let missing = match (set.missing(), args.tiles) {
            (Some(m), _) => m,
            // No part yet: every piece of the cut is missing, whatever the image's size.
            (None, Some(n)) => {
                for k in 0..n {
                    println!("{k}/{n}");
                }
                eprintln!("fuji: no part verifies: all {n} pieces are missing");
                return Ok(());
            }
            (None, None) => {
                return Err(Error::Argument {
                    flag: "--missing",
                    message: "no part verifies, so the image is unknown: name the cut with \
                              --tiles N"
                        .to_string(),
                });
            }
        };
        for line in missing.lines() {
            println!("{line}");
        }
        if missing.is_empty() {
            eprintln!("fuji: nothing is missing: the parts cover the image");
        }
        return Ok(());
    }
    let Some(output) = &args.output else {
        return Err(Error::Argument {
            flag: "--output",
            message: "name the merged image".to_string(),
        });
    };
    image::Format::of(output)?;
    let mut outs: Vec<(&'static str, &Path)> = vec![("--output", output)];
    if let Some(stats) = &args.stats {
        outs.push(("--stats", stats));
    }
    let inputs: Vec<&Path> = paths.iter().map(PathBuf::as_path).collect();
    fuji_harness::outputs::check(&outs, &inputs)?;
    let (frame, mut report) = merge::merge(&paths, args.tiles)?;
    image::write(output, &frame)?;
    report.output = output.display().to_string();
    println!(
        "merged {} parts of {} ({}x{}) into {}",
        report.parts.len(),
        report.scene,
        frame.width,
        frame.height,
        output.display()
    );
    if let Some(path) = &args.stats {
        write_json(path, &report)?;
    }
    Ok(())
}

fn run_slurm(args: &SlurmArgs) -> Result<()> {
    if args.scenes.len() > 1 {
        let text = args.output.display().to_string();
        if !text.contains("{frame}") && !text.contains("{scene}") {
            return Err(Error::Argument {
                flag: "--output",
                message: format!(
                    "{text}: with {} scenes, the output names each frame's image with {{frame}} \
                     or {{scene}}",
                    args.scenes.len()
                ),
            });
        }
    }
    let frames: Vec<farm::Frame> = args
        .scenes
        .iter()
        .enumerate()
        .map(|(i, scene)| farm::Frame {
            scene: scene.clone(),
            output: farm::frame_output(&args.output, i, scene),
        })
        .collect();
    // Every frame must load, its image must hold the pieces, and its output must be writable
    // and distinct, before anything is queued.
    let overrides = args.image.overrides();
    let mut outs: Vec<(&'static str, &Path)> = Vec::new();
    for f in &frames {
        image::Format::of(&f.output)?;
        let built = build::load(Some(&f.scene), &overrides)?;
        region::pieces(built.settings.width, built.settings.height, args.tasks).map_err(
            |message| Error::Argument {
                flag: "--tasks",
                message: format!("{}: {message}", f.scene.display()),
            },
        )?;
        outs.push(("--output", &f.output));
    }
    // The merged images' folders are made now, so that the check below can try them.
    for f in &frames {
        if let Some(parent) = f.output.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(|source| Error::Write {
                path: parent.to_path_buf(),
                source,
            })?;
        }
    }
    let inputs: Vec<&Path> = args.scenes.iter().map(PathBuf::as_path).collect();
    fuji_harness::outputs::check(&outs, &inputs)?;

    let workdir =
        std::env::current_dir().map_err(|e| Error::Farm(format!("no work folder: {e}")))?;
    let absolute = |p: &Path| {
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            workdir.join(p)
        }
    };
    let dir = args
        .dir
        .clone()
        .unwrap_or_else(|| frames[0].output.with_extension("farm"));
    let fuji = std::env::current_exe()
        .map_err(|e| Error::Farm(format!("cannot find the fuji binary: {e}")))?;
    let plan = farm::Plan {
        frames,
        tasks: args.tasks,
        dir: absolute(&dir),
        workdir: workdir.clone(),
        fuji,
        render_flags: args.image.flags(),
        partition: args.partition.clone(),
        time: args.time.clone(),
        cpus_per_task: args.cpus_per_task,
        name: "fuji".to_string(),
    };
    let (render_script, merge_script) = plan.write()?;
    println!(
        "wrote {} ({} tasks: {} frame(s) x {} pieces) and {}",
        render_script.display(),
        plan.frames.len() as u64 * u64::from(plan.tasks),
        plan.frames.len(),
        plan.tasks,
        merge_script.display()
    );
    if args.submit {
        let ids = farm::submit(&plan, &render_script, &merge_script, args.wait)?;
        println!(
            "submitted render array {} and merge {}",
            ids.render, ids.merge
        );
        if args.wait {
            for f in &plan.frames {
                println!("merged {}", f.output.display());
            }
        }
    }
    Ok(())
}

fn run_compare(args: &CompareArgs) -> Result<()> {
    if let Some(diff) = &args.diff {
        if image::Format::of(diff)? != image::Format::Png {
            return Err(Error::Argument {
                flag: "--diff",
                message: format!("{}: the heat map is a PNG: name it .png", diff.display()),
            });
        }
        fuji_harness::outputs::check(&[("--diff", diff)], &[&args.a, &args.b])?;
    }
    let a = image::read(&args.a)?;
    let b = image::read(&args.b)?;
    let result = compare::compare(&a, &b).map_err(|message| Error::Image {
        path: args.b.clone(),
        message,
    })?;
    if let Some(path) = &args.diff {
        compare::write_heat_map(path, &a, &b)?;
    }
    let json = serde_json::to_string(&result)
        .map_err(|e| Error::Render(format!("cannot encode the comparison: {e}")))?;
    println!("{json}");
    Ok(())
}

fn run_study(args: &StudyArgs) -> Result<()> {
    let vary = args
        .vary
        .iter()
        .map(|v| knobs::parse_vary(v))
        .collect::<Result<Vec<_>>>()?;
    let mut reference = Vec::new();
    for r in &args.reference {
        let v = knobs::parse_vary(r)?;
        let [value] = v.values.as_slice() else {
            return Err(Error::Argument {
                flag: "--reference",
                message: format!("expected one value, found `{r}`"),
            });
        };
        reference.push((v.knob, value.clone()));
    }
    let stem = args
        .scene
        .as_deref()
        .and_then(|p| p.file_stem())
        .map_or_else(
            || "default".to_string(),
            |s| s.to_string_lossy().into_owned(),
        );
    let study = Study {
        scene: args.scene.clone(),
        vary,
        reference,
        runs: usize::from(args.runs),
        overrides: Overrides {
            width: args.width,
            height: args.height,
            seed: args.seed,
            ..Overrides::default()
        },
        out: args
            .output
            .clone()
            .unwrap_or_else(|| PathBuf::from("target").join("study").join(&stem)),
        threads: args.threads.map(usize::from),
    };
    let rows = sweep::run(&study)?;
    let names: Vec<&str> = study.vary.iter().map(|v| v.knob.name()).collect();
    println!(
        "| {} | seconds | rmse | psnr | max | Pareto |",
        names.join(" | ")
    );
    println!("|{}", " --- |".repeat(names.len() + 5));
    for r in &rows {
        println!(
            "| {} | {:.3} | {:.3e} | {} | {:.3e} | {} |",
            r.values.join(" | "),
            r.seconds,
            r.rmse,
            r.psnr.map_or("exact".to_string(), |p| format!("{p:.1}")),
            r.max_abs,
            if r.pareto { "yes" } else { "" }
        );
    }
    println!(
        "wrote {} and {}",
        study.out.join("study.csv").display(),
        study.out.join("study.svg").display()
    );
    Ok(())
}

fn run(cli: &Cli) -> Result<()> {
    match &cli.command {
        None => run_render(&cli.render),
        Some(Command::Render(args)) => run_render(args),
        Some(Command::Example) => {
            print!("{DEFAULT_SCENE}");
            Ok(())
        }
        Some(Command::Compare(args)) => run_compare(args),
        Some(Command::Study(args)) => run_study(args),
        Some(Command::Rays(args)) => run_rays(args),
        Some(Command::Merge(args)) => run_merge(args),
        Some(Command::Farm(FarmCommand::Slurm(args))) => run_slurm(args),
    }
}

fn run_rays(args: &RaysArgs) -> Result<()> {
    let threads = args
        .threads
        .map(usize::from)
        .unwrap_or_else(rayon::current_num_threads);
    let s = fuji_harness::rays::run(
        &args.geometry,
        &args.rays,
        args.any,
        args.out.as_deref(),
        threads,
    )?;
    let query = if args.any { "any hit" } else { "closest hit" };
    println!(
        "{} rays ({query}) in {:.3} s on {threads} thread(s): {:.2} Mrays/s; {} hit ({:.1} %), \
         {} not traceable; grid over {} triangles built in {:.1} ms",
        s.rays,
        s.trace_s,
        s.mrays_per_second(),
        s.hits,
        100.0 * s.hits as f64 / (s.rays.max(1)) as f64,
        s.invalid,
        s.triangles,
        s.build_ms
    );
    if let Some(out) = &args.out {
        println!("wrote {}", out.display());
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Err(e) = fuji_harness::interrupt::install() {
        eprintln!("fuji: warning: {e}");
    }
    match run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fuji: error: {e}");
            ExitCode::FAILURE
        }
    }
}
