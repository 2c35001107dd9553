//! Reading glTF 2.0 (`.gltf` + buffers, and binary `.glb`) into one `LoadedMesh`.
//!
//! Every triangle primitive of the default scene (else the first scene) is read with its node's world
//! transform applied, with `TEXCOORD_0`, the vertex colours `COLOR_0` (RGB; alpha dropped) and the
//! first base-colour texture found. glTF is in metres, so `units` is `Some("m")`.
//!
//! The `gltf` crate parses and validates the JSON, but some inputs that pass its validation still make it
//! panic (a GLB header length under 12, a byte stride smaller than the element, an accessor of count 0,
//! a malformed percent-encoded URI). So this module checks the GLB container itself (errors say `byte N`),
//! loads buffers itself, and checks every accessor it reads against its buffer before iterating it.

use std::path::{Path, PathBuf};

use ::gltf::accessor::{DataType, Dimensions};
use ::gltf::mesh::Mode;
use ::gltf::{buffer, Accessor, Document, Node};
use glam::{Mat4, Vec2, Vec3};

use crate::geom::TriMesh;
use crate::io::error::FileError;

use super::loaded_mesh::{finish, read_file, too_many_triangles, LoadedMesh, TextureSource};

/// GLB chunk types (little-endian ASCII "JSON" and "BIN\0").
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;

/// Loads a `.gltf` or `.glb` file.
pub fn load_gltf(path: &Path, max_triangles: usize) -> Result<LoadedMesh, FileError> {
    let bytes = read_file(path)?;
    if bytes.is_empty() {
        return Err(FileError::new(path, "the file is empty"));
    }
    let glb = bytes.starts_with(b"glTF");
    let (json, blob) = if glb {
        let chunks = check_glb(path, &bytes)?;
        let blob = chunks.bin.and_then(|r| bytes.get(r)).map(<[u8]>::to_vec);
        (bytes.get(chunks.json).unwrap_or(&[]), blob)
    } else if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("glb"))
    {
        return Err(FileError::at_byte(
            path,
            0,
            "not a GLB file: it does not start with the magic \"glTF\"",
        ));
    } else {
        (&bytes[..], None)
    };
    let root: ::gltf::json::Root =
        serde_json::from_slice(json).map_err(|e| json_error(path, glb, e))?;
    check_attribute_indices(path, &root)?;
    let document = Document::from_json(root).map_err(|e| validation_error(path, e))?;
    let dir = path.parent().unwrap_or(Path::new(""));
    let buffers = load_buffers(path, dir, &document, blob)?;
    let mut warnings = Vec::new();
    let mut out = Collected::default();
    let roots: Vec<(Node<'_>, Mat4)> = match document
        .default_scene()
        .or_else(|| document.scenes().next())
    {
        Some(scene) => scene.nodes().map(|n| (n, Mat4::IDENTITY)).collect(),
        None => {
            warnings.push("no scene; reading every node without a parent".into());
            root_nodes(&document)
        }
    };
    let mut visited = vec![false; document.nodes().len()];
    let mut stack = roots;
    while let Some((node, parent)) = stack.pop() {
        let Some(seen) = visited.get_mut(node.index()) else {
            continue;
        };
        if *seen {
            return Err(FileError::new(
                path,
                format!(
                    "node {} is reached twice: the node hierarchy has a cycle or a shared child",
                    node.index()
                ),
            ));
        }
        *seen = true;
        let world_from_node = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        if let Some(mesh) = node.mesh() {
            for primitive in mesh.primitives() {
                read_primitive(
                    path,
                    &buffers,
                    &primitive,
                    mesh.index(),
                    world_from_node,
                    max_triangles,
                    &mut out,
                    &mut warnings,
                )?;
            }
        }
        stack.extend(node.children().map(|c| (c, world_from_node)));
    }
    if out.positions.is_empty() {
        return Err(FileError::new(path, "no triangle meshes in the scene"));
    }
    let texture = out
        .texture_image
        .and_then(|image| texture_source(dir, &document, &buffers, image, &mut warnings));
    let any_colour = out.colors.iter().any(Option::is_some);
    if any_colour && out.colors.iter().any(Option::is_none) {
        warnings.push("some primitives have no COLOR_0; their vertices are white".into());
    }
    let any_uv = out.uvs.iter().any(Option::is_some);
    if any_uv && out.uvs.iter().any(Option::is_none) {
        warnings.push("some primitives have no TEXCOORD_0; their vertices get UV (0, 0)".into());
    }
    let mesh = TriMesh {
        positions: out.positions,
        triangles: out.triangles,
        uvs: any_uv.then(|| {
            out.uvs
                .into_iter()
                .map(|u| u.unwrap_or(Vec2::ZERO))
                .collect()
        }),
        normals: None,
        colors: any_colour.then(|| {
            out.colors
                .into_iter()
                .map(|c| c.unwrap_or(Vec3::ONE))
                .collect()
        }),
        source_vertex: None,
    };
    finish(path, mesh, texture, Some("m".into()), warnings)
}

/// Nodes that are nobody's child, for files without scenes.
fn root_nodes(document: &Document) -> Vec<(Node<'_>, Mat4)> {
    let mut is_child = vec![false; document.nodes().len()];
    for node in document.nodes() {
        for child in node.children() {
            if let Some(c) = is_child.get_mut(child.index()) {
                *c = true;
            }
        }
    }
    document
        .nodes()
        .filter(|n| !is_child.get(n.index()).copied().unwrap_or(true))
        .map(|n| (n, Mat4::IDENTITY))
        .collect()
}

/// Checks the GLB header and chunk headers, so a bad length is an error at its byte offset.
/// Where a GLB's chunks are.
struct GlbChunks {
    json: std::ops::Range<usize>,
    bin: Option<std::ops::Range<usize>>,
}

fn check_glb(path: &Path, bytes: &[u8]) -> Result<GlbChunks, FileError> {
    let at = |offset: usize, message: String| FileError::at_byte(path, offset as u64, message);
    let u32_at = |offset: usize| -> Option<u32> {
        let b = bytes.get(offset..offset + 4)?;
        Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    let file_len = bytes.len();
    let version =
        u32_at(4).ok_or_else(|| at(file_len, "truncated GLB header (12 bytes needed)".into()))?;
    if version != 2 {
        return Err(at(
            4,
            format!("GLB version {version}; only glTF 2.0 is supported"),
        ));
    }
    let length = u32_at(8)
        .ok_or_else(|| at(file_len, "truncated GLB header (12 bytes needed)".into()))?
        as usize;
    if length < 20 {
        return Err(at(
            8,
            format!("GLB length {length} is too small for a header and a JSON chunk"),
        ));
    }
    if length > file_len {
        return Err(at(
            8,
            format!("GLB header says {length} bytes but the file has {file_len} (truncated)"),
        ));
    }
    let mut offset = 12;
    let mut chunk = 0;
    let mut ranges = Vec::new();
    while offset < length {
        let (Some(chunk_len), Some(ty)) = (u32_at(offset), u32_at(offset + 4)) else {
            return Err(at(
                offset,
                format!("chunk {chunk} header is cut off by the end of the file"),
            ));
        };
        if chunk == 0 && ty != CHUNK_JSON {
            return Err(at(offset + 4, "the first GLB chunk is not JSON".into()));
        }
        if chunk == 1 && ty != CHUNK_BIN {
            return Err(at(offset + 4, "the second GLB chunk is not BIN".into()));
        }
        let data = offset + 8;
        let end = data
            .checked_add(chunk_len as usize)
            .filter(|&e| e <= length);
        let Some(end) = end else {
            return Err(at(
                offset,
                format!(
                    "chunk {chunk} length {chunk_len} runs past the end of the {length}-byte GLB (truncated or corrupt)"
                ),
            ));
        };
        ranges.push(data..end);
        // Chunks start on 4-byte boundaries.
        offset = end.div_ceil(4) * 4;
        chunk += 1;
    }
    let mut ranges = ranges.into_iter();
    let Some(json) = ranges.next() else {
        return Err(at(12, "the GLB has no JSON chunk".into()));
    };
    Ok(GlbChunks {
        json,
        bin: ranges.next(),
    })
}

/// A JSON syntax error: `line N` of a `.gltf`, or the JSON chunk's offset in a `.glb`.
fn json_error(path: &Path, glb: bool, e: serde_json::Error) -> FileError {
    if glb {
        FileError::at_byte(
            path,
            20,
            format!(
                "invalid JSON chunk (line {} column {} of the JSON): {e}",
                e.line(),
                e.column()
            ),
        )
    } else if e.line() > 0 {
        FileError::at_line(path, e.line(), format!("invalid glTF JSON: {e}"))
    } else {
        FileError::new(path, format!("invalid glTF JSON: {e}"))
    }
}

/// gltf-json 1.4's validation indexes `accessors` with the POSITION attribute before checking that
/// index, and panics on a bad one; check every attribute's accessor index first.
fn check_attribute_indices(path: &Path, root: &::gltf::json::Root) -> Result<(), FileError> {
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            for index in primitive.attributes.values() {
                if index.value() >= root.accessors.len() {
                    return Err(FileError::new(
                        path,
                        format!(
                            "invalid glTF: meshes[{m}].primitives[{p}] refers to accessor {}, but there are {}",
                            index.value(),
                            root.accessors.len()
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// The `gltf` crate's validation errors (the first three) as one line.
fn validation_error(path: &Path, e: ::gltf::Error) -> FileError {
    match e {
        ::gltf::Error::Validation(errors) => {
            let list: Vec<String> = errors
                .iter()
                .take(3)
                .map(|(p, err)| format!("{}: {err}", p.as_str()))
                .collect();
            FileError::new(path, format!("invalid glTF: {}", list.join("; ")))
        }
        other => FileError::new(path, format!("invalid glTF: {other}")),
    }
}

/// Loads every buffer (GLB BIN chunk, data URI or file beside the glTF) and checks its length.
fn load_buffers(
    path: &Path,
    dir: &Path,
    document: &Document,
    mut blob: Option<Vec<u8>>,
) -> Result<Vec<Vec<u8>>, FileError> {
    let mut out = Vec::new();
    for buffer in document.buffers() {
        let i = buffer.index();
        let data = match buffer.source() {
            buffer::Source::Bin => blob.take().ok_or_else(|| {
                FileError::new(
                    path,
                    format!("buffer {i} refers to the GLB BIN chunk, but there is none"),
                )
            })?,
            buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    decode_data_uri(rest)
                        .ok_or_else(|| {
                            FileError::new(path, format!("buffer {i}: malformed data URI"))
                        })?
                        .0
                } else {
                    let file = resolve_uri(dir, uri).ok_or_else(|| {
                        FileError::new(path, format!("buffer {i}: unsupported URI {uri:?}"))
                    })?;
                    // A device (`file:///dev/zero`) never ends: reading it would exhaust memory.
                    if file.exists() && !file.is_file() {
                        return Err(FileError::new(
                            path,
                            format!("buffer {i}: {} is not a regular file", file.display()),
                        ));
                    }
                    std::fs::read(&file).map_err(|e| {
                        FileError::new(
                            path,
                            format!("buffer {i}: cannot read {}: {e}", file.display()),
                        )
                    })?
                }
            }
        };
        if data.len() < buffer.length() {
            return Err(FileError::new(
                path,
                format!(
                    "buffer {i} declares {} bytes but holds only {} (truncated)",
                    buffer.length(),
                    data.len()
                ),
            ));
        }
        out.push(data);
    }
    Ok(out)
}

/// A relative (percent-encoded) or `file:` URI as a path under `dir`; `None` for other schemes.
fn resolve_uri(dir: &Path, uri: &str) -> Option<PathBuf> {
    if let Some(rest) = uri
        .strip_prefix("file://")
        .or_else(|| uri.strip_prefix("file:"))
    {
        return Some(PathBuf::from(percent_decode(rest)));
    }
    if uri.contains(':') {
        return None;
    }
    Some(dir.join(percent_decode(uri)))
}

/// `%20` → space; malformed escapes are kept as written.
fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let (Some(h), Some(l)) = (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Decodes the part after `data:`: `[mime][;base64],payload`. Returns the bytes and the MIME type.
fn decode_data_uri(rest: &str) -> Option<(Vec<u8>, String)> {
    let (meta, payload) = rest.split_once(',')?;
    let mime = meta.split(';').next().unwrap_or("").to_string();
    if meta.ends_with(";base64") {
        Some((base64_decode(payload)?, mime))
    } else {
        Some((percent_decode(payload).into_bytes(), mime))
    }
}

/// Standard base64 (padding optional, whitespace ignored).
fn base64_decode(s: &str) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(s.len() / 4 * 3);
    let mut acc = 0u32;
    let mut bits = 0;
    for c in s.bytes() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            b'=' => break,
            c if c.is_ascii_whitespace() => continue,
            _ => return None,
        };
        acc = (acc << 6) | u32::from(v);
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Some(out)
}

/// What the primitives contribute, appended in scene order.
#[derive(Default)]
struct Collected {
    positions: Vec<Vec3>,
    uvs: Vec<Option<Vec2>>,
    colors: Vec<Option<Vec3>>,
    triangles: Vec<[u32; 3]>,
    texture_image: Option<usize>,
}

/// The bytes of `accessor`, checked: no sparse storage, the expected element type, and every element
/// inside its buffer view and buffer. Returns the slice from the first element and the stride.
fn accessor_bytes<'b>(
    path: &Path,
    buffers: &'b [Vec<u8>],
    accessor: &Accessor<'_>,
    what: &str,
    allowed: &[(Dimensions, DataType)],
) -> Result<(&'b [u8], usize), FileError> {
    let i = accessor.index();
    let err = |m: String| FileError::new(path, format!("accessor {i} ({what}): {m}"));
    if accessor.sparse().is_some() {
        return Err(err("sparse accessors are not supported".into()));
    }
    if !allowed.contains(&(accessor.dimensions(), accessor.data_type())) {
        return Err(err(format!(
            "unexpected type {:?} of {:?}",
            accessor.dimensions(),
            accessor.data_type()
        )));
    }
    let view = accessor
        .view()
        .ok_or_else(|| err("has no buffer view (no data)".into()))?;
    let buffer = buffers
        .get(view.buffer().index())
        .ok_or_else(|| err("refers to a missing buffer".into()))?;
    let element = accessor.size();
    let stride = view.stride().unwrap_or(element);
    if stride < element {
        return Err(err(format!(
            "byte stride {stride} is smaller than the element size {element}"
        )));
    }
    let count = accessor.count();
    if count == 0 {
        return Err(err("count is 0".into()));
    }
    let view_end = view
        .offset()
        .checked_add(view.length())
        .filter(|&e| e <= buffer.len())
        .ok_or_else(|| err("its buffer view runs past the end of the buffer".into()))?;
    let need = stride
        .checked_mul(count - 1)
        .and_then(|n| n.checked_add(element))
        .and_then(|n| n.checked_add(accessor.offset()))
        .filter(|&n| n <= view.length())
        .ok_or_else(|| err(format!("{count} elements do not fit in the buffer view")))?;
    let start = view.offset() + accessor.offset();
    let slice = buffer
        .get(start..view_end.min(view.offset() + need))
        .ok_or_else(|| err("outside its buffer".into()))?;
    Ok((slice, stride))
}

/// Reads element `k` component `c` of a checked accessor as f32 (normalised integers scaled to 0..1).
fn component(
    slice: &[u8],
    stride: usize,
    ty: DataType,
    normalized: bool,
    k: usize,
    c: usize,
) -> f32 {
    let at = k * stride + c * ty.size();
    let b = |n: usize| slice.get(at + n).copied().unwrap_or(0);
    match ty {
        DataType::F32 => f32::from_le_bytes([b(0), b(1), b(2), b(3)]),
        DataType::U8 if normalized => f32::from(b(0)) / 255.0,
        DataType::U16 if normalized => f32::from(u16::from_le_bytes([b(0), b(1)])) / 65535.0,
        DataType::U8 => f32::from(b(0)),
        DataType::U16 => f32::from(u16::from_le_bytes([b(0), b(1)])),
        DataType::I8 => f32::from(b(0) as i8),
        DataType::I16 => f32::from(i16::from_le_bytes([b(0), b(1)])),
        DataType::U32 => u32::from_le_bytes([b(0), b(1), b(2), b(3)]) as f32,
    }
}

/// Reads index `k` of a checked scalar index accessor.
fn index(slice: &[u8], stride: usize, ty: DataType, k: usize) -> u32 {
    let at = k * stride;
    let b = |n: usize| slice.get(at + n).copied().unwrap_or(0);
    match ty {
        DataType::U8 => u32::from(b(0)),
        DataType::U16 => u32::from(u16::from_le_bytes([b(0), b(1)])),
        _ => u32::from_le_bytes([b(0), b(1), b(2), b(3)]),
    }
}

#[allow(clippy::too_many_arguments)]
fn read_primitive(
    path: &Path,
    buffers: &[Vec<u8>],
    primitive: &::gltf::Primitive<'_>,
    mesh_index: usize,
    world_from_node: Mat4,
    max_triangles: usize,
    out: &mut Collected,
    warnings: &mut Vec<String>,
) -> Result<(), FileError> {
    let name = format!("mesh {mesh_index} primitive {}", primitive.index());
    if primitive.mode() != Mode::Triangles {
        warnings.push(format!(
            "{name}: mode {:?} skipped (only triangles are read)",
            primitive.mode()
        ));
        return Ok(());
    }
    let Some(positions) = primitive.get(&::gltf::Semantic::Positions) else {
        warnings.push(format!("{name}: no POSITION attribute, skipped"));
        return Ok(());
    };
    let (pos_bytes, pos_stride) = accessor_bytes(
        path,
        buffers,
        &positions,
        "POSITION",
        &[(Dimensions::Vec3, DataType::F32)],
    )?;
    let count = positions.count();
    let base = out.positions.len();
    if base + count > u32::MAX as usize {
        return Err(FileError::new(path, format!("{name}: too many vertices")));
    }
    let triangle_count = match primitive.indices() {
        Some(indices) => indices.count() / 3,
        None => count / 3,
    };
    if out.triangles.len() + triangle_count > max_triangles {
        return Err(too_many_triangles(
            path,
            out.triangles.len() + triangle_count,
            max_triangles,
        ));
    }
    // The indices first, so a bad file fails before the vertices are copied.
    let mut local: Vec<u32> = Vec::with_capacity(triangle_count * 3);
    match primitive.indices() {
        Some(indices) => {
            let (bytes, stride) = accessor_bytes(
                path,
                buffers,
                &indices,
                "indices",
                &[
                    (Dimensions::Scalar, DataType::U8),
                    (Dimensions::Scalar, DataType::U16),
                    (Dimensions::Scalar, DataType::U32),
                ],
            )?;
            for k in 0..triangle_count * 3 {
                let i = index(bytes, stride, indices.data_type(), k);
                if i as usize >= count {
                    return Err(FileError::new(
                        path,
                        format!(
                            "{name}: index {i} at position {k} is out of range ({count} vertices)"
                        ),
                    ));
                }
                local.push(i);
            }
        }
        None => local.extend(0..(triangle_count * 3) as u32),
    }
    for k in 0..count {
        let p = Vec3::new(
            component(pos_bytes, pos_stride, DataType::F32, false, k, 0),
            component(pos_bytes, pos_stride, DataType::F32, false, k, 1),
            component(pos_bytes, pos_stride, DataType::F32, false, k, 2),
        );
        if !p.is_finite() {
            return Err(FileError::new(
                path,
                format!(
                    "{name}: vertex {k} has a non-finite coordinate {:?}",
                    p.to_array()
                ),
            ));
        }
        out.positions.push(world_from_node.transform_point3(p));
    }
    match primitive.get(&::gltf::Semantic::TexCoords(0)) {
        Some(tc) => {
            let (bytes, stride) = accessor_bytes(
                path,
                buffers,
                &tc,
                "TEXCOORD_0",
                &[
                    (Dimensions::Vec2, DataType::F32),
                    (Dimensions::Vec2, DataType::U8),
                    (Dimensions::Vec2, DataType::U16),
                ],
            )?;
            if tc.count() != count {
                return Err(FileError::new(
                    path,
                    format!(
                        "{name}: TEXCOORD_0 has {} entries but POSITION has {count}",
                        tc.count()
                    ),
                ));
            }
            for k in 0..count {
                let u = component(bytes, stride, tc.data_type(), tc.normalized(), k, 0);
                let v = component(bytes, stride, tc.data_type(), tc.normalized(), k, 1);
                // glTF puts v = 0 at the top of the image; facefit uses the OBJ convention (v up).
                out.uvs.push(Some(Vec2::new(u, 1.0 - v)));
            }
        }
        None => out.uvs.extend(std::iter::repeat_n(None, count)),
    }
    match primitive.get(&::gltf::Semantic::Colors(0)) {
        Some(colours) => {
            let (bytes, stride) = accessor_bytes(
                path,
                buffers,
                &colours,
                "COLOR_0",
                &[
                    (Dimensions::Vec3, DataType::F32),
                    (Dimensions::Vec3, DataType::U8),
                    (Dimensions::Vec3, DataType::U16),
                    (Dimensions::Vec4, DataType::F32),
                    (Dimensions::Vec4, DataType::U8),
                    (Dimensions::Vec4, DataType::U16),
                ],
            )?;
            if colours.count() != count {
                return Err(FileError::new(
                    path,
                    format!(
                        "{name}: COLOR_0 has {} entries but POSITION has {count}",
                        colours.count()
                    ),
                ));
            }
            // The spec requires integer colours to be normalised; read them so whatever the flag says.
            let ty = colours.data_type();
            for k in 0..count {
                let c = |i| component(bytes, stride, ty, true, k, i);
                let rgb = Vec3::new(c(0), c(1), c(2));
                // NaN fails the clamp's ordering: map it to black rather than keep it.
                let rgb = if rgb.is_finite() { rgb } else { Vec3::ZERO };
                out.colors.push(Some(rgb.clamp(Vec3::ZERO, Vec3::ONE)));
            }
        }
        None => out.colors.extend(std::iter::repeat_n(None, count)),
    }
    // A mirroring transform turns counter-clockwise triangles clockwise (glTF spec 3.7.4).
    let mirrored = world_from_node.determinant() < 0.0;
    for t in local.chunks_exact(3) {
        let (a, b, c) = (base as u32 + t[0], base as u32 + t[1], base as u32 + t[2]);
        out.triangles
            .push(if mirrored { [a, c, b] } else { [a, b, c] });
    }
    if out.texture_image.is_none() {
        out.texture_image = primitive
            .material()
            .pbr_metallic_roughness()
            .base_color_texture()
            .map(|info| info.texture().source().index());
    }
    Ok(())
}

/// The base-colour texture's pixels: a file beside the glTF, or bytes embedded in a buffer / data URI.
///
/// Read from the JSON rather than through `gltf::Image::source`, which panics on an image with a buffer
/// view but no MIME type, or with neither a URI nor a buffer view (both pass its validation).
fn texture_source(
    dir: &Path,
    document: &Document,
    buffers: &[Vec<u8>],
    image: usize,
    warnings: &mut Vec<String>,
) -> Option<TextureSource> {
    let json = document.as_json();
    let image_json = json.images.get(image)?;
    let mime_type = image_json.mime_type.as_ref().map(|m| m.0.clone());
    let mut fail = |why: &str| {
        warnings.push(format!("image {image}: {why}; loading without a texture"));
        None
    };
    if let Some(view) = &image_json.buffer_view {
        let Some(view) = json.buffer_views.get(view.value()) else {
            return fail("its buffer view does not exist");
        };
        let start = view.byte_offset.map_or(0, |o| o.0 as usize);
        let bytes = buffers
            .get(view.buffer.value())
            .and_then(|b| b.get(start..start.checked_add(view.byte_length.0 as usize)?));
        let Some(bytes) = bytes else {
            return fail("its buffer view is outside the buffer");
        };
        return Some(TextureSource::Embedded {
            bytes: bytes.to_vec(),
            mime: mime_type.unwrap_or_else(|| "application/octet-stream".into()),
        });
    }
    let Some(uri) = &image_json.uri else {
        return fail("it has neither a URI nor a buffer view");
    };
    if let Some(rest) = uri.strip_prefix("data:") {
        return match decode_data_uri(rest) {
            Some((bytes, mime)) => Some(TextureSource::Embedded {
                bytes,
                mime: mime_type.unwrap_or(mime),
            }),
            None => fail("malformed data URI"),
        };
    }
    match resolve_uri(dir, uri) {
        Some(file) if file.is_file() => Some(TextureSource::File(file)),
        Some(file) => {
            warnings.push(format!("texture file missing: {}", file.display()));
            None
        }
        None => fail(&format!("unsupported URI {uri:?}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_and_percent_decoding() {
        assert_eq!(base64_decode("aGVsbG8=").unwrap(), b"hello");
        assert_eq!(base64_decode("aGVsbG8").unwrap(), b"hello");
        assert!(base64_decode("a*b").is_none());
        assert_eq!(percent_decode("my%20file.bin"), "my file.bin");
        assert_eq!(percent_decode("bad%zz%"), "bad%zz%");
        assert_eq!(percent_decode("%FF"), "\u{FFFD}");
    }
}
