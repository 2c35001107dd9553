//! Reading STL (stereolithography) files, binary and ASCII, into a `LoadedMesh`.
//!
//! STL stores a triangle soup: every triangle repeats its three corner positions. Corners with exactly
//! the same coordinates (compared by their `f32` bits, with −0 taken as +0) are welded into one vertex,
//! in order of first appearance, so the mesh is connected and its vertex normals are smooth. The
//! facet normals in the file are ignored (they are often zero or stale). STL has no colours, no texture
//! coordinates and no unit (`units: None`).
//!
//! Binary or ASCII is decided by the size first: a file whose length is exactly `84 + 50 × count` for
//! the count at byte 80 is binary, even when its 80-byte header begins with `solid` (many exporters
//! write that). A file that begins with `solid` but holds binary data is reported as a binary STL of the
//! wrong size, not as an ASCII syntax error. Errors say `byte N` in binary files and `line N` in ASCII.

use std::collections::HashMap;
use std::path::Path;

use glam::Vec3;

use crate::geom::TriMesh;
use crate::io::error::FileError;

use super::loaded_mesh::{finish, read_file, too_many_triangles, LoadedMesh};

/// The binary header: 80 bytes of free text, then the little-endian `u32` triangle count.
const HEADER_BYTES: usize = 84;
/// One binary triangle: normal, three corners (12 `f32`) and a 2-byte attribute.
const RECORD_BYTES: usize = 50;

/// Loads a binary or ASCII STL file, refusing more than `max_triangles` triangles before allocating
/// for them.
pub fn load_stl(path: &Path, max_triangles: usize) -> Result<LoadedMesh, FileError> {
    let bytes = read_file(path)?;
    if bytes.is_empty() {
        return Err(FileError::new(path, "the file is empty"));
    }
    let mut warnings = Vec::new();
    let mesh = match detect(&bytes) {
        Kind::Binary { count } => read_binary(path, &bytes, count, max_triangles)?,
        Kind::Ascii => read_ascii(path, &bytes, max_triangles, &mut warnings)?,
        Kind::WrongSize { count, solid } => {
            return Err(wrong_size(path, bytes.len(), count, solid));
        }
        Kind::TooShort => {
            return Err(FileError::new(
                path,
                format!(
                    "not an STL file: {} bytes is shorter than a binary STL header (84 bytes) and the file does not start with \"solid\"",
                    bytes.len()
                ),
            ));
        }
    };
    finish(path, mesh, None, None, warnings)
}

/// What the bytes look like.
enum Kind {
    /// A binary STL whose length matches its triangle count.
    Binary { count: u32 },
    /// Text starting with `solid`.
    Ascii,
    /// Binary data whose length disagrees with its triangle count; `solid` when it begins with `solid`.
    WrongSize { count: u32, solid: bool },
    /// Under 84 bytes and not ASCII.
    TooShort,
}

fn detect(bytes: &[u8]) -> Kind {
    let count = bytes
        .get(80..HEADER_BYTES)
        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
    if let Some(count) = count {
        if binary_length(count) == bytes.len() as u64 {
            return Kind::Binary { count };
        }
    }
    let text = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let solid = text
        .trim_ascii_start()
        .get(..5)
        .is_some_and(|w| w.eq_ignore_ascii_case(b"solid"));
    // Text has no NUL bytes and no control characters other than whitespace; a binary header that
    // begins with "solid" is followed by float bits that almost always contain some.
    let looks_binary = |b: &[u8]| {
        b.iter()
            .take(4096)
            .any(|&c| c == 0 || (c < 0x20 && !c.is_ascii_whitespace()))
    };
    match count {
        _ if solid && !looks_binary(bytes) => Kind::Ascii,
        Some(count) => Kind::WrongSize { count, solid },
        None => Kind::TooShort,
    }
}

/// The length a binary STL with `count` triangles has.
fn binary_length(count: u32) -> u64 {
    HEADER_BYTES as u64 + RECORD_BYTES as u64 * u64::from(count)
}

fn wrong_size(path: &Path, len: usize, count: u32, solid: bool) -> FileError {
    let what = if solid {
        "starts with \"solid\" like an ASCII STL but holds binary data; read as binary, its"
    } else {
        "binary STL:"
    };
    FileError::at_byte(
        path,
        80,
        format!(
            "{what} header claims {count} triangles, which take {} bytes, but the file has {len} (truncated or corrupt)",
            binary_length(count)
        ),
    )
}

/// Welds corners by exact position into shared vertices.
struct Welder {
    positions: Vec<Vec3>,
    index: HashMap<[u32; 3], u32>,
}

impl Welder {
    fn with_capacity(corners: usize) -> Self {
        // A closed mesh has about half as many vertices as triangles: a sixth of the corners.
        let vertices = corners / 6 + 3;
        Self {
            positions: Vec::with_capacity(vertices),
            index: HashMap::with_capacity(vertices),
        }
    }

    fn vertex(&mut self, p: Vec3) -> u32 {
        // `+ 0.0` turns −0 into +0, so the two zeros weld.
        let p = p + Vec3::ZERO;
        let key = [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
        let next = self.positions.len() as u32;
        *self.index.entry(key).or_insert_with(|| {
            self.positions.push(p);
            next
        })
    }
}

fn read_binary(
    path: &Path,
    bytes: &[u8],
    count: u32,
    max_triangles: usize,
) -> Result<TriMesh, FileError> {
    let count = count as usize;
    if count > max_triangles {
        return Err(too_many_triangles(path, count, max_triangles));
    }
    if count == 0 {
        return Err(FileError::at_byte(
            path,
            80,
            "the binary STL header says it holds 0 triangles",
        ));
    }
    let mut welder = Welder::with_capacity(count * 3);
    let mut triangles = Vec::with_capacity(count);
    for (t, record) in bytes[HEADER_BYTES..].chunks_exact(RECORD_BYTES).enumerate() {
        let mut tri = [0u32; 3];
        for (k, slot) in tri.iter_mut().enumerate() {
            let at = 12 + 12 * k;
            let f = |i: usize| {
                let b = &record[at + 4 * i..at + 4 * i + 4];
                f32::from_le_bytes([b[0], b[1], b[2], b[3]])
            };
            let p = Vec3::new(f(0), f(1), f(2));
            if !p.is_finite() {
                let offset = HEADER_BYTES + t * RECORD_BYTES + at;
                return Err(FileError::at_byte(
                    path,
                    offset as u64,
                    format!(
                        "triangle {t} corner {k} has a non-finite coordinate {:?}",
                        p.to_array()
                    ),
                ));
            }
            *slot = welder.vertex(p);
        }
        triangles.push(tri);
    }
    Ok(TriMesh::new(welder.positions, triangles))
}

/// Where the ASCII parser is in the `solid` / `facet` / `outer loop` nesting.
#[derive(Clone, Copy, PartialEq, Eq)]
enum State {
    /// Between solids: expects `solid`.
    Outside,
    /// Inside a solid: expects `facet` or `endsolid`.
    Solid,
    /// After `facet normal`: expects `outer loop`.
    Facet,
    /// Inside `outer loop`: expects `vertex` or `endloop`.
    Loop,
    /// After `endloop`: expects `endfacet`.
    EndFacet,
}

fn read_ascii(
    path: &Path,
    bytes: &[u8],
    max_triangles: usize,
    warnings: &mut Vec<String>,
) -> Result<TriMesh, FileError> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| {
            let line = 1 + bytes[..e.valid_up_to()]
                .iter()
                .filter(|&&b| b == b'\n')
                .count();
            FileError::at_line(
                path,
                line,
                "is not UTF-8 text; this is not an ASCII STL file",
            )
        })?
        .trim_start_matches('\u{feff}');
    // An ASCII facet takes well over 100 bytes, which bounds the allocation by the file's size.
    let mut welder = Welder::with_capacity((bytes.len() / 100).min(max_triangles) * 3);
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let mut corners: Vec<u32> = Vec::with_capacity(3);
    let mut state = State::Outside;
    let mut facet_line = 0;
    let mut last_line = 0;
    for (n, line) in text.lines().enumerate() {
        let line_no = n + 1;
        let at = |message: String| FileError::at_line(path, line_no, message);
        let mut words = line.split_ascii_whitespace();
        let Some(keyword) = words.next() else {
            continue;
        };
        last_line = line_no;
        let keyword = keyword.to_ascii_lowercase();
        let expected = |what: &str| {
            at(format!(
                "expected {what}, found {:?}",
                line.trim().chars().take(40).collect::<String>()
            ))
        };
        match (state, keyword.as_str()) {
            (State::Outside, "solid") => state = State::Solid,
            (State::Outside, _) => return Err(expected("\"solid\"")),
            (State::Solid, "facet") => {
                let normal = words.next().unwrap_or("");
                if !normal.eq_ignore_ascii_case("normal") {
                    return Err(expected("\"facet normal nx ny nz\""));
                }
                // The normal is ignored, but a malformed one is a sign of a broken file.
                numbers(&mut words, "facet normal component").map_err(at)?;
                state = State::Facet;
                facet_line = line_no;
            }
            (State::Solid, "endsolid") => state = State::Outside,
            (State::Solid, _) => return Err(expected("\"facet normal\" or \"endsolid\"")),
            (State::Facet, "outer") => {
                if !words.next().is_some_and(|w| w.eq_ignore_ascii_case("loop")) {
                    return Err(expected("\"outer loop\""));
                }
                state = State::Loop;
            }
            (State::Facet, _) => return Err(expected("\"outer loop\"")),
            (State::Loop, "vertex") => {
                let p = numbers(&mut words, "vertex coordinate").map_err(at)?;
                corners.push(welder.vertex(p));
            }
            (State::Loop, "endloop") => {
                if corners.len() < 3 {
                    return Err(at(format!(
                        "the facet starting at line {facet_line} has {} vertices; a facet needs 3",
                        corners.len()
                    )));
                }
                // Some writers put polygons in one loop: fan-triangulate them.
                let added = corners.len() - 2;
                if triangles.len() + added > max_triangles {
                    return Err(too_many_triangles(
                        path,
                        triangles.len() + added,
                        max_triangles,
                    ));
                }
                for k in 1..corners.len() - 1 {
                    triangles.push([corners[0], corners[k], corners[k + 1]]);
                }
                corners.clear();
                state = State::EndFacet;
            }
            (State::Loop, _) => {
                return Err(expected(&format!(
                "\"vertex\" or \"endloop\" (the facet starting at line {facet_line} is not closed)"
            )))
            }
            (State::EndFacet, "endfacet") => state = State::Solid,
            (State::EndFacet, _) => return Err(expected("\"endfacet\"")),
        }
    }
    match state {
        State::Outside => {}
        State::Solid => warnings.push("no endsolid line at the end (truncated?)".into()),
        _ => {
            return Err(FileError::at_line(
                path,
                last_line.max(1),
                format!(
                    "the file ends inside the facet starting at line {facet_line} (truncated?)"
                ),
            ))
        }
    }
    if triangles.is_empty() {
        return Err(FileError::new(
            path,
            "no facets: the ASCII STL holds no triangles",
        ));
    }
    Ok(TriMesh::new(welder.positions, triangles))
}

/// Parses exactly three finite numbers from the rest of a line.
fn numbers<'a>(words: &mut impl Iterator<Item = &'a str>, what: &str) -> Result<Vec3, String> {
    let mut v = [0f32; 3];
    for (i, slot) in v.iter_mut().enumerate() {
        let token = words
            .next()
            .ok_or_else(|| format!("expected 3 numbers, found {i}"))?;
        *slot = match token.parse::<f32>() {
            Ok(x) if x.is_finite() => x,
            Ok(_) => return Err(format!("{what} {token:?} is not a finite number")),
            Err(_) => return Err(format!("{what} {token:?} is not a number")),
        };
    }
    if let Some(extra) = words.next() {
        return Err(format!("unexpected {extra:?} after 3 numbers"));
    }
    Ok(Vec3::from_array(v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn welding_joins_equal_corners_and_both_zeros() {
        let mut w = Welder::with_capacity(6);
        let a = w.vertex(Vec3::new(0.0, 1.0, 2.0));
        let b = w.vertex(Vec3::new(-0.0, 1.0, 2.0));
        let c = w.vertex(Vec3::new(0.0, 1.0, 2.000_001));
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_eq!(w.positions.len(), 2);
    }

    #[test]
    fn a_binary_file_whose_header_says_solid_is_binary() {
        let mut bytes = b"solid exported by a CAD program".to_vec();
        bytes.resize(80, b' ');
        bytes.extend_from_slice(&1u32.to_le_bytes());
        bytes.extend_from_slice(&[0u8; 50]);
        assert!(matches!(detect(&bytes), Kind::Binary { count: 1 }));
        bytes.pop();
        assert!(matches!(
            detect(&bytes),
            Kind::WrongSize {
                count: 1,
                solid: true
            }
        ));
        assert!(matches!(detect(b"solid x\nendsolid x\n"), Kind::Ascii));
        assert!(matches!(detect(b"hello"), Kind::TooShort));
    }
}
