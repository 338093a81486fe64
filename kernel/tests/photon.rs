//! Photon tracing: the emitted power is the lights' power, and it is conserved — what is stored
//! after each bounce is what the previous bounce did not absorb; photons are a pure function of
//! their index.

use fuji_kernel::light::Light;
use fuji_kernel::material::Material;
use fuji_kernel::photon::Photon;
use fuji_kernel::photon_tracing::{Map, PhotonStats, light_power, trace_photon};
use fuji_kernel::scene::{Scene, Settings, Shading};
use fuji_kernel::shapes::cube;
use fuji_kernel::triangle::Triangle;
use glam::Vec3;

// Shared with the shading tests, some of whose helpers these do not call.
#[allow(dead_code)]
mod common;

/// The one-pixel scene of `tris` under `lights`, traced by brute force.
fn scene<'a>(
    tris: &'a [Triangle],
    shading: &'a [Shading],
    materials: &'a [Material],
    lights: &'a [Light],
) -> Scene<'a> {
    let settings = Settings {
        spp: Settings::DEFAULT.spp,
        ..common::one_pixel()
    };
    common::one_pixel_scene(tris, shading, materials, lights, settings)
}

/// A closed box of grey albedo `a` around a point light, and the photons it stores.
fn closed_box(
    a: f32,
    photons: u32,
    reverse: bool,
) -> (PhotonStats, Vec<Photon>, Vec<Photon>, Vec3, Vec<Photon>) {
    let tris: Vec<Triangle> = cube()
        .iter()
        .map(|t| {
            let v = t.v.map(|p| p * 4.0);
            Triangle::new(v[0], v[1], v[2])
        })
        .collect();
    let shading = vec![Shading::flat(0); tris.len()];
    let materials = [Material::new(Vec3::splat(a), Vec3::ZERO)];
    let lights = [Light::point(
        Vec3::new(0.3, 0.5, -0.2),
        Vec3::new(2.0, 1.0, 0.5),
    )];
    let scene = scene(&tris, &shading, &materials, &lights);
    let mut stats = PhotonStats::default();
    let (mut caustic, mut global, mut direct) = (Vec::new(), Vec::new(), Vec::new());
    let order: Vec<u32> = if reverse {
        (0..photons).rev().collect()
    } else {
        (0..photons).collect()
    };
    for i in order {
        trace_photon(
            &scene,
            3,
            i,
            photons,
            64,
            &mut stats,
            &mut |map, p| match map {
                Map::Direct => direct.push(p),
                Map::Caustic => caustic.push(p),
                Map::Global => global.push(p),
            },
        );
    }
    (stats, caustic, global, light_power(&lights[0]), direct)
}

fn sum(photons: &[Photon]) -> [f64; 3] {
    let mut s = [0.0f64; 3];
    for p in photons {
        for (a, c) in s.iter_mut().zip(p.power.to_array()) {
            *a += f64::from(c);
        }
    }
    s
}

#[test]
fn power_is_emitted_and_conserved() {
    let a = 0.5f32;
    let n = 20_000;
    let (stats, caustic, global, power, direct) = closed_box(a, n, false);
    // The photons carry the light's power.
    for (e, p) in stats.emitted_power.to_array().iter().zip(power.to_array()) {
        assert!(
            (e - f64::from(p)).abs() < 1e-3 * f64::from(p),
            "{e} against {p}"
        );
    }
    // A closed box: nothing escapes, so what is emitted is absorbed (or still in flight at the
    // bounce limit), within the noise of Russian roulette.
    assert_eq!(stats.escaped_power, glam::DVec3::ZERO);
    for c in 0..3 {
        let out = stats.absorbed_power[c] + stats.truncated_power[c];
        let sigma = (f64::from(a) / f64::from(n)).sqrt() / f64::from(1.0 - a);
        assert!(
            (out / stats.emitted_power[c] - 1.0).abs() < 4.0 * sigma,
            "{out} against {}",
            stats.emitted_power[c]
        );
    }
    // All diffuse: no caustics. Each bounce stores what the previous did not absorb: the global
    // map holds a + a^2 + ... = a / (1 - a) of the emitted power.
    assert!(caustic.is_empty());
    let stored = sum(&global);
    let expected = f64::from(a / (1.0 - a));
    for (s, e) in stored.iter().zip(stats.emitted_power.to_array()) {
        let ratio = s / e;
        // One photon's stored count has standard deviation sqrt(a) / (1 - a): 4 sigma.
        let sigma = f64::from(a.sqrt() / (1.0 - a)) / f64::from(n).sqrt();
        assert!(
            (ratio - expected).abs() < 4.0 * sigma,
            "{ratio} against {expected}"
        );
    }
    assert_eq!(stats.global as usize, global.len());
    // Every photon's first landing is on a diffuse wall, straight from the light, with all of its
    // power: the direct landings carry the emitted power, and each knows its wall's normal.
    assert_eq!(stats.direct, u64::from(n));
    assert_eq!(direct.len() as u32, n);
    for (s, e) in sum(&direct).iter().zip(stats.emitted_power.to_array()) {
        assert!((s / e - 1.0).abs() < 1e-4, "{s} against {e}");
    }
    for p in &direct {
        let normal = p.normal();
        let axis = normal.abs().max_element();
        assert!(axis > 0.9999, "{normal} is not a wall's normal");
        // The normal faces the light, which sits inside the box: it points into the box.
        assert!(normal.dot(p.position) < 0.0, "{normal} at {}", p.position);
    }
}

/// Traced last to first, the same photons are stored (in the opposite order of photons).
#[test]
fn photons_are_a_function_of_their_index() {
    let key = |p: &Photon| p.position.to_array().map(f32::to_bits);
    let (_, _, mut forward, _, _) = closed_box(0.7, 400, false);
    let (_, _, mut backward, _, _) = closed_box(0.7, 400, true);
    assert!(!forward.is_empty());
    forward.sort_by_key(key);
    backward.sort_by_key(key);
    assert_eq!(forward, backward);
}

/// A ball light is opaque and black to photons, as to the path tracer's paths: a beam aimed at
/// one from below is absorbed there, whole, and stores nothing; a beam beside it lands on the
/// floor beyond, straight from its source.
#[test]
fn a_ball_light_absorbs_the_photons_that_meet_it() {
    use fuji_kernel::photon_tracing::follow_photon;
    use fuji_kernel::ray::Ray;
    use fuji_kernel::rng::Stream;
    let floor: Vec<Triangle> = fuji_kernel::shapes::quad()
        .iter()
        .map(|t| Triangle::new(t.v[0] * 20.0, t.v[1] * 20.0, t.v[2] * 20.0))
        .collect();
    let shading = vec![Shading::flat(0); floor.len()];
    let materials = [Material::new(Vec3::splat(0.5), Vec3::ZERO)];
    let lights = [Light::ball(Vec3::new(0.0, 3.0, 0.0), Vec3::ONE, 0.5, 4)];
    let scene = scene(&floor, &shading, &materials, &lights);
    // A beam straight down from above the ball, at `x` from its axis.
    let shoot = |x: f32| {
        let mut stats = PhotonStats::default();
        let mut stored = Vec::new();
        let down = Ray::new(Vec3::new(x, 6.0, 0.0), -Vec3::Y);
        let stream = Stream::new(1, 2, 3);
        follow_photon(
            &scene,
            down,
            Vec3::ONE,
            &stream,
            4,
            &mut stats,
            &mut |m, p| stored.push((m, p)),
        );
        (stats, stored)
    };
    let (met, stored) = shoot(0.2);
    assert!(stored.is_empty(), "{stored:?}");
    assert_eq!(met.absorbed_power, glam::DVec3::ONE);
    assert_eq!(met.escaped_power, glam::DVec3::ZERO);
    assert_eq!(met.rays, 1);
    // Beside the ball, the same beam lands on the floor, straight from where it started.
    let (beside, landed) = shoot(0.7);
    assert_eq!(landed[0].0, Map::Direct);
    assert!((landed[0].1.normal() - Vec3::Y).length() < 1e-3);
    assert_eq!(beside.direct, 1);
}

/// Final gathering of no rays, or of more than the kernel allows, is refused with the scene;
/// one ray to the most is taken.
#[test]
fn final_gathering_asks_for_one_to_the_most_rays() {
    use fuji_kernel::photon::{FinalGather, Lookup, MAX_GATHER_RAYS, PhotonMaps, estimate::Gather};
    use fuji_kernel::scene::SceneError;
    let (_, _, global, _, _) = closed_box(0.5, 200, false);
    let mut global = global;
    fuji_kernel::photon::kdtree::build(&mut global).unwrap();
    let tris: Vec<Triangle> = cube().to_vec();
    let shading = vec![Shading::flat(0); tris.len()];
    let materials = [Material::new(Vec3::splat(0.5), Vec3::ZERO)];
    let lights = [Light::point(Vec3::ZERO, Vec3::ONE)];
    let gather = Gather { k: 8, radius: 0.5 };
    for (rays, ok) in [
        (0, false),
        (1, true),
        (MAX_GATHER_RAYS, true),
        (MAX_GATHER_RAYS + 1, false),
    ] {
        let scene = scene(&tris, &shading, &materials, &lights);
        let maps = PhotonMaps {
            global: &global,
            global_gather: gather,
            caustic_gather: gather,
            final_gather: Some(FinalGather {
                rays,
                lookup: Lookup::Estimate,
            }),
            ..PhotonMaps::NONE
        };
        let result = scene.with_photons(maps).map(|_| ());
        let want = if ok {
            Ok(())
        } else {
            Err(SceneError::BadFinalGather)
        };
        assert_eq!(result, want, "{rays} rays");
    }
}
