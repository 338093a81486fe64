//! The grid inside the kernel alone: built into fixed-size arrays (no allocator), and walked
//! safely over storage that did not come from the fill pass.

use fuji_kernel::aabb::Aabb;
use fuji_kernel::brute;
use fuji_kernel::grid::build::build_into;
use fuji_kernel::grid::{Cell, Grid, GridLevel, GridParams, GridPlan, GridStorage, reach};
use fuji_kernel::ray::Ray;
use fuji_kernel::rng::Stream;
use fuji_kernel::shapes::{cube, icosphere_triangle};
use fuji_kernel::triangle::Triangle;
use glam::Vec3;
use proptest::prelude::*;

/// An icosphere of 320 triangles inside a cube, in stack arrays sized from the counting pass.
#[test]
fn builds_into_fixed_arrays() {
    let mut tris = [Triangle::new(Vec3::ZERO, Vec3::ZERO, Vec3::ZERO); 332];
    for (k, t) in tris.iter_mut().take(320).enumerate() {
        *t = icosphere_triangle(2, k).unwrap();
    }
    for (t, c) in tris[320..].iter_mut().zip(cube()) {
        *t = Triangle {
            v: c.v.map(|v| v * 3.0),
        };
    }
    let plan = GridPlan::new(&tris[..], &GridParams::DEFAULT).unwrap();
    let mut scratch = [0u32; 4096];
    let need = plan.count_scratch_len(&tris[..]);
    assert!(need <= scratch.len(), "scratch {need}");
    let sizes = plan.count(&tris[..], &mut scratch[..need]).unwrap();
    let mut levels = [GridLevel::EMPTY; 64];
    let mut cells = [Cell::default(); 8192];
    let mut refs = [0u32; 16384];
    assert!(
        sizes.levels <= levels.len() && sizes.cells <= cells.len() && sizes.refs <= refs.len(),
        "{sizes:?}"
    );
    // Exactly the counted sizes suffice ...
    let grid = build_into(
        &plan,
        &tris[..],
        &mut levels[..sizes.levels],
        &mut cells[..sizes.cells],
        &mut refs[..sizes.refs],
    )
    .unwrap();
    for k in 0..2000u32 {
        let s = Stream::new(1, k, 0);
        let p = |d| Vec3::new(s.uniform(d), s.uniform(d + 1), s.uniform(d + 2)) * 8.0 - 4.0;
        let ray = Ray::new(p(0), p(3) - p(0));
        assert_eq!(
            grid.closest_hit(&tris, &ray),
            brute::closest_hit(&tris, &ray)
        );
        assert_eq!(grid.any_hit(&tris, &ray), brute::any_hit(&tris, &ray));
    }
    // ... and one reference fewer is refused, not overrun.
    let mut small_refs = [0u32; 16384];
    let result = plan.fill(
        &tris[..],
        &mut levels,
        &mut cells,
        &mut small_refs[..sizes.refs - 1],
    );
    assert!(result.is_err());
}

#[test]
fn bad_parameters_are_refused() {
    let tris = cube();
    for density in [0.0, -1.0, f32::NAN, f32::INFINITY] {
        let params = GridParams {
            density,
            ..GridParams::DEFAULT
        };
        assert!(
            GridPlan::new(&tris[..], &params).is_err(),
            "density {density}"
        );
    }
}

fn level() -> impl Strategy<Value = GridLevel> {
    (
        prop::array::uniform3(0u32..6),
        0u32..50,
        prop::array::uniform3(-2.0f32..2.0),
        prop::array::uniform3(0.0f32..3.0),
    )
        .prop_map(|(res, first, lo, size)| {
            let lo = Vec3::from(lo);
            GridLevel {
                bounds: Aabb::new(lo, lo + Vec3::from(size)),
                res,
                first_cell: first,
                cell: Vec3::from(size) / 2.0,
                inv_cell: Vec3::splat(2.0),
                pad: 0.01,
            }
        })
}

fn cell() -> impl Strategy<Value = Cell> {
    prop_oneof![
        (0u32..100, 0u32..100).prop_map(|(first, count)| Cell { first, count }),
        (0u32..10).prop_map(|first| Cell {
            first,
            count: Cell::NESTED
        }),
        Just(Cell {
            first: u32::MAX,
            count: u32::MAX - 1
        }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig {
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::Direct(concat!(env!("CARGO_TARGET_TMPDIR"), "/proptest-regressions/kernel-grid.txt")),
        )),
        ..ProptestConfig::default()
    })]
    /// Storage that the fill pass did not write (indices out of range, nested grids that point
    /// at themselves, zero resolutions) never makes the walk panic or loop.
    #[test]
    fn garbage_storage_never_panics(
        levels in prop::collection::vec(level(), 0..6),
        cells in prop::collection::vec(cell(), 0..200),
        refs in prop::collection::vec(0u32..40, 0..200),
        o in prop::array::uniform3(-3.0f32..3.0),
        d in prop::array::uniform3(-1.0f32..1.0),
    ) {
        let tris = cube();
        let grid = Grid::new(&levels, &cells, &refs);
        let ray = Ray::new(Vec3::from(o), Vec3::from(d));
        let _ = grid.closest_hit(&tris, &ray);
        let _ = grid.any_hit(&tris, &ray);
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::Direct(concat!(env!("CARGO_TARGET_TMPDIR"), "/proptest-regressions/kernel-grid-parts.txt")),
        )),
        ..ProptestConfig::with_cases(64)
    })]
    /// The build's parts fed a counting scratch that the counting pass did not write (short, or
    /// of any contents) return an error or some grid, never a panic.
    #[test]
    fn build_parts_survive_a_foreign_scratch(
        tris in soup(),
        scratch in prop::collection::vec(any::<u32>(), 0..300),
        small in prop::collection::vec(0u32..40, 0..300),
    ) {
        let (plan, sizes) = GridPlan::sized(&tris[..], &GridParams::DEFAULT, |n| vec![0u32; n]).unwrap();
        for counted in [&scratch, &small] {
            let (mut l, mut c, mut r) = (vec![GridLevel::EMPTY; sizes.levels], vec![Cell::default(); sizes.cells], vec![0u32; sizes.refs]);
            let _ = plan.fill_root_counted(&mut l, &mut c, &mut r, counted);
            for nest in plan.counted_nests(&tris[..], counted).take(8).flatten() {
                let _ = plan.count_nest(&tris[..], &nest);
            }
            let _ = plan.finish_root(&mut c, &mut r);
        }
        // Places of any contents, or written from any first index, count without a panic.
        let len = plan.count_scratch_len(&tris[..]);
        let mut any: Vec<u32> = (0..len)
            .map(|k| scratch.get(k % scratch.len().max(1)).copied().unwrap_or(0) ^ (k as u32).wrapping_mul(0x9E37_79B9))
            .collect();
        let _ = plan.count_root_placed(&tris[..], &mut any);
        plan.place_root(&tris[..], u32::MAX - 2, &mut any);
        let _ = plan.count_root_placed(&tris[..], &mut any);
    }
}

/// Triangles of any size anywhere in a box, some degenerate, some clustered (so that root cells
/// nest).
fn soup() -> impl Strategy<Value = Vec<Triangle>> {
    let point = |r: f32| (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| Vec3::new(x, y, z));
    let tri = (point(4.0), point(0.6), point(0.6), 0u8..8).prop_map(|(a, d, e, kind)| match kind {
        0 => Triangle::new(a, a, a),
        1 => Triangle::new(a, a + d, a + d * 2.0),
        2 => Triangle::new(a, a + d * 8.0, a + e * 8.0),
        _ => Triangle::new(a * 0.1, a * 0.1 + d * 0.2, a * 0.1 + e * 0.2),
    });
    prop::collection::vec(tri, 1..400)
}

/// The grid as the two-sweep fill writes it, or with a listing scratch of `scratch` values.
fn filled(tris: &[Triangle], scratch: Option<usize>) -> (Vec<GridLevel>, Vec<Cell>, Vec<u32>) {
    filled_at(tris, scratch, &GridParams::DEFAULT)
}

/// [`filled`] with other grid parameters.
fn filled_at(
    tris: &[Triangle],
    scratch: Option<usize>,
    params: &GridParams,
) -> (Vec<GridLevel>, Vec<Cell>, Vec<u32>) {
    let (plan, sizes) = GridPlan::sized(tris, params, |n| vec![0u32; n]).unwrap();
    let mut levels = vec![GridLevel::EMPTY; sizes.levels];
    let mut cells = vec![Cell::default(); sizes.cells];
    let mut refs = vec![0u32; sizes.refs];
    let written = match scratch {
        None => plan.fill(tris, &mut levels, &mut cells, &mut refs),
        Some(n) => plan.fill_with(tris, &mut levels, &mut cells, &mut refs, &mut vec![7; n]),
    };
    assert_eq!(written.unwrap(), sizes);
    (levels, cells, refs)
}

proptest! {
    #![proptest_config(ProptestConfig {
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::Direct(concat!(env!("CARGO_TARGET_TMPDIR"), "/proptest-regressions/kernel-grid-fill.txt")),
        )),
        ..ProptestConfig::with_cases(64)
    })]

    /// Listing each level once in a scratch writes the grid the two sweeps write, byte for byte,
    /// whether every level fits in the scratch, some do, or none.
    #[test]
    fn one_sweep_fill_writes_the_same_grid(tris in prop_oneof![soup(), floors()], small in 0usize..64) {
        let two_sweeps = filled(&tris, None);
        // The root copied from the counting pass's scratch rather than listed again.
        let (plan, sizes) = GridPlan::sized(&tris[..], &GridParams::DEFAULT, |n| vec![0u32; n]).unwrap();
        let mut scratch = vec![0u32; plan.count_scratch_len(&tris[..])];
        let (mut l, mut c, mut r) = (vec![GridLevel::EMPTY; sizes.levels], vec![Cell::default(); sizes.cells], vec![9u32; sizes.refs]);
        let storage = GridStorage { scratch: &mut scratch, levels: &mut l, cells: &mut c, refs: &mut r };
        let grid = storage.build(&tris[..], &GridParams::DEFAULT).unwrap();
        prop_assert!((grid.levels(), grid.cells(), grid.refs()) == (&two_sweeps.0[..], &two_sweeps.1[..], &two_sweeps.2[..]));
        let (plan, _) = GridPlan::sized(&tris[..], &GridParams::DEFAULT, |n| vec![0u32; n]).unwrap();
        let roomy = 2 * plan.count_scratch_len(&tris[..]) + 2;
        prop_assert!(filled(&tris, Some(roomy)) == two_sweeps);
        prop_assert!(filled(&tris, Some(small)) == two_sweeps);
        prop_assert!(filled(&tris, Some(roomy / 3)) == two_sweeps);
    }
}

/// A few small triangles far apart in a large box: most cells are empty and far from any
/// triangle, so walks jump.
fn sparse() -> impl Strategy<Value = Vec<Triangle>> {
    let point = |r: f32| (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| Vec3::new(x, y, z));
    let tri = (point(8.0), point(0.4), point(0.4), 0u8..4).prop_map(|(a, d, e, kind)| match kind {
        // Axis-aligned, so that rays run along their planes and edges.
        0 => Triangle::new(
            a,
            a + Vec3::new(d.x, 0.0, 0.0),
            a + Vec3::new(0.0, e.y, 0.0),
        ),
        _ => Triangle::new(a, a + d, a + e),
    });
    prop::collection::vec(tri, 1..40)
}

/// A few large planes across the whole box, tilted or not, with small triangles strewn about:
/// many root cells list the same one or two large triangles, some a small one too.
fn floors() -> impl Strategy<Value = Vec<Triangle>> {
    let point = |r: f32| (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| Vec3::new(x, y, z));
    let plane = (
        0usize..3,
        -4.0f32..4.0,
        prop_oneof![Just(0.0f32), -0.3f32..0.3],
    )
        .prop_map(|(axis, at, tilt)| {
            let (b, c) = ((axis + 1) % 3, (axis + 2) % 3);
            let corner = |u: f32, w: f32| {
                let mut p = Vec3::ZERO;
                p[b] = u;
                p[c] = w;
                p[axis] = at + tilt * u;
                p
            };
            let s = 8.0;
            let (p, q, r, t) = (corner(-s, -s), corner(s, -s), corner(s, s), corner(-s, s));
            [Triangle::new(p, q, r), Triangle::new(p, r, t)]
        });
    let small =
        (point(8.0), point(0.4), point(0.4)).prop_map(|(a, d, e)| Triangle::new(a, a + d, a + e));
    (
        prop::collection::vec(plane, 1..4),
        prop::collection::vec(small, 0..40),
    )
        .prop_map(|(planes, small)| planes.into_iter().flatten().chain(small).collect())
}

/// The storage index within its level of cell `p`.
fn index_of(level: &GridLevel, p: [i64; 3]) -> usize {
    let res = level.res.map(i64::from);
    (p[0] + res[0] * (p[1] + res[1] * p[2])) as usize
}

/// The cells of the box of reach `r` ahead of cell `i` in `octant`, within the level.
fn box_cells(
    level: &GridLevel,
    i: [i64; 3],
    octant: usize,
    r: i64,
) -> impl Iterator<Item = [i64; 3]> {
    let [lo, hi] = bounds_of_box(level, i, octant, r);
    (lo[2]..=hi[2]).flat_map(move |z| {
        (lo[1]..=hi[1]).flat_map(move |y| (lo[0]..=hi[0]).map(move |x| [x, y, z]))
    })
}

/// The lowest and highest cell of the box of reach `r` ahead of cell `i` in `octant`, clipped
/// to the level.
fn bounds_of_box(level: &GridLevel, i: [i64; 3], octant: usize, r: i64) -> [[i64; 3]; 2] {
    let res = level.res.map(i64::from);
    let lo = [0, 1, 2].map(|a| {
        if octant >> a & 1 == 1 {
            (i[a] - r).max(0)
        } else {
            i[a]
        }
    });
    let hi = [0, 1, 2].map(|a| {
        if octant >> a & 1 == 1 {
            i[a]
        } else {
            (i[a] + r).min(res[a] - 1)
        }
    });
    [lo, hi]
}

/// The largest reach up to [`reach::MAX_REACH`] for which `holds` (true at 0) holds, trying
/// each until the box it gives stops growing.
fn ahead(level: &GridLevel, i: [i64; 3], octant: usize, holds: impl Fn(i64) -> bool) -> u32 {
    let res = level.res.map(i64::from);
    // Past this reach the box, clipped to the level, grows no more.
    let whole = (0..3)
        .map(|a| {
            if octant >> a & 1 == 1 {
                i[a]
            } else {
                res[a] - 1 - i[a]
            }
        })
        .max()
        .unwrap_or(0);
    let mut r = 0;
    while r < i64::from(reach::MAX_REACH) && holds(r + 1) {
        r += 1;
        if r >= whole {
            return reach::MAX_REACH;
        }
    }
    r as u32
}

/// The largest of [`reach::REACHES`] at most `r`.
fn recordable(r: u32) -> u32 {
    reach::REACHES
        .into_iter()
        .filter(|&q| q <= r)
        .max()
        .unwrap_or(0)
}

/// Counts of the cells of a level for which a predicate holds, in any box, by prefix sums.
struct Boxes {
    sums: Vec<u32>,
}

impl Boxes {
    fn new(level: &GridLevel, holds: impl Fn([i64; 3]) -> bool) -> Self {
        let [rx, ry, rz] = level.res.map(|r| r as usize + 1);
        let mut sums = vec![0u32; rx * ry * rz];
        let at = |x: usize, y: usize, z: usize| x + rx * (y + ry * z);
        for z in 1..rz {
            for y in 1..ry {
                for x in 1..rx {
                    let here = u32::from(holds([x, y, z].map(|c| c as i64 - 1)));
                    sums[at(x, y, z)] = here
                        + sums[at(x - 1, y, z)]
                        + sums[at(x, y - 1, z)]
                        + sums[at(x, y, z - 1)]
                        - sums[at(x - 1, y - 1, z)]
                        - sums[at(x - 1, y, z - 1)]
                        - sums[at(x, y - 1, z - 1)]
                        + sums[at(x - 1, y - 1, z - 1)];
                }
            }
        }
        Self { sums }
    }

    /// How many cells of the box of reach `r` ahead of `i` in `octant` the predicate holds for.
    fn count(&self, level: &GridLevel, i: [i64; 3], octant: usize, r: i64) -> u32 {
        let [lo, hi] = bounds_of_box(level, i, octant, r);
        let [rx, ry, _] = level.res.map(|r| r as i64 + 1);
        let s = |x: i64, y: i64, z: i64| i64::from(self.sums[(x + rx * (y + ry * z)) as usize]);
        let (x0, y0, z0) = (lo[0], lo[1], lo[2]);
        let (x1, y1, z1) = (hi[0] + 1, hi[1] + 1, hi[2] + 1);
        let n = s(x1, y1, z1) - s(x0, y1, z1) - s(x1, y0, z1) - s(x1, y1, z0)
            + s(x0, y0, z1)
            + s(x0, y1, z0)
            + s(x1, y0, z0)
            - s(x0, y0, z0);
        n as u32
    }
}

/// The cell index of every cell of a level, in storage order.
fn cells_of(level: &GridLevel) -> impl Iterator<Item = [i64; 3]> + '_ {
    (0..level.res[2]).flat_map(move |z| {
        (0..level.res[1])
            .flat_map(move |y| (0..level.res[0]).map(move |x| [x, y, z].map(i64::from)))
    })
}

proptest! {
    #![proptest_config(ProptestConfig {
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::Direct(concat!(env!("CARGO_TARGET_TMPDIR"), "/proptest-regressions/kernel-grid-reach.txt")),
        )),
        ..ProptestConfig::with_cases(256)
    })]

    /// Every empty cell's reach in every octant is the largest recordable reach within the
    /// largest box of empty cells that starts at it and runs that octant's way, found by
    /// counting the listing cells of every box up to the largest a cell records; 0 in a level
    /// too small to record any.
    #[test]
    fn reach_is_the_largest_empty_box_ahead(
        tris in prop_oneof![soup(), sparse(), floors()],
        density in prop_oneof![Just(0.5f32), Just(8.0), Just(64.0)],
    ) {
        let (levels, cells, _) = filled_at(&tris, None, &GridParams::scaled(density / 0.5));
        for level in &levels {
            let own = &cells[level.first_cell as usize..][..level.cell_count() as usize];
            let listing = Boxes::new(level, |p| own[index_of(level, p)].count != 0);
            for (i, c) in cells_of(level).zip(own) {
                if c.count != 0 {
                    continue;
                }
                for octant in 0..8 {
                    let largest = if own.len() < reach::MIN_CELLS {
                        0
                    } else {
                        recordable(ahead(level, i, octant, |r| listing.count(level, i, octant, r) == 0))
                    };
                    prop_assert_eq!(c.reach(octant), largest, "cell {:?} octant {} of a level of {:?}", i, octant, level.res);
                }
            }
        }
    }

    /// A root cell that lists triangles records reaches over boxes of cells that list nothing
    /// else and hold no nested grid, and at least the largest recordable reach within the
    /// largest box of cells that list exactly what it lists; a cell too long to compare records
    /// none.
    #[test]
    fn listing_cells_reach_over_what_they_list(
        tris in prop_oneof![floors(), soup()],
        density in prop_oneof![Just(0.5f32), Just(8.0), Just(64.0)],
    ) {
        let (levels, cells, refs) = filled_at(&tris, None, &GridParams::scaled(density / 0.5));
        let root = &levels[0];
        prop_assume!(reach::has_words(0, root));
        let grid = Grid::new(&levels, &cells, &refs);
        let own = &cells[..root.cell_count() as usize];
        for (i, c) in cells_of(root).zip(own) {
            if c.count == 0 || c.nested().is_some() {
                continue;
            }
            let mine = grid.run(c);
            let word = refs[c.first as usize - 1];
            let within = |n: &Cell| n.nested().is_none() && grid.run(n).iter().all(|t| mine.contains(t));
            let same = |n: &Cell| n.nested().is_none() && grid.run(n) == mine;
            let all = |r: i64, fits: &dyn Fn(&Cell) -> bool, octant: usize| {
                box_cells(root, i, octant, r).all(|p| fits(&own[index_of(root, p)]))
            };
            for octant in 0..8 {
                let r = reach::of_word(word, octant);
                prop_assert!(all(i64::from(r), &within, octant), "cell {:?} octant {} reach {}", i, octant, r);
                let largest = if mine.len() > reach::MAX_COMPARED {
                    0
                } else {
                    recordable(ahead(root, i, octant, |r| all(r, &same, octant)))
                };
                prop_assert!(r >= largest, "cell {:?} octant {} reach {} < {}", i, octant, r, largest);
            }
        }
        prop_assert_eq!(grid.reach_words(), own.iter().filter(|c| c.count != 0).count());
    }

    /// Walks that jump over cells find what brute force finds: rays at random, aimed at
    /// vertices and edges, and along the planes of cell boundaries.
    #[test]
    fn jumps_find_what_brute_force_finds(
        tris in prop_oneof![sparse(), floors()],
        density in prop_oneof![Just(0.5f32), Just(8.0), Just(64.0)],
        scale in prop_oneof![Just(1.0f32), Just(1e-6), Just(1e6)],
        picks in prop::collection::vec((0usize..40, 0u8..5, prop::array::uniform3(-12.0f32..12.0), prop::array::uniform3(0.0f32..1.0)), 1..24),
    ) {
        // Far from the origin and close to it, with the same shapes.
        let tris: Vec<Triangle> = tris
            .iter()
            .map(|t| Triangle { v: t.v.map(|v| v * scale + Vec3::splat(scale)) })
            .collect();
        let (levels, cells, refs) = filled_at(&tris, None, &GridParams::scaled(density / 0.5));
        let grid = Grid::new(&levels, &cells, &refs);
        let root = levels[0];
        for (k, kind, o, w) in picks {
            let tri = tris[k % tris.len()];
            let o = Vec3::from(o) * scale + Vec3::splat(scale);
            let ray = match kind {
                0 => Ray::new(o, tri.v[0] - o),
                // Nearly along an axis: the other components are tiny or subnormal.
                4 => {
                    let mut dir = Vec3::splat(if w[0] < 0.5 { 1e-30 } else { -1e-42 });
                    dir[k % 3] = if o[k % 3] < tri.v[0][k % 3] { 1.0 } else { -1.0 };
                    Ray::new(o, dir)
                }
                1 => Ray::new(o, (tri.v[1] + tri.v[2]) * 0.5 - o),
                2 => Ray::new(o, tri.point([w[0], w[1], 1.0 - w[0] - w[1]].map(|b| b.max(0.0))) - o),
                _ => {
                    // Along an axis, on a boundary plane of the root's cells through the
                    // triangle's first vertex.
                    let axis = k % 3;
                    let side = (axis + 1) % 3;
                    let mut from = tri.v[0];
                    from[axis] = o[axis];
                    let i = root.index(side, from[side]);
                    from[side] = root.boundary(side, i);
                    let mut dir = Vec3::ZERO;
                    dir[axis] = if o[axis] < tri.v[0][axis] { 1.0 } else { -1.0 };
                    Ray::new(from, dir)
                }
            };
            prop_assert_eq!(grid.closest_hit(&tris, &ray), brute::closest_hit(&tris, &ray), "{:?}", ray);
            prop_assert_eq!(grid.any_hit(&tris, &ray), brute::any_hit(&tris, &ray), "{:?}", ray);
        }
    }
}

/// Rays from far away (10 to 10^4 times the size of a small cluster of triangles): the watertight
/// test rounds at the scale of the origin, far beyond cells sized to the cluster. Walked on a
/// grid padded for their reach, or tested against every cell of a level whose padding their
/// rounding exceeds, they find exactly what brute force finds.
#[test]
fn far_rays_find_what_brute_force_finds() {
    for case in 0..24u32 {
        let s = Stream::new(99, case, 0);
        let p = |d: u32| Vec3::new(s.uniform(d), s.uniform(d + 1), s.uniform(d + 2)) * 2.0 - 1.0;
        let centre = p(1) * [0.0f32, 1.0, 100.0][case as usize % 3];
        let tris: Vec<Triangle> = (0..200)
            .map(|k| {
                let a = centre + p(10 + k * 9) * 0.004;
                Triangle::new(a, a + p(13 + k * 9) * 5e-4, a + p(16 + k * 9) * 5e-4)
            })
            .collect();
        let rays: Vec<Ray> = (0..1000u32)
            .map(|k| {
                let r = Stream::new(98, case, k);
                let q = |d: u32| {
                    Vec3::new(r.uniform(d), r.uniform(d + 1), r.uniform(d + 2)) * 2.0 - 1.0
                };
                let t = &tris[(r.uniform(5) * 200.0) as usize % 200];
                let target = t.v[(k % 3) as usize];
                let dist = [10.0f32, 1e2, 1e3, 1e4][(k / 3 % 4) as usize];
                let origin = target + q(0) * dist;
                Ray::new(origin, target - origin)
            })
            .collect();
        let far = rays
            .iter()
            .map(|r| r.origin.abs().max_element())
            .fold(0.0, f32::max);
        for reach in [0.0, far] {
            let params = GridParams {
                reach,
                ..GridParams::DEFAULT
            };
            let (levels, cells, refs) = filled_at(&tris, None, &params);
            let grid = Grid::new(&levels, &cells, &refs);
            for ray in &rays {
                let expected = brute::closest_hit(&tris, ray);
                assert_eq!(
                    grid.closest_hit(&tris, ray),
                    expected,
                    "{ray:?} reach {reach}"
                );
                assert_eq!(
                    grid.any_hit(&tris, ray),
                    expected.is_some(),
                    "{ray:?} reach {reach}"
                );
            }
        }
    }
}
