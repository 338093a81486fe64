//! MB triangles: the triangle at a time, the spheres that bound it, the grid cells that list it.

use fuji_kernel::accel::Accel;
use fuji_kernel::grid::{
    Cell, Grid, GridLevel, GridParams, GridPlan, GridSizes, TimeSlabs, build::build_into,
};
use fuji_kernel::motion::bound::SphereRay;
use fuji_kernel::motion::{
    Motion, MotionError, MotionStats, MotionTriangle, Span, Stages, Window, bound_motion, slabs_for,
};
use fuji_kernel::overlap::triangle_box;
use fuji_kernel::primitives::Listing;
use fuji_kernel::primitives::MotionQuery;
use fuji_kernel::ray::Ray;
use fuji_kernel::rng::Stream;
use fuji_kernel::shapes::icosphere_triangle;
use fuji_kernel::transform::Transform;
use fuji_kernel::triangle::{ShearedRay, Triangle};
use glam::{Mat3, Vec3};
use proptest::prelude::*;

mod moving;
use moving::{Laid, Store};

fn v3(r: f32) -> impl Strategy<Value = Vec3> {
    (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// Keys of one triangle: deforming (every vertex anywhere near its previous place, so splines
/// overshoot), or rigid (a triangle turned and moved per key: curved paths).
fn keys() -> impl Strategy<Value = Vec<Triangle>> {
    let deforming = (
        v3(2.0),
        v3(2.0),
        v3(2.0),
        prop::collection::vec((v3(1.0), v3(1.0), v3(1.0)), 1..6),
    )
        .prop_map(|(a, b, c, steps)| {
            let mut t = Triangle::new(a, b, c);
            let mut out = vec![t];
            for (da, db, dc) in steps {
                t = Triangle::new(t.v[0] + da, t.v[1] + db, t.v[2] + dc);
                out.push(t);
            }
            out
        });
    let rigid = (
        v3(1.0),
        v3(1.0),
        v3(1.0),
        v3(3.0),
        v3(1.0),
        -3.0f32..3.0,
        2usize..7,
    )
        .prop_map(|(a, b, c, axis, step, turn, n)| {
            let axis = axis.try_normalize().unwrap_or(Vec3::Y);
            (0..n)
                .map(|k| {
                    let r = Mat3::from_axis_angle(axis, turn * k as f32 / n as f32);
                    let d = step * k as f32;
                    Triangle::new(r * a + d, r * b + d, r * c + d)
                })
                .collect()
        });
    prop_oneof![deforming, rigid]
}

/// [`keys`] at the extremes too: far from the origin (1e6) and tiny (1e-6).
fn placed_keys() -> impl Strategy<Value = (Vec<Triangle>, f32, Vec3)> {
    let placement = prop_oneof![
        Just((1.0f32, Vec3::ZERO)),
        Just((1.0, Vec3::new(1e6, -3e6, 2e6))),
        Just((1e-6, Vec3::ZERO)),
        Just((1e-6, Vec3::new(1.0, 2.0, -1.0))),
    ];
    (keys(), placement).prop_map(|(k, (scale, offset))| {
        let k = k
            .into_iter()
            .map(|t| Triangle {
                v: t.v.map(|p| p * scale + offset),
            })
            .collect();
        (k, scale, offset)
    })
}

fn dist(a: Vec3, b: Vec3) -> f64 {
    let d = [a.x, a.y, a.z]
        .iter()
        .zip([b.x, b.y, b.z])
        .map(|(p, q)| f64::from(*p) - f64::from(q))
        .map(|d| d * d)
        .sum::<f64>();
    d.sqrt()
}

proptest! {
    #![proptest_config(ProptestConfig {
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::Direct(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/motion.proptest-regressions")),
        )),
        ..ProptestConfig::with_cases(512)
    })]

    /// Both spheres hold the triangle built at any time, overshooting splines included.
    #[test]
    fn spheres_hold_the_triangle_at_every_time((keys, _, _) in placed_keys(), times in prop::collection::vec(-0.1f32..1.1, 16)) {
        let store = Store::of(std::slice::from_ref(&keys));
        let motion = store.motion();
        let m = motion.triangles()[0];
        for &t in times.iter().chain(&[0.0, 1.0, 0.5]) {
            let tri = motion.triangle_at(0, t).unwrap();
            let (span, w) = motion.span_at(0, t).unwrap();
            let sphere = span.at(w);
            for v in tri.v {
                prop_assert!(dist(v, m.bound.centre) <= f64::from(m.bound.radius),
                    "whole sphere: t {t}, {v} at {} > {}", dist(v, m.bound.centre), m.bound.radius);
                prop_assert!(dist(v, sphere.centre) <= f64::from(sphere.radius),
                    "sphere at t {t}: {v} at {} > {}", dist(v, sphere.centre), sphere.radius);
            }
        }
    }

    /// The staged test of an MB triangle is the watertight test of the triangle built at the
    /// ray's time, bit for bit, hit or miss.
    #[test]
    fn mb_hit_equals_the_static_hit_at_that_time(
        (keys, scale, offset) in placed_keys(),
        t in 0.0f32..1.0,
        origin in v3(6.0),
        b in (0.0f32..1.0, 0.0f32..1.0),
        aim in any::<bool>(),
        dir in v3(1.0),
    ) {
        let store = Store::of(&[keys]);
        let motion = store.motion();
        let tri = motion.triangle_at(0, t).unwrap();
        // Half the rays aim at a point of the triangle at that time; the others go anywhere.
        let (u, v) = if b.0 + b.1 > 1.0 { (1.0 - b.0, 1.0 - b.1) } else { b };
        let target = tri.point([1.0 - u - v, u, v]);
        let origin = origin * scale + offset;
        let d = if aim { target - origin } else { dir };
        let ray = Ray::new(origin, d).at_time(t);
        let sheared = ShearedRay::new(&ray);
        let sphere = SphereRay::new(ray.origin, ray.dir, ray.tmin, ray.tmax);
        let expected = sheared.intersect(&tri, 7);
        for stages in [Stages::ALL, Stages::NONE, Stages { whole: true, at_time: false }] {
            let mut stats = MotionStats::default();
            let got = motion.intersect(&sheared, &sphere, 0, 7, stages, &mut stats);
            prop_assert_eq!(got, expected);
            prop_assert_eq!(stats.tests, 1);
        }
    }

    /// A ray through a point on a sphere's surface (as `f32` computes it) is never rejected, at
    /// any magnitude: the test's margin covers its own rounding.
    #[test]
    fn ray_through_the_surface_meets_the_sphere(
        centre in v3(1.0),
        far in prop_oneof![Just(1.0f32), Just(1e3), Just(1e6), Just(1e7)],
        radius in prop_oneof![1e-4f32..1e-2, 0.1f32..10.0],
        u in v3(1.0),
        origin in v3(1.0),
        reach in prop_oneof![Just(1.0f32), Just(100.0)],
    ) {
        let centre = centre * far;
        let p = centre + u.try_normalize().unwrap_or(Vec3::X) * radius;
        let origin = p + origin * reach;
        let dir = p - origin;
        prop_assert!(fuji_kernel::motion::bound::may_meet(centre, radius, origin, dir, 0.0, f32::INFINITY));
        // And a ray whose segment ends at the point.
        prop_assert!(fuji_kernel::motion::bound::may_meet(centre, radius, origin, dir, 0.0, 1.0));
    }

    /// Keys that are all equal are the static triangle at every time, bit for bit.
    #[test]
    fn equal_keys_are_the_static_triangle(a in v3(1e3), b in v3(1e3), c in v3(1e3), n in 2usize..6, t in -1.0f32..2.0) {
        let tri = Triangle::new(a, b, c);
        let store = Store::of(&[vec![tri; n]]);
        prop_assert_eq!(store.motion().triangle_at(0, t), Some(tri));
    }
}

/// Builds a grid over `motion` (or a window of it) in fresh vectors.
fn grid_storage<P: Listing + ?Sized>(
    motion: &P,
) -> (Vec<GridLevel>, Vec<Cell>, Vec<u32>, GridPlan) {
    let (plan, sizes) = GridPlan::sized(motion, &GridParams::DEFAULT, |n| vec![0u32; n]).unwrap();
    (
        vec![GridLevel::EMPTY; sizes.levels],
        vec![Cell::default(); sizes.cells],
        vec![0u32; sizes.refs],
        plan,
    )
}

/// Every leaf cell (of any level) that meets triangle `tri` must list MB triangle `i`; returns
/// (cells that meet it, cells that list it) over the leaves.
fn check_cells(
    levels: &[GridLevel],
    cells: &[Cell],
    refs: &[u32],
    i: u32,
    tri: &Triangle,
) -> Result<(), String> {
    let grid = Grid::new(levels, cells, refs);
    for level in levels {
        for z in 0..level.res[2] {
            for y in 0..level.res[1] {
                for x in 0..level.res[0] {
                    let cell = cells[level.cell_index([x, y, z])];
                    if cell.nested().is_some() {
                        continue;
                    }
                    let b = level.cell_box([x, y, z]);
                    let meets = triangle_box(&tri.v, (b.min + b.max) * 0.5, (b.max - b.min) * 0.5);
                    let run = grid.run(&cell);
                    if meets && !run.contains(&i) {
                        return Err(format!(
                            "cell {x},{y},{z} of level at {:?} misses MB triangle {i}",
                            level.bounds
                        ));
                    }
                }
            }
        }
    }
    Ok(())
}

/// A cell that a nested grid replaced must not hide a miss: a point of the triangle in a nested
/// cell's region is checked in the nested level's own cells above.
#[test]
fn grid_lists_every_mb_triangle_in_every_cell_it_meets() {
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
        failure_persistence: None,
        ..ProptestConfig::with_cases(64)
    });
    let listed = std::cell::Cell::new(0u64);
    let needed = std::cell::Cell::new(0u64);
    runner
        .run(
            &(
                prop::collection::vec(keys(), 1..40),
                prop::collection::vec(0.0f32..=1.0, 30),
            ),
            |(lists, times)| {
                let store = Store::of(&lists);
                let motion = store.motion();
                let (mut levels, mut cells, mut refs, plan) = grid_storage(&motion);
                let grid = build_into(&plan, &motion, &mut levels, &mut cells, &mut refs).unwrap();
                let (levels, cells, refs) = (grid.levels(), grid.cells(), grid.refs());
                for i in 0..motion.len() as u32 {
                    let mut seen = std::collections::BTreeSet::new();
                    for &t in times.iter().chain(&[0.0, 1.0]) {
                        let tri = motion.triangle_at(i, t).unwrap();
                        check_cells(levels, cells, refs, i, &tri)
                            .map_err(proptest::test_runner::TestCaseError::fail)?;
                        for (li, level) in levels.iter().enumerate() {
                            for z in 0..level.res[2] {
                                for y in 0..level.res[1] {
                                    for x in 0..level.res[0] {
                                        let c = level.cell_index([x, y, z]);
                                        let b = level.cell_box([x, y, z]);
                                        if cells[c].nested().is_none()
                                            && triangle_box(
                                                &tri.v,
                                                (b.min + b.max) * 0.5,
                                                (b.max - b.min) * 0.5,
                                            )
                                        {
                                            seen.insert((li, c));
                                        }
                                    }
                                }
                            }
                        }
                    }
                    needed.set(needed.get() + seen.len() as u64);
                }
                listed.set(listed.get() + refs.len() as u64);
                Ok(())
            },
        )
        .unwrap();
    // The padding's cost: references against the cells the sampled triangles actually meet.
    let (listed, needed) = (listed.get(), needed.get());
    println!(
        "MB grid: {listed} references for {needed} cells met at 32 sampled times ({:.2}x)",
        listed as f64 / needed.max(1) as f64
    );
    assert!(listed >= needed);
}

/// A closed icosphere (1,280 triangles) turning, moving and breathing: rays from its centre at
/// their own times never leak out, through the grid with both spheres.
#[test]
fn moving_closed_mesh_is_watertight() {
    let base: Vec<Triangle> = (0..1280)
        .map(|k| icosphere_triangle(3, k).unwrap())
        .collect();
    let keys_at = |k: usize| -> Vec<Triangle> {
        let r = Mat3::from_axis_angle(Vec3::new(0.3, 1.0, 0.2).normalize(), 0.4 * k as f32);
        let centre = Vec3::new(0.7 * k as f32, 0.2 * (k * k) as f32, -0.3 * k as f32);
        // A per-vertex deformation that depends on the position alone keeps shared vertices shared.
        let breathe = |p: Vec3| p * (1.0 + 0.15 * (p.x * 3.0 + k as f32).sin());
        base.iter()
            .map(|t| Triangle {
                v: t.v.map(|p| r * breathe(p) + centre),
            })
            .collect()
    };
    let per_key: Vec<Vec<Triangle>> = (0..4).map(keys_at).collect();
    let lists: Vec<Vec<Triangle>> = (0..base.len())
        .map(|j| per_key.iter().map(|k| k[j]).collect())
        .collect();
    let store = Store::of(&lists);
    let motion = store.motion();
    let (mut levels, mut cells, mut refs, plan) = grid_storage(&motion);
    let grid = build_into(&plan, &motion, &mut levels, &mut cells, &mut refs).unwrap();
    let accel = Accel::Grid(grid);
    let mut stats = MotionStats::default();
    let mut leaks = 0;
    for n in 0..100_000u32 {
        let s = Stream::new(9, n, 0);
        let t = s.uniform(0);
        // The centre of the sphere at time t: the mean of the spline-interpolated vertices is
        // inside a convex-ish closed mesh; use the interpolated centroid of one triangle's ring.
        let centre = (0..base.len() as u32)
            .step_by(97)
            .map(|i| {
                let tri = motion.triangle_at(i, t).unwrap();
                (tri.v[0] + tri.v[1] + tri.v[2]) / 3.0
            })
            .fold(Vec3::ZERO, |a, p| a + p)
            / 14.0;
        let d = Vec3::new(s.uniform(1) - 0.5, s.uniform(2) - 0.5, s.uniform(3) - 0.5);
        let ray = Ray::new(centre, d).at_time(t);
        let mut q = MotionQuery::new(&motion, 0, Stages::ALL, &mut stats);
        if accel.closest_with(&mut q, &ray, None).is_none() {
            leaks += 1;
        }
    }
    assert_eq!(leaks, 0, "{leaks} of 100,000 rays leaked");
    assert_eq!(
        stats.tests - stats.rejected_whole - stats.rejected_at_time - stats.missed,
        stats.hits()
    );
    assert!(stats.rejected_at_time > 0 && stats.missed > 0);
}

/// A window's grid lists every MB triangle in every cell it meets at any time of the window
/// (ends included, and times just outside the frame for windows that reach past it), and its
/// box holds the triangle then: far from the origin and tiny too.
#[test]
fn windows_list_every_mb_triangle_where_it_can_be() {
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
        failure_persistence: None,
        ..ProptestConfig::with_cases(96)
    });
    runner
        .run(
            &(
                prop::collection::vec(placed_keys(), 1..12),
                -0.1f32..1.1,
                0.0f32..0.6,
                prop::collection::vec(0.0f32..=1.0, 12),
            ),
            |(placed, from, width, fractions)| {
                let lists: Vec<Vec<Triangle>> = placed.into_iter().map(|(k, _, _)| k).collect();
                let store = Store::of(&lists);
                let motion = store.motion();
                let to = from + width;
                let window = Window::new(&motion, from, to);
                let (mut levels, mut cells, mut refs, plan) = grid_storage(&window);
                let grid = build_into(&plan, &window, &mut levels, &mut cells, &mut refs).unwrap();
                let times: Vec<f32> = fractions
                    .iter()
                    .map(|f| from + width * f)
                    .chain([from, to])
                    .collect();
                for i in 0..motion.len() as u32 {
                    let b = window.bounds(i).unwrap();
                    for &t in &times {
                        let tri = motion.triangle_at(i, t).unwrap();
                        for v in tri.v {
                            prop_assert!(
                                v.cmpge(b.min).all() && v.cmple(b.max).all(),
                                "t {t}: {v} outside {b:?}"
                            );
                        }
                        check_cells(grid.levels(), grid.cells(), grid.refs(), i, &tri)
                            .map_err(proptest::test_runner::TestCaseError::fail)?;
                    }
                }
                Ok(())
            },
        )
        .unwrap();
}

/// Builds one grid per slab of `shutter` over `motion` in fresh vectors laid out one after
/// another.
fn slab_storage(
    motion: &Motion,
    shutter: [f32; 2],
    n: u32,
) -> (Vec<GridLevel>, Vec<Cell>, Vec<u32>, Vec<GridSizes>) {
    let mut laid = Laid::default();
    for j in 0..n {
        let (from, to) = TimeSlabs::window(shutter, j, n);
        let window = Window::new(motion, from, to);
        let (mut l, mut c, mut r, plan) = grid_storage(&window);
        build_into(&plan, &window, &mut l, &mut c, &mut r).unwrap();
        laid.push(l, c, r);
    }
    laid.into_parts()
}

/// The slabs' grids against the oracle that builds every triangle: the same hit, bit for bit,
/// for rays at any time of the shutter, and (by brute force) outside it.
#[test]
fn slab_grids_equal_the_oracle() {
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
        failure_persistence: None,
        ..ProptestConfig::with_cases(32)
    });
    runner
        .run(
            &(
                prop::collection::vec(keys(), 1..40),
                0.0f32..1.0,
                0.0f32..1.0,
                1u32..9,
            ),
            |(lists, a, b, n)| {
                let store = Store::of(&lists);
                let motion = store.motion();
                let shutter = [a.min(b), a.max(b)];
                let (levels, cells, refs, ends) = slab_storage(&motion, shutter, n);
                let accel = Accel::Slabs(TimeSlabs::new(shutter, &levels, &cells, &refs, &ends));
                for k in 0..300u32 {
                    let s = Stream::new(6, k, 0);
                    let p = |d| {
                        Vec3::new(s.uniform(d), s.uniform(d + 1), s.uniform(d + 2)) * 12.0 - 6.0
                    };
                    // Most rays in the shutter, at its ends and at the slabs' boundaries too.
                    let u = match k % 10 {
                        0 => 0.0,
                        1 => 1.0,
                        2 => (k / 10 % n) as f32 / n as f32,
                        3 => s.uniform(7) * 1.4 - 0.2,
                        _ => s.uniform(7),
                    };
                    let time = shutter[0] + (shutter[1] - shutter[0]) * u;
                    let ray = Ray::new(p(0), p(3) - p(0)).at_time(time);
                    moving::equals_oracle(&accel, &motion, &ray)?;
                }
                Ok(())
            },
        )
        .unwrap();
}

/// The slab count: one grid for motion no larger than the triangles, none for an instant, more
/// as the motion grows, never more than asked.
#[test]
fn slabs_follow_the_motion() {
    let t = Triangle::new(Vec3::ZERO, Vec3::X * 0.1, Vec3::Y * 0.1);
    let moved = |d: f32| Triangle {
        v: t.v.map(|v| v + Vec3::X * d),
    };
    let count = |d: f32, shutter: [f32; 2]| {
        let store = Store::of(&[vec![t, moved(d)]]);
        slabs_for(&store.motion(), shutter, 64)
    };
    assert_eq!(count(0.0, [0.0, 1.0]), 1);
    assert_eq!(count(0.1, [0.0, 1.0]), 1);
    assert_eq!(count(10.0, [0.5, 0.5]), 1);
    assert!(count(1.0, [0.0, 1.0]) > 1);
    assert!(count(2.0, [0.0, 1.0]) > count(1.0, [0.0, 1.0]));
    assert!(count(2.0, [0.0, 0.5]) < count(2.0, [0.0, 1.0]));
    assert_eq!(count(1e6, [0.0, 1.0]), 64);
    let store = Store::of(&[vec![t, moved(1e6)]]);
    assert_eq!(slabs_for(&store.motion(), [0.0, 1.0], 5), 5);
    assert_eq!(slabs_for(&Motion::EMPTY, [0.0, 1.0], 64), 1);
}

/// Grid and brute force over MB triangles, with and without spheres, against the oracle that
/// builds every triangle: the same hit, bit for bit.
#[test]
fn grid_and_spheres_equal_the_oracle() {
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
        failure_persistence: None,
        ..ProptestConfig::with_cases(48)
    });
    runner
        .run(&prop::collection::vec(keys(), 1..60), |lists| {
            let store = Store::of(&lists);
            let motion = store.motion();
            let (mut levels, mut cells, mut refs, plan) = grid_storage(&motion);
            let grid = build_into(&plan, &motion, &mut levels, &mut cells, &mut refs).unwrap();
            for n in 0..400u32 {
                let s = Stream::new(4, n, 0);
                let p =
                    |d| Vec3::new(s.uniform(d), s.uniform(d + 1), s.uniform(d + 2)) * 12.0 - 6.0;
                let ray = Ray::new(p(0), p(3) - p(0)).at_time(s.uniform(6));
                let expected = motion.brute_closest(&ray, 0);
                for accel in [Accel::Grid(grid), Accel::Brute] {
                    for stages in [Stages::ALL, Stages::NONE] {
                        let mut stats = MotionStats::default();
                        let mut q = MotionQuery::new(&motion, 0, stages, &mut stats);
                        prop_assert_eq!(accel.closest_with(&mut q, &ray, None), expected);
                        prop_assert_eq!(accel.any_with(&mut q, &ray), expected.is_some());
                    }
                }
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn bad_motion_is_refused() {
    let t = Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y);
    let store = Store::of(&[vec![t, t]]);
    let new = |m: MotionTriangle, keys: &[Triangle]| {
        Motion::new(&[m], keys, &[], &store.spans).map(|_| ())
    };
    let m = store.triangles[0];
    assert!(new(m, &store.keys).is_ok());
    assert!(new(MotionTriangle { keys: 1, ..m }, &store.keys).is_err());
    assert!(new(MotionTriangle { keys: 3, ..m }, &store.keys).is_err());
    // No spans: the whole sphere stands in for them.
    assert!(new(MotionTriangle { spans: 0, ..m }, &store.keys).is_ok());
    assert!(new(MotionTriangle { spans: 2, ..m }, &store.keys).is_err());
    // A rest triangle without poses.
    assert!(new(MotionTriangle { rest: 0, ..m }, &store.keys).is_err());
    let bad = [Triangle::new(Vec3::NAN, Vec3::X, Vec3::Y), t];
    assert!(new(m, &bad).is_err());
    let smooth = MotionTriangle { smooth: true, ..m };
    for (normals, ok) in [(0, false), (1, false), (2, true)] {
        let normals = vec![[Vec3::Z; 3]; normals];
        let motion = Motion::new(&[smooth], &store.keys, &normals, &store.spans).map(|_| ());
        assert_eq!(motion.is_ok(), ok, "{} normals", normals.len());
    }
    // A flat triangle reads no normals.
    assert!(Motion::new(&[m], &store.keys, &[[Vec3::ZERO; 3]], &store.spans).is_ok());
    assert!(bound_motion(&bad, 1, &mut [Span::ZERO]).is_none());
    // A posed triangle's keys are its rest triangle under its poses, which must be there.
    let shift = |x: f32| Transform::from_srt(Vec3::ONE, Vec3::ZERO, Vec3::X * x).unwrap();
    let mut posed = Store::default();
    posed.push_posed(&[t], &[shift(0.0), shift(1.0)], false);
    let p = posed.triangles[0];
    let with = |m: MotionTriangle, poses: &[Transform], rest: &[Triangle]| {
        Motion::with_poses(&[m], &[], &[], &[], poses, rest).map(|_| ())
    };
    assert!(with(p, &posed.poses, &posed.rest).is_ok());
    assert_eq!(posed.motion().key(0, 1).unwrap().v[1], t.v[1] + Vec3::X);
    assert!(with(p, &posed.poses[..1], &posed.rest).is_err());
    assert!(with(p, &posed.poses, &[]).is_err());
    // Keys beyond `f32`: refused like stored ones.
    let huge = Transform::from_srt(Vec3::splat(1e30), Vec3::ZERO, Vec3::ZERO).unwrap();
    let far = [Triangle::new(Vec3::splat(1e30), Vec3::X, Vec3::Y)];
    assert_eq!(
        Motion::with_poses(&[p], &[], &[], &[], &[huge, huge], &far).err(),
        Some(MotionError::NonFinite(0))
    );
}
