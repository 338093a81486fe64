//! The cost of determinism: one render through the kernel, built against glam with
//! `scalar-math` (the kernel as shipped) or with glam's SIMD paths (the same sources), printing
//! a hash of the image's bits and the median render time. `run.sh` builds and runs both.

use fuji_kernel::Vec3;
use fuji_kernel::accel::Accel;
use fuji_kernel::camera::Camera;
use fuji_kernel::grid::{Cell, GridLevel, GridParams, GridPlan, build::build_into};
use fuji_kernel::light::Light;
use fuji_kernel::material::Material;
use fuji_kernel::render::{Tile, render_tile};
use fuji_kernel::scene::{Scene, Settings, Shading};
use fuji_kernel::shapes::{icosphere_triangle, quad};
use fuji_kernel::transform::Transform;
use fuji_kernel::triangle::Triangle;
use std::time::Instant;

fn main() {
    let mut tris: Vec<Triangle> = quad()
        .iter()
        .map(|t| Triangle {
            v: t.v.map(|p| p * 8.0),
        })
        .collect();
    let place = Transform::from_srt(
        Vec3::splat(0.6),
        Vec3::new(0.0, 30.0, 0.0),
        Vec3::new(0.0, 0.6, 0.0),
    )
    .expect("transform");
    for k in 0..20 * 4usize.pow(5) {
        let t = icosphere_triangle(5, k).expect("triangle");
        tris.push(Triangle {
            v: t.v.map(|p| place.point(p)),
        });
    }
    let shading: Vec<Shading> = (0..tris.len())
        .map(|i| Shading::flat(u32::from(i >= 2)))
        .collect();
    let materials = [
        Material::DEFAULT,
        Material {
            mirror: Vec3::splat(0.5),
            ..Material::DEFAULT
        },
    ];
    let lights = [Light::ball(
        Vec3::new(2.0, 4.0, 3.0),
        Vec3::splat(40.0),
        0.3,
        8,
    )];
    let (w, h) = (320, 240);
    let camera = Camera::look_at(
        Vec3::new(0.0, 1.2, 3.0),
        Vec3::new(0.0, 0.5, 0.0),
        Vec3::Y,
        40.0,
        w,
        h,
        [0.0; 2],
    )
    .expect("camera");
    let settings = Settings {
        width: w,
        height: h,
        spp: 4,
        max_depth: 2,
        ..Settings::DEFAULT
    };
    let (plan, sizes) =
        GridPlan::sized(&tris[..], &GridParams::DEFAULT, |n| vec![0u32; n]).expect("grid sizes");
    let (mut l, mut c, mut r) = (
        vec![GridLevel::EMPTY; sizes.levels],
        vec![Cell::default(); sizes.cells],
        vec![0u32; sizes.refs],
    );
    let grid = build_into(&plan, &tris[..], &mut l, &mut c, &mut r).expect("grid");
    let scene = Scene::new(
        &tris,
        &shading,
        &materials,
        &lights,
        camera,
        settings,
        Accel::Grid(grid),
    )
    .expect("scene");
    let tile = Tile {
        x: 0,
        y: 0,
        width: w,
        height: h,
    };
    let mut out = vec![0.0f32; tile.buffer_len()];
    let mut times = Vec::new();
    for _ in 0..5 {
        let start = Instant::now();
        render_tile(&scene, tile, &mut out).expect("render");
        times.push(start.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    // FNV-1a over the bits.
    let mut hash = 0xcbf2_9ce4_8422_2325u64;
    for v in &out {
        for b in v.to_bits().to_le_bytes() {
            hash = (hash ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    }
    println!("hash {hash:016x} median {:.3} s", times[2]);
}
