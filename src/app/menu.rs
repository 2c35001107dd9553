//! The menu bar, the open-file prompt (a typed path, with a Browse… button for the system dialog where
//! one is available), Recent files and Help > Shortcuts.

use std::path::PathBuf;

use super::editor::{Editor, Tab};

/// What a file is opened as.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OpenKind {
    /// A scan mesh (OBJ, PLY, glTF/GLB) with the texture it names: replaces the scan side.
    Scan,
    /// The scan's reflectance image (PNG or JPEG): the right landmark pane.
    Reflectance,
    /// A generic model folder (DESIGN section 4): replaces the generic side.
    Generic,
}

impl OpenKind {
    /// The kinds in menu order.
    pub const ALL: [OpenKind; 3] = [OpenKind::Scan, OpenKind::Reflectance, OpenKind::Generic];

    /// The menu item's text.
    pub fn label(self) -> &'static str {
        match self {
            OpenKind::Scan => "Open scan...",
            OpenKind::Reflectance => "Open reflectance image...",
            OpenKind::Generic => "Open generic model folder...",
        }
    }

    /// The system dialog for this kind: a file with these extensions, or a folder.
    fn browse(self) -> Option<PathBuf> {
        let dialog = rfd::FileDialog::new();
        match self {
            OpenKind::Scan => dialog
                .add_filter("scan mesh", &["obj", "ply", "gltf", "glb"])
                .pick_file(),
            OpenKind::Reflectance => dialog
                .add_filter("image", &["png", "jpg", "jpeg"])
                .pick_file(),
            OpenKind::Generic => dialog.pick_folder(),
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
    /// For a scan: its reflectance image, when it is not the texture the mesh file names.
    pub texture: String,
}

/// The shortcuts Help > Shortcuts lists (keys, what they do).
pub const SHORTCUTS: [(&str, &str); 9] = [
    ("Ctrl+R", "run the pipeline"),
    ("Ctrl+Z", "undo the last edit"),
    ("Ctrl+Shift+Z / Ctrl+Y", "redo"),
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
                for kind in OpenKind::ALL {
                    if ui.button(kind.label()).clicked() {
                        self.prompt = Some(PathPrompt {
                            kind,
                            text: String::new(),
                            texture: String::new(),
                        });
                    }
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
            ui.menu_button("Edit", |ui| {
                let (undo, redo) = self.undo_depth();
                if ui
                    .add_enabled(undo > 0, egui::Button::new("Undo  (Ctrl+Z)"))
                    .clicked()
                {
                    self.undo(time);
                }
                if ui
                    .add_enabled(redo > 0, egui::Button::new("Redo  (Ctrl+Shift+Z)"))
                    .clicked()
                {
                    self.redo(time);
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
                let label = ui.label(match prompt.kind {
                    OpenKind::Generic => "Folder:",
                    _ => "Path:",
                });
                let edit = ui
                    .add(egui::TextEdit::singleline(&mut prompt.text).desired_width(420.0))
                    .labelled_by(label.id);
                let mut entered =
                    edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                if prompt.kind == OpenKind::Scan {
                    let label = ui.label("Reflectance image (empty: the texture the scan names):");
                    let texture = ui
                        .add(egui::TextEdit::singleline(&mut prompt.texture).desired_width(420.0))
                        .labelled_by(label.id);
                    entered |=
                        texture.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                }
                ui.horizontal(|ui| {
                    if ui.button("Open").clicked() || entered {
                        chosen = Some(PathBuf::from(prompt.text.trim()));
                    }
                    if ui.button("Browse...").clicked() {
                        // The system dialog; where no portal or dialog exists it returns None and the typed
                        // path stays the way to open a file.
                        if let Some(path) = prompt.kind.browse() {
                            chosen = Some(path);
                        }
                    }
                    if ui.button("Cancel").clicked() {
                        keep = false;
                    }
                });
            });
        if let Some(path) = chosen.filter(|p| !p.as_os_str().is_empty()) {
            let texture = Some(prompt.texture.trim())
                .filter(|t| !t.is_empty() && prompt.kind == OpenKind::Scan)
                .map(PathBuf::from);
            self.open_file_with(prompt.kind, &path, texture, time);
            keep = false;
        }
        if keep {
            self.prompt = Some(prompt);
        }
    }
}
