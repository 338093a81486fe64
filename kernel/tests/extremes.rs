//! The extremes suite: one named test per extreme the kernel must survive, gathered in one place.
//! Each limit case is checked bit for bit against its simple counterpart; every other extreme
//! must give a finite answer, a miss or an error value, never a panic.
//!
//! Deeper versions of several of these live beside the code they test (the grid's boundary rays
//! in `tests/tests/grid.rs`, the dielectric closed forms in `dielectric.rs`); this file is the
//! list.

mod common;

use common::{one_pixel, shade_one};
use fuji_kernel::brute;
use fuji_kernel::camera::Camera;
use fuji_kernel::fresnel;
use fuji_kernel::grid::{Cell, GridLevel, GridParams, GridPlan, build::build_into};
use fuji_kernel::light::Light;
use fuji_kernel::material::Material;
use fuji_kernel::motion::{Motion, MotionTriangle, STORED, Span, bound_motion, spans_for};
use fuji_kernel::ray::Ray;
use fuji_kernel::rng::Stream;
use fuji_kernel::sampler::PixelSampler;
use fuji_kernel::scene::{MAX_DEPTH, Settings};
use fuji_kernel::shapes::{icosphere_triangle, quad};
use fuji_kernel::triangle::{Triangle, intersect};
use glam::Vec3;

fn sphere(scale: f32, offset: Vec3) -> Vec<Triangle> {
    (0..1280)
        .map(|k| {
            let t = icosphere_triangle(3, k).unwrap();
            Triangle {
                v: t.v.map(|p| p * scale + offset),
            }
        })
        .collect()
}

/// Rays from the centre of a closed sphere, in random and in axis directions: every one hits,
/// and the grid agrees with brute force.
fn no_leaks(tris: &[Triangle], centre: Vec3) {
    let (plan, sizes) = GridPlan::sized(tris, &GridParams::DEFAULT, |n| vec![0u32; n]).unwrap();
    let (mut l, mut c, mut r) = (
        vec![GridLevel::EMPTY; sizes.levels],
        vec![Cell::default(); sizes.cells],
        vec![0u32; sizes.refs],
    );
    let grid = build_into(&plan, tris, &mut l, &mut c, &mut r).unwrap();
    let axes = [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z];
    for n in 0..2000u32 {
        let s = Stream::new(3, n, 0);
        let d = match axes.get(n as usize) {
            Some(&a) => a,
            None => Vec3::new(s.uniform(0) - 0.5, s.uniform(1) - 0.5, s.uniform(2) - 0.5),
        };
        let ray = Ray::new(centre, d);
        let hit = brute::closest_hit(tris, &ray);
        assert!(hit.is_some(), "ray {n} ({d}) leaked");
        assert_eq!(grid.closest_hit(tris, &ray), hit, "ray {n}");
    }
}

#[test]
fn grazing_ray_in_the_triangle_plane_misses() {
    let t = Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y);
    assert_eq!(
        intersect(&Ray::new(Vec3::new(-1.0, 0.2, 0.0), Vec3::X), &t, 0),
        None
    );
    // A hair off the plane: a hit inside the triangle, finite.
    let hit = intersect(
        &Ray::new(Vec3::new(-1.0, 0.2, 1e-6), Vec3::new(1.0, 0.0, -1e-6)),
        &t,
        0,
    )
    .expect("grazing hit");
    assert!(hit.t.is_finite() && hit.b.iter().all(|b| (0.0..=1.0).contains(b)));
}

#[test]
fn axis_parallel_rays_hit_a_closed_mesh() {
    no_leaks(&sphere(1.0, Vec3::ZERO), Vec3::ZERO);
}

#[test]
fn cell_boundary_rays_equal_brute_force() {
    // A unit-cell grid over a flat field: rays along the cell faces and edges.
    let mut tris = Vec::new();
    for i in 0..8 {
        for j in 0..8 {
            let o = Vec3::new(i as f32, 0.0, j as f32);
            tris.extend(quad().iter().map(|t| Triangle {
                v: t.v.map(|p| p + o + Vec3::new(0.5, 0.0, 0.5)),
            }));
        }
    }
    let (plan, sizes) =
        GridPlan::sized(&tris[..], &GridParams::DEFAULT, |n| vec![0u32; n]).unwrap();
    let (mut l, mut c, mut r) = (
        vec![GridLevel::EMPTY; sizes.levels],
        vec![Cell::default(); sizes.cells],
        vec![0u32; sizes.refs],
    );
    let grid = build_into(&plan, &tris[..], &mut l, &mut c, &mut r).unwrap();
    for k in 0..=8 {
        for dir in [Vec3::X, Vec3::Z, Vec3::new(1.0, -0.001, 1.0)] {
            let ray = Ray::new(Vec3::new(k as f32, 1e-3, k as f32) - dir * 20.0, dir);
            assert_eq!(
                grid.closest_hit(&tris, &ray),
                brute::closest_hit(&tris, &ray)
            );
        }
    }
}

#[test]
fn huge_coordinates_do_not_leak() {
    // Objects large against the grid's padding there (2^-18 of the magnitude: 11 units at 3e6);
    // a unit sphere at 3e6 is exact too, but every cell then lists every triangle and the build
    // takes a minute.
    no_leaks(
        &sphere(100.0, Vec3::new(1e6, -2e6, 3e6)),
        Vec3::new(1e6, -2e6, 3e6),
    );
    no_leaks(&sphere(1000.0, Vec3::splat(1e7)), Vec3::splat(1e7));
}

#[test]
fn tiny_coordinates_do_not_leak() {
    no_leaks(&sphere(1e-6, Vec3::ZERO), Vec3::ZERO);
}

#[test]
fn zero_area_triangles_are_never_hit() {
    let flat = [
        Triangle::new(Vec3::ZERO, Vec3::X, Vec3::X * 2.0),
        Triangle::new(Vec3::Y, Vec3::Y, Vec3::Y),
    ];
    for n in 0..500u32 {
        let s = Stream::new(5, n, 0);
        let o = Vec3::new(s.uniform(0), s.uniform(1), s.uniform(2)) * 4.0 - 2.0;
        let ray = Ray::new(o, Vec3::new(1.0, 0.5, 0.0) - o);
        assert_eq!(brute::closest_hit(&flat, &ray), None);
    }
    // The grid over them is empty of references, and answers misses.
    let (_, sizes) = GridPlan::sized(&flat[..], &GridParams::DEFAULT, |n| vec![0u32; n]).unwrap();
    assert_eq!(sizes.refs, 0);
}

#[test]
fn needle_triangles_give_finite_hits() {
    let needle = Triangle::new(
        Vec3::ZERO,
        Vec3::new(1e4, 0.0, 0.0),
        Vec3::new(0.0, 1e-4, 0.0),
    );
    let mut hits = 0;
    for n in 0..1000u32 {
        let s = Stream::new(6, n, 0);
        let x = s.uniform(0) * 1e4;
        let y = s.uniform(1) * 1e-4 * (1.0 - x / 1e4);
        if let Some(h) = intersect(&Ray::new(Vec3::new(x, y, 1.0), -Vec3::Z), &needle, 0) {
            assert!(h.t.is_finite() && (h.t - 1.0).abs() < 1e-3);
            hits += 1;
        }
    }
    assert!(hits > 900, "{hits} of 1000 aimed rays hit the needle");
}

#[test]
fn ior_exactly_one_is_no_interface() {
    let d = Vec3::new(0.3, -0.8, 0.1).normalize();
    assert_eq!(fresnel::refract(d, Vec3::Y, 1.0), Some(d));
    assert_eq!(fresnel::exact(0.3, 1.0), 0.0);
}

#[test]
fn ior_near_one_reflects_almost_nothing() {
    for eta in [1.0 + 1e-6, 1.0 - 1e-6, 1.0001, 0.9999] {
        for cos in [1.0, 0.5, 0.1] {
            let r = fresnel::exact(cos, eta);
            assert!(
                r.is_finite() && (0.0..1e-3).contains(&r),
                "eta {eta} cos {cos}: {r}"
            );
        }
    }
    // Even this close to 1, a denser side reflects totally at grazing incidence.
    assert_eq!(fresnel::exact(0.01, 1.0001), 1.0);
}

#[test]
fn very_high_ior_stays_finite() {
    for eta in [1e-4f32, 1e4] {
        for cos in [1.0, 0.5, 1e-6] {
            let r = fresnel::exact(cos, eta);
            assert!(r.is_finite() && (0.0..=1.0).contains(&r), "eta {eta}: {r}");
        }
    }
}

#[test]
fn critical_angle_exactly() {
    let eta = 1.5f32;
    // Beyond the critical angle everything reflects; at it the transmitted ray grazes.
    let sin_c = 1.0 / eta;
    let cos_c = (1.0 - sin_c * sin_c).sqrt();
    let r = fresnel::exact(cos_c, eta);
    assert!(r > 0.99 && r <= 1.0, "{r}");
    assert_eq!(fresnel::exact(cos_c * 0.999, eta), 1.0);
    let d = Vec3::new(sin_c, -cos_c, 0.0);
    if let Some(t) = fresnel::refract(d, Vec3::Y, eta) {
        assert!(t.is_finite() && t.y.abs() < 1e-3, "{t}");
    }
}

#[test]
fn zero_light_radius_is_the_point_light() {
    let floor = quad();
    let point = Light::point(Vec3::new(0.2, 2.0, 0.1), Vec3::splat(5.0));
    let ball = Light::ball(point.position, point.intensity, 0.0, 16);
    let ray = Ray::new(Vec3::new(0.0, 1.0, 0.3), Vec3::new(0.1, -1.0, -0.2)).culling(true);
    let sampler = PixelSampler::new(1, 0, 0, 1);
    let shade = |light: Light| {
        shade_one(
            &floor,
            &[0, 0],
            &[Material::DEFAULT],
            &[light],
            one_pixel(),
            ray,
            &sampler,
        )
        .0
    };
    assert_eq!(
        shade(point).to_array().map(f32::to_bits),
        shade(ball).to_array().map(f32::to_bits)
    );
}

#[test]
fn zero_aperture_is_the_pinhole() {
    let cam = Camera::look_at(
        Vec3::new(0.0, 1.0, 4.0),
        Vec3::ZERO,
        Vec3::Y,
        40.0,
        64,
        48,
        [0.0; 2],
    )
    .unwrap();
    let lens = cam.with_lens(0.0, 3.0).unwrap();
    for (x, y) in [(0.5, 0.5), (31.7, 22.1), (63.9, 47.9)] {
        assert_eq!(lens.lens_ray(x, y, 0.3, [0.7, -0.2]), cam.ray(x, y, 0.3));
    }
}

#[test]
fn zero_motion_is_the_static_triangle() {
    let t = Triangle::new(
        Vec3::new(1e6, 0.1, -3.0),
        Vec3::new(2.5, 1e-7, 0.0),
        Vec3::splat(-7.25),
    );
    for k in 2..6usize {
        let keys = vec![t; k];
        let per = spans_for(&keys);
        let mut spans = vec![Span::ZERO; (k - 1) * per as usize];
        let bound = bound_motion(&keys, per, &mut spans).unwrap();
        let m = MotionTriangle {
            first_key: 0,
            keys: k as u32,
            rest: STORED,
            first_normal: 0,
            first_span: 0,
            spans: per,
            bound,
            material: 0,
            smooth: false,
        };
        let ms = [m];
        let motion = Motion::new(&ms, &keys, &[], &spans).unwrap();
        for time in [0.0, 0.37, 0.5, 1.0, -5.0, 9.0, f32::NAN] {
            assert_eq!(motion.triangle_at(0, time), Some(t), "{k} keys at {time}");
        }
    }
}

#[test]
fn zero_length_shutter_is_one_instant() {
    let cam = Camera::look_at(Vec3::Z, Vec3::ZERO, Vec3::Y, 40.0, 8, 8, [0.42; 2]).unwrap();
    for u in [0.0, 0.25, 0.999] {
        assert_eq!(cam.time(u), 0.42);
        assert_eq!(cam.ray(3.0, 4.0, u).time, 0.42);
    }
}

#[test]
fn maximum_recursion_depth_is_reached_and_bounded() {
    // Two facing mirrors: the path bounces MAX_DEPTH times and stops, finite.
    let mirror = Material {
        mirror: Vec3::splat(0.99),
        diffuse: Vec3::splat(0.01),
        ..Material::DEFAULT
    };
    let wall = |z: f32, flip: bool| {
        let (a, b, c, d) = (
            Vec3::new(-5.0, -5.0, z),
            Vec3::new(5.0, -5.0, z),
            Vec3::new(5.0, 5.0, z),
            Vec3::new(-5.0, 5.0, z),
        );
        if flip {
            [Triangle::new(a, c, b), Triangle::new(a, d, c)]
        } else {
            [Triangle::new(a, b, c), Triangle::new(a, c, d)]
        }
    };
    let mut tris = wall(-1.0, false).to_vec();
    tris.extend(wall(1.0, true));
    let settings = Settings {
        max_depth: MAX_DEPTH,
        background: Vec3::ONE,
        ..one_pixel()
    };
    let lights = [Light::point(Vec3::ZERO, Vec3::ONE)];
    let ray = Ray::new(Vec3::new(0.0, 0.0, 0.5), Vec3::new(0.0, 0.001, -1.0)).culling(true);
    let (l, stats) = shade_one(
        &tris,
        &[0, 0, 0, 0],
        &[mirror],
        &lights,
        settings,
        ray,
        &PixelSampler::new(1, 0, 0, 1),
    );
    assert!(l.is_finite());
    assert_eq!(stats.reflection, u64::from(MAX_DEPTH), "{stats:?}");
}

/// Triangles near `f32::MAX` project to finite raster polygons: one whose near-plane clip rounds
/// at that scale (the clipped vertices landed at `z = 0` and their `1 / z` overflowed), and one
/// whose view coordinates, sums of three such products, overflow `f32`.
#[test]
fn projection_near_f32_max_is_finite() {
    let (t, m) = (2.938_736e-39_f32, f32::MAX);
    let cam = Camera::look_at(
        Vec3::splat(t),
        Vec3::new(t, 7.919_572_4, t),
        Vec3::new(t, 0.0, -5.878_778_5),
        0.992_332_76,
        16,
        9,
        [0.0, 0.0],
    )
    .unwrap();
    let clipped = Triangle::new(
        Vec3::new(0.0, m, m),
        Vec3::new(-0.0, m, t),
        Vec3::new(m, t, m),
    );
    // Looking along z with the right and up directions diagonal in x and y: a point's
    // horizontal view coordinate sums two products past `f32::MAX / 2`.
    let far = Camera::look_at(
        Vec3::ZERO,
        Vec3::Z,
        Vec3::new(-1.0, 1.0, 0.0),
        120.0,
        16,
        9,
        [0.0, 0.0],
    )
    .unwrap();
    let beyond = Triangle::new(
        Vec3::new(0.75 * m, 0.75 * m, 0.9 * m),
        Vec3::new(0.72 * m, 0.78 * m, 0.9 * m),
        Vec3::new(0.78 * m, 0.72 * m, 0.88 * m),
    );
    assert!(!far.to_view(beyond.v[0]).x.is_finite());
    for (cam, tri) in [(&cam, &clipped), (&far, &beyond)] {
        for cull in [true, false] {
            if let Some(poly) = fuji_kernel::raster::project_with(cam, tri, cull) {
                assert!(poly.len() >= 3);
                assert!(
                    poly.vertices().iter().flatten().all(|c| c.is_finite()),
                    "{:?}",
                    poly.vertices()
                );
            }
        }
    }
    // Both are seen: neither is dropped to make the answer finite.
    assert!(fuji_kernel::raster::project_with(&cam, &clipped, false).is_some());
    assert!(fuji_kernel::raster::project_with(&far, &beyond, false).is_some());
}
