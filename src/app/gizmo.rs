//! The Tune panel's gizmo in the 3D view: the selected eyeball or teeth row shows the face
//! frame's three axes at its pivot (x red, y green, z blue, `model::tune`); dragging an axis moves the
//! part along it (Move), turns it about it (Rotate) or scales it (Scale), with the axis drawn through
//! the pivot and the value beside the pointer while the drag lasts. G, R and S over the view pick the
//! mode, as in Blender. A drag is one undo step, and the mirror lock applies as in the fields.

use glam::Vec2;

use super::command::Command;
use super::document::Document;
use super::gizmo_math::{
    grab_axis, AxisDrag, GizmoFrame, GizmoMode, ViewProjection, ACTIVE_AXIS, AXIS_COLORS,
};
use super::view_state::ViewState;
use crate::model::tune::{self, Part};
use crate::render::{Depth, LineSet, PointSet};

/// Where the Tune gizmo drew the middle of handle `axis` at the last frame, in window points.
pub fn gizmo_handle_on_screen(doc: &Document, view: &ViewState, axis: usize) -> Option<egui::Pos2> {
    let frame = gizmo_frame(doc, view)?;
    view.view3d
        .on_screen((frame.pivot + frame.tip(axis.min(2))) * 0.5)
}

/// The gizmo of the Tune panel's part on the tuned model, while the Tune panel is open.
pub fn gizmo_frame(doc: &Document, view: &ViewState) -> Option<GizmoFrame> {
    if view.side_panel != super::state::SidePanel::Tune {
        return None;
    }
    let model = doc.adapted_model()?;
    let (axes, mm_per_unit) = tune::face_frame(&model)?;
    let part = view.tune_panel.part;
    let length = match part {
        Part::RightEye | Part::LeftEye => {
            let name = if part == Part::RightEye {
                "right"
            } else {
                "left"
            };
            model
                .rig
                .eyes
                .iter()
                .find(|e| e.name == name)
                .map(|e| e.radius * 2.5)
        }
        _ => None,
    }
    .unwrap_or(15.0 / mm_per_unit);
    Some(GizmoFrame {
        pivot: tune::pivot(&model, part),
        axes,
        length,
        mm_per_unit,
    })
}

/// The gizmo's lines for this frame's scene: three handles (the active one highlighted) and, while
/// dragging, the constraint axis through the pivot.
pub fn gizmo_overlay(doc: &Document, view: &ViewState) -> (Vec<LineSet>, Vec<PointSet>) {
    let Some(frame) = gizmo_frame(doc, view) else {
        return (Vec::new(), Vec::new());
    };
    let active = view.tune_drag.map(|d| d.axis).or(view.view3d.hovered_axis);
    let mut lines: Vec<LineSet> = (0..3)
        .map(|axis| LineSet {
            segments: vec![[frame.pivot, frame.tip(axis)]],
            color: if active == Some(axis) {
                ACTIVE_AXIS
            } else {
                AXIS_COLORS[axis]
            },
            width_px: if active == Some(axis) { 5.0 } else { 3.5 },
            depth: Depth::OnTop,
        })
        .collect();
    if let Some(drag) = view.tune_drag {
        let dir = frame.axes.col(drag.axis) * frame.length * 12.0;
        lines.push(LineSet {
            segments: vec![[frame.pivot - dir, frame.pivot + dir]],
            color: AXIS_COLORS[drag.axis],
            width_px: 1.0,
            depth: Depth::OnTop,
        });
    }
    let points = vec![PointSet {
        positions: vec![frame.pivot],
        color: [1.0, 1.0, 1.0, 1.0],
        size_px: 7.0,
        depth: Depth::OnTop,
    }];
    (lines, points)
}

/// The gizmo's input for this frame: grabbing, dragging and releasing a handle, and the mode keys;
/// a drag's edit is pushed to `out`. While it holds the pointer (the view then does not orbit) it
/// returns what the drag did and where to say so, beside the pointer.
pub fn gizmo_input(
    ui: &egui::Ui,
    doc: &Document,
    state: &mut ViewState,
    response: &egui::Response,
    view: Option<&ViewProjection>,
    out: &mut Vec<Command>,
) -> Option<(egui::Pos2, String)> {
    let Some(frame) = gizmo_frame(doc, state) else {
        state.tune_drag = None;
        state.view3d.hovered_axis = None;
        return None;
    };
    if response.hovered() {
        let keys = [
            (super::shortcuts::GIZMO_MOVE, GizmoMode::Move),
            (super::shortcuts::GIZMO_ROTATE, GizmoMode::Rotate),
            (super::shortcuts::GIZMO_SCALE, GizmoMode::Scale),
        ];
        for (key, mode) in keys {
            if ui.input(|i| i.key_pressed(key) && i.modifiers.is_none()) {
                state.tune_panel.mode = mode;
            }
        }
    }
    let pointer = response.interact_pointer_pos().or(response.hover_pos());
    let grabbed = match (view, pointer) {
        (Some(view), Some(p)) => grab_axis(&frame, view, Vec2::new(p.x, p.y)),
        _ => None,
    };
    if state.tune_drag.is_none() {
        state.view3d.hovered_axis = grabbed;
    }
    let primary = response.dragged_by(egui::PointerButton::Primary);
    if response.drag_started_by(egui::PointerButton::Primary) {
        // A drag starts once the pointer has travelled a little: measure it from the press.
        let start = ui
            .input(|i| i.pointer.press_origin())
            .or(response.interact_pointer_pos());
        let axis = match (view, start) {
            (Some(view), Some(p)) => grab_axis(&frame, view, Vec2::new(p.x, p.y)),
            _ => None,
        };
        if let (Some(axis), Some(view), Some(start)) = (axis, view, start) {
            let (Some(o), Some(t)) = (view.point(frame.pivot), view.point(frame.tip(axis))) else {
                return None;
            };
            let along = t - o;
            let part = state.tune_panel.part;
            state.tune_drag = Some(AxisDrag {
                part,
                axis,
                mode: state.tune_panel.mode,
                start: *doc.tuning.get(part),
                start_pointer: start,
                screen_dir: along.normalize_or_zero(),
                points_per_unit: along.length() / frame.length.max(1e-9),
            });
        }
    }
    let drag = state.tune_drag?;
    if !primary && !response.drag_started() {
        state.tune_drag = None;
        return None;
    }
    let p = response
        .interact_pointer_pos()
        .unwrap_or(drag.start_pointer);
    let edit = drag.edit_at(p, frame.mm_per_unit);
    if edit != *doc.tuning.get(drag.part) {
        out.push(Command::TunePart {
            part: drag.part,
            edit,
            mirror: state.tune_panel.mirror,
        });
        // The Tune panel's fields drew before this change: show it in them next frame.
        ui.ctx().request_repaint();
    }
    Some((p, drag.describe(&edit)))
}
