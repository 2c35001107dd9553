//! The procedural builder of the bundled generic control model: skin, skull and mandible,
//! eyes, teeth, the 23 muscles, landmarks, evaluation points and regions, and the albedo texture.
//! Deterministic: the same build writes the same bytes (`facefit model build`).

pub mod albedo;
pub mod eyes;
pub mod locate;
pub mod muscles;
pub mod regions;
pub mod skin;
pub mod skull;
pub mod teeth;

use std::collections::BTreeMap;

use glam::{Vec2, Vec3};

use crate::geom::TriMesh;
use crate::io::landmarks::LANDMARK_NAMES;
use crate::io::rig::{EyeRig, JawRig, Rig, RIG_FORMAT};
use crate::model::shape::{FaceParams, FaceShape};
use crate::model::{FaceModel, FaceParts};

use locate::SkinLocator;

/// The evaluation points of DESIGN §3 the generic defines.
pub const EVALUATION_POINTS: [&str; 9] = [
    "pronasale",
    "subnasale",
    "nasion",
    "labrale_superius",
    "labrale_inferius",
    "pogonion",
    "gnathion",
    "right_brow_mid",
    "left_brow_mid",
];

/// Largest jaw opening of the rig, degrees (adult maximal opening is about 40–50 mm at the incisors,
/// ≈ 30° of condylar rotation plus translation; rotation alone covers speech and expressions).
const MAX_JAW_OPEN_DEG: f32 = 30.0;

/// What `build_generic` returns: the model, each skin vertex's chart point and the albedo texture.
pub struct GenericBuild {
    /// The generic control model.
    pub model: FaceModel,
    /// Chart coordinate (`model::shape`) of every skin vertex, in vertex order: the exact ground-truth
    /// correspondence for synthetic persons.
    pub skin_chart: Vec<Vec2>,
    /// The albedo texture over the skin's UVs.
    pub albedo: image::RgbImage,
}

/// Builds the generic control model.
pub fn build_generic() -> GenericBuild {
    let shape = FaceShape::new(FaceParams::generic());
    let layout = skin::layout();
    let positions: Vec<Vec3> = layout.chart.iter().map(|&c| shape.point(c)).collect();
    let mut skin_mesh = TriMesh::new(positions, layout.triangles.clone());
    skin_mesh.uvs = Some(layout.chart.iter().map(|&c| albedo::chart_uv(c)).collect());
    let locator = SkinLocator::new(&layout.chart, &layout.triangles);

    let bones = skull::build_bones();
    let (eye_centre, eye_radius) = shape.eyeball();
    let (eyes_mesh, right_eye_vertices) = eyes::build_eyes(eye_centre, eye_radius);

    let at_chart = |name: &str| FaceShape::landmark_chart(name).unwrap_or_default();
    let skin_at = |c: Vec2| {
        locator
            .locate(c)
            .position(&skin_mesh.positions, &skin_mesh.triangles)
    };
    let stomion = at_chart("stomion").y;
    let upper_front = skin_at(at_chart("labrale_superius")).z - 12.0;
    let teeth_upper = teeth::build_row(upper_front, stomion - 0.5, stomion + 9.5);
    let teeth_lower = teeth::build_row(upper_front - 1.5, stomion - 1.0, stomion - 10.5);

    let mut landmarks = BTreeMap::new();
    for name in LANDMARK_NAMES {
        landmarks.insert(name.to_string(), locator.locate(at_chart(name)));
    }
    let mut evaluation_points = BTreeMap::new();
    for name in EVALUATION_POINTS {
        evaluation_points.insert(name.to_string(), locator.locate(at_chart(name)));
    }

    let muscles = muscles::build_muscles(&muscles::MuscleContext {
        shape: &shape,
        skin: &skin_mesh,
        skin_locator: &locator,
        skull: (&bones.skull, &bones.skull_chart),
        jaw: (&bones.jaw, &bones.jaw_chart),
    });

    // The temporomandibular joint: condyles about 12 mm in front of and inside the skin at the
    // tragus, 22 mm below the eye line; the hinge axis runs ear to ear.
    let (_, chart_hi) = FaceShape::chart_bounds();
    let tragus = shape.point(Vec2::new(chart_hi.x, -22.0));
    let jaw = JawRig {
        pivot: [0.0, -22.0, tragus.z + 12.0],
        axis: [1.0, 0.0, 0.0],
        max_open_deg: MAX_JAW_OPEN_DEG,
    };
    let eyes_rig = vec![
        EyeRig {
            name: "right".into(),
            centre: [-eye_centre.x, eye_centre.y, eye_centre.z],
            radius: eye_radius,
        },
        EyeRig {
            name: "left".into(),
            centre: eye_centre.to_array(),
            radius: eye_radius,
        },
    ];
    let mirror_pairs: Vec<[u32; 2]> = layout
        .mirror
        .iter()
        .enumerate()
        .filter(|&(i, &m)| m as usize >= i)
        .map(|(i, &m)| [i as u32, m])
        .collect();
    let rig = Rig {
        format: RIG_FORMAT.to_string(),
        units: "mm".into(),
        mm_per_unit: 1.0,
        mm_per_unit_estimated: false,
        skin_vertices: skin_mesh.vertex_count() as u32,
        skin_triangles: skin_mesh.triangle_count() as u32,
        muscles,
        landmarks,
        evaluation_points,
        jaw,
        eyes: eyes_rig,
        regions: regions::build_regions(&layout),
        mirror_pairs,
        tissue_anchors: None,
        reference: None,
    };
    let albedo = albedo::paint_albedo(&shape);
    GenericBuild {
        model: FaceModel::new(FaceParts {
            skin: skin_mesh,
            skull: bones.skull,
            jaw: bones.jaw,
            eyes: eyes_mesh,
            right_eye_vertices,
            teeth_upper,
            teeth_lower,
            rig,
            texture: None,
        }),
        skin_chart: layout.chart,
        albedo,
    }
}
