//! Rendering any rectangle of the image into a caller-provided buffer.
//!
//! Each pixel is a pure function of the scene and its own coordinates: its samples are keyed by
//! (seed, pixel index in the whole image, sample index), summed in sample order and divided by the
//! sample count. Tiles therefore compose into the same bits whatever their size, order or thread.

use crate::integrator::Integrator;
use crate::raster::RasterError;
use crate::ray::Ray;
use crate::sampler::{Cmj, DIM_LENS, DIM_PIXEL, DIM_TIME, PixelSampler, ScrambledCmj};
use crate::scene::Scene;
use crate::shade::{radiance, radiance_from};
use crate::stats::RayStats;
use crate::triangle::ShearedRay;
use glam::Vec3;

pub use crate::tile::{Tile, tiles};

/// Why a tile could not be rendered.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum RenderError {
    /// The tile reaches outside the image.
    TileOutOfImage,
    /// The scanline pass refused its buffers.
    Raster(RasterError),
    /// The buffer does not hold exactly three `f32` per tile pixel.
    BufferLength {
        /// What the tile needs.
        expected: usize,
        /// What was given.
        actual: usize,
    },
}

impl core::fmt::Display for RenderError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::TileOutOfImage => f.write_str("the tile reaches outside the image"),
            Self::Raster(e) => write!(f, "scanline pass: {e}"),
            Self::BufferLength { expected, actual } => write!(
                f,
                "the tile's buffer must hold {expected} floats (three per pixel), not {actual}"
            ),
        }
    }
}

impl core::error::Error for RenderError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            Self::Raster(e) => Some(e),
            _ => None,
        }
    }
}

/// The lens and time samples per pixel sample that this scene uses: the settings' for a camera
/// with a lens and a scene that moves, 1 where the effect is absent.
pub fn subsamples(scene: &Scene) -> (u32, u32) {
    let settings = scene.settings();
    let lens = if scene.camera().has_lens() {
        settings.lens_samples
    } else {
        1
    };
    let time = if scene.motion().is_empty() {
        1
    } else {
        settings.time_samples
    };
    (lens, time)
}

/// The camera rays per pixel: samples per pixel times the lens and time samples each uses.
pub fn rays_per_pixel(scene: &Scene) -> u32 {
    let (lens, time) = subsamples(scene);
    scene.settings().spp * lens * time
}

/// Camera ray `s` of pixel `(x, y)` (of [`rays_per_pixel`]), and its sampler. Ray `s` is time
/// sample `s % T` of lens sample `(s / T) % L` of pixel sample `s / (L T)`: the subpixel position
/// is stratified over the pixel samples, the lens point over all `spp L` lens samples, the time
/// over all `spp T` time samples (in a static scene, where no instant differs from another, the
/// shutter's opening). With `L = T = 1` ray `s` is pixel sample `s`. Camera rays cull back faces,
/// as reflection and shadow rays in air do.
pub fn camera_sample(scene: &Scene, x: u32, y: u32, s: u32) -> (Ray, PixelSampler) {
    CameraSamples::new(scene, x, y).sample(scene, s)
}

/// What the camera rays of one pixel share, worked out once for all of them: the pixel's
/// scramble of the subpixel pattern and that pattern's grid.
struct CameraSamples {
    rays: CameraRays,
    subpixel: ScrambledCmj,
}

impl CameraSamples {
    fn new(scene: &Scene, x: u32, y: u32) -> Self {
        let settings = scene.settings();
        let rays = CameraRays::new(scene, x, y);
        let subpixel_key =
            PixelSampler::new(settings.seed, rays.pixel, 0, 1).pattern_key(DIM_PIXEL);
        Self {
            rays,
            subpixel: Cmj::new(settings.spp).scrambled(subpixel_key),
        }
    }

    /// [`camera_sample`] `s` of this pixel.
    fn sample(&self, scene: &Scene, s: u32) -> (Ray, PixelSampler) {
        self.rays.sample_at(scene, s, self.offset(s))
    }

    /// The subpixel offset of camera sample `s` of this pixel.
    fn offset(&self, s: u32) -> [f32; 2] {
        self.subpixel.point(s / (self.rays.lens * self.rays.time))
    }
}

/// What the camera rays of one pixel share besides the subpixel pattern: enough to build a ray
/// whose offset is already known, as the scanline pass knows it.
struct CameraRays {
    x: u32,
    y: u32,
    pixel: u32,
    lens: u32,
    time: u32,
}

impl CameraRays {
    fn new(scene: &Scene, x: u32, y: u32) -> Self {
        let (lens, time) = subsamples(scene);
        Self {
            x,
            y,
            pixel: y.wrapping_mul(scene.settings().width).wrapping_add(x),
            lens,
            time,
        }
    }

    /// [`camera_sample`] `s` of this pixel, whose subpixel offset `[jx, jy]` is already known.
    /// Inlined into the pixel loops: called, it returned its ray through memory, written field
    /// by field and read back in wider pieces, a stall at every sample.
    #[inline(always)]
    fn sample_at(&self, scene: &Scene, s: u32, [jx, jy]: [f32; 2]) -> (Ray, PixelSampler) {
        let settings = scene.settings();
        let (l, t) = (self.lens, self.time);
        let spp = settings.spp;
        let (ls, ts) = (s / t, (s / (l * t)) * t + s % t);
        let at =
            |index: u32, count: u32| PixelSampler::new(settings.seed, self.pixel, index, count);
        // Nothing moves in a static scene, so no instant of the shutter differs from another
        // there: its rays take the opening instant and skip the time pattern.
        let time = if scene.motion().is_empty() {
            0.0
        } else {
            at(ts, spp * t).stratified_1d(DIM_TIME)
        };
        let camera = scene.camera();
        let (x, y) = (self.x as f32 + jx, self.y as f32 + jy);
        let ray = if camera.has_lens() {
            camera.lens_ray(x, y, time, at(ls, spp * l).disc_point(DIM_LENS))
        } else {
            camera.ray(x, y, time)
        };
        (ray.culling(true), at(s, spp * l * t))
    }
}

/// A pixel's value from its samples' radiances, added in sample order: their sum, non-finite
/// ones counted and replaced by black, divided by the count. Samples so bright that their sum
/// overflows are averaged term by term instead, so a pixel is always finite.
struct PixelMean {
    rays: u32,
    inv: f32,
    sum: Vec3,
    /// The mean summed term by term, for the pixel whose plain sum overflows.
    scaled: Vec3,
}

impl PixelMean {
    fn new(rays: u32) -> Self {
        Self {
            rays,
            inv: 1.0 / rays as f32,
            sum: Vec3::ZERO,
            scaled: Vec3::ZERO,
        }
    }

    #[inline(always)]
    fn add(&mut self, l: Vec3, stats: &mut RayStats) {
        if l.is_finite() {
            self.sum += l;
            self.scaled += l * self.inv;
        } else {
            stats.non_finite_samples += 1;
        }
    }

    fn mean(&self) -> Vec3 {
        let mean = self.sum / self.rays as f32;
        if mean.is_finite() {
            mean
        } else {
            self.scaled.min(Vec3::splat(f32::MAX))
        }
    }
}

/// Pixel `(x, y)` from its samples' radiances given by `sample(ray, sampler)` ([`PixelMean`]).
fn pixel_of(
    scene: &Scene,
    x: u32,
    y: u32,
    stats: &mut RayStats,
    mut sample: impl FnMut(Ray, &PixelSampler, &mut RayStats) -> Vec3,
) -> Vec3 {
    let rays = rays_per_pixel(scene);
    let mut mean = PixelMean::new(rays);
    let samples = CameraSamples::new(scene, x, y);
    for s in 0..rays {
        let (ray, sampler) = samples.rays.sample_at(scene, s, samples.offset(s));
        stats.camera += 1;
        let l = sample(ray, &sampler, stats);
        mean.add(l, stats);
    }
    mean.mean()
}

/// The linear RGB value of pixel `(x, y)`, every camera ray traced.
pub fn render_pixel(scene: &Scene, x: u32, y: u32, stats: &mut RayStats) -> Vec3 {
    match scene.settings().integrator {
        Integrator::Whitted => pixel_of(scene, x, y, stats, |ray, sampler, stats| {
            radiance(scene, ray, sampler, stats)
        }),
        #[cfg(feature = "path")]
        Integrator::Path(limits) => pixel_of(scene, x, y, stats, |ray, sampler, stats| {
            crate::path::radiance(scene, ray, limits, sampler, stats)
        }),
        // Refused by `Scene::new`.
        #[cfg(not(feature = "path"))]
        Integrator::Path(_) => Vec3::ZERO,
    }
}

/// Pixel `(x, y)` by the scanline pass's `visible` triangles of its samples, whose subpixel
/// offsets the pass drew (`offsets`), each sample bit for bit what the ray path gives it
/// ([`PixelMean`]): a sample that sees nothing is the background, with no camera ray; any other
/// is its own ray's hit with its visible triangle (watertight test), shaded as the ray path
/// shades it, or the traced ray where it misses that triangle (an edge tie). The pixel's rays
/// are set up at its first sample that sees a triangle.
fn scanline_pixel(
    scene: &Scene,
    x: u32,
    y: u32,
    visible: &[u32],
    offsets: &[[f32; 2]],
    stats: &mut RayStats,
) -> Vec3 {
    // The scanline pass takes only pinhole cameras on static scenes: one camera ray per pixel
    // sample.
    let rays = rays_per_pixel(scene);
    let mut mean = PixelMean::new(rays);
    let mut camera: Option<CameraRays> = None;
    for s in 0..rays {
        stats.camera += 1;
        let v = visible
            .get(s as usize)
            .copied()
            .unwrap_or(crate::raster::NONE);
        if v == crate::raster::NONE {
            mean.add(scene.settings().background, stats);
            continue;
        }
        let offset = match offsets.get(s as usize) {
            Some(&offset) => offset,
            None => CameraSamples::new(scene, x, y).offset(s),
        };
        let (ray, sampler) = camera
            .get_or_insert_with(|| CameraRays::new(scene, x, y))
            .sample_at(scene, s, offset);
        let hit = scene
            .triangles()
            .get(v as usize)
            .and_then(|tri| ShearedRay::new(&ray).intersect(tri, v));
        let l = match hit {
            Some(hit) => radiance_from(scene, ray, hit, &sampler, stats),
            None => radiance(scene, ray, &sampler, stats),
        };
        mean.add(l, stats);
    }
    mean.mean()
}

/// Renders `tile` with primary visibility from the scanline pass: `candidates` are the static
/// triangles binned to the tile, `buffers` the tile's per-sample storage. For a pinhole camera on
/// a scene without moving triangles; any other scene is traced ([`render_tile`]).
pub fn render_tile_scanline(
    scene: &Scene,
    tile: Tile,
    candidates: &[u32],
    buffers: &mut crate::raster::TileBuffers,
    out: &mut [f32],
) -> Result<RayStats, RenderError> {
    if !scanline_applies(scene) {
        return render_tile(scene, tile, out);
    }
    check(scene, &tile, out)?;
    crate::raster::rasterize_tile(scene, &tile, candidates, buffers)
        .map_err(RenderError::Raster)?;
    let mut stats = RayStats::default();
    let spp = scene.settings().spp as usize;
    let mut pixels = out.chunks_exact_mut(3);
    let mut k = 0usize;
    for y in tile.y..tile.y + tile.height {
        for x in tile.x..tile.x + tile.width {
            let samples = k * spp..(k + 1) * spp;
            let visible = buffers.visible.get(samples.clone()).unwrap_or(&[]);
            let offsets = buffers.offsets.get(samples).unwrap_or(&[]);
            let c = scanline_pixel(scene, x, y, visible, offsets, &mut stats);
            if let Some(px) = pixels.next() {
                px.copy_from_slice(&c.to_array());
            }
            k += 1;
        }
    }
    Ok(stats)
}

/// Whether the scanline pass can find this scene's primary visibility: an image of at most
/// [`MAX_SCANLINE_SIZE`](crate::raster::MAX_SCANLINE_SIZE) pixels a side, a pinhole camera, no
/// moving triangles (depth of field and motion blur are traced) and the ray tracer (the path
/// tracer is a reference, traced throughout).
pub fn scanline_applies(scene: &Scene) -> bool {
    let s = scene.settings();
    s.width.max(s.height) <= crate::raster::MAX_SCANLINE_SIZE
        && !scene.camera().has_lens()
        && scene.motion().is_empty()
        && scene.settings().integrator == Integrator::Whitted
}

fn check(scene: &Scene, tile: &Tile, out: &[f32]) -> Result<(), RenderError> {
    let settings = scene.settings();
    let inside = u64::from(tile.x) + u64::from(tile.width) <= u64::from(settings.width)
        && u64::from(tile.y) + u64::from(tile.height) <= u64::from(settings.height);
    if !inside {
        return Err(RenderError::TileOutOfImage);
    }
    if out.len() != tile.buffer_len() {
        return Err(RenderError::BufferLength {
            expected: tile.buffer_len(),
            actual: out.len(),
        });
    }
    Ok(())
}

/// Renders `tile` of `scene` into `out`, row-major linear RGB, three `f32` per pixel.
pub fn render_tile(scene: &Scene, tile: Tile, out: &mut [f32]) -> Result<RayStats, RenderError> {
    check(scene, &tile, out)?;
    let mut stats = RayStats::default();
    let mut pixels = out.chunks_exact_mut(3);
    for y in tile.y..tile.y + tile.height {
        for x in tile.x..tile.x + tile.width {
            let c = render_pixel(scene, x, y, &mut stats);
            if let Some(px) = pixels.next() {
                px.copy_from_slice(&c.to_array());
            }
        }
    }
    Ok(stats)
}

/// The primary visibility of `tile` by ray casting: per camera sample (pixel by pixel, samples in
/// order, as [`raster::TileBuffers`](crate::raster::TileBuffers) lays them out), the index of the
/// triangle its camera ray hits first, or [`raster::NONE`](crate::raster::NONE). What the
/// scanline pass is compared with, and timed against.
pub fn traced_visibility(
    scene: &Scene,
    tile: Tile,
    visible: &mut [u32],
) -> Result<(), RenderError> {
    let spp = scene.settings().spp;
    let n = crate::raster::buffer_len(&tile, spp);
    if visible.len() != n {
        return Err(RenderError::BufferLength {
            expected: n,
            actual: visible.len(),
        });
    }
    check(scene, &tile, &[0.0; 0][..0]).or_else(|e| match e {
        RenderError::BufferLength { .. } => Ok(()),
        other => Err(other),
    })?;
    let mut k = 0;
    for y in tile.y..tile.y + tile.height {
        for x in tile.x..tile.x + tile.width {
            let samples = CameraSamples::new(scene, x, y);
            for s in 0..spp {
                let (ray, _) = samples.sample(scene, s);
                visible[k] = scene
                    .closest_hit(&ray)
                    .map_or(crate::raster::NONE, |h| h.index);
                k += 1;
            }
        }
    }
    Ok(())
}
