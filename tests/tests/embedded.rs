//! The same bits on a Cortex-M4F: the firmware of `tests/embedded` is built for
//! `thumbv7em-none-eabihf`, run on an emulated MPS2-AN386 board under `qemu-system-arm`, and the
//! hash it prints for each golden scene (rendered at 32x32 from static buffers, no allocator) must
//! equal the hash of the same scene rendered here.
//!
//! Needs the `thumbv7em-none-eabihf` target and `qemu-system-arm` (`.ci/run` installs both).

use fuji_harness::accel::Accels;
use fuji_harness::build::{Overrides, Source};
use fuji_harness::render::{self, Options};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::process::Command;

/// What the firmware renders: the list its `build.rs` reads.
fn scenes() -> Vec<String> {
    std::fs::read_to_string(root().join("tests/embedded/scenes.txt"))
        .unwrap()
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(str::to_string)
        .collect()
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn host_hash(name: &str) -> String {
    let src = Source::read(&root().join(format!("golden/{name}.toml"))).unwrap();
    let overrides = Overrides {
        width: Some(32),
        height: Some(32),
        ..Overrides::default()
    };
    let built = src.build(&overrides).unwrap();
    let accels = Accels::build(&built, true).unwrap();
    let scene = accels.scene(&built).unwrap();
    let (frame, _) = render::render(&scene, &Options::default()).unwrap();
    let mut h = Sha256::new();
    for v in &frame.rgb {
        h.update(v.to_le_bytes());
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// Builds and runs the firmware, returning what it printed.
fn run_firmware() -> String {
    let dir = root().join("tests/embedded");
    let target = root().join("target/embedded");
    let status = Command::new(env!("CARGO"))
        .args(["build", "--release", "--quiet"])
        .current_dir(&dir)
        .env("CARGO_TARGET_DIR", &target)
        .status()
        .expect("cargo runs");
    assert!(
        status.success(),
        "the firmware builds (rustup target add thumbv7em-none-eabihf)"
    );
    let elf = target.join("thumbv7em-none-eabihf/release/fuji-firmware");
    let out = Command::new("qemu-system-arm")
        .args([
            "-cpu",
            "cortex-m4",
            "-machine",
            "mps2-an386",
            "-nographic",
            "-semihosting-config",
            "enable=on,target=native",
            "-icount",
            "shift=0",
            "-kernel",
        ])
        .arg(&elf)
        .output()
        .expect("qemu-system-arm runs (apt-get install qemu-system-arm)");
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(out.status.success(), "the firmware failed:\n{text}");
    text
}

#[test]
fn cortex_m4f_renders_the_hosts_bits() {
    let printed = run_firmware();
    let mut seen = Vec::new();
    for line in printed.lines().filter(|l| l.starts_with("scene ")) {
        let words: Vec<&str> = line.split_whitespace().collect();
        let (name, size, hash) = (words[1], words[2], words[4]);
        assert_eq!(size, "32x32", "{line}");
        assert_eq!(
            hash,
            host_hash(name),
            "{name}: the Cortex-M4F's bits differ"
        );
        seen.push(name.to_string());
    }
    let expected = scenes();
    assert!(expected.len() >= 2, "at least two scenes");
    assert_eq!(seen, expected, "every scene rendered:\n{printed}");
}
