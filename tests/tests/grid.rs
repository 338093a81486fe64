//! The Fuji grid returns exactly what brute force returns: the same triangle, bit-identical `t`
//! and barycentrics, for closest-hit and any-hit, on real meshes, random soups, a teapot in a
//! stadium, and rays chosen to run along cell faces, edges and corners.

use fuji_harness::accel::BuiltGrid;
use fuji_harness::study::{bounds, model as load_model};
use fuji_kernel::Vec3;
use fuji_kernel::aabb::Aabb;
use fuji_kernel::brute;
use fuji_kernel::grid::{Cell, Grid, GridLevel, GridParams, GridPlan};
use fuji_kernel::ray::Ray;
use fuji_kernel::rng::Stream;
use fuji_kernel::triangle::{Hit, Triangle};
use proptest::prelude::*;
use std::sync::OnceLock;

fn model(name: &str) -> Vec<Triangle> {
    load_model(name).unwrap_or_else(|e| panic!("{e}"))
}

struct Fixture {
    triangles: Vec<Triangle>,
    grid: BuiltGrid,
    bounds: Aabb,
}

impl Fixture {
    fn new(triangles: Vec<Triangle>, params: &GridParams) -> Self {
        let grid = BuiltGrid::build(&triangles, params).unwrap();
        let bounds = bounds(&triangles);
        Self {
            triangles,
            grid,
            bounds,
        }
    }

    fn grid(&self) -> Grid<'_> {
        self.grid.grid()
    }
}

fn bunny() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| Fixture::new(model("stanford-bunny.obj"), &GridParams::DEFAULT))
}

fn teapot() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| Fixture::new(model("teapot.obj"), &GridParams::DEFAULT))
}

/// A teapot of size ~0.06 in the middle of a 1000 x 1000 stadium floor with walls.
fn stadium() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let mut tris: Vec<Triangle> = model("teapot.obj")
            .into_iter()
            .map(|t| Triangle {
                v: t.v.map(|v| v * 0.01),
            })
            .collect();
        let q =
            |a: Vec3, b: Vec3, c: Vec3, d: Vec3| [Triangle::new(a, b, c), Triangle::new(a, c, d)];
        let s = 500.0;
        let h = 50.0;
        tris.extend(q(
            Vec3::new(-s, 0.0, -s),
            Vec3::new(-s, 0.0, s),
            Vec3::new(s, 0.0, s),
            Vec3::new(s, 0.0, -s),
        ));
        for (a, b) in [
            ((-s, -s), (s, -s)),
            ((s, -s), (s, s)),
            ((s, s), (-s, s)),
            ((-s, s), (-s, -s)),
        ] {
            tris.extend(q(
                Vec3::new(a.0, 0.0, a.1),
                Vec3::new(b.0, 0.0, b.1),
                Vec3::new(b.0, h, b.1),
                Vec3::new(a.0, h, a.1),
            ));
        }
        Fixture::new(tris, &GridParams::DEFAULT)
    })
}

fn same(a: Option<Hit>, b: Option<Hit>) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(a), Some(b)) => {
            a.index == b.index
                && a.facing == b.facing
                && a.t.to_bits() == b.t.to_bits()
                && a.b
                    .iter()
                    .zip(&b.b)
                    .all(|(x, y)| x.to_bits() == y.to_bits())
        }
        _ => false,
    }
}

#[track_caller]
fn assert_agrees(f: &Fixture, ray: &Ray) {
    let grid = f.grid();
    let expected = brute::closest_hit(&f.triangles, ray);
    let got = grid.closest_hit(&f.triangles, ray);
    assert!(
        same(expected, got),
        "closest hit differs for {ray:?}:\n brute {expected:?}\n grid  {got:?}"
    );
    assert_eq!(
        grid.any_hit(&f.triangles, ray),
        brute::any_hit(&f.triangles, ray),
        "any-hit for {ray:?}"
    );
}

/// A point in `bounds` grown by `margin` of its size, from three uniforms.
fn point_in(bounds: &Aabb, margin: f32, u: [f32; 3]) -> Vec3 {
    let e = bounds.extent();
    let lo = bounds.min - e * margin;
    lo + e * (1.0 + 2.0 * margin) * Vec3::from(u)
}

/// Chords through the scene (incoherent), rays with random intervals, and short segments.
fn random_rays(f: &Fixture, count: u32, seed: u64) {
    for k in 0..count {
        let s = Stream::new(seed, k, 0);
        let u = |d: u32| [s.uniform(d), s.uniform(d + 1), s.uniform(d + 2)];
        let a = point_in(&f.bounds, 0.3, u(0));
        let b = point_in(&f.bounds, 0.0, u(3));
        let ray = Ray::new(a, b - a);
        assert_agrees(f, &ray);
        // Any interval: start inside, end inside.
        let (t0, t1) = (s.uniform(6) * 1.2, s.uniform(7) * 1.2);
        assert_agrees(f, &ray.with_interval(t0.min(t1), t0.max(t1)));
    }
}

/// A ray from a point of the box grown by 30 % towards a point of the box, over an interval.
fn chord(f: &Fixture, u: [f32; 6], interval: (f32, f32)) -> Ray {
    let a = point_in(&f.bounds, 0.3, [u[0], u[1], u[2]]);
    let b = point_in(&f.bounds, 0.0, [u[3], u[4], u[5]]);
    let (t0, t1) = interval;
    Ray::new(a, b - a).with_interval(t0.min(t1), t0.max(t1))
}

fn interval() -> impl Strategy<Value = (f32, f32)> {
    prop_oneof![Just((0.0f32, f32::INFINITY)), (0.0f32..1.2, 0.0f32..1.2)]
}

proptest! {
    #![proptest_config(ProptestConfig {
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::Direct(concat!(env!("CARGO_TARGET_TMPDIR"), "/proptest-regressions/tests-grid.txt")),
        )),
        ..ProptestConfig::with_cases(1000)
    })]

    #[test]
    fn bunny_random_rays(u in prop::array::uniform6(0.0f32..1.0), i in interval()) {
        assert_agrees(bunny(), &chord(bunny(), u, i));
    }

    #[test]
    fn teapot_random_rays(u in prop::array::uniform6(0.0f32..1.0), i in interval()) {
        assert_agrees(teapot(), &chord(teapot(), u, i));
    }

    #[test]
    fn stadium_random_rays(u in prop::array::uniform6(0.0f32..1.0), i in interval()) {
        assert_agrees(stadium(), &chord(stadium(), u, i));
    }
}

#[test]
fn teapot_in_a_stadium() {
    let f = stadium();
    random_rays(f, 1000, 3);
    // Rays aimed at the teapot from across the stadium.
    for k in 0..2000u32 {
        let s = Stream::new(4, k, 0);
        let from = Vec3::new(
            s.uniform(0) * 900.0 - 450.0,
            s.uniform(1) * 40.0 + 1.0,
            s.uniform(2) * 900.0 - 450.0,
        );
        let to = Vec3::new(
            s.uniform(3) * 0.08 - 0.04,
            s.uniform(4) * 0.04,
            s.uniform(5) * 0.06 - 0.03,
        );
        assert_agrees(f, &Ray::new(from, to - from));
    }
    let levels = f.grid().levels().len();
    assert!(
        levels > 1,
        "the teapot's cell must get a nested grid ({levels} levels)"
    );
}

/// Rays along the planes, edges and corners of the root grid's cells, in every axis direction.
#[test]
fn rays_on_cell_boundaries() {
    for f in [bunny(), teapot(), stadium()] {
        let grid = f.grid();
        let root = grid.levels()[0];
        let boundary = |a: usize, i: u32| root.boundary(a, i);
        let mut n = 0;
        for k in 0..150u32 {
            let s = Stream::new(5, k, 0);
            let pick = |d: u32, a: usize| (s.uniform(d) * (root.res[a] + 1) as f32) as u32;
            let corner = Vec3::new(
                boundary(0, pick(0, 0)),
                boundary(1, pick(1, 1)),
                boundary(2, pick(2, 2)),
            );
            let inside = point_in(&f.bounds, 0.0, [s.uniform(3), s.uniform(4), s.uniform(5)]);
            for axis in 0..3 {
                for sign in [1.0f32, -1.0] {
                    let mut dir = Vec3::ZERO;
                    dir[axis] = sign;
                    // Along a cell edge: both other coordinates on boundaries.
                    let mut o = corner;
                    o[axis] = if sign > 0.0 {
                        f.bounds.min[axis] - 1.0
                    } else {
                        f.bounds.max[axis] + 1.0
                    };
                    assert_agrees(f, &Ray::new(o, dir));
                    // Along a cell face: one other coordinate on a boundary.
                    let mut o2 = inside;
                    o2[(axis + 1) % 3] = corner[(axis + 1) % 3];
                    assert_agrees(f, &Ray::new(o2, dir));
                    n += 2;
                }
            }
            // Through cell corners, diagonally, from outside and from a corner itself.
            let d = Vec3::new(s.uniform(6) - 0.5, s.uniform(7) - 0.5, s.uniform(8) - 0.5);
            assert_agrees(f, &Ray::new(corner - d * 10.0, d));
            assert_agrees(f, &Ray::new(corner, d));
            assert_agrees(f, &Ray::new(corner, root.cell));
            n += 3;
        }
        assert!(n > 0);
    }
}

#[test]
fn rays_in_cell_planes_with_a_subnormal_component() {
    // Across the plane, a direction component too small for its reciprocal: `1 / d` is
    // infinite, so a product by it would put the plane's own bound at `0 * inf` and the walk's
    // boundary parameters at infinity or NaN.
    for f in [bunny(), teapot()] {
        let grid = f.grid();
        let levels = grid.levels();
        for k in 0..60u32 {
            let s = Stream::new(11, k, 0);
            let level = levels[(s.uniform(0) * levels.len() as f32) as usize % levels.len()];
            let axis = (s.uniform(1) * 3.0) as usize % 3;
            let at = (s.uniform(2) * (level.res[axis] + 1) as f32) as u32;
            let mut o = point_in(&f.bounds, 0.1, [s.uniform(3), s.uniform(4), s.uniform(5)]);
            o[axis] = level.boundary(axis, at.min(level.res[axis]));
            let mut dir = Vec3::new(s.uniform(6) - 0.5, s.uniform(7) - 0.5, s.uniform(8) - 0.5);
            dir[axis] = if s.uniform(9) < 0.5 { 1e-45 } else { -1e-45 };
            assert_agrees(f, &Ray::new(o, dir));
            assert_agrees(f, &Ray::new(o - dir * 4.0, dir));
            // Barely moving at all: one component just large enough for its reciprocal, and one
            // that is not, along which the ray still drifts across cells before it gets anywhere.
            let other = (axis + 1 + (s.uniform(10) * 2.0) as usize % 2) % 3;
            let mut slow = Vec3::ZERO;
            slow[other] = if s.uniform(11) < 0.5 { 3e-39 } else { -3e-39 };
            slow[axis] = dir[axis].signum() * 2e-39;
            assert_agrees(f, &Ray::new(o, slow));
        }
    }
}

#[test]
fn rays_starting_on_the_scene_bounds() {
    for f in [bunny(), teapot()] {
        for k in 0..300u32 {
            let s = Stream::new(6, k, 0);
            let mut o = point_in(&f.bounds, 0.0, [s.uniform(0), s.uniform(1), s.uniform(2)]);
            let axis = (s.uniform(3) * 3.0) as usize % 3;
            o[axis] = if s.uniform(4) < 0.5 {
                f.bounds.min[axis]
            } else {
                f.bounds.max[axis]
            };
            let target = point_in(&f.bounds, 0.0, [s.uniform(5), s.uniform(6), s.uniform(7)]);
            assert_agrees(f, &Ray::new(o, target - o));
            assert_agrees(f, &Ray::new(o, o - target));
        }
    }
}

fn soup(n: usize, seed: u64, spread: f32, size: f32) -> Vec<Triangle> {
    (0..n as u32)
        .map(|k| {
            let s = Stream::new(seed, k, 0);
            let c = Vec3::new(s.uniform(0), s.uniform(1), s.uniform(2)) * spread;
            let v = |d: u32| {
                c + (Vec3::new(s.uniform(d), s.uniform(d + 1), s.uniform(d + 2)) - 0.5) * size
            };
            Triangle::new(v(3), v(6), v(9))
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig {
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::Direct(concat!(env!("CARGO_TARGET_TMPDIR"), "/proptest-regressions/tests-grid.txt")),
        )),
        ..ProptestConfig::with_cases(48)
    })]

    /// Random soups of random sizes with random grid parameters.
    #[test]
    fn random_soups(
        n in 1usize..400,
        seed in any::<u64>(),
        size in prop_oneof![Just(0.01f32), Just(0.2), Just(3.0)],
        density in prop_oneof![Just(0.25f32), Just(1.0), Just(8.0)],
        max_leaf in prop_oneof![Just(1u32), Just(4), Just(16)],
    ) {
        let params = GridParams { density, nested_density: density, max_leaf, ..GridParams::DEFAULT };
        let f = Fixture::new(soup(n, seed, 4.0, size), &params);
        random_rays(&f, 200, seed);
    }
}

#[test]
fn flat_scenes() {
    // All triangles in the plane y = 0.5: zero extent on one axis.
    let mut tris = soup(500, 7, 4.0, 0.5);
    for t in &mut tris {
        for v in &mut t.v {
            v.y = 0.5;
        }
    }
    let f = Fixture::new(tris, &GridParams::DEFAULT);
    assert_eq!(f.grid().levels()[0].res[1], 1);
    random_rays(&f, 2000, 8);
    for k in 0..500u32 {
        let s = Stream::new(9, k, 0);
        let o = Vec3::new(s.uniform(0) * 4.0, 0.5, s.uniform(1) * 4.0);
        // In the plane (no hit: rays in a triangle's plane miss) and straight down through it.
        assert_agrees(
            &f,
            &Ray::new(o, Vec3::new(s.uniform(2) - 0.5, 0.0, s.uniform(3) - 0.5)),
        );
        assert_agrees(&f, &Ray::new(o + Vec3::Y, -Vec3::Y));
    }
}

#[test]
fn a_single_triangle() {
    for tri in [
        Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y),
        Triangle::new(
            Vec3::splat(1e6),
            Vec3::splat(1e6) + Vec3::X,
            Vec3::splat(1e6) + Vec3::Z,
        ),
    ] {
        let f = Fixture::new(vec![tri], &GridParams::DEFAULT);
        assert_eq!(f.grid().refs().len(), 1);
        random_rays(&f, 500, 10);
        let centre = (tri.v[0] + tri.v[1] + tri.v[2]) / 3.0;
        let n = tri.normal().normalize();
        assert!(
            f.grid()
                .closest_hit(&f.triangles, &Ray::new(centre + n, -n))
                .is_some()
        );
    }
}

#[test]
fn no_triangles_and_only_degenerate_ones() {
    let f = Fixture::new(Vec::new(), &GridParams::DEFAULT);
    assert!(
        f.grid()
            .closest_hit(&[], &Ray::new(Vec3::ZERO, Vec3::X))
            .is_none()
    );
    let degenerate = vec![Triangle::new(Vec3::ZERO, Vec3::X, Vec3::X * 2.0); 10];
    let f = Fixture::new(degenerate, &GridParams::DEFAULT);
    assert!(f.grid().refs().is_empty());
    random_rays(&f, 100, 11);
}

/// A million tiny triangles in one spot inside a large scene: the nested grids fit the cluster.
#[test]
fn a_million_tiny_triangles_in_one_spot() {
    let mut tris = soup(1_000_000, 12, 1e-3, 1e-5);
    tris.push(Triangle::new(
        Vec3::new(-100.0, -1.0, -100.0),
        Vec3::new(100.0, -1.0, -100.0),
        Vec3::new(0.0, -1.0, 100.0),
    ));
    let f = Fixture::new(tris, &GridParams::DEFAULT);
    random_rays(&f, 100, 13);
    let spot = Aabb::new(Vec3::ZERO, Vec3::splat(1e-3));
    for k in 0..300u32 {
        let s = Stream::new(14, k, 0);
        let from = Vec3::new(
            s.uniform(0) * 20.0 - 10.0,
            s.uniform(1) * 5.0,
            s.uniform(2) * 20.0 - 10.0,
        );
        let to = point_in(&spot, 0.0, [s.uniform(3), s.uniform(4), s.uniform(5)]);
        assert_agrees(&f, &Ray::new(from, to - from));
    }
}

/// Building is deterministic: the same triangles give the same storage, bit for bit.
#[test]
fn builds_are_deterministic() {
    let f = bunny();
    let again = BuiltGrid::build(&f.triangles, &GridParams::DEFAULT).unwrap();
    let (a, b) = (f.grid(), again.grid());
    assert_eq!(a.levels(), b.levels());
    assert_eq!(a.cells(), b.cells());
    assert_eq!(a.refs(), b.refs());
    // Every run lists its triangles in increasing order, as the fill pass promises.
    for level in a.levels() {
        let first = level.first_cell as usize;
        for cell in &a.cells()[first..first + level.cell_count() as usize] {
            if cell.nested().is_none() {
                let run = a.run(cell);
                assert!(run.windows(2).all(|w| w[0] < w[1]));
            }
        }
    }
}

/// The harness fills nested levels on all threads: one thread, three, and the kernel's
/// sequential fill give the same storage, bit for bit, with the root's listing cells' words and
/// at other densities (more nested levels, or none).
#[test]
fn builds_are_the_same_on_any_thread_count() {
    for f in [bunny(), stadium()] {
        for params in [
            GridParams::DEFAULT,
            GridParams::scaled(8.0),
            GridParams {
                max_depth: 0,
                ..GridParams::DEFAULT
            },
        ] {
            let on = |threads: usize| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap()
                    .install(|| BuiltGrid::build(&f.triangles, &params).unwrap())
            };
            let (one, three) = (on(1), on(3));
            let (plan, sizes) =
                GridPlan::sized(&f.triangles[..], &params, |n| vec![0u32; n]).unwrap();
            let mut levels = vec![GridLevel::EMPTY; sizes.levels];
            let mut cells = vec![Cell::default(); sizes.cells];
            let mut refs = vec![0u32; sizes.refs];
            plan.fill(&f.triangles[..], &mut levels, &mut cells, &mut refs)
                .unwrap();
            for built in [&one, &three] {
                let g = built.grid();
                assert!(g.levels() == &levels[..], "{params:?}");
                assert!(g.cells() == &cells[..], "{params:?}");
                assert!(g.refs() == &refs[..], "{params:?}");
            }
            assert!(levels.len() > 1 || params.max_depth == 0);
        }
    }
}

/// Builds under ever tighter budgets write the same bytes (with the counting pass's listings
/// kept or not) until the budget refuses the grid, by name.
#[test]
fn builds_under_a_tight_budget_write_the_same_bytes() {
    use fuji_harness::memory::Budget;
    let f = bunny();
    let reference = f.grid();
    let mut limit = 64u64 << 20;
    let mut built = 0;
    loop {
        match BuiltGrid::build_within(
            &f.triangles[..],
            &GridParams::DEFAULT,
            "the grid",
            Budget::new(limit),
        ) {
            Ok(g) => {
                let g = g.grid();
                assert!(g.levels() == reference.levels(), "{limit}");
                assert!(g.cells() == reference.cells(), "{limit}");
                assert!(g.refs() == reference.refs(), "{limit}");
                built += 1;
            }
            Err(e) => {
                assert!(e.to_string().contains("the grid"), "{e}");
                break;
            }
        }
        limit = limit * 15 / 16;
    }
    assert!(built > 4, "{built} budgets built");
}

#[test]
fn scenes_at_extreme_scales_and_far_from_the_origin() {
    // Far from the origin a level's padding, which grows with the coordinates, can exceed the
    // cells the triangle count asks for: the cells then coarsen instead of listing every triangle
    // in ever more of them (a teapot a million units out used to exhaust 32-bit counts). The
    // scales are powers of two, which keep the teapot's shape exact; the offsets round it.
    let teapot = model("teapot.obj");
    for (scale, offset) in [
        (2f32.powi(-60), 0.0f32),
        (2f32.powi(60), 0.0),
        (1.0, 1e6),
        (1.0, -3e7),
        (2f32.powi(30), 2f32.powi(40)),
    ] {
        let tris: Vec<Triangle> = teapot
            .iter()
            .map(|t| Triangle {
                v: t.v.map(|v| v * scale + Vec3::splat(offset)),
            })
            .collect();
        let f = Fixture::new(tris, &GridParams::DEFAULT);
        let mut hits = 0;
        for k in 0..300u32 {
            let s = Stream::new(12, k, 0);
            let u: [f32; 6] = core::array::from_fn(|d| s.uniform(d as u32));
            let ray = chord(&f, u, (0.0, f32::INFINITY));
            hits += usize::from(brute::closest_hit(&f.triangles, &ray).is_some());
            assert_agrees(&f, &ray);
        }
        assert!(hits > 30, "scale {scale:e}, offset {offset:e}: {hits} hits");
    }
}
