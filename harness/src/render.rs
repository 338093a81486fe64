//! Parallel tile rendering.
//!
//! The image is cut into square tiles that `rayon` renders on a pool of the requested size; each
//! tile goes through the kernel's `render_tile` into its own buffer and is then copied into the
//! frame. Since every pixel is a pure function of the scene and its coordinates, the frame is the
//! same bits for any thread count and any completion order. The ray counters are integers, so
//! their sum does not depend on order either.

use crate::error::{Error, Result};
use crate::memory;
use crate::region::Region;
use fuji_kernel::raster::{self, TileBuffers};
use fuji_kernel::render::{Tile, render_tile, render_tile_scanline, scanline_applies, tiles};
use fuji_kernel::scene::Scene;
use fuji_kernel::stats::RayStats;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::io::IsTerminal;

/// The side of a render tile, in pixels.
pub const TILE_SIZE: u32 = 16;

/// A linear RGB image, row-major, three `f32` per pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height * 3` values.
    pub rgb: Vec<f32>,
}

impl Frame {
    /// A black frame.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            rgb: vec![0.0; width as usize * height as usize * 3],
        }
    }

    /// The RGB value of pixel `(x, y)`, if it exists.
    pub fn pixel(&self, x: u32, y: u32) -> Option<[f32; 3]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = (y as usize * self.width as usize + x as usize) * 3;
        self.rgb.get(i..i + 3).map(|p| [p[0], p[1], p[2]])
    }

    /// Copies `part`, the pixels of `region`, into this frame.
    pub fn paste_region(&mut self, region: &Region, part: &Frame) {
        let tile = Tile {
            x: region.x0,
            y: region.y0,
            width: part.width,
            height: part.height,
        };
        self.paste(tile, &part.rgb);
    }

    fn paste(&mut self, tile: Tile, data: &[f32]) {
        let w = tile.width as usize * 3;
        for (row, src) in data.chunks_exact(w).enumerate() {
            let y = tile.y as usize + row;
            let start = (y * self.width as usize + tile.x as usize) * 3;
            if let Some(dst) = self.rgb.get_mut(start..start + w) {
                dst.copy_from_slice(src);
            }
        }
    }
}

/// How primary visibility is found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Primary {
    /// Camera rays are traced.
    #[default]
    Ray,
    /// The scanline pass finds what each camera sample sees (pinhole cameras on static scenes;
    /// other scenes are traced).
    Scanline,
    /// The scanline pass where it applies, tracing elsewhere.
    Auto,
}

impl Primary {
    /// Whether `scene` is rendered with the scanline pass under this choice.
    pub fn uses_scanline(self, scene: &Scene) -> bool {
        self != Primary::Ray && scanline_applies(scene)
    }
}

/// How to run a render.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Options {
    /// Worker threads; `None` for one per core.
    pub threads: Option<usize>,
    /// Show a progress bar (only ever drawn when stderr is a terminal).
    pub progress: bool,
    /// How primary visibility is found.
    pub primary: Primary,
    /// Render only this rectangle (the whole image for `None`); the frame is its size.
    pub region: Option<Region>,
    /// The most bytes of scanline buffers per worker ([`SCANLINE_BUDGET`] for `None`).
    pub scanline_budget: Option<usize>,
}

/// The static triangles each tile's samples may see, in triangle order: the bins of the scanline
/// pass, one per tile of [`tiles`] at [`TILE_SIZE`]. Runs on the current `rayon` pool.
pub fn bin_triangles(scene: &Scene) -> Vec<Vec<u32>> {
    let s = scene.settings();
    bin_triangles_in(scene, &Region::whole(s.width, s.height))
}

/// [`bin_triangles`], filling only the bins of tiles that hold a pixel of `region` (the others
/// stay empty).
pub fn bin_triangles_in(scene: &Scene, region: &Region) -> Vec<Vec<u32>> {
    let s = scene.settings();
    let cols = s.width.div_ceil(TILE_SIZE) as usize;
    let rows = s.height.div_ceil(TILE_SIZE) as usize;
    let mut bins = vec![Vec::new(); cols * rows];
    // Projected in parallel (the collect keeps triangle order), binned in order.
    let rects: Vec<Option<[u32; 4]>> = (0..scene.triangles().len() as u32)
        .into_par_iter()
        .map(|i| raster::screen_rect(scene, i))
        .collect();
    for (i, rect) in (0u32..).zip(rects) {
        let Some([x0, y0, x1, y1]) = rect else {
            continue;
        };
        // Inclusive pixel bounds, cut to the region.
        let (x0, y0) = (x0.max(region.x0), y0.max(region.y0));
        let (x1, y1) = (
            x1.min(region.x1.saturating_sub(1)),
            y1.min(region.y1.saturating_sub(1)),
        );
        if x0 > x1 || y0 > y1 {
            continue;
        }
        for ty in (y0 / TILE_SIZE) as usize..=(y1 / TILE_SIZE) as usize {
            for tx in (x0 / TILE_SIZE) as usize..=(x1 / TILE_SIZE) as usize {
                if let Some(bin) = bins.get_mut(ty * cols + tx) {
                    bin.push(i);
                }
            }
        }
    }
    bins
}

/// Primary visibility of the whole image by the scanline pass (one thread): per camera sample,
/// tile by tile as [`tiles`] orders them, pixel by pixel within a tile, the visible triangle or
/// [`raster::NONE`].
pub fn scanline_visibility(scene: &Scene) -> Result<Vec<u32>> {
    let s = scene.settings();
    let bins = bin_triangles(scene);
    let mut all = Vec::new();
    for (i, tile) in tiles(s.width, s.height, TILE_SIZE).enumerate() {
        let n = raster::buffer_len(&tile, s.spp);
        let (mut samples, mut depth, mut visible) = (vec![[0; 2]; n], vec![0.0; n], vec![0; n]);
        let mut offsets = vec![[0.0; 2]; n];
        let mut buf = TileBuffers {
            samples: &mut samples,
            offsets: &mut offsets,
            depth: &mut depth,
            visible: &mut visible,
        };
        let candidates = bins.get(i).map_or(&[][..], Vec::as_slice);
        raster::rasterize_tile(scene, &tile, candidates, &mut buf)
            .map_err(|e| Error::Render(format!("{e}")))?;
        all.extend_from_slice(&visible);
    }
    Ok(all)
}

/// [`scanline_visibility`] by ray casting every camera sample (one thread), in the same order.
pub fn traced_visibility(scene: &Scene) -> Result<Vec<u32>> {
    let s = scene.settings();
    let mut all = Vec::new();
    for tile in tiles(s.width, s.height, TILE_SIZE) {
        let mut visible = vec![0; raster::buffer_len(&tile, s.spp)];
        fuji_kernel::render::traced_visibility(scene, tile, &mut visible)
            .map_err(|e| Error::Render(format!("{e}")))?;
        all.extend(visible);
    }
    Ok(all)
}

/// Bytes the scanline pass keeps per camera sample: its position, subpixel offset, depth and
/// visible triangle.
const SCANLINE_BYTES_PER_SAMPLE: usize = 16 + 8 + 8 + 4;

/// The most bytes of scanline buffers one worker holds. A tile whose samples need more is
/// rasterized in strips (a pixel does not depend on the tile it is rendered in), so a render at
/// any sample count needs a bounded amount of memory per thread.
pub const SCANLINE_BUDGET: usize = 16 << 20;

/// `tile` cut into strips of at most `pixels` pixels: bands of whole rows, or pieces of one row
/// when a row holds more.
fn strips(tile: Tile, pixels: usize) -> Vec<Tile> {
    let pixels = pixels.max(1);
    let (w, h) = (tile.width as usize, tile.height as usize);
    if w * h <= pixels {
        return vec![tile];
    }
    let mut out = Vec::new();
    if pixels >= w {
        let rows = (pixels / w) as u32;
        let mut y = 0;
        while y < tile.height {
            let height = rows.min(tile.height - y);
            out.push(Tile {
                y: tile.y + y,
                height,
                ..tile
            });
            y += height;
        }
    } else {
        let cols = pixels as u32;
        for row in 0..tile.height {
            let mut x = 0;
            while x < tile.width {
                let width = cols.min(tile.width - x);
                out.push(Tile {
                    x: tile.x + x,
                    y: tile.y + row,
                    width,
                    height: 1,
                });
                x += width;
            }
        }
    }
    out
}

/// Renders one tile (the `index`-th of [`tiles`]) into a fresh buffer.
fn render_one(
    scene: &Scene,
    tile: Tile,
    index: usize,
    bins: Option<&[Vec<u32>]>,
    budget: usize,
) -> Result<(Vec<f32>, RayStats)> {
    let fail = |e: fuji_kernel::render::RenderError| Error::Render(format!("{e}"));
    let mut buf = memory::zeroed::<f32>(tile.buffer_len(), "a tile")?;
    let Some(bins) = bins else {
        let stats = render_tile(scene, tile, &mut buf).map_err(fail)?;
        return Ok((buf, stats));
    };
    let spp = scene.settings().spp.max(1) as usize;
    let per_pixel = spp * SCANLINE_BYTES_PER_SAMPLE;
    let pieces = strips(tile, budget / per_pixel);
    let largest = pieces
        .iter()
        .map(|t| raster::buffer_len(t, scene.settings().spp))
        .max()
        .unwrap_or(0);
    let mut samples = memory::zeroed::<[i64; 2]>(largest, "scanline samples")?;
    let mut offsets = memory::zeroed::<[f32; 2]>(largest, "scanline offsets")?;
    let mut depth = memory::zeroed::<f64>(largest, "scanline depths")?;
    let mut visible = memory::zeroed::<u32>(largest, "scanline visibility")?;
    let candidates = bins.get(index).map_or(&[][..], Vec::as_slice);
    if let [only] = pieces.as_slice() {
        let mut buffers = TileBuffers {
            samples: &mut samples,
            offsets: &mut offsets,
            depth: &mut depth,
            visible: &mut visible,
        };
        let stats =
            render_tile_scanline(scene, *only, candidates, &mut buffers, &mut buf).map_err(fail)?;
        return Ok((buf, stats));
    }
    let mut stats = RayStats::default();
    let mut strip = Vec::new();
    for piece in pieces {
        let n = raster::buffer_len(&piece, scene.settings().spp);
        let mut buffers = TileBuffers {
            samples: &mut samples[..n],
            offsets: &mut offsets[..n],
            depth: &mut depth[..n],
            visible: &mut visible[..n],
        };
        strip.clear();
        strip.resize(piece.buffer_len(), 0.0);
        stats = stats
            + render_tile_scanline(scene, piece, candidates, &mut buffers, &mut strip)
                .map_err(fail)?;
        // Into the tile's buffer, row by row.
        let w = piece.width as usize * 3;
        for (row, src) in strip.chunks_exact(w).enumerate() {
            let y = (piece.y - tile.y) as usize + row;
            let start = (y * tile.width as usize + (piece.x - tile.x) as usize) * 3;
            if let Some(dst) = buf.get_mut(start..start + w) {
                dst.copy_from_slice(src);
            }
        }
    }
    Ok((buf, stats))
}

/// The tiles of [`tiles`] at [`TILE_SIZE`] cut to `region`, each with its index among all the
/// image's tiles (the index of its scanline bin). A pixel's value does not depend on the tile
/// it is rendered in, so these give the region's part of the full render.
pub fn region_tiles(width: u32, height: u32, region: &Region) -> Vec<(usize, Tile)> {
    tiles(width, height, TILE_SIZE)
        .enumerate()
        .filter_map(|(i, t)| {
            let whole = Region {
                x0: t.x,
                y0: t.y,
                x1: t.x + t.width,
                y1: t.y + t.height,
            };
            whole.intersection(region).map(|r| {
                (
                    i,
                    Tile {
                        x: r.x0,
                        y: r.y0,
                        width: r.width(),
                        height: r.height(),
                    },
                )
            })
        })
        .collect()
}

/// Renders the image of `scene`, or the region of `options` alone.
pub fn render(scene: &Scene, options: &Options) -> Result<(Frame, RayStats)> {
    let settings = scene.settings();
    let region = options
        .region
        .unwrap_or(Region::whole(settings.width, settings.height));
    region
        .check(settings.width, settings.height)
        .map_err(|message| Error::Argument {
            flag: "--region",
            message,
        })?;
    let all = region_tiles(settings.width, settings.height, &region);
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = options.threads {
        builder = builder.num_threads(n);
    }
    let pool = builder
        .build()
        .map_err(|e| Error::Render(format!("cannot start threads: {e}")))?;

    let bar = if options.progress && std::io::stderr().is_terminal() {
        let bar =
            ProgressBar::with_draw_target(Some(all.len() as u64), ProgressDrawTarget::stderr());
        if let Ok(style) = ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} tiles, ETA {eta}",
        ) {
            bar.set_style(style);
        }
        bar
    } else {
        ProgressBar::hidden()
    };

    let bins = options
        .primary
        .uses_scanline(scene)
        .then(|| pool.install(|| bin_triangles_in(scene, &region)));
    let rendered: Vec<(Tile, Vec<f32>, RayStats)> = pool.install(|| {
        all.par_iter()
            .map(|&(index, tile)| {
                let budget = options.scanline_budget.unwrap_or(SCANLINE_BUDGET);
                let (buf, stats) = render_one(scene, tile, index, bins.as_deref(), budget)?;
                bar.inc(1);
                Ok((tile, buf, stats))
            })
            .collect::<Result<Vec<_>>>()
    })?;
    bar.finish_and_clear();

    let mut frame = Frame {
        width: region.width(),
        height: region.height(),
        rgb: memory::zeroed(region.pixels() as usize * 3, "the image")?,
    };
    let mut stats = RayStats::default();
    for (tile, buf, s) in &rendered {
        let local = Tile {
            x: tile.x - region.x0,
            y: tile.y - region.y0,
            ..*tile
        };
        frame.paste(local, buf);
        stats = stats + *s;
    }
    Ok((frame, stats))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_cover_a_tile_once_within_their_size() {
        let tile = Tile {
            x: 32,
            y: 16,
            width: 16,
            height: 11,
        };
        for pixels in [0, 1, 5, 16, 40, 176, 1000] {
            let s = strips(tile, pixels);
            let mut seen = [0u8; 16 * 11];
            for t in &s {
                assert!(s.len() == 1 || t.width as usize * t.height as usize <= pixels.max(1));
                for y in t.y..t.y + t.height {
                    for x in t.x..t.x + t.width {
                        seen[((y - 16) * 16 + (x - 32)) as usize] += 1;
                    }
                }
            }
            assert!(seen.iter().all(|&n| n == 1), "{pixels}: {s:?}");
        }
    }
}
