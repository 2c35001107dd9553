//! The Tune panel: select an eyeball or a teeth row of the adapted model and translate, rotate
//! or scale it with numeric fields (face-frame axes, millimetres and degrees: `model::tune`), mirror edits
//! between the eyes, put a part back where adaptation auto-placed it, and see the clipping check (an
//! eyeball through the lids, teeth through the lips) as it changes.
//!
//! The edits (`Tuning`) are part of the undo state and of the project; the tuned model is derived from
//! the pipeline's output and cached until either changes, and the 3D view, the Animate panel and File >
//! Export all use it.

use super::command::Command;
use super::document::Document;
use super::gizmo_math::{GizmoMode, MAX_ROTATE_DEG, MAX_TRANSLATE_MM, SCALE_RANGE};
use super::view_state::ViewState;
use crate::model::tune::{Part, PartTune, Tuning};

/// The Tune panel.
pub fn tune_panel_ui(
    ui: &mut egui::Ui,
    doc: &Document,
    view: &mut ViewState,
    out: &mut Vec<Command>,
) {
    ui.heading("Tune eyes and teeth");
    if doc.adapted_model().is_none() {
        ui.label(
            "Run the pipeline to the muscles stage first: this panel moves the adapted model's \
             eyes and teeth.",
        );
        return;
    }
    ui.horizontal_wrapped(|ui| {
        for part in Part::ALL {
            ui.selectable_value(&mut view.tune_panel.part, part, part.label());
        }
    });
    let part = view.tune_panel.part;
    ui.horizontal(|ui| {
        for (mode, label) in GizmoMode::ALL {
            ui.selectable_value(&mut view.tune_panel.mode, mode, label);
        }
    });
    ui.weak("Drag an axis of the gizmo in the 3D view (x red, y green, z blue).");
    ui.separator();
    let before = *doc.tuning.get(part);
    let mut edit = before;
    egui::Grid::new("tune_fields")
        .num_columns(4)
        .spacing([6.0, 4.0])
        .show(ui, |ui| {
            ui.label("");
            for axis in ["x (left)", "y (up)", "z (fwd)"] {
                ui.label(axis);
            }
            ui.end_row();
            ui.label("Move (mm)");
            for (k, v) in edit.translate_mm.iter_mut().enumerate() {
                ui.add(
                    egui::DragValue::new(v)
                        .speed(0.05)
                        .range(-MAX_TRANSLATE_MM..=MAX_TRANSLATE_MM)
                        .fixed_decimals(2),
                )
                .on_hover_text(format!(
                    "Move {} along the face's {} axis",
                    part.label(),
                    ["x", "y", "z"][k]
                ));
            }
            ui.end_row();
            ui.label("Rotate (deg)");
            for v in &mut edit.rotate_deg {
                ui.add(
                    egui::DragValue::new(v)
                        .speed(0.2)
                        .range(-MAX_ROTATE_DEG..=MAX_ROTATE_DEG)
                        .fixed_decimals(1),
                );
            }
            ui.end_row();
            ui.label("Scale");
            ui.add(
                egui::DragValue::new(&mut edit.scale)
                    .speed(0.005)
                    .range(SCALE_RANGE)
                    .fixed_decimals(3),
            );
            ui.end_row();
        });
    if edit != before {
        out.push(Command::TunePart {
            part,
            edit,
            mirror: view.tune_panel.mirror,
        });
    }
    if let Some(twin) = part.twin() {
        ui.checkbox(&mut view.tune_panel.mirror, "Mirror eye edits")
            .on_hover_text("An edit of one eye moves the other as its mirror image");
        if ui
            .button(format!(
                "Copy mirrored to the {}",
                twin.label().to_lowercase()
            ))
            .clicked()
        {
            out.push(Command::TunePart {
                part: twin,
                edit: doc.tuning.get(part).mirrored(),
                mirror: false,
            });
        }
    }
    ui.horizontal(|ui| {
        if ui
            .button("Auto-place")
            .on_hover_text("Back to where adaptation placed it")
            .clicked()
        {
            out.push(Command::TunePart {
                part,
                edit: PartTune::default(),
                mirror: view.tune_panel.mirror,
            });
        }
        if ui
            .button("Reset all")
            .on_hover_text("Every eye and teeth row back to where adaptation placed it")
            .clicked()
        {
            // Recorded for undo by the frame, like every panel edit.
            out.push(Command::SetTuning(Tuning::default()));
        }
    });
    ui.separator();
    ui.label("Clipping check");
    let messages = doc
        .tuned
        .as_ref()
        .map(|t| t.clipping.messages())
        .unwrap_or_default();
    if messages.is_empty() {
        ui.label("Nothing pokes through the skin.");
    }
    for m in messages {
        ui.colored_label(ui.visuals().warn_fg_color, m);
    }
}
