//! Comparing two images: error figures and a heat-map of where they differ.
//!
//! Both images are compared in linear RGB (PNG codes are decoded from sRGB), channel by channel.
//! `rmse` is over all channels of all pixels; `psnr` is `10 log10(1 / mse)` for a peak of 1 and
//! `null` for identical images; a pixel differs when any channel differs in any bit.

use crate::error::{Error, Result};
use crate::render::Frame;
use serde::Serialize;
use std::path::Path;

/// The result of a comparison, printed as one JSON line by `fuji compare`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Comparison {
    /// Root mean squared error over all channels.
    pub rmse: f64,
    /// Peak signal-to-noise ratio in dB (peak 1.0); `None` when the images are identical.
    pub psnr: Option<f64>,
    /// The largest absolute channel difference.
    pub max_abs: f64,
    /// Pixels with at least one differing channel.
    pub differing_pixels: u64,
    /// Pixels compared.
    pub pixels: u64,
}

/// Compares `a` with `b`; they must have the same size.
pub fn compare(a: &Frame, b: &Frame) -> Result<Comparison, String> {
    if (a.width, a.height) != (b.width, b.height) {
        return Err(format!(
            "sizes differ: {} x {} against {} x {}",
            a.width, a.height, b.width, b.height
        ));
    }
    let mut sum_sq = 0.0f64;
    let mut max_abs = 0.0f64;
    let mut differing = 0u64;
    for (pa, pb) in a.rgb.chunks_exact(3).zip(b.rgb.chunks_exact(3)) {
        let mut differs = false;
        for (&x, &y) in pa.iter().zip(pb) {
            differs |= x.to_bits() != y.to_bits();
            let d = (f64::from(x) - f64::from(y)).abs();
            // NaN compares as the largest possible error.
            let d = if d.is_nan() { f64::INFINITY } else { d };
            sum_sq += d * d;
            max_abs = max_abs.max(d);
        }
        differing += u64::from(differs);
    }
    let pixels = u64::from(a.width) * u64::from(a.height);
    let n = (pixels * 3).max(1) as f64;
    let mse = sum_sq / n;
    Ok(Comparison {
        rmse: mse.sqrt(),
        psnr: (differing > 0 && mse > 0.0).then(|| 10.0 * (1.0 / mse).log10()),
        max_abs,
        differing_pixels: differing,
        pixels,
    })
}

/// A heat map of `|a - b|` as 8-bit RGB: identical pixels show `a` dimmed to a fifth in grey, so
/// the picture stays recognisable; differing pixels run from dark red through yellow to white as
/// their largest channel difference grows to the image's maximum.
pub fn heat_map(a: &Frame, b: &Frame) -> Vec<u8> {
    let diffs: Vec<f32> = a
        .rgb
        .chunks_exact(3)
        .zip(b.rgb.chunks_exact(3))
        .map(|(pa, pb)| {
            pa.iter()
                .zip(pb)
                .map(|(x, y)| {
                    if x.to_bits() == y.to_bits() {
                        0.0
                    } else {
                        (x - y).abs().max(f32::MIN_POSITIVE)
                    }
                })
                .fold(
                    0.0f32,
                    |m, d| if d.is_nan() { f32::INFINITY } else { m.max(d) },
                )
        })
        .collect();
    let max = diffs
        .iter()
        .copied()
        .filter(|d| d.is_finite())
        .fold(0.0f32, f32::max);
    let mut out = Vec::with_capacity(diffs.len() * 3);
    for (d, pa) in diffs.iter().zip(a.rgb.chunks_exact(3)) {
        if *d == 0.0 {
            let grey = (pa[0] * 0.2126 + pa[1] * 0.7152 + pa[2] * 0.0722).clamp(0.0, 1.0);
            let g = fuji_kernel::srgb::encode(grey * 0.2);
            out.extend_from_slice(&[g, g, g]);
        } else {
            let t = if max > 0.0 && d.is_finite() {
                (d / max).clamp(0.0, 1.0)
            } else {
                1.0
            };
            // Dark red (t = 0) -> red -> yellow -> white (t = 1).
            let r = 0.35 + 0.65 * (t * 3.0).min(1.0);
            let g = (t * 3.0 - 1.0).clamp(0.0, 1.0);
            let b = (t * 3.0 - 2.0).clamp(0.0, 1.0);
            out.extend_from_slice(&[(r * 255.0) as u8, (g * 255.0) as u8, (b * 255.0) as u8]);
        }
    }
    out
}

/// Writes the heat map of `a` against `b` to the PNG file `path`, atomically.
pub fn write_heat_map(path: &Path, a: &Frame, b: &Frame) -> Result<()> {
    let mut bytes = Vec::new();
    crate::image::encode_png(&mut bytes, a.width, a.height, &heat_map(a, b)).map_err(
        |message| Error::Image {
            path: path.to_path_buf(),
            message,
        },
    )?;
    crate::image::write_bytes(path, &bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(v: &[f32]) -> Frame {
        Frame {
            width: (v.len() / 3) as u32,
            height: 1,
            rgb: v.to_vec(),
        }
    }

    #[test]
    fn identical_images() {
        let a = frame(&[0.1, 0.2, 0.3, 0.4, 0.5, 0.6]);
        let c = compare(&a, &a).unwrap();
        assert_eq!(c.rmse, 0.0);
        assert_eq!(c.psnr, None);
        assert_eq!(c.differing_pixels, 0);
        assert_eq!(c.pixels, 2);
    }

    #[test]
    fn known_difference() {
        let a = frame(&[0.0; 6]);
        let b = frame(&[0.0, 0.0, 0.0, 0.3, 0.0, 0.0]);
        let c = compare(&a, &b).unwrap();
        assert_eq!(c.differing_pixels, 1);
        assert!((c.max_abs - f64::from(0.3f32)).abs() < 1e-12);
        let mse = f64::from(0.3f32).powi(2) / 6.0;
        assert!((c.rmse - mse.sqrt()).abs() < 1e-12);
        assert!((c.psnr.unwrap() - 10.0 * (1.0 / mse).log10()).abs() < 1e-9);
        let heat = heat_map(&a, &b);
        assert_eq!(&heat[3..6], &[255, 255, 255]);
        assert_eq!(&heat[0..3], &[0, 0, 0]);
    }

    #[test]
    fn size_mismatch() {
        assert!(compare(&frame(&[0.0; 3]), &frame(&[0.0; 6])).is_err());
    }
}
