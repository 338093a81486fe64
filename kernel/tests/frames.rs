//! Moving objects walked in their rest poses: the same hits as the oracle that builds every
//! triangle at the ray's time, bit for bit.

use fuji_kernel::accel::{Accel, Framed, Rest};
use fuji_kernel::grid::Grid;
use fuji_kernel::grid::{Cell, GridLevel, GridParams, GridParts, GridPlan, GridSizes};
use fuji_kernel::motion::frame::{FrameBoxes, MET, Padded, Unframed, affine_at, fill_controls};
use fuji_kernel::motion::{AffineKey, Frame, Frames, Members, Motion, MotionStats, Stages};
use fuji_kernel::primitives::{Listing, MotionQuery};
use fuji_kernel::ray::Ray;
use fuji_kernel::rng::Stream;
use fuji_kernel::shapes::{icosphere_len, icosphere_triangle};
use fuji_kernel::transform::Transform;
use fuji_kernel::triangle::{ShearedRay, Triangle};
use glam::{DVec3, Vec3};
use proptest::prelude::*;

mod moving;
use moving::{Laid, Store};

/// A grid over `prims` in fresh storage.
fn grid_of<P: Listing + ?Sized>(prims: &P) -> (Vec<GridLevel>, Vec<Cell>, Vec<u32>) {
    let (plan, sizes) = GridPlan::sized(prims, &GridParams::DEFAULT, |n| vec![0u32; n]).unwrap();
    let mut levels = vec![GridLevel::EMPTY; sizes.levels];
    let mut cells = vec![Cell::default(); sizes.cells];
    let mut refs = vec![0u32; sizes.refs];
    let sizes = plan
        .fill(prims, &mut levels, &mut cells, &mut refs)
        .unwrap();
    levels.truncate(sizes.levels);
    cells.truncate(sizes.cells);
    refs.truncate(sizes.refs);
    (levels, cells, refs)
}

/// A moving object: its rest pose and its transform at each key.
#[derive(Clone, Debug)]
struct Object {
    rest: Vec<Triangle>,
    keys: Vec<Transform>,
}

impl Object {
    /// Its MB triangles' key lists: each rest triangle through each key's `f32` transform.
    fn key_lists(&self) -> Vec<Vec<Triangle>> {
        self.rest
            .iter()
            .map(|t| {
                self.keys
                    .iter()
                    .map(|k| Triangle {
                        v: t.v.map(|v| k.point(v)),
                    })
                    .collect()
            })
            .collect()
    }

    fn affine(&self) -> Vec<AffineKey> {
        self.keys.iter().map(Transform::affine).collect()
    }
}

fn v3(r: f32) -> impl Strategy<Value = Vec3> {
    (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// Scale 1, 1e-3 or 1e3.
fn placement() -> impl Strategy<Value = f32> {
    prop_oneof![Just(1.0f32), Just(1e-3), Just(1e3)]
}

/// One to two [`object_at`]s at one placement.
fn objects() -> impl Strategy<Value = Vec<Object>> {
    placement().prop_flat_map(|place| prop::collection::vec(object_at(place), 1..3))
}

/// [`object_at`] at any placement.
fn object() -> impl Strategy<Value = Object> {
    placement().prop_flat_map(object_at)
}

/// A closed icosphere or a soup of triangles, under 2 to 6 keys that scale, turn (up to half a
/// turn between keys) and travel, placed at scale `place`.
fn object_at(place: f32) -> impl Strategy<Value = Object> {
    let rest = prop_oneof![
        (0u32..3).prop_map(|level| {
            (0..icosphere_len(level).unwrap())
                .filter_map(|k| icosphere_triangle(level, k))
                .collect::<Vec<_>>()
        }),
        prop::collection::vec((v3(1.0), v3(1.0), v3(1.0)), 1..60).prop_map(|t| t
            .into_iter()
            .map(|(a, b, c)| Triangle::new(a, b, c))
            .collect()),
    ];
    let key = ((0.3f32..2.0, 0.3f32..2.0, 0.3f32..2.0), v3(180.0), v3(3.0));
    (rest, prop::collection::vec(key, 2..7)).prop_map(move |(rest, keys)| Object {
        rest,
        keys: keys
            .into_iter()
            .map(|((sx, sy, sz), r, t)| {
                Transform::from_srt(Vec3::new(sx, sy, sz) * place, r, t * place).unwrap()
            })
            .collect(),
    })
}

/// Deforming triangles that belong to no object (the world-space grid's share).
fn loose() -> impl Strategy<Value = Vec<Vec<Triangle>>> {
    prop::collection::vec(
        (v3(3.0), v3(3.0), v3(3.0), v3(1.0)).prop_map(|(a, b, c, d)| {
            let t = Triangle::new(a, b, c);
            vec![
                t,
                Triangle {
                    v: t.v.map(|v| v + d),
                },
            ]
        }),
        0..20,
    )
}

/// Scene storage: the objects' MB triangles, the loose ones between them; with every key stored
/// (the oracle's) and with the objects posed (the first without spans).
struct World {
    store: Store,
    posed: Store,
    frames: Vec<Frame>,
    keys: Vec<AffineKey>,
    rests: Vec<Vec<Triangle>>,
    all_rest: Vec<Triangle>,
    size: f32,
}

impl World {
    fn new(objects: &[Object], loose: &[Vec<Triangle>]) -> Self {
        let mut lists = Vec::new();
        let mut firsts = Vec::new();
        let mut posed = Store::default();
        for (j, o) in objects.iter().enumerate() {
            firsts.push(lists.len() as u32);
            posed.push_posed(&o.rest, &o.keys, j > 0);
            let own = o.key_lists();
            if j == 0 {
                // The loose triangles at the first object's scale, around it.
                let reach = own
                    .iter()
                    .flatten()
                    .flat_map(|t| t.v)
                    .map(|v| v.abs().max_element())
                    .fold(0.0f32, f32::max);
                lists.extend(own);
                for keys in loose {
                    let keys: Vec<Triangle> = keys
                        .iter()
                        .map(|t| Triangle {
                            v: t.v.map(|v| v * (reach / 3.0)),
                        })
                        .collect();
                    posed.push(&keys);
                    lists.push(keys);
                }
            } else {
                lists.extend(own);
            }
        }
        let store = Store::of(&lists);
        let motion = posed.motion();
        let (lo, hi) = store.keys.iter().flat_map(|t| t.v).fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), v| (lo.min(v), hi.max(v)),
        );
        let size = (hi - lo).max_element();
        let (mut frames, mut keys, mut rests) = (vec![], vec![], vec![]);
        let mut all_rest = Vec::new();
        for (o, &first) in objects.iter().zip(&firsts) {
            let affine = o.affine();
            let reach = 3.0 * size;
            let (k, r) = (keys.len() as u32, all_rest.len() as u32);
            if let Some(f) =
                Frame::measure(&motion, Members::Run(first), &o.rest, &affine, k, r, reach)
            {
                frames.push(f);
                keys.extend(affine);
                rests.push(o.rest.clone());
                all_rest.extend_from_slice(&o.rest);
            }
        }
        Self {
            store,
            posed,
            frames,
            keys,
            rests,
            all_rest,
            size,
        }
    }
}

/// The rest-pose grids of `world`'s frames, one after another.
fn frame_grids(world: &World) -> (Vec<GridLevel>, Vec<Cell>, Vec<u32>, Vec<GridSizes>) {
    let mut laid = Laid::default();
    for (f, rest) in world.frames.iter().zip(&world.rests) {
        let (l, c, r) = grid_of(&Padded {
            triangles: rest,
            pad: f.pad,
        });
        laid.push(l, c, r);
    }
    laid.into_parts()
}

/// A ray of world `size` at frame time drawn from `s`: from anywhere around the scene toward a
/// random point, a vertex or an edge of a moving triangle at that time, or from far away.
fn ray_for(motion: &Motion, s: &Stream, k: u32, size: f32) -> Ray {
    let p = |d| Vec3::new(s.uniform(d), s.uniform(d + 1), s.uniform(d + 2)) * 2.0 - 1.0;
    let time = match k % 8 {
        0 => 0.0,
        1 => 1.0,
        _ => s.uniform(9),
    };
    let i = (s.uniform(10) * motion.len() as f32) as u32 % motion.len().max(1) as u32;
    let tri = motion.triangle_at(i, time).unwrap();
    let w = s.uniform(11);
    let target = match k % 4 {
        0 => p(3) * size,
        1 => tri.v[(k / 4 % 3) as usize],
        2 => tri.v[0] + (tri.v[1] - tri.v[0]) * w,
        _ => (tri.v[0] + tri.v[1] + tri.v[2]) / 3.0,
    };
    let from = if k % 16 == 5 { 1e2 } else { 2.0 };
    let origin = target + p(0) * size * from;
    Ray::new(origin, target - origin).at_time(time)
}

/// The distance from `p` to triangle `t`, in `f64` (Ericson, "Real-Time Collision Detection",
/// 5.1.5).
fn distance(p: DVec3, t: &Triangle) -> f64 {
    let [a, b, c] = t.v.map(|v| v.as_dvec3());
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return p.distance(a);
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return p.distance(b);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return p.distance(a + ab * (d1 / (d1 - d3)));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return p.distance(c);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return p.distance(a + ac * (d2 / (d2 - d6)));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        return p.distance(b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))));
    }
    let denom = 1.0 / (va + vb + vc);
    p.distance(a + ab * (vb * denom) + ac * (vc * denom))
}

/// A runner of `cases` cases drawn in a fixed sequence: the tests that use it tally what their
/// cases reach (rays meeting frames or parts, rays carried into rest poses) and ask for enough of
/// it, which a random draw does not always give.
fn fixed_runner(cases: u32) -> proptest::test_runner::TestRunner {
    proptest::test_runner::TestRunner::new_with_rng(
        ProptestConfig {
            failure_persistence: None,
            ..ProptestConfig::with_cases(cases)
        },
        proptest::test_runner::TestRng::deterministic_rng(
            proptest::test_runner::RngAlgorithm::ChaCha,
        ),
    )
}

/// Objects walked in their rest poses beside loose moving triangles in a world-space grid:
/// the same closest hit and the same any-hit answer as the oracle, for rays at any time aimed
/// at the moving triangles' vertices and edges too; and where the oracle hits a framed triangle,
/// the carried ray passes that triangle's rest pose within the bound the carry gives. Most rays
/// must be carried into the rest pose, or the test would only prove the fallback.
#[test]
fn frames_equal_the_oracle() {
    let mut runner = fixed_runner(48);
    let carried = std::cell::Cell::new(0u64);
    let rays = std::cell::Cell::new(0u64);
    runner
        .run(&(objects(), loose()), |(objects, loose)| {
            let world = World::new(&objects, &loose);
            let oracle = world.store.motion();
            let motion = world.posed.motion();
            let (levels, cells, refs, ends) = frame_grids(&world);
            let frames = Frames::new(
                &world.frames,
                &world.keys,
                &world.all_rest,
                &[],
                GridParts::new(&levels, &cells, &refs, &ends),
            );
            let unframed = Unframed {
                inner: &motion,
                hidden: &world.frames,
                listed: &[],
            };
            let (rl, rc, rr) = grid_of(&unframed);
            let rest_grid = fuji_kernel::grid::Grid::new(&rl, &rc, &rr);
            let rest = if world.frames.is_empty() && motion.is_empty() {
                Rest::Nothing
            } else {
                Rest::Grid(rest_grid)
            };
            let accel = Accel::Framed(Framed { frames, rest });
            // Every posed triangle, with spans or without, in one world-space grid.
            let (wl, wc, wr) = grid_of(&motion);
            let world_grid = Accel::Grid(fuji_kernel::grid::Grid::new(&wl, &wc, &wr));
            for k in 0..200u32 {
                let s = Stream::new(11, k, 0);
                let ray = ray_for(&motion, &s, k, world.size);
                let bits = |t: Triangle| t.v.map(|v| v.to_array().map(f32::to_bits));
                for i in 0..motion.len() as u32 {
                    prop_assert_eq!(
                        motion.triangle_at(i, ray.time).map(bits),
                        oracle.triangle_at(i, ray.time).map(bits)
                    );
                }
                for f in &world.frames {
                    let keys = &world.keys[f.first_key as usize..][..f.keys as usize];
                    rays.set(rays.get() + 1);
                    carried.set(carried.get() + u64::from(f.carry(keys, &ray).is_some()));
                }
                let expected = oracle.brute_closest(&ray, 0);
                if let Some(hit) = expected {
                    for (f, rest) in world.frames.iter().zip(&world.rests) {
                        let Some(r) = hit.index.checked_sub(f.first).filter(|&r| r < f.count)
                        else {
                            continue;
                        };
                        let keys = &world.keys[f.first_key as usize..][..f.keys as usize];
                        let (local, bound) = f.carry_bounded(keys, &ray).unwrap();
                        let p = local.origin.as_dvec3() + local.dir.as_dvec3() * f64::from(hit.t);
                        let gap = distance(p, &rest[r as usize]);
                        prop_assert!(gap <= bound * 3f64.sqrt(), "{gap} > {bound}");
                    }
                }
                let mut stats = MotionStats::default();
                let mut q = MotionQuery::new(&motion, 0, Stages::ALL, &mut stats);
                prop_assert_eq!(accel.closest_with(&mut q, &ray, None), expected);
                prop_assert_eq!(accel.any_with(&mut q, &ray), expected.is_some());
                prop_assert_eq!(world_grid.closest_with(&mut q, &ray, None), expected);
            }
            Ok(())
        })
        .unwrap();
    let (carried, rays) = (carried.get(), rays.get());
    assert!(rays > 1000, "too few framed objects: {rays} rays met one");
    assert!(
        carried * 10 > rays * 8,
        "only {carried} of {rays} rays were carried into a rest pose"
    );
}

/// The affine map interpolated at a time moves each rest vertex to within the frame's error of
/// the MB triangle the kernel interpolates at that time.
#[test]
fn the_affine_path_is_the_vertices_path() {
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
        failure_persistence: None,
        ..ProptestConfig::with_cases(64)
    });
    runner
        .run(&(object(), 0.0f32..1.0), |(object, time)| {
            let world = World::new(std::slice::from_ref(&object), &[]);
            let Some(frame) = world.frames.first() else {
                return Ok(());
            };
            let motion = world.store.motion();
            let a = affine_at(&world.keys, time).unwrap();
            for (i, rest) in object.rest.iter().enumerate() {
                let tri = motion.triangle_at(frame.first + i as u32, time).unwrap();
                for (v, r) in tri.v.iter().zip(&rest.v) {
                    let gap = (v.as_dvec3() - a.apply(r.as_dvec3())).abs().max_element();
                    prop_assert!(gap <= f64::from(frame.error), "{gap} > {}", frame.error);
                }
            }
            Ok(())
        })
        .unwrap();
}

/// A rest pose a little off its keys' images gets a pad wide enough to hold the difference;
/// one further off than a pad can usefully hold gets no frame, nor does one listed in another
/// vertex order, nor a map that collapses space during the frame (half a turn between two keys
/// passes through a flat matrix). The pad grows with the reach of the rays it serves.
#[test]
fn frames_are_refused_when_they_would_be_wrong() {
    let rest: Vec<Triangle> = (0..icosphere_len(1).unwrap())
        .filter_map(|k| icosphere_triangle(1, k))
        .collect();
    let tf = |r: f32, t: f32| Transform::from_srt(Vec3::ONE, Vec3::new(0.0, r, 0.0), Vec3::X * t);
    let object = Object {
        rest: rest.clone(),
        keys: vec![tf(0.0, 0.0).unwrap(), tf(40.0, 1.0).unwrap()],
    };
    let world = World::new(std::slice::from_ref(&object), &[]);
    assert_eq!(world.frames.len(), 1);
    let motion = world.store.motion();
    let affine = object.affine();
    let moved = |d: f32| -> Vec<Triangle> {
        rest.iter()
            .map(|t| Triangle {
                v: t.v.map(|v| v + Vec3::splat(d)),
            })
            .collect()
    };
    let exact = Frame::measure(&motion, Members::Run(0), &rest, &affine, 0, 0, 10.0).unwrap();
    let near = Frame::measure(&motion, Members::Run(0), &moved(1e-3), &affine, 0, 0, 10.0).unwrap();
    assert!(
        exact.pad < 1e-3 && near.pad >= 1.25e-3,
        "{} {}",
        exact.pad,
        near.pad
    );
    assert_eq!(
        Frame::measure(&motion, Members::Run(0), &moved(0.1), &affine, 0, 0, 10.0),
        None
    );
    let far = Frame::measure(&motion, Members::Run(0), &rest, &affine, 0, 0, 1e3).unwrap();
    assert!(far.pad > exact.pad * 50.0, "{} {}", far.pad, exact.pad);
    let shuffled: Vec<Triangle> = rest
        .iter()
        .map(|t| Triangle::new(t.v[1], t.v[2], t.v[0]))
        .collect();
    assert_eq!(
        Frame::measure(&motion, Members::Run(0), &shuffled, &affine, 0, 0, 10.0),
        None
    );
    assert_eq!(
        Frame::measure(&motion, Members::Run(0), &rest, &affine[..1], 0, 0, 10.0),
        None
    );
    let flat = Object {
        rest,
        keys: vec![tf(0.0, 0.0).unwrap(), tf(180.0, 0.0).unwrap()],
    };
    assert!(World::new(&[flat], &[]).frames.is_empty());
}

/// The prefilter never refuses a line that passes within the margin of the triangle: lines
/// through points of the triangle (vertices and edges too) moved by up to the margin in each
/// coordinate, or not at all, at scales 1, 1e-4 and 1e4; and it does refuse lines that pass
/// far from it.
#[test]
fn passes_near_never_refuses_a_close_line() {
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
        failure_persistence: None,
        ..ProptestConfig::with_cases(256)
    });
    let refused = std::cell::Cell::new(0u32);
    runner
        .run(
            &(
                (v3(1.0), v3(1.0), v3(1.0)),
                prop_oneof![
                    (0.0f32..1.0, 0.0f32..1.0),
                    (0.0f32..1.0).prop_map(|t| (0.0, t)),
                    (0.0f32..1.0).prop_map(|s| (s, 1.0 - s)),
                    Just((0.0, 0.0)),
                    Just((1.0, 0.0)),
                ],
                v3(1.0),
                v3(3.0),
                prop_oneof![Just(1.0f32), Just(1e-4), Just(1e4)],
                prop_oneof![Just(0.0f32), Just(1e-6), Just(1e-3), Just(0.1)],
            ),
            |((a, b, c), (s, t), offset, from, scale, margin)| {
                let tri = Triangle::new(a * scale, b * scale, c * scale);
                let (s, t) = if s + t > 1.0 {
                    (1.0 - s, 1.0 - t)
                } else {
                    (s, t)
                };
                let q = tri.v[0] + (tri.v[1] - tri.v[0]) * s + (tri.v[2] - tri.v[0]) * t;
                let m = margin * scale;
                let target = q + offset * m;
                let origin = target + from * scale;
                let near = ShearedRay::new(&Ray::new(origin, target - origin));
                prop_assert!(near.passes_near(&tri, m), "{tri:?} {origin} {target} {m}");
                let away = target + (from.cross(offset) + Vec3::splat(0.5)) * scale * 4.0;
                let far = ShearedRay::new(&Ray::new(away + from * scale, -from * scale));
                refused.set(refused.get() + u32::from(!far.passes_near(&tri, m)));
                Ok(())
            },
        )
        .unwrap();
    assert!(
        refused.get() > 64,
        "only {} far lines refused",
        refused.get()
    );
}

/// [`object`], its rest pose half the time an icosphere of 320 triangles.
fn deforming() -> impl Strategy<Value = Object> {
    (placement(), any::<bool>()).prop_flat_map(|(place, sphere)| {
        object_at(place).prop_map(move |mut o| {
            if sphere {
                o.rest = (0..icosphere_len(2).unwrap())
                    .filter_map(|k| icosphere_triangle(2, k))
                    .collect();
            }
            o
        })
    })
}

/// `v` turned about the vertical through the origin by `rate` radians per unit of height.
fn twisted(v: Vec3, rate: f32) -> Vec3 {
    let (s, c) = libm::sincosf(rate * v.y);
    Vec3::new(c * v.x - s * v.z, v.y, s * v.x + c * v.z)
}

/// A deforming object cut into parts whose MB triangles are not consecutive, each walked in its
/// own rest pose (the untwisted mesh under the object's transforms, off the keys by the twist),
/// beside the parts no frame holds in a world-space grid: the same closest hit and any-hit
/// answer as the oracle, with the parts met in entry order, through a grid over their boxes,
/// and (parts interleaved, so that a ray meets more than [`MET`] of them) all in order.
#[test]
fn parts_of_deforming_objects_equal_the_oracle() {
    let mut runner = fixed_runner(32);
    let carried = std::cell::Cell::new(0u64);
    let rays = std::cell::Cell::new(0u64);
    let overflowing = std::cell::Cell::new(0u32);
    let check = |(object, rates, split): (Object, Vec<f32>, u32)| -> Result<(), TestCaseError> {
        let n = object.keys.len().min(rates.len());
        let poses = &object.keys[..n];
        let lists: Vec<Vec<Triangle>> = object
            .rest
            .iter()
            .map(|t| {
                poses
                    .iter()
                    .zip(&rates)
                    .map(|(p, &rate)| Triangle {
                        v: t.v.map(|v| p.point(twisted(v, rate))),
                    })
                    .collect()
            })
            .collect();
        let store = Store::of(&lists);
        let motion = store.motion();
        let count = object.rest.len() as u32;
        // Octants of the centroid, or the index modulo 40 (every part everywhere).
        let part_of = |i: u32| {
            let t = &object.rest[i as usize];
            let c = t.v[0] + t.v[1] + t.v[2];
            match split {
                0 => u32::from(c.x > 0.0) | u32::from(c.y > 0.0) << 1 | u32::from(c.z > 0.0) << 2,
                1 | 3 => i % 40,
                _ => 0,
            }
        };
        let affine: Vec<AffineKey> = poses.iter().map(Transform::affine).collect();
        let size = store
            .keys
            .iter()
            .flat_map(|t| t.v)
            .map(|v| v.abs().max_element())
            .fold(0.0f32, f32::max);
        let (mut frames, mut keys, mut all_rest, mut members) = (vec![], vec![], vec![], vec![]);
        let mut rests = vec![];
        for p in 0..40 {
            let list: Vec<u32> = (0..count).filter(|&i| part_of(i) == p).collect();
            let rest: Vec<Triangle> = list.iter().map(|&i| object.rest[i as usize]).collect();
            if list.is_empty() {
                continue;
            }
            let at = members.len() as u32;
            let (k, r) = (keys.len() as u32, all_rest.len() as u32);
            let listed = Members::Listed { at, list: &list };
            if let Some(f) = Frame::measure(&motion, listed, &rest, &affine, k, r, 6.0 * size) {
                prop_assert_eq!(f.listed, Some(at));
                frames.push(f);
                keys.extend_from_slice(&affine);
                all_rest.extend_from_slice(&rest);
                members.extend_from_slice(&list);
                rests.push(rest);
            }
        }
        overflowing.set(overflowing.get() + u32::from(frames.len() > MET));
        // Frames in the order of their first MB triangles, as `Unframed` reads them.
        let mut order: Vec<usize> = (0..frames.len()).collect();
        order.sort_by_key(|&j| frames[j].first);
        let frames: Vec<Frame> = order.iter().map(|&j| frames[j]).collect();
        let rests: Vec<&Vec<Triangle>> = order.iter().map(|&j| &rests[j]).collect();
        let mut listed = members.clone();
        listed.sort_unstable();
        let mut laid = Laid::default();
        for (f, rest) in frames.iter().zip(&rests) {
            let (l, c, r) = grid_of(&Padded {
                triangles: rest,
                pad: f.pad,
            });
            laid.push(l, c, r);
        }
        let (levels, cells, refs, ends) = laid.into_parts();
        let unframed = Unframed {
            inner: &motion,
            hidden: &frames,
            listed: &listed,
        };
        for i in 0..count {
            prop_assert_eq!(unframed.framed(i), listed.binary_search(&i).is_ok());
        }
        let (rl, rc, rr) = grid_of(&unframed);
        let (tl, tc, tr) = grid_of(&FrameBoxes(&frames));
        let plain = Frames::new(
            &frames,
            &keys,
            &all_rest,
            &members,
            GridParts::new(&levels, &cells, &refs, &ends),
        );
        let topped = plain.with_top(Grid::new(&tl, &tc, &tr));
        // The segments' control points precomputed: the same maps, so the same hits.
        let zero = AffineKey {
            linear: glam::DMat3::ZERO,
            shift: DVec3::ZERO,
        };
        let mut inner = vec![[zero; 2]; keys.len()];
        prop_assert!(fill_controls(&frames, &keys, &mut inner).is_some());
        if let Some(short) = inner.len().checked_sub(1) {
            prop_assert!(fill_controls(&frames, &keys, &mut inner.clone()[..short]).is_none());
        }
        let walks = [
            plain,
            topped,
            plain.with_controls(&inner),
            topped.with_controls(&inner),
        ];
        for (walk, walked) in walks.into_iter().enumerate() {
            let accel = Accel::Framed(Framed {
                frames: walked,
                rest: Rest::Grid(Grid::new(&rl, &rc, &rr)),
            });
            for k in 0..150u32 {
                let s = Stream::new(13, k, 0);
                let ray = ray_for(&motion, &s, k, size);
                for f in frames.iter().filter(|_| walk == 0) {
                    let keys = &keys[f.first_key as usize..][..f.keys as usize];
                    rays.set(rays.get() + 1);
                    carried.set(carried.get() + u64::from(f.carry(keys, &ray).is_some()));
                }
                moving::equals_oracle(&accel, &motion, &ray)?;
            }
        }
        Ok(())
    };
    runner
        .run(
            &(
                deforming(),
                prop::collection::vec(-0.03f32..0.03, 2..5),
                0u32..4,
            ),
            check,
        )
        .unwrap();
    // Whatever the cases drew: a gently twisted sphere in 40 interleaved parts.
    let sphere = Object {
        rest: (0..icosphere_len(2).unwrap())
            .filter_map(|k| icosphere_triangle(2, k))
            .collect(),
        keys: vec![
            Transform::from_srt(Vec3::ONE, Vec3::ZERO, Vec3::ZERO).unwrap(),
            Transform::from_srt(Vec3::ONE, Vec3::new(0.0, 20.0, 0.0), Vec3::X * 0.3).unwrap(),
        ],
    };
    check((sphere, vec![0.01, -0.01], 3)).unwrap();
    let (carried, rays) = (carried.get(), rays.get());
    assert!(rays > 10_000, "too few parts: {rays} rays met one");
    assert!(overflowing.get() > 0, "no object had more than {MET} parts");
    assert!(
        carried * 10 > rays * 8,
        "only {carried} of {rays} rays were carried into a rest pose"
    );
}
