//! Ray sets and scenes shared by the benchmarks and studies (`benches/`, `examples/`), so that
//! every measurement of the grid uses the same workloads.

use crate::mesh;
use fuji_kernel::Vec3;
use fuji_kernel::aabb::Aabb;
use fuji_kernel::camera::Camera;
use fuji_kernel::ray::Ray;
use fuji_kernel::rng::Stream;
use fuji_kernel::triangle::Triangle;
use std::path::{Path, PathBuf};

/// The repository's folder of public meshes, `assets/models/` (see its `README.md`).
pub fn models_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/models")
}

/// The triangles of the mesh `name` in [`models_dir`] (object space).
pub fn model(name: &str) -> Result<Vec<Triangle>, String> {
    let path = models_dir().join(name);
    let m = mesh::load_obj(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(mesh::triangles(&m))
}

/// The bounding box of `triangles`.
pub fn bounds(triangles: &[Triangle]) -> Aabb {
    triangles
        .iter()
        .fold(Aabb::EMPTY, |b, t| b.grow(t.v[0]).grow(t.v[1]).grow(t.v[2]))
}

/// `n` incoherent rays: chords between random points of `b` grown by a fifth on every side.
pub fn chords(b: &Aabb, n: u32) -> Vec<Ray> {
    let e = b.extent();
    let lo = b.min - e * 0.2;
    (0..n)
        .map(|k| {
            let s = Stream::new(77, k, 0);
            let p = |d| lo + e * 1.4 * Vec3::new(s.uniform(d), s.uniform(d + 1), s.uniform(d + 2));
            let (a, c) = (p(0), p(3));
            Ray::new(a, c - a)
        })
        .collect()
}

/// `side x side` coherent camera rays: a pinhole view of the whole of `b` from the front.
pub fn camera_rays(b: &Aabb, side: u32) -> Vec<Ray> {
    let centre = (b.min + b.max) * 0.5;
    let size = b.extent().max_element();
    let eye = centre + Vec3::new(0.0, 0.0, 2.5 * size);
    match Camera::look_at(eye, centre, Vec3::Y, 30.0, side, side, [0.0; 2]) {
        Ok(cam) => (0..side * side)
            .map(|i| cam.ray((i % side) as f32 + 0.5, (i / side) as f32 + 0.5, 0.0))
            .collect(),
        Err(_) => Vec::new(),
    }
}

/// The median of `values` (the upper one of an even count), NaN last; NaN for none.
pub fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values.get(values.len() / 2).copied().unwrap_or(f64::NAN)
}
