//! Files dropped on the window open as what their names say: a project, a generic model folder, a
//! scan (with an image dropped beside it as its texture), a reflectance image, landmarks or an
//! animation script. Several dropped at once open one after another, the session's files before
//! what is placed on them, so a scan dropped with its landmarks gets them.

use std::path::PathBuf;

use super::drop_plan::{plan_drop, DroppedOpen};
use super::editor::Editor;
use super::state::Level;

impl Editor {
    /// Queues what was dropped on the window this frame and opens the next queued file once no other
    /// open is in flight; shows where to drop while files hover over the window.
    pub(super) fn dropped_files_ui(&mut self, ctx: &egui::Context, time: f64) {
        let (hovering, dropped) = ctx.input(|i| {
            let dropped: Vec<PathBuf> = i
                .raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .collect();
            (!i.raw.hovered_files.is_empty(), dropped)
        });
        if !dropped.is_empty() {
            let (opens, refused) = plan_drop(&dropped);
            for message in refused {
                self.notify(Level::Error, message, None, time);
            }
            self.jobs.dropped.extend(opens);
        }
        if self.jobs.opening.is_none() && !self.jobs.dropped.is_empty() {
            let next = self.jobs.dropped.remove(0);
            self.open_file_with(next.kind, &next.path, next.texture, time);
        }
        if !self.jobs.dropped.is_empty() {
            ctx.request_repaint();
        }
        if hovering {
            let rect = ctx.content_rect();
            let painter = ctx.layer_painter(egui::LayerId::new(
                egui::Order::Foreground,
                egui::Id::unique("drop_hint"),
            ));
            painter.rect_filled(rect, 0.0, egui::Color32::from_black_alpha(160));
            painter.text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "Drop to open: a scan (with its texture), a project, landmarks or a script",
                egui::FontId::proportional(20.0),
                egui::Color32::WHITE,
            );
        }
    }

    /// The dropped files still waiting to open.
    pub fn dropped_queue(&self) -> &[DroppedOpen] {
        &self.jobs.dropped
    }
}
