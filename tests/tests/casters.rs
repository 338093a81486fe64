//! A light's casters give its shadow rays the answer all the static triangles give: on real
//! meshes and a random soup, under point and ball lights above, inside and among the geometry, in
//! a triangle's plane and at a vertex, for rays from the surfaces (both sides) and from anywhere
//! in the box; and a triangle left out is culled by every shadow ray toward the light that meets
//! it, down to lights a hair off its plane. Scenes render the same bytes with and without them.

use fuji_harness::build::{self, Built, Overrides};
use fuji_harness::casters::{BuiltCasters, origins_of};
use fuji_harness::memory::Budget;
use fuji_harness::study::model as load_model;
use fuji_harness::{accel::Accels, render};
use fuji_kernel::Vec3;
use fuji_kernel::aabb::Aabb;
use fuji_kernel::brute;
use fuji_kernel::casters::Casting;
use fuji_kernel::grid::GridParams;
use fuji_kernel::light::Light;
use fuji_kernel::offset::offset_origin;
use fuji_kernel::ray::Ray;
use fuji_kernel::rng::Stream;
use fuji_kernel::triangle::{ShearedRay, Triangle};
use proptest::prelude::*;
use std::path::Path;

fn model(name: &str) -> Vec<Triangle> {
    load_model(name).unwrap_or_else(|e| panic!("{e}"))
}

/// The bunny on a floor quad that reaches past it, as in the Mitsuba comparison.
fn bunny_on_floor() -> Vec<Triangle> {
    let mut tris = model("stanford-bunny.obj");
    let lo = tris
        .iter()
        .flat_map(|t| t.v)
        .fold(f32::INFINITY, |m, v| m.min(v.y));
    let (a, b, c, d) = (
        Vec3::new(-0.3, lo, -0.3),
        Vec3::new(0.3, lo, -0.3),
        Vec3::new(0.3, lo, 0.3),
        Vec3::new(-0.3, lo, 0.3),
    );
    // Counter-clockwise seen from above: the floor faces up.
    tris.push(Triangle::new(a, d, c));
    tris.push(Triangle::new(a, c, b));
    tris
}

/// Random triangles in the unit cube, some of them needles and slivers.
fn soup(n: u32) -> Vec<Triangle> {
    (0..n)
        .map(|k| {
            let s = Stream::new(77, k, 0);
            let p = |d: u32| Vec3::new(s.uniform(d), s.uniform(d + 1), s.uniform(d + 2));
            let a = p(0);
            let size = 0.02 + 0.2 * s.uniform(9);
            let b = a + (p(3) - 0.5) * size;
            let c = if k % 7 == 0 {
                // A needle: the third vertex on the first edge, nearly.
                a + (b - a) * 0.5 + Vec3::splat(1e-7)
            } else {
                a + (p(6) - 0.5) * size
            };
            Triangle::new(a, b, c)
        })
        .collect()
}

fn point_in(b: &Aabb, u: [f32; 3]) -> Vec3 {
    b.min + (b.max - b.min) * Vec3::from(u)
}

/// A point of the light for shadow ray `k`: its centre, or a point within its ball.
fn target(light: &Light, s: &Stream) -> Vec3 {
    if light.is_point() {
        return light.position;
    }
    let dir = Vec3::new(
        s.uniform(20) - 0.5,
        s.uniform(21) - 0.5,
        s.uniform(22) - 0.5,
    )
    .normalize_or_zero();
    // On the sphere a third of the time, within it otherwise.
    let r = if s.uniform(23) < 0.33 {
        1.0
    } else {
        s.uniform(24).sqrt()
    };
    light.position + dir * (light.radius * r)
}

/// Shadow rays toward `light` from points of the triangles (both sides) and of the box; for
/// each, the casters' answer against all triangles'. Returns (blocked, open).
fn compare(tris: &[Triangle], light: &Light, casters: &BuiltCasters, rays: u32) -> (u32, u32) {
    let view = casters.casters();
    let origins = origins_of(tris, None, &[]);
    let (mut blocked, mut open) = (0, 0);
    for k in 0..rays {
        let s = Stream::new(31, k, 0);
        let origin = if k % 4 == 3 {
            point_in(&origins, [s.uniform(0), s.uniform(1), s.uniform(2)])
        } else {
            let t = &tris[(s.bits(3) % tris.len() as u64) as usize];
            let (u, v) = (s.uniform(4), s.uniform(5));
            let (u, v) = if u + v > 1.0 {
                (1.0 - u, 1.0 - v)
            } else {
                (u, v)
            };
            let p = t.point([1.0 - u - v, u, v]);
            let n = t.normal().normalize_or_zero();
            offset_origin(p, if k % 4 == 0 { -n } else { n })
        };
        let ray = Ray::new(origin, target(light, &s) - origin)
            .with_interval(0.0, 1.0)
            .culling(true);
        let all = brute::any_hit(tris, &ray);
        assert_eq!(
            view.blocks(&ray),
            Some(all),
            "ray {k}: {ray:?} toward {light:?}"
        );
        if all {
            blocked += 1;
        } else {
            open += 1;
        }
    }
    (blocked, open)
}

fn build(tris: &[Triangle], lights: &[Light]) -> Vec<BuiltCasters> {
    BuiltCasters::build_all(
        tris,
        lights,
        origins_of(tris, None, &[]),
        &GridParams::DEFAULT,
        Budget::new(1 << 32),
        1e9,
    )
}

/// Every light of `lights` over `tris`: its casters, if it has them, answer like all triangles.
/// Returns how many lights had casters.
fn check(name: &str, tris: &[Triangle], lights: &[Light], rays: u32) -> usize {
    let built = build(tris, lights);
    for c in &built {
        let light = &lights[c.light as usize];
        let (blocked, open) = compare(tris, light, c, rays);
        assert!(
            blocked > 0 && open > 0,
            "{name}, light {}: {blocked} blocked, {open} open",
            c.light
        );
        assert!(c.stats().triangles < tris.len());
    }
    built.len()
}

#[test]
fn casters_answer_as_all_triangles_on_meshes() {
    let bunny = bunny_on_floor();
    let b = origins_of(&bunny, None, &[]);
    let (lo, hi, mid) = (b.min, b.max, (b.min + b.max) * 0.5);
    let vertex = bunny[1234].v[1];
    let lights = [
        Light::point(Vec3::new(hi.x + 0.1, hi.y + 0.3, hi.z + 0.2), Vec3::ONE),
        Light::ball(Vec3::new(lo.x, hi.y + 0.1, mid.z), Vec3::ONE, 0.05, 16),
        Light::point(vertex, Vec3::ONE),
        Light::ball(mid, Vec3::ONE, 0.02, 16),
    ];
    let with = check("bunny", &bunny, &lights, 3000);
    assert!(with >= 3, "only {with} lights had casters");

    let teapot = model("teapot.obj");
    let b = origins_of(&teapot, None, &[]);
    let lights = [
        Light::point(b.max + Vec3::splat(1.0), Vec3::ONE),
        Light::ball(Vec3::new(b.min.x - 0.5, b.max.y, 0.0), Vec3::ONE, 0.5, 8),
    ];
    assert_eq!(check("teapot", &teapot, &lights, 3000), 2);
}

#[test]
fn casters_answer_as_all_triangles_on_a_soup() {
    let tris = soup(3000);
    let lights = [
        Light::point(Vec3::new(0.5, 1.5, 0.5), Vec3::ONE),
        Light::point(Vec3::new(0.5, 0.5, 0.5), Vec3::ONE),
        Light::ball(Vec3::new(-0.5, 0.5, 0.2), Vec3::ONE, 0.3, 8),
    ];
    // A soup faces every way: the light inside it may keep more than the share, and get none.
    assert!(check("soup", &tris, &lights, 4000) >= 2);
}

#[test]
fn lights_in_and_near_a_floors_plane() {
    let floor = [
        Triangle::new(
            Vec3::new(-1.0, 0.0, -1.0),
            Vec3::new(-1.0, 0.0, 1.0),
            Vec3::new(1.0, 0.0, 1.0),
        ),
        Triangle::new(
            Vec3::new(-1.0, 0.0, -1.0),
            Vec3::new(1.0, 0.0, 1.0),
            Vec3::new(1.0, 0.0, -1.0),
        ),
    ];
    let mut tris = floor.to_vec();
    tris.extend(soup(400).into_iter().map(|t| Triangle {
        v: t.v.map(|v| v * 0.5 + Vec3::new(-0.25, 0.1, -0.25)),
    }));
    for y in [0.0, 1e-9, 1e-7, 1e-5, 1e-3, 0.5] {
        let light = Light::point(Vec3::new(2.0, y, 0.3), Vec3::ONE);
        let casting = Casting::new(&light, &origins_of(&tris, None, &[])).unwrap();
        // In the plane or a hair above it, the floor stays; well above, it goes.
        assert_eq!(casting.can_block(&floor[0]), y < 1e-3, "light at {y}");
        for c in build(&tris, &[light]) {
            compare(&tris, &light, &c, 2000);
        }
    }
}

/// `n` level right triangles of legs `size` at random points of the unit cube (seed `seed`),
/// three in four facing down (counter-clockwise from below), the others up.
fn mostly_facing_down(n: u32, seed: u64, size: f32) -> Vec<Triangle> {
    (0..n)
        .map(|k| {
            let s = Stream::new(seed, k, 0);
            let a = Vec3::new(s.uniform(0), s.uniform(1), s.uniform(2));
            let (b, c) = (a + Vec3::X * size, a + Vec3::Z * size);
            if k % 4 == 0 {
                Triangle::new(a, c, b)
            } else {
                Triangle::new(a, b, c)
            }
        })
        .collect()
}

/// However many lights, their casters together hold at most two copies of the triangles: with
/// three in four triangles facing away from lights above, two such lights get casters.
#[test]
fn many_lights_hold_at_most_two_copies() {
    let tris = mostly_facing_down(2000, 78, 0.05);
    assert!(tris[1].normal().y < 0.0 && tris[0].normal().y > 0.0);
    let lights: Vec<Light> = (0..6)
        .map(|k| Light::point(Vec3::new(k as f32 * 0.2, 3.0, 0.5), Vec3::ONE))
        .collect();
    let built = build(&tris, &lights);
    let held: usize = built.iter().map(|c| c.stats().triangles).sum();
    assert_eq!(built.len(), 2, "{held} of {} held", tris.len());
    assert!(held <= 2 * tris.len());
    for c in &built {
        compare(&tris, &lights[c.light as usize], c, 500);
    }
}

/// Many casters (over a hundred thousand) are built only for a render with the shadow rays to
/// pay for them.
#[test]
fn many_casters_wait_for_the_rays_to_pay_for_them() {
    let tris = mostly_facing_down(150_000, 79, 0.01);
    let lights = [Light::point(Vec3::new(0.5, 3.0, 0.5), Vec3::ONE)];
    let build = |samples: f64| {
        BuiltCasters::build_all(
            &tris,
            &lights,
            origins_of(&tris, None, &[]),
            &GridParams::DEFAULT,
            Budget::new(1 << 32),
            samples,
        )
    };
    // A preview: 320 x 180 at one sample.
    assert!(build(57_600.0).is_empty());
    // 1280 x 720 at 4 samples: about 25 rays a caster.
    let built = build(3_686_400.0);
    assert_eq!(built.len(), 1);
    assert_eq!(built[0].stats().triangles, tris.len() / 4 * 3);
}

/// A ray from outside the box the casters were chosen for, or one that does not cull, is not
/// theirs to answer.
#[test]
fn rays_the_casters_cannot_answer() {
    let tris = model("teapot.obj");
    let light = Light::point(Vec3::new(0.0, 10.0, 0.0), Vec3::ONE);
    let built = build(&tris, &[light]);
    let c = built[0].casters();
    let far = Ray::new(Vec3::splat(1e3), light.position - Vec3::splat(1e3))
        .with_interval(0.0, 1.0)
        .culling(true);
    assert_eq!(c.blocks(&far), None);
    let both = Ray::new(Vec3::ZERO, light.position).with_interval(0.0, 1.0);
    assert_eq!(c.blocks(&both), None);
    let nan = Ray::new(Vec3::NAN, light.position).culling(true);
    assert_eq!(c.blocks(&nan), None);
}

proptest! {
    #![proptest_config(ProptestConfig {
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::Direct(concat!(env!("CARGO_TARGET_TMPDIR"), "/proptest-regressions/tests-casters.txt")),
        )),
        ..ProptestConfig::with_cases(4000)
    })]

    /// A light a tiny height (down to `1e-9` of the scene) off a triangle's plane, and a shadow
    /// ray toward it through a point of the triangle from beyond it: if the triangle is left out,
    /// the test culls it.
    #[test]
    fn a_triangle_left_out_is_culled(
        v in prop::array::uniform9(-1.0f32..1.0),
        b in prop::array::uniform2(0.0f32..1.0),
        height in -9.0f32..0.0,
        side in prop::bool::ANY,
        along in prop::array::uniform2(-3.0f32..3.0),
        beyond in 1.01f32..4.0,
        scale in prop::sample::select(vec![1e-3f32, 1.0, 1e3]),
    ) {
        let p = |i: usize| Vec3::new(v[i], v[i + 1], v[i + 2]) * scale;
        let tri = Triangle::new(p(0), p(3), p(6));
        let n = tri.normal().normalize_or_zero();
        prop_assume!(n != Vec3::ZERO);
        let (u, w) = if b[0] + b[1] > 1.0 { (1.0 - b[0], 1.0 - b[1]) } else { (b[0], b[1]) };
        let through = tri.point([1.0 - u - w, u, w]);
        // The light off the plane by `10^height` of the scale, on either side, moved along it.
        let e1 = (tri.v[1] - tri.v[0]).normalize_or_zero();
        let e2 = n.cross(e1);
        let h = 10f32.powf(height) * scale * if side { 1.0 } else { -1.0 };
        let light_at = through + n * h + (e1 * along[0] + e2 * along[1]) * scale;
        let light = Light::point(light_at, Vec3::ONE);
        let origins = Aabb::new(Vec3::splat(-6.0 * scale), Vec3::splat(6.0 * scale));
        let origin = light_at + (through - light_at) * beyond;
        prop_assume!(origins.contains(origin) && origins.contains(light_at));
        let casting = Casting::new(&light, &origins).unwrap();
        let ray = Ray::new(origin, light_at - origin).with_interval(0.0, 1.0).culling(true);
        if !casting.can_block(&tri) {
            prop_assert!(ShearedRay::new(&ray).intersect(&tri, 0).is_none());
        }
    }
}

/// Scenes with one light and several, hard and soft shadows: the same pixels with casters and
/// without.
#[test]
fn renders_are_the_same_with_and_without_casters() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../golden");
    let small = Overrides {
        width: Some(96),
        height: Some(72),
        ..Overrides::default()
    };
    for name in [
        "bunny.toml",
        "soft_shadows.toml",
        "shadows.toml",
        "cornell.toml",
        "motion_translate.toml",
        "motion_mixed.toml",
    ] {
        let built = build::load(Some(&root.join(name)), &small).unwrap();
        let image = |casters: bool| {
            let b = Built {
                casters,
                ..built.clone()
            };
            let accels = Accels::build(&b, true).unwrap();
            assert_eq!(accels.casters.is_empty(), !casters, "{name}");
            let scene = accels.scene(&b).unwrap();
            render::render(&scene, &render::Options::default())
                .unwrap()
                .0
        };
        assert_eq!(image(true), image(false), "{name}");
    }
}
