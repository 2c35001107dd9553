//! The 3D viewport tab.

use super::editor::Editor;

impl Editor {
    /// The 3D view.
    pub(super) fn viewport_ui(&mut self, ui: &mut egui::Ui) {
        ui.label(format!("showing: {}", self.shown.label()));
    }
}
