//! Every binding the editor has, in one table: the keyboard shortcuts (which the menus show through
//! egui's shortcut text, so macOS shows ⌘), the keys that act over the 3D view, and the pointer
//! gestures. Help > Shortcuts lists the table; the handlers read their keys from it.

use egui::{Key, KeyboardShortcut, Modifiers};

use super::command::Command;
use super::jobs::Jobs;
use super::prompts::OpenKind;
use super::view_state::{Tab, ViewState};

/// Save the project.
pub const SAVE: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::S);
/// Save the project under a new name.
pub const SAVE_AS: KeyboardShortcut =
    KeyboardShortcut::new(Modifiers::COMMAND.plus(Modifiers::SHIFT), Key::S);
/// Open a project.
pub const OPEN: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::O);
/// Run the pipeline.
pub const RUN: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::R);
/// Undo the last edit.
pub const UNDO: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::Z);
/// Redo.
pub const REDO: KeyboardShortcut =
    KeyboardShortcut::new(Modifiers::COMMAND.plus(Modifiers::SHIFT), Key::Z);
/// Redo, the other habit.
pub const REDO_ALT: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::Y);
/// The 3D view tab.
pub const VIEW_3D: KeyboardShortcut = KeyboardShortcut::new(Modifiers::NONE, Key::F1);
/// The Landmarks tab.
pub const VIEW_LANDMARKS: KeyboardShortcut = KeyboardShortcut::new(Modifiers::NONE, Key::F2);
/// The Cylindrical tab.
pub const VIEW_CYLINDRICAL: KeyboardShortcut = KeyboardShortcut::new(Modifiers::NONE, Key::F3);
/// Show or hide Help > Shortcuts.
pub const HELP: KeyboardShortcut = KeyboardShortcut::new(Modifiers::NONE, Key::F12);
/// Cancel a running pipeline.
pub const CANCEL: KeyboardShortcut = KeyboardShortcut::new(Modifiers::NONE, Key::Escape);

/// Over the 3D view: frame everything.
pub const FRAME_ALL: [Key; 2] = [Key::Home, Key::F];
/// Over the 3D view: front, side and top views.
pub const VIEW_FRONT: Key = Key::Num1;
/// Over the 3D view: the side view.
pub const VIEW_SIDE: Key = Key::Num3;
/// Over the 3D view: the top view.
pub const VIEW_TOP: Key = Key::Num7;
/// Over the 3D view: play or pause the animation script.
pub const PLAY: Key = Key::Space;
/// Over the 3D view with the Tune panel open: the gizmo's move, rotate and scale modes.
pub const GIZMO_MOVE: Key = Key::G;
/// The gizmo's rotate mode.
pub const GIZMO_ROTATE: Key = Key::R;
/// The gizmo's scale mode.
pub const GIZMO_SCALE: Key = Key::S;

/// How a binding is pressed.
#[derive(Clone, Copy, Debug)]
pub enum Keys {
    /// Keyboard shortcuts (shown in the platform's spelling).
    Shortcut(&'static [KeyboardShortcut]),
    /// Plain keys, pressed with the pointer over the area.
    Keys(&'static [Key]),
    /// A pointer gesture, in words.
    Gesture(&'static str),
}

/// One line of Help > Shortcuts.
#[derive(Clone, Copy, Debug)]
pub struct Binding {
    /// Where it acts: "everywhere", "3D view", "Tune gizmo" or "landmark panes".
    pub area: &'static str,
    /// What is pressed.
    pub keys: Keys,
    /// What it does.
    pub what: &'static str,
}

const fn binding(area: &'static str, keys: Keys, what: &'static str) -> Binding {
    Binding { area, keys, what }
}

/// Every binding, in the order Help > Shortcuts lists them.
pub const BINDINGS: [Binding; 29] = [
    binding("everywhere", Keys::Shortcut(&[SAVE]), "save the project"),
    binding(
        "everywhere",
        Keys::Shortcut(&[SAVE_AS]),
        "save the project as",
    ),
    binding("everywhere", Keys::Shortcut(&[OPEN]), "open a project"),
    binding("everywhere", Keys::Shortcut(&[RUN]), "run the pipeline"),
    binding("everywhere", Keys::Shortcut(&[UNDO]), "undo the last edit"),
    binding("everywhere", Keys::Shortcut(&[REDO, REDO_ALT]), "redo"),
    binding(
        "everywhere",
        Keys::Shortcut(&[CANCEL]),
        "cancel a running pipeline",
    ),
    binding("everywhere", Keys::Shortcut(&[VIEW_3D]), "the 3D view tab"),
    binding(
        "everywhere",
        Keys::Shortcut(&[VIEW_LANDMARKS]),
        "the Landmarks tab",
    ),
    binding(
        "everywhere",
        Keys::Shortcut(&[VIEW_CYLINDRICAL]),
        "the Cylindrical tab (the local stage in Eq. 17's plane)",
    ),
    binding(
        "everywhere",
        Keys::Shortcut(&[HELP]),
        "show or hide this list",
    ),
    binding(
        "everywhere",
        Keys::Gesture("drop files on the window"),
        "open a scan, texture, project or landmarks",
    ),
    binding("3D view", Keys::Gesture("left or middle drag"), "orbit"),
    binding(
        "3D view",
        Keys::Gesture("right drag, Shift + middle drag"),
        "pan",
    ),
    binding("3D view", Keys::Gesture("wheel"), "zoom about the cursor"),
    binding("3D view", Keys::Keys(&FRAME_ALL), "frame everything"),
    binding("3D view", Keys::Keys(&[VIEW_FRONT]), "front view"),
    binding("3D view", Keys::Keys(&[VIEW_SIDE]), "side view"),
    binding("3D view", Keys::Keys(&[VIEW_TOP]), "top view"),
    binding(
        "3D view",
        Keys::Gesture("click on the scan"),
        "place its next missing landmark",
    ),
    binding(
        "3D view",
        Keys::Gesture("click on a muscle"),
        "select it in the Animate panel",
    ),
    binding(
        "3D view",
        Keys::Keys(&[PLAY]),
        "play or pause the animation script",
    ),
    binding(
        "Tune gizmo",
        Keys::Keys(&[GIZMO_MOVE, GIZMO_ROTATE, GIZMO_SCALE]),
        "move / rotate / scale mode",
    ),
    binding(
        "Tune gizmo",
        Keys::Gesture("drag a handle"),
        "move, turn or scale the eye or teeth along it",
    ),
    binding(
        "landmark panes",
        Keys::Gesture("click / drag / right-click"),
        "place / move / remove a landmark",
    ),
    binding(
        "landmark panes",
        Keys::Gesture("wheel"),
        "zoom about the cursor",
    ),
    binding(
        "landmark panes",
        Keys::Gesture("right or middle drag"),
        "pan (on the scan's render: turn it)",
    ),
    binding(
        "landmark panes",
        Keys::Gesture("Alt + drag, Shift + right drag"),
        "turn / pan the scan's render",
    ),
    binding(
        "landmark panes",
        Keys::Gesture("double-click"),
        "reset the pane's zoom and pan",
    ),
];

impl Keys {
    /// The keys as the platform spells them (`Ctrl+S`, `⌘S`).
    pub fn text(&self, ctx: &egui::Context) -> String {
        match self {
            Keys::Shortcut(list) => list
                .iter()
                .map(|s| ctx.format_shortcut(s))
                .collect::<Vec<_>>()
                .join(" / "),
            Keys::Keys(list) => list
                .iter()
                .map(|k| k.symbol_or_name())
                .collect::<Vec<_>>()
                .join(" / "),
            Keys::Gesture(words) => (*words).to_owned(),
        }
    }
}

/// A menu item showing its shortcut in the platform's spelling.
pub fn menu_button(
    ui: &egui::Ui,
    label: &str,
    shortcut: &KeyboardShortcut,
) -> egui::Button<'static> {
    egui::Button::new(label.to_owned()).shortcut_text(ui.ctx().format_shortcut(shortcut))
}

/// The keyboard shortcuts that act everywhere.
pub fn shortcuts(ui: &egui::Ui, jobs: &Jobs, view: &mut ViewState, out: &mut Vec<Command>) {
    // A focused text field keeps Ctrl+Z for its own text.
    if !ui.ctx().egui_wants_keyboard_input() {
        let (redo, undo) = ui.input_mut(|i| {
            // Ctrl+Shift+Z first: Ctrl+Z alone would match it too.
            let redo = i.consume_shortcut(&REDO) || i.consume_shortcut(&REDO_ALT);
            (redo, i.consume_shortcut(&UNDO))
        });
        if redo {
            out.push(Command::Redo);
        } else if undo {
            out.push(Command::Undo);
        }
    }
    let (save_as, save, open) = ui.input_mut(|i| {
        (
            i.consume_shortcut(&SAVE_AS),
            i.consume_shortcut(&SAVE),
            i.consume_shortcut(&OPEN),
        )
    });
    if save_as {
        out.push(Command::SaveAsPrompt);
    } else if save {
        out.push(Command::Save);
    }
    if open {
        view.open_prompt(OpenKind::Project);
    }
    let (run, tab3d, tablm, tabcyl, help) = ui.input_mut(|i| {
        (
            i.consume_shortcut(&RUN),
            i.consume_shortcut(&VIEW_3D),
            i.consume_shortcut(&VIEW_LANDMARKS),
            i.consume_shortcut(&VIEW_CYLINDRICAL),
            i.consume_shortcut(&HELP),
        )
    });
    if run {
        out.push(Command::Run);
    }
    if tab3d {
        view.tab = Tab::View3d;
    }
    if tablm {
        view.tab = Tab::Landmarks;
    }
    if tabcyl {
        view.tab = Tab::Cylindrical;
    }
    if help {
        view.show_shortcuts = !view.show_shortcuts;
    }
    if ui.input(|i| i.key_pressed(CANCEL.logical_key)) && jobs.runner.busy() {
        out.push(Command::Cancel);
    }
}

/// Help > Shortcuts: every binding, by where it acts.
pub fn shortcuts_window_ui(ctx: &egui::Context, view: &mut ViewState) {
    let mut open = view.show_shortcuts;
    egui::Window::new("Shortcuts")
        .open(&mut open)
        .resizable(false)
        .collapsible(false)
        .show(ctx, |ui| {
            egui::Grid::new("shortcut_grid")
                .num_columns(3)
                .striped(true)
                .show(ui, |ui| {
                    for b in BINDINGS {
                        ui.weak(b.area);
                        ui.monospace(b.keys.text(ctx));
                        ui.label(b.what);
                        ui.end_row();
                    }
                });
        });
    view.show_shortcuts = open;
}
