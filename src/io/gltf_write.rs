//! Writing binary glTF 2.0 (`.glb`): plain data in (meshes with morph targets, materials, images as
//! encoded bytes, a node tree, animations), one GLB out, written through `write_atomic`.
//!
//! Conventions of the data handed in, and what the writer does with them:
//! - Positions, deltas and translations are written as given: the caller converts to metres, which
//!   glTF requires (spec §3.4).
//! - UVs follow facefit's OBJ convention (v up); the writer flips them to glTF's (v down, origin at
//!   the image's top-left), so `io::gltf` reads back what was written.
//! - Normals are normalised on the way out, because the validator rejects non-unit normals; a zero
//!   normal (a vertex no triangle uses) is written as +Z.
//! - Every POSITION accessor, morph-target deltas included, carries `min` / `max` (spec §3.6.2.1
//!   requires them, and engines use them for bounds).
//! - Morph target names go into `mesh.extras.targetNames`, the convention Blender and three.js read.
//!
//! One buffer (the GLB BIN chunk), one buffer view per accessor or image, each aligned to 4 bytes.

use std::path::Path;

use glam::{Quat, Vec2, Vec3};
use serde_json::{json, Map, Value};

use crate::geom::TriMesh;

use super::atomic::write_atomic_bytes;
use super::FileError;

/// GLB header magic "glTF" and chunk types "JSON" / "BIN\0" (little-endian).
const GLB_MAGIC: u32 = 0x4654_6C67;
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;
/// glTF enums: component types, buffer view targets, primitive mode, sampler filters and wrapping.
const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const TRIANGLES: u32 = 4;
const LINEAR: u32 = 9729;
const LINEAR_MIPMAP_LINEAR: u32 = 9987;
const CLAMP_TO_EDGE: u32 = 33071;

/// One morph target of a mesh: per-vertex displacements from the base mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MorphTarget {
    /// The target's name (written to `mesh.extras.targetNames`).
    pub name: String,
    /// Position deltas, one per base vertex, in the file's units (metres).
    pub position_deltas: Vec<Vec3>,
    /// Normal deltas, one per base vertex (posed unit normal minus base unit normal), if given.
    pub normal_deltas: Option<Vec<Vec3>>,
}

/// A mesh of one triangle primitive.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GltfMesh {
    /// The mesh's name.
    pub name: String,
    /// Geometry in the file's units; `uvs` (OBJ convention), `normals` and `colors` (linear RGB in
    /// [0, 1], written as COLOR_0) are written when present; `source_vertex` is ignored.
    pub mesh: TriMesh,
    /// Index into `GltfDocument::materials`.
    pub material: Option<usize>,
    /// Morph targets, all with one delta per vertex.
    pub targets: Vec<MorphTarget>,
    /// Extra JSON members merged into `mesh.extras` beside `targetNames`.
    pub extras: Map<String, Value>,
}

/// A metallic-roughness material.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfMaterial {
    /// The material's name.
    pub name: String,
    /// Linear RGBA base colour factor (multiplies the texture and COLOR_0).
    pub base_color: [f32; 4],
    /// Index into `GltfDocument::images` of the base-colour texture.
    pub base_color_image: Option<usize>,
    /// Metalness in [0, 1].
    pub metallic: f32,
    /// Perceptual roughness in [0, 1].
    pub roughness: f32,
}

/// An encoded image embedded in the BIN chunk.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GltfImage {
    /// The image's name.
    pub name: String,
    /// `image/png` or `image/jpeg` (the two glTF core allows).
    pub mime: String,
    /// The encoded file bytes.
    pub bytes: Vec<u8>,
}

/// A node of the scene tree.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfNode {
    /// The node's name.
    pub name: String,
    /// Index into `GltfDocument::meshes`.
    pub mesh: Option<usize>,
    /// Translation relative to the parent, file units.
    pub translation: Vec3,
    /// Rotation relative to the parent (unit quaternion).
    pub rotation: Quat,
    /// Child node indices.
    pub children: Vec<usize>,
    /// `node.extras`, when not empty.
    pub extras: Map<String, Value>,
}

impl GltfNode {
    /// A node at the parent's origin with no mesh and no children.
    pub fn named(name: &str) -> Self {
        Self {
            name: name.to_string(),
            mesh: None,
            translation: Vec3::ZERO,
            rotation: Quat::IDENTITY,
            children: Vec::new(),
            extras: Map::new(),
        }
    }
}

/// What one animation channel drives, with one value (or one set of weights) per key time.
#[derive(Clone, Debug, PartialEq)]
pub enum ChannelValues {
    /// Morph target weights of the node's mesh: `times.len() × targets` values, key by key.
    Weights(Vec<f32>),
    /// The node's rotation, one unit quaternion per key.
    Rotation(Vec<Quat>),
}

/// One animated property of one node, linearly interpolated between keys.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfChannel {
    /// Index of the driven node.
    pub node: usize,
    /// The key values.
    pub values: ChannelValues,
}

/// An animation clip: key times shared by its channels.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfAnimation {
    /// The clip's name.
    pub name: String,
    /// Key times in seconds, strictly increasing.
    pub times: Vec<f32>,
    /// The channels.
    pub channels: Vec<GltfChannel>,
}

/// Everything one GLB holds.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GltfDocument {
    /// All nodes; `roots` says which are the scene's top level.
    pub nodes: Vec<GltfNode>,
    /// The scene's root nodes.
    pub roots: Vec<usize>,
    /// Meshes.
    pub meshes: Vec<GltfMesh>,
    /// Materials.
    pub materials: Vec<GltfMaterial>,
    /// Images (each becomes one texture).
    pub images: Vec<GltfImage>,
    /// Animation clips.
    pub animations: Vec<GltfAnimation>,
    /// `asset.extras`, when not empty (e.g. the source model's units).
    pub asset_extras: Map<String, Value>,
}

/// What makes a document unwritable.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("cannot write glTF: {0}")]
pub struct GltfWriteError(pub String);

fn invalid(message: impl Into<String>) -> GltfWriteError {
    GltfWriteError(message.into())
}

/// Writes `document` to `path` as GLB, atomically.
pub fn write_glb(path: &Path, document: &GltfDocument) -> Result<(), FileError> {
    let bytes = glb_bytes(document).map_err(|e| FileError::new(path, e.to_string()))?;
    write_atomic_bytes(path, &bytes).map_err(|e| FileError::new(path, format!("cannot write: {e}")))
}

/// The GLB bytes of `document`, after checking every index and length in it.
pub fn glb_bytes(document: &GltfDocument) -> Result<Vec<u8>, GltfWriteError> {
    check(document)?;
    let mut bin = Bin::default();
    let meshes: Vec<Value> = document
        .meshes
        .iter()
        .map(|m| mesh_json(&mut bin, m))
        .collect::<Result<_, _>>()?;
    let images: Vec<Value> = document
        .images
        .iter()
        .map(|image| {
            let view = bin.view(&image.bytes, None);
            json!({"name": image.name, "mimeType": image.mime, "bufferView": view})
        })
        .collect();
    let animations: Vec<Value> = document
        .animations
        .iter()
        .map(|a| animation_json(&mut bin, a))
        .collect();
    let mut root = Map::new();
    let mut asset =
        json!({"version": "2.0", "generator": concat!("facefit ", env!("CARGO_PKG_VERSION"))});
    if !document.asset_extras.is_empty() {
        asset["extras"] = Value::Object(document.asset_extras.clone());
    }
    root.insert("asset".into(), asset);
    root.insert("scene".into(), json!(0));
    root.insert("scenes".into(), json!([{"nodes": document.roots}]));
    root.insert(
        "nodes".into(),
        Value::Array(document.nodes.iter().map(node_json).collect()),
    );
    put_array(&mut root, "meshes", meshes);
    put_array(
        &mut root,
        "materials",
        document.materials.iter().map(material_json).collect(),
    );
    if !images.is_empty() {
        root.insert(
            "textures".into(),
            Value::Array(
                (0..images.len())
                    .map(|i| json!({"sampler": 0, "source": i}))
                    .collect(),
            ),
        );
        root.insert(
            "samplers".into(),
            json!([{"magFilter": LINEAR, "minFilter": LINEAR_MIPMAP_LINEAR,
                    "wrapS": CLAMP_TO_EDGE, "wrapT": CLAMP_TO_EDGE}]),
        );
    }
    put_array(&mut root, "images", images);
    put_array(&mut root, "animations", animations);
    put_array(&mut root, "accessors", std::mem::take(&mut bin.accessors));
    put_array(&mut root, "bufferViews", std::mem::take(&mut bin.views));
    if !bin.data.is_empty() {
        root.insert("buffers".into(), json!([{"byteLength": bin.data.len()}]));
    }
    let json_text = serde_json::to_vec(&Value::Object(root))
        .map_err(|e| invalid(format!("cannot serialise the JSON chunk: {e}")))?;
    assemble(json_text, bin.data)
}

fn put_array(root: &mut Map<String, Value>, key: &str, items: Vec<Value>) {
    if !items.is_empty() {
        root.insert(key.into(), Value::Array(items));
    }
}

/// The GLB container (spec §4.4): 12-byte header, JSON chunk padded with spaces, BIN chunk padded
/// with zeros, both to 4 bytes.
fn assemble(mut json_text: Vec<u8>, mut bin: Vec<u8>) -> Result<Vec<u8>, GltfWriteError> {
    while !json_text.len().is_multiple_of(4) {
        json_text.push(b' ');
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json_text.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
    let total = u32::try_from(total)
        .map_err(|_| invalid(format!("{total} bytes is over the GLB limit of 4 GiB")))?;
    let mut out = Vec::with_capacity(total as usize);
    for word in [GLB_MAGIC, 2, total, json_text.len() as u32, CHUNK_JSON] {
        out.extend_from_slice(&word.to_le_bytes());
    }
    out.extend_from_slice(&json_text);
    if !bin.is_empty() {
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(&CHUNK_BIN.to_le_bytes());
        out.extend_from_slice(&bin);
    }
    Ok(out)
}

/// Every index in range, every per-vertex array the right length, every number finite, so the
/// writer never produces a file the validator rejects for the caller's mistake.
fn check(d: &GltfDocument) -> Result<(), GltfWriteError> {
    let mut parent = vec![None; d.nodes.len()];
    for (i, node) in d.nodes.iter().enumerate() {
        if let Some(m) = node.mesh {
            if m >= d.meshes.len() {
                return Err(invalid(format!(
                    "node `{}` refers to mesh {m}, but there are {}",
                    node.name,
                    d.meshes.len()
                )));
            }
        }
        if !(node.translation.is_finite() && node.rotation.is_finite())
            || (node.rotation.length() - 1.0).abs() > 1e-4
        {
            return Err(invalid(format!(
                "node `{}` has a non-finite translation or a rotation that is not a unit quaternion",
                node.name
            )));
        }
        for &c in &node.children {
            let slot = parent.get_mut(c).ok_or_else(|| {
                invalid(format!(
                    "node `{}` has child {c}, but there are {} nodes",
                    node.name,
                    d.nodes.len()
                ))
            })?;
            if slot.is_some() || c == i {
                return Err(invalid(format!(
                    "node {c} has more than one parent (glTF nodes form a tree)"
                )));
            }
            *slot = Some(i);
        }
    }
    for &r in &d.roots {
        if r >= d.nodes.len() || parent[r].is_some() {
            return Err(invalid(format!(
                "scene root {r} is not a node without a parent"
            )));
        }
    }
    // A cycle has no root above it: walk up from every node.
    for start in 0..d.nodes.len() {
        let (mut at, mut steps) = (start, 0);
        while let Some(p) = parent[at] {
            at = p;
            steps += 1;
            if steps > d.nodes.len() {
                return Err(invalid("the node hierarchy has a cycle"));
            }
        }
    }
    for m in &d.meshes {
        check_mesh(m, d)?;
    }
    for image in &d.images {
        if image.mime != "image/png" && image.mime != "image/jpeg" {
            return Err(invalid(format!(
                "image `{}` is {}; glTF embeds image/png or image/jpeg",
                image.name, image.mime
            )));
        }
    }
    for material in &d.materials {
        if let Some(i) = material.base_color_image {
            if i >= d.images.len() {
                return Err(invalid(format!(
                    "material `{}` refers to image {i}, but there are {}",
                    material.name,
                    d.images.len()
                )));
            }
        }
    }
    for a in &d.animations {
        check_animation(a, d)?;
    }
    Ok(())
}

fn check_mesh(m: &GltfMesh, d: &GltfDocument) -> Result<(), GltfWriteError> {
    let n = m.mesh.vertex_count();
    m.mesh
        .validate()
        .map_err(|e| invalid(format!("mesh `{}`: {e}", m.name)))?;
    if let Some(mat) = m.material {
        if mat >= d.materials.len() {
            return Err(invalid(format!(
                "mesh `{}` refers to material {mat}, but there are {}",
                m.name,
                d.materials.len()
            )));
        }
    }
    for a in [&m.mesh.normals, &m.mesh.colors].into_iter().flatten() {
        if a.iter().any(|v| !v.is_finite()) {
            return Err(invalid(format!(
                "mesh `{}`: a normal or colour is not finite",
                m.name
            )));
        }
    }
    if m.mesh.uvs.iter().flatten().any(|uv| !uv.is_finite()) {
        return Err(invalid(format!("mesh `{}`: a UV is not finite", m.name)));
    }
    for t in &m.targets {
        let lengths_ok =
            t.position_deltas.len() == n && t.normal_deltas.as_ref().is_none_or(|d| d.len() == n);
        if !lengths_ok {
            return Err(invalid(format!(
                "mesh `{}` morph target `{}` has {} deltas for {n} vertices",
                m.name,
                t.name,
                t.position_deltas.len()
            )));
        }
        let finite = t.position_deltas.iter().all(|v| v.is_finite())
            && t.normal_deltas.iter().flatten().all(|v| v.is_finite());
        if !finite {
            return Err(invalid(format!(
                "mesh `{}` morph target `{}` has a non-finite delta",
                m.name, t.name
            )));
        }
    }
    let with_normals = m
        .targets
        .iter()
        .filter(|t| t.normal_deltas.is_some())
        .count();
    if with_normals != 0 && with_normals != m.targets.len() {
        return Err(invalid(format!(
            "mesh `{}`: either every morph target has normal deltas or none has",
            m.name
        )));
    }
    Ok(())
}

fn check_animation(a: &GltfAnimation, d: &GltfDocument) -> Result<(), GltfWriteError> {
    let keys = a.times.len();
    if keys == 0 {
        return Err(invalid(format!("animation `{}` has no keys", a.name)));
    }
    if a.times.iter().any(|t| !t.is_finite() || *t < 0.0)
        || a.times.windows(2).any(|w| w[1] <= w[0])
    {
        return Err(invalid(format!(
            "animation `{}`: key times must be finite, non-negative and strictly increasing",
            a.name
        )));
    }
    for c in &a.channels {
        let node = d.nodes.get(c.node).ok_or_else(|| {
            invalid(format!(
                "animation `{}` drives node {}, but there are {}",
                a.name,
                c.node,
                d.nodes.len()
            ))
        })?;
        match &c.values {
            ChannelValues::Weights(w) => {
                let targets = node
                    .mesh
                    .map_or(0, |m| d.meshes.get(m).map_or(0, |m| m.targets.len()));
                if targets == 0 || w.len() != keys * targets {
                    return Err(invalid(format!(
                        "animation `{}`: node `{}` has {targets} morph targets, so its weights \
                         channel needs {} values, not {}",
                        a.name,
                        node.name,
                        keys * targets,
                        w.len()
                    )));
                }
                if w.iter().any(|v| !v.is_finite()) {
                    return Err(invalid(format!(
                        "animation `{}`: a weight is not finite",
                        a.name
                    )));
                }
            }
            ChannelValues::Rotation(q) => {
                if q.len() != keys
                    || q.iter()
                        .any(|q| !q.is_finite() || (q.length() - 1.0).abs() > 1e-4)
                {
                    return Err(invalid(format!(
                        "animation `{}`: node `{}` needs {keys} unit quaternions",
                        a.name, node.name
                    )));
                }
            }
        }
    }
    Ok(())
}

/// The BIN chunk under construction, with the buffer views and accessors that point into it.
#[derive(Default)]
struct Bin {
    data: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Bin {
    /// Appends `bytes` as a new buffer view (4-byte aligned); returns its index.
    fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        while !self.data.len().is_multiple_of(4) {
            self.data.push(0);
        }
        let mut view =
            json!({"buffer": 0, "byteOffset": self.data.len(), "byteLength": bytes.len()});
        if let Some(t) = target {
            view["target"] = json!(t);
        }
        self.data.extend_from_slice(bytes);
        self.views.push(view);
        self.views.len() - 1
    }

    /// A float accessor of `components`-wide elements; `bounds` adds per-component min / max.
    fn floats(
        &mut self,
        values: &[f32],
        components: usize,
        target: Option<u32>,
        bounds: bool,
    ) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes, target);
        let kind = match components {
            1 => "SCALAR",
            2 => "VEC2",
            3 => "VEC3",
            _ => "VEC4",
        };
        let mut accessor = json!({"bufferView": view, "componentType": FLOAT,
                                  "count": values.len() / components, "type": kind});
        if bounds {
            let mut min = vec![f32::INFINITY; components];
            let mut max = vec![f32::NEG_INFINITY; components];
            for chunk in values.chunks_exact(components) {
                for (c, &v) in chunk.iter().enumerate() {
                    min[c] = min[c].min(v);
                    max[c] = max[c].max(v);
                }
            }
            accessor["min"] = json!(min);
            accessor["max"] = json!(max);
        }
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }

    fn vec3s(&mut self, values: &[Vec3], bounds: bool) -> usize {
        let flat: Vec<f32> = values.iter().flat_map(|v| v.to_array()).collect();
        self.floats(&flat, 3, Some(ARRAY_BUFFER), bounds)
    }

    fn indices(&mut self, triangles: &[[u32; 3]]) -> usize {
        let bytes: Vec<u8> = triangles
            .iter()
            .flatten()
            .flat_map(|i| i.to_le_bytes())
            .collect();
        let view = self.view(&bytes, Some(ELEMENT_ARRAY_BUFFER));
        self.accessors
            .push(json!({"bufferView": view, "componentType": UNSIGNED_INT,
                                   "count": triangles.len() * 3, "type": "SCALAR"}));
        self.accessors.len() - 1
    }
}

fn unit_normal(n: Vec3) -> Vec3 {
    n.try_normalize().unwrap_or(Vec3::Z)
}

fn mesh_json(bin: &mut Bin, m: &GltfMesh) -> Result<Value, GltfWriteError> {
    let mesh = &m.mesh;
    let mut attributes = Map::new();
    attributes.insert("POSITION".into(), json!(bin.vec3s(&mesh.positions, true)));
    if let Some(normals) = &mesh.normals {
        let unit: Vec<Vec3> = normals.iter().map(|&n| unit_normal(n)).collect();
        attributes.insert("NORMAL".into(), json!(bin.vec3s(&unit, false)));
    }
    if let Some(uvs) = &mesh.uvs {
        // OBJ's v is up, glTF's is down.
        let flat: Vec<f32> = uvs
            .iter()
            .flat_map(|uv: &Vec2| [uv.x, 1.0 - uv.y])
            .collect();
        let a = bin.floats(&flat, 2, Some(ARRAY_BUFFER), false);
        attributes.insert("TEXCOORD_0".into(), json!(a));
    }
    if let Some(colors) = &mesh.colors {
        let clamped: Vec<Vec3> = colors
            .iter()
            .map(|c| c.clamp(Vec3::ZERO, Vec3::ONE))
            .collect();
        attributes.insert("COLOR_0".into(), json!(bin.vec3s(&clamped, false)));
    }
    let mut primitive = json!({"attributes": attributes, "indices": bin.indices(&mesh.triangles),
                               "mode": TRIANGLES});
    if let Some(material) = m.material {
        primitive["material"] = json!(material);
    }
    let mut out = json!({"name": m.name});
    if !m.targets.is_empty() {
        let targets: Vec<Value> = m
            .targets
            .iter()
            .map(|t| {
                let mut target = json!({"POSITION": bin.vec3s(&t.position_deltas, true)});
                if let Some(nd) = &t.normal_deltas {
                    target["NORMAL"] = json!(bin.vec3s(nd, false));
                }
                target
            })
            .collect();
        primitive["targets"] = Value::Array(targets);
        out["weights"] = json!(vec![0.0f32; m.targets.len()]);
    }
    out["primitives"] = json!([primitive]);
    let mut extras = m.extras.clone();
    if !m.targets.is_empty() {
        let names: Vec<&str> = m.targets.iter().map(|t| t.name.as_str()).collect();
        extras.insert("targetNames".into(), json!(names));
    }
    if !extras.is_empty() {
        out["extras"] = Value::Object(extras);
    }
    Ok(out)
}

fn material_json(m: &GltfMaterial) -> Value {
    let mut pbr = json!({"baseColorFactor": m.base_color, "metallicFactor": m.metallic,
                         "roughnessFactor": m.roughness});
    if let Some(image) = m.base_color_image {
        pbr["baseColorTexture"] = json!({"index": image});
    }
    json!({"name": m.name, "pbrMetallicRoughness": pbr})
}

fn node_json(n: &GltfNode) -> Value {
    let mut out = json!({"name": n.name});
    if let Some(mesh) = n.mesh {
        out["mesh"] = json!(mesh);
    }
    if n.translation != Vec3::ZERO {
        out["translation"] = json!(n.translation.to_array());
    }
    if n.rotation != Quat::IDENTITY {
        out["rotation"] = json!(n.rotation.normalize().to_array());
    }
    if !n.children.is_empty() {
        out["children"] = json!(n.children);
    }
    if !n.extras.is_empty() {
        out["extras"] = Value::Object(n.extras.clone());
    }
    out
}

fn animation_json(bin: &mut Bin, a: &GltfAnimation) -> Value {
    let input = bin.floats(&a.times, 1, None, true);
    let mut samplers = Vec::new();
    let mut channels = Vec::new();
    for (s, c) in a.channels.iter().enumerate() {
        let (output, path) = match &c.values {
            ChannelValues::Weights(w) => (bin.floats(w, 1, None, false), "weights"),
            ChannelValues::Rotation(q) => {
                let flat: Vec<f32> = q.iter().flat_map(|q| q.normalize().to_array()).collect();
                (bin.floats(&flat, 4, None, false), "rotation")
            }
        };
        samplers.push(json!({"input": input, "output": output, "interpolation": "LINEAR"}));
        channels.push(json!({"sampler": s, "target": {"node": c.node, "path": path}}));
    }
    json!({"name": a.name, "samplers": samplers, "channels": channels})
}

#[cfg(test)]
mod tests {
    use super::*;

    fn triangle_doc() -> GltfDocument {
        let mut mesh = TriMesh::new(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![[0, 1, 2]]);
        mesh.uvs = Some(vec![Vec2::ZERO, Vec2::X, Vec2::Y]);
        mesh.normals = Some(vec![Vec3::Z * 2.0, Vec3::Z, Vec3::ZERO]);
        let mut node = GltfNode::named("tri");
        node.mesh = Some(0);
        GltfDocument {
            nodes: vec![node],
            roots: vec![0],
            meshes: vec![GltfMesh {
                name: "tri".into(),
                mesh,
                targets: vec![MorphTarget {
                    name: "lift".into(),
                    position_deltas: vec![Vec3::ZERO, Vec3::ZERO, Vec3::new(0.0, 0.0, 0.5)],
                    normal_deltas: None,
                }],
                ..Default::default()
            }],
            ..Default::default()
        }
    }

    fn json_of(glb: &[u8]) -> Value {
        let len = u32::from_le_bytes([glb[12], glb[13], glb[14], glb[15]]) as usize;
        serde_json::from_slice(&glb[20..20 + len]).unwrap()
    }

    #[test]
    fn the_container_is_aligned_and_its_lengths_add_up() {
        let glb = glb_bytes(&triangle_doc()).unwrap();
        assert_eq!(&glb[0..4], b"glTF");
        let total = u32::from_le_bytes([glb[8], glb[9], glb[10], glb[11]]) as usize;
        assert_eq!(total, glb.len());
        assert_eq!(glb.len() % 4, 0);
        let json_len = u32::from_le_bytes([glb[12], glb[13], glb[14], glb[15]]) as usize;
        assert_eq!(json_len % 4, 0);
        let bin_at = 20 + json_len;
        let bin_len = u32::from_le_bytes(glb[bin_at..bin_at + 4].try_into().unwrap()) as usize;
        assert_eq!(bin_at + 8 + bin_len, glb.len());
        let json = json_of(&glb);
        assert_eq!(
            json["buffers"][0]["byteLength"].as_u64().unwrap() as usize,
            bin_len
        );
    }

    #[test]
    fn target_positions_carry_bounds_and_names_and_uvs_flip() {
        let doc = triangle_doc();
        let glb = glb_bytes(&doc).unwrap();
        let json = json_of(&glb);
        let prim = &json["meshes"][0]["primitives"][0];
        let t = prim["targets"][0]["POSITION"].as_u64().unwrap() as usize;
        assert_eq!(json["accessors"][t]["max"], json!([0.0, 0.0, 0.5]));
        assert_eq!(json["meshes"][0]["extras"]["targetNames"], json!(["lift"]));
        // Read back through the project's own loader: v is flipped twice, so it is unchanged.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("tri.glb");
        write_glb(&path, &doc).unwrap();
        let loaded = crate::io::load_mesh(&path).unwrap();
        assert_eq!(loaded.mesh.positions, doc.meshes[0].mesh.positions);
        assert_eq!(loaded.mesh.uvs, doc.meshes[0].mesh.uvs);
    }

    #[test]
    fn normals_are_written_unit_length() {
        let glb = glb_bytes(&triangle_doc()).unwrap();
        let json = json_of(&glb);
        let a = json["meshes"][0]["primitives"][0]["attributes"]["NORMAL"]
            .as_u64()
            .unwrap() as usize;
        let view = json["accessors"][a]["bufferView"].as_u64().unwrap() as usize;
        let offset = json["bufferViews"][view]["byteOffset"].as_u64().unwrap() as usize;
        let json_len = u32::from_le_bytes([glb[12], glb[13], glb[14], glb[15]]) as usize;
        let bin = &glb[20 + json_len + 8..];
        for k in 0..3 {
            let f = |c: usize| {
                let at = offset + (k * 3 + c) * 4;
                f32::from_le_bytes(bin[at..at + 4].try_into().unwrap())
            };
            let n = Vec3::new(f(0), f(1), f(2));
            assert!((n.length() - 1.0).abs() < 1e-6, "normal {k}: {n}");
        }
    }

    #[test]
    fn bad_documents_are_refused_with_a_reason() {
        let mut doc = triangle_doc();
        doc.meshes[0].targets[0].position_deltas.pop();
        let e = glb_bytes(&doc).unwrap_err().to_string();
        assert!(e.contains("2 deltas for 3 vertices"), "{e}");

        let mut doc = triangle_doc();
        doc.nodes[0].children = vec![0];
        assert!(glb_bytes(&doc).unwrap_err().to_string().contains("parent"));

        let mut doc = triangle_doc();
        doc.animations.push(GltfAnimation {
            name: "a".into(),
            times: vec![0.0, 1.0],
            channels: vec![GltfChannel {
                node: 0,
                values: ChannelValues::Weights(vec![0.0]),
            }],
        });
        let e = glb_bytes(&doc).unwrap_err().to_string();
        assert!(e.contains("needs 2 values, not 1"), "{e}");
    }
}
