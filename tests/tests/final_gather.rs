//! Final gathering end to end: the Cornell box's light, gathered through rays that read the
//! global map (precomputed irradiance or a k-nearest estimate where they land), agrees with the
//! path tracer's interreflection as the direct estimate does; the maps and their irradiance are
//! the same bits whatever the threads that build them; and `--stats` counts the gather rays and
//! how their lookups were answered.

use fuji_harness::accel::Accels;
use fuji_harness::build::{Built, Overrides, Source};
use fuji_harness::render::{self, Options};
use fuji_kernel::integrator::{Integrator, PathSettings};
use fuji_kernel::photon::{Lookup, Photon};
use fuji_kernel::stats::RayStats;
use std::path::Path;

fn golden(name: &str, size: u32, spp: u32) -> Built {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../golden/{name}.toml"));
    let overrides = Overrides {
        width: Some(size),
        height: Some(size),
        spp: Some(spp),
        ..Overrides::default()
    };
    Source::read(&path).unwrap().build(&overrides).unwrap()
}

/// The mean of every channel of every pixel, and what the render counted.
fn mean(built: &Built) -> (f64, RayStats) {
    let accels = Accels::build(built, true).unwrap();
    let scene = accels.scene(built).unwrap();
    let (frame, stats) = render::render(&scene, &Options::default()).unwrap();
    let sum: f64 = frame.rgb.iter().map(|&v| f64::from(v)).sum();
    (sum / frame.rgb.len() as f64, stats)
}

/// On the Cornell box, final gathering with either lookup, and the global map read at the
/// shaded points, bring the image to the path tracer's brightness within 3 %, where direct light
/// alone is a third darker. (The photons' ball light absorbs what meets it, as the path tracer's
/// does: without that, the maps were 7 % too bright.)
#[test]
fn final_gathering_agrees_with_the_path_tracer() {
    let mut reference = golden("cornell", 24, 96);
    reference.settings.integrator = Integrator::Path(PathSettings {
        diffuse_bounces: 8,
        max_bounces: 24,
    });
    reference.photons.count = 0;
    let (truth, _) = mean(&reference);
    let mut direct = golden("cornell", 24, 4);
    direct.photons.count = 0;
    let (dark, _) = mean(&direct);
    assert!(dark < 0.7 * truth, "direct {dark} against {truth}");
    let settle = |lookup: Option<Lookup>| {
        let mut b = golden("cornell_gather", 24, 4);
        b.photons.final_gather = lookup;
        mean(&b)
    };
    let (plain, plain_stats) = settle(None);
    let (pre, pre_stats) = settle(Some(Lookup::Precomputed));
    let (est, est_stats) = settle(Some(Lookup::Estimate));
    for (name, m) in [
        ("global map", plain),
        ("precomputed", pre),
        ("estimate", est),
    ] {
        assert!(
            (m / truth - 1.0).abs() < 0.03,
            "{name}: {m} against {truth}"
        );
    }
    // The lookups stand for the same light: precomputed irradiance is the estimate, read at the
    // nearest of every fourth photon.
    assert!((pre / est - 1.0).abs() < 0.015, "{pre} against {est}");
    // Gather rays are counted, and so is which lookup answered where they landed.
    assert_eq!(plain_stats.gather, 0);
    assert!(pre_stats.gather > 0 && pre_stats.gather == est_stats.gather);
    assert!(pre_stats.irradiance_lookups > 0);
    assert!(pre_stats.gather_estimates < pre_stats.irradiance_lookups / 100);
    assert_eq!(est_stats.irradiance_lookups, 0);
    assert_eq!(
        est_stats.gather_estimates,
        pre_stats.irradiance_lookups + pre_stats.gather_estimates
    );
}

fn photon_bits(v: &[Photon]) -> Vec<u32> {
    v.iter()
        .flat_map(|p| {
            let floats = [p.position, p.power, p.incoming]
                .into_iter()
                .flat_map(|v| v.to_array())
                .map(f32::to_bits);
            let [a, b, c] = p.normal;
            floats.chain([u32::from_be_bytes([p.axis, a, b, c])])
        })
        .collect()
}

/// The maps, the irradiance points and the image are the same bits built and rendered on 1, 2
/// and 7 threads.
#[test]
fn maps_and_irradiance_do_not_depend_on_threads() {
    let built = golden("cornell_gather", 16, 2);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let accels = Accels::build(&built, true).unwrap();
            let scene = accels.scene(&built).unwrap();
            let options = Options {
                threads: Some(threads),
                ..Options::default()
            };
            let (frame, _) = render::render(&scene, &options).unwrap();
            let p = &accels.photons;
            (
                photon_bits(&p.caustic),
                photon_bits(&p.global),
                photon_bits(&p.irradiance),
                frame.rgb.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            )
        })
    };
    let one = run(1);
    assert!(!one.2.is_empty(), "no irradiance points");
    assert_eq!(one, run(2), "1 against 2 threads");
    assert_eq!(one, run(7), "1 against 7 threads");
}
