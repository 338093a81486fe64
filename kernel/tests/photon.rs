//! Photon tracing: the emitted power is the lights' power, and it is conserved — what is stored
//! after each bounce is what the previous bounce did not absorb; photons are a pure function of
//! their index.

use fuji_kernel::accel::Accel;
use fuji_kernel::camera::Camera;
use fuji_kernel::light::Light;
use fuji_kernel::material::Material;
use fuji_kernel::photon::Photon;
use fuji_kernel::photon_tracing::{Map, PhotonStats, light_power, trace_photon};
use fuji_kernel::scene::{Scene, Settings, Shading};
use fuji_kernel::shapes::cube;
use fuji_kernel::triangle::Triangle;
use glam::Vec3;

/// A closed box of grey albedo `a` around a point light, and the photons it stores.
fn closed_box(
    a: f32,
    photons: u32,
    reverse: bool,
) -> (PhotonStats, Vec<Photon>, Vec<Photon>, Vec3) {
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
    let camera = Camera::look_at(Vec3::Z, Vec3::ZERO, Vec3::Y, 40.0, 1, 1, [0.0; 2]).unwrap();
    let settings = Settings {
        width: 1,
        height: 1,
        ..Settings::DEFAULT
    };
    let scene = Scene::new(
        &tris,
        &shading,
        &materials,
        &lights,
        camera,
        settings,
        Accel::Brute,
    )
    .unwrap();
    let mut stats = PhotonStats::default();
    let (mut caustic, mut global) = (Vec::new(), Vec::new());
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
                Map::Caustic => caustic.push(p),
                Map::Global => global.push(p),
            },
        );
    }
    (stats, caustic, global, light_power(&lights[0]))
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
    let (stats, caustic, global, power) = closed_box(a, n, false);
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
}

/// Traced last to first, the same photons are stored (in the opposite order of photons).
#[test]
fn photons_are_a_function_of_their_index() {
    let key = |p: &Photon| p.position.to_array().map(f32::to_bits);
    let (_, _, mut forward, _) = closed_box(0.7, 400, false);
    let (_, _, mut backward, _) = closed_box(0.7, 400, true);
    assert!(!forward.is_empty());
    forward.sort_by_key(key);
    backward.sort_by_key(key);
    assert_eq!(forward, backward);
}
