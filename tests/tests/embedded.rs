//! The same bits on a Cortex-M4F: the firmware of `tests/embedded` is built for
//! `thumbv7em-none-eabihf`, run on an emulated MPS2-AN386 board under `qemu-system-arm`, and the
//! hash it prints for each golden scene (rendered at 32x32 from static buffers, no allocator) must
//! equal the hash of the same scene rendered here.
//!
//! Needs the `thumbv7em-none-eabihf` target and `qemu-system-arm` (`.ci/run` installs both).
//! Without them the test says in one line what it skipped and what installs it, and passes;
//! with `FUJI_REQUIRE_ALL_TESTS` set (as `.ci/run` sets it) a missing tool fails it instead.

use fuji_harness::accel::Accels;
use fuji_harness::build::{Overrides, Source};
use fuji_harness::render::{self, Options};
use sha2::{Digest, Sha256};
use std::io::Write;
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

/// The tools this test needs that are missing, each with the command that installs it.
fn missing_tools() -> Vec<(&'static str, &'static str)> {
    let mut missing = Vec::new();
    let target = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).contains("thumbv7em-none-eabihf"))
        .unwrap_or(false);
    if !target {
        missing.push((
            "the thumbv7em-none-eabihf target",
            "rustup target add thumbv7em-none-eabihf",
        ));
    }
    let qemu = Command::new("qemu-system-arm")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !qemu {
        missing.push(("qemu-system-arm", "apt-get install qemu-system-arm"));
    }
    missing
}

#[test]
fn cortex_m4f_renders_the_hosts_bits() {
    let missing = missing_tools();
    if !missing.is_empty() {
        let what: Vec<String> = missing
            .iter()
            .map(|(tool, install)| format!("{tool} (install: {install})"))
            .collect();
        let message = format!(
            "cortex_m4f_renders_the_hosts_bits skipped: missing {}",
            what.join(", ")
        );
        assert!(
            std::env::var_os("FUJI_REQUIRE_ALL_TESTS").is_none(),
            "{message}, and FUJI_REQUIRE_ALL_TESTS is set"
        );
        // Past the test harness's capture, so a plain `cargo test` shows it.
        let _ = writeln!(std::io::stderr(), "{message}");
        return;
    }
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
