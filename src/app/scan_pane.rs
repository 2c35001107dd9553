//! The scan side of the Landmarks view: which image the right pane shows (the reflectance image, or
//! the scan's own render, `scan_render`), the render's orbit, where placed landmarks appear on either,
//! placing a landmark from a 3D point (a click in the 3D view, a `points3d` file), and landmark files
//! applied from the command line.

use super::command::Command;
use super::document::Document;
use super::jobs::Jobs;
use super::scan_view::pane_mode;
use super::state::ScanPaneMode;
use super::view_state::ViewState;

/// The scan pane's header controls: Image | Render where both exist, Front for the render.
pub fn scan_pane_header_ui(
    ui: &mut egui::Ui,
    doc: &Document,
    jobs: &Jobs,
    view: &mut ViewState,
    out: &mut Vec<Command>,
) {
    ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
        let mode = pane_mode(&doc.session, view.scan_pane_choice);
        if mode == ScanPaneMode::Render {
            let front = ui
                .small_button("Front")
                .on_hover_text("Turn the render back to the front view");
            if front.clicked() {
                out.push(Command::ScanRenderFront);
            }
            if scan_render_busy(doc, jobs) {
                ui.spinner();
            }
        }
        if doc.session.scan.is_some() && doc.session.scan_render.is_some() {
            let mut choice = mode;
            ui.selectable_value(&mut choice, ScanPaneMode::Render, "Render")
                .on_hover_text("The scan rendered: orbit with a right or middle drag, or Alt+drag");
            ui.selectable_value(&mut choice, ScanPaneMode::Image, "Image")
                .on_hover_text("The scan's reflectance image");
            view.set_scan_pane_choice(choice);
        }
    });
}

/// True while a view of the scan's render is being made.
pub fn scan_render_busy(doc: &Document, jobs: &Jobs) -> bool {
    jobs.scan_orbit.busy()
        || doc
            .session
            .scan_render
            .as_ref()
            .is_some_and(|r| r.shown.orbit != jobs.scan_orbit.wanted)
}
