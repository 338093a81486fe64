//! The kernel from arbitrary values: triangles, shading, materials, lights, a camera and
//! settings into `Scene::new`, and a scene it accepts rendered on a small tile by brute force.
//! A refused scene is fine; a panic is a bug, and so is a non-finite pixel.
#![no_main]

use arbitrary::Arbitrary;
use fuji_kernel::accel::Accel;
use fuji_kernel::camera::Camera;
use fuji_kernel::light::Light;
use fuji_kernel::material::Material;
use fuji_kernel::render::{Tile, render_tile};
use fuji_kernel::scene::{Scene, Settings, Shading};
use fuji_kernel::triangle::Triangle;
use glam::Vec3;
use libfuzzer_sys::fuzz_target;

#[derive(Arbitrary, Debug)]
struct Input {
    triangles: Vec<([f32; 3], [f32; 3], [f32; 3], bool, u8)>,
    materials: Vec<([f32; 3], [f32; 3], f32, [f32; 3], f32, bool)>,
    lights: Vec<([f32; 3], [f32; 3], f32, u8)>,
    camera: ([f32; 3], [f32; 3], [f32; 3], f32, f32, f32),
    spp: u8,
    seed: u64,
    max_depth: u8,
}

fn v(a: [f32; 3]) -> Vec3 {
    Vec3::from_array(a)
}

fuzz_target!(|input: Input| {
    let triangles: Vec<Triangle> = input
        .triangles
        .iter()
        .take(16)
        .map(|t| Triangle::new(v(t.0), v(t.1), v(t.2)))
        .collect();
    let shading: Vec<Shading> = input
        .triangles
        .iter()
        .take(16)
        .map(|t| Shading {
            normals: [v(t.0), v(t.1), v(t.2)],
            smooth: t.3,
            material: u32::from(t.4),
        })
        .collect();
    let materials: Vec<Material> = input
        .materials
        .iter()
        .take(4)
        .map(|m| Material {
            diffuse: v(m.0),
            mirror: v(m.1),
            gloss: m.2,
            transmission: v(m.3),
            ior: m.4,
            schlick: m.5,
            ..Material::DEFAULT
        })
        .collect();
    let lights: Vec<Light> = input
        .lights
        .iter()
        .take(3)
        .map(|l| Light::ball(v(l.0), v(l.1), l.2, u32::from(l.3 % 8)))
        .collect();
    let (position, target, up, fov, s0, s1) = input.camera;
    let (w, h) = (4, 3);
    let Ok(camera) = Camera::look_at(v(position), v(target), v(up), fov, w, h, [s0, s1]) else {
        return;
    };
    let settings = Settings {
        width: w,
        height: h,
        spp: u32::from(input.spp % 4),
        seed: input.seed,
        max_depth: u32::from(input.max_depth % 6),
        ..Settings::DEFAULT
    };
    let Ok(scene) = Scene::new(
        &triangles,
        &shading,
        &materials,
        &lights,
        camera,
        settings,
        Accel::Brute,
    ) else {
        return;
    };
    let tile = Tile {
        x: 0,
        y: 0,
        width: w,
        height: h,
    };
    let mut out = vec![0.0f32; tile.buffer_len()];
    if render_tile(&scene, tile, &mut out).is_ok() {
        assert!(out.iter().all(|x| x.is_finite()), "a non-finite pixel");
    }
});
