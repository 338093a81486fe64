//! A part: the file of a region rendered on its own, which `fuji merge` assembles with the other
//! parts of the image.
//!
//! A part is an OpenEXR file whose display window is the whole image and whose data window is
//! the region, encoded as the full image is (so its pixels are the same `f32` bits), with one
//! text attribute, `fuji`, holding a JSON record: the fuji version, the scene's digest, the
//! settings, the region (and the piece `K/N` it is, if any) and the render's statistics, sealed
//! by a SHA-256 over the record and the pixels. One attribute, not several: the EXR writer keeps
//! attributes in a hash map, and a single one keeps the file's bytes the same run to run.
//!
//! Reading a part checks everything it can before the pixels are decoded (a part of another
//! kind, a window that disagrees with its record) and the seal after, so a truncated or edited
//! part is an error that names it.

use crate::build::Built;
use crate::error::{Error, Result};
use crate::region::{Piece, Region};
use crate::render::Frame;
use crate::stats::Rays;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::fmt::Write as _;
use std::path::Path;

/// The EXR attribute that holds a part's record.
pub const ATTRIBUTE: &str = "fuji";
/// The version of the record's layout.
pub const FORMAT: &str = "fuji-part/1";

/// The settings that decide a part's pixels beside the scene's content, shown in errors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PartSettings {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Samples per pixel.
    pub spp: u32,
    /// Seed.
    pub seed: u64,
    /// How primary visibility was found (`scanline` or `ray`).
    pub primary: String,
}

impl PartSettings {
    /// The first setting in which `self` and `other` differ, as `name (self) against (other)`.
    pub fn difference(&self, other: &PartSettings) -> Option<String> {
        let pairs = [
            (
                "size",
                format!("{} x {}", self.width, self.height),
                format!("{} x {}", other.width, other.height),
            ),
            ("spp", self.spp.to_string(), other.spp.to_string()),
            ("seed", self.seed.to_string(), other.seed.to_string()),
            ("primary", self.primary.clone(), other.primary.clone()),
        ];
        pairs
            .into_iter()
            .find(|(_, a, b)| a != b)
            .map(|(name, a, b)| format!("{name} {a} against {b}"))
    }
}

/// What rendering a part did.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PartStats {
    /// Rays cast, photon rays included.
    pub rays: Rays,
    /// Samples whose radiance was not finite and count as black.
    pub non_finite_samples: u64,
    /// Worker threads.
    pub threads: usize,
    /// Loading the scene, milliseconds.
    pub load_ms: f64,
    /// Building the accelerators and photon maps, milliseconds.
    pub accel_ms: f64,
    /// Tracing the photon maps (part of `accel_ms`), milliseconds.
    pub photon_ms: f64,
    /// Rendering the region, milliseconds.
    pub render_ms: f64,
}

/// A part's record.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PartMeta {
    /// [`FORMAT`].
    pub format: String,
    /// The version of fuji that rendered it.
    pub fuji: String,
    /// The scene file as named on the command line (for messages only).
    pub scene: String,
    /// [`scene_digest`] of the built scene.
    pub digest: String,
    /// The settings.
    pub settings: PartSettings,
    /// The rectangle it holds.
    pub region: Region,
    /// The piece it is, when rendered with `--tile`.
    pub piece: Option<Piece>,
    /// What rendering it did.
    pub stats: PartStats,
}

/// The record as stored: the record's JSON text and the seal over that text and the pixels. The
/// seal is checked against the text as read, never against a re-encoding of it.
#[derive(Deserialize)]
struct Sealed {
    meta: Box<serde_json::value::RawValue>,
    seal: String,
}

/// A record read from a header: the record, its text, and the seal the file claims.
struct Record {
    meta: PartMeta,
    text: String,
    seal: String,
}

/// Lower-case hexadecimal of `bytes`.
pub(crate) fn hex(bytes: &[u8]) -> String {
    bytes.iter().fold(String::new(), |mut s, b| {
        let _ = write!(s, "{b:02x}");
        s
    })
}

/// Feeds formatted text to a hash without building the string.
struct HashWriter<'a>(&'a mut Sha256);

impl std::fmt::Write for HashWriter<'_> {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        self.0.update(s.as_bytes());
        Ok(())
    }
}

/// The SHA-256 of everything `built` holds (triangles, shading, materials, lights, camera,
/// settings, grid and photon parameters, motion), in hex: two parts with the same digest were
/// rendered from the same scene, whatever files it was read from. Floats enter through their
/// shortest round-trip decimal form, which names each value exactly.
pub fn scene_digest(built: &Built) -> String {
    let mut h = Sha256::new();
    let b = built;
    // Every field that reaches a pixel (not the warnings). Formatting into a hash cannot fail.
    let _ = write!(
        HashWriter(&mut h),
        "{:?}{:?}{:?}{:?}{:?}{:?}{:?}{:?}{:?}",
        b.triangles,
        b.shading,
        b.materials,
        b.lights,
        b.camera,
        b.settings,
        b.grid,
        b.photons,
        b.motion
    );
    hex(&h.finalize())
}

fn seal(text: &str, rgb: &[f32]) -> String {
    let mut h = Sha256::new();
    h.update(text.as_bytes());
    for v in rgb {
        h.update(v.to_le_bytes());
    }
    hex(&h.finalize())
}

/// JSON with every character outside ASCII escaped: EXR text attributes are bytes, and a path
/// may hold any character.
fn ascii_json(value: &impl Serialize) -> Result<String, String> {
    let json = serde_json::to_string(value).map_err(|e| e.to_string())?;
    let mut out = String::with_capacity(json.len());
    for c in json.chars() {
        if c.is_ascii() {
            out.push(c);
        } else {
            let mut units = [0u16; 2];
            for u in c.encode_utf16(&mut units) {
                let _ = write!(out, "\\u{u:04x}");
            }
        }
    }
    Ok(out)
}

/// Writes `frame` (the pixels of `meta.region`) as a part at `path`, atomically.
pub fn write(path: &Path, meta: &PartMeta, frame: &Frame) -> Result<()> {
    use exr::prelude::{
        AttributeValue, Image, IntegerBounds, SpecificChannels, Text, Vec2, WritableImage,
    };
    let fail = |message: String| Error::Image {
        path: path.to_path_buf(),
        message,
    };
    let r = meta.region;
    if frame.width != r.width() || frame.height != r.height() {
        return Err(fail(format!(
            "a frame of {} x {} is not the region {r}",
            frame.width, frame.height
        )));
    }
    let text = ascii_json(meta).map_err(fail)?;
    let record = format!(
        "{{\"meta\":{text},\"seal\":\"{}\"}}",
        seal(&text, &frame.rgb)
    );
    let text = Text::new_or_none(&record).ok_or_else(|| fail("unencodable record".into()))?;
    let position = |v: u32| i32::try_from(v).map_err(|_| fail("image too large".into()));
    let (x0, y0) = (position(r.x0)?, position(r.y0)?);
    let full = (meta.settings.width as usize, meta.settings.height as usize);
    crate::image::write_atomic(path, |tmp| {
        let w = frame.width as usize;
        let channels = SpecificChannels::rgb(|Vec2(x, y): Vec2<usize>| {
            let i = (y * w + x) * 3;
            (frame.rgb[i], frame.rgb[i + 1], frame.rgb[i + 2])
        });
        let mut image = Image::from_encoded_channels(
            (w, frame.height as usize),
            crate::image::exr_encoding(),
            channels,
        );
        image.attributes.display_window = IntegerBounds::new((0, 0), full);
        image.layer_data.attributes.layer_position = Vec2(x0, y0);
        image
            .layer_data
            .attributes
            .other
            .insert(Text::from(ATTRIBUTE), AttributeValue::Text(text));
        image.write().to_file(tmp).map_err(|e| e.to_string())
    })
}

/// A part's record, read from its header alone and checked against the header's windows (not
/// yet against its pixels: see [`read`]).
pub fn read_meta(path: &Path) -> Result<PartMeta> {
    read_record(path).map(|record| record.meta)
}

fn read_record(path: &Path) -> Result<Record> {
    use exr::prelude::{AttributeValue, IntegerBounds, Text};
    let fail = |message: String| Error::Image {
        path: path.to_path_buf(),
        message,
    };
    let file = std::fs::File::open(path).map_err(|source| Error::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let header = exr::meta::MetaData::read_from_buffered(std::io::BufReader::new(file), false)
        .map_err(|e| fail(format!("not a readable EXR: {e}")))?;
    let [layer] = header.headers.as_slice() else {
        return Err(fail(format!(
            "not a fuji part: it has {} layers, a part has one",
            header.headers.len()
        )));
    };
    let not_part = || {
        fail(format!(
            "not a fuji part (no `{ATTRIBUTE}` attribute): parts are written by \
             `fuji render --region` or `--tile`"
        ))
    };
    let record = layer
        .own_attributes
        .other
        .get(&Text::from(ATTRIBUTE))
        .or_else(|| layer.shared_attributes.other.get(&Text::from(ATTRIBUTE)))
        .ok_or_else(not_part)?;
    let AttributeValue::Text(record) = record else {
        return Err(not_part());
    };
    let damaged = |e: serde_json::Error| fail(format!("its `{ATTRIBUTE}` record is damaged: {e}"));
    let sealed: Sealed = serde_json::from_slice(record.bytes()).map_err(damaged)?;
    let text = sealed.meta.get().to_string();
    let record = Record {
        meta: serde_json::from_str(&text).map_err(damaged)?,
        text,
        seal: sealed.seal,
    };
    let meta = &record.meta;
    if meta.format != FORMAT {
        return Err(fail(format!(
            "a part of format `{}`; this fuji reads `{FORMAT}`",
            meta.format
        )));
    }
    let s = &meta.settings;
    let pixels = u64::from(s.width) * u64::from(s.height);
    if pixels > crate::build::MAX_PIXELS {
        return Err(fail(format!(
            "its record claims a {} x {} image, above the limit of {} pixels",
            s.width,
            s.height,
            crate::build::MAX_PIXELS
        )));
    }
    meta.region
        .check(s.width, s.height)
        .map_err(|e| fail(format!("its record is inconsistent: {e}")))?;
    let display = layer.shared_attributes.display_window;
    let data = layer.data_window();
    let window = |b: IntegerBounds| {
        let (x, y) = (b.position.x(), b.position.y());
        let end = |p: i32, len: usize| i64::from(p) + len as i64;
        (
            i64::from(x),
            i64::from(y),
            end(x, b.size.width()),
            end(y, b.size.height()),
        )
    };
    if window(display) != (0, 0, i64::from(s.width), i64::from(s.height)) {
        return Err(fail(format!(
            "its display window {:?} is not the {} x {} image of its record",
            window(display),
            s.width,
            s.height
        )));
    }
    let r = meta.region;
    let wanted = (r.x0, r.y0, r.x1, r.y1);
    if window(data)
        != (
            wanted.0.into(),
            wanted.1.into(),
            wanted.2.into(),
            wanted.3.into(),
        )
    {
        return Err(fail(format!(
            "its data window {:?} is not the region {r} of its record",
            window(data)
        )));
    }
    if let Some(piece) = meta.piece {
        if piece.region(s.width, s.height).ok() != Some(r) {
            return Err(fail(format!(
                "its record calls it piece {piece}, which is not the region {r}"
            )));
        }
    }
    Ok(record)
}

/// Reads and verifies a part: its record, its windows, and the seal over both and the pixels.
pub fn read(path: &Path) -> Result<(PartMeta, Frame)> {
    let record = read_record(path)?;
    let frame = crate::image::read(path)?;
    let fail = |message: String| Error::Image {
        path: path.to_path_buf(),
        message,
    };
    let meta = record.meta;
    if frame.width != meta.region.width() || frame.height != meta.region.height() {
        return Err(fail("its pixels do not fill its region".into()));
    }
    if record.seal != seal(&record.text, &frame.rgb) {
        return Err(fail(
            "its pixels or its record changed after it was rendered (the seal does not match)"
                .into(),
        ));
    }
    Ok((meta, frame))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn meta(width: u32, height: u32, region: Region) -> PartMeta {
        PartMeta {
            format: FORMAT.to_string(),
            fuji: "0".to_string(),
            scene: "scènes/ünï.toml".to_string(),
            digest: "ab".repeat(32),
            settings: PartSettings {
                width,
                height,
                spp: 1,
                seed: 2,
                primary: "ray".to_string(),
            },
            region,
            piece: None,
            stats: PartStats {
                render_ms: 0.1 + 0.2,
                ..PartStats::default()
            },
        }
    }

    #[test]
    fn a_part_reads_back_exactly_and_any_path_survives() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.exr");
        let region = Region {
            x0: 3,
            y0: 1,
            x1: 5,
            y1: 4,
        };
        let frame = Frame {
            width: 2,
            height: 3,
            rgb: (0..18).map(|i| i as f32 * 0.1 - 0.5).collect(),
        };
        let m = meta(9, 7, region);
        write(&path, &m, &frame).unwrap();
        let (back, pixels) = read(&path).unwrap();
        assert_eq!(back, m);
        let bits = |f: &Frame| f.rgb.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&pixels), bits(&frame));
    }

    #[test]
    fn a_record_claiming_a_huge_image_is_refused_before_any_pixel() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("p.exr");
        let one = Region {
            x0: 0,
            y0: 0,
            x1: 1,
            y1: 1,
        };
        let frame = Frame::new(1, 1);
        write(&path, &meta(100_000, 100_000, one), &frame).unwrap();
        let err = read_meta(&path).unwrap_err().to_string();
        assert!(err.contains("above the limit"), "{err}");
    }
}
