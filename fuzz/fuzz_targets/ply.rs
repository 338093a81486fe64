//! Any bytes as a PLY mesh.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(dir) = tempfile::tempdir() else {
        return;
    };
    let path = dir.path().join("m.ply");
    if std::fs::write(&path, data).is_ok() {
        let _ = fuji_harness::ply::load_ply(&path);
    }
});
