//! Measurements of the Fuji grid, printed as Markdown tables for `docs/performance.md`.
//!
//! - `cargo run --release -p fuji-harness --example grid_study -- scaling`: build time and
//!   traversal throughput from 1 k to 1 M triangles (icospheres and bunny instances), and the
//!   teapot in a stadium.
//! - `cargo run --release -p fuji-harness --example grid_study -- params`: the density and
//!   nesting threshold, swept on the bunny and on a teapot in a stadium.
//! - `... -- profile`: a steady build-and-walk load on the bunny, for `perf record`.
//! - `... -- build [MESH] [N]`: the best of `N` (8) builds of a mesh of `assets/models` (the
//!   bunny), with its grid's size: the build alone, for comparing two builds of the program.
//!
//! One thread throughout, on the grid the harness traces (over a copy of the triangles in the
//! walk's order, the copy's making counted in the build). Throughput is closest-hit over
//! incoherent chords through the scene's box and coherent camera rays at it, on a grid padded
//! for the farthest of their origins.

use fuji_harness::memory::Budget;
use fuji_harness::ordered::BuiltOrdered;
use fuji_harness::study::{bounds, camera_rays, chords, model as load_model};
use fuji_kernel::Vec3;
use fuji_kernel::grid::GridParams;
use fuji_kernel::ray::Ray;
use fuji_kernel::shapes::{icosphere_len, icosphere_triangle};
use fuji_kernel::triangle::Triangle;
use std::time::Instant;

fn model(name: &str) -> Vec<Triangle> {
    load_model(name).expect("model loads")
}

struct Measure {
    build_ms: f64,
    refs_per_tri: f64,
    mib: f64,
    levels: usize,
    chords: f64,
    camera: f64,
}

/// The grid the harness traces: over a copy of the triangles in the walk's order.
fn grid_of(tris: &[Triangle], params: &GridParams) -> BuiltOrdered {
    BuiltOrdered::build_within(tris, params, "the grid", Budget::from_env()).expect("grid")
}

fn mrays(tris: &[Triangle], grid: &BuiltOrdered, rays: &[Ray]) -> f64 {
    let g = grid.accel();
    // Best of three, to shed the noise of a shared machine.
    (0..3)
        .map(|_| {
            let start = Instant::now();
            let hits = rays
                .iter()
                .filter(|r| g.closest_hit(tris, r).is_some())
                .count();
            std::hint::black_box(hits);
            rays.len() as f64 / start.elapsed().as_secs_f64() / 1e6
        })
        .fold(0.0, f64::max)
}

fn measure(tris: &[Triangle], params: &GridParams) -> Measure {
    let b = bounds(tris);
    let (chords, camera) = (chords(&b, 20_000), camera_rays(&b, 128));
    // Padded for the farthest origin, as `fuji rays` and the renderer pad theirs.
    let reach = chords
        .iter()
        .chain(&camera)
        .map(|r| r.origin.abs().max_element())
        .fold(0.0f32, f32::max);
    let params = GridParams { reach, ..*params };
    let start = Instant::now();
    let grid = grid_of(tris, &params);
    let build_ms = start.elapsed().as_secs_f64() * 1e3;
    let stats = grid.stats(tris.len());
    Measure {
        build_ms,
        refs_per_tri: stats.refs_per_triangle,
        mib: (stats.bytes + grid.copy_bytes()) as f64 / (1 << 20) as f64,
        levels: stats.levels,
        chords: mrays(tris, &grid, &chords),
        camera: mrays(tris, &grid, &camera),
    }
}

fn icosphere(level: u32) -> Vec<Triangle> {
    (0..icosphere_len(level).unwrap_or(0))
        .filter_map(|k| icosphere_triangle(level, k))
        .collect()
}

fn instances(base: &[Triangle], per_side: u32) -> Vec<Triangle> {
    let step = bounds(base).extent() * 1.1;
    let mut out = Vec::with_capacity(base.len() * (per_side * per_side) as usize);
    for i in 0..per_side {
        for j in 0..per_side {
            let offset = Vec3::new(step.x * i as f32, 0.0, step.z * j as f32);
            out.extend(base.iter().map(|t| Triangle {
                v: t.v.map(|v| v + offset),
            }));
        }
    }
    out
}

fn stadium() -> Vec<Triangle> {
    let mut tris: Vec<Triangle> = model("teapot.obj")
        .into_iter()
        .map(|t| Triangle {
            v: t.v.map(|v| v * 0.01),
        })
        .collect();
    let s = 500.0;
    let (a, b, c, d) = (
        Vec3::new(-s, 0.0, -s),
        Vec3::new(-s, 0.0, s),
        Vec3::new(s, 0.0, s),
        Vec3::new(s, 0.0, -s),
    );
    tris.push(Triangle::new(a, b, c));
    tris.push(Triangle::new(a, c, d));
    tris
}

fn scaling() {
    println!(
        "| scene | triangles | build ms | Mtri/s | refs/tri | MiB | levels | chords Mrays/s | camera Mrays/s |"
    );
    println!("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |");
    let bunny = model("stanford-bunny.obj");
    let mut scenes: Vec<(String, Vec<Triangle>)> = (3..=8)
        .map(|l| (format!("icosphere {l}"), icosphere(l)))
        .collect();
    for n in [1, 2, 4] {
        scenes.push((format!("bunny x{}", n * n), instances(&bunny, n)));
    }
    scenes.push(("teapot in a stadium".to_string(), stadium()));
    for (name, tris) in &scenes {
        let m = measure(tris, &GridParams::DEFAULT);
        println!(
            "| {name} | {} | {:.1} | {:.2} | {:.2} | {:.1} | {} | {:.2} | {:.2} |",
            tris.len(),
            m.build_ms,
            tris.len() as f64 / m.build_ms / 1e3,
            m.refs_per_tri,
            m.mib,
            m.levels,
            m.chords,
            m.camera
        );
    }
}

fn params() {
    let scenes = [
        ("bunny", model("stanford-bunny.obj")),
        ("teapot in a stadium", stadium()),
    ];
    for (name, tris) in &scenes {
        println!("\n{name} ({} triangles)\n", tris.len());
        println!(
            "| density | max_leaf | build ms | refs/tri | MiB | levels | chords Mrays/s | camera Mrays/s |"
        );
        println!("| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |");
        for density in [0.5f32, 1.0, 2.0, 4.0, 8.0] {
            for max_leaf in [4u32, 16, 64, u32::MAX] {
                let p = GridParams {
                    density,
                    nested_density: density,
                    max_leaf,
                    ..GridParams::DEFAULT
                };
                let m = measure(tris, &p);
                let leaf = if max_leaf == u32::MAX {
                    "none".to_string()
                } else {
                    max_leaf.to_string()
                };
                println!(
                    "| {density} | {leaf} | {:.1} | {:.2} | {:.1} | {} | {:.2} | {:.2} |",
                    m.build_ms, m.refs_per_tri, m.mib, m.levels, m.chords, m.camera
                );
            }
        }
    }
}

/// A steady load for a profiler: the bunny's grid, built ten times, then walked by chords.
fn profile() {
    let tris = model("stanford-bunny.obj");
    let mut grid = grid_of(&tris, &GridParams::DEFAULT);
    for _ in 0..9 {
        grid = grid_of(&tris, &GridParams::DEFAULT);
    }
    let rays = chords(&bounds(&tris), 20_000);
    let total: f64 = (0..10).map(|_| mrays(&tris, &grid, &rays)).sum();
    println!("{:.2} Mrays/s", total / 10.0);
}

/// The best of `n` builds of `name`'s grid, and the grid's size.
fn build(name: &str, n: usize) {
    let tris = model(name);
    let mut best = f64::INFINITY;
    let mut grid = None;
    for _ in 0..n.max(1) {
        let start = Instant::now();
        let built = grid_of(&tris, &GridParams::DEFAULT);
        best = best.min(start.elapsed().as_secs_f64());
        grid = Some(built);
    }
    if let Some(grid) = grid {
        let stats = grid.stats(tris.len());
        println!(
            "{name}: {} triangles, best of {n} builds {:.1} ms ({:.2} Mtri/s), {} levels, {} references",
            tris.len(),
            best * 1e3,
            tris.len() as f64 / best / 1e6,
            stats.levels,
            stats.refs
        );
    }
}

fn main() {
    // The harness builds nested levels on all threads; the study measures one core.
    if let Err(e) = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build_global()
    {
        eprintln!("grid_study: {e}");
        return;
    }
    match std::env::args().nth(1).as_deref() {
        Some("scaling") => scaling(),
        Some("params") => params(),
        Some("profile") => profile(),
        Some("build") => {
            let mut args = std::env::args().skip(2);
            let name = args
                .next()
                .unwrap_or_else(|| "stanford-bunny.obj".to_string());
            build(&name, args.next().and_then(|n| n.parse().ok()).unwrap_or(8));
        }
        _ => eprintln!("usage: grid_study scaling|params|profile|build [MESH] [N]"),
    }
}
