//! `fuji merge`: parts of one render assembled into the whole image.
//!
//! The parts' records are read and checked first, before any pixel is decoded: every part must
//! come from the same fuji, scene digest and settings as the first, and together they must
//! cover the image exactly once. Only then are the pixels read (each part verified against its
//! seal) and pasted into the frame, which is written by the same code as a single-process
//! render: the merged file is byte for byte the file `fuji render` writes.

use crate::error::{Error, Result};
use crate::part::{self, PartMeta, PartSettings};
use crate::region::{Piece, Region, pieces};
use crate::render::Frame;
use crate::stats::Rays;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The part files named by `paths`: files as given, folders as the `.exr` files they hold, in
/// name order.
pub fn expand(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let read_error = |source| Error::Read {
                path: p.clone(),
                source,
            };
            let mut found = Vec::new();
            for entry in std::fs::read_dir(p).map_err(read_error)? {
                let path = entry.map_err(read_error)?.path();
                let is_exr = path
                    .extension()
                    .is_some_and(|e| e.eq_ignore_ascii_case("exr"));
                if is_exr && path.is_file() {
                    found.push(path);
                }
            }
            found.sort();
            out.extend(found);
        } else {
            out.push(p.clone());
        }
    }
    Ok(out)
}

fn part_error(path: &Path, message: String) -> Error {
    Error::Image {
        path: path.to_path_buf(),
        message,
    }
}

/// Why `meta` cannot join parts like `first` (read from `first_path`), if it cannot.
fn foreign(meta: &PartMeta, first: &PartMeta, first_path: &Path) -> Option<String> {
    let other = first_path.display();
    if meta.fuji != first.fuji {
        return Some(format!(
            "rendered by fuji {}, {other} by fuji {}",
            meta.fuji, first.fuji
        ));
    }
    if let Some(d) = meta.settings.difference(&first.settings) {
        return Some(format!("rendered with {d} of {other}"));
    }
    if meta.digest != first.digest {
        let short = |d: &str| d.get(..12).unwrap_or(d).to_string();
        return Some(format!(
            "from another scene than {other} (scene digest {} against {})",
            short(&meta.digest),
            short(&first.digest)
        ));
    }
    None
}

/// The rectangles of a `width x height` image that no region of `covered` holds, row runs with
/// the same gaps joined into one rectangle.
pub fn uncovered(width: u32, height: u32, covered: &[Region]) -> Vec<Region> {
    let mut open: Vec<Region> = Vec::new();
    let mut done = Vec::new();
    for y in 0..height {
        let mut spans: Vec<(u32, u32)> = covered
            .iter()
            .filter(|r| r.y0 <= y && y < r.y1)
            .map(|r| (r.x0, r.x1))
            .collect();
        spans.sort_unstable();
        let mut gaps = Vec::new();
        let mut x = 0;
        for (x0, x1) in spans {
            if x0 > x {
                gaps.push((x, x0));
            }
            x = x.max(x1);
        }
        if x < width {
            gaps.push((x, width));
        }
        // Rectangles whose gap continues on this row grow by a row; the others are finished.
        let mut next = Vec::new();
        for r in open.drain(..) {
            if gaps.contains(&(r.x0, r.x1)) {
                next.push(Region { y1: y + 1, ..r });
            } else {
                done.push(r);
            }
        }
        for (x0, x1) in gaps {
            if !next.iter().any(|r| r.x0 == x0 && r.x1 == x1) {
                next.push(Region {
                    x0,
                    y0: y,
                    x1,
                    y1: y + 1,
                });
            }
        }
        open = next;
    }
    done.extend(open);
    done.sort_by_key(|r| (r.y0, r.x0));
    done
}

/// What is still to render: the pieces missing from a cut into `count`, or rectangles.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Missing {
    /// Pieces `K/N` not among the parts, with their regions.
    Pieces(Vec<(Piece, Region)>),
    /// Rectangles no part covers.
    Regions(Vec<Region>),
}

impl Missing {
    /// Whether nothing is missing.
    pub fn is_empty(&self) -> bool {
        match self {
            Missing::Pieces(p) => p.is_empty(),
            Missing::Regions(r) => r.is_empty(),
        }
    }

    /// Each missing piece or rectangle, in words.
    pub fn described(&self) -> Vec<String> {
        match self {
            Missing::Pieces(p) => p.iter().map(|(k, r)| format!("piece {k} ({r})")).collect(),
            Missing::Regions(r) => r.iter().map(|r| format!("region {r}")).collect(),
        }
    }

    /// One line per missing piece (`K/N X0,Y0,X1,Y1`) or rectangle (`X0,Y0,X1,Y1`).
    pub fn lines(&self) -> Vec<String> {
        match self {
            Missing::Pieces(p) => p.iter().map(|(k, r)| format!("{k} {r}")).collect(),
            Missing::Regions(r) => r.iter().map(Region::to_string).collect(),
        }
    }
}

/// The parts of one image, checked against each other.
#[derive(Debug)]
pub struct Parts {
    /// The part files and their records, in the order given.
    pub parts: Vec<(PathBuf, PartMeta)>,
    /// The cut into pieces the parts belong to, when they all are pieces of one cut (or when
    /// the caller named one).
    pub count: Option<u32>,
}

impl Parts {
    /// Reads the records of `paths` and checks that they are parts of one render (and pieces
    /// of a cut into `count`, when given) and that no two overlap. With `lenient`, a part that
    /// cannot be read or belongs to another render is reported through `skip` and left out
    /// instead of being an error (what `--missing` needs: such a part is still to render).
    pub fn read(
        paths: &[PathBuf],
        count: Option<u32>,
        lenient: bool,
        mut skip: impl FnMut(&Error),
    ) -> Result<Self> {
        let mut parts: Vec<(PathBuf, PartMeta)> = Vec::new();
        for path in paths {
            let checked = part::read_meta(path).and_then(|meta| {
                if let Some((first_path, first)) = parts.first() {
                    if let Some(why) = foreign(&meta, first, first_path) {
                        return Err(part_error(path, why));
                    }
                }
                if let Some(n) = count {
                    if meta.piece.map(|p| p.count) != Some(n) {
                        let what = meta
                            .piece
                            .map_or(format!("the region {}", meta.region), |p| {
                                format!("piece {p}")
                            });
                        return Err(part_error(path, format!("{what} is not a piece of {n}")));
                    }
                }
                if let Some((other, _)) = parts
                    .iter()
                    .find(|(_, m)| m.region.intersection(&meta.region).is_some())
                {
                    let shared = parts
                        .iter()
                        .find_map(|(_, m)| m.region.intersection(&meta.region));
                    return Err(part_error(
                        path,
                        format!(
                            "overlaps {} (both hold {})",
                            other.display(),
                            shared.map_or(String::new(), |r| r.to_string())
                        ),
                    ));
                }
                Ok(meta)
            });
            match checked {
                Ok(meta) => parts.push((path.clone(), meta)),
                Err(e) if lenient => skip(&e),
                Err(e) => return Err(e),
            }
        }
        let count = count.or_else(|| {
            let n = parts.first()?.1.piece?.count;
            parts
                .iter()
                .all(|(_, m)| m.piece.map(|p| p.count) == Some(n))
                .then_some(n)
        });
        Ok(Self { parts, count })
    }

    /// What the parts leave to render; `None` when there are no parts and no known cut, so the
    /// image (and what is missing from it) is unknown.
    pub fn missing(&self) -> Option<Missing> {
        let (_, first) = self.parts.first()?;
        let s = &first.settings;
        if let Some(n) = self.count {
            let all = pieces(s.width, s.height, n).ok()?;
            let have: Vec<u32> = self
                .parts
                .iter()
                .filter_map(|(_, m)| m.piece.map(|p| p.index))
                .collect();
            let missing = (0..n)
                .zip(all)
                .filter(|(k, _)| !have.contains(k))
                .map(|(index, r)| (Piece { index, count: n }, r))
                .collect();
            return Some(Missing::Pieces(missing));
        }
        let covered: Vec<Region> = self.parts.iter().map(|(_, m)| m.region).collect();
        Some(Missing::Regions(uncovered(s.width, s.height, &covered)))
    }
}

/// The merged statistics: each part's, and their sums.
#[derive(Clone, Debug, Serialize)]
pub struct MergeReport {
    /// The scene file named by the first part.
    pub scene: String,
    /// The scene digest the parts share.
    pub digest: String,
    /// The settings the parts share.
    pub settings: PartSettings,
    /// The merged image.
    pub output: String,
    /// Rays cast by all parts (photon rays once per part: each traces the maps).
    pub rays: Rays,
    /// Non-finite samples over all parts.
    pub non_finite_samples: u64,
    /// Render time summed over the parts, milliseconds.
    pub render_ms_sum: f64,
    /// The longest part's render time, milliseconds.
    pub render_ms_max: f64,
    /// Each part.
    pub parts: Vec<PartReport>,
}

/// One part in the merged statistics.
#[derive(Clone, Debug, Serialize)]
pub struct PartReport {
    /// The part file.
    pub file: String,
    /// Its region.
    pub region: Region,
    /// The piece it is, if any.
    pub piece: Option<Piece>,
    /// What rendering it did.
    pub stats: part::PartStats,
}

/// Checks `paths` as the parts of one image (pieces of `count`, when given), reads their
/// pixels and assembles the image.
pub fn merge(paths: &[PathBuf], count: Option<u32>) -> Result<(Frame, MergeReport)> {
    let set = Parts::read(paths, count, false, |_| {})?;
    let Some((_, first)) = set.parts.first() else {
        return Err(Error::Argument {
            flag: "PARTS",
            message: "no part to merge".to_string(),
        });
    };
    let missing = set.missing().unwrap_or(Missing::Regions(Vec::new()));
    if !missing.is_empty() {
        let lines = missing.described();
        let shown = lines.iter().take(3).cloned().collect::<Vec<_>>().join("; ");
        let more = if lines.len() > 3 {
            format!(" and {} more", lines.len() - 3)
        } else {
            String::new()
        };
        return Err(Error::Argument {
            flag: "PARTS",
            message: format!(
                "the parts do not cover the image: missing {shown}{more} (`fuji merge \
                 --missing` lists them all)"
            ),
        });
    }
    let s = &first.settings;
    let mut frame = Frame::new(s.width, s.height);
    let mut report = MergeReport {
        scene: first.scene.clone(),
        digest: first.digest.clone(),
        settings: first.settings.clone(),
        output: String::new(),
        rays: Rays::default(),
        non_finite_samples: 0,
        render_ms_sum: 0.0,
        render_ms_max: 0.0,
        parts: Vec::new(),
    };
    for (path, expected) in &set.parts {
        let (meta, pixels) = part::read(path)?;
        if &meta != expected {
            return Err(part_error(path, "changed while it was merged".to_string()));
        }
        frame.paste_region(&meta.region, &pixels);
        report.rays = report.rays + meta.stats.rays;
        report.non_finite_samples += meta.stats.non_finite_samples;
        report.render_ms_sum += meta.stats.render_ms;
        report.render_ms_max = report.render_ms_max.max(meta.stats.render_ms);
        report.parts.push(PartReport {
            file: path.display().to_string(),
            region: meta.region,
            piece: meta.piece,
            stats: meta.stats,
        });
    }
    Ok((frame, report))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r(x0: u32, y0: u32, x1: u32, y1: u32) -> Region {
        Region { x0, y0, x1, y1 }
    }

    #[test]
    fn uncovered_rectangles() {
        assert_eq!(uncovered(4, 4, &[r(0, 0, 4, 4)]), vec![]);
        assert_eq!(uncovered(4, 4, &[]), vec![r(0, 0, 4, 4)]);
        // A hole in the middle, and a missing last band.
        let got = uncovered(
            6,
            5,
            &[r(0, 0, 6, 1), r(0, 1, 2, 3), r(4, 1, 6, 3), r(0, 3, 6, 4)],
        );
        assert_eq!(got, vec![r(2, 1, 4, 3), r(0, 4, 6, 5)]);
    }
}
