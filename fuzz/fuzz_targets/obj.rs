//! Any bytes as an OBJ mesh (and the same bytes as its MTL library).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(dir) = tempfile::tempdir() else {
        return;
    };
    let obj = dir.path().join("m.obj");
    if std::fs::write(&obj, data).is_err()
        || std::fs::write(dir.path().join("m.mtl"), data).is_err()
    {
        return;
    }
    let _ = fuji_harness::mesh::load_obj(&obj);
});
