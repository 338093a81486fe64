//! A PLY mesh in a scene is the same scene as the OBJ of the same faces: the same triangles and
//! the same normals, so the same image.

use fuji_harness::build::{Overrides, Source};

#[test]
fn a_ply_mesh_builds_the_triangles_of_its_obj_twin() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("m.obj"),
        "v 0 0 0\nv 1 0 0\nv 1 1 0.5\nv 0 1 0\nf 1 2 3 4\n",
    )
    .unwrap();
    std::fs::write(
        d.join("m.ply"),
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n\
         property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\
         0 0 0\n1 0 0\n1 1 0.5\n0 1 0\n4 0 1 2 3\n",
    )
    .unwrap();
    let build = |mesh: &str| {
        let path = d.join(format!("{mesh}.toml"));
        std::fs::write(
            &path,
            format!(
                "[camera]\nposition = [0, 0, 5]\nlook_at = [0, 0, 0]\n[[objects]]\nshape = \
                 \"mesh\"\npath = \"{mesh}\"\ntransform = {{ rotate = [10, 20, 30] }}\n"
            ),
        )
        .unwrap();
        Source::read(&path)
            .unwrap()
            .build(&Overrides::default())
            .unwrap()
    };
    let (obj, ply) = (build("m.obj"), build("m.ply"));
    assert_eq!(obj.triangles, ply.triangles);
    assert_eq!(obj.shading, ply.shading);
}
