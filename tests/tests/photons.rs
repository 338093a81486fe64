//! Photon maps end to end: the Cornell box bleeds colour (its white walls take the tint of the red
//! and green walls beside them) only with the global map, and the maps are the same bits at any
//! thread count.

use fuji_harness::accel::Accels;
use fuji_harness::build::{Built, Overrides, Source};
use fuji_harness::render::{self, Frame, Options};
use std::path::Path;

fn cornell(photons: bool) -> Built {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../golden/cornell.toml");
    let overrides = Overrides {
        width: Some(48),
        height: Some(48),
        spp: Some(8),
        ..Overrides::default()
    };
    let mut built = Source::read(&path).unwrap().build(&overrides).unwrap();
    if !photons {
        built.photons.count = 0;
    }
    built
}

fn render_built(built: &Built, threads: usize) -> (Frame, Accels) {
    let accels = Accels::build(built, true).unwrap();
    let frame = {
        let scene = accels.scene(built).unwrap();
        let options = Options {
            threads: Some(threads),
            ..Options::default()
        };
        render::render(&scene, &options).unwrap().0
    };
    (frame, accels)
}

/// The mean colour of the pixels in columns `xs` and rows `ys`.
fn patch(frame: &Frame, xs: std::ops::Range<u32>, ys: std::ops::Range<u32>) -> [f64; 3] {
    let mut sum = [0.0f64; 3];
    let mut n = 0.0;
    for y in ys {
        for x in xs.clone() {
            let i = ((y * frame.width + x) * 3) as usize;
            for (c, s) in sum.iter_mut().enumerate() {
                *s += f64::from(frame.rgb[i + c]);
            }
            n += 1.0;
        }
    }
    sum.map(|s| s / n)
}

/// The upper back wall beside the red wall (image left) and beside the green one (right).
fn back_wall(frame: &Frame) -> ([f64; 3], [f64; 3]) {
    (patch(frame, 11..14, 12..16), patch(frame, 34..37, 12..16))
}

#[test]
fn the_global_map_bleeds_colour_onto_the_white_walls() {
    let (direct, _) = render_built(&cornell(false), 2);
    let (lit, accels) = render_built(&cornell(true), 2);
    assert!(!accels.photons.global.is_empty() && !accels.photons.caustic.is_empty());
    let red_green = |c: [f64; 3]| c[0] / c[1];
    let (dl, dr) = back_wall(&direct);
    let (ll, lr) = back_wall(&lit);
    // Direct light alone: the white wall is the same white on both sides.
    assert!(
        (red_green(dl) / red_green(dr) - 1.0).abs() < 0.03,
        "{dl:?} {dr:?}"
    );
    // With the global map: redder beside the red wall, greener beside the green one.
    assert!(red_green(ll) > 1.15 * red_green(lr), "{ll:?} {lr:?}");
    // And brighter: interreflected light adds to the direct.
    assert!(ll[0] > dl[0] && lr[1] > dr[1]);
}

#[test]
fn photon_maps_do_not_depend_on_threads() {
    let built = cornell(true);
    let (a, pa) = render_built(&built, 1);
    let (b, pb) = render_built(&built, 2);
    let bits = |v: &[fuji_kernel::photon::Photon]| {
        v.iter()
            .flat_map(|p| p.position.to_array().into_iter().chain(p.power.to_array()))
            .map(f32::to_bits)
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&pa.photons.global), bits(&pb.photons.global));
    assert_eq!(bits(&pa.photons.caustic), bits(&pb.photons.caustic));
    assert_eq!(
        a.rgb.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        b.rgb.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
}
