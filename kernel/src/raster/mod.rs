//! The scanline pass: which triangle each camera sample sees, found by rasterizing rather than by
//! tracing, as the seed's hybrid engine does for primary visibility.
//!
//! A tile at a time, into caller buffers ([`TileBuffers`]): every triangle binned to the tile is
//! culled if it faces away (as camera rays cull back faces), clipped to the near plane and to a
//! guard band around the image ([`clip`]), projected with the camera, snapped to fixed point
//! (1/256 pixel) and scanned with integer edge functions at *the same sample positions the ray
//! path uses* (the pixel's correlated multi-jittered pattern, snapped alike). Integer edge
//! functions are exact, and the top-left rule gives a sample on an edge shared by two triangles
//! to exactly one of them, so a closed mesh covers every sample once per depth layer. The depth
//! test keeps, per sample, the triangle of largest interpolated `1 / z` (nearest), ties to the
//! lower index as in brute force.
//!
//! Shading then computes the hit of the sample's own camera ray with the visible triangle by the
//! watertight test ([`render_tile_scanline`](crate::render::render_tile_scanline)): wherever the
//! scanline pass and the ray caster pick the same triangle the sample is bit-identical, and a
//! sample whose ray misses its rasterized triangle (an edge tie) is traced instead.

pub mod clip;

use crate::camera::Camera;
use crate::sampler::{Cmj, DIM_PIXEL, PixelSampler};
use crate::scene::Scene;
use crate::tile::Tile;
use crate::triangle::Triangle;
use clip::Polygon;

/// Fractional bits of the fixed-point raster coordinates.
pub const SUBPIXEL_BITS: u32 = 8;
const ONE: f64 = (1u32 << SUBPIXEL_BITS) as f64;
/// The guard band, in pixels on every side of the image: geometry beyond it is clipped away, so
/// raster coordinates stay within [`MAX_RASTER`].
pub const GUARD: f64 = 1_048_576.0;
/// The largest raster coordinate, in pixels, that a scanned polygon may have: `2^22`, twice the
/// guard band around the largest image the pass takes ([`MAX_SCANLINE_SIZE`]), so fixed-point
/// coordinates stay within `2^30` and edge functions fit `i64` exactly.
pub const MAX_RASTER: f64 = 4_194_304.0;
/// The widest or tallest image the scanline pass renders, in pixels; larger images are traced.
pub const MAX_SCANLINE_SIZE: u32 = 1 << 20;
/// The near plane's distance in front of the camera, along the viewing direction.
pub const NEAR: f64 = 1e-9;
/// The visible-triangle entry of a sample that sees nothing.
pub const NONE: u32 = u32::MAX;

/// Per-sample storage of one tile: fixed-point sample positions, depths and visible triangles,
/// `width * height * spp` each, pixel by pixel, samples in order.
#[derive(Debug)]
pub struct TileBuffers<'a> {
    /// Sample positions, fixed point (written only for a tile where some triangle can be seen,
    /// [`rasterize_tile`]).
    pub samples: &'a mut [[i64; 2]],
    /// The samples' subpixel offsets as the ray path draws them (what `samples` snaps), so the
    /// shading that follows builds each camera ray without drawing its position again.
    pub offsets: &'a mut [[f32; 2]],
    /// Interpolated `1 / z` of the nearest triangle so far.
    pub depth: &'a mut [f64],
    /// The nearest triangle so far, or [`NONE`].
    pub visible: &'a mut [u32],
}

/// The number of samples of `tile` at `spp` samples per pixel: the length of each buffer.
pub fn buffer_len(tile: &Tile, spp: u32) -> usize {
    tile.width as usize * tile.height as usize * spp as usize
}

/// Why a tile could not be rasterized.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum RasterError {
    /// The tile reaches outside the image.
    TileOutOfImage,
    /// A buffer is not [`buffer_len`] long.
    BufferLength {
        /// What the tile needs.
        expected: usize,
        /// The lengths given: positions, offsets, depths, visible triangles.
        actual: [usize; 4],
    },
}

impl core::fmt::Display for RasterError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::TileOutOfImage => f.write_str("the tile reaches outside the image"),
            Self::BufferLength { expected, actual } => write!(
                f,
                "the scanline buffers must hold {expected} samples each, not {} / {} / {} / {} \
                 (positions / offsets / depths / visible triangles)",
                actual[0], actual[1], actual[2], actual[3]
            ),
        }
    }
}

impl core::error::Error for RasterError {}

/// Triangle `tri` as the rasterizer takes it: culled if it faces away from the camera, clipped,
/// projected to raster space (`x`, `y`, `1 / z`); `None` if nothing of it can be seen.
pub fn project(camera: &Camera, tri: &Triangle) -> Option<Polygon> {
    project_with(camera, tri, true)
}

/// [`project`], culling back faces or not.
pub fn project_with(camera: &Camera, tri: &Triangle, cull: bool) -> Option<Polygon> {
    if !tri.is_finite() {
        return None;
    }
    let n = tri.normal();
    let to = tri.v[0] - camera.position();
    let facing = f64::from(n.dot(to));
    // Cull only the clearly back-facing (cosine above 1e-6): near edge-on, the ray test decides
    // per sample.
    let scale2 = f64::from(n.length_squared()) * f64::from(to.length_squared());
    if (cull && facing > 0.0 && facing * facing > 1e-12 * scale2) || n == glam::Vec3::ZERO {
        return None;
    }
    let mut view = tri.v.map(|p| {
        let v = camera.to_view(p);
        [f64::from(v.x), f64::from(v.y), f64::from(v.z)]
    });
    // A finite triangle whose view coordinates overflow `f32` (one near `f32::MAX` from the
    // camera) is placed in `f64`, where they cannot.
    if !view.iter().flatten().all(|c| c.is_finite()) {
        view = tri.v.map(|p| camera.to_view_f64(p));
    }
    let mut poly = Polygon::triangle(view[0], view[1], view[2]);
    // Clipping only what crosses a plane: most triangles are wholly in front and on screen. A
    // triangle clipped by the five planes has at most eight vertices, so no clip here fails.
    if view.iter().any(|v| v[2] < NEAR) {
        // A vertex the clip makes lies on the plane; at coordinates near `f32::MAX` its rounding
        // can leave it far below it, even behind the camera, where `1 / z` would overflow. At any
        // smaller scale it rounds within a hair of the plane.
        poly = poly.clip(|v| v[2] - NEAR).ok()?.map(|&v| {
            if v[2] >= 0.5 * NEAR {
                v
            } else {
                [v[0], v[1], NEAR]
            }
        });
        if poly.len() < 3 {
            return None;
        }
    }
    let poly = poly.map(|&v| {
        let iz = 1.0 / v[2];
        let [x, y] = camera.view_to_raster_inv(v, iz);
        [x, y, iz]
    });
    let [w, h] = camera.image_size();
    let (w, h) = (f64::from(w), f64::from(h));
    let outside = |v: &clip::Vertex| {
        !(v[0] >= -GUARD && v[0] <= w + GUARD && v[1] >= -GUARD && v[1] <= h + GUARD)
    };
    let poly = if poly.vertices().iter().any(outside) {
        poly.clip(|v| v[0] + GUARD)
            .and_then(|p| p.clip(|v| w + GUARD - v[0]))
            .and_then(|p| p.clip(|v| v[1] + GUARD))
            .and_then(|p| p.clip(|v| h + GUARD - v[1]))
            .ok()?
    } else {
        poly
    };
    (poly.len() >= 3).then_some(poly)
}

/// The pixels `[x0, x1] x [y0, y1]` (inclusive, inside the image) that triangle `index` of the
/// scene may cover, for binning triangles to tiles; `None` if it covers none.
pub fn screen_rect(scene: &Scene, index: u32) -> Option<[u32; 4]> {
    let tri = scene.triangles().get(index as usize)?;
    let poly = project(scene.camera(), tri)?;
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for v in poly.vertices() {
        for a in 0..2 {
            lo[a] = lo[a].min(v[a]);
            hi[a] = hi[a].max(v[a]);
        }
    }
    let s = scene.settings();
    let size = [s.width, s.height];
    let mut r = [0u32; 4];
    for a in 0..2 {
        // A pixel's samples lie in [p, p + 1]; one pixel of margin covers the snapping.
        let first = libm::floor(lo[a]) - 1.0;
        let last = libm::floor(hi[a]) + 1.0;
        if last < 0.0 || first >= f64::from(size[a]) {
            return None;
        }
        r[a] = first.max(0.0) as u32;
        r[a + 2] = (last as u32).min(size[a] - 1);
    }
    Some(r)
}

/// `v` in fixed point, rounded half away from zero (by exact IEEE additions and truncation, no
/// library call; `|v|` stays far below `2^52`).
#[inline]
fn snap(v: f64) -> i64 {
    let x = v * ONE;
    if x >= 0.0 {
        (x + 0.5) as i64
    } else {
        -((0.5 - x) as i64)
    }
}

/// The edge function of `a -> b` at `p`: positive on its left (the inside of a positively
/// oriented triangle). Exact: coordinates stay below `2^30`.
#[inline]
fn edge(a: [i64; 2], b: [i64; 2], p: [i64; 2]) -> i64 {
    (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
}

/// Whether edge `a -> b` owns the samples exactly on it (the top-left rule): of the two
/// triangles that share an edge, running it in opposite directions, exactly one does.
#[inline]
fn owns(a: [i64; 2], b: [i64; 2]) -> bool {
    let d = [b[0] - a[0], b[1] - a[1]];
    d[1] < 0 || (d[1] == 0 && d[0] > 0)
}

#[inline]
fn covers(e: i64, owned: bool) -> bool {
    e > 0 || (e == 0 && owned)
}

/// Rasterizes the triangles `candidates` (indices into the scene's static triangles, those
/// binned to `tile`) into `buf`: clears its depths and visible triangles, then writes its sample
/// positions before the first candidate that projects onto the image. A tile none of whose
/// candidates can be seen keeps the positions and offsets it had: no sample of it sees a
/// triangle, so none needs them.
pub fn rasterize_tile(
    scene: &Scene,
    tile: &Tile,
    candidates: &[u32],
    buf: &mut TileBuffers,
) -> Result<(), RasterError> {
    let s = scene.settings();
    let n = buffer_len(tile, s.spp);
    let inside = u64::from(tile.x) + u64::from(tile.width) <= u64::from(s.width)
        && u64::from(tile.y) + u64::from(tile.height) <= u64::from(s.height);
    if !inside {
        return Err(RasterError::TileOutOfImage);
    }
    let actual = [
        buf.samples.len(),
        buf.offsets.len(),
        buf.depth.len(),
        buf.visible.len(),
    ];
    if actual != [n; 4] {
        return Err(RasterError::BufferLength {
            expected: n,
            actual,
        });
    }
    buf.depth.fill(f64::NEG_INFINITY);
    buf.visible.fill(NONE);
    let mut placed = false;
    for &index in candidates {
        let Some(tri) = scene.triangles().get(index as usize) else {
            continue;
        };
        let Some(poly) = project(scene.camera(), tri) else {
            continue;
        };
        if !placed {
            sample_positions(scene, tile, buf.samples, buf.offsets);
            placed = true;
        }
        let (depth, visible) = (&mut *buf.depth, &mut *buf.visible);
        scan(tile, s.spp, &poly, buf.samples, |k, z| {
            let d = depth[k];
            if z > d || (z == d && index < visible[k]) {
                depth[k] = z;
                visible[k] = index;
            }
        });
    }
    Ok(())
}

/// Writes the fixed-point positions of the samples of `tile` into `samples` and their subpixel
/// offsets into `offsets` (each [`buffer_len`] long): the ray path's sample positions, snapped.
pub fn sample_positions(
    scene: &Scene,
    tile: &Tile,
    samples: &mut [[i64; 2]],
    offsets: &mut [[f32; 2]],
) {
    let s = scene.settings();
    let pattern = Cmj::new(s.spp);
    let mut k = 0;
    for y in tile.y..tile.y + tile.height {
        for x in tile.x..tile.x + tile.width {
            let pixel = y.wrapping_mul(s.width).wrapping_add(x);
            let key = PixelSampler::new(s.seed, pixel, 0, 1).pattern_key(DIM_PIXEL);
            let pattern = pattern.scrambled(key);
            pattern.for_each_point(|_, [jx, jy]| {
                if let Some(slot) = samples.get_mut(k) {
                    *slot = [
                        snap(f64::from(x as f32 + jx)),
                        snap(f64::from(y as f32 + jy)),
                    ];
                }
                if let Some(slot) = offsets.get_mut(k) {
                    *slot = [jx, jy];
                }
                k += 1;
            });
        }
    }
}

/// Calls `covered(sample, 1 / z)` for every sample of `tile` (positions `samples`, `spp` per
/// pixel) that the projected polygon `poly` covers by the top-left rule.
pub fn scan(
    tile: &Tile,
    spp: u32,
    poly: &Polygon,
    samples: &[[i64; 2]],
    mut covered: impl FnMut(usize, f64),
) {
    let v = poly.vertices();
    let Some(&p0) = v.first() else {
        return;
    };
    for pair in v.get(1..).unwrap_or(&[]).windows(2) {
        fill(tile, spp, [p0, pair[0], pair[1]], samples, &mut covered);
    }
}

/// Scans one projected triangle over the tile's samples.
fn fill(
    tile: &Tile,
    spp: u32,
    v: [clip::Vertex; 3],
    samples: &[[i64; 2]],
    covered: &mut impl FnMut(usize, f64),
) {
    // Beyond the guard band's reach (a polygon a caller made), edge functions could overflow.
    let reach = |q: &clip::Vertex| q[0].abs() <= MAX_RASTER && q[1].abs() <= MAX_RASTER;
    if !v.iter().all(reach) {
        return;
    }
    let mut p = v.map(|q| [snap(q[0]), snap(q[1])]);
    let mut iz = v.map(|q| q[2]);
    let mut area = edge(p[0], p[1], p[2]);
    if area == 0 {
        return;
    }
    if area < 0 {
        p.swap(1, 2);
        iz.swap(1, 2);
        area = -area;
    }
    let own = [owns(p[1], p[2]), owns(p[2], p[0]), owns(p[0], p[1])];
    let lo = [0, 1].map(|a| p[0][a].min(p[1][a]).min(p[2][a]));
    let hi = [0, 1].map(|a| p[0][a].max(p[1][a]).max(p[2][a]));
    // Pixel p's samples lie in [p, p + 1] (snapped): the pixels from ceil(lo) - 1 to floor(hi).
    let bits = SUBPIXEL_BITS;
    let one = 1i64 << bits;
    let x0 = (((lo[0] + one - 1) >> bits) - 1).max(i64::from(tile.x));
    let x1 = (hi[0] >> bits).min(i64::from(tile.x + tile.width) - 1);
    let y0 = (((lo[1] + one - 1) >> bits) - 1).max(i64::from(tile.y));
    let y1 = (hi[1] >> bits).min(i64::from(tile.y + tile.height) - 1);
    let inv_area = 1.0 / area as f64;
    for y in y0..=y1 {
        for x in x0..=x1 {
            let pixel = (y - i64::from(tile.y)) as usize * tile.width as usize
                + (x - i64::from(tile.x)) as usize;
            for k in pixel * spp as usize..(pixel + 1) * spp as usize {
                let Some(&q) = samples.get(k) else {
                    return;
                };
                if q[0] < lo[0] || q[0] > hi[0] || q[1] < lo[1] || q[1] > hi[1] {
                    continue;
                }
                let e = [
                    edge(p[1], p[2], q),
                    edge(p[2], p[0], q),
                    edge(p[0], p[1], q),
                ];
                if !(covers(e[0], own[0]) && covers(e[1], own[1]) && covers(e[2], own[2])) {
                    continue;
                }
                let depth =
                    (e[0] as f64 * iz[0] + e[1] as f64 * iz[1] + e[2] as f64 * iz[2]) * inv_area;
                covered(k, depth);
            }
        }
    }
}
