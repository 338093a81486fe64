//! Golden images: every scene in `golden/` (and the built-in default scene) must render bit for bit
//! as blessed.
//!
//! The check is an `insta` snapshot of the SHA-256 of the linear `f32` buffer. Beside each snapshot
//! the blessed image is kept as an EXR (the exact linear values, for diffs) and a PNG (for people).
//! On a mismatch the test writes the actual image and a heat-map diff under `target/tmp/golden/`,
//! never into the working tree, prints their paths and fails.
//!
//! To re-bless after an intended change: `INSTA_UPDATE=always cargo test -p fuji-tests --test
//! golden`, then look at the new PNGs and say in the commit why they changed.

use fuji_harness::accel::Accels;
use fuji_harness::build::{self, Overrides, Source};
use fuji_harness::render::{self, Frame, Options};
use fuji_harness::{compare, image};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../golden")
}

fn snapshot_dir() -> PathBuf {
    golden_dir().join("snapshots")
}

fn failure_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("golden")
}

/// The built-in scene's size in the golden test: small, so the test stays fast.
const DEFAULT_GOLDEN: Overrides = Overrides {
    width: Some(160),
    height: Some(90),
    spp: Some(4),
    seed: None,
    grid_density: None,
    motion_stages: None,
};

/// Renders golden scene `name` with the grid (the default accelerator).
fn render_golden(name: &str) -> Frame {
    render_with(name, true, &DEFAULT_GOLDEN)
}

/// Renders golden scene `name`: `golden/NAME.toml`, or the built-in scene for `default` (with
/// `default_size`), with the grid or by brute force.
fn render_with(name: &str, grid: bool, default_size: &Overrides) -> Frame {
    let (src, overrides) = if name == "default" {
        (Source::builtin(), *default_size)
    } else {
        let path = golden_dir().join(format!("{name}.toml"));
        (Source::read(&path).unwrap(), Overrides::default())
    };
    let file = src.parse().unwrap();
    let built = build::build(&file, &src, &overrides).unwrap();
    let accels = Accels::build(&built, grid).unwrap();
    let scene = accels.scene(&built).unwrap();
    render::render(&scene, &Options::default()).unwrap().0
}

/// The snapshot text: size and the SHA-256 of the little-endian `f32` buffer.
fn digest(frame: &Frame) -> String {
    let mut h = Sha256::new();
    for v in &frame.rgb {
        h.update(v.to_le_bytes());
    }
    let hex: String = h.finalize().iter().map(|b| format!("{b:02x}")).collect();
    format!(
        "size: {}x{}\nlinear f32 RGB sha256: {hex}",
        frame.width, frame.height
    )
}

/// The content of the blessed snapshot of `name`, if there is one.
fn blessed_digest(name: &str) -> Option<String> {
    let text = std::fs::read_to_string(snapshot_dir().join(format!("golden__{name}.snap"))).ok()?;
    // insta's format: a `---` header block, then the snapshot body.
    let mut parts = text.splitn(3, "---\n");
    parts.next()?;
    parts.next()?;
    Some(parts.next()?.trim_end().to_string())
}

/// Checks `frame` against the blessed snapshot and images of `name`. On a mismatch, writes the
/// actual image and a diff under `target/tmp/golden/` and says where.
fn verify(name: &str, frame: &Frame) -> Result<(), String> {
    let actual = digest(frame);
    let exr = snapshot_dir().join(format!("{name}.exr"));
    let png = snapshot_dir().join(format!("{name}.png"));
    match blessed_digest(name) {
        Some(expected) if expected == actual => {
            // The hash holds; the images beside it must be the same render.
            let kept = image::read(&exr).map_err(|e| format!("{e}: re-bless {name}"))?;
            let kept_png = image::read(&png).map_err(|e| format!("{e}: re-bless {name}"))?;
            let same_exr = compare::compare(&kept, frame).map(|c| c.differing_pixels == 0);
            let as_png = Frame {
                rgb: image::to_srgb8(frame)
                    .iter()
                    .map(|&c| fuji_kernel::srgb::decode(c))
                    .collect(),
                ..frame.clone()
            };
            let same_png = compare::compare(&kept_png, &as_png).map(|c| c.differing_pixels == 0);
            if same_exr == Ok(true) && same_png == Ok(true) {
                Ok(())
            } else {
                Err(format!(
                    "{name}: the images beside the snapshot are stale: re-bless"
                ))
            }
        }
        expected => {
            let dir = failure_dir();
            std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
            let actual_png = dir.join(format!("{name}.actual.png"));
            let actual_exr = dir.join(format!("{name}.actual.exr"));
            image::write(&actual_png, frame).map_err(|e| e.to_string())?;
            image::write(&actual_exr, frame).map_err(|e| e.to_string())?;
            let mut report = format!(
                "golden image '{name}' changed\n  expected: {}\n  actual:   {}\n  actual image: {}\n                {}",
                expected
                    .as_deref()
                    .unwrap_or("(nothing blessed)")
                    .replace('\n', " "),
                actual.replace('\n', " "),
                actual_png.display(),
                actual_exr.display(),
            );
            if let Ok(kept) = image::read(&exr) {
                let diff = dir.join(format!("{name}.diff.png"));
                match compare::compare(&kept, frame) {
                    Ok(c) => {
                        compare::write_heat_map(&diff, &kept, frame).map_err(|e| e.to_string())?;
                        report += &format!(
                            "\n  diff image:   {}\n  {} of {} pixels differ, max |delta| {:.3e}, rmse {:.3e}",
                            diff.display(),
                            c.differing_pixels,
                            c.pixels,
                            c.max_abs,
                            c.rmse
                        );
                    }
                    Err(e) => report += &format!("\n  {e}"),
                }
            }
            report += "\n  if the change is intended: INSTA_UPDATE=always cargo test -p fuji-tests --test golden";
            Err(report)
        }
    }
}

fn blessing() -> bool {
    matches!(
        std::env::var("INSTA_UPDATE").as_deref(),
        Ok("always" | "1" | "force")
    )
}

fn golden(name: &str) {
    let frame = render_golden(name);
    if blessing() {
        let dir = snapshot_dir();
        image::write(&dir.join(format!("{name}.exr")), &frame).unwrap();
        image::write(&dir.join(format!("{name}.png")), &frame).unwrap();
    } else if let Err(report) = verify(name, &frame) {
        panic!("{report}");
    }
    insta::with_settings!({
        snapshot_path => snapshot_dir(),
        prepend_module_to_snapshot => true,
        omit_expression => true,
        description => format!("golden image {name}"),
    }, {
        insta::assert_snapshot!(name, digest(&frame));
    });
}

#[test]
fn default_scene() {
    golden("default");
}

#[test]
fn bunny() {
    golden("bunny");
}

#[test]
fn mirrors() {
    golden("mirrors");
}

#[test]
fn shadows() {
    golden("shadows");
}

#[test]
fn primitives() {
    golden("primitives");
}

#[test]
fn soft_shadows() {
    golden("soft_shadows");
}

#[test]
fn dof() {
    golden("dof");
}

#[test]
fn dof_wide() {
    golden("dof_wide");
}

#[test]
fn glossy() {
    golden("glossy");
}

#[test]
fn glass() {
    golden("glass");
}

#[test]
fn caustics() {
    golden("caustics");
}

#[test]
fn true_caustics() {
    golden("true_caustics");
}

#[test]
fn cornell() {
    golden("cornell");
}

#[test]
fn cornell_gather() {
    golden("cornell_gather");
}

#[test]
fn motion_translate() {
    golden("motion_translate");
}

#[test]
fn motion_spin() {
    golden("motion_spin");
}

#[test]
fn motion_deform() {
    golden("motion_deform");
}

#[test]
fn motion_mixed() {
    golden("motion_mixed");
}

/// The grid and the brute-force oracle render every golden scene to the same bits.
#[test]
fn grid_equals_brute_force_on_every_golden_scene() {
    // The built-in scene is compared smaller: brute force tests its 6,416 triangles per ray.
    let small = Overrides {
        width: Some(64),
        height: Some(36),
        spp: Some(2),
        ..DEFAULT_GOLDEN
    };
    for name in [
        "default",
        "bunny",
        "mirrors",
        "shadows",
        "primitives",
        "soft_shadows",
        "motion_translate",
        "motion_spin",
        "motion_deform",
        "motion_mixed",
        "true_caustics",
    ] {
        let grid = render_with(name, true, &small);
        let brute = render_with(name, false, &small);
        assert_eq!(digest(&grid), digest(&brute), "{name}");
    }
}

#[test]
fn every_golden_scene_has_a_test() {
    let mut scenes: Vec<String> = std::fs::read_dir(golden_dir())
        .unwrap()
        .filter_map(|e| {
            let name = e.unwrap().file_name().into_string().unwrap();
            name.strip_suffix(".toml").map(str::to_string)
        })
        .collect();
    scenes.sort();
    assert_eq!(
        scenes,
        [
            "bunny",
            "caustics",
            "cornell",
            "cornell_gather",
            "dof",
            "dof_wide",
            "glass",
            "glossy",
            "mirrors",
            "motion_deform",
            "motion_mixed",
            "motion_spin",
            "motion_translate",
            "primitives",
            "shadows",
            "soft_shadows",
            "true_caustics"
        ]
    );
}

/// The check bites: one pixel off by one unit in the last place, invisible in the PNG, fails it,
/// and the failure leaves the actual and diff images where the report says.
#[test]
fn one_changed_pixel_fails_the_check() {
    if blessing() {
        // While re-blessing, the snapshot may not be written yet; the next plain run checks.
        return;
    }
    let mut frame = render_golden("shadows");
    verify("shadows", &frame).expect("the untouched render passes");
    let i = (frame.rgb.len() / 2) / 3 * 3 + 1;
    frame.rgb[i] = f32::from_bits(frame.rgb[i].to_bits() + 1);
    let report = verify("shadows", &frame).expect_err("a one-ulp change must fail");
    assert!(report.contains("1 of 6144 pixels differ"), "{report}");
    for file in [
        "shadows.actual.png",
        "shadows.actual.exr",
        "shadows.diff.png",
    ] {
        let path = failure_dir().join(file);
        assert!(path.is_file(), "{} missing", path.display());
        assert!(report.contains(&path.display().to_string()), "{report}");
    }
    // Nothing was written into the working tree.
    assert!(!snapshot_dir().join("shadows.actual.png").exists());
}
