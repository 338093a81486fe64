//! Shared by the kernel's integration tests: one ray shaded in a one-pixel scene, the setup of
//! every closed-form shading test, and that scene itself.

use fuji_kernel::accel::Accel;
use fuji_kernel::camera::Camera;
use fuji_kernel::light::Light;
use fuji_kernel::material::Material;
use fuji_kernel::ray::Ray;
use fuji_kernel::sampler::PixelSampler;
use fuji_kernel::scene::{Scene, Settings, Shading};
use fuji_kernel::shade::radiance;
use fuji_kernel::stats::RayStats;
use fuji_kernel::triangle::Triangle;
use glam::Vec3;

/// Settings for one pixel of one sample; callers override what their test is about.
pub fn one_pixel() -> Settings {
    Settings {
        width: 1,
        height: 1,
        spp: 1,
        ..Settings::DEFAULT
    }
}

/// The radiance along `ray` (and the rays it cast) in the scene of `triangles`, triangle `i` of
/// material `materials[materials_of[i]]`, flat shaded, under `lights`. The camera plays no part:
/// `ray` is given.
pub fn shade_one(
    triangles: &[Triangle],
    materials_of: &[u32],
    materials: &[Material],
    lights: &[Light],
    settings: Settings,
    ray: Ray,
    sampler: &PixelSampler,
) -> (Vec3, RayStats) {
    let shading: Vec<Shading> = materials_of.iter().map(|&m| Shading::flat(m)).collect();
    shade_shaded(
        triangles, &shading, materials, lights, settings, ray, sampler,
    )
}

/// [`shade_one`] with each triangle's shading given (smooth normals, material).
pub fn shade_shaded(
    triangles: &[Triangle],
    shading: &[Shading],
    materials: &[Material],
    lights: &[Light],
    settings: Settings,
    ray: Ray,
    sampler: &PixelSampler,
) -> (Vec3, RayStats) {
    let scene = one_pixel_scene(triangles, shading, materials, lights, settings);
    let mut stats = RayStats::default();
    let l = radiance(&scene, ray, sampler, &mut stats);
    (l, stats)
}

/// The scene of `triangles` with `shading` under `lights`, seen by a one-pixel camera that plays
/// no part, traced by brute force.
pub fn one_pixel_scene<'a>(
    triangles: &'a [Triangle],
    shading: &'a [Shading],
    materials: &'a [Material],
    lights: &'a [Light],
    settings: Settings,
) -> Scene<'a> {
    let camera = Camera::look_at(Vec3::Z, Vec3::ZERO, Vec3::Y, 40.0, 1, 1, [0.0; 2])
        .expect("a valid camera");
    Scene::new(
        triangles,
        shading,
        materials,
        lights,
        camera,
        settings,
        Accel::Brute,
    )
    .expect("a valid scene")
}
