//! Properties and extremes of the watertight ray–triangle test and the brute-force queries.

use fuji_kernel::brute::{any_hit, closest_hit};
use fuji_kernel::ray::Ray;
use fuji_kernel::rng::Stream;
use fuji_kernel::shapes::{cube, icosphere_len, icosphere_triangle};
use fuji_kernel::transform::Transform;
use fuji_kernel::triangle::{Facing, Hit, Triangle, intersect};
use glam::Vec3;
use proptest::prelude::*;

fn v3() -> impl Strategy<Value = Vec3> {
    (-10.0f32..10.0, -10.0f32..10.0, -10.0f32..10.0).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// Triangles including degenerate ones: repeated vertices and collinear vertices.
fn triangle() -> impl Strategy<Value = Triangle> {
    prop_oneof![
        6 => (v3(), v3(), v3()).prop_map(|(a, b, c)| Triangle::new(a, b, c)),
        1 => (v3(), v3()).prop_map(|(a, b)| Triangle::new(a, b, a)),
        1 => (v3(), v3(), 0.0f32..1.0).prop_map(|(a, b, s)| Triangle::new(a, b, a.lerp(b, s))),
        1 => v3().prop_map(|a| Triangle::new(a, a, a)),
    ]
}

fn ray() -> impl Strategy<Value = Ray> {
    (v3(), v3()).prop_map(|(o, d)| Ray::new(o, d))
}

fn assert_finite(hit: &Hit) {
    assert!(hit.t.is_finite(), "{hit:?}");
    assert!(
        hit.b
            .iter()
            .all(|b| b.is_finite() && (0.0..=1.0).contains(b)),
        "{hit:?}"
    );
    assert!((hit.b.iter().sum::<f32>() - 1.0).abs() < 1e-4, "{hit:?}");
}

proptest! {
    #![proptest_config(ProptestConfig {
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::Direct(concat!(env!("CARGO_TARGET_TMPDIR"), "/proptest-regressions/kernel-intersection.txt")),
        )),
        ..ProptestConfig::with_cases(512)
    })]

    #[test]
    fn any_hit_agrees_with_closest_hit(tris in prop::collection::vec(triangle(), 1..40), ray in ray()) {
        let closest = closest_hit(&tris, &ray);
        prop_assert_eq!(any_hit(&tris, &ray), closest.is_some());
        if let Some(hit) = closest {
            assert_finite(&hit);
            // Nothing in the soup is closer.
            for (tri, i) in tris.iter().zip(0u32..) {
                if let Some(other) = intersect(&ray, tri, i) {
                    prop_assert!(!other.is_closer_than(&hit));
                }
            }
        }
    }

    #[test]
    fn hits_are_never_nan(tri in triangle(), ray in ray()) {
        if let Some(hit) = intersect(&ray, &tri, 0) {
            assert_finite(&hit);
            prop_assert!(hit.t > ray.tmin && hit.t < ray.tmax);
            // The hit point lies on the ray and on the triangle, up to rounding.
            let on_ray = ray.at(hit.t);
            let on_tri = tri.point(hit.b);
            let scale = 1.0 + on_ray.abs().max_element() + ray.dir.length() * hit.t;
            prop_assert!((on_ray - on_tri).length() <= 1e-3 * scale, "{on_ray} vs {on_tri}");
        }
    }

    /// Visiting the triangles in any order finds the same closest hit.
    #[test]
    fn order_independent(tris in prop::collection::vec(triangle(), 1..30), ray in ray(), rot in 0usize..30) {
        let a = closest_hit(&tris, &ray);
        let mut by_hand: Option<Hit> = None;
        let n = tris.len();
        for k in 0..n {
            let i = (k + rot) % n;
            if let Some(h) = intersect(&ray, &tris[i], i as u32) {
                if by_hand.is_none_or(|b| h.is_closer_than(&b)) {
                    by_hand = Some(h);
                }
            }
        }
        prop_assert_eq!(a, by_hand);
    }

    /// A culling ray finds exactly the front-side hits of the same ray without culling (the
    /// test rejects a back side before it runs the edge functions), for rays aimed at a point
    /// of the triangle, its vertices and edges included, and at random.
    #[test]
    fn culling_keeps_exactly_the_front_hits(tri in triangle(), o in v3(), w in (0.0f32..1.0, 0.0f32..1.0), aim in 0u8..4, tmax in prop_oneof![Just(f32::INFINITY), 0.0f32..2.0]) {
        let (a, b) = w;
        let target = match aim {
            0 => tri.v[usize::from(a < 0.5) + usize::from(b < 0.5)],
            1 => tri.v[0].lerp(tri.v[1], a),
            2 => tri.point([a * (1.0 - b), (1.0 - a) * (1.0 - b), b]),
            _ => o + Vec3::new(a, b, 1.0 - a),
        };
        let ray = Ray::new(o, target - o).with_interval(0.0, tmax);
        let front = intersect(&ray, &tri, 3).filter(|h| h.facing == Facing::Front);
        prop_assert_eq!(intersect(&ray.culling(true), &tri, 3), front);
    }

    /// Non-finite input never produces a hit.
    #[test]
    fn non_finite_input_misses(tri in triangle(), ray in ray(), which in 0usize..4) {
        let bad = [f32::NAN, f32::INFINITY, f32::NEG_INFINITY][which % 3];
        let mut t = tri;
        t.v[which % 3].x = bad;
        prop_assert!(intersect(&ray, &t, 0).is_none());
        let r = Ray { dir: Vec3::new(bad, ray.dir.y, ray.dir.z), ..ray };
        prop_assert!(intersect(&r, &tri, 0).is_none());
    }
}

fn unit_triangle() -> Triangle {
    Triangle::new(
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
    )
}

/// The side is the same whatever the direction's dominant axis and sign (the shear permutes and
/// swaps axes); found by a ray going up through a downward-facing triangle off the axis.
#[test]
fn facing_for_oblique_rays() {
    let tri = Triangle::new(
        Vec3::new(-5.0, 2.0, 5.0),
        Vec3::new(0.0, 2.0, -5.0),
        Vec3::new(0.0, 2.0, 5.0),
    );
    assert!(tri.normal().y < 0.0);
    for dir in [
        Vec3::new(-0.3, 4.0, 0.0),
        Vec3::new(-0.3, 4.0, 0.2),
        Vec3::new(0.0, 1.0, 0.0),
    ] {
        let h = intersect(&Ray::new(Vec3::new(-1.0, 0.0, 0.0), dir), &tri, 0).unwrap();
        assert_eq!(h.facing, Facing::Front, "{dir}");
        let h = intersect(&Ray::new(Vec3::new(-1.0, 4.0, 0.0), -dir), &tri, 0).unwrap();
        assert_eq!(h.facing, Facing::Back, "{dir}");
    }
}

#[test]
fn facing_follows_winding() {
    let tri = unit_triangle(); // normal +z
    let front = intersect(&Ray::new(Vec3::new(0.2, 0.2, 1.0), -Vec3::Z), &tri, 0).unwrap();
    assert_eq!(front.facing, Facing::Front);
    assert_eq!(front.t, 1.0);
    let back = intersect(&Ray::new(Vec3::new(0.2, 0.2, -1.0), Vec3::Z), &tri, 0).unwrap();
    assert_eq!(back.facing, Facing::Back);
    // Barycentrics weigh v0, v1, v2.
    assert!((front.b[1] - 0.2).abs() < 1e-6 && (front.b[2] - 0.2).abs() < 1e-6);
    // Facing holds for every dominant axis and sign.
    for axis in [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z] {
        let n = axis;
        let basis = fuji_kernel::basis::Basis::from_normal(n);
        let t = Triangle::new(
            basis.to_world(Vec3::new(-1.0, -1.0, 0.0)),
            basis.to_world(Vec3::new(1.0, -1.0, 0.0)),
            basis.to_world(Vec3::new(0.0, 1.0, 0.0)),
        );
        assert!(t.normal().dot(n) > 0.0);
        let h = intersect(&Ray::new(n * 2.0, -n), &t, 0).unwrap();
        assert_eq!(h.facing, Facing::Front, "axis {axis}");
        let h = intersect(&Ray::new(-n * 2.0, n), &t, 0).unwrap();
        assert_eq!(h.facing, Facing::Back, "axis {axis}");
    }
}

#[test]
fn axis_parallel_rays() {
    let tris = cube();
    for axis in [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z] {
        // Through the centre, through a face's diagonal (a shared edge), and along a face plane.
        let side = if axis.x != 0.0 { Vec3::Y } else { Vec3::X };
        for offset in [Vec3::ZERO, side * 0.25, side * 0.5] {
            let ray = Ray::new(-axis * 3.0 + offset, axis);
            let hit = closest_hit(&tris, &ray);
            if offset == side * 0.5 {
                // Along the plane of a face: the ray grazes the cube's edge faces; whatever it
                // reports must be finite.
                if let Some(h) = hit {
                    assert_finite(&h);
                }
            } else {
                let h = hit.unwrap_or_else(|| panic!("axis {axis} offset {offset}"));
                assert_eq!(h.t, 2.5, "axis {axis} offset {offset}");
                assert_eq!(h.facing, Facing::Front);
            }
        }
    }
}

#[test]
fn rays_in_the_plane_miss() {
    let tri = unit_triangle();
    for dir in [Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0), -Vec3::X] {
        for origin in [
            Vec3::new(-1.0, 0.2, 0.0),
            Vec3::new(0.2, -1.0, 0.0),
            Vec3::new(0.1, 0.1, 0.0),
        ] {
            assert!(
                intersect(&Ray::new(origin, dir), &tri, 0).is_none(),
                "{origin} {dir}"
            );
        }
    }
}

#[test]
fn degenerate_triangles_miss() {
    let a = Vec3::new(0.0, 0.0, 0.0);
    let b = Vec3::new(1.0, 1.0, 0.0);
    let degenerate = [
        Triangle::new(a, a, a),
        Triangle::new(a, b, a),
        Triangle::new(a, b, a.lerp(b, 0.5)),
    ];
    for tri in degenerate {
        for k in 0..1000u32 {
            let s = Stream::new(3, k, 0);
            let target = a.lerp(b, s.uniform(0));
            let origin = Vec3::new(s.uniform(1) - 0.5, s.uniform(2) - 0.5, 1.0);
            let ray = Ray::new(origin, target - origin);
            assert!(intersect(&ray, &tri, 0).is_none(), "{tri:?} {ray:?}");
        }
    }
}

#[test]
fn needle_triangles_are_finite() {
    // Long and thin: one edge of length 1e-7 against edges of length 1.
    let tri = Triangle::new(
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.0, 1e-7, 0.0),
    );
    let mut hits = 0;
    for k in 0..10_000u32 {
        let s = Stream::new(5, k, 0);
        let target = Vec3::new(s.uniform(0), s.uniform(1) * 2e-7 - 0.5e-7, 0.0);
        let origin = Vec3::new(s.uniform(2), s.uniform(3), 1.0);
        if let Some(h) = intersect(&Ray::new(origin, target - origin), &tri, 0) {
            assert_finite(&h);
            hits += 1;
        }
    }
    // Roughly the covered fraction of the target strip; the needle is hit at all.
    assert!(hits > 0);
}

fn sphere(level: u32, transform: &Transform) -> Vec<Triangle> {
    (0..icosphere_len(level).unwrap())
        .map(|k| {
            let t = icosphere_triangle(level, k).unwrap();
            Triangle::new(
                transform.point(t.v[0]),
                transform.point(t.v[1]),
                transform.point(t.v[2]),
            )
        })
        .collect()
}

/// Rays from outside aimed at points inside the sphere, and rays through every vertex and every
/// edge midpoint, all hit.
fn assert_watertight(tris: &[Triangle], centre: Vec3, radius: f32, rays: u32, seed: u64) {
    let mut misses = 0;
    for k in 0..rays {
        let s = Stream::new(seed, k, 0);
        let u = |d| s.uniform(d) * 2.0 - 1.0;
        let origin = centre + Vec3::new(u(0), u(1), u(2)).normalize_or(Vec3::X) * (3.0 * radius);
        // Inside the inscribed sphere of the tessellation (inradius > 0.79 at level 0).
        let target = centre + Vec3::new(u(3), u(4), u(5)) * (0.45 * radius);
        let ray = Ray::new(origin, target - origin);
        match closest_hit(tris, &ray) {
            Some(h) => assert_finite(&h),
            None => misses += 1,
        }
    }
    assert_eq!(misses, 0, "{misses} of {rays} rays slipped through");
    for tri in tris {
        for (i, j) in [(0, 1), (1, 2), (2, 0)] {
            for target in [tri.v[i], (tri.v[i] + tri.v[j]) * 0.5] {
                let origin = centre + (target - centre) * 3.0 + Vec3::new(1e-3, 2e-3, 0.0) * radius;
                let ray = Ray::new(origin, target - origin);
                assert!(closest_hit(tris, &ray).is_some(), "vertex/edge ray {ray:?}");
            }
        }
    }
}

#[test]
fn icosphere_is_watertight() {
    let tris = sphere(3, &Transform::IDENTITY);
    assert_watertight(&tris, Vec3::ZERO, 1.0, 100_000, 11);
}

#[test]
fn watertight_far_from_origin() {
    let offset = Vec3::splat(1e6);
    let t = Transform::from_srt(Vec3::splat(100.0), Vec3::new(10.0, 20.0, 30.0), offset).unwrap();
    let tris = sphere(2, &t);
    assert_watertight(&tris, offset, 100.0, 20_000, 12);
}

#[test]
fn watertight_tiny_triangles() {
    let t = Transform::from_srt(Vec3::splat(1e-6), Vec3::ZERO, Vec3::new(0.5, -0.25, 2.0)).unwrap();
    let tris = sphere(2, &t);
    assert_watertight(&tris, Vec3::new(0.5, -0.25, 2.0), 1e-6, 20_000, 13);
}

#[test]
fn interval_is_open() {
    let tri = unit_triangle();
    let ray = Ray::new(Vec3::new(0.2, 0.2, 1.0), -Vec3::Z);
    assert!(intersect(&ray.with_interval(0.0, 1.0), &tri, 0).is_none());
    assert!(intersect(&ray.with_interval(1.0, 2.0), &tri, 0).is_none());
    assert!(intersect(&ray.with_interval(0.999, 1.001), &tri, 0).is_some());
    let zero_dir = Ray::new(Vec3::new(0.2, 0.2, 1.0), Vec3::ZERO);
    assert!(intersect(&zero_dir, &tri, 0).is_none());
}

/// Far from the origin the triangle test still finds the hit: up to the harness's limit of 1e18
/// the same triangle, scaled, is hit at the scaled distance with the same barycentrics, where
/// the scaled distance (a cubic in the coordinates) would overflow `f32` past about 1e12.
#[test]
fn huge_coordinates_are_hit_at_the_scaled_distance() {
    for e in [0, 6, 12, 13, 15, 17, 18] {
        let s = 10f32.powi(e);
        let tri = Triangle::new(
            Vec3::new(-s, -s, 0.0),
            Vec3::new(s, -s, 0.0),
            Vec3::new(0.0, s, 0.0),
        );
        let ray = Ray::new(Vec3::new(0.1 * s, 0.0, 3.0 * s), Vec3::new(0.0, 0.0, -1.0));
        let hit = intersect(&ray, &tri, 0).unwrap_or_else(|| panic!("1e{e}: missed"));
        assert!((hit.t / s - 3.0).abs() < 1e-5, "1e{e}: t = {}", hit.t);
        let b = hit.b;
        assert!(
            (b[0] - 0.2).abs() < 1e-5 && (b[1] - 0.3).abs() < 1e-5,
            "1e{e}: {b:?}"
        );
        assert_finite(&hit);
    }
}
