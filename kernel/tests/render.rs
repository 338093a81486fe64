//! The renderer end to end, without the harness: closed-form radiance, tile composition, depth
//! bounds and refusal of bad calls.

mod common;

use common::{one_pixel, shade_one};
use fuji_kernel::accel::Accel;
use fuji_kernel::camera::Camera;
use fuji_kernel::light::Light;
use fuji_kernel::material::Material;
use fuji_kernel::ray::Ray;
use fuji_kernel::render::{RenderError, Tile, render_pixel, render_tile, tiles};
use fuji_kernel::sampler::PixelSampler;
use fuji_kernel::scene::{Scene, SceneError, Settings, Shading};
use fuji_kernel::shade::radiance;
use fuji_kernel::shapes::{cube, quad};
use fuji_kernel::stats::RayStats;
use fuji_kernel::triangle::Triangle;
use glam::Vec3;
use proptest::prelude::*;

fn settings(width: u32, height: u32, spp: u32) -> Settings {
    Settings {
        width,
        height,
        spp,
        seed: 42,
        max_depth: 3,
        background: Vec3::new(0.1, 0.2, 0.3),
        ..Settings::DEFAULT
    }
}

fn camera(width: u32, height: u32) -> Camera {
    Camera::look_at(
        Vec3::new(0.0, 2.0, 4.0),
        Vec3::ZERO,
        Vec3::Y,
        50.0,
        width,
        height,
        [0.0, 1.0],
    )
    .unwrap()
}

/// A floor quad, a mirror cube and a diffuse cube under two lights.
struct Fixture {
    triangles: Vec<Triangle>,
    shading: Vec<Shading>,
    materials: Vec<Material>,
    lights: Vec<Light>,
}

impl Fixture {
    fn new() -> Self {
        let mut triangles = Vec::new();
        let mut shading = Vec::new();
        let mut add = |tris: &[Triangle], scale: f32, offset: Vec3, material: u32| {
            for t in tris {
                triangles.push(Triangle {
                    v: t.v.map(|v| v * scale + offset),
                });
                shading.push(Shading::flat(material));
            }
        };
        add(&quad(), 6.0, Vec3::ZERO, 0);
        add(&cube(), 1.0, Vec3::new(-0.8, 0.5, 0.0), 1);
        add(&cube(), 0.8, Vec3::new(0.9, 0.4, 0.3), 2);
        Self {
            triangles,
            shading,
            materials: vec![
                Material::new(Vec3::splat(0.6), Vec3::ZERO),
                Material::new(Vec3::splat(0.05), Vec3::splat(0.9)),
                Material::new(Vec3::new(0.8, 0.2, 0.1), Vec3::ZERO),
            ],
            lights: vec![
                Light::point(Vec3::new(2.0, 4.0, 2.0), Vec3::splat(30.0)),
                Light::point(Vec3::new(-3.0, 2.0, 1.0), Vec3::new(2.0, 3.0, 8.0)),
            ],
        }
    }

    fn scene(&self, s: Settings) -> Scene<'_> {
        Scene::new(
            &self.triangles,
            &self.shading,
            &self.materials,
            &self.lights,
            camera(s.width, s.height),
            s,
            Accel::Brute,
        )
        .unwrap()
    }
}

fn render_whole(scene: &Scene) -> Vec<f32> {
    let s = scene.settings();
    let tile = Tile {
        x: 0,
        y: 0,
        width: s.width,
        height: s.height,
    };
    let mut out = vec![0.0; tile.buffer_len()];
    render_tile(scene, tile, &mut out).unwrap();
    out
}

proptest! {
    #![proptest_config(ProptestConfig {
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::Direct(concat!(env!("CARGO_TARGET_TMPDIR"), "/proptest-regressions/kernel-render.txt")),
        )),
        ..ProptestConfig::with_cases(16)
    })]

    /// Tiles of any size, rendered in any order, compose into the same bits as one big tile.
    #[test]
    fn tiles_compose(size in 1u32..20, rotate in 0usize..50, reverse in any::<bool>()) {
        let fixture = Fixture::new();
        let scene = fixture.scene(settings(23, 17, 2));
        let whole = render_whole(&scene);
        let mut composed = vec![f32::NAN; whole.len()];
        let mut list: Vec<Tile> = tiles(23, 17, size).collect();
        if reverse {
            list.reverse();
        }
        let n = list.len();
        list.rotate_left(rotate % n);
        let mut total = RayStats::default();
        for tile in list {
            let mut buf = vec![0.0; tile.buffer_len()];
            total = total + render_tile(&scene, tile, &mut buf).unwrap();
            for row in 0..tile.height {
                for col in 0..tile.width {
                    let src = ((row * tile.width + col) * 3) as usize;
                    let dst = (((tile.y + row) * 23 + tile.x + col) * 3) as usize;
                    composed[dst..dst + 3].copy_from_slice(&buf[src..src + 3]);
                }
            }
        }
        let same = whole.iter().zip(&composed).all(|(a, b)| a.to_bits() == b.to_bits());
        prop_assert!(same);
        prop_assert_eq!(total.camera, 23 * 17 * 2);
    }
}

#[test]
fn seed_changes_the_image_and_only_the_seed_matters() {
    let fixture = Fixture::new();
    let a = render_whole(&fixture.scene(settings(16, 12, 2)));
    let again = render_whole(&fixture.scene(settings(16, 12, 2)));
    assert!(
        a.iter()
            .zip(&again)
            .all(|(x, y)| x.to_bits() == y.to_bits())
    );
    let other = render_whole(&fixture.scene(Settings {
        seed: 43,
        ..settings(16, 12, 2)
    }));
    assert!(
        a.iter()
            .zip(&other)
            .any(|(x, y)| x.to_bits() != y.to_bits())
    );
}

/// A Lambertian quad of albedo rho, seen head-on, under a point light of intensity I at height h
/// straight above the point: L = rho / pi * I / h^2.
#[test]
fn lambert_closed_form() {
    let rho = 0.5;
    let intensity = 8.0;
    let h = 2.0;
    let triangles: Vec<Triangle> = quad()
        .iter()
        .map(|t| Triangle {
            v: t.v.map(|v| v * 10.0),
        })
        .collect();
    let materials = [Material::new(Vec3::splat(rho), Vec3::ZERO)];
    let settings = Settings {
        max_depth: 0,
        ..one_pixel()
    };
    let ray = Ray::new(Vec3::new(0.0, 1.0, 0.0), -Vec3::Y);
    let sampler = PixelSampler::new(1, 0, 0, 1);
    // The light sits exactly where the camera ray's hit point's normal points.
    let lights = [Light::point(Vec3::new(0.0, h, 0.0), Vec3::splat(intensity))];
    let (l, stats) = shade_one(
        &triangles,
        &[0, 0],
        &materials,
        &lights,
        settings,
        ray,
        &sampler,
    );
    let expected = rho / core::f32::consts::PI * intensity / (h * h);
    assert!(
        (l.x - expected).abs() < 1e-6 * expected,
        "{l} vs {expected}"
    );
    assert_eq!(stats.shadow, 1);
    // Tilted incidence: light displaced sideways by d gives cos(theta) / r^2 with r^2 = h^2 + d^2.
    let d = 1.5;
    let lights = [Light::point(Vec3::new(d, h, 0.0), Vec3::splat(intensity))];
    let (l, _) = shade_one(
        &triangles,
        &[0, 0],
        &materials,
        &lights,
        settings,
        ray,
        &sampler,
    );
    let r2: f32 = h * h + d * d;
    let expected = rho / core::f32::consts::PI * intensity * (h / r2.sqrt()) / r2;
    assert!(
        (l.x - expected).abs() < 1e-5 * expected,
        "{l} vs {expected}"
    );
}

/// Between two parallel mirrors every path reflects until the depth limit, and no further.
#[test]
fn mirror_depth_is_bounded() {
    let mut triangles = Vec::new();
    for (y, flip) in [(0.0f32, false), (1.0, true)] {
        for t in quad() {
            let mut v = t.v.map(|v| v * 100.0 + Vec3::new(0.0, y, 0.0));
            if flip {
                v.swap(1, 2);
            }
            triangles.push(Triangle { v });
        }
    }
    let shading = vec![Shading::flat(0); 4];
    let materials = [Material::new(Vec3::ZERO, Vec3::splat(0.5))];
    for depth in [0, 1, 5, 64] {
        let s = Settings {
            max_depth: depth,
            ..settings(1, 1, 1)
        };
        let cam = camera(1, 1);
        let scene =
            Scene::new(&triangles, &shading, &materials, &[], cam, s, Accel::Brute).unwrap();
        let mut stats = RayStats::default();
        let ray = Ray::new(
            Vec3::new(0.0, 0.5, 0.0),
            Vec3::new(0.3, 1.0, 0.1).normalize(),
        );
        let l = radiance(&scene, ray, &PixelSampler::new(1, 0, 0, 1), &mut stats);
        assert_eq!(stats.reflection, u64::from(depth), "depth {depth}");
        assert!(
            l.is_finite() && l == Vec3::ZERO,
            "no light, no background reaches it: {l}"
        );
    }
}

#[test]
fn misses_see_the_background() {
    let s = settings(4, 4, 3);
    let scene = Scene::new(&[], &[], &[], &[], camera(4, 4), s, Accel::Brute).unwrap();
    let mut stats = RayStats::default();
    let c = render_pixel(&scene, 1, 2, &mut stats);
    assert_eq!(c, s.background);
    assert_eq!(stats.camera, 3);
}

#[test]
fn bad_calls_are_refused() {
    let fixture = Fixture::new();
    let scene = fixture.scene(settings(8, 8, 1));
    let mut buf = vec![0.0; 12];
    assert_eq!(
        render_tile(
            &scene,
            Tile {
                x: 6,
                y: 0,
                width: 4,
                height: 1
            },
            &mut buf
        ),
        Err(RenderError::TileOutOfImage)
    );
    assert_eq!(
        render_tile(
            &scene,
            Tile {
                x: u32::MAX,
                y: 0,
                width: 4,
                height: 1
            },
            &mut buf
        ),
        Err(RenderError::TileOutOfImage)
    );
    assert_eq!(
        render_tile(
            &scene,
            Tile {
                x: 0,
                y: 0,
                width: 2,
                height: 1
            },
            &mut buf
        ),
        Err(RenderError::BufferLength {
            expected: 6,
            actual: 12
        })
    );
    let f = &fixture;
    let cam = camera(8, 8);
    let new = |tris: &[Triangle], sh: &[Shading], s: Settings| {
        Scene::new(tris, sh, &f.materials, &f.lights, cam, s, Accel::Brute).err()
    };
    let ok = settings(8, 8, 1);
    assert_eq!(
        new(&f.triangles, &f.shading[1..], ok),
        Some(SceneError::ShadingLength)
    );
    assert_eq!(
        new(&f.triangles, &f.shading, Settings { spp: 0, ..ok }),
        Some(SceneError::SampleCount)
    );
    assert_eq!(
        new(&f.triangles, &f.shading, Settings { width: 0, ..ok }),
        Some(SceneError::ImageSize)
    );
    assert_eq!(
        new(
            &f.triangles,
            &f.shading,
            Settings {
                width: 1 << 16,
                height: 1 << 16,
                ..ok
            }
        ),
        Some(SceneError::ImageSize)
    );
    assert_eq!(
        new(
            &f.triangles,
            &f.shading,
            Settings {
                max_depth: 65,
                ..ok
            }
        ),
        Some(SceneError::Depth)
    );
    let mut bad = f.triangles.clone();
    bad[3].v[1].y = f32::NAN;
    assert_eq!(
        new(&bad, &f.shading, ok),
        Some(SceneError::NonFiniteTriangle(3))
    );
    let mut sh = f.shading.clone();
    sh[2].material = 99;
    assert_eq!(
        new(&f.triangles, &sh, ok),
        Some(SceneError::MaterialIndex(2))
    );
    assert_eq!(
        new(
            &f.triangles,
            &f.shading,
            Settings {
                background: Vec3::NAN,
                ..ok
            }
        ),
        Some(SceneError::BadBackground)
    );
}

/// Camera rays cull back faces: a quad seen from behind is not there, from the front it is.
#[test]
fn camera_rays_cull_back_faces() {
    let floor = quad();
    let shading = [Shading::flat(0); 2];
    let materials = [Material::DEFAULT];
    let lights = [Light::point(Vec3::new(0.0, 2.0, 0.0), Vec3::splat(4.0))];
    let settings = Settings {
        width: 2,
        height: 2,
        spp: 1,
        background: Vec3::new(0.0, 0.0, 1.0),
        ..Settings::DEFAULT
    };
    let seen_from = |y: f32| {
        let cam = Camera::look_at(
            Vec3::new(0.0, y, 0.01),
            Vec3::ZERO,
            Vec3::Y,
            40.0,
            2,
            2,
            [0.0; 2],
        )
        .unwrap();
        let scene = Scene::new(
            &floor,
            &shading,
            &materials,
            &lights,
            cam,
            settings,
            Accel::Brute,
        )
        .unwrap();
        render_pixel(&scene, 0, 0, &mut RayStats::default())
    };
    assert_eq!(
        seen_from(-1.0),
        Vec3::new(0.0, 0.0, 1.0),
        "the back face was seen"
    );
    assert_ne!(seen_from(1.0), Vec3::new(0.0, 0.0, 1.0));
}

/// The disc jitter must be a number from 0 to 4.
#[test]
fn bad_disc_jitter_is_refused() {
    let floor = quad();
    let shading = [Shading::flat(0); 2];
    let materials = [Material::DEFAULT];
    let cam = camera(2, 2);
    for jitter in [-0.1, 4.5, f32::NAN, f32::INFINITY] {
        let settings = Settings {
            disc_jitter: jitter,
            ..settings(2, 2, 1)
        };
        let r = Scene::new(
            &floor,
            &shading,
            &materials,
            &[],
            cam,
            settings,
            Accel::Brute,
        );
        assert_eq!(r.err(), Some(SceneError::BadJitter), "{jitter}");
    }
}
