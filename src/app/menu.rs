//! The menu bar, the open-file prompt (a typed path, with a Browse… button for the system dialog where
//! one is available) and Recent files.

use std::path::PathBuf;

use super::command::Command;
use super::document::Document;
use super::export_job::ExportKind;
use super::jobs::Jobs;
use super::prompts::{OpenKind, SaveKind, SavePrompt};
use super::shortcuts::{self, menu_button};
use super::view_state::Tab;
use super::view_state::ViewState;
use crate::sim::bake::ShapeSet;

/// A labelled one-line path field of the open and save prompts; true when Enter was pressed in it.
fn path_field(ui: &mut egui::Ui, label: &str, text: &mut String) -> bool {
    let label = ui.label(label);
    let edit = ui
        .add(egui::TextEdit::singleline(text).desired_width(420.0))
        .labelled_by(label.id);
    edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter))
}

/// The menu bar.
pub fn menu_ui(
    ui: &mut egui::Ui,
    doc: &Document,
    jobs: &Jobs,
    view: &mut ViewState,
    recent: &[(OpenKind, PathBuf)],
    undo_depth: (usize, usize),
    out: &mut Vec<Command>,
) {
    egui::MenuBar::new().ui(ui, |ui| {
        ui.menu_button("File", |ui| {
            for kind in OpenKind::ALL {
                let button = match kind {
                    OpenKind::Project => menu_button(ui, kind.label(), &shortcuts::OPEN),
                    _ => egui::Button::new(kind.label()),
                };
                if ui.add(button).clicked() {
                    view.open_prompt(kind);
                }
                if kind == OpenKind::Project {
                    if ui
                        .add(menu_button(ui, "Save project", &shortcuts::SAVE))
                        .clicked()
                    {
                        out.push(Command::Save);
                    }
                    if ui
                        .add(menu_button(ui, "Save project as...", &shortcuts::SAVE_AS))
                        .clicked()
                    {
                        out.push(Command::SaveAsPrompt);
                    }
                    ui.separator();
                }
            }
            ui.menu_button("Recent files", |ui| {
                if recent.is_empty() {
                    ui.weak("none yet");
                }
                for (kind, path) in recent {
                    if ui.button(path.display().to_string()).clicked() {
                        out.push(Command::Open {
                            kind: *kind,
                            path: path.clone(),
                            texture: None,
                        });
                    }
                }
            });
            ui.separator();
            ui.menu_button("Export", |ui| {
                let ready = doc.output.as_ref().is_some_and(|o| o.adapted.is_some());
                let busy = jobs.export.is_some();
                for (kind, label) in [
                    (
                        SaveKind::ExportFolder,
                        "Adapted model folder (OBJ + rig.json)...",
                    ),
                    (SaveKind::ExportGlb, "glTF binary (.glb)..."),
                ] {
                    if ui
                        .add_enabled(ready && !busy, egui::Button::new(label))
                        .on_disabled_hover_text("run the pipeline first (one export at a time)")
                        .clicked()
                    {
                        view.save_prompt = Some(SavePrompt::new(kind, String::new()));
                    }
                }
            });
            let placed = doc.landmarks.scan.placed() == 6;
            if ui
                .add_enabled(placed, egui::Button::new("Export landmarks..."))
                .on_disabled_hover_text("place the scan's six first")
                .clicked()
            {
                view.save_prompt = Some(SavePrompt::new(SaveKind::Landmarks, String::new()));
            }
            if ui.button("Save screenshot...").clicked() {
                view.save_prompt = Some(SavePrompt::new(SaveKind::Screenshot, String::new()));
            }
            ui.separator();
            if ui.button("Quit").clicked() {
                ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
            }
        });
        ui.menu_button("Edit", |ui| {
            let (undo, redo) = undo_depth;
            if ui
                .add_enabled(undo > 0, menu_button(ui, "Undo", &shortcuts::UNDO))
                .clicked()
            {
                out.push(Command::Undo);
            }
            if ui
                .add_enabled(redo > 0, menu_button(ui, "Redo", &shortcuts::REDO))
                .clicked()
            {
                out.push(Command::Redo);
            }
        });
        ui.menu_button("View", |ui| {
            if ui
                .add(menu_button(ui, "3D view", &shortcuts::VIEW_3D))
                .clicked()
            {
                view.tab = Tab::View3d;
            }
            if ui
                .add(menu_button(ui, "Landmarks", &shortcuts::VIEW_LANDMARKS))
                .clicked()
            {
                view.tab = Tab::Landmarks;
            }
            if ui
                .add(menu_button(ui, "Cylindrical", &shortcuts::VIEW_CYLINDRICAL))
                .clicked()
            {
                view.tab = Tab::Cylindrical;
            }
        });
        ui.menu_button("Help", |ui| {
            if ui
                .add(menu_button(ui, "Shortcuts", &shortcuts::HELP))
                .clicked()
            {
                view.show_shortcuts = true;
            }
        });
    });
}

/// The open-file prompt.
pub fn open_prompt_ui(ctx: &egui::Context, view: &mut ViewState, out: &mut Vec<Command>) {
    let Some(mut prompt) = view.prompt.take() else {
        return;
    };
    let mut keep = true;
    let mut chosen: Option<PathBuf> = None;
    egui::Window::new(prompt.kind.label())
        .collapsible(false)
        .resizable(false)
        .show(ctx, |ui| {
            let label = match prompt.kind {
                OpenKind::Generic => "Folder:",
                _ => "Path:",
            };
            let mut entered = path_field(ui, label, &mut prompt.text);
            if prompt.kind == OpenKind::Scan {
                entered |= path_field(
                    ui,
                    "Reflectance image (empty: the texture the scan names):",
                    &mut prompt.texture,
                );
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
        out.push(Command::Open {
            kind: prompt.kind,
            path,
            texture,
        });
        keep = false;
    }
    if keep {
        view.prompt = Some(prompt);
    }
}

/// The save prompt (Save As, Export, Save screenshot).
pub fn save_prompt_ui(ctx: &egui::Context, view: &mut ViewState, out: &mut Vec<Command>) {
    let Some(mut prompt) = view.save_prompt.take() else {
        return;
    };
    let mut keep = true;
    let mut chosen: Option<PathBuf> = None;
    egui::Window::new(prompt.kind.title())
        .collapsible(false)
        .resizable(false)
        .show(ctx, |ui| {
            let label = match prompt.kind {
                SaveKind::ExportFolder => "Folder:",
                _ => "Path:",
            };
            let entered = path_field(ui, label, &mut prompt.text);
            if prompt.kind == SaveKind::Screenshot {
                ui.checkbox(&mut prompt.double, "2x the view's size");
            }
            if prompt.kind == SaveKind::ExportGlb {
                ui.horizontal(|ui| {
                    ui.label("Morph targets:");
                    for (set, label, hover) in [
                        (
                            ShapeSet::Expressions,
                            "Expressions",
                            "the seven built-in expressions",
                        ),
                        (
                            ShapeSet::Muscles,
                            "Muscles",
                            "one per muscle at full contraction, jaw_open and eyelids_closed",
                        ),
                        (
                            ShapeSet::Arkit,
                            "ARKit",
                            "ARKit's blendshapes by their exact names (eyeBlinkLeft ...), for \
                             engines and face-capture apps",
                        ),
                    ] {
                        ui.radio_value(&mut prompt.shapes, set, label)
                            .on_hover_text(hover);
                    }
                });
            }
            ui.horizontal(|ui| {
                if ui.button("Save").clicked() || entered {
                    chosen = Some(PathBuf::from(prompt.text.trim()));
                }
                if ui.button("Browse...").clicked() {
                    if let Some(path) = prompt.kind.browse() {
                        chosen = Some(path);
                    }
                }
                if ui.button("Cancel").clicked() {
                    keep = false;
                    out.push(Command::CancelSave);
                }
            });
        });
    if let Some(path) = chosen.filter(|p| !p.as_os_str().is_empty()) {
        keep = false;
        out.push(match prompt.kind {
            SaveKind::Project => Command::SaveProject(path),
            SaveKind::ExportFolder => Command::Export {
                kind: ExportKind::Folder,
                path,
            },
            SaveKind::ExportGlb => Command::Export {
                kind: ExportKind::Glb(prompt.shapes),
                path,
            },
            SaveKind::Screenshot => Command::SaveScreenshot {
                path,
                scale: if prompt.double { 2 } else { 1 },
            },
            SaveKind::Landmarks => Command::ExportLandmarks(path),
            SaveKind::AnimationScript => Command::SaveScript(path),
        });
    }
    if keep {
        view.save_prompt = Some(prompt);
    }
}
