//! A render is a pure function of (scene, settings, seed): not of the thread count, nor of the
//! order or size of the tiles, on every golden scene. (Debug against release builds, other CPUs
//! and the Cortex-M4F are checked by `.ci/run`'s `tools/profiles/run.sh`, the aarch64 golden run
//! and `embedded.rs`; the rules themselves are listed in `docs/determinism.md`.)

use fuji_harness::accel::Accels;
use fuji_harness::build::{Built, Overrides, Source};
use fuji_harness::render::{self, Options, Primary};
use fuji_kernel::render::{Tile, render_tile, tiles};
use std::path::Path;

mod common;
use common::golden_names;

const SMALL: Overrides = Overrides {
    width: Some(40),
    height: Some(28),
    spp: Some(2),
    seed: None,
    grid_density: None,
    motion_stages: None,
};

fn built(name: &str) -> Built {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../golden/{name}.toml"));
    Source::read(&path).unwrap().build(&SMALL).unwrap()
}

fn bits(rgb: &[f32]) -> Vec<u32> {
    rgb.iter().map(|v| v.to_bits()).collect()
}

/// 1, 2 and 7 threads, traced and with the scanline pass where it applies: the same bits.
#[test]
fn thread_count_changes_no_bit() {
    for name in golden_names() {
        let b = built(&name);
        let accels = Accels::build(&b, true).unwrap();
        let scene = accels.scene(&b).unwrap();
        for primary in [Primary::Ray, Primary::Auto] {
            let frames: Vec<Vec<u32>> = [1, 2, 7]
                .into_iter()
                .map(|threads| {
                    let options = Options {
                        threads: Some(threads),
                        primary,
                        ..Options::default()
                    };
                    bits(&render::render(&scene, &options).unwrap().0.rgb)
                })
                .collect();
            assert_eq!(
                frames[0], frames[1],
                "{name} {primary:?}: 1 against 2 threads"
            );
            assert_eq!(
                frames[0], frames[2],
                "{name} {primary:?}: 1 against 7 threads"
            );
        }
    }
}

/// Tiles rendered last to first, and tiles of another size, assemble into the harness's frame
/// bit for bit.
#[test]
fn tile_order_and_size_change_no_bit() {
    for name in golden_names() {
        let b = built(&name);
        let accels = Accels::build(&b, true).unwrap();
        let scene = accels.scene(&b).unwrap();
        let reference = bits(&render::render(&scene, &Options::default()).unwrap().0.rgb);
        let (w, h) = (b.settings.width, b.settings.height);
        for size in [16, 7] {
            let mut all: Vec<Tile> = tiles(w, h, size).collect();
            all.reverse();
            let mut rgb = vec![0.0f32; (w * h * 3) as usize];
            for tile in all {
                let mut out = vec![0.0f32; tile.buffer_len()];
                render_tile(&scene, tile, &mut out).unwrap();
                for row in 0..tile.height {
                    let src = (row * tile.width * 3) as usize;
                    let dst = (((tile.y + row) * w + tile.x) * 3) as usize;
                    let n = (tile.width * 3) as usize;
                    rgb[dst..dst + n].copy_from_slice(&out[src..src + n]);
                }
            }
            assert_eq!(bits(&rgb), reference, "{name}: reversed tiles of {size}");
        }
    }
}
