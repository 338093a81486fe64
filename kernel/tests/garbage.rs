//! Arbitrary `f32` — NaN, infinities, subnormals, the largest and smallest numbers — into every
//! public kernel entry point: no panic, anywhere; a bad scene is an error value, and a scene that
//! is accepted renders finite pixels.

use fuji_kernel::accel::Accel;
use fuji_kernel::camera::Camera;
use fuji_kernel::grid::{Cell, GridLevel, GridParams, GridPlan, build::build_into};
use fuji_kernel::integrator::{Integrator, PathSettings};
use fuji_kernel::light::Light;
use fuji_kernel::material::Material;
use fuji_kernel::motion::{Motion, MotionTriangle, Segment, Span, bound_motion, spans_for};
use fuji_kernel::photon::{Photon, kdtree};
use fuji_kernel::ray::Ray;
use fuji_kernel::render::{Tile, render_pixel, render_tile};
use fuji_kernel::scene::{Scene, Settings, Shading};
use fuji_kernel::stats::RayStats;
use fuji_kernel::triangle::{Triangle, intersect};
use fuji_kernel::{brute, disc, fresnel, raster, transform::Transform};
use glam::Vec3;
use proptest::prelude::*;

/// Any float, the special ones often.
fn any_f32() -> impl Strategy<Value = f32> {
    prop_oneof![
        3 => prop::num::f32::ANY,
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(f32::NEG_INFINITY),
        1 => Just(f32::MAX),
        1 => Just(f32::MIN_POSITIVE / 4.0),
        1 => Just(0.0),
        1 => Just(-0.0),
        4 => -10.0f32..10.0,
    ]
}

fn v3() -> impl Strategy<Value = Vec3> {
    (any_f32(), any_f32(), any_f32()).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn tri() -> impl Strategy<Value = Triangle> {
    (v3(), v3(), v3()).prop_map(|(a, b, c)| Triangle::new(a, b, c))
}

fn ray() -> impl Strategy<Value = Ray> {
    (v3(), v3(), any_f32(), any_f32(), any_f32(), any::<bool>())
        .prop_map(|(o, d, a, b, t, c)| Ray::new(o, d).with_interval(a, b).at_time(t).culling(c))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn intersection_and_brute_force(tris in prop::collection::vec(tri(), 0..12), r in ray()) {
        for (t, i) in tris.iter().zip(0u32..) {
            if let Some(h) = intersect(&r, t, i) {
                prop_assert!(h.t.is_finite() && h.b.iter().all(|b| b.is_finite()));
            }
        }
        let closest = brute::closest_hit(&tris, &r);
        prop_assert_eq!(brute::any_hit(&tris, &r), closest.is_some());
    }

    #[test]
    fn grid_build_and_walk(tris in prop::collection::vec(tri(), 0..12), r in ray(), density in any_f32()) {
        let params = GridParams { density, ..GridParams::DEFAULT };
        if let Ok(plan) = GridPlan::new(&tris[..], &params) {
            let mut scratch = vec![0u32; plan.count_scratch_len(&tris[..]).min(1 << 20)];
            if let Ok(sizes) = plan.count(&tris[..], &mut scratch) {
                prop_assume!(sizes.cells < 1 << 22 && sizes.refs < 1 << 22);
                let (mut l, mut c, mut f) = (vec![GridLevel::EMPTY; sizes.levels], vec![Cell::default(); sizes.cells], vec![0u32; sizes.refs]);
                let grid = build_into(&plan, &tris[..], &mut l, &mut c, &mut f).unwrap();
                prop_assert_eq!(grid.closest_hit(&tris, &r), brute::closest_hit(&tris, &r));
            }
        }
    }

    #[test]
    fn camera_and_projection(p in v3(), t in v3(), up in v3(), fov in any_f32(), s in (any_f32(), any_f32()), lens in (any_f32(), any_f32()), xy in (any_f32(), any_f32()), q in tri()) {
        if let Ok(cam) = Camera::look_at(p, t, up, fov, 16, 9, [s.0.min(s.1), s.0.max(s.1)]) {
            let _ = cam.ray(xy.0, xy.1, 0.5);
            if let Ok(l) = cam.with_lens(lens.0, lens.1) {
                let _ = l.lens_ray(xy.0, xy.1, 0.5, [0.3, -0.2]);
            }
            if let Some(poly) = raster::project(&cam, &q) {
                prop_assert!(poly.vertices().iter().flatten().all(|c| c.is_finite()));
            }
        }
    }

    /// A polygon made by the caller, of any vertices, scanned over any sample positions: huge
    /// coordinates once overflowed the edge functions.
    #[test]
    fn scanning_any_polygon(
        vertices in prop::collection::vec((any_f32(), any_f32(), any_f32()), 0..12),
        scale in prop_oneof![Just(1.0f64), Just(1e6), Just(1e12), Just(1e300)],
        samples in prop::collection::vec((any::<i64>(), any::<i64>()), 0..8),
        spp in 0u32..4,
    ) {
        let v: Vec<[f64; 3]> = vertices
            .iter()
            .map(|&(x, y, z)| [f64::from(x) * scale, f64::from(y) * scale, f64::from(z)])
            .collect();
        let poly = raster::clip::Polygon::from_vertices(&v);
        prop_assert_eq!(poly.is_some(), v.len() <= raster::clip::MAX_VERTICES);
        if let Some(poly) = poly {
            // Samples at the vertices too, inside the polygon's box, where edge functions run.
            let at_vertices = v.iter().map(|p| [(p[0] * 256.0) as i64, (p[1] * 256.0) as i64]);
            let samples: Vec<[i64; 2]> =
                samples.iter().map(|&(x, y)| [x, y]).chain(at_vertices).take(8).collect();
            let tile = Tile { x: 0, y: 0, width: 2, height: 2 };
            let mut covered = 0usize;
            raster::scan(&tile, spp, &poly, &samples, |k, _| {
                assert!(k < samples.len());
                covered += 1;
            });
            prop_assert!(covered <= samples.len() * v.len());
        }
    }

    #[test]
    fn optics_and_discs(cos in any_f32(), eta in any_f32(), d in v3(), n in v3(), u in any_f32(), v in any_f32(), k in any::<u32>()) {
        let _ = fresnel::refract(d, n, eta);
        let r = fresnel::exact(cos, eta);
        let _ = fresnel::schlick(cos, eta);
        if cos.is_finite() && eta.is_finite() && eta > 0.0 && (0.0..=1.0).contains(&cos) {
            prop_assert!((0.0..=1.0).contains(&r) || r.is_nan(), "R = {}", r);
        }
        let _ = disc::point(disc::spiral_for(k % 100), k, u, v);
        let _ = disc::concentric(u, v);
        let _ = Transform::from_srt(d, n, Vec3::new(u, v, cos));
    }

    #[test]
    fn photon_tree_build_and_queries(points in prop::collection::vec((v3(), v3()), 0..40), at in v3(), r in any_f32()) {
        let mut photons: Vec<Photon> = points
            .iter()
            .map(|&(position, power)| Photon { position, power, incoming: Vec3::Y, axis: 0 })
            .collect();
        prop_assert!(kdtree::build(&mut photons).is_ok());
        let found = kdtree::nearest::<4>(&photons, at, r, 9);
        prop_assert!(found.len() <= 4);
        kdtree::within(&photons, at, r, |_, d2| { assert!(d2 < r); r });
    }

    #[test]
    fn motion_bounds(keys in prop::collection::vec(tri(), 0..5), time in any_f32()) {
        let per = spans_for(&keys);
        let n = keys.len().max(1);
        let mut seg = vec![Segment::ZERO; n - 1];
        let mut spans = vec![Span::ZERO; (n - 1) * per as usize];
        if let Some(bound) = bound_motion(&keys, per, &mut seg, &mut spans) {
            let m = [MotionTriangle { first_key: 0, keys: keys.len() as u32, first_segment: 0, first_span: 0, spans: per, bound, material: 0, smooth: false }];
            if let Ok(motion) = Motion::new(&m, &keys, &[], &seg, &spans) {
                let _ = motion.triangle_at(0, time);
                let _ = motion.bounds(0);
            }
        }
    }

    /// A scene from arbitrary numbers is refused, or renders finite pixels.
    #[test]
    fn scenes_render_finite_or_are_refused(
        tris in prop::collection::vec(tri(), 1..6),
        light in (v3(), v3(), any_f32()),
        m in (v3(), v3(), any_f32(), v3(), any_f32()),
        bg in v3(),
    ) {
        let shading = vec![Shading::flat(0); tris.len()];
        let material = Material { diffuse: m.0, mirror: m.1, gloss: m.2, transmission: m.3, ior: m.4, ..Material::DEFAULT };
        let lights = [Light::ball(light.0, light.1, light.2, 2)];
        let path = Integrator::Path(PathSettings { diffuse_bounces: 2, max_bounces: 8 });
        for integrator in [Integrator::Whitted, path] {
            let settings = Settings { width: 3, height: 2, spp: 2, max_depth: 3, background: bg, integrator, ..Settings::DEFAULT };
            let cam = Camera::look_at(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Vec3::Y, 40.0, 3, 2, [0.0; 2]).unwrap();
            let materials = [material];
            if let Ok(scene) = Scene::new(&tris, &shading, &materials, &lights, cam, settings, Accel::Brute) {
                let mut out = [0.0f32; 18];
                let stats = render_tile(&scene, Tile { x: 0, y: 0, width: 3, height: 2 }, &mut out).unwrap();
                prop_assert!(out.iter().all(|v| v.is_finite()), "{:?} {:?}", out, stats);
                let _ = render_pixel(&scene, 1, 1, &mut RayStats::default());
            }
        }
    }
}
