//! Ball lights: the half-plane closed form, and the point-light limit bit for bit.

mod common;

use common::{one_pixel, shade_one};
use fuji_kernel::light::{DiscSampling, Light};
use fuji_kernel::material::Material;
use fuji_kernel::ray::Ray;
use fuji_kernel::sampler::PixelSampler;
use fuji_kernel::scene::Settings;
use fuji_kernel::stats::RayStats;
use fuji_kernel::triangle::Triangle;
use glam::Vec3;

/// A floor at y = 0 and, optionally, a half-plane occluder at y = 2 covering x < 0, facing the
/// floor.
fn geometry(occluder: bool) -> Vec<Triangle> {
    let s = 100.0;
    let mut t = vec![
        Triangle::new(
            Vec3::new(-s, 0.0, s),
            Vec3::new(s, 0.0, s),
            Vec3::new(s, 0.0, -s),
        ),
        Triangle::new(
            Vec3::new(-s, 0.0, s),
            Vec3::new(s, 0.0, -s),
            Vec3::new(-s, 0.0, -s),
        ),
    ];
    if occluder {
        // Facing down, towards the shaded point: shadow rays cull back faces.
        let y = 2.0;
        t.push(Triangle::new(
            Vec3::new(-s, y, s),
            Vec3::new(0.0, y, -s),
            Vec3::new(0.0, y, s),
        ));
        t.push(Triangle::new(
            Vec3::new(-s, y, s),
            Vec3::new(-s, y, -s),
            Vec3::new(0.0, y, -s),
        ));
    }
    t
}

fn shade(tris: &[Triangle], light: Light, sampling: DiscSampling, sample: u32) -> (Vec3, RayStats) {
    let materials = [Material::new(Vec3::splat(0.5), Vec3::ZERO)];
    let settings = Settings {
        max_depth: 0,
        disc_sampling: sampling,
        ..one_pixel()
    };
    // The shaded point is the origin, right below the occluder's edge.
    let ray = Ray::new(Vec3::new(0.0, 1.0, 0.0), -Vec3::Y);
    let materials_of = vec![0u32; tris.len()];
    let sampler = PixelSampler::new(9, 0, sample, 1);
    shade_one(
        tris,
        &materials_of,
        &materials,
        &[light],
        settings,
        ray,
        &sampler,
    )
}

/// The occluder's edge passes through the line from the shaded point to the light's centre, so
/// it hides exactly half of the disc: the visible fraction converges to 1/2.
#[test]
fn half_plane_hides_half_the_disc() {
    let light = Light::ball(Vec3::new(0.0, 4.0, 0.0), Vec3::splat(10.0), 0.5, 16);
    for sampling in [DiscSampling::Random, DiscSampling::Table] {
        let (open, _) = shade(&geometry(false), light, sampling, 0);
        let n = 4000;
        let mut sum = 0.0f64;
        for s in 0..n {
            let (l, stats) = shade(&geometry(true), light, sampling, s);
            assert_eq!(stats.shadow, 16);
            sum += f64::from(l.x / open.x);
        }
        let mean = sum / f64::from(n);
        assert!((mean - 0.5).abs() < 0.005, "{sampling:?}: {mean}");
    }
}

/// Radius zero is the point light: the same bits and a single shadow ray, whatever the count.
#[test]
fn zero_radius_is_the_point_light() {
    for occluded in [false, true] {
        let tris = geometry(occluded);
        let point = Light::point(Vec3::new(0.3, 4.0, 0.2), Vec3::splat(10.0));
        let ball = Light::ball(point.position, point.intensity, 0.0, 16);
        for s in 0..8 {
            let (a, sa) = shade(&tris, point, DiscSampling::Table, s);
            let (b, sb) = shade(&tris, ball, DiscSampling::Table, s);
            assert_eq!(
                a.to_array().map(f32::to_bits),
                b.to_array().map(f32::to_bits)
            );
            assert_eq!((sa.shadow, sb.shadow), (1, 1));
        }
    }
}

/// An unoccluded ball gives exactly the point light's radiance (visibility 1 multiplies exactly).
#[test]
fn unoccluded_ball_equals_point() {
    let tris = geometry(false);
    let point = Light::point(Vec3::new(0.3, 4.0, 0.2), Vec3::splat(10.0));
    let ball = Light::ball(point.position, point.intensity, 0.7, 8);
    let (a, _) = shade(&tris, point, DiscSampling::Table, 0);
    let (b, sb) = shade(&tris, ball, DiscSampling::Table, 0);
    assert_eq!(
        a.to_array().map(f32::to_bits),
        b.to_array().map(f32::to_bits)
    );
    assert_eq!(sb.shadow, 8);
}
