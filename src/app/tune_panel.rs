//! The Tune panel: select an eyeball or a teeth row of the adapted model and translate, rotate
//! or scale it with numeric fields (face-frame axes, millimetres and degrees: `model::tune`), mirror edits
//! between the eyes, put a part back where adaptation auto-placed it, and see the clipping check (an
//! eyeball through the lids, teeth through the lips) as it changes.
//!
//! The edits (`Tuning`) are part of the undo state and of the project; the tuned model is derived from
//! the pipeline's output and cached until either changes, and the 3D view, the Animate panel and File >
//! Export all use it.

use std::sync::Arc;

use super::editor::Editor;
use super::gizmo_math::{GizmoMode, MAX_ROTATE_DEG, MAX_TRANSLATE_MM, SCALE_RANGE};
use super::state::TunedModel;
use crate::model::tune::{self, Clipping, Part, PartTune, Tuning};
use crate::model::FaceModel;

impl Editor {
    /// The adapted model as the user tuned it (the pipeline's own while nothing is tuned), once the
    /// pipeline has reached the muscle stage.
    pub fn adapted_model(&self) -> Option<Arc<FaceModel>> {
        let model = self.doc.output.as_ref()?.model.clone()?;
        match &self.doc.tuned {
            Some(t) if t.source == Arc::as_ptr(&model) as usize && t.tuning == self.doc.tuning => {
                Some(t.model.clone())
            }
            _ => Some(model),
        }
    }

    /// The clipping check of the tuned model (empty before a fit).
    pub fn clipping(&self) -> Option<&Clipping> {
        self.doc.tuned.as_ref().map(|t| &t.clipping)
    }

    /// The eye and teeth edits.
    pub fn tuning(&self) -> &Tuning {
        &self.doc.tuning
    }

    /// Replaces the eye and teeth edits (an undoable edit, like one made in the panel).
    pub fn set_tuning(&mut self, tuning: Tuning) {
        let before = self.edit_state();
        self.doc.tuning = tuning;
        self.refresh_tuned();
        let after = self.edit_state();
        self.undo.observe(&before, &after, false);
    }

    /// Rebuilds the tuned model when the pipeline's model or the tuning changed.
    pub(super) fn refresh_tuned(&mut self) {
        let Some(model) = self.doc.output.as_ref().and_then(|o| o.model.clone()) else {
            self.doc.tuned = None;
            return;
        };
        let source = Arc::as_ptr(&model) as usize;
        if matches!(&self.doc.tuned, Some(t) if t.source == source && t.tuning == self.doc.tuning) {
            return;
        }
        // An untuned model stays the pipeline's own Arc, so nothing downstream rebuilds.
        let tuned = if self.doc.tuning.is_identity() {
            model
        } else {
            Arc::new(tune::apply(&model, &self.doc.tuning))
        };
        let clipping = tune::clipping(&tuned);
        self.doc.tuned = Some(TunedModel {
            source,
            tuning: self.doc.tuning,
            model: tuned,
            clipping,
        });
    }

    pub(super) fn tune_panel_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("Tune eyes and teeth");
        if self.adapted_model().is_none() {
            ui.label(
                "Run the pipeline to the muscles stage first: this panel moves the adapted model's \
                 eyes and teeth.",
            );
            return;
        }
        ui.horizontal_wrapped(|ui| {
            for part in Part::ALL {
                ui.selectable_value(&mut self.view.tune_panel.part, part, part.label());
            }
        });
        let part = self.view.tune_panel.part;
        ui.horizontal(|ui| {
            for (mode, label) in GizmoMode::ALL {
                ui.selectable_value(&mut self.view.tune_panel.mode, mode, label);
            }
        });
        ui.weak("Drag an axis of the gizmo in the 3D view (x red, y green, z blue).");
        ui.separator();
        let before = *self.doc.tuning.get(part);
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
            self.set_part(part, edit);
        }
        if let Some(twin) = part.twin() {
            ui.checkbox(&mut self.view.tune_panel.mirror, "Mirror eye edits")
                .on_hover_text("An edit of one eye moves the other as its mirror image");
            if ui
                .button(format!(
                    "Copy mirrored to the {}",
                    twin.label().to_lowercase()
                ))
                .clicked()
            {
                *self.doc.tuning.get_mut(twin) = self.doc.tuning.get(part).mirrored();
                self.refresh_tuned();
            }
        }
        ui.horizontal(|ui| {
            if ui
                .button("Auto-place")
                .on_hover_text("Back to where adaptation placed it")
                .clicked()
            {
                self.set_part(part, PartTune::default());
            }
            if ui
                .button("Reset all")
                .on_hover_text("Every eye and teeth row back to where adaptation placed it")
                .clicked()
            {
                // Recorded for undo by the frame, like every panel edit.
                self.doc.tuning = Tuning::default();
                self.refresh_tuned();
            }
        });
        ui.separator();
        ui.label("Clipping check");
        let messages = self.clipping().map(Clipping::messages).unwrap_or_default();
        if messages.is_empty() {
            ui.label("Nothing pokes through the skin.");
        }
        for m in messages {
            ui.colored_label(ui.visuals().warn_fg_color, m);
        }
    }

    /// Sets one part's edit, and with the mirror lock its twin's mirror image.
    pub(super) fn set_part(&mut self, part: Part, edit: PartTune) {
        *self.doc.tuning.get_mut(part) = edit;
        if self.view.tune_panel.mirror {
            if let Some(twin) = part.twin() {
                *self.doc.tuning.get_mut(twin) = edit.mirrored();
            }
        }
        self.refresh_tuned();
    }
}
