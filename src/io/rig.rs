//! `rig.json` (DESIGN §4, format `facefit-rig/1`): everything about a control model that is not a mesh.
//! Plain data; `model` builds, validates and adapts it.
//!
//! Points in space (`[f32; 3]`) are in the model's own coordinates and units; points on the skin are
//! `SurfacePoint`s on `skin.obj`'s triangles in file order.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::geom::SurfacePoint;

/// The format tag written into every rig.
pub const RIG_FORMAT: &str = "facefit-rig/1";

/// The whole rig of one control model (generic or adapted).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rig {
    /// Always `facefit-rig/1`.
    pub format: String,
    /// `"mm"` for the generic; the scan's unit (or `"unknown"`) for an adapted model (DESIGN §2).
    pub units: String,
    /// Millimetres per model unit; for `"unknown"` units an estimate from IOD (see `mm_per_unit_estimated`).
    pub mm_per_unit: f32,
    /// True when `mm_per_unit` was estimated from the IOD against the adult mean, not read from a file.
    #[serde(default)]
    pub mm_per_unit_estimated: bool,
    /// Number of skin vertices and triangles; a reloaded `skin.obj` must match (same topology).
    pub skin_vertices: u32,
    /// See `skin_vertices`.
    pub skin_triangles: u32,
    /// The 23 muscles (10 linear pairs and 3 sphincters).
    pub muscles: Vec<Muscle>,
    /// The six landmarks of DESIGN §3 on the skin.
    pub landmarks: BTreeMap<String, SurfacePoint>,
    /// Named evaluation points on the skin (DESIGN §3); never inputs of the method.
    pub evaluation_points: BTreeMap<String, SurfacePoint>,
    /// The mandible's hinge.
    pub jaw: JawRig,
    /// Right and left eyeball, in that order.
    pub eyes: Vec<EyeRig>,
    /// Skin vertex groups used by animation and adaptation.
    pub regions: Regions,
    /// Skin vertex pairs `[i, j]` that mirror each other about the sagittal plane (x = 0 on the
    /// generic); vertices on the midline pair with themselves.
    pub mirror_pairs: Vec<[u32; 2]>,
    /// Where each skin vertex's tissue spring is tied to the skull: one point per skin vertex, on
    /// `skull.obj`'s triangles in file order. Absent on a generic (the closest skull point is
    /// taken at setup); adaptation writes its generic's anchors here so that the tissue layer
    /// adapts with the skull (`sim::anchor`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tissue_anchors: Option<Vec<SurfacePoint>>,
    /// The generic an adapted model was adapted from, as the simulation needs it (`sim::muscle`,
    /// `sim::skin`): the muscles' zones and the skin's stiffness are taken on it, vertex for vertex,
    /// so the generic's muscle parameters move the adapted face as they move the generic. Filled
    /// from a generic's own skin and muscles when it is loaded, carried by adaptation, never
    /// written for a generic.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<RigReference>,
}

/// See `Rig::reference`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RigReference {
    /// The generic's rest skin, one position per skin vertex, in its own coordinates.
    pub skin: Vec<[f32; 3]>,
    /// The generic's muscles, in its own coordinates, in the rig's order.
    pub muscles: Vec<Muscle>,
}

/// What is wrong with `anchors` as the tissue anchors (`Rig::tissue_anchors`) of a skin of
/// `skin_vertices` vertices on a skull of `skull_triangles` triangles, if anything: there must be
/// one per vertex, each on a skull triangle, with finite weights that sum to 1. Loading a folder
/// and setting up the simulation both ask, so neither can index past the skull.
pub fn tissue_anchor_problem(
    anchors: &[SurfacePoint],
    skin_vertices: usize,
    skull_triangles: usize,
) -> Option<String> {
    if anchors.len() != skin_vertices {
        return Some(format!(
            "\"tissue_anchors\" has {} entries, one per skin vertex expected ({skin_vertices})",
            anchors.len()
        ));
    }
    anchors.iter().enumerate().find_map(|(i, a)| {
        if a.triangle as usize >= skull_triangles {
            Some(format!(
                "tissue anchor {i}: triangle {} is out of range (the skull has {skull_triangles} \
                 triangles)",
                a.triangle
            ))
        } else if a.bary.iter().any(|b| !b.is_finite())
            || (a.bary.iter().sum::<f32>() - 1.0).abs() > 1e-3
        {
            Some(format!(
                "tissue anchor {i}: barycentric weights {:?} do not sum to 1",
                a.bary
            ))
        } else {
            None
        }
    })
}

/// A muscle of the rig, tagged by `"kind"`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Muscle {
    /// A Waters-style linear muscle.
    Linear(LinearMuscle),
    /// An elliptical sphincter.
    Sphincter(SphincterMuscle),
}

impl Muscle {
    /// The muscle's name, e.g. `zygomaticus_major_left`.
    pub fn name(&self) -> &str {
        match self {
            Muscle::Linear(m) => &m.name,
            Muscle::Sphincter(m) => &m.name,
        }
    }
}

/// A linear muscle: fixed to the skull at the attachment point, pulling the skin around the insertion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinearMuscle {
    /// Snake-case anatomical name with `_left` / `_right` (subject's side).
    pub name: String,
    /// Face region for grouping in the UI: `brow`, `nose`, `cheek`, `mouth`, `chin`.
    pub region: String,
    /// The mirror twin's name.
    pub mirror: Option<String>,
    /// Attachment point `m^A` on the skull surface.
    pub attachment: [f32; 3],
    /// Where the ray from `m^A` along the skull normal pierces the skin: `m^A(skin)` of Eq. 23.
    pub attachment_skin: SurfacePoint,
    /// Insertion point `m^I` on the skin (Eq. 21).
    pub insertion: SurfacePoint,
    /// Half-angle of the zone of influence about the fibre at the attachment, degrees (Waters' Ω).
    pub influence_angle_deg: f32,
    /// Radial fall-off start `R_s` as a fraction of the fibre length.
    pub falloff_start: f32,
    /// Radial fall-off end `R_f` as a fraction of the fibre length (≥ 1 reaches past the insertion).
    pub falloff_end: f32,
    /// Force scale at full contraction, relative to the skin's stiffness (unit-free).
    pub strength: f32,
}

/// A sphincter: the parametric ellipse `(o, a, b)` of Eqs. 27–30.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SphincterMuscle {
    /// `orbicularis_oris`, `orbicularis_oculi_left`, `orbicularis_oculi_right`.
    pub name: String,
    /// Face region: `mouth` or `eye`.
    pub region: String,
    /// The mirror twin's name.
    pub mirror: Option<String>,
    /// Epicentre `o` (Eq. 29).
    pub centre: [f32; 3],
    /// Half-length along x, `a` (Eq. 30).
    pub semi_axis_a: f32,
    /// Half-length along y, `b` (Eq. 30).
    pub semi_axis_b: f32,
    /// Axis end `m^a` (on the x semi-axis).
    pub axis_point_a: [f32; 3],
    /// Axis end `m^b` (on the y semi-axis).
    pub axis_point_b: [f32; 3],
    /// `m^a(skin)` (Eq. 27).
    pub axis_point_a_skin: SurfacePoint,
    /// `m^b(skin)` (Eq. 27).
    pub axis_point_b_skin: SurfacePoint,
    /// Force scale at full contraction (unit-free).
    pub strength: f32,
}

/// The temporomandibular hinge.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JawRig {
    /// Midpoint of the two condyles.
    pub pivot: [f32; 3],
    /// Unit hinge axis (the subject's left-to-right condyle direction, ≈ +x on the generic); a positive
    /// angle opens the mouth.
    pub axis: [f32; 3],
    /// Largest opening, degrees.
    pub max_open_deg: f32,
}

/// One eyeball.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EyeRig {
    /// `right` or `left` (subject's side).
    pub name: String,
    /// Centre of the eyeball.
    pub centre: [f32; 3],
    /// Radius of the eyeball.
    pub radius: f32,
}

/// A skin vertex with a weight in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct WeightedVertex {
    /// Skin vertex index.
    pub vertex: u32,
    /// Weight in [0, 1].
    pub weight: f32,
}

/// Skin vertex groups.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Regions {
    /// Skin that follows the mandible, with weights (1 on the chin, fading toward the cheeks).
    pub jaw: Vec<WeightedVertex>,
    /// Upper eyelid of the right eye, with weights (1 at the lid margin).
    pub upper_eyelid_right: Vec<WeightedVertex>,
    /// Lower eyelid of the right eye.
    pub lower_eyelid_right: Vec<WeightedVertex>,
    /// Upper eyelid of the left eye.
    pub upper_eyelid_left: Vec<WeightedVertex>,
    /// Lower eyelid of the left eye.
    pub lower_eyelid_left: Vec<WeightedVertex>,
    /// Upper lip vertices.
    pub upper_lip: Vec<u32>,
    /// Lower lip vertices.
    pub lower_lip: Vec<u32>,
    /// The boundary loop of the right eye opening, in order.
    pub eye_loop_right: Vec<u32>,
    /// The boundary loop of the left eye opening, in order.
    pub eye_loop_left: Vec<u32>,
    /// The mouth slit's boundary loop (upper lip edge then lower lip edge), in order.
    pub mouth_loop: Vec<u32>,
}
