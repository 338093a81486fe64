//! Lens and time samples per pixel sample: applied only where the scene has depth of field or
//! motion, stratified over all of a pixel's lens (or time) samples, and leaving the default render
//! untouched.

use fuji_harness::accel::Accels;
use fuji_harness::build::{Built, Overrides, Source};
use fuji_harness::render::{self, Options};
use fuji_kernel::render::{camera_sample, rays_per_pixel};
use std::path::Path;

const SMALL: Overrides = Overrides {
    width: Some(24),
    height: Some(16),
    spp: Some(2),
    seed: None,
    grid_density: None,
    motion_stages: None,
};

fn golden(name: &str) -> Built {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../golden/{name}.toml"));
    Source::read(&path).unwrap().build(&SMALL).unwrap()
}

fn render_bits(built: &Built) -> (Vec<u32>, u64) {
    let accels = Accels::build(built, true).unwrap();
    let scene = accels.scene(built).unwrap();
    let (frame, stats) = render::render(&scene, &Options::default()).unwrap();
    (
        frame.rgb.iter().map(|v| v.to_bits()).collect(),
        stats.camera,
    )
}

/// A pinhole camera over a static scene has no lens and no time to sample: more lens or time
/// samples change neither a bit nor the ray count.
#[test]
fn scenes_without_the_effect_ignore_them() {
    let plain = golden("shadows");
    let mut more = plain.clone();
    more.settings.lens_samples = 4;
    more.settings.time_samples = 3;
    let (a, rays_a) = render_bits(&plain);
    let (b, rays_b) = render_bits(&more);
    assert_eq!(a, b);
    assert_eq!(rays_a, rays_b);
    assert_eq!(rays_a, 24 * 16 * 2);
}

/// With depth of field, `spp` pixel samples of `L` lens samples each take the lens points that
/// `spp L` pixel samples would (the lens pattern is stratified over all of them), from `spp`
/// subpixel positions only; with motion, the same holds for times.
#[test]
fn subsamples_are_stratified_over_the_pixel() {
    for (name, lens) in [("dof", true), ("motion_translate", false)] {
        let base = golden(name);
        let mut split = base.clone();
        let mut wide = base.clone();
        if lens {
            split.settings.lens_samples = 4;
        } else {
            split.settings.time_samples = 4;
        }
        wide.settings.spp = 8;
        let a = Accels::build(&split, true).unwrap();
        let b = Accels::build(&wide, true).unwrap();
        let (split, wide) = (a.scene(&split).unwrap(), b.scene(&wide).unwrap());
        assert_eq!(rays_per_pixel(&split), 8, "{name}");
        assert_eq!(rays_per_pixel(&wide), 8, "{name}");
        for (x, y) in [(0, 0), (7, 5), (23, 15)] {
            let key = |r: &fuji_kernel::ray::Ray| {
                if lens {
                    r.origin.to_array().map(f32::to_bits)
                } else {
                    [r.time.to_bits(), 0, 0]
                }
            };
            let mut got: Vec<_> = (0..8)
                .map(|s| key(&camera_sample(&split, x, y, s).0))
                .collect();
            let mut want: Vec<_> = (0..8)
                .map(|s| key(&camera_sample(&wide, x, y, s).0))
                .collect();
            got.sort_unstable();
            want.sort_unstable();
            assert_eq!(got, want, "{name} ({x}, {y})");
            // Without a lens, the four time samples of a pixel sample share its camera ray.
            if !lens {
                for s in 0..8 {
                    let (r, _) = camera_sample(&split, x, y, s);
                    let (p, _) = camera_sample(&split, x, y, (s / 4) * 4);
                    assert_eq!((r.origin, r.dir), (p.origin, p.dir), "{name}");
                }
            }
        }
        let (_, rays) = render_bits(&base_with(&base, lens));
        assert_eq!(rays, 24 * 16 * 2 * 4, "{name}");
    }
}

fn base_with(base: &Built, lens: bool) -> Built {
    let mut b = base.clone();
    if lens {
        b.settings.lens_samples = 4;
    } else {
        b.settings.time_samples = 4;
    }
    b
}
