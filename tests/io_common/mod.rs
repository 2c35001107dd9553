//! Fixture builders shared by the io integration tests: small valid files in every format, which the
//! bad-input corpus then breaks in specific ways.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// Writes `bytes` to `dir/name` and returns the path.
pub fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// A square of two triangles as PLY with the given format line and body writer.
pub fn ply_square(format: &str, body: impl Fn(&mut Vec<u8>)) -> Vec<u8> {
    let mut bytes = format!(
        "ply\n{format}\ncomment made by a test\nelement vertex 4\nproperty double x\nproperty double y\n\
         property double z\nproperty float texture_u\nproperty float texture_v\nproperty short quality\n\
         element face 2\nproperty list uchar uint vertex_index\nproperty list int float extra\nend_header\n"
    )
    .into_bytes();
    body(&mut bytes);
    bytes
}

/// The square's corners (x, y), z = 0.
pub const SQUARE: [[f64; 2]; 4] = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];

/// The square as binary PLY, little- or big-endian.
pub fn binary_square(big: bool) -> Vec<u8> {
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

/// The square as ASCII PLY.
pub fn ascii_square() -> Vec<u8> {
    ply_square("format ascii 1.0", |b| {
        for [x, y] in SQUARE {
            b.extend_from_slice(format!("{x} {y} 0 {x} {y} -7\n").as_bytes());
        }
        b.extend_from_slice(b"3 0 1 2 2 0.5 0.25\n3 0 2 3 0\n");
    })
}

/// The binary part of a glTF square: 4 positions, 4 UVs (glTF v down), 6 u16 indices, then `extra`.
pub fn gltf_bin(extra: &[u8]) -> Vec<u8> {
    let mut b = Vec::new();
    for [x, y] in SQUARE {
        for c in [x as f32, y as f32, 0.0] {
            b.extend_from_slice(&c.to_le_bytes());
        }
    }
    for [x, y] in SQUARE {
        for c in [x as f32, 1.0 - y as f32] {
            b.extend_from_slice(&c.to_le_bytes());
        }
    }
    for i in [0u16, 1, 2, 0, 2, 3] {
        b.extend_from_slice(&i.to_le_bytes());
    }
    b.extend_from_slice(extra);
    b
}

/// glTF JSON for the square under a parent node translated by (10, 0, 0) and a child scaled by 2.
pub fn gltf_json(buffer: &str, bin_len: usize, image: &str) -> String {
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
  "nodes": [{{"translation": [10, 0, 0], "children": [1]}}, {{"scale": [2, 2, 2], "mesh": 0}}],
  "meshes": [{{"primitives": [{{"attributes": {{"POSITION": 0, "TEXCOORD_0": 1}}, "indices": 2, "material": 0}}]}}],
  "materials": [{{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": 0}}}}}}],
  "textures": [{{"source": 0}}], "images": [{image}],
  "buffers": [{{{buffer} "byteLength": {bin_len}}}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 48}}, {{"buffer": 0, "byteOffset": 48, "byteLength": 32}},
                  {{"buffer": 0, "byteOffset": 80, "byteLength": 12}}, {{"buffer": 0, "byteOffset": 92, "byteLength": 4}}],
  "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]}},
                {{"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"}},
                {{"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}}]}}"#
    )
}

/// A GLB container around `json` and `bin`.
pub fn glb(json: &str, bin: &[u8]) -> Vec<u8> {
    let mut json = json.as_bytes().to_vec();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let mut bin = bin.to_vec();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

/// Standard base64 with padding, for data URIs in glTF fixtures.
pub fn base64(bytes: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ABC[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// Triangles as corner positions: an STL triangle soup.
pub type Soup = Vec<[[f32; 3]; 3]>;

/// The square as a triangle soup (the same two triangles, same winding, as the PLY square).
pub fn square_soup() -> Soup {
    let p = |i: usize| [SQUARE[i][0] as f32, SQUARE[i][1] as f32, 0.0];
    vec![[p(0), p(1), p(2)], [p(0), p(2), p(3)]]
}

/// A closed box, 0.1 × 0.25 × 1.5 with one corner at (−0.0, 0, 0), as 12 outward-wound triangles: 8
/// distinct corners once welded (the −0 welds with the +0 of the other faces).
pub fn box_soup() -> Soup {
    let (x0, x1, y0, y1, z0, z1) = (0.0f32, 0.1f32, 0.0f32, 0.25f32, 0.0f32, 1.5f32);
    let c = |i: usize| {
        [
            if i & 1 == 0 { x0 } else { x1 },
            if i & 2 == 0 { y0 } else { y1 },
            if i & 4 == 0 { z0 } else { z1 },
        ]
    };
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let mut soup = Vec::new();
    for (n, q) in quads.iter().enumerate() {
        let corner = |k: usize| {
            let mut p = c(q[k]);
            // The first face writes its corner 0 as −0.0, as some exporters do.
            if n == 0 && q[k] == 0 {
                p[0] = -0.0;
            }
            p
        };
        soup.push([corner(0), corner(1), corner(2)]);
        soup.push([corner(0), corner(2), corner(3)]);
    }
    soup
}

/// `soup` as a binary STL with the given 80-byte header text (padded with spaces).
pub fn stl_binary(header: &str, soup: &Soup) -> Vec<u8> {
    let mut b = header.as_bytes().to_vec();
    b.resize(80, b' ');
    b.extend_from_slice(&(soup.len() as u32).to_le_bytes());
    for tri in soup {
        // A zero normal, as many writers leave it.
        b.extend_from_slice(&[0u8; 12]);
        for p in tri {
            for c in p {
                b.extend_from_slice(&c.to_le_bytes());
            }
        }
        b.extend_from_slice(&0u16.to_le_bytes());
    }
    b
}

/// `soup` as an ASCII STL: `solid`, 7 lines per facet from line 2, `endsolid`.
pub fn stl_ascii(soup: &Soup) -> Vec<u8> {
    let mut s = String::from("solid test\n");
    for tri in soup {
        s.push_str("  facet normal 0 0 1\n    outer loop\n");
        for p in tri {
            s.push_str(&format!("      vertex {} {} {}\n", p[0], p[1], p[2]));
        }
        s.push_str("    endloop\n  endfacet\n");
    }
    s.push_str("endsolid test\n");
    s.into_bytes()
}
