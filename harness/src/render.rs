//! Parallel tile rendering.
//!
//! The image is cut into square tiles that `rayon` renders on a pool of the requested size; each
//! tile goes through the kernel's `render_tile` into its own buffer and is then copied into the
//! frame. Since every pixel is a pure function of the scene and its coordinates, the frame is the
//! same bits for any thread count and any completion order. The ray counters are integers, so
//! their sum does not depend on order either.

use crate::error::{Error, Result};
use fuji_kernel::render::{Tile, render_tile, tiles};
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

/// How to run a render.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Options {
    /// Worker threads; `None` for one per core.
    pub threads: Option<usize>,
    /// Show a progress bar (only ever drawn when stderr is a terminal).
    pub progress: bool,
}

/// Renders the whole image of `scene`.
pub fn render(scene: &Scene, options: &Options) -> Result<(Frame, RayStats)> {
    let settings = scene.settings();
    let all: Vec<Tile> = tiles(settings.width, settings.height, TILE_SIZE).collect();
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

    let rendered: Vec<(Tile, Vec<f32>, RayStats)> = pool.install(|| {
        all.par_iter()
            .map(|&tile| {
                let mut buf = vec![0.0f32; tile.buffer_len()];
                let stats = render_tile(scene, tile, &mut buf)
                    .map_err(|e| Error::Render(format!("{e:?}")))?;
                bar.inc(1);
                Ok((tile, buf, stats))
            })
            .collect::<Result<Vec<_>>>()
    })?;
    bar.finish_and_clear();

    let mut frame = Frame::new(settings.width, settings.height);
    let mut stats = RayStats::default();
    for (tile, buf, s) in &rendered {
        frame.paste(*tile, buf);
        stats = stats + *s;
    }
    Ok((frame, stats))
}
