//! Indexed MB triangles, whose corners share vertex keys, read the same keys, normals, bounds
//! and hits as the same triangles with their keys stored one triangle per key.

use fuji_kernel::motion::{
    INDEXED, Motion, MotionError, MotionTriangle, STORED, Slices, Span, Sphere, bound_motion,
    spans_for,
};
use fuji_kernel::ray::Ray;
use fuji_kernel::triangle::Triangle;
use glam::Vec3;
use proptest::prelude::*;

/// A deforming mesh: each vertex's keys (and normals), and triangles as vertex triples (some
/// repeated, some degenerate), each smooth or flat.
#[derive(Clone, Debug)]
struct Mesh {
    keys: usize,
    positions: Vec<Vec<Vec3>>,
    normals: Vec<Vec<Vec3>>,
    faces: Vec<([usize; 3], bool)>,
}

fn v3(r: f32) -> impl Strategy<Value = Vec3> {
    (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn mesh() -> impl Strategy<Value = Mesh> {
    (2usize..6, 3usize..9).prop_flat_map(|(keys, vertices)| {
        let vertex = (
            prop::collection::vec(v3(2.0), keys),
            prop::collection::vec(v3(1.0), keys),
        );
        (
            prop::collection::vec(vertex, vertices),
            prop::collection::vec(
                ([0..vertices, 0..vertices, 0..vertices], any::<bool>()),
                1..12,
            ),
        )
            .prop_map(move |(vs, faces)| Mesh {
                keys,
                positions: vs.iter().map(|v| v.0.clone()).collect(),
                normals: vs.into_iter().map(|v| v.1).collect(),
                faces,
            })
    })
}

impl Mesh {
    /// Face `f`'s triangle at each key.
    fn face_keys(&self, f: [usize; 3]) -> Vec<Triangle> {
        (0..self.keys)
            .map(|k| Triangle {
                v: f.map(|v| self.positions[v][k]),
            })
            .collect()
    }
}

/// Owned slices of one way of storing a [`Mesh`].
#[derive(Default)]
struct Store {
    triangles: Vec<MotionTriangle>,
    keys: Vec<Triangle>,
    normals: Vec<[Vec3; 3]>,
    spans: Vec<Span>,
    corners: Vec<[u32; 3]>,
    vertices: Vec<Vec3>,
    vertex_normals: Vec<Vec3>,
}

impl Store {
    fn motion(&self) -> Result<Motion<'_>, MotionError> {
        Motion::from_slices(Slices {
            triangles: &self.triangles,
            keys: &self.keys,
            normals: &self.normals,
            spans: &self.spans,
            corners: &self.corners,
            vertices: &self.vertices,
            vertex_normals: &self.vertex_normals,
            ..Slices::default()
        })
    }

    /// Appends the spans of `keys` and gives where they start, how many per segment and the
    /// whole sphere.
    fn bound(&mut self, keys: &[Triangle]) -> (u32, u32, Sphere) {
        let first = self.spans.len() as u32;
        let per = spans_for(keys);
        let mut spans = vec![Span::ZERO; (keys.len() - 1) * per as usize];
        let bound = bound_motion(keys, per, &mut spans).expect("finite keys");
        self.spans.extend(spans);
        (first, per, bound)
    }

    fn stored(mesh: &Mesh) -> Self {
        let mut s = Store::default();
        for &(f, smooth) in &mesh.faces {
            let keys = mesh.face_keys(f);
            let (first_span, spans, bound) = s.bound(&keys);
            s.triangles.push(MotionTriangle {
                first_key: s.keys.len() as u32,
                keys: mesh.keys as u32,
                rest: STORED,
                first_normal: s.normals.len() as u32,
                first_span,
                spans,
                bound,
                material: 0,
                smooth,
            });
            s.keys.extend(keys);
            if smooth {
                s.normals
                    .extend((0..mesh.keys).map(|k| f.map(|v| mesh.normals[v][k])));
            }
        }
        s
    }

    fn indexed(mesh: &Mesh) -> Self {
        let mut s = Store::default();
        for v in 0..mesh.positions.len() {
            s.vertices.extend(&mesh.positions[v]);
            s.vertex_normals.extend(&mesh.normals[v]);
        }
        for &(f, smooth) in &mesh.faces {
            let keys = mesh.face_keys(f);
            let (first_span, spans, bound) = s.bound(&keys);
            s.triangles.push(MotionTriangle {
                first_key: s.corners.len() as u32,
                keys: mesh.keys as u32,
                rest: INDEXED,
                first_normal: 0,
                first_span,
                spans,
                bound,
                material: 0,
                smooth,
            });
            s.corners.push(f.map(|v| (v * mesh.keys) as u32));
        }
        s
    }
}

fn bits(t: Option<Triangle>) -> Option<[[u32; 3]; 3]> {
    t.map(|t| t.v.map(|p| p.to_array().map(f32::to_bits)))
}

fn controls(m: &Motion, i: u32) -> Vec<[u32; 3]> {
    let mut out = Vec::new();
    m.for_each_control(i, |v| out.push(v.to_array().map(f32::to_bits)));
    out
}

proptest! {
    #![proptest_config(ProptestConfig {
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::Direct(concat!(env!("CARGO_TARGET_TMPDIR"), "/proptest-regressions/kernel-indexed.txt")),
        )),
        ..ProptestConfig::with_cases(256)
    })]

    #[test]
    fn indexed_keys_read_as_stored_ones(
        mesh in mesh(),
        times in prop::collection::vec(-0.1f32..1.1, 8),
        boxes in prop::collection::vec((v3(3.0), v3(1.0)), 8),
        rays in prop::collection::vec((v3(4.0), any::<prop::sample::Index>(), 0usize..4, 0.0f32..1.0), 16),
    ) {
        let (stored, indexed) = (Store::stored(&mesh), Store::indexed(&mesh));
        let (a, b) = (stored.motion().expect("stored"), indexed.motion().expect("indexed"));
        prop_assert!(b.bytes() > 0);
        for i in 0..a.len() as u32 {
            for k in 0..mesh.keys + 1 {
                prop_assert_eq!(bits(a.key(i, k)), bits(b.key(i, k)));
            }
            prop_assert_eq!(controls(&a, i), controls(&b, i));
            prop_assert_eq!(a.bounds(i), b.bounds(i));
            for &t in &times {
                prop_assert_eq!(bits(a.triangle_at(i, t)), bits(b.triangle_at(i, t)));
                let normals = |m: &Motion| m.normals_at(i, t).map(|n| n.map(|v| v.to_array().map(f32::to_bits)));
                prop_assert_eq!(normals(&a), normals(&b));
            }
            for &(c, h) in &boxes {
                let h = h.abs();
                prop_assert_eq!(a.may_overlap(i, c, h), b.may_overlap(i, c, h));
            }
        }
        // Aimed at a vertex, an edge's middle (shared by a neighbour) or the centroid of a
        // triangle at the ray's time.
        for (o, face, at, time) in &rays {
            let i = face.index(a.len()) as u32;
            let Some(t) = a.triangle_at(i, *time) else { continue };
            let target = match at {
                0 => t.v[0],
                1 => (t.v[0] + t.v[1]) * 0.5,
                2 => (t.v[1] + t.v[2]) * 0.5,
                _ => (t.v[0] + t.v[1] + t.v[2]) / 3.0,
            };
            let Some(d) = (target - *o).try_normalize() else { continue };
            let ray = Ray::new(*o, d).at_time(*time);
            prop_assert_eq!(a.brute_closest(&ray, 0), b.brute_closest(&ray, 0));
        }
    }
}

#[test]
fn indexed_slices_out_of_range_are_refused() {
    let mesh = Mesh {
        keys: 2,
        positions: vec![
            vec![Vec3::ZERO, Vec3::Z],
            vec![Vec3::X, Vec3::X + Vec3::Z],
            vec![Vec3::Y, Vec3::Y + Vec3::Z],
        ],
        normals: vec![vec![Vec3::Z; 2]; 3],
        faces: vec![([0, 1, 2], true)],
    };
    let good = Store::indexed(&mesh);
    assert!(good.motion().is_ok());
    let with = |edit: &dyn Fn(&mut Store)| {
        let mut s = Store::indexed(&mesh);
        edit(&mut s);
        s.motion().err()
    };
    assert_eq!(with(&|s| s.corners.clear()), Some(MotionError::Range(0)));
    // The last vertex's keys run one past the end.
    assert_eq!(with(&|s| s.corners[0][2] = 5), Some(MotionError::Range(0)));
    assert_eq!(
        with(&|s| s.corners[0][0] = u32::MAX),
        Some(MotionError::Range(0))
    );
    assert_eq!(
        with(&|s| s.vertex_normals.truncate(5)),
        Some(MotionError::Normals(0))
    );
    // A flat triangle reads no normals.
    assert_eq!(
        with(&|s| {
            s.vertex_normals.clear();
            s.triangles[0].smooth = false;
        }),
        None
    );
    assert_eq!(
        with(&|s| s.vertices[3] = Vec3::NAN),
        Some(MotionError::NonFinite(0))
    );
    assert_eq!(
        with(&|s| s.vertex_normals[1] = Vec3::INFINITY),
        Some(MotionError::NonFinite(0))
    );
}
