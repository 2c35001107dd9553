//! The bad-input corpus: files that break naive loaders. Each must give a clear error that names the file
//! (and the line or byte where that is meaningful), or load with a warning where the file is usable, and
//! never panic. The fixtures are written by the test into a temporary folder.

mod io_common;

use std::path::Path;

use facefit::io::image::load_image;
use facefit::io::{load_mesh, load_mesh_with_limit, FileError, Location};
use io_common::*;
use proptest::prelude::*;

const OBJ_SQUARE: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n";

/// Deterministic pseudo-random bytes (a xorshift), so "binary garbage" is the same on every run.
fn garbage(len: usize, seed: u64) -> Vec<u8> {
    let mut x = seed | 1;
    (0..len)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 24) as u8
        })
        .collect()
}

/// A GLB with a valid container around an arbitrary JSON chunk.
fn glb_with_json(json: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&((20 + json.len()) as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(json);
    out
}

/// The valid GLB square, with `edit` applied to its bytes.
fn glb_square(edit: impl Fn(&mut Vec<u8>)) -> Vec<u8> {
    let bin = gltf_bin(&[]);
    let json = gltf_json("", bin.len(), r#"{"uri": "albedo.png"}"#);
    let mut bytes = glb(&json, &bin);
    edit(&mut bytes);
    bytes
}

/// One corpus entry: the file, where the error must point, and words its message must contain.
struct Case {
    name: &'static str,
    bytes: Vec<u8>,
    location: Option<Location>,
    needle: &'static str,
}

fn case(
    name: &'static str,
    bytes: impl Into<Vec<u8>>,
    location: Option<Location>,
    needle: &'static str,
) -> Case {
    Case {
        name,
        bytes: bytes.into(),
        location,
        needle,
    }
}

fn line(n: usize) -> Option<Location> {
    Some(Location::Line(n))
}

fn byte(n: u64) -> Option<Location> {
    Some(Location::Byte(n))
}

fn corpus() -> Vec<Case> {
    let ply_le = binary_square(false);
    let ply_be = binary_square(true);
    let ascii = ascii_square();
    let header_end = |b: &[u8]| b.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
    let mut nan_le = ply_le.clone();
    let first_x = header_end(&ply_le);
    nan_le[first_x + 34..first_x + 42].copy_from_slice(&f64::NAN.to_le_bytes()); // vertex 1 x
    let ascii_text = String::from_utf8(ascii.clone()).unwrap();
    let bad_index_json = gltf_json("", 92, r#"{"uri": "albedo.png"}"#);
    let mut bad_index_bin = gltf_bin(&[]);
    bad_index_bin[80..82].copy_from_slice(&9u16.to_le_bytes());
    let stl = stl_binary("box", &box_soup());
    let stl_text = String::from_utf8(stl_ascii(&box_soup())).unwrap();
    let mut nan_stl = stl.clone();
    // Triangle 1, corner 2, y: header 84 + record 50 + normal 12 + two corners 24 + x 4.
    nan_stl[84 + 50 + 12 + 24 + 4..][..4].copy_from_slice(&f32::NAN.to_le_bytes());
    let mut zero_count = stl_binary("empty", &Vec::new());
    zero_count.truncate(84);
    vec![
        // Empty files of every format.
        case("empty.obj", "", None, "empty"),
        case("empty.ply", "", None, "empty"),
        case("empty.glb", "", None, "empty"),
        case("empty.gltf", "", None, "empty"),
        // Truncated files of every format.
        case("truncated.obj", &OBJ_SQUARE[..OBJ_SQUARE.len() - 3], line(6), "at least 3 vertices"),
        case("truncated_header.ply", &ascii[..40], line(3), "no end_header"),
        case("truncated_ascii.ply", &ascii[..ascii.len() - 12], line(19), "ends early"),
        case("truncated_le.ply", &ply_le[..ply_le.len() - 3], byte(ply_le.len() as u64 - 12), "truncated"),
        case("truncated_be.ply", &ply_be[..ply_be.len() - 30], None, "truncated"),
        case("truncated.glb", glb_square(|b| b.truncate(b.len() - 10)), byte(8), "truncated"),
        case("truncated.gltf", &bad_index_json.as_bytes()[..300], None, "invalid glTF JSON"),
        // NaN and infinite coordinates.
        case("nan.obj", "v 0 0 0\nv 1 NaN 0\nv 0 1 0\nf 1 2 3\n", line(2), "not a finite number"),
        case("inf.obj", "v 0 0 0\nv 1 0 0\nv 0 1 -inf\nf 1 2 3\n", line(3), "not a finite number"),
        case("inf_ascii.ply", ascii_text.replacen("1 1 0 1 1 -7", "1 inf 0 1 1 -7", 1), line(17), "non-finite"),
        case("nan_le.ply", nan_le, byte(first_x as u64 + 34), "non-finite"),
        // Indices out of range.
        case("index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 7\n", line(5), "out of range"),
        case("negative_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n", line(4), "out of range"),
        case("index_ascii.ply", ascii_text.replacen("3 0 2 3", "3 0 2 4", 1), line(20), "refers to vertex 4"),
        case("index.glb", glb(&bad_index_json, &bad_index_bin), None, "index 9"),
        // Faces with fewer than three vertices.
        case("two.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", line(4), "at least 3"),
        case("two_ascii.ply", ascii_text.replacen("3 0 2 3 0", "2 0 2 0", 1), line(20), "a face needs at least 3"),
        // Binary garbage under every extension.
        case("garbage.obj", garbage(4096, 1), line(1), "not an OBJ text file"),
        case("garbage.ply", garbage(4096, 2), line(1), "not a PLY file"),
        case("garbage.glb", garbage(4096, 3), byte(0), "magic"),
        case("garbage.gltf", garbage(4096, 4), None, "invalid glTF"),
        // Wrong PLY headers.
        case("no_magic.ply", "format ascii 1.0\nelement vertex 0\nend_header\n", line(1), "first line must be \"ply\""),
        case("bad_format.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n", line(2), "unknown format"),
        case("bad_version.ply", "ply\nformat ascii 2.0\nend_header\n", line(2), "version"),
        case("bad_type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n", line(4), "unknown property type"),
        case("no_vertices.ply", "ply\nformat ascii 1.0\nelement face 0\nend_header\n", None, "no vertex element"),
        case("no_xyz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n", line(3), "no z property"),
        // A 2 GB size claim: refused before anything is allocated.
        case(
            "2gb.ply",
            "ply\nformat binary_little_endian 1.0\nelement vertex 178956971\nproperty float x\nproperty float y\nproperty float z\nend_header\n\0\0\0\0",
            line(3),
            "claims 178956971 vertex",
        ),
        case(
            "2gb_list.ply",
            {
                let mut b = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n".to_vec();
                b.extend_from_slice(&[0u8; 36]);
                b.extend_from_slice(&0x7fff_ffffu32.to_le_bytes());
                b
            },
            None,
            "more than the file holds",
        ),
        // Broken GLB containers.
        case("bad_magic.glb", glb_square(|b| b[3] = b'X'), byte(0), "magic"),
        case("bad_version.glb", glb_square(|b| b[4] = 1), byte(4), "version 1"),
        case("tiny_length.glb", glb_square(|b| b[8..12].copy_from_slice(&4u32.to_le_bytes())), byte(8), "too small"),
        case("bad_chunk_length.glb", glb_square(|b| b[12..16].copy_from_slice(&0x00ff_ffffu32.to_le_bytes())), byte(12), "chunk 0 length"),
        case("bad_bin_chunk_length.glb", glb_square(|b| {
            let json_len = u32::from_le_bytes([b[12], b[13], b[14], b[15]]) as usize;
            let at = 20 + json_len;
            b[at..at + 4].copy_from_slice(&0xffff_fff0u32.to_le_bytes());
        }), None, "chunk 1 length"),
        case("truncated_json_chunk.glb", glb_with_json(br#"{"asset": {"version": "2.0"}, "meshes": [{"#), byte(20), "invalid JSON chunk"),
        // gltf-json 1.4 panics on this in its own validation (found by the mutation test below).
        case("bad_position_accessor.gltf", gltf_json("", 92, r#"{"uri": "a.png"}"#).replace(r#""POSITION": 0"#, r#""POSITION": 7"#), None, "refers to accessor 7"),
        case("point_cloud.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n", None, "point cloud"),
        case("no_mesh.gltf", r#"{"asset": {"version": "2.0"}}"#, None, "no triangle meshes"),
        case("missing_buffer.gltf", gltf_json(r#""uri": "gone.bin","#, 92, r#"{"uri": "albedo.png"}"#), None, "gone.bin"),
        // STL: binary sizes that disagree with the header, binary behind "solid", ASCII syntax.
        case("empty.stl", "", None, "empty"),
        case("truncated.stl", &stl[..stl.len() - 10], byte(80), "claims 12 triangles, which take 684 bytes, but the file has 674"),
        case("padded.stl", [&stl[..], &[0u8; 7]].concat(), byte(80), "truncated or corrupt"),
        case("solid_binary.stl", stl_binary("solid box", &box_soup())[..300].to_vec(), byte(80), "starts with \"solid\" like an ASCII STL but holds binary data"),
        case("zero_count.stl", zero_count, byte(80), "0 triangles"),
        case("nan.stl", nan_stl, byte(84 + 50 + 12 + 24), "triangle 1 corner 2 has a non-finite coordinate"),
        case("short.stl", "abc", None, "not an STL file"),
        case("garbage.stl", garbage(4096, 5), byte(80), "binary STL"),
        case("bad_number.stl", stl_text.replacen("vertex 0.1 0.25 0", "vertex 0.1 0.2.5 0", 1), line(6), "\"0.2.5\" is not a number"),
        case("nan_ascii.stl", stl_text.replacen("vertex 0.1 0.25 0", "vertex 0.1 NaN 0", 1), line(6), "not a finite number"),
        case("no_endloop.stl", stl_text.replacen("    endloop\n", "", 1), line(7), "(the facet starting at line 2 is not closed)"),
        case("two_vertices.stl", stl_text.replacen("      vertex 0.1 0.25 0\n", "", 1), line(6), "has 2 vertices; a facet needs 3"),
        case("truncated_ascii.stl", &stl_text[..stl_text.len() - 37], line(83), "ends inside the facet starting at line 79"),
        case("empty_solid.stl", "solid nothing\nendsolid nothing\n", None, "no facets"),
        case("no_solid.stl", "facet normal 0 0 1\n", None, "not an STL file"),
        case("short_buffer.gltf", gltf_json(r#""uri": "data:application/octet-stream;base64,AAAA","#, 92, r#"{"uri": "a.png"}"#), None, "declares 92 bytes but holds only 3"),
    ]
}

/// Loads `path` and checks the error names the file, points where it should and says what is wrong.
fn assert_clear_error(path: &Path, result: Result<facefit::io::LoadedMesh, FileError>, c: &Case) {
    let e = match result {
        Ok(m) => panic!(
            "{} loaded ({} triangles) but should fail",
            c.name,
            m.mesh.triangles.len()
        ),
        Err(e) => e,
    };
    let shown = e.to_string();
    assert_eq!(e.path, path, "{shown}");
    assert!(
        shown.contains(c.name),
        "{}: message does not name the file: {shown}",
        c.name
    );
    if let Some(loc) = c.location {
        assert_eq!(e.location, Some(loc), "{}: wrong location: {shown}", c.name);
    }
    assert!(
        shown.contains(c.needle),
        "{}: expected {:?} in: {shown}",
        c.name,
        c.needle
    );
    assert!(
        !shown.contains('\n'),
        "{}: error is not one line: {shown}",
        c.name
    );
}

#[test]
fn every_bad_input_gives_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let cases = corpus();
    assert!(cases.len() >= 20);
    let mut failures = Vec::new();
    for c in &cases {
        let path = write(dir.path(), c.name, &c.bytes);
        let result = load_mesh(&path);
        if let Err(panic) = std::panic::catch_unwind(|| assert_clear_error(&path, result, c)) {
            failures.push(panic.downcast_ref::<String>().cloned().unwrap_or_default());
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

#[test]
fn over_max_triangles_is_refused_in_every_format() {
    let dir = tempfile::tempdir().unwrap();
    let bin = gltf_bin(&[]);
    let json = gltf_json("", bin.len(), r#"{"uri": "albedo.png"}"#);
    let files = [
        ("big.obj", OBJ_SQUARE.as_bytes().to_vec()),
        ("big.ply", ascii_square()),
        ("big_le.ply", binary_square(false)),
        ("big.glb", glb(&json, &bin)),
        ("big.stl", stl_binary("square", &square_soup())),
        ("big_ascii.stl", stl_ascii(&square_soup())),
    ];
    for (name, bytes) in files {
        let path = write(dir.path(), name, &bytes);
        assert!(load_mesh_with_limit(&path, 2).is_ok(), "{name}");
        let c = case(name, bytes, None, "more than the limit of 1");
        assert_clear_error(&path, load_mesh_with_limit(&path, 1), &c);
    }
}

#[test]
fn missing_mtl_or_texture_is_a_warning_and_the_mesh_loads() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        dir.path(),
        "no_mtl.obj",
        format!("mtllib gone.mtl\nusemtl m\n{OBJ_SQUARE}").as_bytes(),
    );
    let m = load_mesh(&p).unwrap();
    assert_eq!(m.mesh.triangles.len(), 2);
    assert!(m.texture.is_none());
    assert!(
        m.warnings
            .iter()
            .any(|w| w.contains("MTL file missing: gone.mtl")),
        "{:?}",
        m.warnings
    );

    write(
        dir.path(),
        "skin.mtl",
        b"newmtl m\nKd 1 1 1\nmap_Kd textures/skin.png\n",
    );
    let p = write(
        dir.path(),
        "no_tex.obj",
        format!("mtllib skin.mtl\nusemtl m\n{OBJ_SQUARE}").as_bytes(),
    );
    let m = load_mesh(&p).unwrap();
    assert!(m.texture.is_none());
    assert!(
        m.warnings
            .iter()
            .any(|w| w.contains("texture file missing") && w.contains("skin.png")),
        "{:?}",
        m.warnings
    );

    let p = write(
        dir.path(),
        "no_tex.gltf",
        gltf_json(
            r#""uri": "data:application/octet-stream;base64,AAAA","#,
            3,
            r#"{"uri": "gone.png"}"#,
        )
        .as_bytes(),
    );
    // The buffer is too short for the accessors: the accessor check names it.
    let e = load_mesh(&p).unwrap_err();
    assert!(e.to_string().contains("accessor"), "{e}");

    let bin = gltf_bin(&[]);
    write(dir.path(), "sq.bin", &bin);
    let p = write(
        dir.path(),
        "no_tex2.gltf",
        gltf_json(r#""uri": "sq.bin","#, bin.len(), r#"{"uri": "gone.png"}"#).as_bytes(),
    );
    let m = load_mesh(&p).unwrap();
    assert!(m.texture.is_none());
    assert!(
        m.warnings
            .iter()
            .any(|w| w.contains("texture file missing") && w.contains("gone.png")),
        "{:?}",
        m.warnings
    );

    let ply = String::from_utf8(ascii_square()).unwrap().replacen(
        "comment made by a test",
        "comment TextureFile gone.png",
        1,
    );
    let p = write(dir.path(), "no_tex.ply", ply.as_bytes());
    let m = load_mesh(&p).unwrap();
    assert!(m.texture.is_none());
    assert!(
        m.warnings.iter().any(|w| w.contains("gone.png")),
        "{:?}",
        m.warnings
    );
}

#[test]
fn odd_image_entries_that_panic_the_gltf_crate_load_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    // A buffer-view image without a MIME type, and an image with neither URI nor buffer view: both
    // make `gltf::Image::source` panic (found by the mutation test).
    let bin = gltf_bin(b"\x89PNG");
    let p = write(
        dir.path(),
        "no_mime.glb",
        &glb(&gltf_json("", bin.len(), r#"{"bufferView": 3}"#), &bin),
    );
    let m = load_mesh(&p).unwrap();
    assert!(matches!(
        m.texture,
        Some(facefit::io::TextureSource::Embedded { .. })
    ));
    let p = write(
        dir.path(),
        "no_source.glb",
        &glb(&gltf_json("", bin.len(), "{}"), &bin),
    );
    let m = load_mesh(&p).unwrap();
    assert!(m.texture.is_none());
    assert!(
        m.warnings
            .iter()
            .any(|w| w.contains("neither a URI nor a buffer view")),
        "{:?}",
        m.warnings
    );
}

#[test]
fn a_texture_that_is_not_an_image_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes) in [
        ("text.png", b"this is not a picture".to_vec()),
        ("empty.jpg", Vec::new()),
        (
            "truncated.png",
            b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0".to_vec(),
        ),
        ("garbage.jpg", garbage(2048, 9)),
    ] {
        let path = write(dir.path(), name, &bytes);
        let e = load_image(&path).unwrap_err();
        assert!(e.to_string().contains(name), "{e}");
        assert!(
            e.message.contains("image") || e.message.contains("PNG"),
            "{e}"
        );
    }
    let e = load_image(&dir.path().join("absent.png")).unwrap_err();
    assert!(e.message.contains("cannot read"), "{e}");
}

#[test]
fn the_mutation_seeds_are_valid() {
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes) in valid_files() {
        let path = write(dir.path(), name, &bytes);
        let m = load_mesh(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(m.mesh.triangles.len(), 2, "{name}");
    }
}

/// Valid fixtures of every format, for the mutation property test.
fn valid_files() -> Vec<(&'static str, Vec<u8>)> {
    let bin = gltf_bin(&[]);
    let json = gltf_json("", bin.len(), r#"{"uri": "albedo.png"}"#);
    vec![
        (
            "m.obj",
            format!(
                "mtllib m.mtl\nvt 0 0\nvt 1 1\n{}",
                OBJ_SQUARE.replace("f 1 2 3", "f 1/1 2/2 3/1")
            )
            .into_bytes(),
        ),
        ("m.ply", ascii_square()),
        ("m_le.ply", binary_square(false)),
        ("m_be.ply", binary_square(true)),
        ("m.glb", glb(&json, &bin)),
        ("m.stl", stl_binary("solid m", &square_soup())),
        ("m_ascii.stl", stl_ascii(&square_soup())),
        (
            "m.gltf",
            gltf_json(
                &format!(
                    r#""uri": "data:application/octet-stream;base64,{}","#,
                    base64(&bin)
                ),
                bin.len(),
                r#"{"uri": "a.png"}"#,
            )
            .into_bytes(),
        ),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 192, ..ProptestConfig::default() })]

    /// Random bytes under every extension: an error (or, rarely, a mesh), never a panic.
    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512), ext in 0usize..5) {
        let dir = tempfile::tempdir().unwrap();
        let name = ["r.obj", "r.ply", "r.glb", "r.gltf", "r.stl"][ext];
        let path = write(dir.path(), name, &bytes);
        if let Err(e) = load_mesh(&path) {
            prop_assert!(e.to_string().contains(name));
        }
    }

    /// Valid files with a few bytes overwritten, or cut short: never a panic.
    #[test]
    fn mutated_valid_files_never_panic(
        which in 0usize..8,
        edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6),
        cut in any::<prop::sample::Index>(),
        truncate in any::<bool>(),
    ) {
        let dir = tempfile::tempdir().unwrap();
        let (name, mut bytes) = valid_files().swap_remove(which);
        for (at, value) in edits {
            let i = at.index(bytes.len());
            bytes[i] = value;
        }
        if truncate {
            bytes.truncate(cut.index(bytes.len()));
        }
        let path = write(dir.path(), name, &bytes);
        if let Err(e) = load_mesh(&path) {
            prop_assert!(e.to_string().contains(name));
        }
    }
}
