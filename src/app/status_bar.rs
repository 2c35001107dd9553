//! The status bar: frame time, scan triangles, adapted vertices, which fit is on screen and its time,
//! the fit running, the newest message that is not a warning (those are in the Notices area).

use super::document::Document;
use super::jobs::Jobs;
use super::state::Level;
use super::view_state::ViewState;

/// The bottom bar.
pub fn status_bar_ui(ui: &mut egui::Ui, doc: &Document, jobs: &Jobs, view: &ViewState) {
    ui.horizontal(|ui| {
        ui.monospace(format!(
            "frame {}",
            view.ms_text(f64::from(view.frame_ms), 5)
        ));
        ui.separator();
        ui.monospace(format!("scan {} triangles", doc.session.scan_triangles));
        ui.separator();
        match &doc.output {
            Some(out) => {
                ui.monospace(format!("adapted {} vertices", out.skin_vertices));
                ui.separator();
                ui.monospace(format!(
                    "{} {}",
                    out.fit.label(),
                    view.ms_text(out.total_ms, 1)
                ))
                .on_hover_text("The fit on screen and its pipeline time");
            }
            None => {
                ui.monospace("not adapted yet");
            }
        }
        ui.separator();
        if let Some(fit) = jobs.runner.running() {
            ui.spinner();
            ui.label(format!("{} running...", fit.label()));
            ui.separator();
        }
        if let Some(opening) = &jobs.opening {
            let path = &opening.path;
            // A large scan takes seconds to read and index; the editor stays usable meanwhile.
            ui.spinner();
            ui.label(format!("loading {}...", path.display()));
            ui.separator();
        }
        if jobs.skin_bake.busy() {
            ui.spinner();
            ui.label("baking the skin's texture...");
            ui.separator();
        } else if let Some(fidelity) = jobs.skin_bake.shown().and_then(|b| b.fidelity) {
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
        if let Some(text) = jobs.export.as_ref().map(|e| e.progress_text()) {
            ui.spinner();
            ui.label(text);
            ui.separator();
        }
        // Warnings are listed in the Notices area above; the bar keeps what happened and errors.
        if let Some(notice) = view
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
