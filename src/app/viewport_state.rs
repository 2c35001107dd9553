//! The 3D view's state: camera, display toggles, the meshes and GPU resources it keeps between
//! frames, the muscle hover and selection.

use std::sync::Arc;

use glam::Vec3;

use super::gizmo_math::ViewProjection;
use super::heatmap::FitHeat;
use super::muscle_overlay::MuscleShape;
use super::state::ShownStage;
use crate::geom::bvh::MeshBvh;
use crate::geom::TriMesh;
use crate::render::{Camera, SceneMesh, ViewPreset, ViewTarget};

/// How the scan is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScanStyle {
    /// In its own colour: its reflectance image, else its vertex colours (else clay).
    Textured,
    /// Clay-shaded.
    Shaded,
    /// Not drawn.
    Hidden,
}

/// How the adapted skin (or the generic's, before a run) is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AdaptedStyle {
    /// Clay-shaded in a colour that stands apart from the scan.
    Shaded,
    /// With the generic's albedo (same topology, same UVs).
    Textured,
    /// Edges only, over whatever is behind.
    Wireframe,
    /// Coloured by each vertex's distance to the scan (fit quality), with a legend and histogram.
    Heatmap,
    /// Not drawn.
    Hidden,
}

/// What colours the muscle overlay.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MuscleColors {
    /// Each muscle by its activation, blue at rest to red at full contraction.
    #[default]
    Activation,
    /// The paper's Fig. 7: insertions red, attachments green, sphincter axis points yellow, their skin
    /// points azure, central fibres blue.
    Fig7,
}

/// What rides on the mandible, moved to one jaw opening: the lower teeth (while the jaw is open) and
/// the mandible itself (while the skull layer shows). Rebuilt as the jaw moves, so only what is drawn.
pub(super) struct JawMeshes {
    pub(super) mandible: Option<Arc<TriMesh>>,
    pub(super) teeth_lower: Option<Arc<TriMesh>>,
}

/// The view's GPU side, made once the window's device is known, and its egui texture.
pub(super) struct ViewportGpu {
    pub(super) target: ViewTarget,
    pub(super) texture: egui::TextureId,
}

/// The 3D view's state.
pub struct Viewport3d {
    /// The camera; `None` until the first frame frames the scene.
    pub camera: Option<Camera>,
    /// Scan display.
    pub scan_style: ScanStyle,
    /// Show the whole generic model (skin, eyes, teeth) in its own coordinates.
    pub show_generic: bool,
    /// Adapted skin display.
    pub adapted_style: AdaptedStyle,
    /// Landmark markers (the scan's six as picked).
    pub show_landmarks: bool,
    /// A view direction to turn to (and frame) at the next frame.
    pub preset: Option<ViewPreset>,
    /// The muscle overlay (lines, ellipses, attachment and insertion points).
    pub show_muscles: bool,
    /// The overlay drawn over the skin (x-ray) rather than hidden by it.
    pub muscles_on_top: bool,
    /// The skull and mandible as a translucent layer.
    pub show_skull: bool,
    /// What colours the muscle overlay.
    pub muscle_colors: MuscleColors,
    /// The key points of Eqs. 2–3 of the scan's landmarks.
    pub show_key_points: bool,
    /// A skin vertex picked in the Cylindrical tab, marked in the view.
    pub selected_vertex: Option<usize>,
    /// The Tune gizmo's axis under the pointer.
    pub hovered_axis: Option<usize>,
    /// The muscle under the pointer (by rig index), named beside it.
    pub hovered_muscle: Option<usize>,
    /// The muscle clicked in the view, selected in the Animate panel's list.
    pub selected_muscle: Option<usize>,
    /// The Animate panel scrolls the selected muscle's slider into view once.
    pub(super) scroll_to_muscle: bool,
    /// This frame's muscle shapes, for picking.
    pub(super) muscle_shapes: Vec<MuscleShape>,
    /// The skull layer of the model in the key (it does not move with the jaw).
    pub(super) skull: Option<(usize, SceneMesh)>,
    /// Mandible and lower teeth for the model, jaw opening and skull toggle in the key.
    pub(super) jaw_meshes: Option<((usize, u32, bool), JawMeshes)>,
    pub(super) gpu: Option<ViewportGpu>,
    /// The skin mesh for the shown stage, rebuilt when the stage or the result changes.
    pub(super) skin: Option<(usize, ShownStage, Arc<TriMesh>)>,
    /// The generic's parts, built once.
    pub(super) generic_parts: Option<Vec<SceneMesh>>,
    /// Eyes and teeth of the model the shown stage belongs to, keyed by that model's address.
    pub(super) parts: Option<(usize, Vec<SceneMesh>)>,
    /// Why the view cannot draw, shown in its place.
    pub(super) problem: Option<String>,
    /// The scan's BVH for the heatmap, keyed by the scan's address.
    pub(super) scan_bvh: Option<(usize, Arc<MeshBvh>)>,
    /// The heatmap of the shown skin, keyed like `skin`, with the coloured mesh.
    pub(super) heat: Option<(usize, Arc<FitHeat>, Arc<TriMesh>)>,
    /// The view's size in pixels at its last frame (what File > Save screenshot renders at).
    pub(super) last_size: Option<(u32, u32)>,
    /// The view's rectangle (points) and camera at its last frame.
    pub(super) last_view: Option<(egui::Rect, Camera)>,
}

impl Default for Viewport3d {
    fn default() -> Self {
        Self {
            camera: None,
            scan_style: ScanStyle::Shaded,
            show_generic: false,
            adapted_style: AdaptedStyle::Wireframe,
            show_landmarks: true,
            preset: None,
            show_muscles: false,
            muscles_on_top: true,
            show_skull: false,
            muscle_colors: MuscleColors::default(),
            show_key_points: true,
            selected_vertex: None,
            hovered_axis: None,
            hovered_muscle: None,
            selected_muscle: None,
            scroll_to_muscle: false,
            muscle_shapes: Vec::new(),
            skull: None,
            jaw_meshes: None,
            gpu: None,
            skin: None,
            generic_parts: None,
            parts: None,
            problem: None,
            scan_bvh: None,
            heat: None,
            last_size: None,
            last_view: None,
        }
    }
}

impl Viewport3d {
    /// Where the overlay drew the muscle called `name` at the last frame: the middle of its line (a
    /// sphincter: of its first segment), in window points. `None` when the overlay is off or the
    /// muscle is not in view.
    pub fn muscle_on_screen(&self, name: &str) -> Option<egui::Pos2> {
        let shape = self.muscle_shapes.iter().find(|s| s.name == name)?;
        let [a, b] = *shape.segments.first()?;
        self.on_screen((a + b) * 0.5)
    }

    /// Where the model point `p` appeared at the last frame, in window points, if inside the view.
    pub fn on_screen(&self, p: Vec3) -> Option<egui::Pos2> {
        let view = self.last_projection()?;
        let p = view.point(p)?;
        let pos = egui::pos2(p.x, p.y);
        view.rect.contains(pos).then_some(pos)
    }

    /// The last frame's camera, rectangle and size.
    pub(super) fn last_projection(&self) -> Option<ViewProjection> {
        let (rect, camera) = self.last_view?;
        Some(ViewProjection {
            camera,
            rect,
            size: self.last_size?,
        })
    }

    /// The BVH of `scan`, built at the first call for it (the heatmap and clicks on the scan).
    pub(super) fn scan_bvh_for(&mut self, scan: &Arc<TriMesh>) -> Arc<MeshBvh> {
        let key = Arc::as_ptr(scan) as usize;
        match &self.scan_bvh {
            Some((k, bvh)) if *k == key => bvh.clone(),
            _ => {
                let bvh = Arc::new(MeshBvh::from_mesh(scan));
                self.scan_bvh = Some((key, bvh.clone()));
                bvh
            }
        }
    }

    /// Drops what was built for the old scan: the camera frames the new one at the next frame.
    pub fn forget_scan(&mut self) {
        self.scan_bvh = None;
        self.heat = None;
        self.camera = None;
        self.skin = None;
        self.parts = None;
    }

    /// Drops what was built from the old generic model.
    pub fn forget_generic(&mut self) {
        self.skin = None;
        self.parts = None;
        self.generic_parts = None;
    }
}
