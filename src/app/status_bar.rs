//! The status bar: frame time, scan triangles, adapted vertices, last pipeline time, the newest message
//! that is not a warning (those are in the Notices area).

use super::editor::Editor;
use super::state::Level;

impl Editor {
    /// The bottom bar.
    pub(super) fn status_bar_ui(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            ui.monospace(format!(
                "frame {}",
                self.ms_text(f64::from(self.view.frame_ms), 5)
            ));
            ui.separator();
            ui.monospace(format!(
                "scan {} triangles",
                self.doc.session.scan_triangles
            ));
            ui.separator();
            match &self.doc.output {
                Some(out) => {
                    ui.monospace(format!("adapted {} vertices", out.skin_vertices));
                    ui.separator();
                    ui.monospace(format!("pipeline {}", self.ms_text(out.total_ms, 1)));
                }
                None => {
                    ui.monospace("not adapted yet");
                }
            }
            ui.separator();
            if let Some(path) = self.opening() {
                // A large scan takes seconds to read and index; the editor stays usable meanwhile.
                ui.spinner();
                ui.label(format!("loading {}...", path.display()));
                ui.separator();
            }
            if self.baking() {
                ui.spinner();
                ui.label("baking the skin's texture...");
                ui.separator();
            } else if let Some(fidelity) = self.jobs.skin_bake.shown().and_then(|b| b.fidelity) {
                // How closely the baked skin shows the scan's colour (0–255 differences).
                ui.monospace(format!(
                    "texture median {:.1}, {:.2} % off",
                    fidelity.median,
                    100.0 * fidelity.bad_fraction
                ))
                .on_hover_text(
                    "The colour the adapted skin shows against the scan's own at the nearest \
                     point: the median difference (0-255) and the share of the surface off by \
                     more than 60",
                );
                ui.separator();
            }
            if let Some(text) = self.export_progress_text() {
                ui.spinner();
                ui.label(text);
                ui.separator();
            }
            // Warnings are listed in the Notices area above; the bar keeps what happened and errors.
            if let Some(notice) = self
                .view
                .notices
                .iter()
                .rev()
                .find(|n| n.level != Level::Warning)
            {
                let color = match notice.level {
                    Level::Info => ui.visuals().text_color(),
                    Level::Warning => ui.visuals().warn_fg_color,
                    Level::Error => ui.visuals().error_fg_color,
                };
                ui.colored_label(color, &notice.text);
            }
        });
    }
}
