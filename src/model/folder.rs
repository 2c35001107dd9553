//! Model folders (DESIGN §4): writing one (`save_model`) and loading and validating one
//! (`load_model`) — the bundled `assets/generic/`, an adapted model, or an artist's edit of either.
//!
//! A folder holds `skin.obj` (+ `skin.mtl`), `skull.obj`, `jaw.obj`, `eyes.obj`, `teeth.obj`
//! (`o teeth_upper`, `o teeth_lower`), `albedo.png` and `rig.json`. The loader accepts any skin with
//! the rig's topology (vertex and triangle counts, every index the rig uses in range), so positions
//! edited in Blender reload; anything else is an error naming the file and the problem.

use std::path::{Path, PathBuf};

use crate::geom::{SurfacePoint, TriMesh};
use crate::io::mesh::load_mesh;
use crate::io::obj_write::{write_obj, ObjMaterial, ObjPart};
use crate::io::rig::{tissue_anchor_problem, Muscle, Rig, RIG_FORMAT};
use crate::io::FileError;

use super::{FaceModel, FaceParts};

/// The files of a model folder, in the order `save_model` writes them.
pub const MODEL_FILES: [&str; 7] = [
    "albedo.png",
    "skin.obj",
    "skull.obj",
    "jaw.obj",
    "eyes.obj",
    "teeth.obj",
    "rig.json",
];

/// What is wrong with a model folder.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// A required file is absent.
    #[error("{}: missing; a model folder holds {}", path.display(), MODEL_FILES.join(", "))]
    MissingFile {
        /// The file that should be there.
        path: PathBuf,
    },
    /// A file could not be read, parsed or written.
    #[error("{0}")]
    File(#[from] FileError),
    /// The content of a file contradicts the rig or the format.
    #[error("{}: {message}", path.display())]
    Invalid {
        /// The file at fault.
        path: PathBuf,
        /// What is wrong and how to fix it.
        message: String,
    },
}

impl ModelError {
    fn invalid(path: &Path, message: impl Into<String>) -> Self {
        Self::Invalid {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }
}

/// Writes `model` into `dir` (created if needed) with `albedo` as its texture; byte-for-byte the same
/// for the same model. Returns the paths written.
pub fn save_model(
    dir: &Path,
    model: &FaceModel,
    albedo: &image::RgbImage,
) -> Result<Vec<PathBuf>, ModelError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| FileError::new(dir, format!("cannot create folder: {e}")))?;
    let mut written = Vec::new();
    let albedo_path = dir.join("albedo.png");
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(
            albedo.as_raw(),
            albedo.width(),
            albedo.height(),
            image::ExtendedColorType::Rgb8,
        )
        .map_err(|e| FileError::new(&albedo_path, format!("cannot encode PNG: {e}")))?;
    crate::io::atomic::write_atomic_bytes(&albedo_path, &png)
        .map_err(|e| FileError::new(&albedo_path, format!("cannot write: {e}")))?;
    written.push(albedo_path.clone());
    let material = ObjMaterial {
        name: "skin".into(),
        diffuse: [1.0, 1.0, 1.0],
        texture: Some(albedo_path),
    };
    let one = |name: &str, mesh: &TriMesh| -> Result<Vec<PathBuf>, ModelError> {
        Ok(write_obj(
            &dir.join(format!("{name}.obj")),
            &[ObjPart { name, mesh }],
            None,
        )?)
    };
    written.extend(write_obj(
        &dir.join("skin.obj"),
        &[ObjPart {
            name: "skin",
            mesh: &model.skin,
        }],
        Some(&material),
    )?);
    written.extend(one("skull", &model.skull)?);
    written.extend(one("jaw", &model.jaw)?);
    written.extend(one("eyes", &model.eyes)?);
    written.extend(write_obj(
        &dir.join("teeth.obj"),
        &[
            ObjPart {
                name: "teeth_upper",
                mesh: &model.teeth_upper,
            },
            ObjPart {
                name: "teeth_lower",
                mesh: &model.teeth_lower,
            },
        ],
        None,
    )?);
    let rig_path = dir.join("rig.json");
    // A generic is its own reference (`Rig::reference`): filled on load, never written.
    let generic_rig;
    let rig = if model.rig.tissue_anchors.is_none() && model.rig.reference.is_some() {
        generic_rig = crate::io::rig::Rig {
            reference: None,
            ..model.rig.clone()
        };
        &generic_rig
    } else {
        &model.rig
    };
    let mut json = serde_json::to_string_pretty(rig)
        .map_err(|e| FileError::new(&rig_path, format!("cannot serialise the rig: {e}")))?;
    json.push('\n');
    crate::io::atomic::write_atomic_bytes(&rig_path, json.as_bytes())
        .map_err(|e| FileError::new(&rig_path, format!("cannot write: {e}")))?;
    written.push(rig_path);
    Ok(written)
}

use image::ImageEncoder as _;

/// Loads and validates the model folder `dir`.
/// The bundled generic's folder (`model::bundled::bundled_dir`) is unpacked first where needed.
pub fn load_model(dir: &Path) -> Result<FaceModel, ModelError> {
    if super::bundled::is_bundled(dir) {
        super::bundled::unpack().map_err(|e| {
            ModelError::invalid(dir, format!("cannot unpack the bundled generic model: {e}"))
        })?;
    }
    for name in MODEL_FILES {
        let path = dir.join(name);
        if !path.is_file() {
            return Err(ModelError::MissingFile { path });
        }
    }
    let rig_path = dir.join("rig.json");
    let mut rig = load_rig(&rig_path)?;
    let skin_path = dir.join("skin.obj");
    let skin = load_in_file_order(&skin_path)?;
    if rig.tissue_anchors.is_none() && rig.reference.is_none() {
        // A generic: what its adapted models are simulated against (`Rig::reference`).
        rig.reference = Some(crate::io::rig::RigReference {
            skin: skin.positions.iter().map(|p| p.to_array()).collect(),
            muscles: rig.muscles.clone(),
        });
    }
    if skin.vertex_count() != rig.skin_vertices as usize
        || skin.triangle_count() != rig.skin_triangles as usize
    {
        return Err(ModelError::invalid(
            &skin_path,
            format!(
                "the skin has {} vertices and {} triangles but rig.json expects {} and {}: the skin's \
                 topology differs from the rig's (edit positions only, keep vertex and face order)",
                skin.vertex_count(),
                skin.triangle_count(),
                rig.skin_vertices,
                rig.skin_triangles
            ),
        ));
    }
    check_rig_indices(&rig_path, &rig)?;
    let skull = load_in_file_order(&dir.join("skull.obj"))?;
    check_tissue_anchors(&rig_path, &rig, &skull)?;
    let jaw = load_in_file_order(&dir.join("jaw.obj"))?;
    let eyes_path = dir.join("eyes.obj");
    let eyes = load_in_file_order(&eyes_path)?;
    if rig.eyes.len() != 2 {
        return Err(ModelError::invalid(
            &rig_path,
            format!(
                "\"eyes\" has {} entries, expected right and left",
                rig.eyes.len()
            ),
        ));
    }
    // The right eye's vertices come first: count those nearer the right eye's centre.
    let right = glam::Vec3::from_array(rig.eyes[0].centre);
    let left = glam::Vec3::from_array(rig.eyes[1].centre);
    let right_eye_vertices = eyes
        .positions
        .iter()
        .take_while(|p| p.distance(right) <= p.distance(left))
        .count() as u32;
    let (teeth_upper, teeth_lower) = load_teeth(&dir.join("teeth.obj"))?;
    Ok(FaceModel::new(FaceParts {
        skin,
        skull,
        jaw,
        eyes,
        right_eye_vertices,
        teeth_upper,
        teeth_lower,
        rig,
        texture: Some(dir.join("albedo.png")),
    }))
}

/// Reads `rig.json`: JSON errors name their line; the format tag must be `facefit-rig/1`.
pub fn load_rig(path: &Path) -> Result<Rig, ModelError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| FileError::new(path, format!("cannot read: {e}")))?;
    let rig: Rig = serde_json::from_str(&text).map_err(|e| {
        FileError::at_line(path, e.line().max(1), format!("not a facefit rig: {e}"))
    })?;
    if rig.format != RIG_FORMAT {
        return Err(ModelError::invalid(
            path,
            format!("format is {:?}, expected {RIG_FORMAT:?}", rig.format),
        ));
    }
    Ok(rig)
}

/// Every skin index the rig holds must exist: surface points' triangles, region and mirror vertices.
fn check_rig_indices(path: &Path, rig: &Rig) -> Result<(), ModelError> {
    let (nv, nt) = (rig.skin_vertices, rig.skin_triangles);
    let point = |what: &str, p: &SurfacePoint| -> Result<(), ModelError> {
        if p.triangle >= nt {
            return Err(ModelError::invalid(
                path,
                format!(
                    "{what}: triangle {} is out of range (the skin has {nt} triangles)",
                    p.triangle
                ),
            ));
        }
        if p.bary.iter().any(|b| !b.is_finite()) || (p.bary.iter().sum::<f32>() - 1.0).abs() > 1e-3
        {
            return Err(ModelError::invalid(
                path,
                format!("{what}: barycentric weights {:?} do not sum to 1", p.bary),
            ));
        }
        Ok(())
    };
    for (name, p) in rig.landmarks.iter().chain(&rig.evaluation_points) {
        point(name, p)?;
    }
    for m in &rig.muscles {
        match m {
            Muscle::Linear(l) => {
                point(&format!("{} insertion", l.name), &l.insertion)?;
                point(&format!("{} attachment_skin", l.name), &l.attachment_skin)?;
            }
            Muscle::Sphincter(s) => {
                point(
                    &format!("{} axis_point_a_skin", s.name),
                    &s.axis_point_a_skin,
                )?;
                point(
                    &format!("{} axis_point_b_skin", s.name),
                    &s.axis_point_b_skin,
                )?;
            }
        }
    }
    let r = &rig.regions;
    let weighted = [
        ("jaw", &r.jaw),
        ("upper_eyelid_right", &r.upper_eyelid_right),
        ("lower_eyelid_right", &r.lower_eyelid_right),
        ("upper_eyelid_left", &r.upper_eyelid_left),
        ("lower_eyelid_left", &r.lower_eyelid_left),
    ];
    let plain = [
        ("upper_lip", &r.upper_lip),
        ("lower_lip", &r.lower_lip),
        ("eye_loop_right", &r.eye_loop_right),
        ("eye_loop_left", &r.eye_loop_left),
        ("mouth_loop", &r.mouth_loop),
    ];
    let vertex = |what: &str, v: u32| -> Result<(), ModelError> {
        if v >= nv {
            return Err(ModelError::invalid(
                path,
                format!("region {what}: vertex {v} is out of range (the skin has {nv} vertices)"),
            ));
        }
        Ok(())
    };
    for (what, list) in weighted {
        for w in list.iter() {
            vertex(what, w.vertex)?;
        }
    }
    for (what, list) in plain {
        for &v in list.iter() {
            vertex(what, v)?;
        }
    }
    for pair in &rig.mirror_pairs {
        vertex("mirror_pairs", pair[0])?;
        vertex("mirror_pairs", pair[1])?;
    }
    Ok(())
}

/// An adapted model's tissue anchors (`Rig::tissue_anchors`) must fit its skin and `skull.obj`.
fn check_tissue_anchors(path: &Path, rig: &Rig, skull: &TriMesh) -> Result<(), ModelError> {
    let Some(anchors) = &rig.tissue_anchors else {
        return Ok(());
    };
    match tissue_anchor_problem(anchors, rig.skin_vertices as usize, skull.triangle_count()) {
        None => Ok(()),
        Some(problem) => Err(ModelError::invalid(
            path,
            format!(
                "{problem}; an edited skull.obj must keep its face order, or delete \
                 \"tissue_anchors\" to anchor the skin to the closest skull points"
            ),
        )),
    }
}

/// Loads an OBJ with one vertex per `v` line in file order (UV seams merged back through
/// `source_vertex`), keeping the first UV seen at each position.
fn load_in_file_order(path: &Path) -> Result<TriMesh, ModelError> {
    let loaded = load_mesh(path)?;
    let mut mesh = loaded.mesh;
    if let Some(source) = mesh.source_vertex.take() {
        let count = source.iter().map(|&s| s as usize + 1).max().unwrap_or(0);
        if count < mesh.positions.len() {
            mesh.triangles = mesh
                .triangles
                .iter()
                .map(|t| t.map(|i| source[i as usize]))
                .collect();
            mesh.positions.truncate(count);
            for a in [&mut mesh.normals, &mut mesh.colors].into_iter().flatten() {
                a.truncate(count);
            }
            if let Some(uvs) = &mut mesh.uvs {
                uvs.truncate(count);
            }
        }
    }
    Ok(mesh)
}

/// Loads `teeth.obj` and splits it at `o teeth_lower` into the upper and lower rows.
fn load_teeth(path: &Path) -> Result<(TriMesh, TriMesh), ModelError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| FileError::new(path, format!("cannot read: {e}")))?;
    let mut upper_vertices = None;
    let mut count = 0u32;
    for line in text.lines() {
        let line = line.trim_start();
        if line.starts_with("v ") {
            count += 1;
        } else if line.trim_end() == "o teeth_lower" {
            upper_vertices = Some(count);
        }
    }
    let split = upper_vertices.ok_or_else(|| {
        ModelError::invalid(
            path,
            "no \"o teeth_lower\" line: teeth.obj holds the parts teeth_upper then teeth_lower",
        )
    })?;
    let all = load_in_file_order(path)?;
    let part = |lo: u32, hi: u32| -> TriMesh {
        let positions = all.positions[lo as usize..hi as usize].to_vec();
        let triangles = all
            .triangles
            .iter()
            .filter(|t| t.iter().all(|&i| i >= lo && i < hi))
            .map(|t| t.map(|i| i - lo))
            .collect();
        TriMesh::new(positions, triangles)
    };
    Ok((part(0, split), part(split, all.positions.len() as u32)))
}
