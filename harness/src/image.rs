//! Image files: 8-bit sRGB PNG and linear `f32` OpenEXR, chosen by extension.
//!
//! Writes are atomic: the image goes to a temporary file in the destination folder, which is
//! renamed over the destination only when complete, so an interrupted render never leaves a
//! truncated image behind (and the temporary file is removed on interruption: see
//! [`interrupt`](crate::interrupt)).

use crate::error::{Error, Result};
use crate::render::Frame;
use fuji_kernel::srgb;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The image formats fuji reads and writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// 8-bit sRGB PNG.
    Png,
    /// 32-bit float linear OpenEXR.
    Exr,
}

impl Format {
    /// The format named by `path`'s extension.
    pub fn of(path: &Path) -> Result<Self> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png") => Ok(Format::Png),
            Some("exr") => Ok(Format::Exr),
            _ => Err(Error::Image {
                path: path.to_path_buf(),
                message: "unknown image type: use .png or .exr".to_string(),
            }),
        }
    }
}

/// The 8-bit sRGB bytes of `frame`, three per pixel.
pub fn to_srgb8(frame: &Frame) -> Vec<u8> {
    frame.rgb.iter().map(|&v| srgb::encode(v)).collect()
}

fn image_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Image {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Encodes 8-bit RGB `data` of `width x height` as PNG into `out`.
pub fn encode_png(out: impl Write, width: u32, height: u32, data: &[u8]) -> Result<(), String> {
    let mut encoder = png::Encoder::new(out, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
    writer.write_image_data(data).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())
}

/// Writes `frame` to `path` atomically, as PNG or EXR by extension.
pub fn write(path: &Path, frame: &Frame) -> Result<()> {
    let format = Format::of(path)?;
    write_atomic(path, |tmp| match format {
        Format::Png => {
            let file = std::fs::OpenOptions::new()
                .write(true)
                .open(tmp)
                .map_err(|e| e.to_string())?;
            let mut out = BufWriter::new(file);
            encode_png(&mut out, frame.width, frame.height, &to_srgb8(frame))?;
            out.flush().map_err(|e| e.to_string())
        }
        Format::Exr => {
            use exr::prelude::*;
            let w = frame.width as usize;
            let channels = SpecificChannels::rgb(|Vec2(x, y): Vec2<usize>| {
                let i = (y * w + x) * 3;
                (frame.rgb[i], frame.rgb[i + 1], frame.rgb[i + 2])
            });
            Image::from_encoded_channels((w, frame.height as usize), exr_encoding(), channels)
                .write()
                .to_file(tmp)
                .map_err(|e| e.to_string())
        }
    })
}

/// How fuji encodes EXR pixels: ZIP over 16 scanlines, blocks in increasing order (with an
/// unspecified order, parallel compression would write them in completion order and the file's
/// bytes would vary run to run).
pub(crate) fn exr_encoding() -> exr::prelude::Encoding {
    use exr::prelude::*;
    Encoding {
        compression: Compression::ZIP16,
        blocks: Blocks::ScanLines,
        line_order: LineOrder::Increasing,
    }
}

/// Writes `bytes` to `path` atomically.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic(path, |tmp| {
        std::fs::write(tmp, bytes).map_err(|e| e.to_string())
    })
}

/// Writes `path` atomically: `fill` writes a temporary file in the same folder, which then
/// replaces `path`.
pub(crate) fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let write_error = |source| Error::Write {
        path: path.to_path_buf(),
        source,
    };
    let mut builder = tempfile::Builder::new();
    builder.prefix(".fuji-").suffix(".partial");
    // Temporary files are private by default; the image is not, so it gets the usual mode
    // (0666 less the umask).
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let tmp = builder.tempfile_in(&dir).map_err(write_error)?;
    let _pending = crate::interrupt::Pending::new(tmp.path());
    fill(tmp.path()).map_err(|e| image_error(path, e))?;
    tmp.as_file().sync_all().map_err(write_error)?;
    tmp.persist(path).map_err(|e| write_error(e.error))?;
    Ok(())
}

/// Reads a PNG (8-bit RGB or RGBA, decoded from sRGB to linear) or an EXR (its first RGB(A)
/// layer) into a linear frame.
pub fn read(path: &Path) -> Result<Frame> {
    match Format::of(path)? {
        Format::Png => read_png(path),
        Format::Exr => read_exr(path),
    }
}

fn read_png(path: &Path) -> Result<Frame> {
    let file = std::fs::File::open(path).map_err(|source| Error::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder.read_info().map_err(|e| image_error(path, e))?;
    let (w, h) = (reader.info().width, reader.info().height);
    check_size(path, u64::from(w), u64::from(h))?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| image_error(path, "image too large"))?;
    let mut buf = Vec::new();
    buf.try_reserve_exact(size)
        .map_err(|_| image_error(path, format!("cannot hold {size} bytes in memory")))?;
    buf.resize(size, 0);
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| image_error(path, e))?;
    let channels = match (info.color_type, info.bit_depth) {
        (png::ColorType::Rgb, png::BitDepth::Eight) => 3,
        (png::ColorType::Rgba, png::BitDepth::Eight) => 4,
        (c, d) => {
            return Err(image_error(
                path,
                format!("unsupported PNG layout {c:?} {d:?}: expected 8-bit RGB or RGBA"),
            ));
        }
    };
    let mut frame = Frame::new(info.width, info.height);
    let bytes = buf.get(..info.buffer_size()).unwrap_or(&buf);
    for (dst, src) in frame
        .rgb
        .chunks_exact_mut(3)
        .zip(bytes.chunks_exact(channels))
    {
        for (d, &s) in dst.iter_mut().zip(src) {
            *d = srgb::decode(s);
        }
    }
    Ok(frame)
}

/// Refuses an image of more than [`MAX_PIXELS`](crate::build::MAX_PIXELS) pixels from its header,
/// before its pixels are allocated.
fn check_size(path: &Path, width: u64, height: u64) -> Result<()> {
    let limit = crate::build::MAX_PIXELS;
    if width.saturating_mul(height) > limit {
        return Err(image_error(
            path,
            format!("an image of {width} x {height} is above the limit of {limit} pixels"),
        ));
    }
    Ok(())
}

fn read_exr(path: &Path) -> Result<Frame> {
    use exr::prelude::*;
    {
        let file = std::fs::File::open(path).map_err(|source| crate::error::Error::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let meta = exr::meta::MetaData::read_from_buffered(std::io::BufReader::new(file), false)
            .map_err(|e| image_error(path, e))?;
        for header in &meta.headers {
            let size = header.layer_size;
            check_size(path, size.width() as u64, size.height() as u64)?;
        }
    }
    let image = read_first_rgba_layer_from_file(
        path,
        |resolution, _channels| {
            (
                resolution.width(),
                vec![0.0f32; resolution.width() * resolution.height() * 3],
            )
        },
        |(width, data), position, (r, g, b, _a): (f32, f32, f32, f32)| {
            let i = (position.y() * *width + position.x()) * 3;
            data[i] = r;
            data[i + 1] = g;
            data[i + 2] = b;
        },
    )
    .map_err(|e| image_error(path, e))?;
    let size = image.layer_data.size;
    let (_, rgb) = image.layer_data.channel_data.pixels;
    let dims = |v: usize| u32::try_from(v).map_err(|_| image_error(path, "image too large"));
    Ok(Frame {
        width: dims(size.width())?,
        height: dims(size.height())?,
        rgb,
    })
}

#[cfg(test)]
mod size_tests {
    use super::*;

    fn crc32(bytes: &[u8]) -> u32 {
        let mut crc = !0u32;
        for &b in bytes {
            crc ^= u32::from(b);
            for _ in 0..8 {
                crc = if crc & 1 != 0 {
                    (crc >> 1) ^ 0xEDB8_8320
                } else {
                    crc >> 1
                };
            }
        }
        !crc
    }

    /// A PNG whose header claims 32 x 4,278,124,576 pixels (found by fuzzing) once asked for a
    /// 400 GB buffer and aborted; it is refused from its header.
    #[test]
    fn a_png_claiming_a_huge_image_is_refused_before_allocating() {
        let mut ihdr = b"IHDR".to_vec();
        ihdr.extend(32u32.to_be_bytes());
        ihdr.extend(0xff0e_0020u32.to_be_bytes());
        ihdr.extend([8, 2, 0, 0, 0]);
        let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
        png.extend(13u32.to_be_bytes());
        png.extend(&ihdr);
        png.extend(crc32(&ihdr).to_be_bytes());
        // An empty IDAT and IEND: the header is read up to the first IDAT.
        for chunk in [&b"IDAT"[..], b"IEND"] {
            png.extend(0u32.to_be_bytes());
            png.extend(chunk);
            png.extend(crc32(chunk).to_be_bytes());
        }
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("huge.png");
        std::fs::write(&path, &png).unwrap();
        let err = read(&path).unwrap_err().to_string();
        assert!(err.contains("above the limit"), "{err}");
    }
}
