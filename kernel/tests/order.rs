//! The grid over a copy of the triangles in the walk's order answers exactly what brute force
//! over the caller's slice answers, in the caller's indices: ties of `t` between overlapping
//! triangles whose order the copy reverses, shared edges and vertices, repeated and degenerate
//! triangles, non-finite ones.

use fuji_kernel::accel::Accel;
use fuji_kernel::brute;
use fuji_kernel::grid::order::{Ordered, OrderedMut, fill_keys, fill_ordered};
use fuji_kernel::grid::{Cell, Grid, GridLevel, GridParams, GridPlan, OrderedGrid};
use fuji_kernel::ray::Ray;
use fuji_kernel::triangle::Triangle;
use glam::Vec3;
use proptest::prelude::*;

struct Built {
    levels: Vec<GridLevel>,
    cells: Vec<Cell>,
    refs: Vec<u32>,
}

impl Built {
    fn new(tris: &[Triangle]) -> Self {
        let params = GridParams::DEFAULT;
        let (plan, sizes) = GridPlan::sized(tris, &params, |n| vec![0u32; n]).unwrap();
        let mut b = Self {
            levels: vec![GridLevel::EMPTY; sizes.levels],
            cells: vec![Cell::default(); sizes.cells],
            refs: vec![0u32; sizes.refs],
        };
        plan.fill(tris, &mut b.levels, &mut b.cells, &mut b.refs)
            .unwrap();
        b
    }

    fn grid(&self) -> Grid<'_> {
        Grid::new(&self.levels, &self.cells, &self.refs)
    }
}

/// The copy of `tris` in the walk's order, the scene index of each and their normals.
struct Copy {
    triangles: Vec<Triangle>,
    index: Vec<u32>,
    normals: Vec<Vec3>,
}

impl Copy {
    fn of(tris: &[Triangle]) -> Self {
        let mut keys = vec![0u64; tris.len()];
        assert!(fill_keys(tris, &mut keys));
        keys.sort_unstable();
        let mut copy = Self {
            triangles: vec![Triangle::new(Vec3::ZERO, Vec3::ZERO, Vec3::ZERO); tris.len()],
            index: vec![0u32; tris.len()],
            normals: vec![Vec3::ZERO; tris.len()],
        };
        let out = OrderedMut {
            index: &mut copy.index,
            triangles: &mut copy.triangles,
            normals: &mut copy.normals,
        };
        assert!(fill_ordered(tris, &keys, out));
        copy
    }

    fn ordered(&self) -> Ordered<'_> {
        Ordered {
            index: &self.index,
            triangles: &self.triangles,
            normals: &self.normals,
        }
    }
}

/// A jittered sheet of quads split along their diagonals (shared edges and vertices), with
/// overlapping triangles in its plane added in the reverse of their spatial order, repeats of
/// earlier triangles, degenerate and non-finite ones.
fn scene() -> impl Strategy<Value = Vec<Triangle>> {
    (
        2usize..9,
        prop::collection::vec(-0.3f32..0.3, 100),
        prop::collection::vec((0usize..64, 0u8..5), 0..24),
        prop_oneof![Just(1.0f32), Just(1e-5), Just(1e5)],
    )
        .prop_map(|(n, jitter, extra, scale)| {
            let at = |i: usize, j: usize| {
                let k = (i * 11 + j) % jitter.len();
                Vec3::new(
                    i as f32 + jitter[k],
                    j as f32 - jitter[k] * 0.5,
                    jitter[(k + 1) % 100],
                ) * scale
            };
            let mut tris = Vec::new();
            for i in 0..n {
                for j in 0..n {
                    tris.push(Triangle::new(at(i, j), at(i + 1, j), at(i + 1, j + 1)));
                    tris.push(Triangle::new(at(i, j), at(i + 1, j + 1), at(i, j + 1)));
                }
            }
            let flat = |x: f32, y: f32, s: f32| {
                Triangle::new(
                    Vec3::new(x, y, 5.0) * scale,
                    Vec3::new(x + s, y, 5.0) * scale,
                    Vec3::new(x, y + s, 5.0) * scale,
                )
            };
            for (k, kind) in extra {
                let x = (k % 8) as f32;
                tris.push(match kind {
                    // From the far corner back: the copy puts the later ones first.
                    0 => flat(8.0 - x, 8.0 - x, 2.0 + x),
                    1 => tris[k % tris.len()],
                    2 => Triangle::new(at(k % n, 0), at(k % n, 0), at(0, k % n)),
                    3 => Triangle::new(at(0, 0), Vec3::new(f32::NAN, 0.0, 0.0), at(1, 1)),
                    _ => flat(x * 0.5, x * 0.5, 9.0 - x),
                });
            }
            tris
        })
}

proptest! {
    #![proptest_config(ProptestConfig {
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::Direct(concat!(env!("CARGO_TARGET_TMPDIR"), "/proptest-regressions/kernel-order.txt")),
        )),
        ..ProptestConfig::with_cases(256)
    })]

    /// Rays at vertices, edge midpoints and random points of random triangles, from above,
    /// below and the side: the ordered grid's hits are brute force's, bit for bit.
    #[test]
    fn ordered_grid_answers_in_the_scene_indices(
        tris in scene(),
        picks in prop::collection::vec((0usize..400, 0u8..4, prop::array::uniform3(-12.0f32..12.0), 0.0f32..1.0), 1..32),
    ) {
        let copy = Copy::of(&tris);
        let mut seen = copy.index.clone();
        seen.sort_unstable();
        prop_assert!(seen.iter().enumerate().all(|(k, &i)| k as u32 == i), "a permutation");
        let plain = Built::new(&tris);
        let bits = |v: Vec3| v.to_array().map(f32::to_bits);
        prop_assert!(copy.triangles.iter().zip(&copy.normals).all(|(t, &n)| bits(t.normal()) == bits(n)));
        let built = Built::new(&copy.triangles);
        let grid = OrderedGrid::new(built.grid(), copy.ordered());
        let accel = Accel::Ordered(grid);
        let scale = tris[0].v[1].x.abs().max(tris[0].v[0].x.abs()).max(1e-5);
        for (k, kind, o, w) in picks {
            let tri = tris[k % tris.len()];
            let target = match kind {
                0 => tri.v[k % 3],
                1 => (tri.v[k % 3] + tri.v[(k + 1) % 3]) * 0.5,
                2 => tri.point([w, (1.0 - w) * 0.5, (1.0 - w) * 0.5]),
                _ => tri.point([w, 1.0 - w, 0.0]),
            };
            let origin = Vec3::from(o) * scale + Vec3::new(0.0, 0.0, 20.0 * scale * (w - 0.5));
            // Culling rays read the sides from the copy's normals.
            let ray = Ray::new(origin, target - origin).culling(k % 2 == 1);
            let expected = brute::closest_hit(&tris, &ray);
            prop_assert_eq!(grid.closest_hit(&ray), expected, "{:?}", ray);
            prop_assert_eq!(accel.closest_hit(&tris, &ray), expected);
            prop_assert_eq!(plain.grid().closest_hit(&tris, &ray), expected);
            let any = brute::any_hit(&tris, &ray);
            prop_assert_eq!(grid.any_hit(&ray), any);
            prop_assert_eq!(accel.any_hit(&tris, &ray), any);
        }
    }
}

/// Overlapping triangles in one plane, the lowest index farthest along the Morton order: a ray
/// through all of them meets each at the same `t`, and the lowest scene index wins, as in
/// brute force.
#[test]
fn ties_go_to_the_lowest_scene_index() {
    let flat = |x: f32, s: f32| {
        Triangle::new(
            Vec3::new(x, x, 0.0),
            Vec3::new(x + s, x, 0.0),
            Vec3::new(x, x + s, 0.0),
        )
    };
    let tris: Vec<Triangle> = (0..6)
        .map(|k| flat(5.0 - k as f32, 2.0 + k as f32))
        .collect();
    let copy = Copy::of(&tris);
    assert_eq!(copy.index, [5, 4, 3, 2, 1, 0]);
    let built = Built::new(&copy.triangles);
    let grid = OrderedGrid::new(built.grid(), copy.ordered());
    let ray = Ray::new(Vec3::new(5.2, 5.2, 3.0), Vec3::new(0.0, 0.0, -1.0));
    let hit = grid.closest_hit(&ray).unwrap();
    assert_eq!(hit.index, 0);
    assert_eq!(Some(hit), brute::closest_hit(&tris, &ray));
}

/// An index or normals shorter than the copy: the copies past their end are never hit, and
/// nothing panics.
#[test]
fn copies_without_an_index_or_a_normal_are_never_hit() {
    let tri = Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y);
    let triangles = [tri];
    let built = Built::new(&triangles);
    let normals = [tri.normal()];
    let with = |index: &'static [u32], normals: &'static [Vec3]| {
        let copy = Ordered {
            index,
            triangles: &triangles,
            normals,
        };
        OrderedGrid::new(built.grid(), copy)
    };
    for culls in [false, true] {
        let ray = Ray::new(Vec3::new(0.2, 0.2, 1.0), -Vec3::Z).culling(culls);
        let whole = Ordered {
            index: &[0],
            triangles: &triangles,
            normals: &normals,
        };
        let grid = OrderedGrid::new(built.grid(), whole);
        assert_eq!(grid.closest_hit(&ray).map(|h| h.index), Some(0));
        assert!(grid.any_hit(&ray));
        for grid in [with(&[], &[Vec3::Z]), with(&[0], &[])] {
            assert_eq!(grid.closest_hit(&ray), None);
            assert!(!grid.any_hit(&ray));
        }
    }
}
