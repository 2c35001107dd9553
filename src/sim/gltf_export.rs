//! The glTF 2.0 export of a model (`facefit export`, File > Export in the editor): the muscle system
//! baked into morph targets at equilibrium, and an animation script as a clip.
//!
//! The GLB's scene, in metres (the model's units times `rig.mm_per_unit / 1000`):
//! ```text
//! face
//! ├── skin          mesh: positions, normals, UVs, albedo texture; one morph target per shape
//! ├── eyes          mesh: COLOR_0 (sclera, iris, pupil)
//! ├── teeth_upper   mesh
//! └── jaw           at the temporomandibular pivot; rotating it about extras.hinge_axis opens the mouth
//!     └── teeth_lower   mesh, offset by −pivot so it sits where it was
//! ```
//! Morph target names are in `skin`'s `mesh.extras.targetNames`; `mesh.extras.targetJawDeg` gives
//! the jaw opening each target was baked with, so an engine can turn `jaw` with the target's weight
//! (the skin in a target already follows the jaw; the lower teeth follow only the `jaw` node). With
//! ARKit's targets, which engines play by name alone, `teeth_lower` carries the same targets, each
//! turning the teeth as that shape turns the jaw.
//! A script's clip plays through the target weights and the jaw's rotation, keyed at the script's
//! keyframes and linearly interpolated between them, as the script itself is.

use std::path::Path;

use anyhow::{bail, Context as _};
use glam::{Quat, Vec3};
use serde_json::{json, Map};

use crate::io::gltf_write::{
    write_glb, ChannelValues, GltfAnimation, GltfChannel, GltfDocument, GltfImage, GltfMaterial,
    GltfMesh, GltfNode, MorphTarget,
};
use crate::model::FaceModel;
use crate::sim::bake::{bake_with_progress, Baked, ShapeSet, EYELIDS_CLOSED, JAW_OPEN};
use crate::sim::expression::{by_name, EXPRESSION_NAMES};
use crate::sim::script::Keyframe;
use crate::sim::{Animator, Script};

/// What `export_glb` wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct GlbSummary {
    /// Skin vertices.
    pub skin_vertices: usize,
    /// Morph targets baked on the skin.
    pub targets: usize,
    /// Shapes whose equilibrium solve stopped before converging (their names).
    pub unconverged: Vec<String>,
}

/// Bakes `set` on `model` and writes the GLB to `out`, with `texture` as the skin's albedo and the
/// clip of `script` (its name, the script). `on_shape(total)` is called once per shape baked.
pub fn export_glb(
    out: &Path,
    model: &FaceModel,
    set: ShapeSet,
    texture: Option<GltfImage>,
    script: Option<(&str, &Script)>,
    on_shape: &(dyn Fn(usize) + Sync),
) -> anyhow::Result<GlbSummary> {
    if let Some((_, script)) = script {
        check_script(model, set, script)?;
    }
    let baked = bake_with_progress(model, set, on_shape)?;
    let mut unconverged = Vec::new();
    for s in baked.shapes.iter().filter(|s| !s.report.converged) {
        log::warn!(
            "{}: the equilibrium solve stopped before converging (last step {} model units)",
            s.name,
            s.report.last_step
        );
        unconverged.push(s.name.clone());
    }
    let document = glb_document(model, set, &baked, texture, script)?;
    write_glb(out, &document)?;
    Ok(GlbSummary {
        skin_vertices: model.skin.vertex_count(),
        targets: baked.shapes.len(),
        unconverged,
    })
}

/// An in-memory image as an embeddable PNG (the editor's scan texture).
pub fn png_image(image: &image::RgbaImage) -> anyhow::Result<GltfImage> {
    let mut png = Vec::new();
    image
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .context("cannot encode the texture as PNG")?;
    Ok(GltfImage {
        name: "albedo".into(),
        mime: "image/png".into(),
        bytes: png,
    })
}

/// The model's texture file as an embeddable image: PNG and JPEG files as they are, anything else the
/// image loader reads re-encoded as PNG.
pub fn texture_image(model: &FaceModel) -> anyhow::Result<Option<GltfImage>> {
    let Some(path) = &model.texture else {
        return Ok(None);
    };
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    // Decoding first makes a corrupt texture an error here, not a broken file in an engine.
    let decoded = crate::io::image::load_image(path)?;
    let (mime, bytes) = if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        ("image/png", bytes)
    } else if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
        ("image/jpeg", bytes)
    } else {
        let mut png = Vec::new();
        decoded
            .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
            .with_context(|| format!("cannot re-encode {} as PNG", path.display()))?;
        ("image/png", png)
    };
    Ok(Some(GltfImage {
        name: "albedo".into(),
        mime: mime.into(),
        bytes,
    }))
}

/// Metres per model unit.
fn metres_per_unit(model: &FaceModel) -> anyhow::Result<f32> {
    let mm = model.rig.mm_per_unit;
    if !(mm.is_finite() && mm > 0.0) {
        bail!("rig.json: mm_per_unit is {mm}; it must be a positive number to convert to metres");
    }
    Ok(mm / 1000.0)
}

/// The whole GLB: the scene tree of the module doc, the skin's morph targets from `baked` (of `set`),
/// and the clip of `script`.
pub fn glb_document(
    model: &FaceModel,
    set: ShapeSet,
    baked: &Baked,
    texture: Option<GltfImage>,
    script: Option<(&str, &Script)>,
) -> anyhow::Result<GltfDocument> {
    let s = metres_per_unit(model)?;
    let scaled = |mesh: &crate::geom::TriMesh| {
        let mut m = mesh.clone();
        m.map_positions(|p| p * s);
        m.source_vertex = None;
        m
    };
    let mut skin = scaled(&model.skin);
    skin.normals = Some(skin.compute_vertex_normals());
    let base_normals = skin.normals.clone().unwrap_or_default();
    let mut shape_mesh = model.skin.clone();
    let targets: Vec<MorphTarget> = baked
        .shapes
        .iter()
        .map(|shape| {
            shape_mesh.positions.clone_from(&shape.skin);
            let posed_normals = shape_mesh.compute_vertex_normals();
            MorphTarget {
                name: shape.name.clone(),
                position_deltas: shape
                    .skin
                    .iter()
                    .zip(&baked.neutral)
                    .map(|(p, n)| (*p - *n) * s)
                    .collect(),
                normal_deltas: Some(
                    posed_normals
                        .iter()
                        .zip(&base_normals)
                        .map(|(p, b)| p.normalize_or_zero() - b.normalize_or_zero())
                        .collect(),
                ),
            }
        })
        .collect();
    let mut skin_extras = Map::new();
    let jaw_degs: Vec<f32> = baked.shapes.iter().map(|b| b.controls.jaw_deg).collect();
    skin_extras.insert("targetJawDeg".into(), json!(jaw_degs));

    let has_texture = texture.is_some();
    let materials = vec![
        GltfMaterial {
            name: "skin".into(),
            base_color: [1.0, 1.0, 1.0, 1.0],
            base_color_image: has_texture.then_some(0),
            metallic: 0.0,
            roughness: 0.6,
        },
        GltfMaterial {
            name: "eyes".into(),
            base_color: [1.0, 1.0, 1.0, 1.0],
            base_color_image: None,
            metallic: 0.0,
            roughness: 0.15,
        },
        GltfMaterial {
            name: "teeth".into(),
            base_color: [0.9, 0.87, 0.78, 1.0],
            base_color_image: None,
            metallic: 0.0,
            roughness: 0.35,
        },
    ];
    let mut eyes = scaled(&model.eyes);
    eyes.normals = Some(eyes.compute_vertex_normals());
    let with_normals = |mesh: &crate::geom::TriMesh| {
        let mut m = scaled(mesh);
        m.normals = Some(m.compute_vertex_normals());
        m
    };
    let meshes = vec![
        GltfMesh {
            name: "skin".into(),
            mesh: skin,
            material: Some(0),
            targets,
            extras: skin_extras,
        },
        GltfMesh {
            name: "eyes".into(),
            mesh: eyes,
            material: Some(1),
            ..Default::default()
        },
        GltfMesh {
            name: "teeth_upper".into(),
            mesh: with_normals(&model.teeth_upper),
            material: Some(2),
            ..Default::default()
        },
        GltfMesh {
            name: "teeth_lower".into(),
            targets: if set == ShapeSet::Arkit {
                teeth_following_the_jaw(model, baked, s)?
            } else {
                Vec::new()
            },
            mesh: with_normals(&model.teeth_lower),
            material: Some(2),
            ..Default::default()
        },
    ];

    let pivot = Vec3::from_array(model.rig.jaw.pivot) * s;
    let axis = Vec3::from_array(model.rig.jaw.axis)
        .try_normalize()
        .context("rig.json: jaw.axis is zero or not finite")?;
    let max_open_deg = model.rig.jaw.max_open_deg;
    let mesh_node = |name: &str, mesh: usize| GltfNode {
        mesh: Some(mesh),
        ..GltfNode::named(name)
    };
    let mut face = GltfNode::named("face");
    face.children = vec![1, 2, 3, 4];
    let mut jaw = GltfNode::named("jaw");
    jaw.translation = pivot;
    jaw.children = vec![5];
    jaw.extras
        .insert("hinge_axis".into(), json!(axis.to_array()));
    jaw.extras
        .insert("max_open_deg".into(), json!(max_open_deg));
    let mut teeth_lower = mesh_node("teeth_lower", 3);
    teeth_lower.translation = -pivot;
    let nodes = vec![
        face,
        mesh_node("skin", 0),
        mesh_node("eyes", 1),
        mesh_node("teeth_upper", 2),
        jaw,
        teeth_lower,
    ];
    let mut asset_extras = Map::new();
    asset_extras.insert("source_units".into(), json!(model.rig.units));
    asset_extras.insert("mm_per_unit".into(), json!(model.rig.mm_per_unit));
    asset_extras.insert(
        "mm_per_unit_estimated".into(),
        json!(model.rig.mm_per_unit_estimated),
    );
    let animations = match script {
        Some((name, script)) => vec![animation(name, model, baked, script, axis, max_open_deg)?],
        None => Vec::new(),
    };
    Ok(GltfDocument {
        nodes,
        roots: vec![0],
        meshes,
        materials,
        images: texture.into_iter().collect(),
        animations,
        asset_extras,
    })
}

/// The built-in expression a keyframe is, or an error saying to export muscle targets: expression
/// targets can only replay keyframes that are built-in expressions (a blend of two of them is then
/// exactly a linear blend of their targets).
fn builtin_expression(key: &Keyframe) -> anyhow::Result<&'static str> {
    EXPRESSION_NAMES
        .iter()
        .copied()
        .find(|n| by_name(n).as_ref() == Some(&key.expression))
        .with_context(|| {
            format!(
                "the animation's keyframe at {} s is not one of the built-in expressions; export \
                 with --morph-targets muscles to play raw muscle controls",
                key.time
            )
        })
}

/// Checks that every keyframe of `script` resolves on `model`'s rig and can be expressed through
/// the targets of `set`, before the minutes of baking.
pub fn check_script(model: &FaceModel, set: ShapeSet, script: &Script) -> anyhow::Result<()> {
    if set == ShapeSet::Arkit {
        anyhow::bail!(
            "--animation keys expressions and muscles, which --morph-targets arkit does not carry; \
             export with --morph-targets expressions or muscles, or play the ARKit weights in the engine"
        );
    }
    let animator = Animator::new(model)?;
    for key in &script.keyframes {
        animator.controls_for(&key.expression)?;
        if set == ShapeSet::Expressions {
            builtin_expression(key)?;
        }
    }
    Ok(())
}

/// ARKit's weights drive meshes by target name and nothing turns the `jaw` node, so the lower teeth
/// get the skin's targets too: each shape's jaw opening applied to them, in metres.
fn teeth_following_the_jaw(
    model: &FaceModel,
    baked: &Baked,
    metres_per_unit: f32,
) -> anyhow::Result<Vec<MorphTarget>> {
    let pose = crate::sim::pose::PoseRig::new(&model.rig, &model.skin.positions)?;
    let teeth = &model.teeth_lower;
    let rest_normals = teeth.compute_vertex_normals();
    Ok(baked
        .shapes
        .iter()
        .map(|shape| {
            let jaw = pose.jaw(shape.controls.jaw_deg).transform(1.0);
            let moved = |p: Vec3| jaw.transform_point3(p.as_dvec3()).as_vec3();
            let turned = |n: Vec3| jaw.transform_vector3(n.as_dvec3()).as_vec3();
            MorphTarget {
                name: shape.name.clone(),
                position_deltas: teeth
                    .positions
                    .iter()
                    .map(|&p| (moved(p) - p) * metres_per_unit)
                    .collect(),
                normal_deltas: Some(
                    rest_normals
                        .iter()
                        .map(|&n| turned(n).normalize_or_zero() - n.normalize_or_zero())
                        .collect(),
                ),
            }
        })
        .collect())
}

/// Index of the `skin` and `jaw` nodes in `glb_document`'s tree.
const SKIN_NODE: usize = 1;
const JAW_NODE: usize = 4;

/// The clip of `script`: one key per keyframe, weights and jaw rotation linear between them.
fn animation(
    name: &str,
    model: &FaceModel,
    baked: &Baked,
    script: &Script,
    axis: Vec3,
    max_open_deg: f32,
) -> anyhow::Result<GltfAnimation> {
    let animator = Animator::new(model)?;
    let names: Vec<&str> = baked.shapes.iter().map(|b| b.name.as_str()).collect();
    let muscle_set = names.contains(&JAW_OPEN);
    let mut weights = Vec::with_capacity(script.keyframes.len() * names.len());
    let mut rotations = Vec::with_capacity(script.keyframes.len());
    for key in &script.keyframes {
        let controls = animator.controls_for(&key.expression)?;
        let mut w = vec![0.0f32; names.len()];
        if muscle_set {
            for (k, name) in animator.muscles().names().enumerate() {
                if let Some(i) = names.iter().position(|n| *n == name) {
                    w[i] = controls.contractions[k];
                }
            }
            let jaw = controls.jaw_deg.clamp(0.0, max_open_deg);
            for (name, value) in [
                (
                    JAW_OPEN,
                    if max_open_deg > 0.0 {
                        jaw / max_open_deg
                    } else {
                        0.0
                    },
                ),
                (EYELIDS_CLOSED, controls.eyelids),
            ] {
                if let Some(i) = names.iter().position(|n| *n == name) {
                    w[i] = value;
                }
            }
        } else {
            let name = builtin_expression(key)?;
            if let Some(i) = names.iter().position(|n| *n == name) {
                w[i] = 1.0;
            }
        }
        weights.extend(w);
        let jaw_rad = controls.jaw_deg.clamp(0.0, max_open_deg).to_radians();
        rotations.push(Quat::from_axis_angle(axis, jaw_rad));
    }
    Ok(GltfAnimation {
        name: name.to_string(),
        times: script.keyframes.iter().map(|k| k.time).collect(),
        channels: vec![
            GltfChannel {
                node: SKIN_NODE,
                values: ChannelValues::Weights(weights),
            },
            GltfChannel {
                node: JAW_NODE,
                values: ChannelValues::Rotation(rotations),
            },
        ],
    })
}
