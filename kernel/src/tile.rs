//! Rectangles of the image: the unit of work of a render, whatever thread or machine takes it.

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
