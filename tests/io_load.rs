//! Loading the formats facefit reads, from fixtures the tests write themselves, plus the real
//! Lee Perry-Smith head scan when `../shared/data` is present.

use std::path::{Path, PathBuf};

use facefit::io::{load_mesh, load_mesh_with_limit, TextureSource};
use glam::{Vec2, Vec3};

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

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

/// A square of two triangles as PLY with the given format line and body writer.
fn ply_square(format: &str, body: impl Fn(&mut Vec<u8>)) -> Vec<u8> {
    let mut bytes = format!(
        "ply\n{format}\ncomment made by a test\nelement vertex 4\nproperty double x\nproperty double y\n\
         property double z\nproperty float texture_u\nproperty float texture_v\nproperty short quality\n\
         element face 2\nproperty list uchar uint vertex_index\nproperty list int float extra\nend_header\n"
    )
    .into_bytes();
    body(&mut bytes);
    bytes
}

fn check_square(path: &Path) {
    let m = load_mesh(path).unwrap();
    assert_eq!(m.mesh.positions[2], Vec3::new(1.0, 1.0, 0.0));
    assert_eq!(m.mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    assert_eq!(m.mesh.uvs.as_ref().unwrap()[3], Vec2::new(0.0, 1.0));
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
}

const SQUARE: [[f64; 2]; 4] = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];

fn binary_square(big: bool) -> Vec<u8> {
    let fmt = if big {
        "format binary_big_endian 1.0"
    } else {
        "format binary_little_endian 1.0"
    };
    ply_square(fmt, |b| {
        macro_rules! put {
            ($x:expr) => {
                if big {
                    b.extend_from_slice(&$x.to_be_bytes())
                } else {
                    b.extend_from_slice(&$x.to_le_bytes())
                }
            };
        }
        for [x, y] in SQUARE {
            put!(x);
            put!(y);
            put!(0.0f64);
            put!(x as f32);
            put!(y as f32);
            put!(-7i16);
        }
        for tri in [[0u32, 1, 2], [0, 2, 3]] {
            b.push(3);
            for i in tri {
                put!(i);
            }
            put!(2i32);
            put!(0.5f32);
            put!(0.25f32);
        }
    })
}

#[test]
fn ply_ascii_and_both_binary_encodings_agree() {
    let dir = tempfile::tempdir().unwrap();
    let ascii = ply_square("format ascii 1.0", |b| {
        for [x, y] in SQUARE {
            b.extend_from_slice(format!("{x} {y} 0 {x} {y} -7\n").as_bytes());
        }
        b.extend_from_slice(b"3 0 1 2 2 0.5 0.25\n3 0 2 3 0\n");
    });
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
