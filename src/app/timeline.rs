//! The Animate panel's timeline: plays, pauses and scrubs an animation script
//! (`sim::script`, the `facefit-animation/1` JSON of the animation issue), keys the sliders into it at
//! the playhead, deletes keys, and loads and saves the script.
//!
//! The script is an edit like any other (`AnimControls::script`: undoable, saved in the project); the
//! playhead is not. While the timeline is *engaged* (after Play or a scrub) it poses the face instead of
//! the sliders: playing steps the dynamics in real time (`Animator::step`, what a viewer of the script
//! sees), paused it shows the script's pose at the playhead at rest (the equilibrium, as the sliders
//! do). Touching a slider or an expression hands the face back to the sliders.

use egui::{Color32, Sense, Stroke};

use super::command::Command;
use super::document::Document;
use super::prompts::{OpenKind, SaveKind, SavePrompt};
use super::view_state::ViewState;
use crate::sim::script::Script;

/// Frames per second of a script started in the editor (the rate `facefit export` bakes at by default).
pub const NEW_SCRIPT_FPS: f32 = 30.0;

/// The longest step of the dynamics one frame of playback takes, seconds: a stalled frame (a slow
/// machine, a window dragged) slows playback down instead of asking the physics for a huge step.
pub const MAX_PLAYBACK_STEP_S: f64 = 0.05;

/// The track: one second ticks, a diamond per keyframe, the playhead; a click or drag on it scrubs.
/// Returns the time under the pointer while it does.
fn track_ui(ui: &mut egui::Ui, script: &Script, time: f32) -> Option<f32> {
    let duration = script.duration();
    // Room after the last key, so a new key can be placed there.
    let span = (duration * 1.25).max(duration + 0.5).max(1.0);
    let width = ui.available_width().max(120.0);
    let (rect, response) = ui.allocate_exact_size(egui::vec2(width, 34.0), Sense::click_and_drag());
    let response = response.on_hover_text("Click or drag to scrub");
    let painter = ui.painter_at(rect);
    let visuals = ui.visuals();
    painter.rect_filled(rect, 3.0, visuals.extreme_bg_color);
    let x_of = |t: f32| rect.left() + 6.0 + (rect.width() - 12.0) * (t / span);
    // The played range.
    painter.rect_filled(
        egui::Rect::from_x_y_ranges(
            x_of(0.0)..=x_of(duration),
            rect.bottom() - 6.0..=rect.bottom() - 3.0,
        ),
        1.0,
        visuals.selection.bg_fill,
    );
    let step = if span <= 3.0 { 0.5 } else { 1.0 };
    let mut t = 0.0f32;
    while t <= span {
        let x = x_of(t);
        painter.line_segment(
            [egui::pos2(x, rect.top()), egui::pos2(x, rect.top() + 6.0)],
            Stroke::new(1.0, visuals.weak_text_color()),
        );
        if (t / step).round() as i64 % 2 == 0 || step == 1.0 {
            painter.text(
                egui::pos2(x + 2.0, rect.top() + 5.0),
                egui::Align2::LEFT_TOP,
                format!("{t}"),
                egui::FontId::monospace(9.0),
                visuals.weak_text_color(),
            );
        }
        t += step;
    }
    let current = script.key_near(time);
    for (index, key) in script.keyframes.iter().enumerate() {
        let c = egui::pos2(x_of(key.time), rect.center().y + 3.0);
        let r = 5.0;
        let fill = if Some(index) == current {
            Color32::from_rgb(255, 230, 120)
        } else {
            Color32::from_rgb(220, 170, 60)
        };
        painter.add(egui::Shape::convex_polygon(
            vec![
                c + egui::vec2(0.0, -r),
                c + egui::vec2(r, 0.0),
                c + egui::vec2(0.0, r),
                c + egui::vec2(-r, 0.0),
            ],
            fill,
            Stroke::new(1.0, Color32::BLACK),
        ));
    }
    let x = x_of(time.min(span));
    painter.line_segment(
        [egui::pos2(x, rect.top()), egui::pos2(x, rect.bottom())],
        Stroke::new(2.0, Color32::from_rgb(240, 80, 70)),
    );
    if response.clicked() || response.dragged() {
        let pos = response.interact_pointer_pos()?;
        let t = ((pos.x - x_of(0.0)) / (x_of(span) - x_of(0.0))).clamp(0.0, 1.0) * span;
        // Snap to the script's frames: what playback at its rate shows.
        let frame = (t * script.fps).round() / script.fps;
        return Some(frame);
    }
    None
}

/// The timeline section of the Animate panel.
pub fn timeline_ui(
    ui: &mut egui::Ui,
    doc: &Document,
    view: &mut ViewState,
    out: &mut Vec<Command>,
) {
    ui.horizontal_wrapped(|ui| {
        if ui
            .button("Load...")
            .on_hover_text("Open a facefit-animation/1 JSON script")
            .clicked()
        {
            view.open_prompt(OpenKind::AnimationScript);
        }
        let has_script = doc.anim.script.is_some();
        if ui
            .add_enabled(has_script, egui::Button::new("Save..."))
            .on_hover_text("Write the script as facefit-animation/1 JSON")
            .clicked()
        {
            view.save_prompt = Some(SavePrompt::at(
                SaveKind::AnimationScript,
                view.playback.path.as_deref(),
            ));
        }
        if let Some(path) = &view.playback.path {
            ui.weak(
                path.file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default(),
            );
        }
    });
    let Some(script) = doc.anim.script.clone() else {
        ui.weak("No script yet: \"Key sliders\" starts one at the playhead, Load... opens one.");
        if ui.button("Key sliders").clicked() {
            out.push(Command::KeySliders);
        }
        return;
    };
    let duration = script.duration();
    ui.horizontal(|ui| {
        if ui
            .button("|<")
            .on_hover_text("To the start (Home)")
            .clicked()
        {
            view.playback.scrub_to(0.0);
        }
        let play = if view.playback.playing {
            "Pause"
        } else {
            "Play"
        };
        if ui
            .button(play)
            .on_hover_text("Play or pause the script (Space over the 3D view)")
            .clicked()
        {
            view.playback.toggle(&script);
        }
        ui.checkbox(&mut view.playback.looping, "Loop");
        ui.monospace(format!(
            "{:.2} / {:.2} s  frame {}",
            view.playback.time,
            duration,
            (view.playback.time * script.fps).round() as usize
        ));
    });
    if let Some(time) = track_ui(ui, &script, view.playback.time) {
        view.playback.scrub_to(time);
    }
    ui.horizontal(|ui| {
        if ui
            .button("Key sliders")
            .on_hover_text("Record the sliders at the playhead (replaces a key there)")
            .clicked()
        {
            out.push(Command::KeySliders);
        }
        let at_key = script.key_near(view.playback.time).is_some();
        if ui
            .add_enabled(
                at_key && script.keyframes.len() > 1,
                egui::Button::new("Delete key"),
            )
            .clicked()
        {
            out.push(Command::DeleteKey);
        }
        ui.weak(format!(
            "{} keys, {} fps",
            script.keyframes.len(),
            script.fps
        ));
    });
    if view.playback.engaged {
        ui.colored_label(
            ui.visuals().warn_fg_color,
            "The timeline poses the face; move a slider to take over.",
        );
    }
}
