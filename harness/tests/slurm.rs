//! A render farm on a real Slurm: a golden scene submitted through `fuji farm slurm --submit
//! --wait` as 4 and as 7 array tasks, each a `fuji render --tile`, merged by the dependent job
//! into the bytes of a single-process render (EXR for 4, PNG for 7). The Cornell box: every task
//! traces the same photon maps.
//!
//! Needs a Slurm that answers `sinfo`: `tools/slurm/local-cluster.sh start` runs one on this
//! machine (and `.ci/run` does). Without one the test says in one line what it skipped and how
//! to start one, and passes; with `FUJI_REQUIRE_ALL_TESTS` set it fails instead.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Why no Slurm can take jobs here, if none can.
fn no_slurm() -> Option<String> {
    let out = Command::new("sinfo").args(["-h", "-o", "%a %T"]).output();
    match out {
        Err(_) => Some("sbatch and sinfo are not installed".to_string()),
        Ok(o) if !o.status.success() => Some("sinfo reaches no Slurm controller".to_string()),
        Ok(o) => {
            let text = String::from_utf8_lossy(&o.stdout);
            let usable = text.lines().any(|l| {
                l.starts_with("up") && ["idle", "mixed", "allocated"].iter().any(|s| l.contains(s))
            });
            (!usable).then(|| format!("no partition is up with a usable node ({})", text.trim()))
        }
    }
}

fn fuji(dir: &Path, args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_fuji"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("the fuji binary runs");
    assert!(
        out.status.success(),
        "fuji {args:?} failed:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn slurm_array_tasks_merge_into_the_bytes_of_one_render() {
    if let Some(why) = no_slurm() {
        let message = format!(
            "slurm_array_tasks_merge_into_the_bytes_of_one_render skipped: {why} (start one: \
             tools/slurm/local-cluster.sh start, then export the SLURM_CONF it prints)"
        );
        assert!(
            std::env::var_os("FUJI_REQUIRE_ALL_TESTS").is_none(),
            "{message}, and FUJI_REQUIRE_ALL_TESTS is set"
        );
        let _ = writeln!(std::io::stderr(), "{message}");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = root().join("golden/cornell.toml").display().to_string();
    fuji(d, &["render", &scene, "-o", "single.exr"]);
    fuji(d, &["render", &scene, "-o", "single.png"]);
    for (tasks, out, single) in [
        ("4", "four.exr", "single.exr"),
        ("7", "seven.png", "single.png"),
    ] {
        let printed = fuji(
            d,
            &[
                "farm", "slurm", &scene, "--tasks", tasks, "-o", out, "--submit", "--wait",
            ],
        );
        assert!(printed.contains("submitted render array"), "{printed}");
        let parts =
            std::fs::read_dir(d.join(Path::new(out).with_extension("farm").join("parts/0000")))
                .unwrap()
                .count();
        assert_eq!(parts.to_string(), tasks, "one part per task");
        assert!(
            std::fs::read(d.join(out)).unwrap() == std::fs::read(d.join(single)).unwrap(),
            "{tasks} Slurm tasks merged into other bytes than one render"
        );
    }
}
