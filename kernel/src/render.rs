//! Rendering any rectangle of the image into a caller-provided buffer.
//!
//! Each pixel is a pure function of the scene and its own coordinates: its samples are keyed by
//! (seed, pixel index in the whole image, sample index), summed in sample order and divided by the
//! sample count. Tiles therefore compose into the same bits whatever their size, order or thread.

use crate::sampler::{DIM_LENS, DIM_PIXEL, DIM_TIME, PixelSampler};
use crate::scene::Scene;
use crate::shade::radiance;
use crate::stats::RayStats;
use glam::Vec3;

/// A rectangle of the image, in pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    /// Left column.
    pub x: u32,
    /// Top row.
    pub y: u32,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

impl Tile {
    /// The number of `f32` a buffer for this tile holds: three per pixel.
    pub fn buffer_len(&self) -> usize {
        self.width as usize * self.height as usize * 3
    }
}

/// The tiles of at most `size x size` pixels that cover a `width x height` image, row by row.
pub fn tiles(width: u32, height: u32, size: u32) -> impl Iterator<Item = Tile> {
    let size = size.max(1);
    let rows = height.div_ceil(size);
    let cols = width.div_ceil(size);
    (0..rows).flat_map(move |r| {
        (0..cols).map(move |c| {
            let x = c * size;
            let y = r * size;
            Tile {
                x,
                y,
                width: size.min(width - x),
                height: size.min(height - y),
            }
        })
    })
}

/// Why a tile could not be rendered.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum RenderError {
    /// The tile reaches outside the image.
    TileOutOfImage,
    /// The buffer does not hold exactly three `f32` per tile pixel.
    BufferLength {
        /// What the tile needs.
        expected: usize,
        /// What was given.
        actual: usize,
    },
}

/// The linear RGB value of pixel `(x, y)`.
pub fn render_pixel(scene: &Scene, x: u32, y: u32, stats: &mut RayStats) -> Vec3 {
    let settings = scene.settings();
    let pixel = y.wrapping_mul(settings.width).wrapping_add(x);
    let mut sum = Vec3::ZERO;
    for s in 0..settings.spp {
        let sampler = PixelSampler::new(settings.seed, pixel, s, settings.spp);
        let [jx, jy] = sampler.stratified_2d(DIM_PIXEL);
        let time = sampler.stratified_1d(DIM_TIME);
        let camera = scene.camera();
        let ray = if camera.has_lens() {
            camera.lens_ray(
                x as f32 + jx,
                y as f32 + jy,
                time,
                sampler.disc_point(DIM_LENS),
            )
        } else {
            camera.ray(x as f32 + jx, y as f32 + jy, time)
        };
        stats.camera += 1;
        // Camera rays cull back faces, as reflection and shadow rays in air do.
        let l = radiance(scene, ray.culling(true), &sampler, stats);
        if l.is_finite() {
            sum += l;
        } else {
            stats.non_finite_samples += 1;
        }
    }
    sum / settings.spp as f32
}

/// Renders `tile` of `scene` into `out`, row-major linear RGB, three `f32` per pixel.
pub fn render_tile(scene: &Scene, tile: Tile, out: &mut [f32]) -> Result<RayStats, RenderError> {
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
