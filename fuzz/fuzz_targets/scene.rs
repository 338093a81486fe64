//! Any bytes as a scene file: parsed and built (meshes it names are read from the working
//! folder), at a small image size so that a valid scene builds quickly, its geometry held to
//! 1 GiB (half the run's memory limit: a scene beyond is refused, as a larger one is by the
//! default limit). An error is fine; a panic, an abort, a hang or unbounded memory is a bug.
#![no_main]

use fuji_harness::build::{Overrides, Source};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let overrides = Overrides {
        width: Some(8),
        height: Some(8),
        spp: Some(1),
        ..Overrides::default()
    };
    let _ = Source::inline("fuzz.toml", text).build_within(&overrides, 1 << 30);
});
