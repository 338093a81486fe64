//! Wavefront OBJ meshes, loaded with `tobj` and checked before they reach the kernel.
//!
//! All models of a file are merged; faces are triangulated; positions and normals share one index
//! (`single_index`). Every position and normal must be finite and every index in range, and the
//! file must hold at least one face.
//!
//! The materials of the file's MTL library are mapped to fuji's (see [`map_material`]); a
//! library that cannot be read leaves its faces grey with a warning, and textures are reported
//! as ignored.

use fuji_kernel::Vec3;
use fuji_kernel::material::Material;
use std::cell::RefCell;
use std::path::{Path, PathBuf};

/// A material of a mesh's MTL library, mapped to fuji's.
#[derive(Clone, Debug, PartialEq)]
pub struct MtlMaterial {
    /// Its name in the library.
    pub name: String,
    /// What fuji renders.
    pub material: Material,
}

/// An indexed triangle mesh in object space.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Vertex normals, one per position, or empty.
    pub normals: Vec<Vec3>,
    /// Triangles as indices into `positions`.
    pub faces: Vec<[u32; 3]>,
    /// Per face, its material's index in `materials`, if the file gave it one.
    pub face_materials: Vec<Option<u32>>,
    /// The materials of the file's MTL library.
    pub materials: Vec<MtlMaterial>,
    /// What was read but not used, or could not be read, one line each.
    pub warnings: Vec<String>,
}

fn unit3(material: &str, key: &str, v: [f32; 3]) -> Result<Vec3, String> {
    if v.iter().all(|c| (0.0..=1.0).contains(c)) {
        Ok(Vec3::from_array(v))
    } else {
        Err(format!(
            "material '{material}': {key} {} {} {} is outside 0..1",
            v[0], v[1], v[2]
        ))
    }
}

fn unit(material: &str, key: &str, v: f32) -> Result<f32, String> {
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("material '{material}': {key} {v} is outside 0..1"))
    }
}

/// Maps an MTL material to fuji's:
///
/// - `Kd` is the diffuse albedo (fuji's default grey without it);
/// - `illum 3` makes `Ks` a mirror reflectance;
/// - an opacity below 1 (`d`, or `Tr` = 1 - d) or `illum` 4, 6 or 7 makes it glass of index
///   `Ni` (1.5 without it) and transmittance `Tf` (without it, 1 - opacity, or white for an
///   opaque `illum` 4, 6 or 7); an opacity below 1 scales the diffuse albedo by the opacity, and
///   `illum` 4, 6 or 7 leave no diffuse part (the Fresnel term reflects).
///
/// Colours and opacities outside 0..1 and an index that is not positive are errors.
pub fn map_material(m: &tobj::Material) -> Result<Material, String> {
    let name = m.name.as_str();
    let floats = |key: &str| -> Result<Option<Vec<f32>>, String> {
        m.unknown_param
            .get(key)
            .map(|text| {
                text.split_whitespace()
                    .map(|w| w.parse::<f32>())
                    .collect::<Result<Vec<f32>, _>>()
                    .map_err(|_| format!("material '{name}': {key} `{text}` is not a number"))
            })
            .transpose()
    };
    let mut diffuse = match m.diffuse {
        Some(kd) => unit3(name, "Kd", kd)?,
        None => Material::DEFAULT.diffuse,
    };
    let illum = m.illumination_model;
    let mirror = match (illum, m.specular) {
        (Some(3), Some(ks)) => unit3(name, "Ks", ks)?,
        _ => Vec3::ZERO,
    };
    let tr = match floats("Tr")?.as_deref() {
        None => None,
        Some([t]) => Some(unit(name, "Tr", *t)?),
        Some(_) => return Err(format!("material '{name}': Tr takes one number")),
    };
    let opacity = match (m.dissolve, tr) {
        (Some(d), _) => unit(name, "d", d)?,
        (None, Some(t)) => 1.0 - t,
        (None, None) => 1.0,
    };
    let dielectric = matches!(illum, Some(4 | 6 | 7));
    let mut material = Material {
        diffuse,
        mirror,
        ..Material::DEFAULT
    };
    if opacity < 1.0 || dielectric {
        let ior = m.optical_density.unwrap_or(1.5);
        if !(ior.is_finite() && ior > 0.0) {
            return Err(format!(
                "material '{name}': Ni {ior} is not a positive index"
            ));
        }
        let transmission = match floats("Tf")?.as_deref() {
            None if opacity < 1.0 => Vec3::splat(1.0 - opacity),
            None => Vec3::ONE,
            Some([t]) => Vec3::splat(unit(name, "Tf", *t)?),
            Some([r, g, b]) => unit3(name, "Tf", [*r, *g, *b])?,
            Some(_) => return Err(format!("material '{name}': Tf takes one or three numbers")),
        };
        diffuse = if dielectric {
            Vec3::ZERO
        } else {
            diffuse * opacity
        };
        material = Material {
            diffuse,
            transmission,
            ior,
            ..material
        };
    }
    Ok(material)
}

/// Refuses an MTL colour line (`Ka`, `Kd`, `Ks`, `Ke`) with fewer than three values, which
/// `tobj` would panic on.
fn check_colour_lines(bytes: &[u8]) -> Result<(), String> {
    let text = String::from_utf8_lossy(bytes);
    for (n, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        if let Some(key @ ("Ka" | "Kd" | "Ks" | "Ke")) = words.next() {
            if words.count() < 3 {
                return Err(format!(
                    "invalid MTL: line {}: {key} takes three numbers",
                    n + 1
                ));
            }
        }
    }
    Ok(())
}

/// The textures `m` names, which fuji does not use.
fn textures(m: &tobj::Material) -> Vec<String> {
    [
        ("map_Ka", &m.ambient_texture),
        ("map_Kd", &m.diffuse_texture),
        ("map_Ks", &m.specular_texture),
        ("bump", &m.normal_texture),
        ("map_Ns", &m.shininess_texture),
        ("map_d", &m.dissolve_texture),
    ]
    .into_iter()
    .filter_map(|(key, t)| t.as_ref().map(|t| format!("{key} {t}")))
    .collect()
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

/// Loads and checks the mesh at `path`: PLY for a `.ply` extension (any case), else OBJ.
pub fn load(path: &Path) -> Result<Mesh, String> {
    let ply = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ply"));
    if ply {
        crate::ply::load_ply(path)
    } else {
        load_obj(path)
    }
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
    let dir = path
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    // A library that cannot be read leaves its faces grey: a missing .mtl must not fail the load.
    let warnings = RefCell::new(Vec::new());
    let (models, materials) = tobj::load_obj_buf(&mut &text[..], &options, |lib| {
        let lib_path = dir.join(lib);
        let read = crate::input::read(&lib_path, crate::input::Kind::Mesh).and_then(|b| {
            check_colour_lines(&b)?;
            tobj::load_mtl_buf(&mut &b[..]).map_err(|e| format!("invalid MTL: {e}"))
        });
        read.or_else(|e| {
            warnings.borrow_mut().push(format!(
                "material library {}: {e}; its faces are grey",
                lib_path.display()
            ));
            Ok((Vec::new(), Default::default()))
        })
    })
    .map_err(|e| format!("invalid OBJ: {e}"))?;
    let materials = materials.unwrap_or_default();
    let mut mesh = Mesh {
        warnings: warnings.into_inner(),
        ..Mesh::default()
    };
    let mut ignored = Vec::new();
    for m in &materials {
        mesh.materials.push(MtlMaterial {
            name: m.name.clone(),
            material: map_material(m)?,
        });
        ignored.extend(textures(m));
    }
    if !ignored.is_empty() {
        mesh.warnings.push(format!(
            "textures are ignored ({}); the materials' colours are used",
            ignored.join(", ")
        ));
    }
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
            let material = m
                .material_id
                .filter(|&i| i < mesh.materials.len())
                .and_then(|i| u32::try_from(i).ok());
            mesh.face_materials.push(material);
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

    fn mtl(text: &str) -> tobj::Material {
        let (mut m, _) = tobj::load_mtl_buf(&mut text.as_bytes()).unwrap();
        m.remove(0)
    }

    #[test]
    fn mtl_materials_map_to_diffuse_mirror_and_glass() {
        let red = map_material(&mtl("newmtl a\nKd 0.8 0.1 0.1\n")).unwrap();
        assert_eq!(red.diffuse, Vec3::new(0.8, 0.1, 0.1));
        assert_eq!((red.mirror, red.transmission), (Vec3::ZERO, Vec3::ZERO));
        // Ks is a mirror only under illum 3.
        let shiny = map_material(&mtl("newmtl a\nKd 0.2 0.2 0.2\nKs 0.5 0.5 0.5\n")).unwrap();
        assert_eq!(shiny.mirror, Vec3::ZERO);
        let mirror =
            map_material(&mtl("newmtl a\nKd 0.2 0.2 0.2\nKs 0.5 0.6 0.7\nillum 3\n")).unwrap();
        assert_eq!(mirror.mirror, Vec3::new(0.5, 0.6, 0.7));
        // Glass: illum 7 with Ni, no diffuse part, white without Tf.
        let glass = map_material(&mtl("newmtl g\nKd 0.5 0.5 0.5\nNi 1.33\nillum 7\n")).unwrap();
        assert_eq!(
            (glass.ior, glass.diffuse, glass.transmission),
            (1.33, Vec3::ZERO, Vec3::ONE)
        );
        let tinted = map_material(&mtl("newmtl g\nillum 4\nTf 0.9 1 0.8\n")).unwrap();
        assert_eq!(
            (tinted.ior, tinted.transmission),
            (1.5, Vec3::new(0.9, 1.0, 0.8))
        );
        // d and Tr below opacity 1: glass whose diffuse part is scaled by the opacity.
        for text in [
            "newmtl h\nKd 0.5 0.5 0.5\nd 0.25\n",
            "newmtl h\nKd 0.5 0.5 0.5\nTr 0.75\n",
        ] {
            let m = map_material(&mtl(text)).unwrap();
            assert_eq!(m.diffuse, Vec3::splat(0.125), "{text}");
            assert_eq!(m.transmission, Vec3::splat(0.75), "{text}");
        }
        // No Kd: fuji's grey.
        assert_eq!(map_material(&mtl("newmtl e\n")).unwrap(), Material::DEFAULT);
    }

    /// A colour of two values in a library once panicked in `tobj` (found by fuzzing): now the
    /// library is reported unreadable and the faces are grey.
    #[test]
    fn a_short_colour_line_is_an_unreadable_library_not_a_panic() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("m.mtl"), "newmtl red\nKd 1 00\n").unwrap();
        let obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n";
        std::fs::write(dir.path().join("m.obj"), obj).unwrap();
        let mesh = load_obj(&dir.path().join("m.obj")).unwrap();
        assert!(mesh.materials.is_empty());
        assert!(
            mesh.warnings[0].contains("line 2: Kd takes three numbers"),
            "{:?}",
            mesh.warnings
        );
    }

    #[test]
    fn bad_mtl_values_are_named() {
        for (text, needle) in [
            ("newmtl x\nKd 1.5 0 0\n", "Kd 1.5 0 0 is outside 0..1"),
            ("newmtl x\nd 2\n", "d 2 is outside"),
            ("newmtl x\nTr abc\n", "Tr `abc` is not a number"),
            (
                "newmtl x\nillum 7\nNi -1\n",
                "Ni -1 is not a positive index",
            ),
            (
                "newmtl x\nillum 7\nTf 1 1\n",
                "Tf takes one or three numbers",
            ),
        ] {
            let err = map_material(&mtl(text)).unwrap_err();
            assert!(
                err.contains("material 'x'") && err.contains(needle),
                "{err}"
            );
        }
    }

    #[test]
    fn faces_take_their_library_materials_and_textures_are_reported() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(
            dir.path().join("m.mtl"),
            "newmtl red\nKd 1 0 0\nmap_Kd red.png\nnewmtl steel\nKs 0.9 0.9 0.9\nillum 3\n",
        )
        .unwrap();
        let obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nusemtl red\nf 1 2 3\n\
                   usemtl steel\nf 2 4 3\n";
        std::fs::write(dir.path().join("m.obj"), obj).unwrap();
        let mesh = load_obj(&dir.path().join("m.obj")).unwrap();
        assert_eq!(mesh.materials.len(), 2);
        let names: Vec<&str> = mesh
            .face_materials
            .iter()
            .map(|m| mesh.materials[m.unwrap() as usize].name.as_str())
            .collect();
        assert_eq!(names, ["red", "steel"]);
        assert_eq!(mesh.materials[1].material.mirror, Vec3::splat(0.9));
        assert_eq!(mesh.warnings.len(), 1, "{:?}", mesh.warnings);
        assert!(
            mesh.warnings[0].contains("map_Kd red.png"),
            "{:?}",
            mesh.warnings
        );

        // Without its library the mesh loads grey, with a warning.
        std::fs::remove_file(dir.path().join("m.mtl")).unwrap();
        let grey = load_obj(&dir.path().join("m.obj")).unwrap();
        assert!(grey.materials.is_empty() && grey.face_materials.iter().all(Option::is_none));
        assert!(grey.warnings[0].contains("m.mtl") && grey.warnings[0].contains("grey"));
    }
}
