//! PLY meshes (the Stanford scanning repository's format: ASCII, binary little- and big-endian),
//! read with `ply-rs-bw` into the same [`Mesh`] as OBJ files, with the same limits and checks:
//! a regular file under the mesh size limit, finite positions and normals, every index in range,
//! at least one face. Polygons are fanned into triangles; elements other than `vertex` and
//! `face` are read past and ignored.

use crate::mesh::Mesh;
use fuji_kernel::Vec3;
use ply_rs_bw::parser::Parser;
use ply_rs_bw::ply::{Property, PropertyAccess};
use std::path::Path;

fn float(p: &Property) -> Option<f32> {
    match *p {
        Property::Float(v) => Some(v),
        Property::Double(v) => Some(v as f32),
        Property::Char(v) => Some(f32::from(v)),
        Property::UChar(v) => Some(f32::from(v)),
        Property::Short(v) => Some(f32::from(v)),
        Property::UShort(v) => Some(f32::from(v)),
        Property::Int(v) => Some(v as f32),
        Property::UInt(v) => Some(v as f32),
        _ => None,
    }
}

#[derive(Default)]
struct Vertex {
    position: [Option<f32>; 3],
    normal: [Option<f32>; 3],
}

impl PropertyAccess for Vertex {
    fn new() -> Self {
        Self::default()
    }

    fn set_property(&mut self, name: &str, p: Property) {
        let slot = match name {
            "x" => &mut self.position[0],
            "y" => &mut self.position[1],
            "z" => &mut self.position[2],
            "nx" => &mut self.normal[0],
            "ny" => &mut self.normal[1],
            "nz" => &mut self.normal[2],
            _ => return,
        };
        *slot = float(&p);
    }
}

#[derive(Default)]
struct Face {
    /// The vertex indices; `None` when the list held a type that cannot be an index.
    indices: Option<Vec<i64>>,
}

impl PropertyAccess for Face {
    fn new() -> Self {
        Self::default()
    }

    fn set_property(&mut self, name: &str, p: Property) {
        if name != "vertex_indices" && name != "vertex_index" {
            return;
        }
        self.indices = match p {
            Property::ListChar(v) => Some(v.into_iter().map(i64::from).collect()),
            Property::ListUChar(v) => Some(v.into_iter().map(i64::from).collect()),
            Property::ListShort(v) => Some(v.into_iter().map(i64::from).collect()),
            Property::ListUShort(v) => Some(v.into_iter().map(i64::from).collect()),
            Property::ListInt(v) => Some(v.into_iter().map(i64::from).collect()),
            Property::ListUInt(v) => Some(v.into_iter().map(i64::from).collect()),
            _ => None,
        };
    }
}

/// An element that is read past.
struct Ignored;

impl PropertyAccess for Ignored {
    fn new() -> Self {
        Ignored
    }
}

/// Loads and checks the PLY file at `path`; the error says what is wrong with it.
pub fn load_ply(path: &Path) -> Result<Mesh, String> {
    let bytes = crate::input::read(path, crate::input::Kind::Mesh)?;
    let mut reader = &bytes[..];
    // The parser's messages run over several lines; the first says what is wrong.
    let invalid = |e: std::io::Error| {
        let text = e.to_string();
        format!("invalid PLY: {}", text.lines().next().unwrap_or("").trim())
    };
    let header = Parser::<Ignored>::new()
        .read_header(&mut reader)
        .map_err(invalid)?;
    let mut vertices = Vec::new();
    let mut faces = Vec::new();
    for (name, def) in &header.elements {
        match name.as_str() {
            "vertex" => {
                vertices = Parser::<Vertex>::new()
                    .read_payload_for_element(&mut reader, def, &header)
                    .map_err(invalid)?;
            }
            "face" => {
                faces = Parser::<Face>::new()
                    .read_payload_for_element(&mut reader, def, &header)
                    .map_err(invalid)?;
            }
            _ => {
                Parser::<Ignored>::new()
                    .read_payload_for_element(&mut reader, def, &header)
                    .map_err(invalid)?;
            }
        }
    }
    let mut mesh = Mesh::default();
    let has_normals = vertices
        .first()
        .is_some_and(|v| v.normal.iter().all(Option::is_some));
    for (i, v) in vertices.iter().enumerate() {
        let [Some(x), Some(y), Some(z)] = v.position else {
            return Err(format!("vertex {} lacks a numeric x, y or z", i + 1));
        };
        let p = Vec3::new(x, y, z);
        if !p.is_finite() {
            return Err(format!("vertex {} is not finite: {p}", i + 1));
        }
        mesh.positions.push(p);
        if has_normals {
            let [Some(x), Some(y), Some(z)] = v.normal else {
                return Err(format!(
                    "vertex {} lacks the normal the first one has",
                    i + 1
                ));
            };
            let n = Vec3::new(x, y, z);
            if !n.is_finite() {
                return Err(format!("normal {} is not finite: {n}", i + 1));
            }
            mesh.normals.push(n);
        }
    }
    let count = mesh.positions.len();
    for (f, face) in faces.iter().enumerate() {
        let Some(indices) = &face.indices else {
            return Err(format!("face {} has no integer list vertex_indices", f + 1));
        };
        if indices.len() < 3 {
            return Err(format!("face {} has {} vertices", f + 1, indices.len()));
        }
        let index = |i: i64| {
            u32::try_from(i)
                .ok()
                .filter(|&i| (i as usize) < count)
                .ok_or_else(|| {
                    format!(
                        "face {} refers to vertex {i} but there are {count} (from 0)",
                        f + 1
                    )
                })
        };
        let first = index(indices[0])?;
        for pair in indices[1..].windows(2) {
            mesh.faces.push([first, index(pair[0])?, index(pair[1])?]);
            mesh.face_materials.push(None);
        }
    }
    if mesh.faces.is_empty() {
        return Err("no faces (empty file, or a point cloud)".to_string());
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: &str = "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n\
                          element face 1\nproperty list uchar int vertex_indices\nend_header\n";

    fn write(bytes: &[u8]) -> (tempfile::TempDir, std::path::PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.ply");
        std::fs::write(&path, bytes).unwrap();
        (dir, path)
    }

    fn binary(big: bool) -> Vec<u8> {
        let format = if big {
            "binary_big_endian"
        } else {
            "binary_little_endian"
        };
        let mut b = format!("ply\nformat {format} 1.0\n{HEADER}").into_bytes();
        let quad = [
            [0.0f32, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        for v in quad {
            for c in v {
                b.extend(if big {
                    c.to_be_bytes()
                } else {
                    c.to_le_bytes()
                });
            }
        }
        b.push(4);
        for i in 0i32..4 {
            b.extend(if big {
                i.to_be_bytes()
            } else {
                i.to_le_bytes()
            });
        }
        b
    }

    #[test]
    fn ascii_and_both_binary_layouts_give_the_same_mesh() {
        let ascii = format!(
            "ply\nformat ascii 1.0\ncomment a quad\n{HEADER}0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n"
        );
        let (_d, p) = write(ascii.as_bytes());
        let a = load_ply(&p).unwrap();
        assert_eq!(a.faces, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(a.positions[2], Vec3::new(1.0, 1.0, 0.0));
        for big in [false, true] {
            let (_d, p) = write(&binary(big));
            assert_eq!(load_ply(&p).unwrap(), a, "big endian: {big}");
        }
    }

    #[test]
    fn broken_files_are_named_errors() {
        let ok = |body: &str| format!("ply\nformat ascii 1.0\n{HEADER}{body}");
        for (text, needle) in [
            (
                ok("0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 9\n"),
                "refers to vertex 9",
            ),
            (
                ok("0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 -1\n"),
                "refers to vertex -1",
            ),
            (ok("0 0 0\n1 0 0\n"), "invalid PLY"),
            (ok("0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 0 1\n"), "has 2 vertices"),
            (ok("0 0 0\n1 0 x\n1 1 0\n0 1 0\n3 0 1 2\n"), "invalid PLY"),
            ("not a ply file\n".to_string(), "invalid PLY"),
        ] {
            let (_d, p) = write(text.as_bytes());
            let err = load_ply(&p).unwrap_err();
            assert!(err.contains(needle), "{needle}: {err}");
        }
        // A vertex at infinity (binary: ASCII has no spelling for it).
        let mut b = binary(false);
        let at = b.len() - 17 - 4;
        b[at..at + 4].copy_from_slice(&f32::INFINITY.to_le_bytes());
        let (_d, p) = write(&b);
        assert!(load_ply(&p).unwrap_err().contains("not finite"));
        // Errors are one line.
        let (_d, p) = write(ok("0 0 0\n1 0 x\n").as_bytes());
        assert!(!load_ply(&p).unwrap_err().contains('\n'));
        // A header that claims more faces than the file holds.
        let mut b = binary(false);
        b.truncate(b.len() - 6);
        let (_d, p) = write(&b);
        assert!(load_ply(&p).unwrap_err().contains("invalid PLY"));
    }
}
