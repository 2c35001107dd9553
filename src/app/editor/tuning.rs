//! The Tune panel's model: the adapted model with the eye and teeth edits applied.

use super::Editor;
use crate::model::tune::{Clipping, Tuning};
use crate::model::FaceModel;
use std::sync::Arc;

impl Editor {
    /// The adapted model as the user tuned it (the pipeline's own while nothing is tuned), once the
    /// pipeline has reached the muscle stage.
    pub fn adapted_model(&self) -> Option<Arc<FaceModel>> {
        self.doc.adapted_model()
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
        self.doc.refresh_tuned();
        let after = self.edit_state();
        self.undo.observe(&before, &after, false);
    }

    /// Where the Tune gizmo drew the middle of handle `axis` at the last frame, in window points.
    pub fn gizmo_handle_on_screen(&self, axis: usize) -> Option<egui::Pos2> {
        crate::app::gizmo::gizmo_handle_on_screen(&self.doc, &self.view, axis)
    }

    /// The heatmap's figures, while it is shown.
    pub fn fit_heat(&self) -> Option<Arc<crate::app::heatmap::FitHeat>> {
        crate::app::viewport::fit_heat(&self.view)
    }
}
