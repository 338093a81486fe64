//! The determinism rules that a reading of the source can check (`docs/determinism.md`): no fused
//! multiply-add anywhere a pixel is computed, no hash-ordered collections anywhere output is made.
//! (Transcendental functions cannot come from the platform: the kernel is `no_std`, where `f32`
//! has no `sin` or `sqrt` of its own, and glam's `libm` feature routes its own through `libm`.)

use std::path::{Path, PathBuf};

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// Every line of the crate's sources that contains one of `words`, outside comments.
fn offending(krate: &str, words: &[&str]) -> Vec<String> {
    let mut files = Vec::new();
    sources(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../{krate}/src")),
        &mut files,
    );
    files.sort();
    assert!(!files.is_empty(), "{krate} has sources");
    let mut found = Vec::new();
    for file in files {
        let text = std::fs::read_to_string(&file).unwrap();
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            if words.iter().any(|w| code.contains(w)) {
                found.push(format!("{}:{}: {}", file.display(), n + 1, line.trim()));
            }
        }
    }
    found
}

#[test]
fn the_kernel_uses_no_fused_multiply_add() {
    let found = offending(
        "kernel",
        &["mul_add", "fmaf", "fma(", "fast_math", "fadd_fast"],
    );
    assert!(found.is_empty(), "{found:#?}");
}

#[test]
fn the_kernel_and_the_harness_keep_no_hash_ordered_collections() {
    for krate in ["kernel", "harness"] {
        let found = offending(krate, &["HashMap", "HashSet"]);
        assert!(found.is_empty(), "{found:#?}");
    }
}

/// The check reads what it should: a line with the word is found, one with it in a comment is
/// not.
#[test]
fn the_scan_finds_what_it_looks_for() {
    assert!(!offending("kernel", &["pub fn render_tile("]).is_empty());
    assert!(offending("kernel", &["is how the kernel says"]).is_empty());
}

/// A failing property test records its case under `target/`, not in the work tree: every
/// `proptest!` block in the workspace names its regression file, under `target/` or one of the
/// committed files of cases that matter (which a new failure of those tests extends).
#[test]
fn property_tests_keep_their_regressions_under_target() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut files = Vec::new();
    for dir in [
        "kernel/src",
        "kernel/tests",
        "harness/src",
        "harness/tests",
        "tests/tests",
    ] {
        sources(&root.join(dir), &mut files);
    }
    files.sort();
    let mut blocks = 0;
    let mut bare = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        for (n, line) in lines.iter().enumerate() {
            if line.trim() != "proptest! {" {
                continue;
            }
            blocks += 1;
            let head = lines[n..(n + 8).min(lines.len())].join("\n");
            let committed = head.contains(".proptest-regressions\")");
            let under_target = head.contains("/proptest-regressions/");
            if !(head.contains("FileFailurePersistence::Direct") && (committed || under_target)) {
                bare.push(format!("{}:{}", file.display(), n + 1));
            }
        }
    }
    assert!(blocks >= 10, "the scan finds the property tests ({blocks})");
    assert!(
        bare.is_empty(),
        "proptest! blocks that would write beside the sources: {bare:#?}"
    );
}
