//! End-to-end checks of the `fuji` binary: bad input gets a clear error and a non-zero exit,
//! never a panic; thread count never changes a byte; the subcommands do what they say.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn fuji(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fuji"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("the fuji binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const CAMERA: &str = "[camera]\nposition = [0, 0, 5]\nlook_at = [0, 0, 0]\n";

/// A scene of `body` (after a valid camera unless `body` has its own) in a fresh folder.
fn scene(body: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.toml");
    std::fs::write(&path, body).unwrap();
    (dir, path)
}

/// Renders `body` and asserts a failure whose message contains every one of `needles`.
#[track_caller]
fn assert_refused(body: &str, needles: &[&str]) {
    let (dir, _) = scene(body);
    let out = fuji(
        dir.path(),
        &["render", "scene.toml", "--width", "8", "--height", "8"],
    );
    let err = stderr(&out);
    assert_eq!(
        out.status.code(),
        Some(1),
        "expected exit 1 for:\n{body}\nstderr: {err}"
    );
    assert!(!err.contains("panicked"), "panic for:\n{body}\n{err}");
    for n in needles {
        assert!(err.contains(n), "stderr lacks {n:?}:\n{err}");
    }
    assert!(
        !dir.path().join("fuji.png").exists(),
        "an image was written"
    );
}

#[test]
fn unknown_field_names_line_and_column() {
    assert_refused(
        &format!("{CAMERA}fov = 40\ncolour = 3\n"),
        &["scene.toml:5:1", "unknown field `colour`"],
    );
    assert_refused(
        &format!("{CAMERA}[[objects]]\nshape = \"cube\"\nsize = 2\n"),
        &["scene.toml:6:1", "unknown field `size`"],
    );
    assert_refused(
        &format!("{CAMERA}[[objects]]\nshape = \"cone\"\n"),
        &["scene.toml:5:9", "unknown variant `cone`"],
    );
}

#[test]
fn wrong_types() {
    assert_refused(
        &format!("{CAMERA}[render]\nwidth = \"wide\"\n"),
        &["scene.toml:5:9", "invalid type"],
    );
    assert_refused(
        "[camera]\nposition = [0, 0]\nlook_at = [0, 0, 0]\n",
        &["scene.toml:2:12", "three numbers"],
    );
    assert_refused(
        &format!("{CAMERA}[render]\nspp = 2.5\n"),
        &["scene.toml:5:7", "invalid type"],
    );
}

#[test]
fn non_finite_numbers() {
    assert_refused(
        &format!("{CAMERA}fov = nan\n"),
        &["scene.toml:4:7", "finite"],
    );
    assert_refused(
        "[camera]\nposition = [inf, 0, 5]\nlook_at = [0, 0, 0]\n",
        &["scene.toml:2:13", "finite"],
    );
    assert_refused(
        &format!("{CAMERA}[[lights]]\nposition = [0, 1, 0]\nintensity = -inf\n"),
        &["scene.toml:6:13"],
    );
    assert_refused(
        &format!("{CAMERA}fov = 1e39\n"),
        &["scene.toml:4:7", "too large"],
    );
}

#[test]
fn zero_and_negative_sizes() {
    assert_refused(
        &format!("{CAMERA}[render]\nwidth = 0\n"),
        &["scene.toml:5:9", "from 1"],
    );
    assert_refused(
        &format!("{CAMERA}[render]\nheight = -3\n"),
        &["scene.toml:5:10"],
    );
    assert_refused(
        &format!("{CAMERA}[render]\nspp = 0\n"),
        &["scene.toml:5:7", "from 1"],
    );
    assert_refused(
        &format!("{CAMERA}[[objects]]\nshape = \"cube\"\ntransform = {{ scale = [1, 0, 1] }}\n"),
        &["scene.toml:6:23", "non-zero"],
    );
    assert_refused(
        &format!("{CAMERA}[[objects]]\nshape = \"icosphere\"\nsubdivisions = 11\n"),
        &["scene.toml:6:16", "from 0 to 10"],
    );
    assert_refused(
        &format!("{CAMERA}[materials.m]\ndiffuse = 1.5\n"),
        &["scene.toml:5:11", "from 0 to 1"],
    );
    assert_refused(
        &format!("{CAMERA}fov = 180\n"),
        &["scene.toml:4:7", "between 0 and 180"],
    );
    assert_refused(
        &format!("{CAMERA}shutter = [1, 0]\n"),
        &["scene.toml:4:11", "shutter closes before it opens"],
    );
    assert_refused(
        "[camera]\nposition = [0, 0, 5]\nlook_at = [0, 0, 5]\n",
        &["scene.toml", "same point"],
    );
}

#[test]
fn too_large_to_allocate_is_refused_first() {
    // 65536 x 65536 pixels would need 48 GiB; the refusal must come before any allocation,
    // so it is immediate and the process stays small.
    let (dir, _) = scene(&format!(
        "{CAMERA}[render]\nwidth = 65536\nheight = 65536\n"
    ));
    let out = fuji(dir.path(), &["render", "scene.toml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("scene.toml:5:9"), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("exceeds the limit"),
        "{}",
        stderr(&out)
    );
    assert_refused(
        &format!("{CAMERA}[render]\nwidth = 100000\n"),
        &["scene.toml:5:9"],
    );
    assert_refused(
        &format!("{CAMERA}[render]\nspp = 100000000\n"),
        &["scene.toml:5:7"],
    );
    // The same limits hold for the command line.
    let (dir, _) = scene(CAMERA);
    for args in [
        ["--width", "65536", "--height", "65536"],
        ["--spp", "0", "--height", "8"],
        ["--width", "0", "--height", "8"],
    ] {
        let mut all = vec!["render", "scene.toml"];
        all.extend(args);
        let out = fuji(dir.path(), &all);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {}", stderr(&out));
        assert!(stderr(&out).contains("--"), "{}", stderr(&out));
    }
}

#[test]
fn empty_and_garbage_scene_files() {
    assert_refused("", &["scene.toml", "missing field `camera`"]);
    let (dir, path) = scene("");
    std::fs::write(&path, [0x89u8, 0x50, 0xff, 0x00, 0x13, 0x37, 0xfe]).unwrap();
    let out = fuji(dir.path(), &["render", "scene.toml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("not UTF-8"), "{}", stderr(&out));
    let out = fuji(dir.path(), &["render", "missing.toml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("missing.toml: cannot read"),
        "{}",
        stderr(&out)
    );
    assert_refused("[camera\nposition = 1", &["scene.toml:1:"]);
}

/// A mesh object pointing at `mesh.obj`, whose content is `obj`.
fn assert_mesh_refused(obj: &[u8], needles: &[&str]) {
    let body = format!("{CAMERA}[[objects]]\nshape = \"mesh\"\npath = \"mesh.obj\"\n");
    let (dir, _) = scene(&body);
    std::fs::write(dir.path().join("mesh.obj"), obj).unwrap();
    let out = fuji(
        dir.path(),
        &["render", "scene.toml", "--width", "8", "--height", "8"],
    );
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("mesh.obj"), "the error names the mesh: {err}");
    for n in needles {
        assert!(err.contains(n), "stderr lacks {n:?}: {err}");
    }
}

#[test]
fn bad_meshes() {
    let tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    assert_mesh_refused(format!("{tri}f 1 2 4\n").as_bytes(), &["out of bounds"]);
    assert_mesh_refused(format!("{tri}f 1 2 0\n").as_bytes(), &["out of bounds"]);
    assert_mesh_refused(format!("{tri}f -1 -2 -4\n").as_bytes(), &["out of bounds"]);
    assert_mesh_refused(b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", &["not finite"]);
    assert_mesh_refused(b"v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n", &["not finite"]);
    assert_mesh_refused(
        format!("{tri}vn 0 0 1\nvn 0 0 inf\nvn 0 0 1\nf 1//1 2//2 3//3\n").as_bytes(),
        &["normal 2", "not finite"],
    );
    assert_mesh_refused(b"", &["no faces"]);
    assert_mesh_refused(b"# only a comment\nv 0 0 0\n", &["no faces"]);
    let garbage: Vec<u8> = (0..4096u32)
        .map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8)
        .collect();
    assert_mesh_refused(&garbage, &["not an OBJ text file"]);
    assert_mesh_refused(b"v 0 zero 0\nf 1 1 1\n", &["invalid OBJ"]);
}

#[test]
fn missing_and_unreadable_mesh_files() {
    let body = format!("{CAMERA}[[objects]]\nshape = \"mesh\"\npath = \"models/nope.obj\"\n");
    let (dir, _) = scene(&body);
    let out = fuji(dir.path(), &["render", "scene.toml"]);
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert!(
        err.contains("models/nope.obj") && err.contains("cannot read"),
        "{err}"
    );
    // A folder where a file should be cannot be read either.
    std::fs::create_dir_all(dir.path().join("models/nope.obj")).unwrap();
    let out = fuji(dir.path(), &["render", "scene.toml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("cannot read"), "{}", stderr(&out));
}

#[test]
fn inconsistent_objects() {
    assert_refused(
        &format!("{CAMERA}[[objects]]\nshape = \"mesh\"\n"),
        &["scene.toml:5:9", "needs `path`"],
    );
    assert_refused(
        &format!("{CAMERA}[[objects]]\nshape = \"cube\"\nmaterial = \"gold\"\n"),
        &["scene.toml:6:12", "unknown material 'gold'"],
    );
    assert_refused(
        &format!("{CAMERA}[[objects]]\nshape = \"quad\"\nsubdivisions = 2\n"),
        &["scene.toml:6:16", "icospheres only"],
    );
    assert_refused(
        &format!("{CAMERA}[[objects]]\nshape = \"cube\"\nsmooth = true\n"),
        &["scene.toml:5:9", "flat"],
    );
    assert_refused(
        &format!("{CAMERA}[grid]\ndensity = 0\n"),
        &["scene.toml:5:11", "above 0"],
    );
}

#[test]
fn grid_and_brute_force_write_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    for (accel, density) in [
        ("brute", "1"),
        ("grid", "1"),
        ("grid", "0.1"),
        ("grid", "10"),
    ] {
        let name = format!("{accel}-{density}.exr");
        let out = fuji(
            dir.path(),
            &[
                "render",
                "--width",
                "48",
                "--height",
                "27",
                "--spp",
                "2",
                "--accel",
                accel,
                "--grid-density",
                density,
                "-o",
                &name,
            ],
        );
        assert!(out.status.success(), "{}", stderr(&out));
    }
    let brute = std::fs::read(dir.path().join("brute-1.exr")).unwrap();
    for density in ["1", "0.1", "10"] {
        assert!(
            std::fs::read(dir.path().join(format!("grid-{density}.exr"))).unwrap() == brute,
            "density {density}"
        );
    }
}

#[test]
fn bad_arguments() {
    let dir = tempfile::tempdir().unwrap();
    let out = fuji(dir.path(), &["render", "-o", "out.jpg"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("use .png or .exr"),
        "{}",
        stderr(&out)
    );
    let out = fuji(dir.path(), &["render", "--threads", "0"]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "clap rejects it: {}",
        stderr(&out)
    );
    let out = fuji(dir.path(), &["render", "--accel", "octree"]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "clap rejects it: {}",
        stderr(&out)
    );
    for bad in ["0", "-1", "nan", "inf"] {
        let flag = format!("--grid-density={bad}");
        let out = fuji(
            dir.path(),
            &["render", &flag, "--width", "8", "--height", "8"],
        );
        assert_ne!(out.status.code(), Some(0), "{flag}: {}", stderr(&out));
        assert!(stderr(&out).contains("--grid-density"), "{}", stderr(&out));
    }
    let out = fuji(dir.path(), &["render", "--spp", "many"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn thread_count_does_not_change_a_byte() {
    let dir = tempfile::tempdir().unwrap();
    let common = ["render", "--width", "67", "--height", "41", "--spp", "3"];
    let mut outputs = Vec::new();
    for threads in ["1", "2", "5"] {
        for ext in ["png", "exr"] {
            let name = format!("t{threads}.{ext}");
            let mut args = common.to_vec();
            args.extend(["--threads", threads, "-o", &name]);
            let out = fuji(dir.path(), &args);
            assert!(out.status.success(), "{}", stderr(&out));
            outputs.push((ext, std::fs::read(dir.path().join(&name)).unwrap()));
        }
    }
    for ext in ["png", "exr"] {
        let files: Vec<_> = outputs.iter().filter(|(e, _)| *e == ext).collect();
        assert!(
            files.windows(2).all(|w| w[0].1 == w[1].1),
            "{ext} files differ"
        );
    }
    // No temporary file is left behind by the atomic writes.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert!(names.iter().all(|n| !n.starts_with(".fuji-")), "{names:?}");
}

#[test]
fn no_arguments_renders_the_default_scene() {
    let dir = tempfile::tempdir().unwrap();
    // The bare command with flags but no subcommand renders too; keep it small here.
    let out = fuji(
        dir.path(),
        &["--width", "32", "--height", "18", "--spp", "1"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("fuji.png"),
        "says where the image went: {stdout}"
    );
    assert!(dir.path().join("fuji.png").is_file());
}

#[test]
fn example_prints_a_scene_that_renders() {
    let dir = tempfile::tempdir().unwrap();
    let out = fuji(dir.path(), &["example"]);
    assert!(out.status.success());
    assert_eq!(
        String::from_utf8(out.stdout.clone()).unwrap(),
        fuji_harness::DEFAULT_SCENE
    );
    std::fs::write(dir.path().join("example.toml"), &out.stdout).unwrap();
    let args = [
        "render",
        "example.toml",
        "--width",
        "24",
        "--height",
        "16",
        "--spp",
        "1",
    ];
    let a = fuji(dir.path(), &[&args[..], &["-o", "a.exr"]].concat());
    assert!(a.status.success(), "{}", stderr(&a));
    let b = fuji(
        dir.path(),
        &[
            "--width", "24", "--height", "16", "--spp", "1", "-o", "b.exr",
        ],
    );
    assert!(b.status.success(), "{}", stderr(&b));
    // The printed scene is the built-in scene.
    let cmp = fuji(dir.path(), &["compare", "a.exr", "b.exr"]);
    assert!(cmp.status.success(), "{}", stderr(&cmp));
    assert!(String::from_utf8_lossy(&cmp.stdout).contains("\"differing_pixels\":0"));
}

#[test]
fn compare_reports_json_and_writes_a_diff() {
    let dir = tempfile::tempdir().unwrap();
    let base = ["render", "--width", "20", "--height", "10", "--spp", "1"];
    assert!(
        fuji(dir.path(), &[&base[..], &["-o", "a.png"]].concat())
            .status
            .success()
    );
    assert!(
        fuji(
            dir.path(),
            &[&base[..], &["-o", "b.png", "--seed", "9"]].concat()
        )
        .status
        .success()
    );
    let out = fuji(
        dir.path(),
        &["compare", "a.png", "b.png", "--diff", "d.png"],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let line = String::from_utf8(out.stdout).unwrap();
    assert_eq!(line.lines().count(), 1);
    for key in [
        "\"rmse\":",
        "\"psnr\":",
        "\"max_abs\":",
        "\"differing_pixels\":",
        "\"pixels\":200",
    ] {
        assert!(line.contains(key), "{line}");
    }
    assert!(
        !line.contains("\"differing_pixels\":0,"),
        "another seed changes pixels: {line}"
    );
    assert!(dir.path().join("d.png").is_file());
    let out = fuji(dir.path(), &["compare", "a.png", "nope.png"]);
    assert_eq!(out.status.code(), Some(1));
}

#[test]
fn stats_report_counts_rays() {
    let dir = tempfile::tempdir().unwrap();
    let out = fuji(
        dir.path(),
        &[
            "render", "--width", "16", "--height", "9", "--spp", "2", "--stats", "s.json",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let json = std::fs::read_to_string(dir.path().join("s.json")).unwrap();
    assert!(json.contains("\"camera\": 288"), "{json}");
    for key in [
        "\"shadow\"",
        "\"reflection\"",
        "\"triangles\"",
        "\"render_ms\"",
        "\"load_ms\"",
    ] {
        assert!(json.contains(key), "{json}");
    }
}

/// The complete example of `docs/scene-format.md` is a valid scene.
#[test]
fn documented_example_parses() {
    let doc = include_str!("../../docs/scene-format.md");
    let start = doc.find("```toml\n").expect("a toml block") + "```toml\n".len();
    let end = start + doc[start..].find("```").expect("closed");
    let example = &doc[start..end];
    let file = fuji_harness::format::parse(example, Path::new("scene-format.md"))
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(file.objects.len(), 4);
    assert_eq!(file.materials.len(), 3);
    // Everything but the mesh builds (the mesh file is not shipped with the docs).
    let dir = tempfile::tempdir().unwrap();
    let body = example.replace("models/bunny.obj", "bunny.obj");
    std::fs::write(
        dir.path().join("bunny.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .unwrap();
    std::fs::write(dir.path().join("scene.toml"), body).unwrap();
    let out = fuji(
        dir.path(),
        &[
            "render",
            "scene.toml",
            "--width",
            "16",
            "--height",
            "9",
            "--spp",
            "1",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
}

/// `--stats` reports moving triangles and what each sphere stage rejected in the world-space
/// grid (`rest_poses = false`); every `--motion-stages` gives the same image, and turning a stage
/// off moves its work to the next. By default the ball is walked in its rest pose, which the
/// report says, and the image is the same.
#[test]
fn stats_report_motion_stages() {
    let dir = tempfile::tempdir().unwrap();
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("../golden/motion_translate.toml");
    let text = std::fs::read_to_string(&golden).unwrap();
    std::fs::write(
        dir.path().join("world.toml"),
        format!("[grid]\nrest_poses = false\n\n{text}"),
    )
    .unwrap();
    let scene = "world.toml";
    let mut images = Vec::new();
    let mut tests = Vec::new();
    for stages in ["all", "whole", "none"] {
        let (png, json) = (format!("{stages}.png"), format!("{stages}.json"));
        let out = fuji(
            dir.path(),
            &[
                "render",
                scene,
                "-o",
                &png,
                "--width",
                "24",
                "--height",
                "16",
                "--spp",
                "2",
                "--motion-stages",
                stages,
                "--stats",
                &json,
            ],
        );
        assert!(out.status.success(), "{}", stderr(&out));
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.path().join(&json)).unwrap())
                .unwrap();
        let m = &report["motion"];
        assert_eq!(m["triangles"], 1280, "{report}");
        assert_eq!(report["static_triangles"], 1282, "{report}");
        assert!(m["bytes"].as_u64().unwrap() > 0 && m["grid"]["refs"].as_u64().unwrap() > 0);
        assert_eq!(report["memory"]["motion"], m["bytes"], "{report}");
        assert!(report["memory"]["motion_grid"].as_u64().unwrap() > 0);
        let n = |k: &str| m[k].as_u64().unwrap();
        assert_eq!(
            n("rejected_by_whole_sphere")
                + n("rejected_by_sphere_at_time")
                + n("missed_triangle")
                + n("hits"),
            n("tests")
        );
        match stages {
            "all" => assert!(n("rejected_by_sphere_at_time") > 0),
            "whole" => assert_eq!(n("rejected_by_sphere_at_time"), 0),
            _ => assert_eq!(
                n("rejected_by_whole_sphere") + n("rejected_by_sphere_at_time"),
                0
            ),
        }
        tests.push(n("tests"));
        images.push(std::fs::read(dir.path().join(&png)).unwrap());
    }
    assert!(images.iter().all(|i| *i == images[0]));
    assert!(tests.iter().all(|t| *t == tests[0]), "{tests:?}");
    let golden = golden.to_str().unwrap();
    let args = [
        "render",
        golden,
        "-o",
        "posed.png",
        "--width",
        "24",
        "--height",
        "16",
    ];
    let out = fuji(
        dir.path(),
        &[&args[..], &["--spp", "2", "--stats", "posed.json"]].concat(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("posed.json")).unwrap())
            .unwrap();
    let m = &report["motion"];
    assert_eq!(m["rest_poses"], 1, "{report}");
    assert!(m["grid"].is_null(), "{report}");
    assert!(
        m["rest_pose_grids"]["refs"].as_u64().unwrap() > 0,
        "{report}"
    );
    assert!(
        report["memory"]["rest_pose_grids"].as_u64().unwrap() > 0,
        "{report}"
    );
    assert_eq!(report["memory"]["motion_grid"], 0, "{report}");
    assert!(std::fs::read(dir.path().join("posed.png")).unwrap() == images[0]);
    // A static scene has no motion entry.
    let out = fuji(
        dir.path(),
        &[
            "render", "--width", "8", "--height", "8", "--stats", "s.json",
        ],
    );
    assert!(out.status.success());
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("s.json")).unwrap()).unwrap();
    assert!(report["motion"].is_null(), "{report}");
    assert!(report["photons"].is_null(), "{report}");
    assert_eq!(report["rays"]["photon"], 0, "{report}");
    assert_eq!(report["rays"]["diffuse"], 0, "{report}");
    let memory = &report["memory"];
    assert_eq!(memory["motion"], 0, "{report}");
    assert_eq!(memory["motion_grid"], 0, "{report}");
    assert_eq!(memory["photons"], 0, "{report}");
    assert!(memory["triangles"].as_u64().unwrap() > 0 && memory["grid"].as_u64().unwrap() > 0);
    assert_eq!(memory["frame"], 8 * 8 * 12);
}

/// `--primary`: the scanline pass and ray casting give nearly the same image of the built-in
/// scene (a few silhouette pixels), and depth of field is always traced, so `auto` there equals
/// `ray` byte for byte.
#[test]
fn primary_engines() {
    let dir = tempfile::tempdir().unwrap();
    let size = ["--width", "64", "--height", "36", "--spp", "2"];
    for p in ["ray", "scanline", "auto"] {
        let out = fuji(
            dir.path(),
            &[
                &["render", "-o", &format!("{p}.png"), "--primary", p][..],
                &size[..],
            ]
            .concat(),
        );
        assert!(out.status.success(), "{}", stderr(&out));
    }
    let read = |f: &str| std::fs::read(dir.path().join(f)).unwrap();
    assert_eq!(read("auto.png"), read("scanline.png"));
    let out = fuji(dir.path(), &["compare", "ray.png", "scanline.png"]);
    let line = String::from_utf8_lossy(&out.stdout).into_owned();
    let v: serde_json::Value = serde_json::from_str(&line).unwrap();
    let differ = v["differing_pixels"].as_u64().unwrap();
    assert!(differ * 200 < 64 * 36, "{line}");
    let dof = Path::new(env!("CARGO_MANIFEST_DIR")).join("../golden/dof.toml");
    let dof = dof.to_str().unwrap();
    for p in ["ray", "auto"] {
        let out = fuji(
            dir.path(),
            &[
                &["render", dof, "-o", &format!("dof_{p}.png"), "--primary", p][..],
                &size[..],
            ]
            .concat(),
        );
        assert!(out.status.success(), "{}", stderr(&out));
    }
    assert_eq!(read("dof_ray.png"), read("dof_auto.png"));
}

/// `fuji study`: one CSV row per combination with its error against the cached reference, the
/// Pareto front marked, an SVG plot; a second run reuses the reference and measures the same
/// errors; bad knobs are refused.
#[test]
fn study_writes_csv_plot_and_front() {
    let dir = tempfile::tempdir().unwrap();
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../golden/soft_shadows.toml");
    let args = [
        "study",
        scene.to_str().unwrap(),
        "--vary",
        "shadow_rays=1,4",
        "--vary",
        "disc=table,random",
        "--runs",
        "1",
        "--width",
        "24",
        "--height",
        "16",
        "-o",
        "out",
    ];
    let out = fuji(dir.path(), &args);
    assert!(out.status.success(), "{}", stderr(&out));
    let csv = std::fs::read_to_string(dir.path().join("out/study.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "shadow_rays,disc,seconds,rmse,psnr,max_abs,pareto"
    );
    assert_eq!(lines.len(), 5, "{csv}");
    assert!(lines[1..].iter().any(|l| l.ends_with(",1")), "{csv}");
    let rmse = |l: &str| l.split(',').nth(3).unwrap().parse::<f64>().unwrap();
    // More shadow rays, less error.
    assert!(rmse(lines[3]) < rmse(lines[1]), "{csv}");
    let svg = std::fs::read_to_string(dir.path().join("out/study.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("Pareto front"));
    let cached = std::fs::read_dir(dir.path().join("out/cache"))
        .unwrap()
        .count();
    assert_eq!(cached, 1);
    let again = fuji(dir.path(), &args);
    assert!(again.status.success());
    let csv2 = std::fs::read_to_string(dir.path().join("out/study.csv")).unwrap();
    let errors = |c: &str| c.lines().skip(1).map(rmse).collect::<Vec<_>>();
    assert_eq!(errors(&csv), errors(&csv2));
    for bad in ["colour=1", "spp=0", "disc=spiral"] {
        let out = fuji(dir.path(), &["study", "--vary", bad]);
        assert_eq!(out.status.code(), Some(1), "{bad}");
        assert!(stderr(&out).contains("--vary"), "{}", stderr(&out));
    }
}

/// A scene with photon maps reports them: photons emitted and stored, photon rays, their bytes.
#[test]
fn stats_report_photon_maps() {
    let dir = tempfile::tempdir().unwrap();
    let scene = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../golden/cornell.toml");
    let out = fuji(
        dir.path(),
        &[
            "render",
            scene.to_str().unwrap(),
            "--width",
            "8",
            "--height",
            "8",
            "--spp",
            "1",
            "--stats",
            "s.json",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("s.json")).unwrap()).unwrap();
    let photons = &report["photons"];
    assert_eq!(photons["emitted"], 200_000, "{report}");
    let stored = photons["caustic"].as_u64().unwrap() + photons["global"].as_u64().unwrap();
    assert!(photons["caustic"].as_u64().unwrap() > 0 && photons["global"].as_u64().unwrap() > 0);
    assert_eq!(
        report["memory"]["photons"].as_u64().unwrap(),
        stored * std::mem::size_of::<fuji_kernel::photon::Photon>() as u64,
        "{report}"
    );
    assert!(
        report["rays"]["photon"].as_u64().unwrap() >= 200_000,
        "{report}"
    );
    // Power is conserved: emitted = absorbed + escaped + cut at the bounce limit, within noise.
    let p: Vec<f64> = (0..4)
        .map(|i| photons["power"][i].as_f64().unwrap())
        .collect();
    assert!(((p[1] + p[2] + p[3]) / p[0] - 1.0).abs() < 0.01, "{report}");
}

/// An output that would overwrite an input or another output, or that cannot be written, is
/// refused before the render, and nothing is written.
#[test]
fn outputs_are_checked_before_the_render() {
    let (dir, path) = scene(&format!(
        "{CAMERA}[render]\nwidth = 8\nheight = 8\nspp = 1\n[[objects]]\nshape = \"cube\"\n"
    ));
    let original = std::fs::read(&path).unwrap();
    let cases: [(&[&str], &str); 5] = [
        (&["--stats", "scene.toml"], "an input"),
        (&["--stats", "./out.png"], "also the output of --output"),
        (&["--output", "missing/out.png"], "does not exist"),
        (&["--stats", "missing/s.json"], "does not exist"),
        (&["--stats", "."], "is a folder"),
    ];
    for (extra, needle) in cases {
        let mut args = vec!["render", "scene.toml", "--output", "out.png"];
        args.extend_from_slice(extra);
        if extra[0] == "--output" {
            args = vec!["render", "scene.toml"];
            args.extend_from_slice(extra);
        }
        let o = fuji(dir.path(), &args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(!dir.path().join("out.png").exists(), "{args:?} rendered");
    }
    assert_eq!(
        std::fs::read(&path).unwrap(),
        original,
        "the scene was overwritten"
    );
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, ["scene.toml"], "a check left a file behind");
    // A heat map is a PNG, and never one of the images it compares.
    let o = fuji(dir.path(), &["render", "scene.toml", "-o", "a.png"]);
    assert!(o.status.success(), "{}", stderr(&o));
    for (diff, needle) in [
        ("d.jpg", "unknown image type"),
        ("d.exr", ".png"),
        ("a.png", "an input"),
    ] {
        let o = fuji(dir.path(), &["compare", "a.png", "a.png", "--diff", diff]);
        assert_eq!(o.status.code(), Some(1), "{diff}");
        assert!(stderr(&o).contains(needle), "{diff}: {}", stderr(&o));
    }
    assert!(!dir.path().join("d.jpg").exists() && !dir.path().join("d.exr").exists());
}

/// `fuji render scene.toml -o o.png --stats s.json` in `dir`, which must succeed: its output and
/// the report.
fn render_with_stats(dir: &Path) -> (Output, serde_json::Value) {
    let o = fuji(
        dir,
        &["render", "scene.toml", "-o", "o.png", "--stats", "s.json"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let report = serde_json::from_str(&std::fs::read_to_string(dir.join("s.json")).unwrap());
    (o, report.unwrap())
}

/// Samples without a finite radiance are said on stderr, with their count, not only in --stats.
#[test]
fn non_finite_samples_are_warned_about() {
    // A light of the largest intensity a millimetre above a tiny floor: radiance overflows.
    let (dir, _) = scene(
        "[camera]\nposition = [0, 0.05, 0.0001]\nlook_at = [0, 0, 0]\n\
         [render]\nwidth = 8\nheight = 8\nspp = 2\n\
         [[lights]]\nposition = [0, 0.001, 0]\nintensity = 3e38\n\
         [[objects]]\nshape = \"quad\"\ntransform = { scale = 0.02 }\n",
    );
    let (o, report) = render_with_stats(dir.path());
    let n = report["non_finite_samples"].as_u64().unwrap();
    assert!(n > 0, "the scene no longer overflows: {report}");
    let err = stderr(&o);
    assert!(
        err.contains("warning") && err.contains(&format!("{n} of 128 camera samples")),
        "{err}"
    );
    // A plain scene warns of nothing.
    let (dir, _) = scene(&format!(
        "{CAMERA}[render]\nwidth = 8\nheight = 8\nspp = 1\n[[objects]]\nshape = \"cube\"\n"
    ));
    let o = fuji(dir.path(), &["render", "scene.toml", "-o", "o.png"]);
    assert!(
        o.status.success() && !stderr(&o).contains("warning"),
        "{}",
        stderr(&o)
    );
}

/// A ball light too small for its intensity (its radiance beyond f32, which made the path
/// tracer's samples NaN) is refused at its `radius`, before anything renders.
#[test]
fn a_ball_light_too_small_for_its_intensity_is_named() {
    let text = |radius: &str| {
        format!(
            "{CAMERA}[render]\nwidth = 8\nheight = 8\nspp = 1\nintegrator = \"path\"\n\
             [[lights]]\nposition = [0, 2, 0]\nintensity = [1, 0, 0]\nradius = {radius}\n\
             [[objects]]\nshape = \"quad\"\n"
        )
    };
    let (dir, _) = scene(&text("1e-25"));
    let o = fuji(dir.path(), &["render", "scene.toml", "-o", "o.png"]);
    let err = stderr(&o);
    assert!(!o.status.success(), "{err}");
    assert!(
        err.contains("scene.toml:") && err.contains("radius 1e-25 is too small for its intensity"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!dir.path().join("o.png").exists());
    let (dir, _) = scene(&text("1e-3"));
    let (_, report) = render_with_stats(dir.path());
    assert_eq!(report["non_finite_samples"], 0, "{report}");
}

/// Mesh and scene paths that are not regular files, or are too large, fail at once.
#[test]
fn fifos_devices_and_oversized_inputs_fail_before_reading() {
    let (dir, _) = scene("");
    let d = dir.path();
    let fifo = d.join("mesh.obj");
    let made = Command::new("mkfifo").arg(&fifo).status();
    let mesh_scene =
        |path: &str| format!("{CAMERA}[[objects]]\nshape = \"mesh\"\npath = \"{path}\"\n");
    let run = |body: &str, envs: &[(&str, &str)]| {
        std::fs::write(d.join("scene.toml"), body).unwrap();
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_fuji"));
        cmd.current_dir(d)
            .args(["render", "scene.toml", "--width", "8", "--height", "8"]);
        for (k, v) in envs {
            cmd.env(k, v);
        }
        let start = std::time::Instant::now();
        let out = cmd.output().unwrap();
        assert!(start.elapsed().as_secs() < 30, "took {:?}", start.elapsed());
        assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
        stderr(&out)
    };
    if made.is_ok_and(|s| s.success()) {
        let err = run(&mesh_scene("mesh.obj"), &[]);
        assert!(err.contains("it is a FIFO"), "{err}");
    }
    let err = run(&mesh_scene("/dev/zero"), &[]);
    assert!(err.contains("it is a device"), "{err}");
    // A mesh above the limit, made small for the test.
    std::fs::write(d.join("big.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let err = run(&mesh_scene("big.obj"), &[("FUJI_MAX_MESH_BYTES", "10")]);
    assert!(err.contains("above the limit of 10 bytes"), "{err}");
    assert!(err.contains("FUJI_MAX_MESH_BYTES"), "{err}");
    // A sparse scene file far above the limit: refused from its size, nothing allocated.
    let big = d.join("huge.toml");
    std::fs::File::create(&big)
        .unwrap()
        .set_len(2 << 30)
        .unwrap();
    let out = fuji(d, &["render", "huge.toml"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("above the limit"), "{}", stderr(&out));
    assert!(!d.join("fuji.png").exists());
}

/// Ctrl-C (or a scheduler's SIGTERM) in the middle of a render: status 130, and neither the
/// image nor a temporary file is left in the output folder.
#[cfg(unix)]
#[test]
fn an_interrupted_render_leaves_nothing_behind() {
    for signal in ["-INT", "-TERM"] {
        let dir = tempfile::tempdir().unwrap();
        let child = Command::new(env!("CARGO_BIN_EXE_fuji"))
            .current_dir(dir.path())
            .args([
                "render", "--width", "1280", "--height", "720", "--spp", "256", "-o", "out.exr",
            ])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(800));
        let sent = Command::new("kill")
            .args([signal, &child.id().to_string()])
            .status()
            .unwrap();
        assert!(sent.success());
        let out = child.wait_with_output().unwrap();
        assert_eq!(out.status.code(), Some(130), "{signal}: {}", stderr(&out));
        assert!(stderr(&out).contains("interrupted"), "{}", stderr(&out));
        let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert!(left.is_empty(), "{signal}: left {left:?}");
    }
}

/// Coordinates past 1e18 are an error naming the object or the camera, not triangles that
/// vanish; a primitive moved there, a camera or a light placed there alike.
#[test]
fn coordinates_beyond_the_traced_range_are_refused() {
    assert_refused(
        &format!(
            "{CAMERA}[[objects]]\nshape = \"cube\"\ntransform = {{ translate = [2e19, 0, 0] }}\n"
        ),
        &["scene.toml:5:9", "coordinate of 2e19", "up to 1e18"],
    );
    // Moved there by its last key (an object keyed by whole transforms stores no keys).
    assert_refused(
        &format!(
            "{CAMERA}[[objects]]\nshape = \"cube\"\nmotion = {{ transforms = [ {{ }}, \
             {{ translate = [0, 3e19, 0] }} ] }}\n"
        ),
        &["scene.toml:5:9", "coordinate of 3e19", "up to 1e18"],
    );
    assert_refused(
        "[camera]\nposition = [0, 0, 3e19]\nlook_at = [0, 0, 0]\n",
        &["camera: position", "1e18"],
    );
    assert_refused(
        &format!("{CAMERA}[[lights]]\nposition = [0, -5e18, 0]\nintensity = [1, 1, 1]\n"),
        &["light 1: position"],
    );
}

/// Four icospheres of level 10 (84 M triangles) pass the triangle limit together: refused at
/// once, before the first is generated (it once took 17 s and 4.9 GB to say so).
#[test]
fn the_triangle_limit_is_checked_before_primitives_are_generated() {
    let sphere = "[[objects]]\nshape = \"icosphere\"\nsubdivisions = 10\n";
    let body = format!("{CAMERA}{}", sphere.repeat(4));
    let start = std::time::Instant::now();
    assert_refused(&body, &["scene.toml:14:9", "above the limit of 67108864"]);
    assert!(start.elapsed().as_secs() < 5, "took {:?}", start.elapsed());
}

/// The build's byte limit (made small for the test) refuses, before allocating them, static
/// primitives at their shape, moving triangles at their keys (the check that stopped a fuzzed
/// scene whose 1.3 M-triangle icosphere moved along three keys past 2 GB), and the grid's copy
/// of the triangles or the grid itself when it does not fit beside the scene; within the limit
/// the same scene renders.
#[test]
fn the_build_limit_is_checked_before_geometry_and_grids_are_allocated() {
    let run = |body: &str, limit: &str| {
        let (dir, _) = scene(body);
        let out = Command::new(env!("CARGO_BIN_EXE_fuji"))
            .current_dir(dir.path())
            .args(["render", "scene.toml", "--width", "8", "--height", "8"])
            .env("FUJI_MAX_BUILD_BYTES", limit)
            .output()
            .unwrap();
        assert!(!dir.path().join("fuji.png").exists() || out.status.success());
        (out.status.code(), stderr(&out))
    };
    let sphere = format!("{CAMERA}[[objects]]\nshape = \"icosphere\"\nsubdivisions = 6\n");
    let (code, err) = run(&sphere, "6000000");
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains(
            "scene.toml:5:9: the scene's primitives would need 6.25 MiB, more than the 5.72 MiB \
             left"
        ),
        "{err}"
    );
    assert!(err.contains("FUJI_MAX_BUILD_BYTES"), "{err}");
    let (code, err) = run(&sphere, "7000000");
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("the grid's copy of the triangles would need"),
        "{err}"
    );
    // The counting pass needs more than the order's radix sort had only on a denser grid.
    let dense = sphere.replace("[[objects]]", "[grid]\ndensity = 8\n[[objects]]");
    let (code, err) = run(&dense, "12600000");
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("the grid's counting pass would need"), "{err}");
    let (code, err) = run(&sphere, "100000000");
    assert_eq!(code, Some(0), "{err}");

    let moving = format!(
        "{CAMERA}[[objects]]\nshape = \"icosphere\"\nsubdivisions = 6\nmotion = {{ transforms = [\n\
         {{ translate = [-1, 0, 0] }}, {{ translate = [0, 1, 0] }}, {{ translate = [1, 0, 0] }},\n] }}\n"
    );
    let (code, err) = run(&moving, "30000000");
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("scene.toml:7:25: the moving triangles would need"),
        "{err}"
    );
    let (code, err) = run(&moving.replace("= 6", "= 3"), "30000000");
    assert_eq!(code, Some(0), "{err}");

    // The fuzzed scene itself, at the fuzz target's limit of 1 GiB.
    let found = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fuzz/regressions/scene-oom-moving-icosphere.toml");
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_fuji"))
        .current_dir(dir.path())
        .args(["render", found.to_str().unwrap()])
        .env("FUJI_MAX_BUILD_BYTES", (1u64 << 30).to_string())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("toml:59:25: the moving triangles would need"),
        "{}",
        stderr(&out)
    );
}

/// The summary line says where the time went: the total, then load, each build step that ran
/// (the grid, the moving grid, the photon maps), render and write.
#[test]
fn the_summary_line_names_every_phase_that_ran() {
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("../golden");
    let dir = tempfile::tempdir().unwrap();
    let line = |scene: &str, extra: &[&str]| {
        let path = golden.join(scene);
        let mut args = vec!["render", path.to_str().unwrap(), "-o", "o.png"];
        args.extend_from_slice(&["--width", "16", "--height", "16", "--spp", "1"]);
        args.extend_from_slice(extra);
        let o = fuji(dir.path(), &args);
        assert!(o.status.success(), "{}", stderr(&o));
        String::from_utf8(o.stdout).unwrap()
    };
    let seconds = |text: &str, phase: &str| -> f64 {
        let at = text
            .find(&format!("{phase} "))
            .unwrap_or_else(|| panic!("{phase}: {text}"));
        let rest = &text[at + phase.len() + 1..];
        rest[..rest.find(" s").unwrap()].parse().unwrap()
    };
    let moving = line("motion_translate.toml", &[]);
    for phase in ["load", "grid", "moving grid", "render", "write"] {
        seconds(&moving, phase);
    }
    assert!(!moving.contains("photons"), "{moving}");
    let total: f64 = {
        let rest = &moving[moving.find(" in ").unwrap() + 4..];
        rest[..rest.find(" s").unwrap()].parse().unwrap()
    };
    assert!(total >= seconds(&moving, "render"), "{moving}");
    let photons = line("cornell.toml", &[]);
    seconds(&photons, "photons");
    assert!(!photons.contains("moving grid"), "{photons}");
    let brute = line("shadows.toml", &["--accel", "brute"]);
    assert!(
        !brute.contains("grid") && brute.contains("render "),
        "{brute}"
    );
}

/// Final gathering's settings out of range are refused at their line and column, before any
/// photon is traced; study knobs alike.
#[test]
fn bad_time_slabs() {
    for (value, column) in [("0", "14"), ("65", "14"), ("\"many\"", "14"), ("1.5", "14")] {
        assert_refused(
            &format!("[grid]\ntime_slabs = {value}\n{CAMERA}"),
            &[
                &format!("scene.toml:2:{column}"),
                "\"auto\" or an integer from 1 to 64",
            ],
        );
    }
}

#[test]
fn bad_final_gather_settings() {
    let photons = |line: &str| format!("{CAMERA}[photons]\ncount = 1000\n{line}\n");
    assert_refused(
        &photons("gather_rays = 0"),
        &["scene.toml:6:15", "from 1 to 4096"],
    );
    assert_refused(
        &photons("gather_rays = 4097"),
        &["scene.toml:6:15", "from 1 to 4096"],
    );
    assert_refused(
        &photons("irradiance_every = 0"),
        &["scene.toml:6:20", "from 1 to 1024"],
    );
    assert_refused(
        &photons("final_gather = \"always\""),
        &["scene.toml:6:16", "unknown variant `always`"],
    );
    assert_refused(&photons("radius = 0"), &["scene.toml:6:10"]);
    let (dir, _) = scene(&format!("{CAMERA}[photons]\ncount = 1000\n"));
    for (vary, needle) in [
        (
            "gather_rays=0",
            "gather_rays: expected an integer from 1 to 4096",
        ),
        (
            "gather_rays=5000",
            "gather_rays: expected an integer from 1 to 4096",
        ),
        (
            "final_gather=on",
            "final_gather: expected off or precomputed or estimate",
        ),
        (
            "irradiance_every=0",
            "irradiance_every: expected an integer from 1 to 1024",
        ),
    ] {
        let out = fuji(dir.path(), &["study", "scene.toml", "--vary", vary]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{vary}: {err}");
        assert!(err.contains(needle), "{vary}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{vary}: {err}");
    }
}
