//! Does the evenly spread disc table beat plain random points at an equal number of shadow
//! rays? Renders `golden/soft_shadows.toml` with 1 to 64 shadow rays per light, with the table
//! and with uniform random disc points, and prints each image's error against a converged render
//! (1,024 rays per light) with the same pixel samples, as a Markdown table.
//!
//! `cargo run --release -p fuji-harness --example soft_shadow_study`

use fuji_harness::accel::BuiltGrid;
use fuji_harness::build::{self, Overrides};
use fuji_harness::compare::compare;
use fuji_harness::render::{self, Frame, Options};
use fuji_kernel::accel::Accel;
use fuji_kernel::light::DiscSampling;
use std::path::Path;

fn render_with(rays: u32, sampling: DiscSampling, seed: u64) -> Frame {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../golden/soft_shadows.toml");
    let overrides = Overrides {
        seed: Some(seed),
        ..Overrides::default()
    };
    let mut built = build::load(Some(&path), &overrides).expect("scene");
    for light in &mut built.lights {
        light.shadow_rays = rays;
    }
    built.settings.disc_sampling = sampling;
    let grid = BuiltGrid::build(&built.triangles, &built.grid).expect("grid");
    let scene = built.scene(Accel::Grid(grid.grid())).expect("scene");
    render::render(&scene, &Options::default())
        .expect("render")
        .0
}

fn main() {
    let seeds = [1u64, 2, 3];
    let reference: Vec<Frame> = seeds
        .iter()
        .map(|&s| render_with(1024, DiscSampling::Table, s))
        .collect();
    println!("| shadow rays | table rmse | random rmse | random / table |");
    println!("| ---: | ---: | ---: | ---: |");
    for rays in [1u32, 2, 4, 8, 16, 32, 64] {
        let rmse = |sampling| {
            seeds
                .iter()
                .zip(&reference)
                .map(|(&s, r)| {
                    compare(&render_with(rays, sampling, s), r)
                        .expect("same size")
                        .rmse
                })
                .sum::<f64>()
                / seeds.len() as f64
        };
        let (table, random) = (rmse(DiscSampling::Table), rmse(DiscSampling::Random));
        println!(
            "| {rays} | {table:.3e} | {random:.3e} | {:.2} |",
            random / table
        );
    }
}
