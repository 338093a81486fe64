//! Dielectrics in shading: the slab's closed form, energy conservation with total internal
//! reflection and nested media, the index-1 interface that is no interface at all, and smooth
//! glass bending light about its shading normal.

mod common;

use common::{one_pixel, shade_one, shade_shaded};
use fuji_kernel::light::Light;
use fuji_kernel::material::Material;
use fuji_kernel::ray::Ray;
use fuji_kernel::rng::Stream;
use fuji_kernel::sampler::PixelSampler;
use fuji_kernel::scatter::{interface_normal, reflect};
use fuji_kernel::scene::{Settings, Shading};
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

/// The shading normal tilted by `degrees` about y from +z, on all three vertices.
fn tilted(degrees: f32, material: u32) -> Shading {
    let a = degrees.to_radians();
    Shading {
        normals: [Vec3::new(libm::sinf(a), 0.0, libm::cosf(a)); 3],
        smooth: true,
        material,
    }
}

/// A smooth glass pane refracts about its shading normal, as a flat one about its facet: a ray
/// straight down the axis lands on a two-coloured wall behind the pane where Snell's law about
/// the tilted normal puts it, on the other colour than the flat pane's straight-through ray.
#[test]
fn smooth_glass_refracts_about_the_shading_normal() {
    let s = 10.0;
    // The pane at z = 0 facing the camera; the wall at z = -2, red left of x = 0, green right.
    let mut tris: Vec<Triangle> = quad(Vec3::ZERO, Vec3::X * s, Vec3::Y * s).to_vec();
    tris.extend(quad(Vec3::new(-s, 0.0, -2.0), Vec3::X * s, Vec3::Y * s));
    tris.extend(quad(Vec3::new(s, 0.0, -2.0), Vec3::X * s, Vec3::Y * s));
    let materials = [
        Material::glass(1.5),
        Material::new(Vec3::new(0.8, 0.0, 0.0), Vec3::ZERO),
        Material::new(Vec3::new(0.0, 0.8, 0.0), Vec3::ZERO),
    ];
    let walls = [1, 1, 2, 2].map(Shading::flat);
    // Between pane and wall, so no shadow ray crosses the glass.
    let lights = [Light::point(Vec3::new(0.0, 3.0, -1.0), Vec3::splat(10.0))];
    let settings = Settings {
        max_depth: 4,
        ..one_pixel()
    };
    let sampler = PixelSampler::new(1, 0, 0, 1);
    let x0 = 0.15;
    let ray = Ray::new(Vec3::new(x0, 0.0, 2.0), -Vec3::Z).culling(true);
    let colour = |pane: Shading| {
        let mut shading = vec![pane; 2];
        shading.extend(walls);
        shade_shaded(
            &tris, &shading, &materials, &lights, settings, ray, &sampler,
        )
        .0
    };
    // Snell about the tilted normal bends the ray to -x, across the colour boundary.
    let n = tilted(20.0, 0).normals[0];
    let t = fuji_kernel::fresnel::refract(-Vec3::Z, n, 1.0 / 1.5).unwrap();
    assert!(x0 + t.x / t.z * -2.0 < 0.0, "{t}");
    let flat = colour(Shading::flat(0));
    assert!(flat.y > 0.0 && flat.x == 0.0, "flat pane: {flat}");
    let smooth = colour(tilted(20.0, 0));
    assert!(smooth.x > 0.0 && smooth.y == 0.0, "smooth pane: {smooth}");
    // Tilted the other way, the ray bends further into green.
    let other = colour(tilted(-20.0, 0));
    assert!(
        other.y > 0.0 && other.x == 0.0,
        "tilted the other way: {other}"
    );
}

/// The dielectric's normal is the shading normal wherever both its directions stay on their
/// sides of the geometric surface (reflection above, refraction below), else the geometric one;
/// flat shading keeps the geometric normal.
#[test]
fn interface_normal_keeps_both_directions_on_their_sides() {
    let ng = Vec3::Z;
    assert_eq!(interface_normal(-Vec3::Z, ng, ng, 1.0 / 1.5).0, ng);
    let (mut shading, mut geometric) = (0, 0);
    for k in 0..4000u32 {
        let st = Stream::new(14, k, 0);
        let d = -Vec3::new(
            st.uniform(0) * 2.0 - 1.0,
            st.uniform(1) * 2.0 - 1.0,
            st.uniform(2),
        )
        .normalize();
        let ns = Vec3::new(
            st.uniform(3) * 2.0 - 1.0,
            st.uniform(4) * 2.0 - 1.0,
            st.uniform(5),
        )
        .normalize();
        if !(d.dot(ng) < 0.0 && ns.dot(ng) > 0.0 && d.is_finite() && ns.is_finite()) {
            continue;
        }
        for eta in [1.0 / 1.5, 1.5, 1.0, 1.0 / 2.4] {
            let (n, refracted) = interface_normal(d, ns, ng, eta);
            assert_eq!(refracted, fuji_kernel::fresnel::refract(d, n, eta));
            if n == ng {
                geometric += 1;
                continue;
            }
            assert_eq!(n, ns);
            shading += 1;
            assert!(reflect(d, n).dot(ng) > 0.0, "{d} {ns} {eta}");
            if let Some(t) = fuji_kernel::fresnel::refract(d, n, eta) {
                assert!(t.dot(ng) < 0.0, "{d} {ns} {eta}");
            }
        }
    }
    // Both choices are exercised.
    assert!(shading > 1000 && geometric > 1000, "{shading} {geometric}");
}

/// A smooth-shaded glass ball (vertex normals along the radius) conserves energy under a white
/// background, as the flat one does: the shading normal changes directions, not the split.
#[test]
fn smooth_glass_conserves_energy() {
    let mut tris = Vec::new();
    let mut mats = Vec::new();
    sphere(3, 1.0, 0, &mut tris, &mut mats);
    let shading: Vec<Shading> = tris
        .iter()
        .map(|t| Shading {
            normals: t.v.map(|v| v.normalize()),
            smooth: true,
            material: 0,
        })
        .collect();
    let materials = [Material::glass(1.5)];
    let settings = Settings {
        max_depth: 40,
        background: Vec3::ONE,
        ..one_pixel()
    };
    let sampler = PixelSampler::new(1, 0, 0, 1);
    let mut worst = 0.0f32;
    for k in 0..500u32 {
        let s = Stream::new(15, k, 0);
        let target = Vec3::new(s.uniform(0) - 0.5, s.uniform(1) - 0.5, s.uniform(2) - 0.5) * 1.9;
        let origin = Vec3::new(s.uniform(3) - 0.5, s.uniform(4) - 0.5, 1.0).normalize() * 4.0;
        let ray = Ray::new(origin, (target - origin).normalize()).culling(true);
        let (l, _) = shade_shaded(&tris, &shading, &materials, &[], settings, ray, &sampler);
        worst = worst.max((l.x - 1.0).abs());
    }
    assert!(worst < 2e-3, "worst {worst}");
}

/// Fake caustics through a smooth pane take the shading normal's cosine: straight down through
/// a pane whose lower face (the one the shadow ray meets from the floor) has its shading normal
/// tilted by 40 degrees, the light is scaled by cos 40.
#[test]
fn smooth_caustics_take_the_shading_normal() {
    use fuji_kernel::material::Caustics;
    let s = 10.0;
    let mut tris: Vec<Triangle> = quad(Vec3::ZERO, Vec3::Z * s, Vec3::X * s).to_vec();
    tris.extend(quad(Vec3::new(0.0, 1.0, 0.0), Vec3::X * 2.0, Vec3::Z * 2.0));
    tris.extend(quad(Vec3::new(0.0, 1.1, 0.0), Vec3::Z * 2.0, Vec3::X * 2.0));
    let lights = [Light::point(Vec3::new(0.0, 4.0, 0.0), Vec3::splat(10.0))];
    let settings = Settings {
        max_depth: 0,
        ..one_pixel()
    };
    let mut glass = Material::glass(1.5);
    glass.caustics = Caustics::Normal;
    let materials = [Material::new(Vec3::splat(0.5), Vec3::ZERO), glass];
    let a = 40.0f32.to_radians();
    let lower = Shading {
        normals: [Vec3::new(libm::sinf(a), -libm::cosf(a), 0.0); 3],
        smooth: true,
        material: 1,
    };
    let shading = [
        Shading::flat(0),
        Shading::flat(0),
        lower,
        lower,
        Shading::flat(1),
        Shading::flat(1),
    ];
    let ray = Ray::new(Vec3::new(0.0, 0.5, 0.0), -Vec3::Y).culling(true);
    let sampler = PixelSampler::new(1, 0, 0, 1);
    let l = shade_shaded(
        &tris, &shading, &materials, &lights, settings, ray, &sampler,
    )
    .0;
    let lit = 0.5 / core::f32::consts::PI * 10.0 / 16.0 * libm::cosf(a);
    assert!((l.x - lit).abs() < 1e-5, "{} vs {lit}", l.x);
}
