//! Wavefront OBJ meshes, loaded with `tobj` and checked before they reach the kernel.
//!
//! All models of a file are merged; faces are triangulated; positions and normals share one index
//! (`single_index`). Every position and normal must be finite and every index in range, and the
//! file must hold at least one face.

use fuji_kernel::Vec3;
use std::path::Path;

/// An indexed triangle mesh in object space.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Vertex normals, one per position, or empty.
    pub normals: Vec<Vec3>,
    /// Triangles as indices into `positions`.
    pub faces: Vec<[u32; 3]>,
}

/// Appends the triples of `flat` to `out` as vectors, refusing a non-finite one.
fn append_finite(out: &mut Vec<Vec3>, flat: &[f32], what: &str, model: &str) -> Result<(), String> {
    for (i, c) in flat.chunks_exact(3).enumerate() {
        let v = Vec3::new(c[0], c[1], c[2]);
        if !v.is_finite() {
            return Err(format!(
                "{what} {} of model '{model}' is not finite: {v}",
                i + 1
            ));
        }
        out.push(v);
    }
    Ok(())
}

/// The mesh's faces as triangles of its own vertices (object space, no transform).
pub fn triangles(mesh: &Mesh) -> Vec<fuji_kernel::triangle::Triangle> {
    mesh.faces
        .iter()
        .filter_map(|f| {
            let v = |i: u32| mesh.positions.get(i as usize).copied();
            Some(fuji_kernel::triangle::Triangle::new(
                v(f[0])?,
                v(f[1])?,
                v(f[2])?,
            ))
        })
        .collect()
}

/// Loads and checks the OBJ file at `path`; the error says what is wrong with it.
pub fn load_obj(path: &Path) -> Result<Mesh, String> {
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let bytes = crate::input::read(path, crate::input::Kind::Mesh)?;
    if let Err(e) = std::str::from_utf8(&bytes) {
        return Err(format!(
            "not an OBJ text file (invalid UTF-8 at byte {})",
            e.valid_up_to()
        ));
    }
    // A UTF-8 byte-order mark is not part of the first statement (tobj would drop that line).
    let text = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(&bytes);
    // Materials are not used: a missing .mtl must not fail the load.
    let (models, _materials) = tobj::load_obj_buf(&mut &text[..], &options, |_| {
        Ok((Vec::new(), Default::default()))
    })
    .map_err(|e| format!("invalid OBJ: {e}"))?;
    let mut mesh = Mesh::default();
    for model in &models {
        let m = &model.mesh;
        if m.positions.len() % 3 != 0 || m.indices.len() % 3 != 0 {
            return Err(format!("model '{}' has truncated data", model.name));
        }
        let base = u32::try_from(mesh.positions.len())
            .map_err(|_| "more vertices than 32-bit indices can address".to_string())?;
        let count = m.positions.len() / 3;
        let has_normals = !m.normals.is_empty();
        if has_normals && m.normals.len() != m.positions.len() {
            return Err(format!(
                "model '{}' has a normal count unlike its vertex count",
                model.name
            ));
        }
        append_finite(&mut mesh.positions, &m.positions, "vertex", &model.name)?;
        append_finite(&mut mesh.normals, &m.normals, "normal", &model.name)?;
        for (f, idx) in m.indices.chunks_exact(3).enumerate() {
            let mut face = [0u32; 3];
            for (slot, &i) in face.iter_mut().zip(idx) {
                if i as usize >= count {
                    return Err(format!(
                        "face {} of model '{}' refers to vertex {} but there are {count}",
                        f + 1,
                        model.name,
                        u64::from(i) + 1
                    ));
                }
                *slot = base + i;
            }
            mesh.faces.push(face);
        }
    }
    // A file whose models do not all carry normals gets computed normals throughout.
    if mesh.normals.len() != mesh.positions.len() {
        mesh.normals.clear();
    }
    if mesh.faces.is_empty() {
        return Err("no faces (empty file, or not an OBJ file)".to_string());
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(text: &[u8]) -> Result<Mesh, String> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.obj");
        std::fs::write(&path, text).unwrap();
        load_obj(&path)
    }

    /// A byte-order mark once dropped the first vertex and shifted every index after it.
    #[test]
    fn a_byte_order_mark_changes_nothing() {
        let plain = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\n";
        let marked = [&b"\xEF\xBB\xBF"[..], plain].concat();
        assert_eq!(load(&marked).unwrap(), load(plain).unwrap());
    }

    /// Indices of normals and texture coordinates out of range are refused, like vertices'.
    #[test]
    fn out_of_range_normal_and_texture_indices_are_refused() {
        let tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
        for (body, what) in [
            ("vn 0 0 1\nf 1//9 2//9 3//9\n", "normal"),
            ("vt 0 0\nf 1/7 2/7 3/7\n", "texcoord"),
            ("f 1 2 9\n", "vertex"),
        ] {
            let err = load(format!("{tri}{body}").as_bytes()).unwrap_err();
            assert!(err.contains(what) && err.contains("out of bounds"), "{err}");
        }
    }
}
