//! Motion blur end to end: scene keys, the limit cases that must equal a static render bit for
//! bit, and the scene errors.

use fuji_harness::accel::{Accels, BuiltGrid};
use fuji_harness::build::{self, Built, MotionParts, Overrides, Source};
use fuji_harness::render::{self, Frame, Options};
use fuji_kernel::Vec3;
use fuji_kernel::grid::{Cell, GridLevel, GridSizes};
use fuji_kernel::motion::Frame as MotionFrame;
use fuji_kernel::motion::spans_for;
use std::path::{Path, PathBuf};

fn golden(name: &str) -> Source {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../golden/{name}.toml"));
    Source::read(&path).unwrap()
}

fn with_text(src: &Source, text: String) -> Source {
    Source {
        text,
        ..src.clone()
    }
}

/// A small render keeps these tests quick.
const SMALL: Overrides = Overrides {
    width: Some(48),
    height: Some(32),
    spp: Some(4),
    seed: None,
    grid_density: None,
    motion_stages: None,
};

fn build(src: &Source) -> fuji_harness::Result<Built> {
    build::build(&src.parse()?, src, &SMALL)
}

fn render_built(built: &Built, threads: Option<usize>) -> Frame {
    let accels = Accels::build(built, true).unwrap();
    let scene = accels.scene(built).unwrap();
    let options = Options {
        threads,
        ..Options::default()
    };
    render::render(&scene, &options).unwrap().0
}

fn bits(frame: &Frame) -> Vec<u32> {
    frame.rgb.iter().map(|v| v.to_bits()).collect()
}

/// The scene with its shutter line replaced by `[t, t]`.
fn frozen_at(src: &Source, t: f32) -> Source {
    let line = src
        .text
        .lines()
        .find(|l| l.starts_with("shutter ="))
        .expect("the golden motion scenes give their shutter")
        .to_string();
    with_text(
        src,
        src.text
            .replace(&line, &format!("shutter = [{t:?}, {t:?}]")),
    )
}

const MOTION_SCENES: [&str; 4] = [
    "motion_translate",
    "motion_spin",
    "motion_deform",
    "motion_mixed",
];

/// A shutter of zero length renders the frame at that instant: bit for bit the static scene of
/// every MB triangle built at that time (at the frame's ends, at a key and between keys).
#[test]
fn zero_length_shutter_is_the_static_pose() {
    for name in MOTION_SCENES {
        let src = golden(name);
        let mut frames = Vec::new();
        // Between keys, and at the frame's end (a key).
        for t in [0.3f32, 1.0] {
            let moving = build(&frozen_at(&src, t)).unwrap();
            assert!(!moving.motion.triangles.is_empty(), "{name}");
            let posed = moving.posed(t).unwrap();
            assert!(posed.motion.triangles.is_empty());
            let (a, b) = (render_built(&moving, None), render_built(&posed, None));
            assert!(
                bits(&a) == bits(&b),
                "{name} at {t}: the zero-length shutter differs from the static pose"
            );
            frames.push(bits(&a));
        }
        // And the frozen frames do differ over time: the test sees motion.
        assert!(frames[0] != frames[1], "{name} does not move");
    }
}

/// Equal keys are no motion. The scene loader stores such an object as a static one; and the
/// kernel's MB path, fed equal keys anyway, renders the very same bits.
#[test]
fn equal_keys_render_as_the_static_object() {
    let src = golden("motion_translate");
    let line = "    { scale = 0.35, translate = [0.6, 0.35, 0.5] },";
    assert!(src.text.contains(line));
    let still = with_text(
        &src,
        src.text
            .replace(line, "    { scale = 0.35, translate = [-1.2, 0.35, 0.5] },"),
    );
    let static_text = src.text.replace(
        "motion = { transforms = [\n    { scale = 0.35, translate = [-1.2, 0.35, 0.5] },\n    { scale = 0.35, translate = [0.6, 0.35, 0.5] },\n] }",
        "transform = { scale = 0.35, translate = [-1.2, 0.35, 0.5] }",
    );
    assert!(static_text != src.text);
    let still = build(&still).unwrap();
    let fixed = build(&with_text(&src, static_text)).unwrap();
    assert!(still.motion.triangles.is_empty(), "equal keys stay static");
    assert_eq!(still.triangles, fixed.triangles);
    let reference = bits(&render_built(&fixed, None));
    assert!(bits(&render_built(&still, None)) == reference);

    // Move the ball's triangles (the last 1,280 before the blue ball's) into MB triangles with
    // three equal keys each, at the same scene indices: the MB path must change no bit.
    let mut forced = fixed.clone();
    let first = 2; // the floor's two triangles come first
    let ball = 1280;
    let tail_t = forced.triangles.split_off(first + ball);
    let tail_s = forced.shading.split_off(first + ball);
    let ball_t = forced.triangles.split_off(first);
    let ball_s = forced.shading.split_off(first);
    // Keep indices: the static blue ball goes before the MB ball, as the loader orders them.
    forced.triangles.extend(tail_t);
    forced.shading.extend(tail_s);
    let mut parts = MotionParts::default();
    for (tri, sh) in ball_t.iter().zip(&ball_s) {
        parts
            .push(
                &[*tri; 3],
                &[sh.normals; 3],
                spans_for(&[*tri; 3]),
                sh.material,
                sh.smooth,
            )
            .unwrap();
    }
    forced.motion = parts;
    // The reference with the same order: the blue ball, then the red ball, all static.
    let mut reordered = forced.posed(0.37).unwrap();
    assert_eq!(reordered.triangles.len(), fixed.triangles.len());
    reordered.settings = fixed.settings;
    let expected = bits(&render_built(&reordered, None));
    assert!(bits(&render_built(&forced, None)) == expected);
    assert!(forced.posed(0.9).unwrap().triangles == reordered.triangles);
}

/// Motion blur changes nothing about determinism: 1 and 3 threads give the same bits.
#[test]
fn motion_renders_do_not_depend_on_threads() {
    let built = build(&golden("motion_mixed")).unwrap();
    assert!(bits(&render_built(&built, Some(1))) == bits(&render_built(&built, Some(3))));
}

/// A scene without motion reserves nothing for it and tests no MB triangle.
/// `[grid] time_slabs` changes no bit: one grid over the whole frame, a few slabs, the count
/// the motion asks for and the most; and the slabs' grids are the same bytes whatever the
/// thread count that builds them.
#[test]
fn time_slabs_change_no_bit() {
    let src = golden("motion_translate");
    let with_slabs = |slabs: &str| {
        let text = format!(
            "[grid]\ntime_slabs = {slabs}\nrest_poses = false\n\n{}",
            src.text
        );
        build(&with_text(&src, text)).unwrap()
    };
    let auto = with_slabs("\"auto\"");
    let reference = bits(&render_built(&auto, Some(2)));
    let accels = Accels::build(&auto, true).unwrap();
    let slabs = accels.motion_grid.as_ref().unwrap().slabs();
    assert!(slabs > 1, "the golden's motion asks for slabs: {slabs}");
    for n in ["1", "3", "64"] {
        assert_eq!(
            bits(&render_built(&with_slabs(n), Some(2))),
            reference,
            "{n} slabs"
        );
    }
    let storage = |threads| built_on(threads, &auto, |a| a.motion_grid.as_ref());
    assert!(storage(1) == storage(3));
}

/// A grid's storage (levels, cells, references, parts' ends) and the frames of the rest poses.
type Storage = (
    Vec<GridLevel>,
    Vec<Cell>,
    Vec<u32>,
    Vec<GridSizes>,
    Vec<MotionFrame>,
);

/// The storage of the grid `pick` takes from `built`'s accelerators built on `threads` threads,
/// and the frames of their rest poses.
fn built_on(
    threads: usize,
    built: &Built,
    pick: impl Fn(&Accels) -> Option<&BuiltGrid> + Send + Sync,
) -> Storage {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let accels = Accels::build(built, true).unwrap();
        let (l, c, r, e) = pick(&accels).unwrap().storage();
        (
            l.to_vec(),
            c.to_vec(),
            r.to_vec(),
            e.to_vec(),
            accels.frames.clone(),
        )
    })
}

/// `[grid] rest_poses` changes no bit on any moving golden: objects keyed by whole transforms
/// are walked in their rest pose (the translated ball, the spinning propeller, the ball on its
/// arc), the twisting mesh in the rest poses of its parts; and the rest poses' grids, and the
/// parts themselves, are the same bytes whatever the thread count that builds them.
#[test]
fn rest_poses_change_no_bit() {
    for (name, framed) in [
        ("motion_translate", true),
        ("motion_spin", true),
        ("motion_mixed", true),
        ("motion_deform", true),
    ] {
        let src = golden(name);
        let with = |on: bool| {
            let text = format!("[grid]\nrest_poses = {on}\n\n{}", src.text);
            build(&with_text(&src, text)).unwrap()
        };
        let (on, off) = (with(true), with(false));
        assert_eq!(
            !Accels::build(&on, true).unwrap().frames.is_empty(),
            framed,
            "{name}"
        );
        let image = bits(&render_built(&off, Some(2)));
        assert!(bits(&render_built(&on, Some(2))) == image, "{name}");
        // Settled again without rest poses, the framed triangles get back the spans they gave up.
        let again = on.without_rest_poses().unwrap();
        assert!(bits(&render_built(&again, Some(2))) == image, "{name}");
        let spans = |b: &Built| -> Vec<Vec<u8>> {
            (0..b.motion.triangles.len())
                .map(|i| {
                    let m = b.motion.triangles[i];
                    let n = (m.keys as usize - 1) * m.spans as usize;
                    let own = &b.motion.spans[m.first_span as usize..][..n];
                    format!("{:?} {:?}", m.bound, own).into_bytes()
                })
                .collect()
        };
        assert!(spans(&again) == spans(&off), "{name}");
    }
    let built = build(&golden("motion_mixed")).unwrap();
    let storage = |threads| built_on(threads, &built, |a| a.rest_pose_grids.as_ref());
    assert!(storage(1) == storage(3));
    // The parts are found on all threads when the scene is loaded.
    let deform = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let built = pool.install(|| build(&golden("motion_deform")).unwrap());
        let m = &built.motion;
        let parts = (
            m.frames.clone(),
            m.members.clone(),
            m.rest.clone(),
            m.affine.clone(),
        );
        let grids = [
            built_on(threads, &built, |a| a.rest_pose_grids.as_ref()),
            built_on(threads, &built, |a| a.frame_grid.as_ref()),
            built_on(threads, &built, |a| a.motion_grid.as_ref()),
        ];
        (parts, grids)
    };
    assert!(deform(1) == deform(3));
}

/// An object moved by whole transforms stores no keys: its MB triangles are its rest pose under
/// the key transforms, whose keys are, bit for bit, the object placed still by each key's
/// transform; it stores spans only when it is not walked in its rest pose, and key normals
/// because it is smooth.
#[test]
fn posed_objects_store_no_keys() {
    let keys = [
        "{ scale = 0.5, rotate = [10.0, 0.0, 0.0], translate = [-0.3, 0.1, 0.0] }",
        "{ scale = [0.6, 0.5, 0.7], rotate = [0.0, 40.0, -5.0], translate = [0.0, 0.2, 0.1] }",
        "{ scale = 0.5, rotate = [0.0, 80.0, 0.0], translate = [0.3, 0.1, 0.0] }",
    ];
    let scene = |object: &str, rest_poses: bool| {
        format!(
            "[grid]\nrest_poses = {rest_poses}\n\n[camera]\nposition = [0.0, 0.5, 4.0]\n\
             look_at = [0.0, 0.0, 0.0]\n\n[[objects]]\nshape = \"icosphere\"\n\
             subdivisions = 2\n{object}\n"
        )
    };
    let src = golden("motion_translate");
    let moving = format!("motion = {{ transforms = [ {} ] }}", keys.join(", "));
    let bits = |t: fuji_kernel::triangle::Triangle| t.v.map(|v| v.to_array().map(f32::to_bits));
    for rest_poses in [true, false] {
        let built = build(&with_text(&src, scene(&moving, rest_poses))).unwrap();
        let m = &built.motion;
        assert!(m.keys.is_empty() && m.poses.len() == keys.len());
        assert_eq!(m.normals.len(), m.triangles.len() * keys.len());
        assert_eq!(m.frames.len(), usize::from(rest_poses));
        assert_eq!(m.spans.is_empty(), rest_poses);
        let motion = m.motion().unwrap();
        for (k, key) in keys.iter().enumerate() {
            let text = scene(&format!("transform = {key}"), rest_poses);
            let placed = build(&with_text(&src, text)).unwrap();
            assert_eq!(placed.triangles.len(), motion.len());
            for (i, t) in placed.triangles.iter().enumerate() {
                assert_eq!(bits(motion.key(i as u32, k).unwrap()), bits(*t), "key {k}");
            }
        }
    }
}

/// A deforming mesh stores each vertex's keys once, shared by the corners that are that vertex
/// bit for bit, and renders as the same meshes with their keys stored per triangle, with and
/// without rest poses, in fewer bytes: a smooth OBJ mesh, then a flat cube whose vertices hold
/// no normals, then a smooth icosphere whose normals come after the cube's vertices.
#[test]
fn deforming_meshes_share_their_vertex_keys() {
    use fuji_kernel::motion::{INDEXED, STORED};
    use fuji_kernel::scene::Shading;
    use fuji_kernel::triangle::Triangle;
    let more = "\n[[objects]]\nshape = \"cube\"\ntransform = { scale = 0.3, translate = [1.5, -1.0, -4.0] }\n\
                motion = { twist = [0.0, 30.0, 90.0] }\n\n[[objects]]\nshape = \"icosphere\"\n\
                subdivisions = 2\ntransform = { scale = 0.3, translate = [3.2, -1.2, -4.3] }\n\
                motion = { twist = [-20.0, 0.0, 40.0] }\n";
    for rest_poses in [true, false] {
        let src = golden("motion_deform");
        let text = format!("[grid]\nrest_poses = {rest_poses}\n\n{}{more}", src.text);
        let welded = build(&with_text(&src, text)).unwrap();
        let m = &welded.motion;
        let n = m.triangles[0].keys as usize;
        assert!(m.keys.is_empty() && m.normals.is_empty());
        assert!(
            m.triangles
                .iter()
                .all(|t| t.rest == INDEXED && t.keys as usize == n)
        );
        assert_eq!(m.corners.len(), m.triangles.len());
        assert_eq!(m.deforming.len(), 3);
        // Suzanne's 968 triangles share at most its 507 vertices.
        let (first, count) = m.deforming[0];
        assert_eq!((first, count), (0, 968));
        let most = m.corners[..968].iter().flatten().max().unwrap();
        assert!(*most as usize <= 506 * n, "{most}");
        assert_eq!(m.vertex_normals.len(), m.vertices.len());
        let motion = m.motion().unwrap();
        for i in 0..m.triangles.len() {
            let keys: Vec<Triangle> = m.keys_of(i).collect();
            assert_eq!(keys.len(), n);
            for (k, key) in keys.iter().enumerate() {
                assert_eq!(Some(*key), motion.key(i as u32, k));
            }
        }
        // The same keys and normals, per triangle, object by object.
        let mut parts = MotionParts::default();
        for &(first, count) in &m.deforming {
            let ids = first as usize..(first + count) as usize;
            let soup: Vec<(Vec<Triangle>, Vec<Shading>)> = (0..n)
                .map(|k| {
                    ids.clone()
                        .map(|i| {
                            let (t, c) = (m.triangles[i], m.corners[i]);
                            let at = |all: &[Vec3], v: usize| all[c[v] as usize + k];
                            let tri = Triangle {
                                v: [0, 1, 2].map(|v| at(&m.vertices, v)),
                            };
                            let normals = [0, 1, 2].map(|v| at(&m.vertex_normals, v));
                            let shading = Shading {
                                normals: if t.smooth { normals } else { [Vec3::ZERO; 3] },
                                smooth: t.smooth,
                                material: t.material,
                            };
                            (tri, shading)
                        })
                        .unzip()
                })
                .collect();
            let keys: Vec<(&[Triangle], &[Shading])> = soup
                .iter()
                .map(|(t, s)| (t.as_slice(), s.as_slice()))
                .collect();
            let spans: Vec<u32> = ids
                .map(|i| spans_for(&m.keys_of(i).collect::<Vec<_>>()))
                .collect();
            parts.push_object(&keys, &spans, None, false).unwrap();
        }
        assert!(parts.triangles.iter().all(|t| t.rest == STORED));
        let reach = welded.reach().unwrap();
        let budget = fuji_harness::memory::Budget::new(welded.max_build_bytes);
        parts.settle(rest_poses, reach, budget).unwrap();
        assert_eq!(parts.frames.is_empty(), !rest_poses);
        assert!(parts.bytes_held() > m.bytes_held());
        let stored_keys = size_of_val(&parts.keys[..]) + size_of_val(&parts.normals[..]);
        let shared_keys = size_of_val(&m.corners[..])
            + size_of_val(&m.vertices[..])
            + size_of_val(&m.vertex_normals[..]);
        assert!(stored_keys > 3 * shared_keys, "{stored_keys} {shared_keys}");
        let stored = Built {
            motion: parts,
            ..welded.clone()
        };
        assert!(bits(&render_built(&stored, Some(2))) == bits(&render_built(&welded, Some(2))));
    }
}

#[test]
fn static_scenes_pay_nothing_for_motion() {
    let built = build(&golden("shadows")).unwrap();
    let accels = Accels::build(&built, true).unwrap();
    assert!(built.motion.triangles.is_empty() && built.motion.keys.is_empty());
    assert!(accels.motion_grid.is_none());
    let scene = accels.scene(&built).unwrap();
    assert_eq!(scene.motion().bytes(), 0);
    let (_, stats) = render::render(&scene, &Options::default()).unwrap();
    assert_eq!(stats.motion, Default::default());
    // Nor any refraction ray without glass; the glass golden does cast them.
    assert_eq!(stats.refraction, 0);
    let glass = build(&golden("glass")).unwrap();
    let accels_g = Accels::build(&glass, true).unwrap();
    let (_, g) = render::render(&accels_g.scene(&glass).unwrap(), &Options::default()).unwrap();
    assert!(g.refraction > 0 && g.motion == Default::default());
    // A moving scene counts its tests. In the world-space grid every stage rejects some; walked
    // in its rest pose, the ball is only tested where rays pass near it at their time, and
    // without spheres.
    let src = golden("motion_translate");
    for rest_poses in [false, true] {
        let text = format!("[grid]\nrest_poses = {rest_poses}\n\n{}", src.text);
        let built = build(&with_text(&src, text)).unwrap();
        let accels = Accels::build(&built, true).unwrap();
        assert_eq!(accels.frames.len(), usize::from(rest_poses));
        let scene = accels.scene(&built).unwrap();
        let (_, stats) = render::render(&scene, &Options::default()).unwrap();
        let m = stats.motion;
        assert!(m.tests > 0 && m.missed > 0 && m.hits() > 0);
        assert_eq!(m.rejected_whole > 0, !rest_poses, "{m:?}");
        assert_eq!(m.rejected_at_time > 0, !rest_poses, "{m:?}");
        assert_eq!(
            m.rejected_whole + m.rejected_at_time + m.missed + m.hits(),
            m.tests
        );
    }
}

fn scratch_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn obj(z: f32) -> String {
    format!(
        "v 0 0 {z}\nv 1 0 {z}\nv 1 1 {z}\nv 0 1 {}\nf 1 2 3\nf 1 3 4\n",
        z * 2.0
    )
}

fn scene_with(dir: &Path, object: &str) -> Source {
    let text = format!(
        "[camera]\nposition = [0.5, 0.5, 5.0]\nlook_at = [0.5, 0.5, 0.0]\n\n[[objects]]\n{object}\n"
    );
    Source {
        path: dir.join("scene.toml"),
        dir: dir.to_path_buf(),
        text,
    }
}

/// Per-vertex keys from OBJ files of the same faces.
#[test]
fn obj_keys_give_per_vertex_motion() {
    let dir = scratch_dir("obj_keys");
    for (k, z) in [0.0f32, 0.5, 1.0].iter().enumerate() {
        std::fs::write(dir.join(format!("k{k}.obj")), obj(*z)).unwrap();
    }
    std::fs::write(
        dir.join("other.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    let src = scene_with(
        &dir,
        "shape = \"mesh\"\nmotion = { meshes = [\"k0.obj\", \"k1.obj\", \"k2.obj\"] }",
    );
    let built = build(&src).unwrap();
    assert_eq!(built.motion.triangles.len(), 2);
    assert!(built.triangles.is_empty());
    let motion = built.motion.motion().unwrap();
    // Vertex 4 (the fourth of face 2) moves twice as far as the others.
    let at = |t: f32| motion.triangle_at(1, t).unwrap();
    assert_eq!(at(0.0).v[2], Vec3::new(0.0, 1.0, 0.0));
    assert!((at(1.0).v[2] - Vec3::new(0.0, 1.0, 2.0)).length() < 1e-6);
    assert!((at(0.5).v[1] - Vec3::new(1.0, 1.0, 0.5)).length() < 1e-6);

    let src = scene_with(
        &dir,
        "shape = \"mesh\"\nmotion = { meshes = [\"k0.obj\", \"other.obj\"] }",
    );
    let err = build(&src).unwrap_err().to_string();
    assert!(err.contains("same triangles"), "{err}");
}

/// Motion errors name the line and column of the value at fault.
#[test]
fn motion_errors_say_where() {
    let dir = scratch_dir("motion_errors");
    let cases = [
        (
            "shape = \"cube\"\nmotion = { twist = [10.0] }",
            "from 2 to 256 keys",
            "7:20",
        ),
        (
            "shape = \"cube\"\nmotion = { twist = [0, 1], transforms = [{}, {}] }",
            "exactly one of",
            "7:10",
        ),
        (
            "shape = \"cube\"\ntransform = { scale = 2.0 }\nmotion = { transforms = [{}, {}] }",
            "takes its transform from its keys",
            "7:13",
        ),
        (
            "shape = \"cube\"\nmotion = { meshes = [\"a.obj\", \"b.obj\"] }",
            "belongs to meshes without `path`",
            "7:21",
        ),
        (
            "shape = \"cube\"\nmotion = { spin = [1, 2] }",
            "unknown field",
            "7:12",
        ),
    ];
    for (object, message, at) in cases {
        let err = build(&scene_with(&dir, object)).unwrap_err().to_string();
        assert!(err.contains(message), "{object}: {err}");
        assert!(err.contains(&format!("scene.toml:{at}")), "{object}: {err}");
    }
}
