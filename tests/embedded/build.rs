//! Generates the firmware's scene data from the golden scene files, through the harness's own
//! loader, so that nothing is written by hand: every triangle, material, light and setting as a
//! `static` of exact `f32` bits, the camera as the arguments the harness built it from (the device
//! builds it again, and must get the same bits), and the grid storage each scene needs.
//!
//! Scenes whose effect is compiled out (a lens without `dof`, motion without `motion`, the path
//! tracer without `path`) are left out.

use fuji_harness::accel::Accels;
use fuji_harness::build::{Built, Overrides, Source};
use fuji_kernel::Vec3;
use fuji_kernel::camera::Camera;
use fuji_kernel::grid::{GridParams, GridPlan};
use fuji_kernel::integrator::Integrator;
use fuji_kernel::light::DiscSampling;
use fuji_kernel::material::Caustics;
use fuji_kernel::motion::STORED;
use fuji_kernel::triangle::Triangle;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Image side in pixels.
pub const SIDE: u32 = 32;

fn f(v: f32) -> String {
    format!("f32::from_bits({:#010x})", v.to_bits())
}

fn v3(v: Vec3) -> String {
    format!("Vec3::new({}, {}, {})", f(v.x), f(v.y), f(v.z))
}

fn tri(t: &Triangle) -> String {
    format!(
        "Triangle::new({}, {}, {})",
        v3(t.v[0]),
        v3(t.v[1]),
        v3(t.v[2])
    )
}

fn list<T>(items: &[T], each: impl Fn(&T) -> String) -> String {
    let mut s = String::from("&[\n");
    for i in items {
        let _ = writeln!(s, "    {},", each(i));
    }
    s.push(']');
    s
}

fn grid_params(g: &GridParams) -> String {
    format!(
        "GridParams {{ density: {}, nested_density: {}, max_leaf: {}, max_depth: {}, max_root_resolution: {}, max_nested_resolution: {}, reach: {} }}",
        f(g.density),
        f(g.nested_density),
        g.max_leaf,
        g.max_depth,
        g.max_root_resolution,
        g.max_nested_resolution,
        f(g.reach)
    )
}

/// The storage a grid over `p` needs: (scratch, levels, cells, refs).
fn grid_needs<P: fuji_kernel::primitives::Listing + ?Sized>(
    p: &P,
    params: &GridParams,
) -> [usize; 4] {
    let mut scratch = 0;
    let (_, sizes) = GridPlan::sized(p, params, |n| {
        scratch = n;
        vec![0u32; n]
    })
    .expect("a grid count");
    [scratch, sizes.levels, sizes.cells, sizes.refs]
}

/// The camera arguments of `name`'s file, checked to give the harness's camera.
fn camera_args(src: &Source, built: &Built) -> String {
    let file = src.parse().expect("a golden scene parses");
    let c = &file.camera;
    let p = |a: [f32; 3]| Vec3::from_array(a);
    let (position, look_at, up) = (p(c.position.0), p(c.look_at.0), p(c.up.0));
    let fov = c.fov.get_ref().0;
    let shutter = [c.shutter.get_ref()[0].0, c.shutter.get_ref()[1].0];
    let focal = c
        .focal_distance
        .as_ref()
        .map_or_else(|| (look_at - position).length(), |d| d.get_ref().0);
    let radius = c.lens_radius.0;
    let again = Camera::look_at(position, look_at, up, fov, SIDE, SIDE, shutter)
        .and_then(|cam| cam.with_lens(radius, focal))
        .expect("the harness's camera");
    assert_eq!(
        again, built.camera,
        "the camera arguments rebuild the harness's camera"
    );
    format!(
        "CameraArgs {{ position: {}, look_at: {}, up: {}, fov: {}, shutter: [{}, {}], lens_radius: {}, focal_distance: {} }}",
        v3(position),
        v3(look_at),
        v3(up),
        f(fov),
        f(shutter[0]),
        f(shutter[1]),
        f(radius),
        f(focal)
    )
}

fn settings(b: &Built) -> String {
    let s = &b.settings;
    let integrator = match s.integrator {
        Integrator::Whitted => "Integrator::Whitted".to_string(),
        Integrator::Path(p) => format!(
            "Integrator::Path(PathSettings {{ diffuse_bounces: {}, max_bounces: {} }})",
            p.diffuse_bounces, p.max_bounces
        ),
    };
    let disc = match s.disc_sampling {
        DiscSampling::Table => "DiscSampling::Table",
        DiscSampling::Random => "DiscSampling::Random",
    };
    format!(
        "Settings {{ width: {}, height: {}, spp: {}, seed: {}, max_depth: {}, background: {}, disc_sampling: {disc}, disc_jitter: {}, motion_stages: Stages {{ whole: {}, at_time: {} }}, integrator: {integrator}, lens_samples: {}, time_samples: {} }}",
        s.width,
        s.height,
        s.spp,
        s.seed,
        s.max_depth,
        v3(s.background),
        f(s.disc_jitter),
        s.motion_stages.whole,
        s.motion_stages.at_time,
        s.lens_samples,
        s.time_samples
    )
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("OUT_DIR"));
    std::fs::copy("memory.x", out.join("memory.x")).expect("memory.x");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=build.rs");
    let feature = |name: &str| std::env::var_os(format!("CARGO_FEATURE_{name}")).is_some();

    let overrides = Overrides {
        width: Some(SIDE),
        height: Some(SIDE),
        ..Overrides::default()
    };
    let mut code = String::new();
    let mut needs = [[0usize; 4]; 2];
    let mut names = Vec::new();
    println!("cargo:rerun-if-changed=scenes.txt");
    let listed = std::fs::read_to_string("scenes.txt").expect("scenes.txt");
    let scenes = listed
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'));
    for name in scenes {
        let path = root.join(format!("golden/{name}.toml"));
        println!("cargo:rerun-if-changed={}", path.display());
        let src = Source::read(&path).expect("a golden scene");
        // The device walks its moving triangles in world-space grids, with their keys stored.
        let built = src
            .build(&overrides)
            .and_then(|b| b.without_rest_poses())
            .expect("a golden scene builds");
        assert!(
            built.photons.count == 0,
            "{name}: the firmware traces no photon maps yet"
        );
        let lens = built.camera.has_lens();
        let moving = !built.motion.triangles.is_empty();
        let path_traced = built.settings.integrator != Integrator::Whitted;
        if (lens && !feature("DOF"))
            || (moving && !feature("MOTION"))
            || (path_traced && !feature("PATH"))
        {
            continue;
        }
        // The harness's accelerators must build: the device builds the same ones.
        Accels::build(&built, true).expect("the harness's grids");
        let s = grid_needs(built.triangles.as_slice(), &built.grid);
        let motion = built.motion.motion().expect("valid motion");
        let m = if motion.is_empty() {
            [0; 4]
        } else {
            grid_needs(&motion, &built.grid)
        };
        for k in 0..4 {
            needs[0][k] = needs[0][k].max(s[k]);
            needs[1][k] = needs[1][k].max(m[k]);
        }
        let upper = name.to_uppercase();
        let mut mp = built.motion.clone();
        mp.keys.clear();
        for (m, i) in mp.triangles.iter_mut().zip(0u32..) {
            let first = mp.keys.len() as u32;
            mp.keys
                .extend((0..m.keys as usize).filter_map(|k| motion.key(i, k)));
            m.first_key = first;
            m.rest = STORED;
        }
        let caustics = |c: Caustics| match c {
            Caustics::None => "Caustics::None",
            Caustics::Normal => "Caustics::Normal",
            Caustics::Refracted => "Caustics::Refracted",
        };
        let _ = writeln!(
            code,
            "static {upper}_TRIANGLES: &[Triangle] = {};",
            list(&built.triangles, tri)
        );
        let _ = writeln!(
            code,
            "static {upper}_SHADING: &[Shading] = {};",
            list(&built.shading, |s| format!(
                "Shading {{ normals: [{}, {}, {}], smooth: {}, material: {} }}",
                v3(s.normals[0]),
                v3(s.normals[1]),
                v3(s.normals[2]),
                s.smooth,
                s.material
            ))
        );
        let _ = writeln!(
            code,
            "static {upper}_MATERIALS: &[Material] = {};",
            list(&built.materials, |m| format!(
                "Material {{ diffuse: {}, mirror: {}, gloss: {}, transmission: {}, ior: {}, schlick: {}, caustics: {} }}",
                v3(m.diffuse),
                v3(m.mirror),
                f(m.gloss),
                v3(m.transmission),
                f(m.ior),
                m.schlick,
                caustics(m.caustics)
            ))
        );
        let _ = writeln!(
            code,
            "static {upper}_LIGHTS: &[Light] = {};",
            list(&built.lights, |l| format!(
                "Light {{ position: {}, intensity: {}, radius: {}, shadow_rays: {} }}",
                v3(l.position),
                v3(l.intensity),
                f(l.radius),
                l.shadow_rays
            ))
        );
        let motion_fields = if feature("MOTION") {
            let _ = writeln!(
                code,
                "static {upper}_MB: &[MotionTriangle] = {};",
                list(&mp.triangles, |t| format!(
                    "MotionTriangle {{ first_key: {}, keys: {}, rest: STORED, first_normal: {}, first_span: {}, spans: {}, bound: Sphere {{ centre: {}, radius: {} }}, material: {}, smooth: {} }}",
                    t.first_key,
                    t.keys,
                    t.first_normal,
                    t.first_span,
                    t.spans,
                    v3(t.bound.centre),
                    f(t.bound.radius),
                    t.material,
                    t.smooth
                ))
            );
            let _ = writeln!(
                code,
                "static {upper}_KEYS: &[Triangle] = {};",
                list(&mp.keys, tri)
            );
            let _ = writeln!(
                code,
                "static {upper}_NORMALS: &[[Vec3; 3]] = {};",
                list(&mp.normals, |n| format!(
                    "[{}, {}, {}]",
                    v3(n[0]),
                    v3(n[1]),
                    v3(n[2])
                ))
            );
            let _ = writeln!(
                code,
                "static {upper}_SPANS: &[Span] = {};",
                list(&mp.spans, |s| format!(
                    "Span {{ centre: [{}, {}], radius: [{}, {}], pad: {} }}",
                    v3(s.centre[0]),
                    v3(s.centre[1]),
                    f(s.radius[0]),
                    f(s.radius[1]),
                    f(s.pad)
                ))
            );
            format!(
                "motion: MotionData {{ triangles: {upper}_MB, keys: {upper}_KEYS, normals: {upper}_NORMALS, spans: {upper}_SPANS }},"
            )
        } else {
            String::new()
        };
        let _ = writeln!(
            code,
            "static {upper}: SceneData = SceneData {{ name: {name:?}, triangles: {upper}_TRIANGLES, shading: {upper}_SHADING, materials: {upper}_MATERIALS, lights: {upper}_LIGHTS, camera: {}, settings: {}, grid: {}, {motion_fields} }};\n",
            camera_args(&src, &built),
            settings(&built),
            grid_params(&built.grid)
        );
        names.push(upper);
    }
    let _ = writeln!(
        code,
        "/// Every scene this build renders, in order.\npub static SCENES: &[&SceneData] = &[{}];",
        names
            .iter()
            .map(|n| format!("&{n}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let [[ss, sl, sc, sr], [ms, ml, mc, mr]] = needs;
    let _ = writeln!(
        code,
        "/// Grid storage for the largest scene: scratch, levels, cells, references (static, then moving).\npub const STATIC_GRID: [usize; 4] = [{}, {}, {}, {}];\npub const MOTION_GRID: [usize; 4] = [{}, {}, {}, {}];",
        ss.max(1),
        sl.max(1),
        sc.max(1),
        sr.max(1),
        ms.max(1),
        ml.max(1),
        mc.max(1),
        mr.max(1)
    );
    std::fs::write(out.join("scenes.rs"), code).expect("scenes.rs");
}
