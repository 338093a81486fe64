//! Photon maps on the Cornell box (golden/cornell.toml): photons traced per second (2 threads),
//! kd-tree build time, memory per photon, and the time of one radiance estimate, for several
//! photon counts. Prints a Markdown table of medians over interleaved rounds.
//!
//! `cargo run --release -p fuji-harness --example photon_study [ROUNDS]`

use fuji_harness::accel::Accels;
use fuji_harness::build::{Overrides, Source};
use fuji_harness::photons::BuiltPhotons;
use fuji_harness::study::median;
use fuji_kernel::Vec3;
use fuji_kernel::photon::estimate::radiance;
use fuji_kernel::rng::{Stream, unit_f32};
use std::path::PathBuf;
use std::time::Instant;

fn main() {
    let rounds: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(3);
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../golden/cornell.toml");
    let mut built = Source::read(&path)
        .and_then(|s| s.build(&Overrides::default()))
        .expect("the Cornell box");
    built.photons.count = 0;
    let accels = Accels::build(&built, true).expect("grids");
    let scene = accels.scene(&built).expect("scene");
    let counts = [50_000u32, 200_000, 800_000];
    let mut trace = vec![Vec::new(); counts.len()];
    let mut build = vec![Vec::new(); counts.len()];
    let mut query = vec![Vec::new(); counts.len()];
    let mut stored = vec![0usize; counts.len()];
    let queries = 100_000u32;
    for _ in 0..rounds {
        for (i, &count) in counts.iter().enumerate() {
            let settings = fuji_harness::photons::PhotonSettings {
                count,
                ..built.photons
            };
            let maps = BuiltPhotons::build(&scene, &settings).expect("photon maps");
            trace[i].push(maps.trace_ms);
            build[i].push(maps.build_ms);
            stored[i] = maps.caustic.len() + maps.global.len();
            let gather = maps.maps().global_gather;
            // Estimates at points of the box's floor, one thread.
            let start = Instant::now();
            let mut sum = Vec3::ZERO;
            for q in 0..queries {
                let s = Stream::new(9, q, 0);
                let p = Vec3::new(unit_f32(s.bits(0)) * 5.5, 0.0, unit_f32(s.bits(1)) * 5.5);
                sum += radiance(&maps.global, gather, p, Vec3::Y, Vec3::ONE);
            }
            query[i].push(start.elapsed().as_secs_f64() * 1e9 / f64::from(queries));
            assert!(sum.is_finite());
        }
    }
    println!(
        "| photons emitted | stored | Mphotons/s traced | kd-tree build (ms) | memory (MB) | estimate (µs, k = {}) |",
        built.photons.gather
    );
    println!("| ---: | ---: | ---: | ---: | ---: | ---: |");
    for (i, &count) in counts.iter().enumerate() {
        let t = median(trace[i].clone());
        println!(
            "| {count} | {} | {:.2} | {:.1} | {:.1} | {:.2} |",
            stored[i],
            f64::from(count) / (t * 1e3),
            median(build[i].clone()),
            (stored[i] * std::mem::size_of::<fuji_kernel::photon::Photon>()) as f64 / 1e6,
            median(query[i].clone()) / 1e3
        );
    }
}
