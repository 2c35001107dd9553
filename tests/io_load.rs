//! Loading the formats facefit reads, from fixtures the tests write themselves, plus the real
//! Lee Perry-Smith head scan when `../shared/data` is present.

mod io_common;

use std::path::Path;

use facefit::io::{load_mesh, load_mesh_with_limit, TextureSource};
use glam::{Vec2, Vec3};
use io_common::*;

#[test]
fn real_head_scan_obj_loads_with_seams_mapped_back() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/lee-perry-smith/head.obj");
    if !path.is_file() {
        println!("skipped: {} is absent", path.display());
        return;
    }
    let loaded = load_mesh(&path).unwrap();
    let mesh = &loaded.mesh;
    assert_eq!(mesh.triangles.len(), 17_672);
    let source = mesh.source_vertex.as_ref().expect("the atlas has seams");
    assert_eq!(source.len(), mesh.positions.len());
    assert!(mesh.positions.len() > 8_838, "seams split some vertices");
    // Every original vertex is represented, the first 8,838 in file order.
    let mut seen = vec![false; 8_838];
    for (i, &s) in source.iter().enumerate() {
        assert!((s as usize) < 8_838);
        assert_eq!(mesh.positions[i], mesh.positions[s as usize]);
        seen[s as usize] = true;
    }
    assert!(seen.iter().all(|s| *s));
    assert!(source[..8_838]
        .iter()
        .enumerate()
        .all(|(i, &s)| s as usize == i));
    let uvs = mesh.uvs.as_ref().unwrap();
    assert!(uvs
        .iter()
        .all(|uv| (0.0..=1.0).contains(&uv.x) && (0.0..=1.0).contains(&uv.y)));
    match &loaded.texture {
        Some(TextureSource::File(p)) => assert!(p.ends_with("Map-COL.jpg"), "{}", p.display()),
        other => panic!("texture not found: {other:?}"),
    }
    assert_eq!(loaded.units, None);
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
}

#[test]
fn obj_with_a_mediapipe_style_seam_and_a_texture() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "face.png", b"\x89PNG");
    write(dir.path(), "face.mtl", b"newmtl m\nmap_Kd face.png\n");
    // A strip of two quads whose middle column carries two UVs (the atlas is cut there).
    let obj = "mtllib face.mtl\nusemtl m\n\
        v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nv 1 1 0\nv 2 1 0\n\
        vt 0 0\nvt 0.4 0\nvt 0 1\nvt 0.4 1\nvt 0.6 0\nvt 1 0\nvt 0.6 1\nvt 1 1\n\
        f 1/1 2/2 5/4 4/3\nf 2/5 3/6 6/8 5/7\n";
    let p = write(dir.path(), "face.obj", obj.as_bytes());
    let m = load_mesh(&p).unwrap();
    assert_eq!(m.mesh.positions.len(), 8);
    assert_eq!(m.mesh.triangles.len(), 4);
    assert_eq!(m.mesh.source_vertex.as_ref().unwrap()[6..], [1, 4]);
    assert_eq!(m.mesh.uvs.as_ref().unwrap()[6], Vec2::new(0.6, 0.0));
    assert_eq!(
        m.texture,
        Some(TextureSource::File(dir.path().join("face.png")))
    );
}

fn check_square(path: &Path) {
    let m = load_mesh(path).unwrap();
    assert_eq!(m.mesh.positions[2], Vec3::new(1.0, 1.0, 0.0));
    assert_eq!(m.mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    assert_eq!(m.mesh.uvs.as_ref().unwrap()[3], Vec2::new(0.0, 1.0));
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
}

#[test]
fn ply_ascii_and_both_binary_encodings_agree() {
    let dir = tempfile::tempdir().unwrap();
    let ascii = ascii_square();
    check_square(&write(dir.path(), "ascii.ply", &ascii));
    check_square(&write(dir.path(), "le.ply", &binary_square(false)));
    check_square(&write(dir.path(), "be.ply", &binary_square(true)));
}

#[test]
fn over_the_triangle_limit_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "le.ply", &binary_square(false));
    let e = load_mesh_with_limit(&p, 1).unwrap_err();
    assert!(e.to_string().contains("le.ply"), "{e}");
    assert!(e.message.contains("limit of 1"), "{e}");
}

fn check_gltf_square(m: &facefit::io::LoadedMesh) {
    assert_eq!(m.units.as_deref(), Some("m"));
    assert_eq!(m.mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    // World = translate(10, 0, 0) * scale(2).
    assert_eq!(m.mesh.positions[2], Vec3::new(12.0, 2.0, 0.0));
    // Back in the OBJ convention (v up).
    assert_eq!(m.mesh.uvs.as_ref().unwrap()[3], Vec2::new(0.0, 1.0));
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
}

#[test]
fn gltf_with_a_bin_file_and_a_texture_file() {
    let dir = tempfile::tempdir().unwrap();
    let bin = gltf_bin(&[]);
    write(dir.path(), "square data.bin", &bin);
    write(dir.path(), "albedo.png", b"\x89PNG");
    let json = gltf_json(
        r#""uri": "square%20data.bin","#,
        bin.len(),
        r#"{"uri": "albedo.png"}"#,
    );
    let p = write(dir.path(), "square.gltf", json.as_bytes());
    let m = load_mesh(&p).unwrap();
    check_gltf_square(&m);
    assert_eq!(
        m.texture,
        Some(TextureSource::File(dir.path().join("albedo.png")))
    );
}

#[test]
fn glb_with_an_embedded_texture() {
    let dir = tempfile::tempdir().unwrap();
    let png = b"\x89PNG";
    let bin = gltf_bin(png);
    let json = gltf_json(
        "",
        bin.len(),
        r#"{"bufferView": 3, "mimeType": "image/png"}"#,
    );
    let p = write(dir.path(), "square.glb", &glb(&json, &bin));
    let m = load_mesh(&p).unwrap();
    check_gltf_square(&m);
    assert_eq!(
        m.texture,
        Some(TextureSource::Embedded {
            bytes: png.to_vec(),
            mime: "image/png".into()
        })
    );
}

#[test]
fn a_seam_split_mesh_survives_write_obj_and_load() {
    use facefit::geom::TriMesh;
    use facefit::io::obj_write::{write_obj, ObjMaterial, ObjPart};
    let mut mesh = TriMesh::new(
        vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::X],
        vec![[0, 1, 2], [3, 2, 0]],
    );
    mesh.uvs = Some(vec![Vec2::ZERO, Vec2::X, Vec2::Y, Vec2::ONE]);
    mesh.source_vertex = Some(vec![0, 1, 2, 1]);
    mesh.normals = Some(vec![Vec3::Z; 4]);
    let dir = tempfile::tempdir().unwrap();
    let texture = write(dir.path(), "albedo.png", b"\x89PNG");
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let path = out.join("skin.obj");
    let material = ObjMaterial {
        name: "skin".into(),
        diffuse: [1.0, 1.0, 1.0],
        texture: Some(texture),
    };
    write_obj(
        &path,
        &[ObjPart {
            name: "skin",
            mesh: &mesh,
        }],
        Some(&material),
    )
    .unwrap();
    let loaded = load_mesh(&path).unwrap();
    assert_eq!(loaded.mesh.positions, mesh.positions);
    assert_eq!(loaded.mesh.triangles, mesh.triangles);
    assert_eq!(loaded.mesh.uvs, mesh.uvs);
    assert_eq!(loaded.mesh.source_vertex, mesh.source_vertex);
    assert_eq!(
        loaded.texture,
        Some(TextureSource::File(out.join("albedo.png")))
    );
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
}

#[test]
fn binary_and_ascii_stl_of_one_box_give_the_same_welded_mesh() {
    let dir = tempfile::tempdir().unwrap();
    let soup = box_soup();
    let binary = load_mesh(&write(dir.path(), "box.stl", &stl_binary("box", &soup))).unwrap();
    let ascii = load_mesh(&write(dir.path(), "box_ascii.STL", &stl_ascii(&soup))).unwrap();
    assert_eq!(binary, ascii);
    let m = &binary.mesh;
    // Welded: 8 corners (−0 and +0 are one), and every edge shared by exactly two triangles.
    assert_eq!(m.positions.len(), 8);
    assert_eq!(m.triangles.len(), 12);
    assert_eq!(m.positions[0], Vec3::ZERO);
    assert_eq!(m.positions[0].x.to_bits(), 0, "the welded zero is +0");
    let mut uses = std::collections::BTreeMap::new();
    for &[a, b, c] in &m.triangles {
        for (x, y) in [(a, b), (b, c), (c, a)] {
            *uses.entry((x.min(y), x.max(y))).or_insert(0) += 1;
        }
    }
    assert!(uses.values().all(|&n| n == 2), "{uses:?}");
    // Outward winding survives: the volume is positive.
    let volume: f32 = (0..m.triangles.len())
        .map(|t| {
            let [a, b, c] = m.corners(t);
            a.dot(b.cross(c)) / 6.0
        })
        .sum();
    assert!((volume - 0.1 * 0.25 * 1.5).abs() < 1e-6, "{volume}");
    assert!(m.uvs.is_none() && m.colors.is_none() && binary.texture.is_none());
    assert_eq!(binary.units, None);
    assert!(binary.warnings.is_empty(), "{:?}", binary.warnings);
}

#[test]
fn stl_square_matches_the_ply_square_and_a_solid_header_is_still_binary() {
    let dir = tempfile::tempdir().unwrap();
    let ply = load_mesh(&write(dir.path(), "square.ply", &ascii_square())).unwrap();
    // Many binary exporters start the 80-byte header with "solid".
    let bytes = stl_binary("solid square exported as binary", &square_soup());
    let stl = load_mesh(&write(dir.path(), "square.stl", &bytes)).unwrap();
    assert_eq!(stl.mesh.positions, ply.mesh.positions);
    assert_eq!(stl.mesh.triangles, ply.mesh.triangles);
    let ascii = load_mesh(&write(dir.path(), "a.stl", &stl_ascii(&square_soup()))).unwrap();
    assert_eq!(ascii, stl);
}

#[test]
fn vertex_colours_from_ply_uchar_and_float_obj_and_gltf() {
    let dir = tempfile::tempdir().unwrap();
    let ply = |ty: &str, rows: [&str; 3]| {
        format!(
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
             property {ty} red\nproperty {ty} green\nproperty {ty} blue\nelement face 1\n\
             property list uchar int vertex_indices\nend_header\n\
             0 0 0 {}\n1 0 0 {}\n0 1 0 {}\n3 0 1 2\n",
            rows[0], rows[1], rows[2]
        )
    };
    let uchar = ply("uchar", ["255 0 0", "0 51 255", "128 128 128"]);
    let m = load_mesh(&write(dir.path(), "u8.ply", uchar.as_bytes())).unwrap();
    let c = m.mesh.colors.unwrap();
    assert_eq!(c[0], Vec3::X);
    assert_eq!(c[1], Vec3::new(0.0, 0.2, 1.0));
    assert!((c[2] - Vec3::splat(128.0 / 255.0)).length() < 1e-6);
    let float = ply("float", ["1 0 0", "0 0.2 1", "0.5 0.5 0.5"]);
    let m = load_mesh(&write(dir.path(), "f32.ply", float.as_bytes())).unwrap();
    let c = m.mesh.colors.unwrap();
    assert_eq!(c[1], Vec3::new(0.0, 0.2, 1.0));
    assert_eq!(c[2], Vec3::splat(0.5));

    let obj = "v 0 0 0 1 0 0\nv 1 0 0 0 0.2 1\nv 0 1 0 0.5 0.5 0.5\nf 1 2 3\n";
    let m = load_mesh(&write(dir.path(), "c.obj", obj.as_bytes())).unwrap();
    assert_eq!(m.mesh.colors.unwrap()[1], Vec3::new(0.0, 0.2, 1.0));

    // COLOR_0 as normalised RGBA bytes after the square's data (alpha is dropped).
    let rgba: [[u8; 4]; 4] = [[255, 0, 0, 255], [0, 51, 255, 9], [0, 0, 0, 0], [255; 4]];
    let bin = gltf_bin(rgba.as_flattened());
    let json = gltf_json("", bin.len(), r#"{"uri": "albedo.png"}"#)
        .replace(r#""TEXCOORD_0": 1"#, r#""TEXCOORD_0": 1, "COLOR_0": 3"#)
        .replace(r#""byteOffset": 92, "byteLength": 4"#, r#""byteOffset": 92, "byteLength": 16"#)
        .replace(
            r#""type": "SCALAR"}]"#,
            r#""type": "SCALAR"}, {"bufferView": 3, "componentType": 5121, "normalized": true, "count": 4, "type": "VEC4"}]"#,
        );
    let m = load_mesh(&write(dir.path(), "c.glb", &glb(&json, &bin))).unwrap();
    let c = m.mesh.colors.expect("COLOR_0 kept");
    let expected = [Vec3::X, Vec3::new(0.0, 0.2, 1.0), Vec3::ZERO, Vec3::ONE];
    assert_eq!(c.len(), 4);
    for (got, want) in c.iter().zip(expected) {
        assert!((*got - want).length() < 1e-6, "{got} vs {want}");
    }
}
