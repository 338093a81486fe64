//! Arbitrary `f32` — NaN, infinities, subnormals, the largest and smallest numbers — into every
//! public kernel entry point: no panic, anywhere; a bad scene is an error value, and a scene that
//! is accepted renders finite pixels.

use fuji_kernel::accel::Accel;
use fuji_kernel::camera::Camera;
use fuji_kernel::grid::{Cell, GridLevel, GridParams, GridPlan, build::build_into};
use fuji_kernel::integrator::{Integrator, PathSettings};
use fuji_kernel::light::Light;
use fuji_kernel::material::Material;
use fuji_kernel::motion::{Motion, MotionTriangle, STORED, Span, bound_motion, spans_for};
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
    #![proptest_config(ProptestConfig {
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::Direct(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/garbage.proptest-regressions")),
        )),
        ..ProptestConfig::with_cases(256)
    })]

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
            .map(|&(position, power)| Photon { position, power, incoming: Vec3::Y, ..Photon::ZERO })
            .collect();
        prop_assert!(kdtree::build(&mut photons).is_ok());
        let found = kdtree::nearest::<4>(&photons, at, r, 9);
        prop_assert!(found.len() <= 4);
        kdtree::within(&photons, at, r, |_, d2| { assert!(d2 < r); r });
    }
}

/// A float in `lo..hi`.
fn valid(lo: f32, hi: f32) -> impl Strategy<Value = f32> {
    lo..hi
}

/// Runs `cases` cases of `strategy` through `check`, which says whether the case reached what it
/// tests; fails unless at least `share` of them did.
fn reaching<S: Strategy>(
    cases: u32,
    share: f64,
    strategy: S,
    check: impl Fn(S::Value) -> Result<bool, TestCaseError>,
) where
    S::Value: std::fmt::Debug,
{
    let reached = std::cell::Cell::new(0u32);
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    });
    runner
        .run(&strategy, |v| {
            if check(v)? {
                reached.set(reached.get() + 1);
            }
            Ok(())
        })
        .unwrap();
    let got = f64::from(reached.get()) / f64::from(cases);
    assert!(
        got >= share,
        "only {:.0} % of the cases reached the check",
        got * 100.0
    );
}

/// A valid scene with one field (or none, `corrupt == 0`) replaced by any float: refused with
/// an error value, or rendered to finite pixels; an uncorrupted scene is always accepted.
#[test]
fn scenes_render_finite_or_are_refused() {
    let v3 = |lo, hi| {
        (valid(lo, hi), valid(lo, hi), valid(lo, hi)).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    };
    let tris = prop::collection::vec((v3(-3.0, 3.0), v3(-3.0, 3.0), v3(-3.0, 3.0)), 1..6);
    let light = (v3(-5.0, 5.0), v3(0.0, 10.0), valid(0.0, 1.0));
    let material = (
        v3(0.0, 1.0),
        v3(0.0, 1.0),
        valid(0.0, 1.5),
        v3(0.0, 1.0),
        valid(1.0, 2.5),
    );
    let strategy = (tris, light, material, v3(0.0, 1.0), 0usize..12, any_f32());
    reaching(256, 0.25, strategy, |(tris, light, m, bg, corrupt, bad)| {
        let mut tris: Vec<Triangle> = tris
            .iter()
            .map(|&(a, b, c)| Triangle::new(a, b, c))
            .collect();
        let (mut light, mut m, mut bg) = (light, m, bg);
        match corrupt {
            1 => tris[0].v[0].x = bad,
            2 => light.0.y = bad,
            3 => light.1.z = bad,
            4 => light.2 = bad,
            5 => m.0.x = bad,
            6 => m.1.y = bad,
            7 => m.2 = bad,
            8 => m.3.z = bad,
            9 => m.4 = bad,
            10 => bg.x = bad,
            11 => {
                let last = tris.len() - 1;
                tris[last].v[2].z = bad;
            }
            _ => {}
        }
        let shading = vec![Shading::flat(0); tris.len()];
        let material = Material {
            diffuse: m.0,
            mirror: m.1,
            gloss: m.2,
            transmission: m.3,
            ior: m.4,
            ..Material::DEFAULT
        };
        let lights = [Light::ball(light.0, light.1, light.2, 2)];
        let path = Integrator::Path(PathSettings {
            diffuse_bounces: 2,
            max_bounces: 8,
        });
        let mut rendered = false;
        for integrator in [Integrator::Whitted, path] {
            let settings = Settings {
                width: 3,
                height: 2,
                spp: 2,
                max_depth: 3,
                background: bg,
                integrator,
                ..Settings::DEFAULT
            };
            let cam = Camera::look_at(
                Vec3::new(0.0, 0.0, 5.0),
                Vec3::ZERO,
                Vec3::Y,
                40.0,
                3,
                2,
                [0.0; 2],
            )
            .unwrap();
            let materials = [material];
            match Scene::new(
                &tris,
                &shading,
                &materials,
                &lights,
                cam,
                settings,
                Accel::Brute,
            ) {
                Ok(scene) => {
                    let mut out = [0.0f32; 18];
                    let stats = render_tile(
                        &scene,
                        Tile {
                            x: 0,
                            y: 0,
                            width: 3,
                            height: 2,
                        },
                        &mut out,
                    )
                    .unwrap();
                    prop_assert!(out.iter().all(|v| v.is_finite()), "{:?} {:?}", out, stats);
                    let _ = render_pixel(&scene, 1, 1, &mut RayStats::default());
                    rendered = true;
                }
                Err(e) => prop_assert!(corrupt != 0, "a valid scene was refused: {e}"),
            }
        }
        Ok(rendered)
    });
}

/// Valid keys with one coordinate (or none) replaced by any float: bounded or refused, never a
/// panic; where bounded, the triangle at any time lies inside the whole-motion sphere.
#[test]
fn motion_bounds() {
    let v3 = || {
        (valid(-3.0, 3.0), valid(-3.0, 3.0), valid(-3.0, 3.0))
            .prop_map(|(x, y, z)| Vec3::new(x, y, z))
    };
    let key = (v3(), v3(), v3()).prop_map(|(a, b, c)| Triangle::new(a, b, c));
    let strategy = (
        prop::collection::vec(key, 2..5),
        0usize..4,
        any_f32(),
        valid(0.0, 1.0),
        any_f32(),
    );
    reaching(
        256,
        0.25,
        strategy,
        |(keys, corrupt, bad, time, any_time)| {
            let mut keys = keys;
            let last = keys.len() - 1;
            match corrupt {
                1 => keys[0].v[0].x = bad,
                2 => keys[last].v[2].y = bad,
                3 => keys[last / 2].v[1].z = bad,
                _ => {}
            }
            let per = spans_for(&keys);
            let mut spans = vec![Span::ZERO; (keys.len() - 1) * per as usize];
            let Some(bound) = bound_motion(&keys, per, &mut spans) else {
                prop_assert!(corrupt != 0, "valid keys were not bounded");
                return Ok(false);
            };
            let m = [MotionTriangle {
                first_key: 0,
                keys: keys.len() as u32,
                rest: STORED,
                first_normal: 0,
                first_span: 0,
                spans: per,
                bound,
                material: 0,
                smooth: false,
            }];
            let motion = Motion::new(&m, &keys, &[], &spans);
            let Ok(motion) = motion else {
                prop_assert!(corrupt != 0, "valid keys were refused");
                return Ok(false);
            };
            let _ = motion.triangle_at(0, any_time);
            let _ = motion.bounds(0);
            let tri = motion.triangle_at(0, time);
            prop_assert!(tri.is_some());
            for p in tri.unwrap().v {
                let e = (p - bound.centre).to_array();
                let d = libm::sqrt(e.iter().map(|&c| f64::from(c) * f64::from(c)).sum::<f64>());
                let r = f64::from(bound.radius);
                prop_assert!(d <= r * (1.0 + 1e-5) + 1e-5, "{d} outside {bound:?}");
            }
            Ok(true)
        },
    );
}
