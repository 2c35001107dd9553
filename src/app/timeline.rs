//! The Animate panel's timeline: plays, pauses and scrubs an animation script
//! (`sim::script`, the `facefit-animation/1` JSON of the animation issue), keys the sliders into it at
//! the playhead, deletes keys, and loads and saves the script.
//!
//! The script is an edit like any other (`AnimControls::script`: undoable, saved in the project); the
//! playhead is not. While the timeline is *engaged* (after Play or a scrub) it poses the face instead of
//! the sliders: playing steps the dynamics in real time (`Animator::step`, what a viewer of the script
//! sees), paused it shows the script's pose at the playhead at rest (the equilibrium, as the sliders
//! do). Touching a slider or an expression hands the face back to the sliders.

use std::path::Path;

use egui::{Color32, Sense, Stroke};

use super::command::Command;
use super::document::Document;
use super::editor::Editor;
use super::prompts::{OpenKind, SaveKind, SavePrompt};
use super::state::Playback;
use super::view_state::ViewState;
use crate::sim::expression::Expression;
use crate::sim::script::{Keyframe, Script};

/// Frames per second of a script started in the editor (the rate `facefit export` bakes at by default).
pub const NEW_SCRIPT_FPS: f32 = 30.0;

/// The longest step of the dynamics one frame of playback takes, seconds: a stalled frame (a slow
/// machine, a window dragged) slows playback down instead of asking the physics for a huge step.
const MAX_PLAYBACK_STEP_S: f64 = 0.05;

impl Editor {
    /// Starts or pauses playback; a play at the end starts from the beginning.
    pub fn toggle_playback(&mut self) {
        if let Some(script) = &self.doc.anim.script {
            self.view.playback.toggle(script);
        }
    }

    /// Moves the playhead to `time` and pauses there: the face shows the script's pose at that time.
    pub fn scrub_to(&mut self, time: f32) {
        self.view.playback.scrub_to(time);
    }

    /// The playhead and playback state.
    pub fn playback(&self) -> &Playback {
        &self.view.playback
    }

    /// The animation script being edited, if any.
    pub fn script(&self) -> Option<&Script> {
        self.doc.anim.script.as_ref()
    }

    /// Loads a `facefit-animation/1` script as the timeline's (an undoable edit), with the playhead at
    /// its start. The error names the file and what is wrong with it.
    pub fn load_script(&mut self, path: &Path) -> Result<(), String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let script =
            Script::parse(&text, &path.display().to_string()).map_err(|e| e.to_string())?;
        // Every key must name muscles this rig has, or playback would fail at that key.
        if let Some(runtime) = self.jobs.anim_runtime.as_ref() {
            for (index, key) in script.keyframes.iter().enumerate() {
                runtime
                    .resolver
                    .controls_for(&key.expression)
                    .map_err(|e| format!("{}: keyframe {index}: {e}", path.display()))?;
            }
        }
        self.doc.anim.script = Some(script);
        self.view.playback = Playback {
            engaged: true,
            looping: self.view.playback.looping,
            path: Some(path.to_path_buf()),
            ..Playback::default()
        };
        Ok(())
    }

    /// Writes the script to `path` (atomically) as `facefit-animation/1` JSON.
    pub fn save_script(&mut self, path: &Path) -> Result<(), String> {
        let Some(script) = self.doc.anim.script.as_ref() else {
            return Err("there is no animation script to save: key the sliders first".into());
        };
        crate::io::atomic::write_atomic_bytes(path, script.to_json().as_bytes())
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        self.view.playback.path = Some(path.to_path_buf());
        Ok(())
    }

    /// The sliders as a keyframe's controls (every muscle by its full name).
    fn slider_expression(&self) -> Expression {
        let names = self
            .jobs
            .anim_runtime
            .as_ref()
            .map(|r| r.names.clone())
            .unwrap_or_default();
        Expression {
            muscles: names
                .into_iter()
                .zip(self.doc.anim.contractions.iter().copied())
                .collect(),
            jaw_deg: self.doc.anim.jaw_deg,
            eyelids: self.doc.anim.eyelids,
        }
    }

    /// Keys the sliders at the playhead (replacing a key within half a frame of it); starts a script
    /// when there is none.
    pub fn key_sliders(&mut self) {
        let expression = self.slider_expression();
        let time = self.view.playback.time;
        match self.doc.anim.script.as_mut() {
            Some(script) => {
                script.set_key(time, expression);
            }
            None => {
                self.doc.anim.script = Some(Script {
                    fps: NEW_SCRIPT_FPS,
                    keyframes: vec![Keyframe { time, expression }],
                });
            }
        }
    }

    /// Deletes the key at the playhead (within half a frame); a script keeps its last key.
    pub fn delete_key(&mut self) -> bool {
        let time = self.view.playback.time;
        self.doc
            .anim
            .script
            .as_mut()
            .is_some_and(|s| s.remove_key_near(time))
    }

    /// The controls the timeline poses the face with now, while it is engaged.
    pub(super) fn timeline_expression(&self) -> Option<Expression> {
        if !self.view.playback.engaged {
            return None;
        }
        Some(
            self.doc
                .anim
                .script
                .as_ref()?
                .sample(self.view.playback.time),
        )
    }

    /// Advances the playhead by the clock while playing; returns the step of the dynamics to take
    /// (seconds), `None` when not playing.
    pub(super) fn advance_playhead(&mut self, now: f64) -> Option<f64> {
        if !self.view.playback.playing {
            return None;
        }
        let Some(duration) = self.doc.anim.script.as_ref().map(Script::duration) else {
            self.view.playback.playing = false;
            return None;
        };
        let dt = match self.view.playback.last_tick {
            Some(last) => (now - last).clamp(0.0, MAX_PLAYBACK_STEP_S),
            None => 0.0,
        };
        self.view.playback.last_tick = Some(now);
        let mut time = self.view.playback.time + dt as f32;
        if time > duration {
            if self.view.playback.looping && duration > 0.0 {
                time %= duration;
            } else {
                time = duration;
                self.view.playback.playing = false;
            }
        }
        self.view.playback.time = time;
        Some(dt)
    }
}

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
