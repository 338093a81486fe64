//! Mixed nodes merge into the same bits: `fuji` built for aarch64 and run under qemu-user
//! renders half of the pieces of a scene, the host's `fuji` the other half, and the merged
//! image is byte for byte the host's single-process render. The Cornell box (photon maps, the
//! scanline pass) and a lens scene (traced camera rays).
//!
//! Needs qemu-user and the aarch64 `fuji` in `FUJI_AARCH64_FUJI`, built from this tree with
//! `cargo build --profile test --target aarch64-unknown-linux-gnu -p fuji-harness --bin fuji`
//! (the target, Debian's cross linker: see `.cargo/config.toml`). `.ci/run` installs the tools
//! and builds it. A cross build of every dependency takes minutes, so the test does not start
//! one itself: without the binary or qemu it says in one line what it skipped and how to get
//! it, and passes; with `FUJI_REQUIRE_ALL_TESTS` set it fails instead.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The aarch64 `fuji`, or what is missing, each with the command that provides it.
fn aarch64_fuji() -> Result<PathBuf, Vec<(&'static str, &'static str)>> {
    let mut missing = Vec::new();
    let qemu = Command::new("qemu-aarch64")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !qemu {
        missing.push(("qemu-aarch64", "apt-get install qemu-user"));
    }
    // An ELF for machine 183 (AArch64): a host binary here would prove nothing.
    let is_aarch64 = |p: &PathBuf| {
        std::fs::read(p)
            .is_ok_and(|b| b.starts_with(b"\x7fELF") && b.get(18..20) == Some(&[183, 0]))
    };
    let binary = std::env::var_os("FUJI_AARCH64_FUJI")
        .map(PathBuf::from)
        .filter(is_aarch64);
    if binary.is_none() {
        missing.push((
            "an aarch64 fuji (an AArch64 ELF) in FUJI_AARCH64_FUJI",
            "cargo build --profile test --target aarch64-unknown-linux-gnu -p fuji-harness \
             --bin fuji, then FUJI_AARCH64_FUJI=target/aarch64-unknown-linux-gnu/debug/fuji",
        ));
    }
    match binary {
        Some(b) if missing.is_empty() => Ok(b),
        _ => Err(missing),
    }
}

#[track_caller]
fn check(out: Output, what: &str) {
    assert!(
        out.status.success(),
        "{what} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn aarch64_and_host_pieces_merge_into_the_hosts_render() {
    let arm = match aarch64_fuji() {
        Ok(arm) => arm,
        Err(missing) => {
            let what: Vec<String> = missing
                .iter()
                .map(|(tool, install)| format!("{tool} (install: {install})"))
                .collect();
            let message = format!(
                "aarch64_and_host_pieces_merge_into_the_hosts_render skipped: missing {}",
                what.join(", ")
            );
            assert!(
                std::env::var_os("FUJI_REQUIRE_ALL_TESTS").is_none(),
                "{message}, and FUJI_REQUIRE_ALL_TESTS is set"
            );
            let _ = writeln!(std::io::stderr(), "{message}");
            return;
        }
    };
    let host = PathBuf::from(env!("CARGO_BIN_EXE_fuji"));
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for name in ["cornell", "dof"] {
        let scene = root()
            .join(format!("golden/{name}.toml"))
            .display()
            .to_string();
        let size = ["--width", "48", "--height", "40"];
        let render = |fuji: &Path, extra: &[&str]| {
            let mut cmd = if fuji == host {
                Command::new(fuji)
            } else {
                let mut c = Command::new("qemu-aarch64");
                c.args(["-L", "/usr/aarch64-linux-gnu"]).arg(fuji);
                c
            };
            cmd.current_dir(d)
                .arg("render")
                .arg(&scene)
                .args(size)
                .args(extra);
            cmd.output().expect("fuji runs")
        };
        check(render(&host, &["-o", "single.exr"]), "the host's render");
        for k in 0..4 {
            let fuji = if k % 2 == 0 { &arm } else { &host };
            let tile = format!("{k}/4");
            let out = format!("{name}-{k}.exr");
            check(
                render(fuji, &["--tile", &tile, "-o", &out]),
                &format!("piece {tile}"),
            );
        }
        let parts: Vec<String> = (0..4).map(|k| format!("{name}-{k}.exr")).collect();
        let merged = Command::new(&host)
            .current_dir(d)
            .arg("merge")
            .args(&parts)
            .args(["-o", "merged.exr"])
            .output()
            .expect("fuji runs");
        check(merged, "the merge");
        assert!(
            std::fs::read(d.join("merged.exr")).unwrap()
                == std::fs::read(d.join("single.exr")).unwrap(),
            "{name}: aarch64 and host pieces merged into other bytes than the host's render"
        );
    }
}
