//! Triangles stored in the order a walk meets them.
//!
//! A walk reads the triangles of each cell it visits, and a cell's triangles lie close together
//! in space but may lie anywhere in the caller's slice: on rays that scatter, each of them is a
//! fresh miss of the cache. A copy of the triangles in the Morton order of their boxes' centres
//! (Morton, "A computer oriented geodetic data base", IBM 1966) puts a cell's triangles, and
//! those of the cells around it, in a few neighbouring cache lines.
//!
//! The copy changes no answer. A hit is tagged with the triangle's index in the caller's slice,
//! which is also what [`Hit::is_closer_than`] breaks ties of `t` by, and the triangle tested is
//! the same bits. The grid over the copy lists the same triangles in each cell as the grid over
//! the slice, under other names, and the walk's answer does not depend on the order of a cell's
//! references. So an [`OrderedGrid`] returns exactly what the grid over the caller's slice, and
//! brute force, return.

use super::Grid;
use crate::primitives::Triangles;
use crate::ray::Ray;
use crate::triangle::{Hit, Triangle};
use glam::Vec3;

/// Cells of the Morton code per axis: 2^10, 30 bits in all.
const BITS: u32 = 10;

/// The code of a triangle that cannot be hit (a non-finite vertex): after every finite one.
const LAST: u64 = 1 << (3 * BITS);

/// Fills `keys` with the sort keys of `triangles`: each holds a triangle's Morton code above its
/// index (the low 32 bits), so the keys are distinct and any sort puts them in one order, the
/// order to copy the triangles in ([`fill_ordered`]). `false`, with `keys` untouched, when the
/// lengths differ or the triangles' indices do not fit 32 bits.
pub fn fill_keys(triangles: &[Triangle], keys: &mut [u64]) -> bool {
    if keys.len() != triangles.len() || u32::try_from(triangles.len()).is_err() {
        return false;
    }
    let mut lo = Vec3::INFINITY;
    let mut hi = Vec3::NEG_INFINITY;
    for tri in triangles.iter().filter(|t| t.is_finite()) {
        for v in tri.v {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    let cells = (1u32 << BITS) as f32;
    let extent = hi - lo;
    // An axis of no extent (or no finite triangle at all) gives every triangle code 0 there.
    let scale = Vec3::select(
        extent.cmpgt(Vec3::ZERO) & extent.is_finite_mask(),
        Vec3::splat(cells) / extent,
        Vec3::ZERO,
    );
    for (k, (tri, key)) in triangles.iter().zip(keys.iter_mut()).enumerate() {
        let code = if tri.is_finite() {
            let min = tri.v[0].min(tri.v[1]).min(tri.v[2]);
            let max = tri.v[0].max(tri.v[1]).max(tri.v[2]);
            let at = ((min + max) * 0.5 - lo) * scale;
            // `as` saturates (and takes NaN to 0); the top cell holds the far boundary.
            let cell = |x: f32| (x as u32).min((1 << BITS) - 1);
            spread(cell(at.x)) | spread(cell(at.y)) << 1 | spread(cell(at.z)) << 2
        } else {
            LAST
        };
        *key = code << 32 | k as u64;
    }
    true
}

/// The bits of a 10-bit `x` spread out to every third bit.
fn spread(x: u32) -> u64 {
    let mut x = u64::from(x) & 0x3ff;
    x = (x | x << 16) & 0x0300_00ff;
    x = (x | x << 8) & 0x0300_f00f;
    x = (x | x << 4) & 0x030c_30c3;
    (x | x << 2) & 0x0924_9249
}

/// The copy of the triangles in the walk's order, and what it keeps beside each.
#[derive(Debug)]
pub struct OrderedMut<'a> {
    /// `index[k]` is the position in the scene's slice of `triangles[k]`.
    pub index: &'a mut [u32],
    /// The triangles.
    pub triangles: &'a mut [Triangle],
    /// `normals[k]` is `triangles[k].normal()`: a culling ray reads the side it meets a triangle
    /// from without working it out, and shadow rays reject most of their triangles so.
    pub normals: &'a mut [Vec3],
}

/// Fills `out` from `keys` ([`fill_keys`], sorted). `false`, with nothing written, when the
/// lengths differ or a key names no triangle.
pub fn fill_ordered(triangles: &[Triangle], keys: &[u64], out: OrderedMut<'_>) -> bool {
    let n = triangles.len();
    let OrderedMut {
        index,
        triangles: ordered,
        normals,
    } = out;
    if keys.len() != n || index.len() != n || ordered.len() != n || normals.len() != n {
        return false;
    }
    if keys.iter().any(|&key| key as u32 as usize >= n) {
        return false;
    }
    let slots = index
        .iter_mut()
        .zip(ordered.iter_mut())
        .zip(normals.iter_mut());
    for (&key, ((i, out), normal)) in keys.iter().zip(slots) {
        *i = key as u32;
        if let Some(tri) = triangles.get(*i as usize) {
            *out = *tri;
            *normal = tri.normal();
        }
    }
    true
}

/// A copy of the triangles in the walk's order ([`OrderedMut`], filled).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ordered<'a> {
    /// The position in the scene's slice of each triangle of the copy.
    pub index: &'a [u32],
    /// The triangles.
    pub triangles: &'a [Triangle],
    /// Their normals.
    pub normals: &'a [Vec3],
}

/// A grid built over a copy of a scene's triangles in another order, with the position of each
/// in the scene's slice: its queries answer in the scene's indices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrderedGrid<'a> {
    grid: Grid<'a>,
    copy: Ordered<'a>,
}

impl<'a> OrderedGrid<'a> {
    /// `grid`, built over `copy.triangles`, a copy of a scene's triangles filled by
    /// [`fill_ordered`]. A scene triangle that the copy's index leaves out, and a triangle of the
    /// copy past the end of its index or its normals, are never hit; normals other than the
    /// triangles' own give wrong sides, never a panic.
    pub fn new(grid: Grid<'a>, copy: Ordered<'a>) -> Self {
        Self { grid, copy }
    }

    /// The closest hit of `ray`, tagged with the scene's index.
    pub fn closest_hit(&self, ray: &Ray) -> Option<Hit> {
        self.grid.closest_with(&mut self.reordered(), ray, None)
    }

    /// Whether `ray` hits any of the triangles.
    pub fn any_hit(&self, ray: &Ray) -> bool {
        self.grid.any_with(&mut self.reordered(), ray)
    }

    fn reordered(&self) -> Triangles<'a> {
        Triangles::ordered(self.copy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri(x: f32) -> Triangle {
        Triangle::new(
            Vec3::new(x, 0.0, 0.0),
            Vec3::new(x + 1.0, 0.0, 0.0),
            Vec3::new(x, 1.0, 0.0),
        )
    }

    #[test]
    fn keys_order_space_and_break_ties_by_index() {
        let mut tris = [tri(9.0), tri(0.0), tri(0.0), tri(4.0)];
        tris[2].v[0].x = f32::NAN;
        let mut keys = [0u64; 4];
        assert!(fill_keys(&tris, &mut keys));
        keys.sort_unstable();
        let order: [u32; 4] = keys.map(|k| k as u32);
        assert_eq!(order, [1, 3, 0, 2]);
        assert!(!fill_keys(&tris, &mut [0u64; 3]));
    }

    #[test]
    fn spread_puts_each_bit_three_apart() {
        assert_eq!(spread(0b11), 0b1001);
        assert_eq!(spread(0x3ff), 0x0924_9249);
        assert_eq!(spread(0x400), 0);
    }

    #[test]
    fn ordered_copy_refuses_keys_past_the_slice() {
        let tris = [tri(0.0), Triangle::new(Vec3::ZERO, Vec3::Y, Vec3::X)];
        let mut index = [0u32; 2];
        let mut ordered = [tri(5.0); 2];
        let mut normals = [Vec3::NAN; 2];
        for keys in [&[0, 2][..], &[1]] {
            let out = OrderedMut {
                index: &mut index,
                triangles: &mut ordered,
                normals: &mut normals,
            };
            assert!(!fill_ordered(&tris, keys, out));
        }
        assert_eq!(ordered, [tri(5.0); 2]);
        assert!(normals.iter().all(|n| n.is_nan()));
        let out = OrderedMut {
            index: &mut index,
            triangles: &mut ordered,
            normals: &mut normals,
        };
        assert!(fill_ordered(&tris, &[1, 0], out));
        assert_eq!((index, ordered), ([1, 0], [tris[1], tris[0]]));
        assert_eq!(normals, [Vec3::NEG_Z, Vec3::Z]);
    }
}
