//! OBJ materials in a scene: faces take their MTL library's materials, mapped to fuji's; a
//! material the scene names wins; textures are reported once, not per key or per object.

use fuji_harness::build::{Overrides, Source};
use fuji_kernel::Vec3;

const OBJ: &str = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nusemtl red\nf 1 2 3\n\
                   usemtl glass\nf 2 4 3\n";
const MTL: &str = "newmtl red\nKd 1 0 0\nmap_Kd red.png\nnewmtl glass\nNi 1.4\nillum 7\n";

fn scene(dir: &std::path::Path, objects: &str) -> fuji_harness::build::Built {
    std::fs::write(dir.join("m.obj"), OBJ).unwrap();
    std::fs::write(dir.join("m.mtl"), MTL).unwrap();
    let text = format!(
        "[camera]\nposition = [0, 0, 5]\nlook_at = [0, 0, 0]\n\
         [materials.blue]\ndiffuse = [0, 0, 1]\n{objects}"
    );
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    Source::read(&path)
        .unwrap()
        .build(&Overrides::default())
        .unwrap()
}

#[test]
fn faces_take_the_library_materials_unless_the_scene_names_one() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = "[[objects]]\nshape = \"mesh\"\npath = \"m.obj\"\n";
    let b = scene(
        dir.path(),
        &format!(
            "{mesh}{mesh}transform = {{ translate = [3, 0, 0] }}\n{mesh}material = \"blue\"\n"
        ),
    );
    let m: Vec<_> = b
        .shading
        .iter()
        .map(|s| b.materials[s.material as usize])
        .collect();
    assert_eq!(m.len(), 6);
    // Both unnamed copies: red, then glass; the library's materials are taken once.
    for copy in [0, 2] {
        assert_eq!(m[copy].diffuse, Vec3::new(1.0, 0.0, 0.0));
        assert_eq!(
            (m[copy + 1].ior, m[copy + 1].transmission),
            (1.4, Vec3::ONE)
        );
    }
    assert_eq!(b.shading[0].material, b.shading[2].material);
    // The named one is blue throughout.
    assert!(m[4..].iter().all(|x| x.diffuse == Vec3::new(0.0, 0.0, 1.0)));
    // blue, the default grey, red and glass.
    assert_eq!(b.materials.len(), 4);
    // The texture is reported once.
    assert_eq!(b.warnings.len(), 1, "{:?}", b.warnings);
    assert!(b.warnings[0].contains("map_Kd red.png"));
}
