//! `fuji rays` end to end: NumPy rays in, the kernel's answers out, the same bytes on any thread
//! count, and a clear error for every bad file.

use fuji_harness::{mesh, study};
use fuji_kernel::Vec3;
use fuji_kernel::brute;
use fuji_kernel::ray::Ray;
use fuji_kernel::rng::Stream;
use npyz::WriterBuilder;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn fuji(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fuji"))
        .args(args)
        .output()
        .expect("fuji runs")
}

fn suzanne() -> PathBuf {
    study::models_dir().join("suzanne.obj")
}

/// Writes `rows` (each `cols` floats) as a float32 `.npy` of shape `(rows, cols)`.
fn write_npy(path: &Path, values: &[f32], cols: u64) {
    let mut buf = Vec::new();
    let mut w = npyz::WriteOptions::new()
        .default_dtype()
        .shape(&[values.len() as u64 / cols, cols])
        .writer(&mut buf)
        .begin_nd()
        .unwrap();
    w.extend(values.iter().copied()).unwrap();
    w.finish().unwrap();
    std::fs::write(path, buf).unwrap();
}

fn triangles() -> Vec<fuji_kernel::triangle::Triangle> {
    mesh::triangles(&mesh::load_obj(&suzanne()).unwrap())
}

/// `n` rays as `(n, 6)` rows: chords through Suzanne's box, and every seventh straight down the
/// z axis (axis-parallel) from in front of her.
fn rays(n: u32) -> Vec<f32> {
    let b = study::bounds(&triangles());
    let chords = study::chords(&b, n);
    let mut v = Vec::new();
    for (k, c) in chords.iter().enumerate() {
        let (origin, dir) = if k % 7 == 0 {
            let s = Stream::new(21, k as u32, 0);
            let x = b.min.x + (b.max.x - b.min.x) * s.uniform(0);
            let y = b.min.y + (b.max.y - b.min.y) * s.uniform(1);
            (Vec3::new(x, y, b.max.z + 1.0), -Vec3::Z)
        } else {
            (c.origin, c.dir)
        };
        v.extend(origin.to_array());
        v.extend(dir.to_array());
    }
    v
}

fn read_npz<T: npyz::Deserialize>(path: &Path, name: &str) -> Vec<T> {
    let mut npz = npyz::npz::NpzArchive::open(path).unwrap();
    npz.by_name(name).unwrap().unwrap().into_vec().unwrap()
}

#[test]
fn answers_equal_brute_force_on_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("rays.npy");
    let values = rays(3000);
    write_npy(&input, &values, 6);
    let mut outs = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.path().join(format!("hits{threads}.npz"));
        let o = fuji(&[
            "rays",
            suzanne().to_str().unwrap(),
            "--rays",
            input.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--threads",
            threads,
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let said = String::from_utf8_lossy(&o.stdout).to_string();
        assert!(
            said.contains("3000 rays") && said.contains("Mrays/s"),
            "{said}"
        );
        outs.push(out);
    }
    assert_eq!(
        std::fs::read(&outs[0]).unwrap(),
        std::fs::read(&outs[1]).unwrap(),
        "the thread count changed a byte"
    );
    let tris = triangles();
    let index: Vec<i32> = read_npz(&outs[0], "index");
    let t: Vec<f32> = read_npz(&outs[0], "t");
    let u: Vec<f32> = read_npz(&outs[0], "u");
    let v: Vec<f32> = read_npz(&outs[0], "v");
    let mut hits = 0;
    for (k, row) in values.chunks(6).enumerate() {
        let ray = Ray::new(
            Vec3::new(row[0], row[1], row[2]),
            Vec3::new(row[3], row[4], row[5]),
        );
        match brute::closest_hit(&tris, &ray) {
            Some(h) => {
                hits += 1;
                assert_eq!(index[k], h.index as i32, "ray {k}");
                assert_eq!(
                    [t[k], u[k], v[k]].map(f32::to_bits),
                    [h.t, h.b[1], h.b[2]].map(f32::to_bits),
                    "ray {k}"
                );
            }
            None => assert!(index[k] == -1 && t[k].is_nan(), "ray {k}"),
        }
    }
    assert!(
        hits > 300,
        "only {hits} rays hit: the test would prove little"
    );
}

#[test]
fn intervals_any_hits_and_untraceable_rays() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("rays.npy");
    // Straight at the centre of Suzanne's box from in front: a hit; the same with an interval
    // that ends before her box; a NaN origin; a NaN interval.
    let b = study::bounds(&triangles());
    let c = (b.min + b.max) * 0.5;
    let z = b.max.z + 1.0;
    let rows = [
        [c.x, c.y, z, 0.0, 0.0, -1.0, 0.0, f32::INFINITY],
        [c.x, c.y, z, 0.0, 0.0, -1.0, 0.0, 0.5],
        [f32::NAN, c.y, z, 0.0, 0.0, -1.0, 0.0, f32::INFINITY],
        [c.x, c.y, z, 0.0, 0.0, -1.0, f32::NAN, 9.0],
    ];
    write_npy(&input, rows.as_flattened(), 8);
    let out = dir.path().join("any.npz");
    let o = fuji(&[
        "rays",
        suzanne().to_str().unwrap(),
        "--rays",
        input.to_str().unwrap(),
        "--any",
        "--out",
        out.to_str().unwrap(),
    ]);
    let said = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        said.contains("1 hit") && said.contains("2 not traceable"),
        "{said}"
    );
    let hit: Vec<u8> = read_npz(&out, "hit");
    assert_eq!(hit, [1, 0, 0, 0]);
}

#[test]
fn bad_ray_files_are_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name);
    // float64 instead of float32.
    let mut buf = Vec::new();
    let mut w = npyz::WriteOptions::new()
        .default_dtype()
        .shape(&[1, 6])
        .writer(&mut buf)
        .begin_nd()
        .unwrap();
    w.extend([0.0f64; 6]).unwrap();
    w.finish().unwrap();
    std::fs::write(p("f64.npy"), &buf).unwrap();
    // Five columns.
    write_npy(&p("five.npy"), &[0.0; 10], 5);
    // Cut short.
    write_npy(&p("whole.npy"), &rays(10), 6);
    let whole = std::fs::read(p("whole.npy")).unwrap();
    std::fs::write(p("short.npy"), &whole[..whole.len() - 7]).unwrap();
    std::fs::write(p("text.npy"), "origin,direction\n").unwrap();
    std::fs::create_dir(p("folder.npy")).unwrap();
    let cases = [
        ("f64.npy", "float32"),
        ("five.npy", "shape"),
        ("short.npy", "truncated"),
        ("text.npy", "not a NumPy"),
        ("folder.npy", "not a regular file"),
        ("missing.npy", "cannot read"),
    ];
    for (name, needle) in cases {
        let o = fuji(&[
            "rays",
            suzanne().to_str().unwrap(),
            "--rays",
            p(name).to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        assert!(!o.status.success(), "{name} was accepted");
        assert!(err.contains(name) && err.contains(needle), "{name}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{name}: {err}");
    }
    // The answers never overwrite an input.
    let o = fuji(&[
        "rays",
        suzanne().to_str().unwrap(),
        "--rays",
        p("whole.npy").to_str().unwrap(),
        "--out",
        p("whole.npy").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert_eq!(std::fs::read(p("whole.npy")).unwrap(), whole);
}
