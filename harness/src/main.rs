//! `fuji`: render scenes, print the default scene, compare images.

use clap::{Args, Parser, Subcommand, ValueEnum};
use fuji_harness::accel::Accels;
use fuji_harness::build::{self, Overrides};
use fuji_harness::error::{Error, Result};
use fuji_harness::render::{self, Options, Primary};
use fuji_harness::stats::{Memory, MotionReport, PhotonReport, Rays, Report, Times};
use fuji_harness::sweep::{self, Study};
use fuji_harness::{DEFAULT_SCENE, compare, image, knobs};
use fuji_kernel::motion::Stages;
use std::path::PathBuf;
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
    /// pixel sample), photons, photon_gather, photon_radius; caustics=photons uses photon maps.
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

#[derive(Args, Debug, Clone)]
struct RenderArgs {
    /// The scene file (TOML); the built-in scene if omitted.
    scene: Option<PathBuf>,
    /// The output image, .png (8-bit sRGB) or .exr (linear float).
    #[arg(short, long, default_value = "fuji.png")]
    output: PathBuf,
    /// Samples per pixel, replacing the scene's.
    #[arg(long)]
    spp: Option<u32>,
    /// Seed, replacing the scene's.
    #[arg(long)]
    seed: Option<u64>,
    /// Worker threads (default: one per core). The image does not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
    threads: Option<u16>,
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
    /// Write statistics (rays by kind, triangles, time per phase) as JSON to this file.
    #[arg(long, value_name = "FILE.json")]
    stats: Option<PathBuf>,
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

fn ms(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}

fn run_render(args: &RenderArgs) -> Result<()> {
    // Refuse an unknown extension or an output that cannot be written, or would overwrite an
    // input, before spending time on the render.
    image::Format::of(&args.output)?;
    let mut outs: Vec<(&'static str, &std::path::Path)> = vec![("--output", &args.output)];
    if let Some(stats) = &args.stats {
        outs.push(("--stats", stats));
    }
    let inputs: Vec<&std::path::Path> = args.scene.iter().map(PathBuf::as_path).collect();
    fuji_harness::outputs::check(&outs, &inputs)?;
    let overrides = Overrides {
        width: args.width,
        height: args.height,
        spp: args.spp,
        seed: args.seed,
        grid_density: args.grid_density,
        motion_stages: Some(match args.motion_stages {
            MotionStagesArg::All => Stages::ALL,
            MotionStagesArg::Whole => Stages {
                whole: true,
                at_time: false,
            },
            MotionStagesArg::None => Stages::NONE,
        }),
    };
    let start = Instant::now();
    let built = build::load(args.scene.as_deref(), &overrides)?;
    let load_ms = ms(start);

    let start = Instant::now();
    let accels = Accels::build(&built, args.accel == AccelArg::Grid)?;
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
            primary: match args.primary {
                PrimaryArg::Auto => Primary::Auto,
                PrimaryArg::Scanline => Primary::Scanline,
                PrimaryArg::Ray => Primary::Ray,
            },
        },
    )?;
    let render_ms = ms(start);

    let start = Instant::now();
    image::write(&args.output, &frame)?;
    let write_ms = ms(start);

    let scene_name = args
        .scene
        .as_deref()
        .map_or_else(|| "<built-in>".to_string(), |p| p.display().to_string());
    let s = scene.settings();
    println!(
        "rendered {scene_name} ({}x{}, {} spp, {} triangles) to {} in {:.2} s",
        s.width,
        s.height,
        s.spp,
        built.triangles.len() + built.motion.triangles.len(),
        args.output.display(),
        render_ms / 1e3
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
            spp: s.spp,
            seed: s.seed,
            threads,
            accel: format!("{:?}", args.accel).to_lowercase(),
            triangles: built.triangles.len() + built.motion.triangles.len(),
            static_triangles: built.triangles.len(),
            lights: built.lights.len(),
            grid: accels
                .static_grid
                .as_ref()
                .map(|g| g.stats(built.triangles.len())),
            motion: MotionReport::new(
                scene.motion(),
                accels.motion_grid.as_ref(),
                ray_stats.motion,
            ),
            photons: PhotonReport::new(&accels.photons),
            memory: Memory::of(&built, &accels),
            rays: Rays::from(ray_stats).with_photons(&accels.photons.stats),
            non_finite_samples: ray_stats.non_finite_samples,
            mrays_per_second: ray_stats.total_rays() as f64 / (render_ms * 1e3).max(1e-9),
            time: Times {
                load_ms,
                accel_ms,
                render_ms,
                write_ms,
            },
        };
        let json = serde_json::to_string_pretty(&report)
            .map_err(|e| Error::Render(format!("cannot encode statistics: {e}")))?;
        image::write_bytes(path, format!("{json}\n").as_bytes())?;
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
    match run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fuji: error: {e}");
            ExitCode::FAILURE
        }
    }
}
