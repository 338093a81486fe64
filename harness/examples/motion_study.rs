//! What motion blur costs: the Stanford bunny moving over a floor, rendered with its motion and
//! frozen at mid-frame (the same scene, static), for small and large motion, rigid and deforming:
//! with one moving grid over the whole frame, with the time slabs the motion asks for, and with
//! the default (objects keyed by whole transforms walked in their rest pose, the rest in slabs),
//! and with the default the whole-motion sphere alone and neither sphere (the ablation).
//! Prints a Markdown table of median render times (each variant timed in turn, round after round,
//! so that the machine's drift hits all alike), the grid build times (one build each), the MB
//! test counters and the memory of geometry and grids against the static scene's.
//!
//! `cargo run --release -p fuji-harness --example motion_study [ROUNDS [CASE]]` (CASE: a part of
//! a case's name, to run that case alone); `motion_study scaling` prints the build time against
//! the triangle count for a fixed motion instead.

use fuji_harness::accel::Accels;
use fuji_harness::build::{Built, Source};
use fuji_harness::render::{self, Options};
use fuji_harness::study::median;
use fuji_kernel::motion::{MotionStats, Stages};
use fuji_kernel::scene::{Scene, Settings};
use std::time::Instant;

fn scene(motion: &str) -> String {
    let bunny = fuji_harness::study::models_dir().join("stanford-bunny.obj");
    format!(
        r#"
[render]
width = 320
height = 240
spp = 8
seed = 5
max_depth = 1
background = [0.25, 0.3, 0.38]

[camera]
position = [0.0, 1.05, 2.6]
look_at = [0.0, 0.8, 0.0]
fov = 38
shutter = [0.0, 1.0]

[materials.clay]
diffuse = [0.8, 0.68, 0.55]

[[lights]]
position = [2.0, 4.0, 3.0]
intensity = 45.0

[[objects]]
shape = "quad"
transform = {{ scale = 8.0, translate = [0.0, 0.13, 0.0] }}

[[objects]]
shape = "mesh"
path = "{}"
material = "clay"
{motion}
"#,
        bunny.display()
    )
}

fn translate(dx: f32) -> String {
    format!(
        "motion = {{ transforms = [ {{ scale = 10.0, translate = [{}, -0.2, 0.0] }}, {{ scale = 10.0, translate = [{}, -0.2, 0.0] }} ] }}",
        0.17 - dx / 2.0,
        0.17 + dx / 2.0
    )
}

fn spin(degrees: f32) -> String {
    let keys: Vec<String> = (0..5)
        .map(|k| {
            let a = degrees * (k as f32 / 4.0 - 0.5);
            format!("{{ scale = 10.0, rotate = [0.0, {a}, 0.0], translate = [0.17, -0.2, 0.0] }}")
        })
        .collect();
    format!("motion = {{ transforms = [ {} ] }}", keys.join(", "))
}

fn twist(degrees_per_unit: f32) -> String {
    format!(
        "transform = {{ scale = 10.0, translate = [0.17, -0.2, 0.0] }}\nmotion = {{ twist = [0.0, {}, {}] }}",
        degrees_per_unit / 2.0,
        degrees_per_unit
    )
}

fn load(text: String) -> Built {
    Source::inline("<motion study>", text)
        .build(&Default::default())
        .expect("build")
}

/// Seconds to render `scene` with sphere stages `stages`, and the MB counters.
fn time(scene: &Scene, stages: Stages) -> (f64, MotionStats) {
    let settings = Settings {
        motion_stages: stages,
        ..*scene.settings()
    };
    let scene = scene.with_settings(settings).expect("settings");
    let start = Instant::now();
    let (_, stats) = render::render(&scene, &Options::default()).expect("render");
    (start.elapsed().as_secs_f64(), stats.motion)
}

/// The grids of `built` and the seconds they took.
fn build_grids(built: &Built) -> (Accels, f64) {
    let start = Instant::now();
    let accels = Accels::build(built, true).expect("grid");
    (accels, start.elapsed().as_secs_f64())
}

/// Bytes the scene's geometry and grids hold.
fn bytes(built: &Built, accels: &Accels) -> usize {
    let m = fuji_harness::stats::Memory::of(built, accels);
    m.triangles + m.shading + m.motion + m.grid + m.motion_grid + m.rest_pose_grids
}

/// Build time against the triangle count for a fixed motion: an icosphere of radius 1 moving by
/// half its radius over the frame, subdivided 4 to 7 times (5,120 to 327,680 triangles), with one
/// moving grid, with time slabs, and walked in its rest pose (the default).
fn scaling() {
    println!(
        "| triangles | static build (ms) | one grid: build (ms) | ns per triangle | refs per MB triangle | time slabs | build (ms) | ns per triangle | refs per MB triangle | rest pose: build (ms) | ns per triangle | refs per MB triangle |"
    );
    println!(
        "| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
    );
    for subdivisions in 4..=7 {
        let text = |object: &str| {
            format!(
                "[camera]\nposition = [0.0, 0.5, 5.0]\nlook_at = [0.0, 0.0, 0.0]\n\n\
                 [[objects]]\nshape = \"icosphere\"\nsubdivisions = {subdivisions}\n{object}\n"
            )
        };
        let frozen = load(text(""));
        let moving = load(text(
            "motion = { transforms = [ { translate = [-0.25, 0.0, 0.0] }, { translate = [0.25, 0.0, 0.0] } ] }",
        ));
        let n = moving.motion.triangles.len();
        let (_, frozen_build) = build_grids(&frozen);
        let (posed_grids, posed_build) = build_grids(&moving);
        let mut moving = moving.without_rest_poses().expect("slabs");
        let (slab_grids, slab_build) = build_grids(&moving);
        moving.time_slabs = Some(1);
        let (one_grids, one_build) = build_grids(&moving);
        let refs = |a: &Accels| {
            let count = |g: &Option<fuji_harness::accel::BuiltGrid>| {
                g.as_ref().map_or(0, |g| g.stats(n).refs)
            };
            (count(&a.motion_grid) + count(&a.rest_pose_grids)) as f64 / n as f64
        };
        let slabs = slab_grids.motion_grid.as_ref().map_or(1, |g| g.slabs());
        let per = |s: f64| s * 1e9 / n as f64;
        println!(
            "| {n} | {:.1} | {:.0} | {:.0} | {:.1} | {slabs} | {:.0} | {:.0} | {:.1} | {:.1} | {:.0} | {:.1} |",
            frozen_build * 1e3,
            one_build * 1e3,
            per(one_build),
            refs(&one_grids),
            slab_build * 1e3,
            per(slab_build),
            refs(&slab_grids),
            posed_build * 1e3,
            per(posed_build),
            refs(&posed_grids),
        );
    }
}

fn main() {
    if std::env::args().nth(1).as_deref() == Some("scaling") {
        return scaling();
    }
    let rounds: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(5);
    let only = std::env::args().nth(2).unwrap_or_default();
    let whole_only = Stages {
        whole: true,
        at_time: false,
    };
    let cases = [
        ("translate 0.02 (small)", translate(0.02)),
        ("translate 0.3 (large)", translate(0.3)),
        ("spin 1.5 degrees (small)", spin(1.5)),
        ("spin 20 degrees (large)", spin(20.0)),
        ("spin 30 degrees (large)", spin(30.0)),
        ("twist 20 deg/unit (small)", twist(20.0)),
        ("twist 200 deg/unit (large)", twist(200.0)),
    ];
    println!(
        "| motion | static render (s) / build (s) | one grid: render / build (s) | refs per MB triangle | time slabs | render / build (s) | refs per MB triangle | rest poses | render / build (s) (x static build) | refs per MB triangle | MB tests per camera ray | memory (x static) | whole sphere only / no sphere | load (s): rest poses / none |"
    );
    println!(
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
    );
    for (name, motion) in cases.into_iter().filter(|(n, _)| n.contains(&only)) {
        let started = Instant::now();
        let posed = load(scene(&motion));
        let posed_load = started.elapsed().as_secs_f64();
        let started = Instant::now();
        load(format!("[grid]\nrest_poses = false\n{}", scene(&motion)));
        let plain_load = started.elapsed().as_secs_f64();
        let frozen = posed.posed(0.5).expect("posed");
        let (frozen_grids, frozen_build) = build_grids(&frozen);
        let (posed_grids, posed_build) = build_grids(&posed);
        let slabbed = posed.without_rest_poses().expect("slabs");
        let (slab_grids, slab_build) = build_grids(&slabbed);
        let slabs = slab_grids.motion_grid.as_ref().map_or(1, |g| g.slabs());
        let mut one = slabbed.clone();
        one.time_slabs = Some(1);
        let (one_grids, one_build) = build_grids(&one);
        let n = posed.motion.triangles.len();
        let refs = |a: &Accels| {
            let count = |g: &Option<fuji_harness::accel::BuiltGrid>| {
                g.as_ref().map_or(0, |g| g.stats(n).refs)
            };
            (count(&a.motion_grid) + count(&a.rest_pose_grids)) as f64 / n as f64
        };
        let frozen_scene = frozen_grids.scene(&frozen).expect("scene");
        let one_scene = one_grids.scene(&one).expect("scene");
        let slab_scene = slab_grids.scene(&slabbed).expect("scene");
        let posed_scene = posed_grids.scene(&posed).expect("scene");
        let variants: [(&Scene, Stages); 6] = [
            (&frozen_scene, Stages::ALL),
            (&one_scene, Stages::ALL),
            (&slab_scene, Stages::ALL),
            (&posed_scene, Stages::ALL),
            (&posed_scene, whole_only),
            (&posed_scene, Stages::NONE),
        ];
        let mut times = vec![Vec::new(); variants.len()];
        let mut stats = MotionStats::default();
        for _ in 0..rounds {
            for (i, (scene, st)) in variants.iter().enumerate() {
                let (t, s) = time(scene, *st);
                times[i].push(t);
                if i == 3 {
                    stats = s;
                }
            }
        }
        let t: Vec<f64> = times.into_iter().map(median).collect();
        let camera = f64::from(posed.settings.width * posed.settings.height * posed.settings.spp);
        println!(
            "| {name} | {:.3} / {:.3} | {:.2}x / {:.2} | {:.1} | {slabs} | {:.2}x / {:.2} | {:.1} | {} | **{:.2}x** / {:.2} ({:.1}x) | {:.1} | {:.1} | {:.2} | {:.2}x / {:.2}x | {posed_load:.2} / {plain_load:.2} |",
            t[0],
            frozen_build,
            t[1] / t[0],
            one_build,
            refs(&one_grids),
            t[2] / t[0],
            slab_build,
            refs(&slab_grids),
            posed_grids.frames.len(),
            t[3] / t[0],
            posed_build,
            posed_build / frozen_build,
            refs(&posed_grids),
            stats.tests as f64 / camera,
            bytes(&posed, &posed_grids) as f64 / bytes(&frozen, &frozen_grids) as f64,
            t[4] / t[0],
            t[5] / t[0],
        );
    }
}
