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
use rustc_hash::FxHasher;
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

/// At most the bytes [`weld`] holds besides its result for `count` triangles: per corner its
/// hash and index, the first corner equal to it and its vertex.
pub fn transient_bytes(count: usize) -> u64 {
    memory::bytes_of::<(u64, u32, u32, u32)>(count.saturating_mul(3))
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
/// vertices than 32-bit indices reach. The vertices are numbered in the order their first corners
/// come.
pub fn weld(keys: &[(&[Triangle], &[Shading])]) -> Option<Welded> {
    weld_by(keys, |bits| {
        let mut h = FxHasher::default();
        bits.iter().for_each(|&x| h.write_u32(x));
        h.finish()
    })
}

/// [`weld`], with `hash` of a corner's bits.
fn weld_by(keys: &[(&[Triangle], &[Shading])], hash: impl Fn(&[u32]) -> u64) -> Option<Welded> {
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
    let corner_count = count.checked_mul(3)?;
    let corner_smooth = |c: usize| keys[0].1[c / 3].smooth;
    let position = |c: usize, k: usize| keys[k].0[c / 3].v[c % 3];
    let normal = |c: usize, k: usize| {
        if corner_smooth(c) {
            keys[k].1[c / 3].normals[c % 3]
        } else {
            Vec3::ZERO
        }
    };
    let bits = |v: Vec3| v.to_array().map(f32::to_bits);
    // Corners sorted by the hash of their bits, ties in their order: equal corners are
    // neighbours, and the first of them comes first.
    let mut words = Vec::with_capacity(1 + 6 * n);
    let mut by_hash: Vec<(u64, u32)> = (0..corner_count)
        .map(|c| {
            words.clear();
            words.push(u32::from(corner_smooth(c)));
            for k in 0..n {
                words.extend(bits(position(c, k)));
                words.extend(bits(normal(c, k)));
            }
            Some((hash(&words), u32::try_from(c).ok()?))
        })
        .collect::<Option<_>>()?;
    by_hash.sort_unstable();
    // The first corner of the same hash, whose vertex each takes if their bits agree.
    let mut first: Vec<u32> = (0..corner_count as u32).collect();
    for group in by_hash.chunk_by(|a, b| a.0 == b.0) {
        for &(_, c) in group {
            first[c as usize] = group[0].1;
        }
    }
    drop(by_hash);
    let mut out = Welded {
        corners: Vec::with_capacity(count),
        ..Welded::default()
    };
    let mut vertex = vec![0u32; corner_count];
    for c in 0..corner_count {
        let f = first[c] as usize;
        // The bits are compared with the vertex's, read back from where they were stored; a
        // corner whose hash collides with another's makes a vertex of its own.
        let shared = (f != c).then(|| vertex[f]).filter(|&v| {
            let at = v as usize;
            corner_smooth(c) == corner_smooth(f)
                && (0..n).all(|k| {
                    out.vertices.get(at + k).map(|&p| bits(p)) == Some(bits(position(c, k)))
                        && (!smooth
                            || out.normals.get(at + k).map(|&q| bits(q))
                                == Some(bits(normal(c, k))))
                })
        });
        vertex[c] = if let Some(v) = shared {
            v
        } else {
            let at = u32::try_from(out.vertices.len()).ok()?;
            u32::try_from(out.vertices.len().checked_add(n)?).ok()?;
            out.vertices.extend((0..n).map(|k| position(c, k)));
            if smooth {
                out.normals.extend((0..n).map(|k| normal(c, k)));
            }
            at
        };
    }
    out.corners
        .extend(vertex.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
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

    /// Corners whose hashes collide are still told apart by their bits: with every hash the
    /// same, every corner still reads back its own keys (in vertices of their own).
    #[test]
    fn colliding_hashes_are_told_apart() {
        let shift = |t: &Triangle, d: Vec3| Triangle {
            v: t.v.map(|p| p + d),
        };
        let k0: Vec<Triangle> = (0..6)
            .map(|i| {
                let x = (i / 2) as f32;
                tri([x, 0.0, 0.0], [x + 1.0, 0.0, 0.0], [x, 1.0, (i % 2) as f32])
            })
            .collect();
        let k1: Vec<Triangle> = k0.iter().map(|t| shift(t, Vec3::Y)).collect();
        let shading = [Shading::flat(0); 6];
        let keys: [(&[Triangle], &[Shading]); 2] = [(&k0, &shading), (&k1, &shading)];
        let real = weld(&keys).expect("weld");
        let colliding = weld_by(&keys, |_| 7).expect("weld");
        assert!(real.vertices.len() < 6 * 3 * 2);
        assert!(colliding.vertices.len() >= real.vertices.len());
        for w in [&real, &colliding] {
            for (k, key) in [&k0, &k1].into_iter().enumerate() {
                for (j, t) in key.iter().enumerate() {
                    for v in 0..3 {
                        assert_eq!(w.vertices[w.corners[j][v] as usize + k], t.v[v]);
                    }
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
