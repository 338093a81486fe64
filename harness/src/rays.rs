//! `fuji rays`: the kernel's ray queries as a tool. Rays come from a NumPy array, every one is
//! traced through the Fuji grid over a mesh or a scene's static triangles, and the answers go to
//! an NPZ archive, the same bytes whatever the thread count.
//!
//! Input: a `.npy` file of `float32` (either byte order) of shape `(n, 6)` (origin, direction;
//! the interval is `[0, inf)`) or `(n, 8)` (plus `tmin`, `tmax`), in C or Fortran order. A ray
//! with a non-finite origin or direction, or an interval that is not a number, is a miss, and is
//! counted. Output: `index` (`int32`, the hit triangle, -1 for a miss), `t`, `u`, `v` (`float32`,
//! the hit's parameter and the barycentrics of its second and third vertices, NaN for a miss);
//! with `--any`, `hit` (`uint8`, 1 when anything is hit) alone. Each array is deflated at the
//! fastest level: the answers' floats barely compress (1.6 to 1, against 1.7 at the default
//! level, which took three times as long, more than the tracing).

use crate::error::{Error, Result};
use crate::memory::Budget;
use crate::ordered::BuiltOrdered;
use crate::{build, mesh};
use fuji_kernel::Vec3;
use fuji_kernel::grid::{GridParams, OrderedGrid};
use fuji_kernel::ray::Ray;
use fuji_kernel::triangle::{Hit, Triangle};
use npyz::WriterBuilder;
use rayon::prelude::*;
use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The most rays one file may hold: 2^26 (67 M rays, 2.1 GiB of `(n, 8)` input).
pub const MAX_RAYS: u64 = 1 << 26;
/// Rays traced per task: the unit of parallel work, which never changes an answer.
const CHUNK: usize = 4096;

/// The rays of a file, and how many of them cannot be traced.
#[derive(Clone, Debug)]
pub struct RaySet {
    /// The rays, in file order.
    pub rays: Vec<Ray>,
    /// How many have a non-finite origin or direction, or an interval that is not a number.
    pub invalid: usize,
}

/// Whether the kernel can trace `ray`; the others are misses.
fn traceable(ray: &Ray) -> bool {
    ray.origin.is_finite() && ray.dir.is_finite() && !ray.tmin.is_nan() && !ray.tmax.is_nan()
}

/// Reads the rays of the `.npy` file at `path`.
pub fn read_rays(path: &Path) -> Result<RaySet> {
    let fail = |message: String| Error::Rays {
        path: path.to_path_buf(),
        message,
    };
    let meta = std::fs::metadata(path).map_err(|source| Error::Read {
        path: path.to_path_buf(),
        source,
    })?;
    if !meta.is_file() {
        return Err(fail("not a regular file".into()));
    }
    // The largest file a header within the limits can describe, with room for the header.
    let largest = MAX_RAYS * 8 * 4 + (1 << 20);
    if meta.len() > largest {
        return Err(fail(format!(
            "{} bytes: more than {MAX_RAYS} rays can take",
            meta.len()
        )));
    }
    let bytes = std::fs::read(path).map_err(|source| Error::Read {
        path: path.to_path_buf(),
        source,
    })?;
    parse_rays(&bytes).map_err(fail)
}

/// The rays of the `.npy` bytes `bytes`.
pub fn parse_rays(bytes: &[u8]) -> Result<RaySet, String> {
    let file = npyz::NpyFile::new(bytes).map_err(|e| format!("not a NumPy .npy file: {e}"))?;
    let header = file.header().clone();
    let shape = header.shape().to_vec();
    let (n, cols) = match shape[..] {
        [n, c] if c == 6 || c == 8 => (n, c),
        _ => {
            return Err(format!(
                "expected an array of shape (n, 6) or (n, 8), found {shape:?}"
            ));
        }
    };
    if n > MAX_RAYS {
        return Err(format!("{n} rays: more than the limit of {MAX_RAYS}"));
    }
    let descr = header.dtype().descr();
    if !matches!(descr.as_str(), "'<f4'" | "'>f4'") {
        return Err(format!("expected float32 ('<f4' or '>f4'), found {descr}"));
    }
    let data = file.into_inner();
    let want = n * cols * 4;
    if (data.len() as u64) < want {
        return Err(format!(
            "truncated: the header says {n} rays ({want} bytes of data), the file holds {}",
            data.len()
        ));
    }
    if data.len() as u64 > want {
        return Err(format!(
            "{} bytes after the {n} rays the header announces",
            data.len() as u64 - want
        ));
    }
    let reader = npyz::NpyFile::with_header(header.clone(), data)
        .data::<f32>()
        .map_err(|_| format!("expected float32 ('<f4' or '>f4'), found {descr}"))?;
    let values = reader
        .collect::<std::io::Result<Vec<f32>>>()
        .map_err(|e| format!("cannot read the data: {e}"))?;
    let (n, cols) = (n as usize, cols as usize);
    let at = |i: usize, c: usize| match header.order() {
        npyz::Order::C => values[i * cols + c],
        npyz::Order::Fortran => values[c * n + i],
    };
    let mut invalid = 0;
    let rays = (0..n)
        .map(|i| {
            let v = |c| at(i, c);
            let mut ray = Ray::new(Vec3::new(v(0), v(1), v(2)), Vec3::new(v(3), v(4), v(5)));
            if cols == 8 {
                ray = ray.with_interval(v(6), v(7));
            }
            invalid += usize::from(!traceable(&ray));
            ray
        })
        .collect();
    Ok(RaySet { rays, invalid })
}

/// The triangles `fuji rays` traces for `path`: an OBJ mesh as it is, or a scene file's static
/// triangles in world space (a scene with moving triangles is refused).
pub fn load_geometry(path: &Path) -> Result<Vec<Triangle>> {
    let is_scene = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    if !is_scene {
        let m = mesh::load(path).map_err(|message| Error::Mesh {
            scene: PathBuf::from("fuji rays"),
            mesh: path.to_path_buf(),
            message,
        })?;
        return Ok(mesh::triangles(&m));
    }
    let built = build::load(Some(path), &build::Overrides::default())?;
    if !built.motion.triangles.is_empty() {
        return Err(Error::SceneWhole {
            path: path.to_path_buf(),
            message: "fuji rays traces static triangles; this scene has moving ones".into(),
        });
    }
    Ok(built.triangles)
}

/// What tracing found, per ray in file order.
#[derive(Clone, Debug, PartialEq)]
pub enum Answers {
    /// Closest hits.
    Closest(Vec<Option<Hit>>),
    /// Whether anything is hit.
    Any(Vec<bool>),
}

impl Answers {
    /// How many rays hit something.
    pub fn hits(&self) -> usize {
        match self {
            Self::Closest(h) => h.iter().filter(|h| h.is_some()).count(),
            Self::Any(h) => h.iter().filter(|&&h| h).count(),
        }
    }

    /// The NPZ archive of the answers (see the module documentation).
    pub fn to_npz(&self) -> std::io::Result<Vec<u8>> {
        let mut npz = npyz::npz::NpzWriter::new(Cursor::new(Vec::new()));
        fn array<T: npyz::AutoSerialize + Copy>(
            npz: &mut npyz::npz::NpzWriter<Cursor<Vec<u8>>>,
            name: &str,
            values: impl ExactSizeIterator<Item = T>,
        ) -> std::io::Result<()> {
            // The zip's own clock would stamp each entry with the time of writing: a fixed
            // time keeps the archive a function of the answers.
            let options = npyz::zip::write::FileOptions::default()
                .last_modified_time(npyz::zip::DateTime::default())
                .compression_level(Some(1));
            // The array is written out whole, then compressed in one piece: the compressor's
            // cost per write (it clears its output buffer each time) made a write per element
            // cost more than the tracing.
            let mut bytes = Vec::new();
            let mut w = npyz::WriteOptions::<T>::new()
                .default_dtype()
                .shape(&[values.len() as u64])
                .writer(&mut bytes)
                .begin_nd()?;
            w.extend(values)?;
            w.finish()?;
            let zip = npz.zip_writer();
            zip.start_file(npyz::npz::file_name_from_array_name(name), options)?;
            std::io::Write::write_all(zip, &bytes)
        }
        match self {
            Self::Closest(hits) => {
                let field =
                    |f: fn(&Hit) -> f32| hits.iter().map(move |h| h.as_ref().map_or(f32::NAN, f));
                array(
                    &mut npz,
                    "index",
                    hits.iter()
                        .map(|h| h.map_or(-1, |h| i32::try_from(h.index).unwrap_or(-1))),
                )?;
                array(&mut npz, "t", field(|h| h.t))?;
                array(&mut npz, "u", field(|h| h.b[1]))?;
                array(&mut npz, "v", field(|h| h.b[2]))?;
            }
            Self::Any(hits) => array(&mut npz, "hit", hits.iter().map(|&h| u8::from(h)))?,
        }
        Ok(npz.zip_writer().finish()?.into_inner())
    }
}

/// Traces `rays` through `grid` on `threads` threads: closest hits, or with `any` whether
/// anything is hit. Untraceable rays miss.
pub fn trace(grid: &OrderedGrid, rays: &[Ray], any: bool, threads: usize) -> Result<Answers> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| Error::Render(format!("thread pool: {e}")))?;
    Ok(pool.install(|| {
        if any {
            let mut out = vec![false; rays.len()];
            out.par_chunks_mut(CHUNK)
                .zip(rays.par_chunks(CHUNK))
                .for_each(|(o, r)| {
                    for (o, r) in o.iter_mut().zip(r) {
                        *o = traceable(r) && grid.any_hit(r);
                    }
                });
            Answers::Any(out)
        } else {
            let mut out = vec![None; rays.len()];
            out.par_chunks_mut(CHUNK)
                .zip(rays.par_chunks(CHUNK))
                .for_each(|(o, r)| {
                    for (o, r) in o.iter_mut().zip(r) {
                        *o = if traceable(r) {
                            grid.closest_hit(r)
                        } else {
                            None
                        };
                    }
                });
            Answers::Closest(out)
        }
    }))
}

/// What a `fuji rays` run measured.
#[derive(Clone, Debug)]
pub struct Summary {
    /// Rays in the file.
    pub rays: usize,
    /// Rays that hit something.
    pub hits: usize,
    /// Rays that could not be traced (counted as misses).
    pub invalid: usize,
    /// Triangles traced against.
    pub triangles: usize,
    /// Grid build, milliseconds.
    pub build_ms: f64,
    /// Tracing, seconds.
    pub trace_s: f64,
}

impl Summary {
    /// Millions of rays per second.
    pub fn mrays_per_second(&self) -> f64 {
        self.rays as f64 / self.trace_s.max(1e-12) / 1e6
    }
}

/// Runs `fuji rays`: reads, builds, traces, writes `out` (when given); returns what it measured.
pub fn run(
    geometry: &Path,
    rays_path: &Path,
    any: bool,
    out: Option<&Path>,
    threads: usize,
) -> Result<Summary> {
    if let Some(out) = out {
        crate::outputs::check(&[("--out", out)], &[geometry, rays_path])?;
    }
    let set = read_rays(rays_path)?;
    let triangles = load_geometry(geometry)?;
    let start = Instant::now();
    // The grid is padded for the farthest origin the rays start from.
    let reach = set
        .rays
        .iter()
        .filter(|r| traceable(r))
        .map(|r| r.origin.abs().max_element())
        .fold(0.0f32, f32::max);
    let params = GridParams {
        reach,
        ..GridParams::DEFAULT
    };
    let grid = BuiltOrdered::build_within(&triangles, &params, "the grid", Budget::from_env())?;
    // The grid answers from its own copy of the triangles.
    let count = triangles.len();
    drop(triangles);
    let build_ms = start.elapsed().as_secs_f64() * 1e3;
    let start = Instant::now();
    let answers = trace(&grid.ordered(), &set.rays, any, threads)?;
    let trace_s = start.elapsed().as_secs_f64();
    if let Some(out) = out {
        let bytes = answers.to_npz().map_err(|e| Error::Write {
            path: out.to_path_buf(),
            source: e,
        })?;
        crate::image::write_bytes(out, &bytes)?;
    }
    Ok(Summary {
        rays: set.rays.len(),
        hits: answers.hits(),
        invalid: set.invalid,
        triangles: count,
        build_ms,
        trace_s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The archive holds no time of writing: every entry carries the zip format's fixed
    /// earliest time, so two runs write the same bytes whenever they run.
    #[test]
    fn archives_carry_no_clock() {
        for answers in [
            Answers::Closest(vec![None]),
            Answers::Any(vec![true, false]),
        ] {
            let bytes = answers.to_npz().unwrap();
            let mut zip = npyz::zip::ZipArchive::new(Cursor::new(bytes)).unwrap();
            assert!(!zip.is_empty());
            for k in 0..zip.len() {
                let entry = zip.by_index(k).unwrap();
                assert_eq!(
                    entry.last_modified().datepart(),
                    npyz::zip::DateTime::default().datepart()
                );
                assert_eq!(
                    entry.last_modified().timepart(),
                    npyz::zip::DateTime::default().timepart()
                );
            }
        }
    }
}
