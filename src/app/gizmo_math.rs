//! The Tune gizmo's geometry, free of the editor: the face frame's three axes at a part's pivot, which
//! handle the pointer grabs, and what dragging it along its axis does to the part's edit (Move, Rotate,
//! Scale), within the Tune fields' ranges.

use glam::{Mat3, Vec2, Vec3};

use crate::model::tune::{Part, PartTune};
use crate::render::Camera;

/// What dragging an axis does.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GizmoMode {
    /// Along the axis, millimetres.
    #[default]
    Move,
    /// About the axis, degrees.
    Rotate,
    /// Uniformly about the pivot.
    Scale,
}

impl GizmoMode {
    /// The modes with their labels, in the panel's order.
    pub const ALL: [(GizmoMode, &'static str); 3] = [
        (GizmoMode::Move, "Move (G)"),
        (GizmoMode::Rotate, "Rotate (R)"),
        (GizmoMode::Scale, "Scale (S)"),
    ];
}

/// Axis colours: x red, y green, z blue (Blender's).
pub const AXIS_COLORS: [[f32; 4]; 3] = [
    [0.95, 0.30, 0.30, 1.0],
    [0.45, 0.85, 0.30, 1.0],
    [0.30, 0.55, 1.0, 1.0],
];
/// The axis under the pointer or in hand.
pub const ACTIVE_AXIS: [f32; 4] = [1.0, 0.85, 0.2, 1.0];
/// How close to an axis the pointer must be to grab it, pixels.
const GRAB_RADIUS_PX: f32 = 8.0;
/// Degrees per pixel of horizontal drag when rotating.
const DEG_PER_PX: f32 = 0.3;
/// Relative scale change per pixel of horizontal drag.
const SCALE_PER_PX: f32 = 0.002;

/// The gizmo's frame: the part's pivot, the face axes and the handle length (model units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GizmoFrame {
    /// Where the axes start.
    pub pivot: Vec3,
    /// Columns x, y, z of the face frame.
    pub axes: Mat3,
    /// Handle length.
    pub length: f32,
    /// Millimetres per model unit.
    pub mm_per_unit: f32,
}

impl GizmoFrame {
    /// The end of handle `axis`.
    pub fn tip(&self, axis: usize) -> Vec3 {
        self.pivot + self.axes.col(axis) * self.length
    }
}

/// Range of the translation fields (and the gizmo's moves), millimetres.
pub const MAX_TRANSLATE_MM: f32 = 20.0;
/// Range of the rotation fields, degrees.
pub const MAX_ROTATE_DEG: f32 = 45.0;
/// Range of the scale field.
pub const SCALE_RANGE: std::ops::RangeInclusive<f32> = 0.5..=1.5;

/// A drag of one axis in progress.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisDrag {
    /// The part being edited.
    pub part: Part,
    /// 0, 1, 2: x, y, z.
    pub axis: usize,
    /// What the drag does.
    pub mode: GizmoMode,
    /// The part's edit when the drag started.
    pub start: PartTune,
    /// The pointer when the drag started (points).
    pub start_pointer: egui::Pos2,
    /// The axis's direction on screen (unit, points).
    pub screen_dir: Vec2,
    /// Screen points per model unit along the axis.
    pub points_per_unit: f32,
}

impl AxisDrag {
    /// The edit after dragging the pointer to `pointer`.
    pub fn edit_at(&self, pointer: egui::Pos2, mm_per_unit: f32) -> PartTune {
        let d = pointer - self.start_pointer;
        let d = Vec2::new(d.x, d.y);
        let mut edit = self.start;
        match self.mode {
            GizmoMode::Move => {
                let along = d.dot(self.screen_dir) / self.points_per_unit.max(1e-6);
                edit.translate_mm[self.axis] = (self.start.translate_mm[self.axis]
                    + along * mm_per_unit)
                    .clamp(-MAX_TRANSLATE_MM, MAX_TRANSLATE_MM);
            }
            GizmoMode::Rotate => {
                edit.rotate_deg[self.axis] = (self.start.rotate_deg[self.axis] + d.x * DEG_PER_PX)
                    .clamp(-MAX_ROTATE_DEG, MAX_ROTATE_DEG);
            }
            GizmoMode::Scale => {
                edit.scale = (self.start.scale * (1.0 + d.x * SCALE_PER_PX))
                    .clamp(*SCALE_RANGE.start(), *SCALE_RANGE.end());
            }
        }
        edit
    }

    /// What the drag has done so far, for the label beside the pointer.
    pub fn describe(&self, edit: &PartTune) -> String {
        let axis = ["x", "y", "z"][self.axis];
        match self.mode {
            GizmoMode::Move => format!(
                "move {axis} {:+.2} mm",
                edit.translate_mm[self.axis] - self.start.translate_mm[self.axis]
            ),
            GizmoMode::Rotate => format!(
                "rotate {axis} {:+.1} deg",
                edit.rotate_deg[self.axis] - self.start.rotate_deg[self.axis]
            ),
            GizmoMode::Scale => format!("scale {:.3}", edit.scale),
        }
    }
}

/// The distance in pixels from `p` to the segment `a`–`b`.
pub fn distance_to_segment(p: Vec2, a: Vec2, b: Vec2) -> f32 {
    let ab = b - a;
    let t = if ab.length_squared() > 0.0 {
        ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + ab * t)
}

/// Projects model points into the view's rectangle, in points.
pub struct ViewProjection {
    /// The camera of the view.
    pub camera: Camera,
    /// The view's rectangle, points.
    pub rect: egui::Rect,
    /// The view's size, pixels.
    pub size: (u32, u32),
}

impl ViewProjection {
    /// Where `p` appears, in window points.
    pub fn point(&self, p: Vec3) -> Option<Vec2> {
        let px = self.camera.project(p, self.size)?;
        let ppp = self.size.0 as f32 / self.rect.width().max(1.0);
        Some(Vec2::new(self.rect.min.x, self.rect.min.y) + px / ppp)
    }
}

/// The handle of `frame` within the grab radius of `pointer`, nearest first.
pub fn grab_axis(frame: &GizmoFrame, view: &ViewProjection, pointer: Vec2) -> Option<usize> {
    let origin = view.point(frame.pivot)?;
    (0..3)
        .filter_map(|axis| {
            let tip = view.point(frame.tip(axis))?;
            let d = distance_to_segment(pointer, origin, tip);
            (d <= GRAB_RADIUS_PX).then_some((d, axis))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, axis)| axis)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn drag(mode: GizmoMode, axis: usize) -> AxisDrag {
        AxisDrag {
            part: Part::LeftEye,
            axis,
            mode,
            start: PartTune::default(),
            start_pointer: egui::pos2(100.0, 100.0),
            screen_dir: Vec2::new(1.0, 0.0),
            points_per_unit: 50.0,
        }
    }

    #[test]
    fn dragging_an_axis_moves_turns_or_scales_along_it_within_the_fields_ranges() {
        // 25 points right along a handle drawn 50 points per unit, at 2 mm per unit: 1 mm.
        let moved = drag(GizmoMode::Move, 2).edit_at(egui::pos2(125.0, 140.0), 2.0);
        assert_eq!(moved.translate_mm, [0.0, 0.0, 1.0]);
        assert_eq!(moved.rotate_deg, [0.0; 3]);
        let far = drag(GizmoMode::Move, 0).edit_at(egui::pos2(9000.0, 100.0), 2.0);
        assert_eq!(far.translate_mm[0], MAX_TRANSLATE_MM);
        let turned = drag(GizmoMode::Rotate, 1).edit_at(egui::pos2(110.0, 100.0), 2.0);
        assert!((turned.rotate_deg[1] - 3.0).abs() < 1e-5);
        assert_eq!(turned.translate_mm, [0.0; 3]);
        let scaled = drag(GizmoMode::Scale, 0).edit_at(egui::pos2(150.0, 100.0), 2.0);
        assert!((scaled.scale - 1.1).abs() < 1e-5);
        assert_eq!(drag(GizmoMode::Move, 2).describe(&moved), "move z +1.00 mm");
    }

    #[test]
    fn distance_to_a_segment_clamps_to_its_ends() {
        let (a, b) = (Vec2::ZERO, Vec2::new(10.0, 0.0));
        assert_eq!(distance_to_segment(Vec2::new(5.0, 3.0), a, b), 3.0);
        assert_eq!(distance_to_segment(Vec2::new(14.0, 3.0), a, b), 5.0);
        assert_eq!(distance_to_segment(Vec2::new(1.0, 1.0), a, a), 2f32.sqrt());
    }
}
