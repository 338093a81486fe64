//! Ray throughput on the Stanford bunny, one thread: the Fuji grid, brute force, and the
//! compressed wide BVH of `obvhs` (a well-kept Rust BVH, used here only as a yardstick).
//!
//! Every structure uses fuji's own watertight triangle test, so the comparison is between
//! acceleration structures. Two ray sets: coherent camera rays (a 64 x 64 pinhole view of the
//! bunny) and incoherent random chords through its bounding box.
//!
//! `cargo bench -p fuji-harness --bench accel`; results and ratios in `docs/performance.md`.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use fuji_harness::memory::Budget;
use fuji_harness::ordered::BuiltOrdered;
use fuji_harness::study::{bounds, camera_rays, chords, model};
use fuji_kernel::Vec3;
use fuji_kernel::brute;
use fuji_kernel::grid::GridParams;
use fuji_kernel::ray::Ray;
use fuji_kernel::triangle::{ShearedRay, Triangle};
use obvhs::cwbvh::CwBvh;
use std::hint::black_box;
use std::time::Duration;

fn to_obvhs(tris: &[Triangle]) -> Vec<obvhs::triangle::Triangle> {
    let v = |p: Vec3| glam::Vec3A::new(p.x, p.y, p.z);
    tris.iter()
        .map(|t| obvhs::triangle::Triangle {
            v0: v(t.v[0]),
            v1: v(t.v[1]),
            v2: v(t.v[2]),
        })
        .collect()
}

fn obvhs_ray(r: &Ray) -> obvhs::ray::Ray {
    let v = |p: Vec3| glam::Vec3A::new(p.x, p.y, p.z);
    obvhs::ray::Ray::new(v(r.origin), v(r.dir), r.tmin, r.tmax)
}

fn bvh_closest(bvh: &CwBvh, tris: &[Triangle], r: &Ray) -> bool {
    let sheared = ShearedRay::new(r);
    let mut hit = obvhs::ray::RayHit::none();
    bvh.ray_traverse(obvhs_ray(r), &mut hit, |_, id| {
        let i = bvh.primitive_indices[id];
        sheared
            .intersect(&tris[i as usize], i)
            .map_or(f32::INFINITY, |h| h.t)
    })
}

fn bvh_any(bvh: &CwBvh, tris: &[Triangle], r: &Ray) -> bool {
    let sheared = ShearedRay::new(r);
    !bvh.ray_traverse_miss(obvhs_ray(r), |_, id| {
        let i = bvh.primitive_indices[id];
        sheared
            .intersect(&tris[i as usize], i)
            .map_or(f32::INFINITY, |h| h.t)
    })
}

fn throughput(c: &mut Criterion) {
    let tris = model("stanford-bunny.obj").expect("the bunny loads");
    let b = bounds(&tris);
    // The grid the harness traces: over a copy of the triangles in the walk's order.
    let build = |tris: &[Triangle]| {
        BuiltOrdered::build_within(tris, &GridParams::DEFAULT, "the grid", Budget::from_env())
            .expect("grid")
    };
    let grid = build(&tris);
    let g = grid.accel();
    let bvh = obvhs::cwbvh::builder::build_cwbvh_from_tris(
        &to_obvhs(&tris),
        obvhs::BvhBuildParams::medium_build(),
        &mut Duration::default(),
    );
    let sets = [
        ("camera", camera_rays(&b, 64)),
        ("chords", chords(&b, 4096)),
    ];
    for (kind, rays) in &sets {
        // Brute force is ~10^4 times slower: a slice of the rays keeps its run short.
        let few = &rays[..64];
        let mut group = c.benchmark_group(format!("bunny/{kind}"));
        group
            .sample_size(20)
            .measurement_time(Duration::from_secs(3));
        group.throughput(Throughput::Elements(rays.len() as u64));
        group.bench_function(BenchmarkId::new("closest", "grid"), |bench| {
            bench.iter(|| {
                rays.iter()
                    .filter(|r| g.closest_hit(&tris, r).is_some())
                    .count()
            })
        });
        group.bench_function(BenchmarkId::new("closest", "obvhs-cwbvh"), |bench| {
            bench.iter(|| rays.iter().filter(|r| bvh_closest(&bvh, &tris, r)).count())
        });
        group.bench_function(BenchmarkId::new("any", "grid"), |bench| {
            bench.iter(|| rays.iter().filter(|r| g.any_hit(&tris, r)).count())
        });
        group.bench_function(BenchmarkId::new("any", "obvhs-cwbvh"), |bench| {
            bench.iter(|| rays.iter().filter(|r| bvh_any(&bvh, &tris, r)).count())
        });
        group.throughput(Throughput::Elements(few.len() as u64));
        group.sample_size(10);
        group.bench_function(BenchmarkId::new("closest", "brute"), |bench| {
            bench.iter(|| {
                few.iter()
                    .filter(|r| brute::closest_hit(&tris, black_box(r)).is_some())
                    .count()
            })
        });
        group.bench_function(BenchmarkId::new("any", "brute"), |bench| {
            bench.iter(|| {
                few.iter()
                    .filter(|r| brute::any_hit(&tris, black_box(r)))
                    .count()
            })
        });
        group.finish();
    }
    let mut group = c.benchmark_group("bunny/build");
    group
        .sample_size(10)
        .throughput(Throughput::Elements(tris.len() as u64));
    // The harness builds nested levels on all threads; one of them here, like the BVH.
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a thread pool");
    group.bench_function("grid", |bench| {
        bench.iter(|| one.install(|| build(black_box(&tris))))
    });
    group.bench_function("grid-all-threads", |bench| {
        bench.iter(|| build(black_box(&tris)))
    });
    let otris = to_obvhs(&tris);
    group.bench_function("obvhs-cwbvh", |bench| {
        bench.iter(|| {
            obvhs::cwbvh::builder::build_cwbvh_from_tris(
                black_box(&otris),
                obvhs::BvhBuildParams::medium_build(),
                &mut Duration::default(),
            )
        })
    });
    group.finish();
}

criterion_group!(benches, throughput);
criterion_main!(benches);
