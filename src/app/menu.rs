//! The menu bar, the open-file prompt (a typed path, with a Browse… button for the system dialog where
//! one is available), Recent files and Help > Shortcuts.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::editor::{Editor, Tab};
use super::state::Level;

/// What a file is opened as.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OpenKind {
    /// The scan's reflectance image (PNG or JPEG): the right landmark pane.
    Reflectance,
}

impl OpenKind {
    /// The menu item's text.
    pub fn label(self) -> &'static str {
        match self {
            OpenKind::Reflectance => "Open reflectance image...",
        }
    }
}

/// The open-file prompt's state.
#[derive(Clone, Debug, PartialEq)]
pub struct PathPrompt {
    /// What is being opened.
    pub kind: OpenKind,
    /// The typed path.
    pub text: String,
}

/// The shortcuts Help > Shortcuts lists (keys, what they do).
pub const SHORTCUTS: [(&str, &str); 7] = [
    ("Ctrl+R", "run the pipeline"),
    ("Esc", "cancel a running pipeline"),
    ("F1 / F2", "3D view / Landmarks tab"),
    ("F12", "show or hide this list"),
    (
        "click / drag / right-click",
        "place / move / remove a landmark",
    ),
    (
        "wheel, right or middle drag",
        "zoom about the cursor, pan (landmark panes)",
    ),
    ("double-click", "reset a pane's zoom and pan"),
];

impl Editor {
    /// The menu bar.
    pub(super) fn menu_ui(&mut self, ui: &mut egui::Ui, time: f64) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button(OpenKind::Reflectance.label()).clicked() {
                    self.prompt = Some(PathPrompt {
                        kind: OpenKind::Reflectance,
                        text: String::new(),
                    });
                }
                ui.menu_button("Recent files", |ui| {
                    if self.recent.is_empty() {
                        ui.weak("none yet");
                    }
                    for (kind, path) in self.recent.clone() {
                        if ui.button(path.display().to_string()).clicked() {
                            self.open_file(kind, &path, time);
                        }
                    }
                });
                ui.separator();
                if ui.button("Quit").clicked() {
                    ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
                }
            });
            ui.menu_button("View", |ui| {
                if ui.button("3D view  (F1)").clicked() {
                    self.tab = Tab::View3d;
                }
                if ui.button("Landmarks  (F2)").clicked() {
                    self.tab = Tab::Landmarks;
                }
            });
            ui.menu_button("Help", |ui| {
                if ui.button("Shortcuts  (F12)").clicked() {
                    self.show_shortcuts = true;
                }
            });
        });
    }

    /// The floating windows: Shortcuts and the open-file prompt.
    pub(super) fn windows_ui(&mut self, ctx: &egui::Context, time: f64) {
        let mut open = self.show_shortcuts;
        egui::Window::new("Shortcuts")
            .open(&mut open)
            .resizable(false)
            .collapsible(false)
            .show(ctx, |ui| {
                egui::Grid::new("shortcut_grid")
                    .num_columns(2)
                    .striped(true)
                    .show(ui, |ui| {
                        for (keys, what) in SHORTCUTS {
                            ui.monospace(keys);
                            ui.label(what);
                            ui.end_row();
                        }
                    });
            });
        self.show_shortcuts = open;

        let Some(mut prompt) = self.prompt.take() else {
            return;
        };
        let mut keep = true;
        let mut chosen: Option<PathBuf> = None;
        egui::Window::new(prompt.kind.label())
            .collapsible(false)
            .resizable(false)
            .show(ctx, |ui| {
                ui.label("Path:");
                let edit =
                    ui.add(egui::TextEdit::singleline(&mut prompt.text).desired_width(420.0));
                let entered = edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                ui.horizontal(|ui| {
                    if ui.button("Open").clicked() || entered {
                        chosen = Some(PathBuf::from(prompt.text.trim()));
                    }
                    if ui.button("Browse...").clicked() {
                        // The system dialog; where no portal or dialog exists it returns None and the typed
                        // path stays the way to open a file.
                        if let Some(path) = rfd::FileDialog::new()
                            .add_filter("image", &["png", "jpg", "jpeg"])
                            .pick_file()
                        {
                            chosen = Some(path);
                        }
                    }
                    if ui.button("Cancel").clicked() {
                        keep = false;
                    }
                });
            });
        if let Some(path) = chosen {
            if self.open_file(prompt.kind, &path, time) {
                keep = false;
            }
        }
        if keep {
            self.prompt = Some(prompt);
        }
    }

    /// Opens `path` as `kind`; a failure is a notice and leaves the editor as it was. True on success.
    pub fn open_file(&mut self, kind: OpenKind, path: &Path, time: f64) -> bool {
        let result = match kind {
            OpenKind::Reflectance => self.open_reflectance(path),
        };
        match result {
            Ok(()) => {
                self.recent.retain(|(_, p)| p != path);
                self.recent.insert(0, (kind, path.to_path_buf()));
                self.recent.truncate(8);
                self.notify(
                    Level::Info,
                    format!("opened {}", path.display()),
                    None,
                    time,
                );
                true
            }
            Err(message) => {
                self.notify(Level::Error, message, None, time);
                false
            }
        }
    }

    /// Replaces the scan pane's image; the scan's landmarks are cleared (their pixels were on the old one).
    fn open_reflectance(&mut self, path: &Path) -> Result<(), String> {
        let Some(source) = self.session.scan.as_mut() else {
            return Err(format!(
                "{}: open a scan before its reflectance image",
                path.display()
            ));
        };
        let image = image::open(path)
            .map_err(|e| format!("{}: cannot read the image: {e}", path.display()))?;
        let rgba = image.to_rgba8();
        let size = [rgba.width() as usize, rgba.height() as usize];
        source.image = Arc::new(egui::ColorImage::from_rgba_unmultiplied(
            size,
            rgba.as_raw(),
        ));
        source.name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        self.textures[1] = None;
        self.landmarks.scan = Default::default();
        self.inputs_changed();
        Ok(())
    }
}
