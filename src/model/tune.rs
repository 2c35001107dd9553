//! Fine-tuning of the rigid parts (the editor's Tune panel): the user's translate / rotate / scale of each
//! eyeball and teeth row on top of where adaptation auto-placed them (`adapt::place`), and the clipping
//! check that says when an eyeball pokes through the lids or the teeth through the lips.
//!
//! Edits are expressed in the *face frame* of the model, not in the scan's coordinates: x from the right
//! eye centre to the left, y up (from the mouth to the eyes, made orthogonal to x), z forward out of the
//! face, with translations in millimetres (`rig.mm_per_unit`). So "1 mm forward" means the same on a
//! scan in metres or turned by 30°, and mirroring an edit between the eyes is negating x.
//!
//! The edits themselves are plain data in `io::tuning`, which the `.facefit` project stores (DESIGN §4,
//! "eye/teeth tuning").

use glam::{EulerRot, Mat3, Quat, Vec3};

use super::keypoints::KeyPoints;
use super::FaceModel;
use crate::geom::bvh::MeshBvh;
use crate::geom::TriMesh;
use crate::io::landmarks::LANDMARK_NAMES;
pub use crate::io::tuning::{Part, PartTune, Tuning};

/// The angle between the direction from the mouth centre to the eye centres and the vertical, on the
/// bundled generic (its mouth corners are 11.8 % of that distance in front of its eye centres): the
/// face frame turns by it so that y is the generic's own vertical.
const MOUTH_TO_EYES_TILT_RAD: f32 = 0.1177;

/// The face frame of a model (module docs): its rotation (columns x, y, z in model coordinates) and the
/// millimetres per model unit. `None` when the landmarks do not span a frame.
pub fn face_frame(model: &FaceModel) -> Option<(Mat3, f32)> {
    let lm = |name: &str| {
        model
            .rig
            .landmarks
            .get(name)
            .filter(|sp| (sp.triangle as usize) < model.skin.triangles.len())
            .map(|sp| sp.position(&model.skin.positions, &model.skin.triangles))
    };
    let mut landmarks = [Vec3::ZERO; 6];
    for (slot, name) in landmarks.iter_mut().zip(LANDMARK_NAMES) {
        *slot = lm(name)?;
    }
    let k = KeyPoints::from_landmarks(&landmarks);
    let x = (k.left_eye - k.right_eye).normalize_or_zero();
    let up = k.centre - k.mouth;
    let tilted = (up - x * up.dot(x)).normalize_or_zero();
    // The mouth sits in front of the eyes: turn the mouth-to-eyes direction back to the vertical.
    let (sin, cos) = MOUTH_TO_EYES_TILT_RAD.sin_cos();
    let y = tilted * cos + x.cross(tilted) * sin;
    let z = x.cross(y);
    let mm = model.rig.mm_per_unit;
    (x != Vec3::ZERO && y != Vec3::ZERO && mm.is_finite() && mm > 0.0)
        .then_some((Mat3::from_cols(x, y, z), mm))
}

/// The model with `tuning` applied to its eyeballs (mesh and `rig.eyes`) and teeth rows. Parts whose
/// edit is the identity, and every part when the model has no face frame, are left as they are.
pub fn apply(model: &FaceModel, tuning: &Tuning) -> FaceModel {
    let mut out = model.clone();
    let Some((frame, mm_per_unit)) = face_frame(model) else {
        return out;
    };
    let split = (model.right_eye_vertices as usize).min(model.eyes.positions.len());
    for part in Part::ALL {
        let edit = tuning.get(part);
        if edit.is_identity() || !edit.is_valid() {
            continue;
        }
        let (mesh, range): (&mut TriMesh, std::ops::Range<usize>) = match part {
            Part::RightEye => (&mut out.eyes, 0..split),
            Part::LeftEye => (&mut out.eyes, split..model.eyes.positions.len()),
            Part::UpperTeeth => {
                let n = out.teeth_upper.positions.len();
                (&mut out.teeth_upper, 0..n)
            }
            Part::LowerTeeth => {
                let n = out.teeth_lower.positions.len();
                (&mut out.teeth_lower, 0..n)
            }
        };
        let pivot = pivot(model, part);
        let eye = match part {
            Part::RightEye => out.rig.eyes.iter_mut().find(|e| e.name == "right"),
            Part::LeftEye => out.rig.eyes.iter_mut().find(|e| e.name == "left"),
            _ => None,
        };
        let [rx, ry, rz] = edit.rotate_deg.map(f32::to_radians);
        // Rotation about the face axes, expressed in model coordinates.
        let local = Mat3::from_quat(Quat::from_euler(EulerRot::ZYX, rz, ry, rx));
        let rotation = frame * local * frame.transpose();
        let shift = frame * Vec3::from_array(edit.translate_mm) / mm_per_unit;
        let map = |p: Vec3| pivot + shift + rotation * ((p - pivot) * edit.scale);
        for p in &mut mesh.positions[range.clone()] {
            *p = map(*p);
        }
        if let Some(normals) = &mut mesh.normals {
            for n in &mut normals[range] {
                *n = (rotation * *n).normalize_or_zero();
            }
        }
        if let Some(e) = eye {
            e.centre = map(pivot).to_array();
            e.radius *= edit.scale;
        }
    }
    out
}

/// The point `part` turns and scales about: an eyeball's centre (`rig.eyes`), a teeth row's centroid.
pub fn pivot(model: &FaceModel, part: Part) -> Vec3 {
    let split = (model.right_eye_vertices as usize).min(model.eyes.positions.len());
    let (name, points) = match part {
        Part::RightEye => ("right", &model.eyes.positions[..split]),
        Part::LeftEye => ("left", &model.eyes.positions[split..]),
        Part::UpperTeeth => ("", &model.teeth_upper.positions[..]),
        Part::LowerTeeth => ("", &model.teeth_lower.positions[..]),
    };
    match model
        .rig
        .eyes
        .iter()
        .find(|e| !name.is_empty() && e.name == name)
    {
        Some(e) => Vec3::from_array(e.centre),
        None => centroid(points),
    }
}

fn centroid(points: &[Vec3]) -> Vec3 {
    if points.is_empty() {
        return Vec3::ZERO;
    }
    points.iter().copied().sum::<Vec3>() / points.len() as f32
}

/// What the clipping check found, per part: how deep the part pokes through the skin, in millimetres.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Clipping {
    /// Each part that pokes through, with its depth (mm), in `Part::ALL` order.
    pub parts: Vec<(Part, f32)>,
}

impl Clipping {
    /// One line per part for the panel ("Left eye pokes 1.2 mm through the eyelids").
    pub fn messages(&self) -> Vec<String> {
        self.parts
            .iter()
            .map(|&(part, mm)| {
                let through = match part {
                    Part::RightEye | Part::LeftEye => "the eyelids",
                    _ => "the lips",
                };
                format!("{} pokes {mm:.1} mm through {through}", part.label())
            })
            .collect()
    }
}

/// Depths below this (mm) are not reported: the generic's own lids rest this close to its eyeballs.
pub const CLIPPING_TOLERANCE_MM: f32 = 0.1;

/// The clipping check: a part clips where one of its vertices lies outside the skin (on the side the
/// skin's normals face) while being inside the skin's outline — the eyeball or a tooth showing through
/// closed lids or lips. Depth is the largest such distance. Vertices whose closest skin point is on the
/// skin's border (eye openings, the mouth slit) are behind an opening, not through the skin.
pub fn clipping(model: &FaceModel) -> Clipping {
    let skin = &model.skin;
    let Some((_, mm_per_unit)) = face_frame(model) else {
        return Clipping::default();
    };
    let bvh = MeshBvh::from_mesh(skin);
    let boundary = crate::geom::quality::boundary_edges(&skin.triangles);
    let split = (model.right_eye_vertices as usize).min(model.eyes.positions.len());
    let mut out = Clipping::default();
    for part in Part::ALL {
        let points: &[Vec3] = match part {
            Part::RightEye => &model.eyes.positions[..split],
            Part::LeftEye => &model.eyes.positions[split..],
            Part::UpperTeeth => &model.teeth_upper.positions,
            Part::LowerTeeth => &model.teeth_lower.positions,
        };
        let mut depth = 0.0f32;
        for (&p, hit) in points.iter().zip(bvh.closest_points(points)) {
            let Some(hit) = hit else {
                continue;
            };
            let tri = skin.triangles[hit.triangle as usize];
            // Behind an opening (eyes, mouth slit), not through the skin.
            if crate::geom::quality::on_boundary(tri, hit.bary, &boundary) {
                continue;
            }
            let [a, b, c] = tri.map(|i| skin.positions[i as usize]);
            if (p - hit.point).dot((b - a).cross(c - a)) > 0.0 {
                depth = depth.max(hit.distance * mm_per_unit);
            }
        }
        if depth > CLIPPING_TOLERANCE_MM {
            out.parts.push((part, depth));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn generic() -> FaceModel {
        crate::model::folder::load_model(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/assets/generic"
        )))
        .unwrap()
    }

    #[test]
    fn the_face_frame_of_the_generic_is_its_own_axes_in_millimetres() {
        let (frame, mm) = face_frame(&generic()).unwrap();
        assert!((frame.x_axis - Vec3::X).length() < 1e-3, "{frame}");
        assert!((frame.y_axis - Vec3::Y).length() < 1e-3, "{frame}");
        assert!((frame.z_axis - Vec3::Z).length() < 1e-3, "{frame}");
        assert_eq!(mm, 1.0);
    }

    #[test]
    fn moving_an_eye_moves_its_mesh_and_rig_centre_and_nothing_else() {
        let g = generic();
        let mut t = Tuning::default();
        t.left_eye.translate_mm = [0.0, 0.0, 2.0];
        t.left_eye.scale = 1.1;
        let tuned = apply(&g, &t);
        let split = g.right_eye_vertices as usize;
        assert_eq!(tuned.eyes.positions[..split], g.eyes.positions[..split]);
        let left = tuned.rig.eyes.iter().find(|e| e.name == "left").unwrap();
        let before = g.rig.eyes.iter().find(|e| e.name == "left").unwrap();
        let moved = Vec3::from_array(left.centre) - Vec3::from_array(before.centre);
        assert!(
            (moved - Vec3::new(0.0, 0.0, 2.0)).length() < 1e-3,
            "{moved}"
        );
        assert!((left.radius - before.radius * 1.1).abs() < 1e-5);
        // Every left-eye vertex keeps its distance to the centre, scaled.
        let c0 = Vec3::from_array(before.centre);
        let c1 = Vec3::from_array(left.centre);
        for (p, q) in g.eyes.positions[split..]
            .iter()
            .zip(&tuned.eyes.positions[split..])
        {
            assert!(((*q - c1).length() - (*p - c0).length() * 1.1).abs() < 1e-4);
        }
        assert_eq!(tuned.teeth_upper, g.teeth_upper);
        assert_eq!(tuned.skin, g.skin);
    }

    #[test]
    fn a_mirrored_edit_moves_the_other_eye_as_its_mirror_image() {
        let g = generic();
        let mut t = Tuning::default();
        t.right_eye = PartTune {
            translate_mm: [1.5, -0.5, 0.8],
            rotate_deg: [4.0, 10.0, -6.0],
            scale: 0.95,
        };
        t.left_eye = t.right_eye.mirrored();
        let tuned = apply(&g, &t);
        let split = g.right_eye_vertices as usize;
        // The generic's eyes are mirror images (x ↦ −x), vertex for vertex in some order: compare the
        // mirrored right eye with the left eye as point sets (nearest distance).
        let right: Vec<Vec3> = tuned.eyes.positions[..split]
            .iter()
            .map(|p| Vec3::new(-p.x, p.y, p.z))
            .collect();
        let left = &tuned.eyes.positions[split..];
        let worst = right
            .iter()
            .map(|p| left.iter().map(|q| p.distance(*q)).fold(f32::MAX, f32::min))
            .fold(0.0, f32::max);
        assert!(worst < 1e-3, "mirror mismatch {worst} mm");
    }

    #[test]
    fn the_generic_does_not_clip_and_an_eye_pushed_forward_does() {
        let g = generic();
        assert_eq!(clipping(&g), Clipping::default());
        let mut t = Tuning::default();
        t.right_eye.translate_mm = [0.0, -3.0, 4.0];
        let c = clipping(&apply(&g, &t));
        assert_eq!(c.parts.len(), 1, "{c:?}");
        assert_eq!(c.parts[0].0, Part::RightEye);
        assert!(c.parts[0].1 > 0.5, "{c:?}");
        assert!(c.messages()[0].starts_with("Right eye pokes"));
        let mut t = Tuning::default();
        t.lower_teeth.translate_mm = [0.0, 0.0, 12.0];
        let c = clipping(&apply(&g, &t));
        assert!(c.parts.iter().any(|&(p, _)| p == Part::LowerTeeth), "{c:?}");
    }
}
