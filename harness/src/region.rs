//! Rectangles of the image rendered on their own, and the balanced pieces of an image that a
//! render farm's tasks take one each.
//!
//! A region is half-open: columns `x0..x1` and rows `y0..y1`, so `0,0,W,H` is the whole image
//! and pieces that share an edge do not overlap. Since every pixel is a pure function of the
//! scene and its coordinates, a region rendered anywhere holds the same bits as the same
//! rectangle of the full render.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// A rectangle of pixels: columns `x0..x1`, rows `y0..y1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct Region {
    /// First column.
    pub x0: u32,
    /// First row.
    pub y0: u32,
    /// One past the last column.
    pub x1: u32,
    /// One past the last row.
    pub y1: u32,
}

impl Region {
    /// The whole of a `width x height` image.
    pub fn whole(width: u32, height: u32) -> Self {
        Self {
            x0: 0,
            y0: 0,
            x1: width,
            y1: height,
        }
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.x1.saturating_sub(self.x0)
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.y1.saturating_sub(self.y0)
    }

    /// Pixels in the region.
    pub fn pixels(&self) -> u64 {
        u64::from(self.width()) * u64::from(self.height())
    }

    /// The region shared with `other`, if it holds a pixel.
    pub fn intersection(&self, other: &Region) -> Option<Region> {
        let r = Region {
            x0: self.x0.max(other.x0),
            y0: self.y0.max(other.y0),
            x1: self.x1.min(other.x1),
            y1: self.y1.min(other.y1),
        };
        (r.x0 < r.x1 && r.y0 < r.y1).then_some(r)
    }

    /// Checks that the region holds a pixel and lies inside a `width x height` image.
    pub fn check(&self, width: u32, height: u32) -> Result<(), String> {
        if self.x0 >= self.x1 || self.y0 >= self.y1 {
            return Err(format!(
                "the region {self} is empty or inverted: it needs x0 < x1 and y0 < y1"
            ));
        }
        if self.x1 > width || self.y1 > height {
            return Err(format!(
                "the region {self} leaves the {width} x {height} image (x1 <= {width}, y1 <= {height})"
            ));
        }
        Ok(())
    }
}

impl fmt::Display for Region {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{},{},{},{}", self.x0, self.y0, self.x1, self.y1)
    }
}

impl FromStr for Region {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("expected X0,Y0,X1,Y1 (four whole numbers), found `{s}`");
        let values: Vec<u32> = s
            .split(',')
            .map(|v| v.trim().parse::<u32>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad())?;
        let [x0, y0, x1, y1] = values.as_slice() else {
            return Err(bad());
        };
        let r = Region {
            x0: *x0,
            y0: *y0,
            x1: *x1,
            y1: *y1,
        };
        if r.x0 >= r.x1 || r.y0 >= r.y1 {
            return Err(format!(
                "the region {r} is empty or inverted: it needs X0 < X1 and Y0 < Y1"
            ));
        }
        Ok(r)
    }
}

/// The `index`-th of `count` balanced pieces of the image, `K/N` on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct Piece {
    /// Which piece, from 0.
    pub index: u32,
    /// How many pieces.
    pub count: u32,
}

impl fmt::Display for Piece {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Piece {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("expected K/N (piece K of N, K from 0), found `{s}`");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let index: u32 = k.trim().parse().map_err(|_| bad())?;
        let count: u32 = n.trim().parse().map_err(|_| bad())?;
        if count == 0 {
            return Err(format!("`{s}`: the image cannot be cut into 0 pieces"));
        }
        if index >= count {
            return Err(format!(
                "`{s}`: piece {index} of {count} does not exist (K runs from 0 to {})",
                count - 1
            ));
        }
        Ok(Piece { index, count })
    }
}

impl Piece {
    /// The region of this piece in a `width x height` image; see [`pieces`].
    pub fn region(&self, width: u32, height: u32) -> Result<Region, String> {
        check_count(width, height, self.count)?;
        piece_region(width, height, self.count, self.index)
            .ok_or_else(|| format!("piece {self} does not exist"))
    }
}

/// Cuts `first..first + len` into `parts` runs whose lengths differ by at most one, the longer
/// ones last; the start of run `i` is `first + floor(i * len / parts)`.
fn split(first: u32, len: u32, parts: u32, i: u32) -> (u32, u32) {
    let at = |i: u32| first + (u64::from(i) * u64::from(len) / u64::from(parts)) as u32;
    (at(i), at(i + 1))
}

/// The `count` pieces of a `width x height` image, in order: bands of whole rows whose heights
/// differ by at most one; with more pieces than rows, every row is a band and each band is cut
/// into columns (bands of one more piece first being as few as possible), so pieces differ in
/// size by at most a factor of about `(q + 1) / q` for `q = count / height`. Every pixel is in
/// exactly one piece. Refused when there are more pieces than pixels.
pub fn pieces(width: u32, height: u32, count: u32) -> Result<Vec<Region>, String> {
    check_count(width, height, count)?;
    Ok((0..count)
        .filter_map(|k| piece_region(width, height, count, k))
        .collect())
}

fn check_count(width: u32, height: u32, count: u32) -> Result<(), String> {
    if count == 0 {
        return Err("the image cannot be cut into 0 pieces".to_string());
    }
    if u64::from(count) > u64::from(width) * u64::from(height) {
        return Err(format!(
            "{count} pieces are more than the {width} x {height} image has pixels"
        ));
    }
    Ok(())
}

/// Piece `index` of [`pieces`], computed alone (no list of all pieces is built).
fn piece_region(width: u32, height: u32, count: u32, index: u32) -> Option<Region> {
    if index >= count || check_count(width, height, count).is_err() {
        return None;
    }
    let bands = count.min(height);
    // The band whose share of the pieces holds `index`: the last `b` whose first piece,
    // floor(b * count / bands), is at most `index`.
    let b = ((u64::from(index) + 1) * u64::from(bands) - 1) / u64::from(count);
    let b = u32::try_from(b).ok()?;
    let (y0, y1) = split(0, height, bands, b);
    let (p0, p1) = split(0, count, bands, b);
    let (x0, x1) = split(0, width, p1 - p0, index - p0);
    Some(Region { x0, y0, x1, y1 })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn covers_once(width: u32, height: u32, regions: &[Region]) -> bool {
        let mut seen = vec![0u8; (width * height) as usize];
        for r in regions {
            for y in r.y0..r.y1 {
                for x in r.x0..r.x1 {
                    seen[(y * width + x) as usize] += 1;
                }
            }
        }
        seen.iter().all(|&n| n == 1)
    }

    #[test]
    fn pieces_cover_every_pixel_once_and_are_balanced() {
        for (w, h) in [(1, 1), (7, 3), (192, 192), (33, 5), (5, 33)] {
            for n in [1, 2, 3, 4, 7, 16, 40, 100] {
                let Ok(p) = pieces(w, h, n) else {
                    assert!(u64::from(n) > u64::from(w) * u64::from(h));
                    continue;
                };
                assert_eq!(p.len(), n as usize);
                assert!(covers_once(w, h, &p), "{w}x{h} in {n}");
                let sizes: Vec<u64> = p.iter().map(Region::pixels).collect();
                let (lo, hi) = (sizes.iter().min().unwrap(), sizes.iter().max().unwrap());
                assert!(*lo > 0, "{w}x{h} in {n}: an empty piece");
                if n <= h {
                    // Bands: heights differ by one row at most.
                    assert!(hi - lo <= u64::from(w), "{w}x{h} in {n}: {sizes:?}");
                }
            }
        }
    }

    #[test]
    fn pieces_follow_each_other_in_rows_then_columns() {
        for (w, h, n) in [(5, 3, 7), (96, 64, 7), (96, 64, 69), (3, 2, 6), (7, 1, 7)] {
            let p = pieces(w, h, n).unwrap();
            // In order: row by row, left to right, each band's pieces side by side.
            for pair in p.windows(2) {
                let (a, b) = (pair[0], pair[1]);
                assert!(
                    (b.y0 == a.y0 && b.x0 == a.x1) || (b.y0 == a.y1 && b.x0 == 0),
                    "{w}x{h} in {n}: {a} then {b}"
                );
            }
        }
    }

    #[test]
    fn bands_are_whole_rows_in_order() {
        let p = pieces(192, 192, 7).unwrap();
        assert_eq!(p[0], Region::whole(192, 27));
        assert_eq!(p[6].y1, 192);
        assert!(p.windows(2).all(|w| w[0].y1 == w[1].y0));
    }

    #[test]
    fn region_and_piece_syntax() {
        assert_eq!(
            "1,2,3,4".parse::<Region>(),
            Ok(Region {
                x0: 1,
                y0: 2,
                x1: 3,
                y1: 4
            })
        );
        for bad in [
            "",
            "1,2,3",
            "1,2,3,4,5",
            "a,b,c,d",
            "-1,0,2,2",
            "3,0,3,4",
            "4,0,3,4",
        ] {
            assert!(bad.parse::<Region>().is_err(), "{bad}");
        }
        assert_eq!("3/7".parse::<Piece>(), Ok(Piece { index: 3, count: 7 }));
        for bad in ["7/7", "0/0", "3", "a/b", "1/-2", "/"] {
            assert!(bad.parse::<Piece>().is_err(), "{bad}");
        }
    }

    #[test]
    fn regions_outside_the_image_are_refused() {
        let r: Region = "0,0,10,11".parse().unwrap();
        assert!(r.check(10, 11).is_ok());
        assert!(r.check(10, 10).is_err());
        assert!(r.check(9, 11).is_err());
        assert!(pieces(2, 2, 5).is_err());
        assert!(pieces(2, 2, 0).is_err());
    }
}
