//! A deforming object's corners welded into shared vertices, so that its keys are stored once
//! per vertex rather than once per corner ([`fuji_kernel::motion::INDEXED`]).
//!
//! The scene builds a moving mesh as one triangle soup per key. Two corners are one vertex when
//! their positions (and, for a smooth triangle, their normals) are the same bits at every key:
//! nothing is rounded or merged that differs, so every triangle and normal read back through
//! the vertices is the one the soup held, and every image is the same. A closed mesh has about
//! half as many vertices as triangles, so its keys shrink to about a sixth, plus three indices
//! per triangle.

use crate::memory;
use fuji_kernel::Vec3;
use fuji_kernel::scene::Shading;
use fuji_kernel::triangle::Triangle;
use rustc_hash::{FxHashMap, FxHasher};
use std::hash::Hasher;

/// An object's corners as shared vertices.
#[derive(Debug, Default)]
pub struct Welded {
    /// Per triangle, the index in `vertices` of each corner's first key.
    pub corners: Vec<[u32; 3]>,
    /// Each vertex's keys, consecutive.
    pub vertices: Vec<Vec3>,
    /// Their normals, at the same indices (empty when no triangle is smooth; zero for vertices
    /// of flat triangles only).
    pub normals: Vec<Vec3>,
}

impl Welded {
    /// The bytes it holds.
    pub fn bytes(&self) -> u64 {
        memory::bytes_of::<[u32; 3]>(self.corners.len())
            .saturating_add(memory::bytes_of::<Vec3>(self.vertices.len()))
            .saturating_add(memory::bytes_of::<Vec3>(self.normals.len()))
    }
}

/// At most the bytes [`weld`] holds besides its result for `count` triangles: its lookup from
/// corner hashes to vertices.
pub fn transient_bytes(count: usize) -> u64 {
    // A hash, an index and the table's control byte and spare room.
    memory::bytes_of::<[u8; 24]>(count.saturating_mul(3))
}

/// The bytes of a welded object with `vertices` vertices, `keys` keys per vertex and `count`
/// triangles, normals stored when `smooth`.
pub fn bytes(count: usize, vertices: usize, keys: usize, smooth: bool) -> u64 {
    let per_vertex = keys.saturating_mul(1 + usize::from(smooth));
    memory::bytes_of::<[u32; 3]>(count).saturating_add(memory::bytes_of::<Vec3>(
        vertices.saturating_mul(per_vertex),
    ))
}

/// The corners of `keys` (triangle `j` at key `k` is `keys[k].0[j]`, its shading `keys[k].1[j]`)
/// welded into vertices, or `None` if the keys differ in length or there would be more key
/// vertices than 32-bit indices reach. The vertices are numbered in the order their first corners come.
pub fn weld(keys: &[(&[Triangle], &[Shading])]) -> Option<Welded> {
    let count = keys.first().map_or(0, |(t, _)| t.len());
    let n = keys.len();
    if keys
        .iter()
        .any(|(t, s)| t.len() != count || s.len() != count)
    {
        return None;
    }
    let smooth = keys
        .first()
        .is_some_and(|(_, s)| s.iter().any(|s| s.smooth));
    let mut out = Welded {
        corners: Vec::with_capacity(count),
        ..Welded::default()
    };
    // A closed mesh has about half as many vertices as triangles.
    let mut seen: FxHashMap<u64, u32> =
        FxHashMap::with_capacity_and_hasher(count / 2, Default::default());
    out.vertices.reserve(count / 2 * n);
    out.normals.reserve(if smooth { count / 2 * n } else { 0 });
    for j in 0..count {
        let corner_smooth = keys[0].1.get(j).is_some_and(|s| s.smooth);
        let mut corners = [0u32; 3];
        for (v, corner) in corners.iter_mut().enumerate() {
            let position = |k: usize| keys[k].0[j].v[v];
            let normal = |k: usize| {
                if corner_smooth {
                    keys[k].1[j].normals[v]
                } else {
                    Vec3::ZERO
                }
            };
            let mut h = FxHasher::default();
            h.write_u8(u8::from(corner_smooth));
            for k in 0..n {
                for x in position(k).to_array() {
                    h.write_u32(x.to_bits());
                }
                if corner_smooth {
                    for x in normal(k).to_array() {
                        h.write_u32(x.to_bits());
                    }
                }
            }
            let hash = h.finish();
            let same = |first: u32| {
                let at = first as usize;
                let bits = |a: Vec3, b: Vec3| {
                    a.to_array().map(f32::to_bits) == b.to_array().map(f32::to_bits)
                };
                (0..n).all(|k| {
                    out.vertices
                        .get(at + k)
                        .is_some_and(|&p| bits(p, position(k)))
                        && (!smooth || out.normals.get(at + k).is_some_and(|&q| bits(q, normal(k))))
                })
            };
            // A shared hash whose vertex differs (a collision) makes a vertex of its own.
            *corner = match seen.get(&hash) {
                Some(&first) if same(first) => first,
                known => {
                    let first = u32::try_from(out.vertices.len()).ok()?;
                    u32::try_from(out.vertices.len().checked_add(n)?).ok()?;
                    out.vertices.extend((0..n).map(position));
                    if smooth {
                        out.normals.extend((0..n).map(normal));
                    }
                    if known.is_none() {
                        seen.insert(hash, first);
                    }
                    first
                }
            };
        }
        out.corners.push(corners);
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fuji_kernel::Vec3;

    fn tri(a: [f32; 3], b: [f32; 3], c: [f32; 3]) -> Triangle {
        Triangle::new(Vec3::from(a), Vec3::from(b), Vec3::from(c))
    }

    #[test]
    fn corners_read_back_the_soup_and_share_only_equal_bits() {
        // Two triangles sharing an edge at key 0; at key 1 one shared corner moves apart by one
        // unit in the last place in the second triangle only, so it must not be shared.
        let k0 = [
            tri([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
            tri([1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]),
        ];
        let apart = f32::from_bits(1.0f32.to_bits() + 1);
        let k1 = [
            tri([0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0]),
            tri([1.0, 0.0, 1.0], [1.0, 1.0, 1.0], [0.0, apart, 1.0]),
        ];
        let shading = [Shading::flat(0); 2];
        let keys: [(&[Triangle], &[Shading]); 2] = [(&k0, &shading), (&k1, &shading)];
        let w = weld(&keys).expect("weld");
        assert_eq!(
            w.corners[0][1], w.corners[1][0],
            "the equal corner is shared"
        );
        assert_ne!(
            w.corners[0][2], w.corners[1][2],
            "the corner one ulp apart is not"
        );
        assert_eq!(w.vertices.len(), 5 * 2);
        assert!(w.normals.is_empty());
        for (k, key) in [&k0, &k1].into_iter().enumerate() {
            for (j, t) in key.iter().enumerate() {
                for v in 0..3 {
                    let p = w.vertices[w.corners[j][v] as usize + k];
                    assert_eq!(
                        p.to_array().map(f32::to_bits),
                        t.v[v].to_array().map(f32::to_bits)
                    );
                }
            }
        }
    }

    #[test]
    fn smooth_corners_share_only_equal_normals() {
        let k0 = [
            tri([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
            tri([1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]),
        ];
        let k1 = k0.map(|t| Triangle {
            v: t.v.map(|p| p + Vec3::Z),
        });
        let up = Shading {
            normals: [Vec3::Z; 3],
            smooth: true,
            material: 0,
        };
        // The second triangle's first corner (shared in position) has another normal.
        let other = Shading {
            normals: [Vec3::X, Vec3::Z, Vec3::Z],
            ..up
        };
        let shading = [up, other];
        let keys: [(&[Triangle], &[Shading]); 2] = [(&k0, &shading), (&k1, &shading)];
        let w = weld(&keys).expect("weld");
        assert_ne!(w.corners[0][1], w.corners[1][0]);
        assert_eq!(w.corners[0][2], w.corners[1][2]);
        assert_eq!(w.normals.len(), w.vertices.len());
        for k in 0..2 {
            for (j, s) in shading.iter().enumerate() {
                for v in 0..3 {
                    assert_eq!(w.normals[w.corners[j][v] as usize + k], s.normals[v]);
                }
            }
        }
    }
}
