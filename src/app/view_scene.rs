//! The 3D view's scene as plain data: the scan, the generic, the skin at the shown stage, eyes, teeth,
//! skull, the muscle overlay and the landmarks, styled as the view's toggles say. No GPU and no UI here,
//! so the scene a state makes can be checked without a window.

use std::sync::Arc;

use glam::{DAffine3, Vec3};

use super::image_pane::MARKER_COLORS;
use super::muscle_overlay::{fig7_overlay, muscle_overlay, muscle_shapes};
use super::session::SessionMeshes;
use super::state::ShownStage;
use super::viewport_state::{AdaptedStyle, JawMeshes, MuscleColors, ScanStyle, Viewport3d};
use crate::geom::TriMesh;
use crate::model::FaceModel;
use crate::render::scene::BACKGROUND;
use crate::render::{Depth, MeshStyle, PointSet, Scene, SceneMesh, Surface};

/// The scene mesh of the adapted skin.
pub const ADAPTED_SKIN: &str = "adapted skin";

/// What the 3D view shows this frame.
pub struct SceneInputs<'a> {
    /// The session's generic and scan.
    pub meshes: &'a SessionMeshes,
    /// The stage the Pipeline panel's selector shows.
    pub shown: ShownStage,
    /// The skin positions to show, with a key that changes when they do.
    pub skin: Option<(usize, &'a [Vec3])>,
    /// Whose eyes, teeth and muscles to show (the generic before a fit, the adapted model after it).
    pub parts_model: Option<Arc<FaceModel>>,
    /// The posed jaw (degrees, model-space transform from rest), while animating with it open.
    pub jaw: Option<(f32, DAffine3)>,
    /// The muscle contractions the overlay is coloured by (empty: at rest).
    pub contractions: Vec<f32>,
    /// The scan's six as placed.
    pub landmarks: [Option<Vec3>; 6],
    /// The scan's colour baked onto the adapted skin, once there is a bake.
    pub baked_albedo: Option<Arc<image::RgbaImage>>,
    /// The key points of Eqs. 2–3 of the scan's six (right eye, left eye, centre, mouth), once placed.
    pub key_points: Option<[Vec3; 4]>,
    /// A skin vertex to mark (picked in the Cylindrical tab), at its shown position.
    pub marked_vertex: Option<Vec3>,
}

/// The 3D view's scene for `inputs`, with `view`'s display choices; what does not change from frame to
/// frame is kept in `view`'s caches.
pub fn scene_for(inputs: &SceneInputs<'_>, view: &mut Viewport3d) -> Scene {
    let mut scene = Scene {
        background: BACKGROUND,
        ..Scene::default()
    };
    let meshes = inputs.meshes;
    // The scan.
    let scan_surface = match view.scan_style {
        ScanStyle::Textured if meshes.scan_texture.is_some() => Surface::Textured,
        ScanStyle::Textured if meshes.scan.colors.is_some() => Surface::VertexColored,
        ScanStyle::Hidden => Surface::Hidden,
        _ => Surface::Shaded(SCAN_CLAY),
    };
    let mut scan = SceneMesh::new(
        "scan",
        meshes.scan.clone(),
        MeshStyle {
            surface: scan_surface,
            ..MeshStyle::default()
        },
    );
    if let Some(texture) = &meshes.scan_texture {
        scan = scan.with_texture(texture.clone());
    }
    scene.meshes.push(scan);
    // The whole generic, in its own frame.
    if view.show_generic {
        let parts = view.generic_parts.get_or_insert_with(|| {
            crate::render::model_scene::model_scene(&meshes.generic, meshes.generic_albedo.clone())
                .meshes
                .into_iter()
                .map(|mut m| {
                    m.name = format!("generic {}", m.name);
                    m.style.alpha = 0.5;
                    m
                })
                .collect()
        });
        scene.meshes.extend(parts.iter().cloned());
    }
    // The skin at the shown stage.
    if let Some((key, positions)) = &inputs.skin {
        let stale = !matches!(&view.skin, Some((k, s, _)) if k == key && *s == inputs.shown);
        if stale && positions.len() == meshes.generic.skin.positions.len() {
            let mut skin = meshes.generic.skin.clone();
            skin.positions = positions.to_vec();
            skin.normals = None;
            view.skin = Some((*key, inputs.shown, Arc::new(skin)));
        }
    }
    // Eyes and teeth: the generic's before a run, the adapted model's after the muscle stage.
    if let Some(model) = &inputs.parts_model {
        let key = Arc::as_ptr(model) as usize;
        if !matches!(&view.parts, Some((k, _)) if *k == key) {
            let parts = crate::render::model_scene::model_scene(model, None)
                .meshes
                .into_iter()
                .filter(|m| m.name != crate::render::model_scene::SKIN)
                .map(|mut m| {
                    m.name = format!("model {}", m.name);
                    m
                })
                .collect();
            view.parts = Some((key, parts));
        }
        // The mandible and the lower teeth follow the posed jaw; the skull layer on demand.
        let jaw = inputs.jaw.map(|(deg, t)| (deg.to_bits(), t));
        let show_skull = view.show_skull;
        let jaw_key = (key, jaw.map_or(0, |(bits, _)| bits), show_skull);
        if (jaw.is_some() || show_skull)
            && view.jaw_meshes.as_ref().map(|(k, _)| *k) != Some(jaw_key)
        {
            let t = jaw.map(|(_, t)| t);
            let meshes = JawMeshes {
                mandible: show_skull.then(|| on_jaw(&model.jaw, t)),
                teeth_lower: t.map(|t| on_jaw(&model.teeth_lower, Some(t))),
            };
            view.jaw_meshes = Some((jaw_key, meshes));
        }
        let (mandible, teeth_lower) = match &view.jaw_meshes {
            Some((k, m)) if *k == jaw_key => (m.mandible.clone(), m.teeth_lower.clone()),
            _ => (None, None),
        };
        if view.adapted_style != AdaptedStyle::Hidden {
            if let Some((_, parts)) = &view.parts {
                let lower = format!("model {}", crate::render::model_scene::TEETH_LOWER);
                for part in parts {
                    let mut part = part.clone();
                    if let (Some(moved), true) = (&teeth_lower, part.name == lower) {
                        part.mesh = moved.clone();
                    }
                    scene.meshes.push(part);
                }
            }
        }
        if show_skull {
            if view.skull.as_ref().map(|(k, _)| *k) != Some(key) {
                let skull = SceneMesh::new("skull", Arc::new(model.skull.clone()), bone_style());
                view.skull = Some((key, skull));
            }
            if let Some((_, skull)) = &view.skull {
                scene.meshes.push(skull.clone());
            }
            if let Some(mandible) = mandible {
                scene
                    .meshes
                    .push(SceneMesh::new("mandible", mandible, bone_style()));
            }
        }
        view.muscle_shapes.clear();
        if view.show_muscles {
            if let Some((_, skin)) = &inputs.skin {
                let depth = if view.muscles_on_top {
                    Depth::OnTop
                } else {
                    Depth::Occluded
                };
                let shapes = muscle_shapes(model, skin);
                let highlight: Vec<usize> = [view.hovered_muscle, view.selected_muscle]
                    .into_iter()
                    .flatten()
                    .collect();
                let (lines, points) = match view.muscle_colors {
                    MuscleColors::Activation => {
                        muscle_overlay(&shapes, &inputs.contractions, &highlight, depth)
                    }
                    MuscleColors::Fig7 => fig7_overlay(model, &shapes, skin, &highlight, depth),
                };
                view.muscle_shapes = shapes;
                scene.lines.extend(lines);
                scene.points.extend(points);
            }
        }
    }
    if let Some((_, _, skin)) = &view.skin {
        let style = match view.adapted_style {
            AdaptedStyle::Heatmap => MeshStyle {
                surface: Surface::Shaded(ADAPTED_CLAY),
                ..MeshStyle::default()
            },
            AdaptedStyle::Shaded => MeshStyle {
                surface: Surface::Shaded(ADAPTED_CLAY),
                ..MeshStyle::default()
            },
            AdaptedStyle::Textured
                if meshes.generic_albedo.is_some() || inputs.baked_albedo.is_some() =>
            {
                MeshStyle {
                    surface: Surface::Textured,
                    ..MeshStyle::default()
                }
            }
            AdaptedStyle::Textured => MeshStyle {
                surface: Surface::Shaded(ADAPTED_CLAY),
                ..MeshStyle::default()
            },
            AdaptedStyle::Wireframe => MeshStyle {
                surface: Surface::Hidden,
                wireframe: Some(WIRE),
                ..MeshStyle::default()
            },
            AdaptedStyle::Hidden => MeshStyle {
                surface: Surface::Hidden,
                ..MeshStyle::default()
            },
        };
        let mut style = style;
        if view.show_skull {
            // The skin turns translucent so the skull layer inside it shows.
            style.alpha = SKIN_OVER_SKULL_ALPHA;
        }
        let mut mesh = SceneMesh::new(ADAPTED_SKIN, skin.clone(), style);
        // The scan's colour baked onto the skin once there is a bake, the generic's before.
        let albedo = inputs.baked_albedo.clone();
        if let Some(albedo) = albedo.or_else(|| meshes.generic_albedo.clone()) {
            mesh = mesh.with_texture(albedo);
        }
        scene.meshes.push(mesh);
    }
    if view.show_landmarks {
        for (index, point) in inputs.landmarks.iter().enumerate() {
            if let Some(point) = point {
                let c = MARKER_COLORS[index];
                scene.points.push(PointSet {
                    positions: vec![*point],
                    color: [
                        f32::from(c.r()) / 255.0,
                        f32::from(c.g()) / 255.0,
                        f32::from(c.b()) / 255.0,
                        1.0,
                    ],
                    size_px: 10.0,
                    depth: Depth::OnTop,
                });
            }
        }
    }
    // The key points in green, as the paper's Fig. 4d/h draws them beside the red landmarks.
    if let (true, Some(keys)) = (view.show_key_points, inputs.key_points) {
        scene.points.push(PointSet {
            positions: keys.to_vec(),
            color: KEY_POINT,
            size_px: 9.0,
            depth: Depth::OnTop,
        });
    }
    if let Some(p) = inputs.marked_vertex {
        scene.points.push(PointSet {
            positions: vec![p],
            color: [1.0, 0.9, 0.3, 1.0],
            size_px: 12.0,
            depth: Depth::OnTop,
        });
    }
    scene
}

/// The key points' colour (Fig. 4d/h).
pub const KEY_POINT: [f32; 4] = [0.27, 0.86, 0.35, 1.0];

/// The adapted skin's clay: a cool tone, so it reads against a warm textured or clay scan.
const ADAPTED_CLAY: [f32; 4] = [0.62, 0.72, 0.86, 1.0];

/// The scan's clay when shaded.
const SCAN_CLAY: [f32; 4] = [0.80, 0.74, 0.68, 1.0];

/// Wireframe colour of the adapted skin.
const WIRE: [f32; 4] = [0.15, 0.85, 1.0, 1.0];

/// Bone, for the translucent skull layer.
const BONE: [f32; 4] = [0.93, 0.89, 0.80, 1.0];

/// Opacity of the skull layer: the skin's inside stays readable through it.
const BONE_ALPHA: f32 = 0.6;

/// Opacity of the skin while the skull layer shows.
const SKIN_OVER_SKULL_ALPHA: f32 = 0.45;

/// The translucent style of the skull layer.
fn bone_style() -> MeshStyle {
    MeshStyle {
        surface: Surface::Shaded(BONE),
        alpha: BONE_ALPHA,
        ..MeshStyle::default()
    }
}

/// `mesh` moved by `jaw` from rest (as it is at rest without one), normals to be recomputed.
fn on_jaw(mesh: &TriMesh, jaw: Option<glam::DAffine3>) -> Arc<TriMesh> {
    let mut m = mesh.clone();
    if let Some(t) = jaw {
        m.map_positions(|p| t.transform_point3(p.as_dvec3()).as_vec3());
    }
    m.normals = None;
    Arc::new(m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::muscle_overlay::{
        FIG7_ATTACHMENT, FIG7_FIBRE, FIG7_INSERTION, FIG7_SKIN, FIG7_SPHINCTER,
    };
    use crate::model::build_generic;

    fn names(scene: &Scene) -> Vec<&str> {
        scene.meshes.iter().map(|m| m.name.as_str()).collect()
    }

    #[test]
    fn the_scene_follows_the_stage_and_the_toggles_without_a_gpu() {
        let generic = Arc::new(build_generic().model);
        let meshes = SessionMeshes {
            generic: generic.clone(),
            generic_albedo: None,
            scan: Arc::new(generic.skin.clone()),
            scan_texture: None,
        };
        let mut moved = generic.skin.positions.clone();
        moved.iter_mut().for_each(|p| p.y += 1.0);
        let landmark = generic.skin.positions[0];
        let inputs = SceneInputs {
            meshes: &meshes,
            shown: ShownStage::Local,
            skin: Some((7, &moved)),
            parts_model: None,
            jaw: None,
            contractions: Vec::new(),
            landmarks: [Some(landmark), None, None, None, None, None],
            baked_albedo: None,
            key_points: None,
            marked_vertex: None,
        };
        let mut view = Viewport3d::default();
        let scene = scene_for(&inputs, &mut view);
        assert_eq!(names(&scene), ["scan", ADAPTED_SKIN]);
        let skin = &scene.meshes[1];
        assert_eq!(
            skin.mesh.positions, moved,
            "the skin shows the stage's positions"
        );
        assert_eq!(skin.style.alpha, 1.0);
        assert_eq!(scene.points.len(), 1, "one landmark marker");
        assert_eq!(scene.points[0].positions, vec![landmark]);

        // The adapted model's parts and the skull layer, the scan hidden.
        view.show_skull = true;
        view.scan_style = ScanStyle::Hidden;
        let inputs = SceneInputs {
            parts_model: Some(generic.clone()),
            ..inputs
        };
        let scene = scene_for(&inputs, &mut view);
        let shown = names(&scene);
        assert!(shown.contains(&"skull"), "{shown:?}");
        assert!(shown.contains(&"mandible"), "{shown:?}");
        assert!(shown.iter().any(|n| n.starts_with("model ")), "{shown:?}");
        assert_eq!(scene.meshes[0].style.surface, Surface::Hidden);
        let skin = scene
            .meshes
            .iter()
            .find(|m| m.name == ADAPTED_SKIN)
            .unwrap();
        assert_eq!(
            skin.style.alpha, SKIN_OVER_SKULL_ALPHA,
            "the skin turns translucent"
        );

        // Fig. 7's muscle points, and the key points of Eqs. 2-3 in green.
        view.show_muscles = true;
        view.muscle_colors = MuscleColors::Fig7;
        let keys = [Vec3::X, Vec3::Y, Vec3::Z, Vec3::ONE];
        let inputs = SceneInputs {
            key_points: Some(keys),
            ..inputs
        };
        let scene = scene_for(&inputs, &mut view);
        let count = |color: [f32; 4]| {
            let sets = scene.points.iter().filter(|p| p.color == color);
            sets.map(|p| p.positions.len()).sum::<usize>()
        };
        let muscles = generic.rig.muscles.len();
        let linear = generic
            .rig
            .muscles
            .iter()
            .filter(|m| matches!(m, crate::io::rig::Muscle::Linear(_)))
            .count();
        let sphincters = muscles - linear;
        assert!(linear > 0 && sphincters > 0);
        assert_eq!(count(FIG7_INSERTION), linear);
        assert_eq!(count(FIG7_ATTACHMENT), linear);
        assert_eq!(count(FIG7_SPHINCTER), 2 * sphincters);
        assert_eq!(count(FIG7_SKIN), linear + 2 * sphincters);
        assert_eq!(count(KEY_POINT), 4);
        assert!(scene.lines.iter().all(|l| l.color == FIG7_FIBRE));
    }
}
