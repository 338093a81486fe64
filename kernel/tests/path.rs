//! The reference path tracer: equal to the ray tracer where the ray tracer is exact, converging to
//! closed forms where it samples, and carrying the light the ray tracer fakes (caustics).

use fuji_kernel::accel::Accel;
use fuji_kernel::camera::Camera;
use fuji_kernel::integrator::{Integrator, PathSettings};
use fuji_kernel::light::Light;
use fuji_kernel::material::Material;
use fuji_kernel::path::{self, sphere_hit};
use fuji_kernel::ray::Ray;
use fuji_kernel::render::{Tile, render_tile};
use fuji_kernel::sampler::PixelSampler;
use fuji_kernel::scene::{Scene, Settings, Shading};
use fuji_kernel::shade;
use fuji_kernel::shapes::{cube, icosphere, quad};
use fuji_kernel::stats::RayStats;
use fuji_kernel::triangle::Triangle;
use glam::Vec3;

/// Triangles with their material index.
#[derive(Default)]
struct Geometry {
    triangles: Vec<Triangle>,
    shading: Vec<Shading>,
}

impl Geometry {
    fn add(&mut self, tris: &[Triangle], scale: f32, offset: Vec3, material: u32) -> &mut Self {
        for t in tris {
            let v = t.v.map(|p| p * scale + offset);
            self.triangles.push(Triangle::new(v[0], v[1], v[2]));
            self.shading.push(Shading::flat(material));
        }
        self
    }

    fn floor(&mut self, material: u32) -> &mut Self {
        self.add(&quad(), 200.0, Vec3::ZERO, material)
    }

    fn scene<'a>(
        &'a self,
        materials: &'a [Material],
        lights: &'a [Light],
        settings: Settings,
    ) -> Scene<'a> {
        let camera = Camera::look_at(
            Vec3::new(0.0, 3.0, 4.0),
            Vec3::ZERO,
            Vec3::Y,
            40.0,
            settings.width,
            settings.height,
            [0.0; 2],
        )
        .expect("a valid camera");
        Scene::new(
            &self.triangles,
            &self.shading,
            materials,
            lights,
            camera,
            settings,
            Accel::Brute,
        )
        .expect("a valid scene")
    }
}

/// What the ray tracer (one sample, `max_depth` bounces) sees along `ray` in `g`.
fn ray_traced(
    g: &Geometry,
    materials: &[Material],
    lights: &[Light],
    max_depth: u32,
    ray: Ray,
) -> Vec3 {
    let settings = Settings {
        max_depth,
        ..one_pixel()
    };
    let sampler = PixelSampler::new(5, 0, 0, 1);
    shade::radiance(
        &g.scene(materials, lights, settings),
        ray,
        &sampler,
        &mut RayStats::default(),
    )
}

fn one_pixel() -> Settings {
    Settings {
        width: 1,
        height: 1,
        spp: 1,
        ..Settings::DEFAULT
    }
}

fn path_settings(diffuse_bounces: u32) -> Settings {
    Settings {
        integrator: Integrator::Path(PathSettings {
            diffuse_bounces,
            max_bounces: 16,
        }),
        ..one_pixel()
    }
}

/// The mean and standard error of the path-traced radiance (green channel) along `ray` over
/// `n` samples.
fn mean_of(scene: &Scene, ray: Ray, n: u32) -> (f64, f64) {
    let Integrator::Path(limits) = scene.settings().integrator else {
        panic!("a path-traced scene");
    };
    let (mut sum, mut sum2) = (0.0f64, 0.0f64);
    for s in 0..n {
        let sampler = PixelSampler::new(5, 0, s, n);
        let l = path::radiance(scene, ray, limits, &sampler, &mut RayStats::default());
        let g = f64::from(l.y);
        sum += g;
        sum2 += g * g;
    }
    let mean = sum / f64::from(n);
    let var = (sum2 / f64::from(n) - mean * mean).max(0.0);
    (mean, (var / f64::from(n)).sqrt())
}

fn down_at_origin() -> Ray {
    Ray::new(Vec3::new(0.0, 0.5, 0.0), -Vec3::Y).culling(true)
}

/// Diffuse surfaces under point lights, nothing specular: the ray tracer makes no approximation
/// and both integrators return the same bits, pixel for pixel.
#[test]
fn diffuse_under_point_lights_equals_the_ray_tracer() {
    let mut g = Geometry::default();
    g.floor(0)
        .add(&cube(), 0.6, Vec3::new(0.0, 0.3, 0.0), 1)
        .add(&cube(), 0.3, Vec3::new(0.8, 0.15, 0.4), 1);
    let materials = [
        Material::new(Vec3::new(0.7, 0.6, 0.5), Vec3::ZERO),
        Material::new(Vec3::new(0.2, 0.5, 0.8), Vec3::ZERO),
    ];
    let lights = [
        Light::point(Vec3::new(2.0, 4.0, 1.0), Vec3::splat(30.0)),
        Light::point(Vec3::new(-3.0, 2.0, 2.0), Vec3::new(5.0, 3.0, 1.0)),
    ];
    let whitted = Settings {
        width: 24,
        height: 16,
        spp: 4,
        background: Vec3::new(0.2, 0.3, 0.4),
        ..Settings::DEFAULT
    };
    let path = Settings {
        integrator: Integrator::Path(PathSettings::DEFAULT),
        ..whitted
    };
    let tile = Tile {
        x: 0,
        y: 0,
        width: 24,
        height: 16,
    };
    let mut a = vec![0.0f32; tile.buffer_len()];
    let mut b = vec![0.0f32; tile.buffer_len()];
    render_tile(&g.scene(&materials, &lights, whitted), tile, &mut a).unwrap();
    let stats = render_tile(&g.scene(&materials, &lights, path), tile, &mut b).unwrap();
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
    assert!(a.iter().any(|&v| v > 0.0));
    // Nothing specular and no interreflection asked: no path goes on from a diffuse point.
    assert_eq!(stats.diffuse, 0);
}

/// A ball light fully above the horizon lights a plane exactly as its centre would from afar
/// (`albedo * I * cos / (pi d^2)`, the ray tracer's term): the path tracer's cone sampling
/// converges to it, overhead and oblique.
#[test]
fn ball_light_converges_to_the_closed_form() {
    let mut g = Geometry::default();
    g.floor(0);
    let materials = [Material::new(Vec3::splat(0.5), Vec3::ZERO)];
    for centre in [Vec3::new(0.0, 2.0, 0.0), Vec3::new(1.5, 1.5, 0.0)] {
        let lights = [Light::ball(centre, Vec3::splat(10.0), 1.0, 1)];
        let scene = g.scene(&materials, &lights, path_settings(0));
        let d2 = centre.length_squared();
        let exact = 0.5 * 10.0 * (centre.y / d2.sqrt()) / (core::f32::consts::PI * d2);
        let (mean, err) = mean_of(&scene, down_at_origin(), 20_000);
        assert!(
            (mean - f64::from(exact)).abs() < 4.0 * err + 1e-6,
            "{centre}: {mean} ± {err} against {exact}"
        );
        // The ray tracer's value is the closed form too (nothing occludes the ball).
        let w = ray_traced(&g, &materials, &lights, 0, down_at_origin());
        assert!((w.y - exact).abs() < 1e-5 * exact);
    }
}

/// An index-matched pane (IOR 1) between a floor and a ball light blocks every shadow ray, yet
/// the paths that pass through it reach the light: the floor converges to its unshadowed value.
/// The ray tracer leaves it in shadow.
#[test]
fn caustic_paths_carry_the_light_a_shadow_ray_cannot() {
    let mut g = Geometry::default();
    g.floor(0);
    // A closed slab: top facing up, bottom facing down.
    let top = quad();
    let bottom = quad().map(|t| {
        let [a, b, c] = t.v;
        Triangle::new(a, c, b)
    });
    g.add(&top, 50.0, Vec3::new(0.0, 1.2, 0.0), 1)
        .add(&bottom, 50.0, Vec3::new(0.0, 1.0, 0.0), 1);
    let materials = [
        Material::new(Vec3::splat(0.5), Vec3::ZERO),
        Material::glass(1.0),
    ];
    let centre = Vec3::new(0.0, 2.0, 0.0);
    let lights = [Light::ball(centre, Vec3::splat(10.0), 1.0, 1)];
    let exact = 0.5 * 10.0 / (core::f32::consts::PI * 4.0);
    let scene = g.scene(&materials, &lights, path_settings(0));
    let (mean, err) = mean_of(&scene, down_at_origin(), 20_000);
    assert!(
        (mean - f64::from(exact)).abs() < 4.0 * err && err < 0.05 * f64::from(exact),
        "{mean} ± {err} against {exact}"
    );
    let w = ray_traced(&g, &materials, &lights, 4, down_at_origin());
    assert_eq!(w, Vec3::ZERO);
}

/// A floor that is both diffuse and a mirror, under a point light, facing a lit wall: the ray
/// tracer follows both lobes, the path tracer picks one per vertex in proportion to its weight;
/// the means agree.
#[test]
fn one_lobe_per_vertex_has_the_ray_tracers_mean() {
    let mut g = Geometry::default();
    g.floor(0);
    let wall = quad().map(|t| {
        let v = t.v.map(|p| Vec3::new(p.x * 20.0, p.z * 20.0 + 5.0, -2.0));
        Triangle::new(v[0], v[2], v[1])
    });
    g.add(&wall, 1.0, Vec3::ZERO, 1);
    let materials = [
        Material::new(Vec3::splat(0.3), Vec3::splat(0.6)),
        Material::new(Vec3::new(0.8, 0.7, 0.2), Vec3::ZERO),
    ];
    let lights = [Light::point(Vec3::new(0.0, 3.0, 1.0), Vec3::splat(20.0))];
    let ray = Ray::new(Vec3::new(0.0, 1.0, 1.0), Vec3::new(0.0, -1.0, -1.0)).culling(true);
    let w = ray_traced(&g, &materials, &lights, 2, ray);
    let scene = g.scene(&materials, &lights, path_settings(0));
    let (mean, err) = mean_of(&scene, ray, 20_000);
    assert!(
        err > 0.0,
        "the lobe choice is random: {mean} against {}",
        w.y
    );
    assert!(
        (mean - f64::from(w.y)).abs() < 4.0 * err,
        "{mean} ± {err} against {}",
        w.y
    );
}

/// Lights are invisible before the first diffuse vertex, as in the ray tracer: a camera ray
/// straight through a ball light sees the background.
#[test]
fn lights_are_invisible_to_the_eye() {
    let g = Geometry::default();
    let materials = [Material::DEFAULT];
    let lights = [Light::ball(Vec3::ZERO, Vec3::splat(10.0), 1.0, 4)];
    let settings = Settings {
        background: Vec3::new(0.1, 0.2, 0.3),
        ..path_settings(2)
    };
    let scene = Scene::new(
        &g.triangles,
        &g.shading,
        &materials,
        &lights,
        Camera::look_at(Vec3::Z * 5.0, Vec3::ZERO, Vec3::Y, 40.0, 1, 1, [0.0; 2]).unwrap(),
        settings,
        Accel::Brute,
    )
    .unwrap();
    let ray = Ray::new(Vec3::Z * 5.0, -Vec3::Z);
    assert!(sphere_hit(&ray, Vec3::ZERO, 1.0).is_some_and(|t| (t - 4.0).abs() < 1e-6));
    let sampler = PixelSampler::new(5, 0, 0, 1);
    let l = path::radiance(
        &scene,
        ray,
        PathSettings::DEFAULT,
        &sampler,
        &mut RayStats::default(),
    );
    assert_eq!(l, settings.background);
}

/// A glass ball is a lens: under a small light far above, the path-traced floor at the ball's
/// focus (f = nR / (2 (n - 1)) below its centre) is several times brighter than the open floor;
/// the ray tracer leaves the same point in shadow.
#[test]
fn a_glass_ball_focuses_a_caustic() {
    let level = 3;
    let mut ball = vec![Triangle::new(Vec3::ZERO, Vec3::ZERO, Vec3::ZERO); 20 << (2 * level)];
    assert!(icosphere(level, &mut ball));
    let (n, r) = (1.5f32, 0.5f32);
    let focus = n * r / (2.0 * (n - 1.0));
    let centre = Vec3::new(0.0, focus, 0.0);
    let mut g = Geometry::default();
    g.floor(0).add(&ball, r, centre, 1);
    let materials = [
        Material::new(Vec3::splat(0.5), Vec3::ZERO),
        Material::glass(n),
    ];
    let lights = [Light::ball(
        Vec3::new(0.0, 20.0, 0.0),
        Vec3::splat(400.0),
        0.5,
        1,
    )];
    let scene = g.scene(&materials, &lights, path_settings(0));
    let under = Ray::new(Vec3::new(0.02, 0.01, 0.0), -Vec3::Y).culling(true);
    let open = Ray::new(Vec3::new(3.0, 0.5, 0.0), -Vec3::Y).culling(true);
    let (focused, err) = mean_of(&scene, under, 20_000);
    let (unshadowed, _) = mean_of(&scene, open, 2_000);
    assert!(
        focused - 4.0 * err > 3.0 * unshadowed,
        "focus {focused} ± {err}, open {unshadowed}"
    );
    let w = ray_traced(&g, &materials, &lights, 4, under);
    assert_eq!(w, Vec3::ZERO);
}
