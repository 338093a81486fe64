//! Photon maps end to end: the Cornell box bleeds colour (its white walls take the tint of the red
//! and green walls beside them) only with the global map, and the maps are the same bits at any
//! thread count.

use fuji_harness::accel::Accels;
use fuji_harness::build::{Built, Overrides, Source};
use fuji_harness::render::{self, Frame, Options};
use std::path::Path;

fn cornell(photons: bool) -> Built {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../golden/cornell.toml");
    let overrides = Overrides {
        width: Some(48),
        height: Some(48),
        spp: Some(8),
        ..Overrides::default()
    };
    let mut built = Source::read(&path).unwrap().build(&overrides).unwrap();
    if !photons {
        built.photons.count = 0;
    }
    built
}

fn render_built(built: &Built, threads: usize) -> (Frame, Accels) {
    let accels = Accels::build(built, true).unwrap();
    let frame = {
        let scene = accels.scene(built).unwrap();
        let options = Options {
            threads: Some(threads),
            ..Options::default()
        };
        render::render(&scene, &options).unwrap().0
    };
    (frame, accels)
}

/// The mean colour of the pixels in columns `xs` and rows `ys`.
fn patch(frame: &Frame, xs: std::ops::Range<u32>, ys: std::ops::Range<u32>) -> [f64; 3] {
    let mut sum = [0.0f64; 3];
    let mut n = 0.0;
    for y in ys {
        for x in xs.clone() {
            let i = ((y * frame.width + x) * 3) as usize;
            for (c, s) in sum.iter_mut().enumerate() {
                *s += f64::from(frame.rgb[i + c]);
            }
            n += 1.0;
        }
    }
    sum.map(|s| s / n)
}

/// The upper back wall beside the red wall (image left) and beside the green one (right).
fn back_wall(frame: &Frame) -> ([f64; 3], [f64; 3]) {
    (patch(frame, 11..14, 12..16), patch(frame, 34..37, 12..16))
}

#[test]
fn the_global_map_bleeds_colour_onto_the_white_walls() {
    let (direct, _) = render_built(&cornell(false), 2);
    let (lit, accels) = render_built(&cornell(true), 2);
    assert!(!accels.photons.global.is_empty() && !accels.photons.caustic.is_empty());
    let red_green = |c: [f64; 3]| c[0] / c[1];
    let (dl, dr) = back_wall(&direct);
    let (ll, lr) = back_wall(&lit);
    // Direct light alone: the white wall is the same white on both sides.
    assert!(
        (red_green(dl) / red_green(dr) - 1.0).abs() < 0.03,
        "{dl:?} {dr:?}"
    );
    // With the global map: redder beside the red wall, greener beside the green one.
    assert!(red_green(ll) > 1.15 * red_green(lr), "{ll:?} {lr:?}");
    // And brighter: interreflected light adds to the direct.
    assert!(ll[0] > dl[0] && lr[1] > dr[1]);
}

#[test]
fn photon_maps_do_not_depend_on_threads() {
    let built = cornell(true);
    let (a, pa) = render_built(&built, 1);
    let (b, pb) = render_built(&built, 2);
    let bits = |v: &[fuji_kernel::photon::Photon]| {
        v.iter()
            .flat_map(|p| p.position.to_array().into_iter().chain(p.power.to_array()))
            .map(f32::to_bits)
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&pa.photons.global), bits(&pb.photons.global));
    assert_eq!(bits(&pa.photons.caustic), bits(&pb.photons.caustic));
    assert_eq!(
        a.rgb.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        b.rgb.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
}

/// A glass ball is a lens: a narrow beam of photons straight down through a ball of radius R and
/// index n focuses at the paraxial focus, f = n R / (2 (n - 1)) from the centre. Its paraxial
/// core (within 0.1 R of the axis) makes its smallest spot there (by the median distance from the
/// axis: the photons that the Fresnel terms send round inside the ball land anywhere); the whole
/// beam (0.3 R), with spherical aberration, a little before it.
#[test]
fn a_glass_ball_focuses_a_beam_at_its_paraxial_focus() {
    use fuji_kernel::Vec3;
    use fuji_kernel::photon_tracing::{Map, PhotonStats, follow_photon};
    use fuji_kernel::ray::Ray;
    use fuji_kernel::rng::{Stream, unit_f32};
    let (n, r) = (1.5f32, 0.5f32);
    let focus = n * r / (2.0 * (n - 1.0));
    let (mut core, mut whole) = (Vec::new(), Vec::new());
    for step in 0..9 {
        let d = 0.55 + 0.05 * step as f32;
        let text = format!(
            "[camera]\nposition = [0.0, 3.0, 3.0]\nlook_at = [0.0, 0.0, 0.0]\n\
             [materials.glass]\ndiffuse = 0.0\ntransmission = 1.0\nior = {n}\n\
             [[lights]]\nposition = [0.0, 9.0, 0.0]\nintensity = 1.0\n\
             [[objects]]\nshape = \"icosphere\"\nsubdivisions = 5\nsmooth = true\nmaterial = \"glass\"\ntransform = {{ scale = {r} }}\n\
             [[objects]]\nshape = \"quad\"\ntransform = {{ scale = 4.0, translate = [0.0, -{d}, 0.0] }}\n"
        );
        let built = Source::inline("<lens>", text)
            .build(&Overrides::default())
            .unwrap();
        let accels = Accels::build(&built, true).unwrap();
        let scene = accels.scene(&built).unwrap();
        let mut stats = PhotonStats::default();
        // The core's squared distances from the axis; the whole beam's sum of them and count.
        let mut core_d2 = Vec::new();
        let (mut sum, mut count) = (0.0f64, 0u32);
        for i in 0..4000u32 {
            let s = Stream::new(1, i, 0);
            let (u, v) = (unit_f32(s.bits(0)), unit_f32(s.bits(1)));
            let (rho, phi) = (0.15 * u.sqrt(), 2.0 * std::f32::consts::PI * v);
            let origin = Vec3::new(rho * phi.cos(), 2.0, rho * phi.sin());
            let stream = Stream::new(2, i, 0);
            let ray = Ray::new(origin, -Vec3::Y);
            follow_photon(
                &scene,
                ray,
                Vec3::ONE,
                &stream,
                8,
                &mut stats,
                &mut |map, p| {
                    if map == Map::Caustic && (p.position.y + d).abs() < 1e-3 {
                        let d2 = f64::from(p.position.x.powi(2) + p.position.z.powi(2));
                        if rho < 0.05 {
                            core_d2.push(d2);
                        }
                        sum += d2;
                        count += 1;
                    }
                },
            );
        }
        assert!(count > 3000, "most of the beam reaches the floor at {d}");
        core_d2.sort_by(f64::total_cmp);
        core.push((d, core_d2[core_d2.len() / 2].sqrt()));
        whole.push((d, (sum / f64::from(count)).sqrt()));
    }
    let best = |spots: &[(f32, f64)]| {
        spots
            .iter()
            .copied()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap()
            .0
    };
    assert!(
        (best(&core) - focus).abs() < 0.01,
        "core: smallest spot at {}, focus {focus}: {core:?}",
        best(&core)
    );
    let least_confusion = best(&whole);
    assert!(
        least_confusion < focus + 0.01 && least_confusion > focus - 0.11,
        "whole beam: smallest spot at {least_confusion}: {whole:?}"
    );
}

/// A glass ball under a point light, with `motion` (a TOML `motion = ...` line, or none) and the
/// camera's `shutter`: its built scene.
fn ball_over_floor(motion: &str, shutter: &str) -> Built {
    let text = format!(
        "[camera]\nposition = [0.0, 3.0, 4.0]\nlook_at = [0.0, 0.5, 0.0]\nshutter = {shutter}\n\
         [render]\nwidth = 8\nheight = 8\nspp = 1\n\
         [photons]\ncount = 50000\n\
         [materials.glass]\ndiffuse = 0.0\ntransmission = 1.0\nior = 1.5\n\
         [[lights]]\nposition = [0.0, 2.5, 0.0]\nintensity = 10.0\n\
         [[objects]]\nshape = \"quad\"\ntransform = {{ scale = 4.0 }}\n\
         [[objects]]\nshape = \"icosphere\"\nsubdivisions = 3\nmaterial = \"glass\"\n{motion}\n"
    );
    Source::inline("<ball>", text)
        .build(&Overrides::default())
        .unwrap()
}

/// The power-weighted mean and spread of the caustic photons' x.
fn caustic_x(built: &Built) -> (f64, f64) {
    let accels = Accels::build(built, true).unwrap();
    let map = &accels.photons.caustic;
    assert!(map.len() > 500, "{} caustic photons", map.len());
    let weight = |p: &fuji_kernel::photon::Photon| f64::from(p.power.element_sum());
    let total: f64 = map.iter().map(weight).sum();
    let mean = map
        .iter()
        .map(|p| weight(p) * f64::from(p.position.x))
        .sum::<f64>()
        / total;
    let var = map
        .iter()
        .map(|p| weight(p) * (f64::from(p.position.x) - mean).powi(2))
        .sum::<f64>()
        / total;
    (mean, var.sqrt())
}

/// Photons are traced over the shutter: a glass ball moving from x = -0.6 to 0.6 while the
/// shutter is open leaves a caustic smeared along its path whose centroid lies under its
/// mid-shutter position (x = 0, by symmetry); with the shutter closed at its opening, the
/// caustic stays under the ball's first position, as sharp as a static ball's.
#[test]
fn photons_over_the_shutter_smear_a_moving_caustic() {
    let motion = "motion = { transforms = [\n\
                  { scale = 0.5, translate = [-0.6, 1.2, 0.0] },\n\
                  { scale = 0.5, translate = [0.6, 1.2, 0.0] },\n] }";
    let (open_mean, open_spread) = caustic_x(&ball_over_floor(motion, "[0.0, 1.0]"));
    let (closed_mean, closed_spread) = caustic_x(&ball_over_floor(motion, "[0.0, 0.0]"));
    let still = "transform = { scale = 0.5, translate = [-0.6, 1.2, 0.0] }";
    let (still_mean, still_spread) = caustic_x(&ball_over_floor(still, "[0.0, 0.0]"));
    assert!(
        open_mean.abs() < 0.03,
        "open shutter: centroid at {open_mean}"
    );
    assert!(
        open_spread > 2.0 * still_spread,
        "open shutter: spread {open_spread} against {still_spread} at rest"
    );
    // Under the first position: the light's ray through the ball's centre meets the floor at
    // x = -0.6 * 2.5 / (2.5 - 1.2).
    assert!((closed_mean + 1.154).abs() < 0.1, "closed: {closed_mean}");
    assert!(
        (closed_mean - still_mean).abs() < 0.02,
        "{closed_mean} {still_mean}"
    );
    assert!((closed_spread / still_spread - 1.0).abs() < 0.1);
}

/// A static scene's photon maps are the same bits whatever the shutter: only moving triangles
/// look at a photon's instant.
#[test]
fn a_static_scene_s_maps_do_not_depend_on_the_shutter() {
    let still = "transform = { scale = 0.5, translate = [-0.6, 1.2, 0.0] }";
    let bits = |built: &Built| {
        let accels = Accels::build(built, true).unwrap();
        let of = |v: &[fuji_kernel::photon::Photon]| {
            v.iter()
                .flat_map(|p| {
                    p.position
                        .to_array()
                        .into_iter()
                        .chain(p.power.to_array())
                        .chain(p.incoming.to_array())
                })
                .map(f32::to_bits)
                .collect::<Vec<_>>()
        };
        (of(&accels.photons.caustic), of(&accels.photons.global))
    };
    let closed = bits(&ball_over_floor(still, "[0.0, 0.0]"));
    assert!(!closed.0.is_empty());
    assert_eq!(closed, bits(&ball_over_floor(still, "[0.0, 1.0]")));
    assert_eq!(closed, bits(&ball_over_floor(still, "[0.25, 0.5]")));
}

/// The photon maps are held to a limit of bytes: past it the build fails with a line naming the
/// limit, on any thread count alike; within it the maps are those of the unlimited build.
#[test]
fn photon_maps_past_their_byte_limit_fail_alike_on_any_thread_count() {
    use fuji_harness::photons::{BuiltPhotons, MAX_PHOTON_BYTES_VARIABLE};
    let with = cornell(true);
    let bare = cornell(false);
    let accels = Accels::build(&bare, true).unwrap();
    let scene = accels.scene(&bare).unwrap();
    let mut settings = with.photons;
    settings.count = 20_000;
    let on = |threads: usize, limit: u64| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| BuiltPhotons::build_within(&scene, &settings, limit))
    };
    let full = on(2, u64::MAX).unwrap();
    let bytes = full.bytes() as u64;
    let errors: Vec<String> = [1, 2, 7]
        .map(|t| on(t, bytes / 2).unwrap_err().to_string())
        .to_vec();
    assert!(
        errors[0].contains(MAX_PHOTON_BYTES_VARIABLE),
        "{}",
        errors[0]
    );
    assert!(errors.iter().all(|e| *e == errors[0]), "{errors:?}");
    let fits = on(7, bytes).unwrap();
    assert_eq!(fits.caustic.len(), full.caustic.len());
    assert_eq!(fits.global.len(), full.global.len());
}
