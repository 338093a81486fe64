//! Render farms through the `fuji` binary: parts rendered with `--tile` and `--region` merge
//! into the bytes of a single render; a rerun task skips a part that is done; `--missing`
//! lists what is left; every bad region, piece or part is a one-line error naming it, with
//! nothing written; `fuji farm slurm` writes its scripts.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn fuji(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fuji"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("the fuji binary runs")
}

#[track_caller]
fn ok(dir: &Path, args: &[&str]) -> String {
    let out = fuji(dir, args);
    assert!(
        out.status.success(),
        "fuji {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Runs `args`, which must fail with one line of error holding every one of `needles`, and
/// must not create `unwritten`.
#[track_caller]
fn refused(dir: &Path, args: &[&str], needles: &[&str], unwritten: &Path) {
    let out = fuji(dir, args);
    let err = String::from_utf8_lossy(&out.stderr);
    // 1 for fuji's own errors, 2 for a value the command line's parser refused.
    assert!(
        matches!(out.status.code(), Some(1 | 2)),
        "fuji {args:?}: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("fuji: error") || l.starts_with("error:"))
        .collect();
    assert_eq!(lines.len(), 1, "one error line: {err}");
    for n in needles {
        assert!(err.contains(n), "stderr lacks {n:?}: {err}");
    }
    assert!(!unwritten.exists(), "{} was written", unwritten.display());
}

/// A scene folder with a golden scene's file (and the models it reads) at the same relative
/// place, so the parts name it the same way.
fn golden(name: &str) -> String {
    root()
        .join(format!("golden/{name}.toml"))
        .display()
        .to_string()
}

/// Renders the `n` pieces of `scene` as `p0.exr`... in `dir`; returns their names.
fn parts(dir: &Path, scene: &str, n: u32, extra: &[&str]) -> Vec<String> {
    (0..n)
        .map(|k| {
            let out = format!("p{k}.exr");
            let tile = format!("{k}/{n}");
            let args = [&["render", scene, "--tile", &tile, "-o", &out][..], extra].concat();
            ok(dir, &args);
            out
        })
        .collect()
}

fn same_bytes(a: &Path, b: &Path) -> bool {
    std::fs::read(a).unwrap() == std::fs::read(b).unwrap()
}

#[test]
fn tiles_and_regions_merge_into_the_bytes_of_one_render() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A scanline scene, and the photon-mapped Cornell box (every part traces the same maps).
    for name in ["shadows", "cornell"] {
        let scene = golden(name);
        ok(d, &["render", &scene, "-o", "full.exr"]);
        ok(d, &["render", &scene, "-o", "full.png"]);
        let mut args = vec!["merge".to_string()];
        args.extend(parts(d, &scene, 5, &["--threads", "1"]));
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        ok(d, &[&args[..], &["-o", "merged.exr"]].concat());
        ok(
            d,
            &[&args[..], &["-o", "merged.png", "--stats", "m.json"]].concat(),
        );
        assert!(
            same_bytes(&d.join("full.exr"), &d.join("merged.exr")),
            "{name}: EXR"
        );
        assert!(
            same_bytes(&d.join("full.png"), &d.join("merged.png")),
            "{name}: PNG"
        );
        let stats: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("m.json")).unwrap()).unwrap();
        assert_eq!(stats["parts"].as_array().unwrap().len(), 5);
        let sum: u64 = stats["parts"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["stats"]["rays"]["camera"].as_u64().unwrap())
            .sum();
        assert_eq!(stats["rays"]["camera"].as_u64(), Some(sum));
        for f in ["merged.exr", "merged.png", "m.json"] {
            std::fs::remove_file(d.join(f)).unwrap();
        }
        for k in 0..5 {
            std::fs::remove_file(d.join(format!("p{k}.exr"))).unwrap();
        }
    }
    // Hand-picked regions of a lens scene, in a folder: four rectangles that are no cut.
    let scene = golden("dof");
    ok(d, &["render", &scene, "-o", "full.exr"]);
    let regions = d.join("regions");
    std::fs::create_dir(&regions).unwrap();
    for (i, r) in ["0,0,50,20", "50,0,96,20", "0,20,13,64", "13,20,96,64"]
        .iter()
        .enumerate()
    {
        ok(
            &regions,
            &["render", &scene, "--region", r, "-o", &format!("r{i}.exr")],
        );
    }
    ok(d, &["merge", "regions", "-o", "merged.exr"]);
    assert!(
        same_bytes(&d.join("full.exr"), &d.join("merged.exr")),
        "dof regions"
    );
}

#[test]
fn a_rerun_task_skips_its_verified_part_and_redoes_any_other() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = golden("shadows");
    ok(d, &["render", &scene, "--tile", "1/3", "-o", "p.exr"]);
    let before = std::fs::read(d.join("p.exr")).unwrap();
    let again = ok(d, &["render", &scene, "--tile", "1/3", "-o", "p.exr"]);
    assert!(again.contains("skipped"), "{again}");
    assert_eq!(std::fs::read(d.join("p.exr")).unwrap(), before);
    // Another seed is another part: rendered again, over the old one.
    let other = fuji(
        d,
        &[
            "render", &scene, "--tile", "1/3", "--seed", "9", "-o", "p.exr",
        ],
    );
    assert!(other.status.success());
    assert!(String::from_utf8_lossy(&other.stderr).contains("rendering it again"));
    assert!(std::fs::read(d.join("p.exr")).unwrap() != before);
    // A damaged file is rendered again too, into a part that verifies.
    std::fs::write(d.join("p.exr"), &before[..before.len() / 2]).unwrap();
    let out = fuji(d, &["render", &scene, "--tile", "1/3", "-o", "p.exr"]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("rendering it again"));
    let again = ok(d, &["render", &scene, "--tile", "1/3", "-o", "p.exr"]);
    assert!(again.contains("skipped"), "{again}");
}

#[test]
fn missing_lists_the_pieces_left_to_render() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = golden("shadows");
    std::fs::create_dir(d.join("parts")).unwrap();
    let parts_dir = d.join("parts");
    parts(&parts_dir, &scene, 4, &[]);
    std::fs::remove_file(parts_dir.join("p1.exr")).unwrap();
    std::fs::remove_file(parts_dir.join("p3.exr")).unwrap();
    let listed = ok(d, &["merge", "--missing", "parts"]);
    assert_eq!(listed, "1/4 0,16,96,32\n3/4 0,48,96,64\n");
    // With no part yet, the named cut is all missing.
    std::fs::create_dir(d.join("empty")).unwrap();
    assert_eq!(
        ok(d, &["merge", "--missing", "--tiles", "3", "empty"]),
        "0/3\n1/3\n2/3\n"
    );
    // Regions: the uncovered rectangles.
    ok(
        d,
        &["render", &scene, "--region", "0,0,96,10", "-o", "r.exr"],
    );
    assert_eq!(ok(d, &["merge", "--missing", "r.exr"]), "0,10,96,64\n");
    refused(
        d,
        &["merge", "parts", "-o", "out.exr"],
        &["missing piece 1/4 (0,16,96,32)", "piece 3/4"],
        &d.join("out.exr"),
    );
}

#[test]
fn bad_regions_and_pieces_are_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = golden("shadows");
    let out = d.join("p.exr");
    let render = |flag: &str, value: &str, needles: &[&str]| {
        refused(
            d,
            &["render", &scene, flag, value, "-o", "p.exr"],
            needles,
            &out,
        );
    };
    render(
        "--region",
        "0,0,97,64",
        &["--region", "leaves the 96 x 64 image"],
    );
    render("--region", "0,0,96,65", &["leaves the 96 x 64 image"]);
    render("--region", "10,0,10,64", &["empty or inverted"]);
    render("--region", "20,0,10,64", &["empty or inverted"]);
    render("--region", "0,0,10", &["expected X0,Y0,X1,Y1"]);
    render("--tile", "4/4", &["does not exist"]);
    render("--tile", "0/0", &["0 pieces"]);
    render("--tile", "1", &["expected K/N"]);
    render(
        "--tile",
        "0/6145",
        &["more than the 96 x 64 image has pixels"],
    );
    refused(
        d,
        &["render", &scene, "--tile", "0/2", "-o", "p.png"],
        &["name it .exr"],
        &d.join("p.png"),
    );
}

#[test]
fn foreign_damaged_and_overlapping_parts_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = golden("shadows");
    let out = d.join("out.exr");
    ok(d, &["render", &scene, "--tile", "0/2", "-o", "a.exr"]);
    ok(d, &["render", &scene, "--tile", "1/2", "-o", "b.exr"]);
    ok(
        d,
        &[
            "render", &scene, "--tile", "1/2", "--seed", "9", "-o", "seed.exr",
        ],
    );
    ok(
        d,
        &[
            "render", &scene, "--tile", "1/2", "--spp", "1", "-o", "spp.exr",
        ],
    );
    ok(
        d,
        &[
            "render",
            &golden("mirrors"),
            "--tile",
            "1/2",
            "--seed",
            "5",
            "-o",
            "other.exr",
        ],
    );
    ok(
        d,
        &["render", &scene, "--region", "0,20,96,40", "-o", "over.exr"],
    );
    ok(d, &["render", &scene, "-o", "plain.exr"]);
    let merge = |b: &str, needles: &[&str]| {
        refused(d, &["merge", "a.exr", b, "-o", "out.exr"], needles, &out);
    };
    merge("seed.exr", &["seed.exr", "seed 9 against 5", "a.exr"]);
    merge("spp.exr", &["spp.exr", "spp 1 against"]);
    merge("other.exr", &["other.exr", "from another scene than a.exr"]);
    merge("over.exr", &["over.exr", "overlaps a.exr"]);
    merge("a.exr", &["overlaps a.exr"]);
    merge("plain.exr", &["plain.exr", "not a fuji part"]);
    merge("nothere.exr", &["nothere.exr", "cannot read"]);
    refused(
        d,
        &["merge", "a.exr", "b.exr", "--tiles", "3", "-o", "out.exr"],
        &["a.exr", "piece 0/2 is not a piece of 3"],
        &out,
    );
    refused(
        d,
        &["merge", "a.exr", "b.exr", "-o", "a.exr"],
        &["input"],
        &d.join("none"),
    );

    let good = std::fs::read(d.join("b.exr")).unwrap();
    // Truncated.
    std::fs::write(d.join("cut.exr"), &good[..good.len() - 100]).unwrap();
    merge("cut.exr", &["cut.exr"]);
    // A pixel byte changed (the last bytes are compressed pixels).
    let mut bytes = good.clone();
    let n = bytes.len();
    bytes[n - 40] ^= 0x10;
    std::fs::write(d.join("pixel.exr"), &bytes).unwrap();
    merge("pixel.exr", &["pixel.exr"]);
    // The record edited in place, the same length: a ray count changed.
    let needle = b"\"camera\":";
    let at = good
        .windows(needle.len())
        .position(|w| w == needle)
        .expect("the record counts camera rays")
        + needle.len();
    let mut bytes = good.clone();
    bytes[at] = if bytes[at] == b'1' { b'2' } else { b'1' };
    std::fs::write(d.join("record.exr"), &bytes).unwrap();
    merge("record.exr", &["record.exr", "the seal does not match"]);
    // And still the untouched pair merges.
    ok(d, &["merge", "a.exr", "b.exr", "-o", "out.exr"]);
}

#[test]
fn farm_slurm_writes_a_render_array_and_a_dependent_merge() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = golden("shadows");
    let printed = ok(
        d,
        &[
            "farm",
            "slurm",
            &scene,
            "--tasks",
            "6",
            "-o",
            "out/frame.exr",
            "--spp",
            "2",
            "--partition",
            "batch",
            "--time",
            "10:00",
        ],
    );
    assert!(printed.contains("6 tasks"), "{printed}");
    let render = std::fs::read_to_string(d.join("out/frame.farm/render.sbatch")).unwrap();
    let merge = std::fs::read_to_string(d.join("out/frame.farm/merge.sbatch")).unwrap();
    assert!(render.contains("#SBATCH --array=0-5\n"));
    assert!(render.contains("#SBATCH --partition=batch\n"));
    assert!(render.contains("#SBATCH --time=10:00\n"));
    assert!(render.contains("'--spp' '2'"));
    assert!(merge.contains("--tiles 6"));
    assert!(d.join("out/frame.farm/parts/0000").is_dir());

    // An animation: one task per frame and piece.
    let printed = ok(
        d,
        &[
            "farm",
            "slurm",
            &scene,
            &golden("mirrors"),
            "--tasks",
            "3",
            "-o",
            "anim/{scene}.png",
        ],
    );
    assert!(
        printed.contains("6 tasks: 2 frame(s) x 3 pieces"),
        "{printed}"
    );
    let merge = std::fs::read_to_string(d.join("anim/shadows.farm/merge.sbatch")).unwrap();
    assert!(merge.contains("'anim/mirrors.png'"), "{merge}");

    let none = d.join("nothing");
    refused(
        d,
        &[
            "farm",
            "slurm",
            &scene,
            &golden("mirrors"),
            "--tasks",
            "3",
            "-o",
            "nothing/x.exr",
        ],
        &["{frame}"],
        &none,
    );
    refused(
        d,
        &[
            "farm",
            "slurm",
            &scene,
            "--tasks",
            "7000",
            "-o",
            "nothing/x.exr",
        ],
        &["more than the 96 x 64 image has pixels"],
        &none,
    );
    refused(
        d,
        &[
            "farm",
            "slurm",
            &scene,
            "--tasks",
            "0",
            "-o",
            "nothing/x.exr",
        ],
        &["--tasks"],
        &none,
    );
}
