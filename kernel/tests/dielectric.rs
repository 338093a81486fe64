//! Dielectrics in shading: the slab's closed form, energy conservation with total internal
//! reflection and nested media, and the index-1 interface that is no interface at all.

mod common;

use common::{one_pixel, shade_one};
use fuji_kernel::material::Material;
use fuji_kernel::ray::Ray;
use fuji_kernel::rng::Stream;
use fuji_kernel::sampler::PixelSampler;
use fuji_kernel::scene::Settings;
use fuji_kernel::shapes::{cube, icosphere_len, icosphere_triangle};
use fuji_kernel::stats::RayStats;
use fuji_kernel::triangle::Triangle;
use glam::Vec3;

fn quad(c: Vec3, u: Vec3, v: Vec3) -> [Triangle; 2] {
    // Facing u x v.
    let (a, b, cc, d) = (c - u - v, c + u - v, c + u + v, c - u + v);
    [Triangle::new(a, b, cc), Triangle::new(a, cc, d)]
}

fn trace(
    tris: &[Triangle],
    materials_of: &[u32],
    materials: &[Material],
    background: f32,
    ray: Ray,
) -> (Vec3, RayStats) {
    let settings = Settings {
        max_depth: 40,
        background: Vec3::splat(background),
        ..one_pixel()
    };
    let sampler = PixelSampler::new(1, 0, 0, 1);
    shade_one(
        tris,
        materials_of,
        materials,
        &[],
        settings,
        ray.culling(true),
        &sampler,
    )
}

/// A thick non-absorbing slab at normal incidence transmits (1 - R)^2 / (1 - R^2) = 2n / (n^2 + 1)
/// of the light over all its internal bounces. A black wall behind the camera swallows what the
/// slab reflects, so only transmitted background arrives.
#[test]
fn thick_slab_transmits_2n_over_n2_plus_1() {
    for n in [1.5f32, 1.33, 2.4] {
        let mut tris = Vec::new();
        let mut mats = Vec::new();
        // The slab between z = -1 and z = -3: a front face towards +z, a back face towards -z,
        // and side faces far away.
        let s = 100.0;
        tris.extend(quad(Vec3::new(0.0, 0.0, -1.0), Vec3::X * s, Vec3::Y * s));
        tris.extend(quad(Vec3::new(0.0, 0.0, -3.0), Vec3::Y * s, Vec3::X * s));
        mats.extend([0, 0, 0, 0]);
        // The black wall at z = 5, facing the slab.
        tris.extend(quad(Vec3::new(0.0, 0.0, 5.0), Vec3::Y * s, Vec3::X * s));
        mats.extend([1, 1]);
        let materials = [Material::glass(n), Material::new(Vec3::ZERO, Vec3::ZERO)];
        let (l, stats) = trace(
            &tris,
            &mats,
            &materials,
            1.0,
            Ray::new(Vec3::ZERO, -Vec3::Z),
        );
        let expected = 2.0 * n / (n * n + 1.0);
        // Branches weighing under MIN_BRANCH_WEIGHT (1e-4) are dropped: for n = 2.4 that loses
        // the bounces past the sixth, 1.7e-5 of the light.
        assert!(
            (l.x - expected).abs() < 3e-5,
            "n {n}: {} vs {expected}",
            l.x
        );
        assert!(stats.refraction >= 2 && stats.reflection >= 2, "{stats:?}");
    }
}

fn sphere(level: u32, scale: f32, material: u32, tris: &mut Vec<Triangle>, mats: &mut Vec<u32>) {
    for k in 0..icosphere_len(level).unwrap() {
        let t = icosphere_triangle(level, k).unwrap();
        tris.push(Triangle {
            v: t.v.map(|v| v * scale),
        });
        mats.push(material);
    }
}

/// Under a uniform white background, lossless glass neither adds nor removes light: every path
/// leaves again, through refraction or (total internal) reflection. Checked for a glass cube
/// (where total internal reflection is common) and for a glass ball holding an air bubble.
#[test]
fn lossless_glass_conserves_energy() {
    let mut cube_tris: Vec<Triangle> = cube().to_vec();
    let cube_mats = vec![0u32; cube_tris.len()];
    let mut ball_tris = Vec::new();
    let mut ball_mats = Vec::new();
    sphere(3, 1.0, 0, &mut ball_tris, &mut ball_mats);
    sphere(2, 0.4, 1, &mut ball_tris, &mut ball_mats);
    let materials = [Material::glass(1.5), Material::glass(1.0)];
    let rotate = |v: Vec3| Vec3::new(v.x * 0.8 - v.y * 0.6, v.x * 0.6 + v.y * 0.8, v.z);
    for t in &mut cube_tris {
        t.v = t.v.map(rotate);
    }
    for (tris, mats) in [(&cube_tris, &cube_mats), (&ball_tris, &ball_mats)] {
        let mut worst = 0.0f32;
        for k in 0..500u32 {
            let s = Stream::new(8, k, 0);
            let target =
                Vec3::new(s.uniform(0) - 0.5, s.uniform(1) - 0.5, s.uniform(2) - 0.5) * 0.9;
            let origin = Vec3::new(s.uniform(3) - 0.5, s.uniform(4) - 0.5, 1.0).normalize() * 4.0;
            let (l, _) = trace(
                tris,
                mats,
                &materials,
                1.0,
                Ray::new(origin, (target - origin).normalize()),
            );
            worst = worst.max((l.x - 1.0).abs());
        }
        assert!(worst < 2e-3, "worst {worst}");
    }
}

/// Glass of index 1 (clear) in front of a mirror: the ray passes through it unchanged, and the
/// image is the same bits as without it.
#[test]
fn index_one_is_no_interface() {
    let s = 10.0;
    let mut tris: Vec<Triangle> =
        quad(Vec3::new(0.0, -1.0, 0.0), Vec3::Z * s, Vec3::X * s).to_vec();
    let mut mats = vec![0u32, 0];
    let materials = [
        Material::new(Vec3::ZERO, Vec3::new(0.9, 0.8, 0.7)),
        Material::glass(1.0),
    ];
    let with_box: Vec<Triangle> = cube()
        .iter()
        .map(|t| Triangle {
            v: t.v.map(|v| v * 0.8 + Vec3::new(0.0, -0.4, -2.0)),
        })
        .collect();
    let bare = (tris.clone(), mats.clone());
    tris.extend(with_box);
    mats.extend(vec![1u32; 12]);
    for k in 0..300u32 {
        let st = Stream::new(10, k, 0);
        let dir = Vec3::new(st.uniform(0) * 0.6 - 0.3, st.uniform(1) * 0.4 - 0.5, -1.0).normalize();
        let ray = Ray::new(Vec3::new(0.0, 0.5, 2.0), dir);
        let (a, _) = trace(&bare.0, &bare.1, &materials, 0.5, ray);
        let (b, _) = trace(&tris, &mats, &materials, 0.5, ray);
        assert_eq!(
            a.to_array().map(f32::to_bits),
            b.to_array().map(f32::to_bits),
            "{dir}"
        );
    }
}

/// Fake caustics: mode one is the cosine of the shadow ray with the refractor's normal, mode two
/// the cosine between the shadow ray and its refraction; an opaque surface or a refractor without
/// caustics blocks the light.
#[test]
fn caustic_factors() {
    use fuji_kernel::material::Caustics;
    let n = Vec3::Y;
    let theta = 50.0f32.to_radians();
    let d = Vec3::new(libm::sinf(theta), -libm::cosf(theta), 0.0);
    let mut glass = Material::glass(1.5);
    assert_eq!(glass.caustic_factor(d, n), 0.0);
    glass.caustics = Caustics::Normal;
    assert!((glass.caustic_factor(d, n) - libm::cosf(theta)).abs() < 1e-6);
    glass.caustics = Caustics::Refracted;
    let theta_t = libm::asinf(libm::sinf(theta) / 1.5);
    assert!((glass.caustic_factor(d, n) - libm::cosf(theta - theta_t)).abs() < 1e-5);
    let mut opaque = Material::new(Vec3::splat(0.5), Vec3::ZERO);
    opaque.caustics = Caustics::Normal;
    assert_eq!(opaque.caustic_factor(d, n), 0.0);
}

/// In the shadow of a caustic slab the floor receives the caustic factor of the light; without
/// caustics, none.
#[test]
fn caustics_light_the_shadow() {
    use fuji_kernel::light::Light;
    use fuji_kernel::material::Caustics;
    let s = 10.0;
    let mut tris: Vec<Triangle> = quad(Vec3::ZERO, Vec3::Z * s, Vec3::X * s).to_vec();
    // A glass pane at y = 1 facing down (the floor side) and up.
    tris.extend(quad(Vec3::new(0.0, 1.0, 0.0), Vec3::X * 2.0, Vec3::Z * 2.0));
    tris.extend(quad(Vec3::new(0.0, 1.1, 0.0), Vec3::Z * 2.0, Vec3::X * 2.0));
    let mats = [0u32, 0, 1, 1, 1, 1];
    let lights = [Light::point(Vec3::new(0.0, 4.0, 0.0), Vec3::splat(10.0))];
    let settings = Settings {
        max_depth: 0,
        ..one_pixel()
    };
    let shade_with = |caustics| {
        let mut glass = Material::glass(1.5);
        glass.caustics = caustics;
        let materials = [Material::new(Vec3::splat(0.5), Vec3::ZERO), glass];
        let ray = Ray::new(Vec3::new(0.0, 0.5, 0.0), -Vec3::Y).culling(true);
        let sampler = PixelSampler::new(1, 0, 0, 1);
        shade_one(&tris, &mats, &materials, &lights, settings, ray, &sampler)
            .0
            .x
    };
    let lit = 0.5 / core::f32::consts::PI * 10.0 / 16.0;
    assert_eq!(shade_with(Caustics::None), 0.0);
    // Straight down through the pane: both cosines are 1 at each of its two faces.
    assert!((shade_with(Caustics::Normal) - lit).abs() < 1e-5 * lit.max(1.0));
    assert!((shade_with(Caustics::Refracted) - lit).abs() < 1e-5 * lit.max(1.0));
}

/// The extremes: an index barely above 1, very high indices, grazing rays, and rays meeting an
/// inner face exactly at the critical angle all give finite radiance that creates no light.
#[test]
fn extremes_stay_finite_and_lossless() {
    let mut tris = Vec::new();
    let mut mats = Vec::new();
    sphere(3, 1.0, 0, &mut tris, &mut mats);
    for ior in [1.0001f32, 1.5, 10.0, 100.0] {
        for glossy in [0.0f32, 0.2] {
            let mut m = Material::glass(ior);
            m.gloss = glossy;
            let materials = [m];
            for k in 0..200u32 {
                let s = Stream::new(12, k, 0);
                // Half the rays graze the ball (aimed at its rim).
                let rim = if k % 2 == 0 { 0.999 } else { s.uniform(0) };
                let target = Vec3::new(rim, 0.0, 0.0);
                let origin = Vec3::new(0.0, 0.0, 5.0);
                let (l, _) = trace(
                    &tris,
                    &mats,
                    &materials,
                    1.0,
                    Ray::new(origin, (target - origin).normalize()),
                );
                assert!(l.is_finite(), "ior {ior}: {l}");
                assert!(l.x <= 1.0 + 1e-3, "ior {ior} creates light: {l}");
            }
        }
    }
    // A ray inside glass meeting the face exactly at the critical angle is reflected whole.
    let c = libm::sqrtf(1.0 - 1.0 / (1.5 * 1.5));
    assert!(fuji_kernel::fresnel::exact(c, 1.5) > 0.99);
}
