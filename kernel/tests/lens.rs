//! The thin lens: the pinhole limit bit for bit, sharp focus on the focal plane, and the
//! thin-lens circle of confusion elsewhere.

use fuji_kernel::camera::{Camera, CameraError};
use fuji_kernel::disc::concentric;
use fuji_kernel::rng::Stream;
use glam::Vec3;

fn camera() -> Camera {
    Camera::look_at(
        Vec3::new(0.0, 1.0, 6.0),
        Vec3::new(0.0, 0.5, 0.0),
        Vec3::Y,
        40.0,
        64,
        48,
        [0.0; 2],
    )
    .unwrap()
}

/// The point a ray reaches at depth `d` along the viewing direction.
fn at_depth(cam: &Camera, ray: &fuji_kernel::ray::Ray, d: f32) -> Vec3 {
    let base = cam.position();
    let t = (d - (ray.origin - base).dot(cam.forward())) / ray.dir.dot(cam.forward());
    ray.at(t)
}

#[test]
fn zero_radius_is_the_pinhole() {
    let pinhole = camera();
    let lens = camera().with_lens(0.0, 3.0).unwrap();
    assert!(!lens.has_lens());
    for k in 0..500u32 {
        let s = Stream::new(1, k, 0);
        let (x, y) = (s.uniform(0) * 64.0, s.uniform(1) * 48.0);
        let p = concentric(s.uniform(2), s.uniform(3));
        assert_eq!(lens.lens_ray(x, y, 0.5, p), pinhole.ray(x, y, 0.5));
    }
}

#[test]
fn the_focal_plane_stays_sharp() {
    let f = 4.0;
    let cam = camera().with_lens(0.3, f).unwrap();
    for k in 0..200u32 {
        let s = Stream::new(2, k, 0);
        let (x, y) = (s.uniform(0) * 64.0, s.uniform(1) * 48.0);
        let centre = at_depth(&cam, &camera().ray(x, y, 0.0), f);
        for j in 0..16u32 {
            let p = concentric(
                Stream::new(3, k, j).uniform(0),
                Stream::new(3, k, j).uniform(1),
            );
            let q = at_depth(&cam, &cam.lens_ray(x, y, 0.0, p), f);
            assert!((q - centre).length() < 2e-5, "{q} vs {centre}");
        }
    }
}

/// At depth `d`, a ray from the lens rim lands `R |f - d| / f` from the pinhole ray.
#[test]
fn circle_of_confusion_follows_the_thin_lens() {
    let (radius, f) = (0.25f32, 5.0f32);
    let cam = camera().with_lens(radius, f).unwrap();
    for d in [1.0f32, 2.5, 4.0, 7.0, 20.0] {
        let expected = radius * (f - d).abs() / f;
        for k in 0..64u32 {
            let angle = k as f32 * 0.1;
            let rim = [libm::cosf(angle), libm::sinf(angle)];
            let (x, y) = (32.0 + k as f32 * 0.3, 20.0);
            let centre = at_depth(&cam, &camera().ray(x, y, 0.0), d);
            let spot = at_depth(&cam, &cam.lens_ray(x, y, 0.0, rim), d);
            let r = (spot - centre).length();
            assert!(
                (r - expected).abs() < 1e-4 * (1.0 + expected),
                "d {d}: {r} vs {expected}"
            );
        }
    }
}

#[test]
fn bad_lenses_are_refused() {
    for (r, f) in [
        (-0.1, 1.0),
        (f32::NAN, 1.0),
        (0.1, 0.0),
        (0.1, -2.0),
        (0.1, f32::INFINITY),
    ] {
        assert_eq!(camera().with_lens(r, f), Err(CameraError::Lens), "{r} {f}");
    }
}
