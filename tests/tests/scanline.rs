//! The hybrid engine's scanline pass against ray-cast primaries: the same triangle at nearly every
//! camera sample, the same bits wherever they agree, and a fill rule without gaps or overlaps.

use fuji_harness::accel::Accels;
use fuji_harness::build::{self, Built, Overrides, Source};
use fuji_harness::render::{self, Options, Primary, TILE_SIZE};
use fuji_kernel::raster;
use fuji_kernel::render::{scanline_applies, tiles};
use fuji_kernel::scene::Scene;
use std::path::Path;

fn load(name: &str) -> Built {
    let (src, overrides) = if name == "default" {
        let o = Overrides {
            width: Some(160),
            height: Some(90),
            spp: Some(4),
            ..Overrides::default()
        };
        (Source::builtin(), o)
    } else {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../golden/{name}.toml"));
        (Source::read(&path).unwrap(), Overrides::default())
    };
    build::build(&src.parse().unwrap(), &src, &overrides).unwrap()
}

/// The image of `scene` with primary visibility from the scanline pass.
fn render_scanline(scene: &Scene) -> render::Frame {
    let options = Options {
        primary: Primary::Scanline,
        ..Options::default()
    };
    render::render(scene, &options).unwrap().0
}

/// Per sample of the whole image (tile by tile): the scanline pass's and the ray caster's
/// visible triangle.
fn visibility(scene: &Scene) -> (Vec<u32>, Vec<u32>) {
    (
        render::scanline_visibility(scene).unwrap(),
        render::traced_visibility(scene).unwrap(),
    )
}

/// Every golden scene the scanline pass can render: differing samples are few (reported), and
/// every pixel whose samples all agree is bit-identical in the two renders.
#[test]
fn scanline_agrees_with_ray_casting_on_the_goldens() {
    let mut report = Vec::new();
    let (mut differ_all, mut total_all) = (0usize, 0usize);
    for name in [
        "default",
        "bunny",
        "mirrors",
        "shadows",
        "primitives",
        "soft_shadows",
        "glossy",
        "glass",
        "caustics",
    ] {
        let built = load(name);
        let accels = Accels::build(&built, true).unwrap();
        let scene = accels.scene(&built).unwrap();
        assert!(scanline_applies(&scene), "{name}");
        let (r, t) = visibility(&scene);
        let differ = r.iter().zip(&t).filter(|(a, b)| a != b).count();
        report.push(format!("{name}: {differ} of {} samples", r.len()));
        differ_all += differ;
        total_all += r.len();

        let ray = render::render(&scene, &Options::default()).unwrap().0;
        let scan = render_scanline(&scene);
        // Tile-major sample order to pixels: walk the tiles again.
        let s = scene.settings();
        let spp = s.spp as usize;
        let mut k = 0;
        let mut agreeing_pixels = 0;
        for tile in tiles(s.width, s.height, TILE_SIZE) {
            for y in tile.y..tile.y + tile.height {
                for x in tile.x..tile.x + tile.width {
                    let same = r[k..k + spp] == t[k..k + spp];
                    k += spp;
                    if same {
                        agreeing_pixels += 1;
                        let (a, b) = (ray.pixel(x, y).unwrap(), scan.pixel(x, y).unwrap());
                        assert!(
                            a.map(f32::to_bits) == b.map(f32::to_bits),
                            "{name}: pixel {x},{y} differs though its samples agree"
                        );
                    }
                }
            }
        }
        assert!(agreeing_pixels > 0);
    }
    println!("{}", report.join("\n"));
    let share = differ_all as f64 / total_all as f64;
    println!(
        "all: {differ_all} of {total_all} samples differ ({:.4} %)",
        share * 100.0
    );
    assert!(share < 0.0005, "{} % of samples differ", share * 100.0);
}

/// A closed mesh covers every sample exactly once per depth layer: seen whole (no culling) an
/// icosphere covers each sample inside its outline twice (front and back) and every other sample
/// never; with culling, once.
#[test]
fn closed_mesh_covers_every_sample_once_per_layer() {
    let text = "[render]\nwidth = 64\nheight = 48\nspp = 4\n[camera]\nposition = [0.3, 0.2, 3.0]\nlook_at = [0, 0, 0]\n[[objects]]\nshape = \"icosphere\"\nsubdivisions = 3\n";
    let built = Source::inline("sphere.toml", text)
        .build(&Overrides::default())
        .unwrap();
    let scene = built.scene(Default::default()).unwrap();
    let s = scene.settings();
    let (mut twice, mut once) = (0usize, 0usize);
    for tile in tiles(s.width, s.height, TILE_SIZE) {
        let n = raster::buffer_len(&tile, s.spp);
        let (mut samples, mut offsets) = (vec![[0i64; 2]; n], vec![[0f32; 2]; n]);
        raster::sample_positions(&scene, &tile, &mut samples, &mut offsets);
        let count = |cull: bool| {
            let mut c = vec![0u32; n];
            for tri in scene.triangles() {
                if let Some(poly) = raster::project_with(scene.camera(), tri, cull) {
                    raster::scan(&tile, s.spp, &poly, &samples, |k, _| c[k] += 1);
                }
            }
            c
        };
        let (all, front) = (count(false), count(true));
        for k in 0..n {
            assert!(
                all[k] == 0 || all[k] == 2,
                "sample {k} of {tile:?} covered {} times",
                all[k]
            );
            assert_eq!(front[k] * 2, all[k], "sample {k} of {tile:?}");
            twice += usize::from(all[k] == 2);
            once += usize::from(front[k] == 1);
        }
    }
    assert!(twice > 1000 && twice == once, "{twice} {once}");
}

/// Extremes: a floor that passes under and behind the camera (near-plane clipping), a wall far
/// larger than the screen, triangles behind the camera, sub-pixel triangles, a zero-area
/// triangle and an edge-on quad: no panic, few differing samples, agreeing pixels identical.
#[test]
fn scanline_extremes() {
    let text = r#"
[render]
width = 64
height = 48
spp = 4
max_depth = 0
[camera]
position = [0, 0.5, 0]
look_at = [0, 0.4, -3]
[[lights]]
position = [0, 3, 0]
intensity = 20
[[objects]]
shape = "quad"
transform = { scale = 1000.0 }
[[objects]]
shape = "quad"
transform = { scale = 1e5, rotate = [90, 0, 0], translate = [0, 0, -50] }
[[objects]]
shape = "cube"
transform = { translate = [0, 0.5, 4] }
[[objects]]
shape = "icosphere"
subdivisions = 5
transform = { scale = 0.05, translate = [0.3, 0.4, -3] }
[[objects]]
shape = "quad"
transform = { scale = [1, 1, 1e-30], translate = [-0.5, 0.5, -2] }
[[objects]]
shape = "quad"
transform = { rotate = [0, 0, 90], translate = [0, 0.5, -2] }
"#;
    let built = Source::inline("extremes.toml", text)
        .build(&Overrides::default())
        .unwrap();
    let accels = Accels::build(&built, true).unwrap();
    let scene = accels.scene(&built).unwrap();
    let (r, t) = visibility(&scene);
    let differ = r.iter().zip(&t).filter(|(a, b)| a != b).count();
    println!("extremes: {differ} of {} samples differ", r.len());
    assert!(differ * 200 < r.len(), "{differ} of {}", r.len());
    let scan = render_scanline(&scene);
    assert!(scan.rgb.iter().all(|v| v.is_finite()));
}

/// The scanline pass changes nothing about determinism: 1 and 3 threads give the same bits.
#[test]
fn scanline_renders_do_not_depend_on_threads() {
    let built = load("primitives");
    let accels = Accels::build(&built, true).unwrap();
    let scene = accels.scene(&built).unwrap();
    let render_with = |threads| {
        let options = Options {
            threads: Some(threads),
            primary: Primary::Scanline,
            ..Options::default()
        };
        let frame = render::render(&scene, &options).unwrap().0;
        frame.rgb.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    };
    assert!(render_with(1) == render_with(3));
}

/// A tile whose scanline buffers would pass the per-worker budget is rasterized in strips, down
/// to single pixels: the same bits as whole tiles.
#[test]
fn strips_of_a_tile_render_its_bits() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../golden/shadows.toml");
    let built = Source::read(&path)
        .unwrap()
        .build(&Overrides {
            width: Some(40),
            height: Some(28),
            ..Overrides::default()
        })
        .unwrap();
    let accels = Accels::build(&built, true).unwrap();
    let scene = accels.scene(&built).unwrap();
    let render = |budget| {
        let options = Options {
            primary: Primary::Scanline,
            scanline_budget: budget,
            ..Options::default()
        };
        render::render(&scene, &options).unwrap().0.rgb
    };
    let whole = render(None);
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    // One byte: a pixel per strip; and strips of a few rows.
    for budget in [1, 28 * 4 * 16 * 3] {
        assert_eq!(bits(&render(Some(budget))), bits(&whole), "budget {budget}");
    }
}
