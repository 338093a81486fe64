//! Any bytes as the images `fuji compare` and `fuji merge` read: a PNG, an EXR, and a part.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(dir) = tempfile::tempdir() else {
        return;
    };
    for name in ["i.png", "i.exr"] {
        let path = dir.path().join(name);
        if std::fs::write(&path, data).is_ok() {
            let _ = fuji_harness::image::read(&path);
        }
    }
    let _ = fuji_harness::part::read(&dir.path().join("i.exr"));
});
