//! Primary visibility: the scanline pass against ray-cast primaries through the grid, on the same
//! image and the same samples, one thread, for the Stanford bunny and for sixteen of them (1.1 M
//! triangles). Prints a Markdown table of median times over interleaved rounds, and the share of
//! samples on which the two disagree.
//!
//! `cargo run --release -p fuji-harness --example scanline_study [ROUNDS]`

use fuji_harness::accel::Accels;
use fuji_harness::build::{Built, Source};
use fuji_harness::render::{scanline_visibility, traced_visibility};
use fuji_harness::study::median;
use fuji_kernel::scene::Scene;
use std::time::Instant;

fn scene_text(copies: u32) -> String {
    let bunny = fuji_harness::study::models_dir().join("stanford-bunny.obj");
    let side = (copies as f32).sqrt().ceil() as u32;
    let mut objects = String::new();
    for k in 0..copies {
        let (i, j) = ((k % side) as f32, (k / side) as f32);
        let offset = (side as f32 - 1.0) * 0.5;
        objects += &format!(
            "[[objects]]\nshape = \"mesh\"\npath = \"{}\"\ntransform = {{ scale = 10.0, translate = [{}, -0.2, {}] }}\n",
            bunny.display(),
            0.17 + (i - offset) * 1.6,
            -(j - offset) * 1.6 - offset * 1.6,
        );
    }
    let distance = 2.6 + (side as f32 - 1.0) * 2.4;
    format!(
        "[render]\nwidth = 640\nheight = 480\nspp = 4\n[camera]\nposition = [0.0, {}, {distance}]\nlook_at = [0.0, 0.5, {}]\nfov = 38\n[[objects]]\nshape = \"quad\"\ntransform = {{ scale = 40.0, translate = [0.0, 0.13, 0.0] }}\n{objects}",
        1.05 + (side as f32 - 1.0) * 0.8,
        -((side as f32 - 1.0) * 0.8)
    )
}

fn load(text: String) -> Built {
    Source::inline("<scanline study>", text)
        .build(&Default::default())
        .expect("build")
}

/// Seconds for the scanline pass over the whole image (binning included), and its visibility.
fn scanline(scene: &Scene) -> (f64, Vec<u32>) {
    let start = Instant::now();
    let v = scanline_visibility(scene).expect("scanline");
    (start.elapsed().as_secs_f64(), v)
}

/// Seconds for ray-casting every camera sample through the grid, and its visibility.
fn traced(scene: &Scene) -> (f64, Vec<u32>) {
    let start = Instant::now();
    let v = traced_visibility(scene).expect("traced");
    (start.elapsed().as_secs_f64(), v)
}

fn main() {
    let rounds: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(3);
    println!(
        "| scene | triangles | samples | ray cast (s) | scanline (s) | scanline Msamples/s | speed-up | differing samples |"
    );
    println!("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |");
    for (name, copies) in [("bunny", 1u32), ("16 bunnies", 16)] {
        let built = load(scene_text(copies));
        let accels = Accels::build(&built, true).expect("grid");
        let scene = accels.scene(&built).expect("scene");
        let (mut tr, mut ts) = (Vec::new(), Vec::new());
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for _ in 0..rounds {
            let (t, v) = traced(&scene);
            tr.push(t);
            a = v;
            let (t, v) = scanline(&scene);
            ts.push(t);
            b = v;
        }
        let differ = a.iter().zip(&b).filter(|(x, y)| x != y).count();
        let (tr, ts) = (median(tr), median(ts));
        println!(
            "| {name} | {} | {} | {tr:.3} | {ts:.3} | {:.2} | {:.2}x | {differ} ({:.3} %) |",
            built.triangles.len(),
            a.len(),
            a.len() as f64 / ts / 1e6,
            tr / ts,
            100.0 * differ as f64 / a.len() as f64
        );
    }
}
