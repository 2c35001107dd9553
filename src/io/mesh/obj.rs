//! Reading Wavefront OBJ (+ MTL + diffuse texture) into a `LoadedMesh`.
//!
//! The OBJ text is read by our own line scanner rather than by tobj's OBJ parser, for two reasons that a
//! user notices: tobj's errors carry no line number (ours say `head.obj: line 812: ...`), and tobj
//! re-numbers positions per object in first-use order, while facefit relies on the file's `v` order
//! (DESIGN §4: a `skin.obj` has one `v` line per skin vertex, in the generic's order). The MTL file is
//! parsed by tobj (`tobj::load_mtl`).
//!
//! UV seams: a face corner's `vt` index may differ from its `v` index (MediaPipe-style files, atlases).
//! The first UV seen at a position keeps the file's vertex index; every further distinct UV at that
//! position becomes an extra vertex appended after the file's vertices, and `source_vertex` maps every
//! vertex back to its `v` line. Vertex `i < file vertex count` is therefore always the file's vertex `i`.

use std::collections::HashMap;
use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

use glam::{Vec2, Vec3};

use crate::geom::TriMesh;
use crate::io::error::FileError;

use super::loaded_mesh::{finish, too_many_triangles, LoadedMesh, TextureSource};

/// Marks a face corner without a texture coordinate.
const NO_UV: u32 = u32::MAX;

/// One face corner: the 0-based `v` and `vt` indices (`NO_UV` when absent).
#[derive(Clone, Copy)]
struct Corner {
    v: u32,
    vt: u32,
}

/// Everything the line scan collects, in file order.
#[derive(Default)]
struct ObjText {
    positions: Vec<Vec3>,
    colors: Vec<Vec3>,
    texcoords: Vec<Vec2>,
    normal_count: usize,
    triangles: Vec<[Corner; 3]>,
    mtllibs: Vec<(usize, String)>,
    first_material: Option<String>,
}

/// Loads an OBJ file: quads and n-gons are fan-triangulated, positions split at UV seams, `v x y z r g b`
/// colours kept, the `map_Kd` texture of the MTL resolved relative to the MTL file. A missing MTL or
/// texture is a warning; a malformed `v`/`vt`/`vn`/`f` line is an error naming its line.
pub fn load_obj(path: &Path, max_triangles: usize) -> Result<LoadedMesh, FileError> {
    let file = File::open(path).map_err(|e| FileError::new(path, format!("cannot open: {e}")))?;
    let text = scan(path, BufReader::new(file), max_triangles)?;
    let mut warnings = Vec::new();
    let mesh = build_mesh(&text, &mut warnings);
    let texture = find_texture(path, &text, &mut warnings);
    finish(path, mesh, texture, None, warnings)
}

/// Reads and checks every line, returning what it found or the first bad line.
fn scan(path: &Path, mut reader: impl BufRead, max_triangles: usize) -> Result<ObjText, FileError> {
    let mut text = ObjText::default();
    let mut colored = 0usize;
    let mut raw = Vec::new();
    let mut line_no = 0usize;
    let mut bytes_read = 0usize;
    let mut face = Vec::new();
    loop {
        raw.clear();
        let n = reader
            .read_until(b'\n', &mut raw)
            .map_err(|e| FileError::at_line(path, line_no + 1, format!("cannot read: {e}")))?;
        if n == 0 {
            break;
        }
        bytes_read += n;
        line_no += 1;
        let at = |message: String| FileError::at_line(path, line_no, message);
        if raw.contains(&0) {
            return Err(at(
                "contains binary data (a NUL byte); this is not an OBJ text file".into(),
            ));
        }
        let line = std::str::from_utf8(&raw)
            .map_err(|_| at("is not UTF-8 text; this is not an OBJ text file".into()))?;
        // Windows editors start files with a byte-order mark, which would hide the first keyword.
        let line = if line_no == 1 {
            line.trim_start_matches('\u{feff}')
        } else {
            line
        };
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let (keyword, rest) = match line.split_once(|c: char| c.is_ascii_whitespace()) {
            Some((k, r)) => (k, r.trim()),
            None => (line, ""),
        };
        match keyword {
            "v" => {
                let (values, count) = parse_numbers(rest, "vertex coordinate").map_err(at)?;
                let (xyz, rgb) = match count {
                    // `v x y z` and the rational `v x y z w` (the weight only matters for curves).
                    3 | 4 => (&values[..3], None),
                    // `v x y z r g b` (and a trailing alpha some exporters add).
                    6 | 7 => (&values[..3], Some(&values[3..6])),
                    n => {
                        return Err(at(format!(
                            "a vertex needs 3 coordinates (optionally followed by r g b), found {n} numbers"
                        )))
                    }
                };
                text.positions.push(Vec3::new(xyz[0], xyz[1], xyz[2]));
                if let Some(c) = rgb {
                    // Colours are only used when every vertex has one; pad so indices stay aligned.
                    text.colors.resize(text.positions.len() - 1, Vec3::ZERO);
                    text.colors.push(Vec3::new(c[0], c[1], c[2]));
                    colored += 1;
                }
            }
            "vt" => {
                let (values, count) = parse_numbers(rest, "texture coordinate").map_err(at)?;
                if count == 0 || count > 3 {
                    return Err(at(format!(
                        "a texture coordinate needs 1 to 3 numbers, found {count}"
                    )));
                }
                // A missing v is 0 (the array is zero-filled).
                text.texcoords.push(Vec2::new(values[0], values[1]));
            }
            "vn" => {
                let (_, count) = parse_numbers(rest, "normal component").map_err(at)?;
                if count != 3 {
                    return Err(at(format!("a normal needs 3 numbers, found {count}")));
                }
                text.normal_count += 1;
            }
            "f" => {
                face.clear();
                for token in rest.split_ascii_whitespace() {
                    face.push(parse_corner(token, &text).map_err(at)?);
                }
                if face.len() < 3 {
                    return Err(at(format!(
                        "a face needs at least 3 vertices, this one has {}",
                        face.len()
                    )));
                }
                let added = face.len() - 2;
                if text.triangles.len() + added > max_triangles {
                    return Err(too_many_triangles(
                        path,
                        text.triangles.len() + added,
                        max_triangles,
                    ));
                }
                // Fan triangulation keeps the face's winding; scans' faces are convex in practice.
                for k in 1..face.len() - 1 {
                    text.triangles.push([face[0], face[k], face[k + 1]]);
                }
            }
            "mtllib" if !rest.is_empty() => text.mtllibs.push((line_no, rest.to_string())),
            "usemtl" if text.first_material.is_none() && !rest.is_empty() => {
                text.first_material = Some(rest.to_string());
            }
            // Groups, objects, smoothing groups, lines, points, curves: not part of a triangle mesh.
            _ => {}
        }
    }
    if bytes_read == 0 {
        return Err(FileError::new(path, "the file is empty"));
    }
    if text.triangles.is_empty() {
        return Err(FileError::new(
            path,
            format!(
                "no faces (f lines) in {line_no} lines; facefit needs a triangle or polygon mesh"
            ),
        ));
    }
    if colored != text.positions.len() {
        text.colors.clear();
    }
    Ok(text)
}

/// At most this many numbers are read from a `v`/`vt`/`vn` line (`v x y z r g b a`); more is an error.
const MAX_NUMBERS: usize = 7;

/// Parses whitespace-separated finite numbers into a fixed array (no allocation per line: an OBJ scan
/// has millions of these lines). Returns the array and how many numbers there were.
fn parse_numbers(rest: &str, what: &str) -> Result<([f32; MAX_NUMBERS], usize), String> {
    let mut values = [0f32; MAX_NUMBERS];
    let mut n = 0;
    for token in rest.split_ascii_whitespace() {
        let x = match token.parse::<f32>() {
            Ok(x) if x.is_finite() => x,
            Ok(_) => return Err(format!("{what} {token:?} is not a finite number")),
            Err(_) => return Err(format!("{what} {token:?} is not a number")),
        };
        if n == MAX_NUMBERS {
            return Err(format!("more than {MAX_NUMBERS} numbers on one line"));
        }
        values[n] = x;
        n += 1;
    }
    Ok((values, n))
}

/// Parses one face corner `v`, `v/vt`, `v//vn` or `v/vt/vn` into 0-based indices, checking ranges
/// against what the file has defined so far (negative indices count back from there).
fn parse_corner(token: &str, text: &ObjText) -> Result<Corner, String> {
    let mut parts = token.split('/');
    let v = parts.next().unwrap_or("");
    let vt = parts.next().unwrap_or("");
    let vn = parts.next().unwrap_or("");
    if parts.next().is_some() {
        return Err(format!(
            "face corner {token:?} has more than 3 parts (expected v/vt/vn)"
        ));
    }
    let v = resolve_index(v, text.positions.len(), "vertex", token)?;
    let vt = if vt.is_empty() {
        NO_UV
    } else {
        resolve_index(vt, text.texcoords.len(), "texture coordinate", token)?
    };
    if !vn.is_empty() {
        resolve_index(vn, text.normal_count, "normal", token)?;
    }
    Ok(Corner { v, vt })
}

/// Turns a 1-based (or negative, relative) OBJ index into a checked 0-based one.
fn resolve_index(s: &str, defined: usize, what: &str, token: &str) -> Result<u32, String> {
    let i: i64 = s
        .parse()
        .map_err(|_| format!("face corner {token:?}: {what} index {s:?} is not an integer"))?;
    let resolved = if i > 0 {
        i - 1
    } else if i < 0 {
        defined as i64 + i
    } else {
        return Err(format!(
            "face corner {token:?}: {what} index 0 is invalid (OBJ indices start at 1)"
        ));
    };
    if resolved < 0 || resolved >= defined as i64 || resolved >= i64::from(NO_UV) {
        return Err(format!(
            "face corner {token:?}: {what} index {i} is out of range, {defined} {what}{} defined so far",
            if defined == 1 { "" } else { "s" }
        ));
    }
    Ok(resolved as u32)
}

/// Builds the triangle mesh, splitting a position at every further distinct UV it carries.
fn build_mesh(text: &ObjText, warnings: &mut Vec<String>) -> TriMesh {
    let file_vertices = text.positions.len();
    let mut positions = text.positions.clone();
    let has_colors = !text.colors.is_empty();
    let mut colors = text.colors.clone();
    let has_uvs = text.triangles.iter().flatten().any(|c| c.vt != NO_UV);
    let mut uvs = vec![Vec2::ZERO; if has_uvs { file_vertices } else { 0 }];
    let mut first_uv = vec![NO_UV; if has_uvs { file_vertices } else { 0 }];
    let mut source: Vec<u32> = Vec::new();
    // Keyed by the UV's value, not the `vt` index, so duplicated `vt` lines do not split a vertex.
    let mut split: HashMap<(u32, u32, u32), u32> = HashMap::new();
    let mut without_uv = 0usize;
    let mut triangles = Vec::with_capacity(text.triangles.len());
    for tri in &text.triangles {
        let mut out = [0u32; 3];
        for (slot, corner) in out.iter_mut().zip(tri) {
            let v = corner.v as usize;
            *slot = corner.v;
            if !has_uvs {
                continue;
            }
            if corner.vt == NO_UV {
                without_uv += 1;
                continue;
            }
            let uv = text.texcoords[corner.vt as usize];
            if first_uv[v] == NO_UV {
                first_uv[v] = corner.vt;
                uvs[v] = uv;
                continue;
            }
            if uvs[v] == uv {
                continue;
            }
            let key = (corner.v, uv.x.to_bits(), uv.y.to_bits());
            *slot = *split.entry(key).or_insert_with(|| {
                if source.is_empty() {
                    source.extend(0..file_vertices as u32);
                }
                positions.push(text.positions[v]);
                uvs.push(uv);
                if has_colors {
                    colors.push(text.colors[v]);
                }
                source.push(corner.v);
                (positions.len() - 1) as u32
            });
        }
        triangles.push(out);
    }
    if without_uv > 0 {
        warnings.push(format!(
            "{without_uv} face corners have no texture coordinate although others do"
        ));
    }
    let colors = has_colors.then(|| {
        // Some exporters write 0..255 colours; TriMesh colours are in [0, 1].
        if colors.iter().any(|c| c.max_element() > 1.0) {
            warnings.push("vertex colours exceed 1; read as 0..255 and scaled to 0..1".into());
            for c in &mut colors {
                *c /= 255.0;
            }
        }
        colors
    });
    TriMesh {
        positions,
        triangles,
        uvs: has_uvs.then_some(uvs),
        normals: None,
        colors,
        source_vertex: (!source.is_empty()).then_some(source),
    }
}

/// Finds the diffuse texture through the `mtllib` files, warning about anything missing.
fn find_texture(
    obj_path: &Path,
    text: &ObjText,
    warnings: &mut Vec<String>,
) -> Option<TextureSource> {
    let dir = obj_path.parent().unwrap_or(Path::new(""));
    let mut candidates: Vec<(String, PathBuf)> = Vec::new();
    for (line, name) in &text.mtllibs {
        let Some(mtl_path) = resolve_relative(dir, name) else {
            warnings.push(format!("MTL file missing: {name} (mtllib on line {line})"));
            continue;
        };
        match tobj::load_mtl(&mtl_path) {
            Ok((materials, _)) => {
                let mtl_dir = mtl_path.parent().unwrap_or(Path::new("")).to_path_buf();
                for m in materials {
                    if let Some(tex) = m.diffuse_texture {
                        candidates.push((m.name, mtl_dir.join(strip_map_options(&tex))));
                    }
                }
            }
            Err(e) => warnings.push(format!(
                "cannot read MTL file {}: {e}; loading without a texture",
                mtl_path.display()
            )),
        }
    }
    // The material the faces use first, else any material with a diffuse map.
    let chosen = text
        .first_material
        .as_ref()
        .and_then(|used| candidates.iter().find(|(name, _)| name == used))
        .or_else(|| candidates.first())?;
    let tex_path = &chosen.1;
    if tex_path.is_file() {
        return Some(TextureSource::File(tex_path.clone()));
    }
    // Exporters on Windows write `textures\skin.png`.
    let unixified = PathBuf::from(tex_path.to_string_lossy().replace('\\', "/"));
    if unixified.is_file() {
        return Some(TextureSource::File(unixified));
    }
    warnings.push(format!("texture file missing: {}", tex_path.display()));
    None
}

/// `dir/name` when that file exists; `mtllib` may also list several space-separated files.
fn resolve_relative(dir: &Path, name: &str) -> Option<PathBuf> {
    let whole = dir.join(name);
    if whole.is_file() {
        return Some(whole);
    }
    let unixified = dir.join(name.replace('\\', "/"));
    unixified.is_file().then_some(unixified)
}

/// `map_Kd -s 1 1 1 -bm 0.5 skin.png` → `skin.png`: options precede the file name.
fn strip_map_options(value: &str) -> &str {
    if !value.starts_with('-') {
        return value;
    }
    value.split_ascii_whitespace().last().unwrap_or(value)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn a_quad_with_one_uv_per_position_stays_four_vertices() {
        let dir = tempfile::tempdir().unwrap();
        let p = write(
            dir.path(),
            "quad.obj",
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n",
        );
        let m = load_obj(&p, 100).unwrap();
        assert_eq!(m.mesh.positions.len(), 4);
        assert_eq!(m.mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(m.mesh.uvs.as_ref().unwrap()[2], Vec2::new(1.0, 1.0));
        assert!(m.mesh.source_vertex.is_none());
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    }

    #[test]
    fn a_seam_splits_the_position_and_maps_back() {
        let dir = tempfile::tempdir().unwrap();
        // Two triangles share the edge 2-3, but the second uses other UVs there (an atlas seam).
        let p = write(
            dir.path(),
            "seam.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n\
             vt 0 0\nvt 0.5 0\nvt 0 0.5\nvt 0.6 0.6\nvt 0.9 0.6\nvt 0.6 0.9\n\
             f 1/1 2/2 3/3\nf 2/4 4/5 -2/6\n",
        );
        let m = load_obj(&p, 100).unwrap();
        let mesh = &m.mesh;
        assert_eq!(mesh.positions.len(), 6, "vertices 2 and 3 split once each");
        let source = mesh.source_vertex.as_ref().unwrap();
        assert_eq!(source, &vec![0, 1, 2, 3, 1, 2]);
        assert_eq!(mesh.triangles, vec![[0, 1, 2], [4, 3, 5]]);
        let uvs = mesh.uvs.as_ref().unwrap();
        assert_eq!(uvs[4], Vec2::new(0.6, 0.6));
        assert_eq!(mesh.positions[4], mesh.positions[1]);
        assert_eq!(uvs[1], Vec2::new(0.5, 0.0));
    }

    #[test]
    fn a_byte_order_mark_and_crlf_line_ends_are_read() {
        let dir = tempfile::tempdir().unwrap();
        let p = write(
            dir.path(),
            "bom.obj",
            "\u{feff}v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 3\r\n",
        );
        assert_eq!(load_obj(&p, 100).unwrap().mesh.positions.len(), 3);
    }

    #[test]
    fn vertex_colours_and_negative_indices() {
        let dir = tempfile::tempdir().unwrap();
        let p = write(
            dir.path(),
            "c.obj",
            "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nf -3 -2 -1\n",
        );
        let m = load_obj(&p, 100).unwrap();
        assert_eq!(m.mesh.triangles, vec![[0, 1, 2]]);
        assert_eq!(m.mesh.colors.as_ref().unwrap()[1], Vec3::Y);
        assert!(m.mesh.uvs.is_none());
    }

    #[test]
    fn bad_lines_are_reported_with_their_number() {
        let dir = tempfile::tempdir().unwrap();
        let cases = [
            (
                "nan.obj",
                "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n",
                2,
                "finite",
            ),
            (
                "range.obj",
                "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 4\n",
                5,
                "out of range",
            ),
            ("two.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n", 3, "at least 3"),
            (
                "zero.obj",
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n",
                4,
                "start at 1",
            ),
            (
                "vt.obj",
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n",
                5,
                "texture coordinate index 2",
            ),
            ("short.obj", "v 0 0\n", 1, "3 coordinates"),
        ];
        for (name, text, line, needle) in cases {
            let p = write(dir.path(), name, text);
            let e = load_obj(&p, 100).unwrap_err();
            let shown = e.to_string();
            assert!(shown.contains(name), "{shown}");
            assert!(shown.contains(&format!("line {line}:")), "{shown}");
            assert!(shown.contains(needle), "{shown}");
        }
    }

    #[test]
    fn mtl_texture_resolves_relative_to_the_mtl_and_missing_files_warn() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("mat")).unwrap();
        write(
            &dir.path().join("mat"),
            "a.mtl",
            "newmtl skin\nKd 1 1 1\nmap_Kd -bm 1 skin.png\n",
        );
        write(&dir.path().join("mat"), "skin.png", "not checked here");
        let body = "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl skin\nf 1 2 3\n";
        let p = write(dir.path(), "a.obj", &format!("mtllib mat/a.mtl\n{body}"));
        let m = load_obj(&p, 100).unwrap();
        assert_eq!(
            m.texture,
            Some(TextureSource::File(dir.path().join("mat").join("skin.png")))
        );
        let p = write(dir.path(), "b.obj", &format!("mtllib gone.mtl\n{body}"));
        let m = load_obj(&p, 100).unwrap();
        assert!(m.texture.is_none());
        assert!(m
            .warnings
            .iter()
            .any(|w| w.contains("MTL file missing: gone.mtl")));
    }

    #[test]
    fn n_gons_count_against_the_triangle_limit() {
        let dir = tempfile::tempdir().unwrap();
        let p = write(
            dir.path(),
            "pent.obj",
            "v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nf 1 2 3 4 5\n",
        );
        assert_eq!(load_obj(&p, 3).unwrap().mesh.triangles.len(), 3);
        let e = load_obj(&p, 2).unwrap_err();
        assert!(e.message.contains("limit of 2"), "{e}");
    }
}
