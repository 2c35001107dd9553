//! Reading PLY (Stanford polygon files) in all three encodings: `ascii`, `binary_little_endian` and
//! `binary_big_endian`.
//!
//! Read: vertex `x y z`, optional texture coordinates (`u v`, `s t`, `texture_u texture_v`,
//! `texture_s texture_t`), optional colours `red green blue` (integers scaled by their type's maximum,
//! floats taken as 0..1), faces as a `vertex_indices` or `vertex_index` list of any size and any integer
//! types, and MeshLab's per-corner `texcoord` lists (split at seams like OBJ). Every other property and
//! element is skipped according to its declared type. A `comment TextureFile skin.png` names the texture.
//!
//! Before anything is allocated the header's element counts are checked against the bytes the file
//! holds, so a header claiming 2 GB of vertices is an error, not an out-of-memory abort. Errors say
//! `line N` in the header and in ASCII bodies, `byte N` in binary bodies.

use std::collections::HashMap;
use std::path::Path;

use glam::{Vec2, Vec3};

use crate::geom::TriMesh;
use crate::io::error::{FileError, Location};

use super::loaded_mesh::{finish, read_file, too_many_triangles, LoadedMesh, TextureSource};

/// PLY scalar types.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &str) -> Option<Self> {
        Some(match name {
            "char" | "int8" => Self::I8,
            "uchar" | "uint8" => Self::U8,
            "short" | "int16" => Self::I16,
            "ushort" | "uint16" => Self::U16,
            "int" | "int32" => Self::I32,
            "uint" | "uint32" => Self::U32,
            "float" | "float32" => Self::F32,
            "double" | "float64" => Self::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::F64 => 8,
        }
    }

    fn is_float(self) -> bool {
        matches!(self, Self::F32 | Self::F64)
    }

    /// The value that means full intensity for a colour of this type.
    fn colour_max(self) -> f64 {
        match self {
            Self::I8 => 127.0,
            Self::U8 => 255.0,
            Self::I16 => 32767.0,
            Self::U16 => 65535.0,
            Self::I32 => 2147483647.0,
            Self::U32 => 4294967295.0,
            Self::F32 | Self::F64 => 1.0,
        }
    }
}

/// A property: a scalar, or a list with its count type and item type.
#[derive(Clone, Debug)]
struct Property {
    name: String,
    count: Option<Scalar>,
    item: Scalar,
}

#[derive(Clone, Debug)]
struct Element {
    name: String,
    count: usize,
    properties: Vec<Property>,
    /// Header line that declared it, for errors about the claim.
    line: usize,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Encoding {
    Ascii,
    Little,
    Big,
}

struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    texture: Option<String>,
    /// Byte offset of the body.
    body: usize,
    /// Number of header lines, so ASCII body lines continue the count.
    lines: usize,
}

/// Loads a PLY file; see the module documentation for what is read.
pub fn load_ply(path: &Path, max_triangles: usize) -> Result<LoadedMesh, FileError> {
    let bytes = read_file(path)?;
    if bytes.is_empty() {
        return Err(FileError::new(path, "the file is empty"));
    }
    let header = parse_header(path, &bytes)?;
    check_claims(path, &header, bytes.len() - header.body, max_triangles)?;
    let mut reader = match header.encoding {
        Encoding::Ascii => Reader::Ascii(AsciiReader {
            bytes: &bytes,
            pos: header.body,
            line: header.lines + 1,
        }),
        Encoding::Little | Encoding::Big => Reader::Binary(BinaryReader {
            bytes: &bytes,
            pos: header.body,
            big: header.encoding == Encoding::Big,
        }),
    };
    let body = read_body(&header, &mut reader, max_triangles)
        .map_err(|(loc, msg)| located(path, loc, msg))?;
    let mut warnings = Vec::new();
    let mesh = body.into_mesh(&mut warnings);
    let texture = header.texture.and_then(|name| {
        let dir = path.parent().unwrap_or(Path::new(""));
        let tex_path = dir.join(&name);
        if tex_path.is_file() {
            Some(TextureSource::File(tex_path))
        } else {
            warnings.push(format!("texture file missing: {}", tex_path.display()));
            None
        }
    });
    finish(path, mesh, texture, None, warnings)
}

fn located(path: &Path, loc: Location, message: String) -> FileError {
    match loc {
        Location::Line(n) => FileError::at_line(path, n, message),
        Location::Byte(n) => FileError::at_byte(path, n, message),
    }
}

/// Parses the header up to `end_header`.
fn parse_header(path: &Path, bytes: &[u8]) -> Result<Header, FileError> {
    let mut pos = 0usize;
    let mut line_no = 0usize;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut texture = None;
    loop {
        if pos >= bytes.len() {
            return Err(FileError::at_line(
                path,
                line_no.max(1),
                "the header has no end_header line (file truncated, or not a PLY file)",
            ));
        }
        let end = bytes[pos..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |i| pos + i);
        let raw = &bytes[pos..end];
        pos = (end + 1).min(bytes.len());
        line_no += 1;
        let at = |message: String| FileError::at_line(path, line_no, message);
        if line_no == 1 {
            if raw.trim_ascii() != b"ply" {
                return Err(at("not a PLY file: the first line must be \"ply\"".into()));
            }
            continue;
        }
        let line = std::str::from_utf8(raw)
            .map_err(|_| at("the header is not text; is this a PLY file?".into()))?
            .trim_end_matches('\r');
        let mut words = line.split_ascii_whitespace();
        let keyword = words.next().unwrap_or("");
        match keyword {
            "" => {}
            "format" => {
                let kind = words.next().unwrap_or("");
                let version = words.next().unwrap_or("");
                encoding = Some(match kind {
                    "ascii" => Encoding::Ascii,
                    "binary_little_endian" => Encoding::Little,
                    "binary_big_endian" => Encoding::Big,
                    _ => {
                        return Err(at(format!(
                            "unknown format {kind:?}; expected ascii, binary_little_endian or binary_big_endian"
                        )))
                    }
                });
                if version != "1.0" {
                    return Err(at(format!(
                        "unsupported PLY version {version:?}; expected 1.0"
                    )));
                }
            }
            "comment" | "obj_info" => {
                let rest = line.trim_start()[keyword.len()..].trim();
                // MeshLab and others: `comment TextureFile skin.png` (file names may contain spaces).
                if let Some(name) = rest.strip_prefix("TextureFile") {
                    let name = name.trim();
                    if !name.is_empty() && texture.is_none() {
                        texture = Some(name.to_string());
                    }
                }
            }
            "element" => {
                let name = words.next().unwrap_or("");
                let count = words.next().unwrap_or("");
                if name.is_empty() {
                    return Err(at("element without a name".into()));
                }
                let count: usize = count.parse().map_err(|_| {
                    at(format!(
                        "element {name}: count {count:?} is not a non-negative integer"
                    ))
                })?;
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    properties: Vec::new(),
                    line: line_no,
                });
            }
            "property" => {
                let Some(element) = elements.last_mut() else {
                    return Err(at("property before any element".into()));
                };
                let first = words.next().unwrap_or("");
                let property = if first == "list" {
                    let count = words.next().unwrap_or("");
                    let item = words.next().unwrap_or("");
                    let count_type = Scalar::parse(count)
                        .ok_or_else(|| at(format!("unknown property type {count:?}")))?;
                    if count_type.is_float() {
                        return Err(at(format!(
                            "a list count must be an integer type, not {count}"
                        )));
                    }
                    let item = Scalar::parse(item)
                        .ok_or_else(|| at(format!("unknown property type {item:?}")))?;
                    (Some(count_type), item)
                } else {
                    let ty = Scalar::parse(first)
                        .ok_or_else(|| at(format!("unknown property type {first:?}")))?;
                    (None, ty)
                };
                let name = words
                    .next()
                    .ok_or_else(|| at("property without a name".into()))?;
                element.properties.push(Property {
                    name: name.to_string(),
                    count: property.0,
                    item: property.1,
                });
            }
            "end_header" => break,
            other => return Err(at(format!("unknown header keyword {other:?}"))),
        }
    }
    let encoding =
        encoding.ok_or_else(|| FileError::at_line(path, 2, "no format line in the header"))?;
    Ok(Header {
        encoding,
        elements,
        texture,
        body: pos,
        lines: line_no,
    })
}

/// Checks the header's claims against the bytes after it and the triangle limit, before allocating.
fn check_claims(
    path: &Path,
    header: &Header,
    available: usize,
    max_triangles: usize,
) -> Result<(), FileError> {
    let mut needed: u128 = 0;
    for element in &header.elements {
        // The least bytes one row can take: binary fixed sizes (lists at least their count); ASCII at
        // least one digit and one separator per value.
        let row: u128 = element
            .properties
            .iter()
            .map(|p| match header.encoding {
                Encoding::Ascii => 2,
                _ => p.count.unwrap_or(p.item).size() as u128,
            })
            .sum();
        needed += row * element.count as u128;
        if needed > available as u128 {
            return Err(FileError::at_line(
                path,
                element.line,
                format!(
                    "the header claims {} {} elements, at least {needed} bytes, but the file holds only {available} bytes after the header (truncated or corrupt)",
                    element.count, element.name
                ),
            ));
        }
        if element.name == "face" && element.count > max_triangles {
            return Err(too_many_triangles(path, element.count, max_triangles));
        }
    }
    if !header.elements.iter().any(|e| e.name == "vertex") {
        return Err(FileError::new(path, "no vertex element in the header"));
    }
    Ok(())
}

/// A located error inside the body.
type BodyError = (Location, String);

enum Reader<'a> {
    Ascii(AsciiReader<'a>),
    Binary(BinaryReader<'a>),
}

impl Reader<'_> {
    /// The location of the next value (for ASCII, the line its first token is on).
    fn row_start(&mut self) -> Location {
        if let Reader::Ascii(r) = self {
            r.skip_space();
        }
        self.location()
    }

    fn location(&self) -> Location {
        match self {
            Reader::Ascii(r) => Location::Line(r.line),
            Reader::Binary(r) => Location::Byte(r.pos as u64),
        }
    }

    /// Reads one value of type `ty` as f64 (exact for every PLY integer type).
    fn value(&mut self, ty: Scalar) -> Result<f64, BodyError> {
        match self {
            Reader::Ascii(r) => r.value(ty),
            Reader::Binary(r) => r.value(ty),
        }
    }

    /// Bytes left, to bound list allocations.
    fn remaining(&self) -> usize {
        match self {
            Reader::Ascii(r) => r.bytes.len() - r.pos,
            Reader::Binary(r) => r.bytes.len() - r.pos,
        }
    }
}

struct AsciiReader<'a> {
    bytes: &'a [u8],
    pos: usize,
    line: usize,
}

impl AsciiReader<'_> {
    fn skip_space(&mut self) {
        while let Some(&b) = self.bytes.get(self.pos) {
            if b == b'\n' {
                self.line += 1;
            } else if !b.is_ascii_whitespace() {
                break;
            }
            self.pos += 1;
        }
    }

    fn value(&mut self, ty: Scalar) -> Result<f64, BodyError> {
        self.skip_space();
        let start = self.pos;
        while self
            .bytes
            .get(self.pos)
            .is_some_and(|b| !b.is_ascii_whitespace())
        {
            self.pos += 1;
        }
        let here = Location::Line(self.line);
        if start == self.pos {
            return Err((here, "the file ends early (truncated?)".into()));
        }
        let token = std::str::from_utf8(&self.bytes[start..self.pos])
            .map_err(|_| (here, "not text inside an ASCII PLY body".to_string()))?;
        let x: f64 = token
            .parse()
            .map_err(|_| (here, format!("{token:?} is not a number")))?;
        if !ty.is_float() && x.fract() != 0.0 {
            return Err((here, format!("{token:?} is not an integer")));
        }
        Ok(x)
    }
}

struct BinaryReader<'a> {
    bytes: &'a [u8],
    pos: usize,
    big: bool,
}

impl BinaryReader<'_> {
    fn value(&mut self, ty: Scalar) -> Result<f64, BodyError> {
        let n = ty.size();
        let Some(raw) = self.bytes.get(self.pos..self.pos + n) else {
            return Err((
                Location::Byte(self.pos as u64),
                format!(
                    "the file ends early (truncated?): {} bytes left, {n} needed",
                    self.bytes.len() - self.pos
                ),
            ));
        };
        let mut a = [0u8; 8];
        a[..n].copy_from_slice(raw);
        if self.big {
            a[..n].reverse();
        }
        self.pos += n;
        Ok(match ty {
            Scalar::I8 => f64::from(a[0] as i8),
            Scalar::U8 => f64::from(a[0]),
            Scalar::I16 => f64::from(i16::from_le_bytes([a[0], a[1]])),
            Scalar::U16 => f64::from(u16::from_le_bytes([a[0], a[1]])),
            Scalar::I32 => f64::from(i32::from_le_bytes([a[0], a[1], a[2], a[3]])),
            Scalar::U32 => f64::from(u32::from_le_bytes([a[0], a[1], a[2], a[3]])),
            Scalar::F32 => f64::from(f32::from_le_bytes([a[0], a[1], a[2], a[3]])),
            Scalar::F64 => f64::from_le_bytes(a),
        })
    }
}

/// What a vertex property means to us.
#[derive(Clone, Copy)]
enum VertexRole {
    Coord(usize),
    Uv(usize),
    Colour(usize, Scalar),
    Skip,
}

/// What a face property means to us.
#[derive(Clone, Copy)]
enum FaceRole {
    Indices,
    TexCoords,
    Skip,
}

#[derive(Default)]
struct Body {
    positions: Vec<Vec3>,
    uvs: Option<Vec<Vec2>>,
    colors: Option<Vec<Vec3>>,
    /// Per triangle, its file vertex indices.
    triangles: Vec<[u32; 3]>,
    /// Per triangle corner UVs from a `texcoord` face list, when present.
    corner_uvs: Vec<[Vec2; 3]>,
}

fn vertex_role(name: &str, ty: Scalar) -> VertexRole {
    match name {
        "x" => VertexRole::Coord(0),
        "y" => VertexRole::Coord(1),
        "z" => VertexRole::Coord(2),
        "u" | "s" | "texture_u" | "texture_s" => VertexRole::Uv(0),
        "v" | "t" | "texture_v" | "texture_t" => VertexRole::Uv(1),
        "red" | "diffuse_red" => VertexRole::Colour(0, ty),
        "green" | "diffuse_green" => VertexRole::Colour(1, ty),
        "blue" | "diffuse_blue" => VertexRole::Colour(2, ty),
        _ => VertexRole::Skip,
    }
}

fn read_body(header: &Header, r: &mut Reader<'_>, max_triangles: usize) -> Result<Body, BodyError> {
    let vertex_count = header
        .elements
        .iter()
        .find(|e| e.name == "vertex")
        .map_or(0, |e| e.count);
    let mut body = Body::default();
    let mut list = Vec::new();
    for element in &header.elements {
        match element.name.as_str() {
            "vertex" => read_vertices(element, r, &mut body, &mut list)?,
            "face" => read_faces(
                element,
                r,
                &mut body,
                &mut list,
                vertex_count,
                max_triangles,
            )?,
            _ => {
                for _ in 0..element.count {
                    for p in &element.properties {
                        read_property(p, r, &mut list)?;
                    }
                }
            }
        }
    }
    Ok(body)
}

/// Reads one property into `list` (one value for scalars), bounding list lengths by the bytes left.
fn read_property(p: &Property, r: &mut Reader<'_>, list: &mut Vec<f64>) -> Result<(), BodyError> {
    list.clear();
    let Some(count_type) = p.count else {
        list.push(r.value(p.item)?);
        return Ok(());
    };
    let at = r.row_start();
    let n = r.value(count_type)?;
    let least = match r {
        Reader::Ascii(_) => 2,
        Reader::Binary(_) => p.item.size(),
    };
    if n < 0.0 || n * least as f64 > r.remaining() as f64 {
        return Err((
            at,
            format!("list {} claims {n} items, more than the file holds", p.name),
        ));
    }
    for _ in 0..n as usize {
        list.push(r.value(p.item)?);
    }
    Ok(())
}

fn read_vertices(
    element: &Element,
    r: &mut Reader<'_>,
    body: &mut Body,
    list: &mut Vec<f64>,
) -> Result<(), BodyError> {
    let roles: Vec<VertexRole> = element
        .properties
        .iter()
        .map(|p| {
            if p.count.is_some() {
                VertexRole::Skip
            } else {
                vertex_role(&p.name, p.item)
            }
        })
        .collect();
    let has = |f: fn(&VertexRole) -> bool| roles.iter().filter(|r| f(r)).count();
    let coords: Vec<usize> = roles
        .iter()
        .filter_map(|r| match r {
            VertexRole::Coord(i) => Some(*i),
            _ => None,
        })
        .collect();
    for axis in 0..3 {
        if !coords.contains(&axis) {
            return Err((
                Location::Line(element.line),
                format!(
                    "the vertex element has no {} property",
                    ["x", "y", "z"][axis]
                ),
            ));
        }
    }
    let uvs = has(|r| matches!(r, VertexRole::Uv(_))) >= 2;
    let colours = has(|r| matches!(r, VertexRole::Colour(..))) == 3;
    body.positions.reserve(element.count);
    if uvs {
        body.uvs = Some(Vec::with_capacity(element.count));
    }
    if colours {
        body.colors = Some(Vec::with_capacity(element.count));
    }
    for _ in 0..element.count {
        let start = r.row_start();
        let mut p = [0f64; 3];
        let mut uv = [0f64; 2];
        let mut c = [0f64; 3];
        for (prop, role) in element.properties.iter().zip(&roles) {
            read_property(prop, r, list)?;
            let x = list.first().copied().unwrap_or(0.0);
            match *role {
                VertexRole::Coord(i) => p[i] = x,
                VertexRole::Uv(i) => uv[i] = x,
                VertexRole::Colour(i, ty) => c[i] = x / ty.colour_max(),
                VertexRole::Skip => {}
            }
        }
        let position = Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32);
        if !position.is_finite() {
            return Err((
                start,
                format!(
                    "vertex {} has a non-finite coordinate {:?}",
                    body.positions.len(),
                    p
                ),
            ));
        }
        body.positions.push(position);
        if let Some(uvs) = &mut body.uvs {
            uvs.push(Vec2::new(uv[0] as f32, uv[1] as f32));
        }
        if let Some(colors) = &mut body.colors {
            colors.push(
                Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32).clamp(Vec3::ZERO, Vec3::ONE),
            );
        }
    }
    Ok(())
}

fn read_faces(
    element: &Element,
    r: &mut Reader<'_>,
    body: &mut Body,
    list: &mut Vec<f64>,
    vertex_count: usize,
    max_triangles: usize,
) -> Result<(), BodyError> {
    let roles: Vec<FaceRole> = element
        .properties
        .iter()
        .map(|p| match (p.name.as_str(), p.count) {
            ("vertex_indices" | "vertex_index", Some(_)) if !p.item.is_float() => FaceRole::Indices,
            ("texcoord", Some(_)) => FaceRole::TexCoords,
            _ => FaceRole::Skip,
        })
        .collect();
    if !roles.iter().any(|r| matches!(r, FaceRole::Indices)) {
        return Err((
            Location::Line(element.line),
            "the face element has no integer vertex_indices (or vertex_index) list".into(),
        ));
    }
    let has_texcoords = roles.iter().any(|r| matches!(r, FaceRole::TexCoords));
    body.triangles.reserve(element.count);
    let mut face: Vec<u32> = Vec::new();
    let mut face_uvs: Vec<Vec2> = Vec::new();
    for row in 0..element.count {
        let start = r.row_start();
        face.clear();
        face_uvs.clear();
        for (prop, role) in element.properties.iter().zip(&roles) {
            read_property(prop, r, list)?;
            match role {
                FaceRole::Indices => {
                    for &i in list.iter() {
                        if i < 0.0 || i >= vertex_count as f64 {
                            return Err((
                                start,
                                format!(
                                    "face {row} refers to vertex {i}, but there are {vertex_count} vertices"
                                ),
                            ));
                        }
                        face.push(i as u32);
                    }
                }
                FaceRole::TexCoords => {
                    face_uvs.extend(
                        list.chunks_exact(2)
                            .map(|c| Vec2::new(c[0] as f32, c[1] as f32)),
                    );
                }
                FaceRole::Skip => {}
            }
        }
        if face.len() < 3 {
            return Err((
                start,
                format!(
                    "face {row} has {} vertices; a face needs at least 3",
                    face.len()
                ),
            ));
        }
        let corner_uvs = has_texcoords && face_uvs.len() == face.len();
        for k in 1..face.len() - 1 {
            body.triangles.push([face[0], face[k], face[k + 1]]);
            if corner_uvs {
                body.corner_uvs
                    .push([face_uvs[0], face_uvs[k], face_uvs[k + 1]]);
            } else if has_texcoords {
                body.corner_uvs.push([Vec2::ZERO; 3]);
            }
        }
        if body.triangles.len() > max_triangles {
            return Err((
                start,
                format!(
                    "more than {max_triangles} triangles after triangulating polygons; decimate the scan or raise the limit"
                ),
            ));
        }
    }
    Ok(())
}

impl Body {
    /// Builds the mesh; per-corner UVs (MeshLab `texcoord`) split positions like OBJ seams, keeping the
    /// file's vertex `i` at index `i`.
    fn into_mesh(self, warnings: &mut Vec<String>) -> TriMesh {
        let Body {
            mut positions,
            mut uvs,
            mut colors,
            mut triangles,
            corner_uvs,
        } = self;
        let mut source_vertex = None;
        if !corner_uvs.is_empty() && corner_uvs.len() == triangles.len() {
            if uvs.is_some() {
                warnings.push(
                    "both per-vertex and per-corner texture coordinates; using the per-corner ones"
                        .into(),
                );
            }
            let file_vertices = positions.len();
            let mut vertex_uv: Vec<Option<Vec2>> = vec![None; file_vertices];
            let mut split: HashMap<(u32, u32, u32), u32> = HashMap::new();
            let mut source: Vec<u32> = Vec::new();
            let mut out_uvs = vec![Vec2::ZERO; file_vertices];
            for (tri, cuv) in triangles.iter_mut().zip(&corner_uvs) {
                for (slot, &uv) in tri.iter_mut().zip(cuv) {
                    let v = *slot as usize;
                    match vertex_uv[v] {
                        None => {
                            vertex_uv[v] = Some(uv);
                            out_uvs[v] = uv;
                        }
                        Some(first) if first == uv => {}
                        Some(_) => {
                            let key = (*slot, uv.x.to_bits(), uv.y.to_bits());
                            let original = *slot;
                            *slot = *split.entry(key).or_insert_with(|| {
                                if source.is_empty() {
                                    source.extend(0..file_vertices as u32);
                                }
                                positions.push(positions[v]);
                                out_uvs.push(uv);
                                if let Some(c) = &mut colors {
                                    let colour = c[v];
                                    c.push(colour);
                                }
                                source.push(original);
                                (positions.len() - 1) as u32
                            });
                        }
                    }
                }
            }
            uvs = Some(out_uvs);
            if !source.is_empty() {
                source_vertex = Some(source);
            }
        }
        TriMesh {
            positions,
            triangles,
            uvs,
            normals: None,
            colors,
            source_vertex,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_with_a_quad_uvs_colours_and_an_unknown_element() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.ply");
        std::fs::write(
            &p,
            "ply\nformat ascii 1.0\ncomment TextureFile skin.png\nelement vertex 4\n\
             property float x\nproperty float y\nproperty float z\nproperty float confidence\n\
             property float s\nproperty float t\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n\
             element face 1\nproperty list uchar int vertex_indices\nproperty uchar flags\n\
             element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n\
             0 0 0 1 0 0 255 0 0\n1 0 0 1 1 0 0 255 0\n1 1 0 1 1 1 0 0 255\n0 1 0 1 0 1 255 255 255\n\
             4 0 1 2 3 7\n0 1\n",
        )
        .unwrap();
        let m = load_ply(&p, 100).unwrap();
        assert_eq!(m.mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(m.mesh.uvs.as_ref().unwrap()[2], Vec2::new(1.0, 1.0));
        assert_eq!(m.mesh.colors.as_ref().unwrap()[1], Vec3::Y);
        assert!(m.texture.is_none());
        assert!(
            m.warnings.iter().any(|w| w.contains("skin.png")),
            "{:?}",
            m.warnings
        );
    }

    #[test]
    fn the_size_claim_is_checked_before_allocating() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("huge.ply");
        std::fs::write(
            &p,
            "ply\nformat binary_little_endian 1.0\nelement vertex 178956970\nproperty float x\n\
             property float y\nproperty float z\nend_header\n\0\0\0\0",
        )
        .unwrap();
        let e = load_ply(&p, 100).unwrap_err();
        assert!(e.to_string().contains("huge.ply: line 3:"), "{e}");
        assert!(e.message.contains("178956970 vertex"), "{e}");
    }
}
