//! Parts merge into the same bytes as one render: on every golden scene, the image cut into 7
//! balanced pieces (bands), each piece rendered on its own and written as a part, merges into
//! an EXR and a PNG byte-identical to the files of the single render; so does a cut into more
//! pieces than the image has rows (bands cut into columns) on a scanline, a lens and a motion
//! scene. The CLI's own round trip is in the
//! harness's `farm` tests.

use fuji_harness::accel::Accels;
use fuji_harness::build::{Built, Overrides, Source};
use fuji_harness::part::{self, PartMeta, PartSettings, PartStats};
use fuji_harness::region::{Piece, pieces};
use fuji_harness::render::{self, Options, Primary};
use fuji_harness::{image, merge};
use std::path::{Path, PathBuf};

mod common;
use common::golden_names;

fn built(name: &str) -> Built {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../golden/{name}.toml"));
    Source::read(&path)
        .unwrap()
        .build(&Overrides::default())
        .unwrap()
}

/// The bytes `image::write` gives `frame` as `name` in `dir`.
fn written(dir: &Path, name: &str, frame: &render::Frame) -> Vec<u8> {
    let path = dir.join(name);
    image::write(&path, frame).unwrap();
    std::fs::read(path).unwrap()
}

#[test]
fn pieces_merge_into_the_bytes_of_one_render_on_every_golden_scene() {
    let dir = tempfile::tempdir().unwrap();
    for name in golden_names() {
        let b = built(&name);
        let accels = Accels::build(&b, true).unwrap();
        let scene = accels.scene(&b).unwrap();
        let options = Options {
            primary: Primary::Auto,
            ..Options::default()
        };
        let (full, _) = render::render(&scene, &options).unwrap();
        let exr = written(dir.path(), &format!("{name}.exr"), &full);
        let png = written(dir.path(), &format!("{name}.png"), &full);
        let (w, h) = (b.settings.width, b.settings.height);
        let fine = ["shadows", "dof", "motion_spin"].contains(&name.as_str());
        let counts = if fine { vec![7, h + 5] } else { vec![7] };
        for count in counts {
            let parts_dir = dir.path().join(format!("{name}-{count}"));
            std::fs::create_dir(&parts_dir).unwrap();
            let mut paths: Vec<PathBuf> = Vec::new();
            for (index, region) in (0..).zip(pieces(w, h, count).unwrap()) {
                let (frame, _) = render::render(
                    &scene,
                    &Options {
                        region: Some(region),
                        ..options
                    },
                )
                .unwrap();
                let meta = PartMeta {
                    format: part::FORMAT.to_string(),
                    fuji: fuji_kernel::VERSION.to_string(),
                    scene: name.clone(),
                    digest: part::scene_digest(&b),
                    settings: PartSettings {
                        width: w,
                        height: h,
                        spp: b.settings.spp,
                        seed: b.settings.seed,
                        primary: "auto".to_string(),
                    },
                    region,
                    piece: Some(Piece { index, count }),
                    stats: PartStats::default(),
                };
                let path = parts_dir.join(format!("{index:04}.exr"));
                part::write(&path, &meta, &frame).unwrap();
                paths.push(path);
            }
            // Given in reverse order: the merge does not depend on it.
            paths.reverse();
            let (merged, report) = merge::merge(&paths, Some(count)).unwrap();
            assert_eq!(report.parts.len(), count as usize);
            assert!(
                written(dir.path(), "merged.exr", &merged) == exr,
                "{name}: {count} pieces merged into another EXR"
            );
            assert!(
                written(dir.path(), "merged.png", &merged) == png,
                "{name}: {count} pieces merged into another PNG"
            );
        }
    }
}
