//! The Animate panel's work on the document: the simulation kept in step with the controls, expressions
//! and ARKit weights resolved to controls, the timeline's keys and playhead.

use super::Editor;
use crate::app::anim_runtime::AnimRuntime;
use crate::app::posing;
use crate::app::state::Playback;
use crate::app::state::{AnimControls, Level, ShownStage, SidePanel};
use crate::app::timeline::{MAX_PLAYBACK_STEP_S, NEW_SCRIPT_FPS};
use crate::model::FaceModel;
use crate::sim::animator::Controls;
use crate::sim::arkit::{ArkitShapes, ArkitWeights};
use crate::sim::expression::{blend, by_name, Expression, EXPRESSION_NAMES};
use crate::sim::script::{Keyframe, Script};
use glam::Vec3;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

impl Editor {
    /// The model the Animate panel animates: the adapted one once the pipeline has run, else the
    /// generic.
    fn animated_model(&self) -> Option<Arc<FaceModel>> {
        self.adapted_model()
            .or_else(|| self.doc.session.meshes.as_ref().map(|m| m.generic.clone()))
    }

    /// True while the Animate panel drives the 3D view.
    pub fn animating(&self) -> bool {
        posing::animating(&self.view)
    }

    /// The Animate panel's values.
    pub fn anim_controls(&self) -> &AnimControls {
        &self.doc.anim
    }

    /// The posed skin positions (model coordinates), once the panel has run the physics.
    pub fn posed_skin(&self) -> Option<Arc<Vec<Vec3>>> {
        self.jobs.anim_runtime.as_ref().map(|r| r.posed.1.clone())
    }

    /// Sets up the simulation of the model the panel animates, unless it is already set up for it;
    /// false (with a notice, back on the Pipeline panel) when the model cannot be animated.
    pub(in crate::app) fn ensure_anim_runtime(&mut self, time: f64) -> bool {
        let Some(model) = self.animated_model() else {
            return false;
        };
        let key = Arc::as_ptr(&model) as usize;
        if self.jobs.anim_runtime.as_ref().map(|r| r.key) == Some(key) {
            return true;
        }
        match AnimRuntime::new(&model) {
            Ok(runtime) => {
                self.doc.anim.contractions.resize(runtime.names.len(), 0.0);
                self.jobs.anim_runtime = Some(runtime);
            }
            Err(message) => {
                self.notify(Level::Error, message, None, time);
                self.view.side_panel = SidePanel::Pipeline;
                return false;
            }
        }
        self.view.shown = if self.doc.output.is_some() {
            ShownStage::Muscles
        } else {
            ShownStage::Generic
        };
        true
    }

    /// Applies the built-in expression `name` as the current one (as its button does).
    pub fn apply_expression(&mut self, name: &str) {
        if !self.ensure_anim_runtime(0.0) {
            return;
        }
        if let Some(index) = EXPRESSION_NAMES.iter().position(|n| *n == name) {
            self.doc.anim.current = index;
            self.doc.anim.blend = 0.0;
            self.set_from_expression();
        }
    }

    /// Sets the sliders from the blend of the current and target expressions.
    pub(in crate::app) fn set_from_expression(&mut self) {
        let Some(runtime) = self.jobs.anim_runtime.as_ref() else {
            return;
        };
        let expr = |i: usize| {
            EXPRESSION_NAMES
                .get(i)
                .and_then(|n| by_name(n))
                .unwrap_or_default()
        };
        let mixed: Expression = blend(
            &expr(self.doc.anim.current),
            &expr(self.doc.anim.target),
            self.doc.anim.blend,
        );
        let resolved = runtime.resolver.controls_for(&mixed);
        match resolved {
            Ok(controls) => {
                self.doc.anim.set_controls(controls);
            }
            Err(e) => self.notify(Level::Error, format!("expression: {e}"), None, 0.0),
        }
    }

    /// Keeps the simulation in step with the panel: rebuilt for a new model, given changed controls,
    /// stepped one frame while awake.
    pub(in crate::app) fn step_animation(&mut self, ctx: &egui::Context, time: f64) {
        if !self.animating() || !self.ensure_anim_runtime(time) {
            return;
        }
        let Some(runtime) = self.jobs.anim_runtime.as_mut() else {
            return;
        };
        if runtime.job.as_ref().is_some_and(|j| j.is_finished()) {
            if let Some(job) = runtime.job.take() {
                match job.join() {
                    Ok((animator, positions)) => {
                        let jaw_deg = animator.controls().jaw_deg;
                        runtime.animator = Some(animator);
                        if positions.iter().all(|p| p.is_finite()) {
                            let count = runtime.posed.0 + 1;
                            runtime.posed = (count, Arc::new(positions));
                            runtime.posed_jaw_deg = jaw_deg;
                        } else {
                            self.notify(
                                Level::Error,
                                "the simulation did not converge for these controls; the face \
                                 keeps its last pose"
                                    .into(),
                                None,
                                time,
                            );
                        }
                    }
                    Err(_) => {
                        self.notify(Level::Error, "the simulation crashed".into(), None, time);
                        self.jobs.anim_runtime = None;
                        self.view.side_panel = SidePanel::Pipeline;
                    }
                }
            }
        }
        let dynamics_step = self.advance_playhead(time);
        let controls = match self.posing_controls() {
            Ok(controls) => controls,
            Err(message) => {
                // A key names a muscle this rig lacks: the sliders take the face back.
                self.view.playback.engaged = false;
                self.view.playback.playing = false;
                self.notify(
                    Level::Error,
                    format!("animation script: {message}"),
                    None,
                    time,
                );
                return;
            }
        };
        let Some(runtime) = self.jobs.anim_runtime.as_mut() else {
            return;
        };
        if runtime.job.is_some() {
            // Polled next frame; the latest controls start when this solve is done.
            ctx.request_repaint();
            return;
        }
        if let Some(dt) = dynamics_step {
            // Playback: the dynamics in real time, one frame of substeps per shown frame.
            if let Some(animator) = runtime.animator.as_mut() {
                let jaw_deg = controls.jaw_deg;
                animator.set_controls(controls);
                animator.step(dt);
                let positions = animator.skin_positions();
                if positions.iter().all(|p| p.is_finite()) {
                    runtime.posed = (runtime.posed.0 + 1, Arc::new(positions));
                    runtime.posed_jaw_deg = jaw_deg;
                }
                // Paused, the face comes to rest under the controls at the playhead.
                runtime.applied = None;
            }
            ctx.request_repaint();
            return;
        }
        if runtime.applied.as_ref() == Some(&controls) {
            return;
        }
        let Some(mut animator) = runtime.animator.take() else {
            return;
        };
        runtime.applied = Some(controls.clone());
        // The skin brought to rest under the new controls (what `facefit animate` writes), on a
        // worker: the equilibrium solve takes longer than a frame, and shows the pose the slider
        // asks for at once rather than the skin's approach to it. From rest, so the same controls
        // (after undo too) give the same face as the command line.
        runtime.job = Some(std::thread::spawn(move || {
            animator.set_controls(controls);
            let report = animator.solve_equilibrium_from_rest();
            log::debug!("animation equilibrium: {report:?}");
            let positions = animator.skin_positions();
            (animator, positions)
        }));
        ctx.request_repaint();
    }

    /// The controls that pose the face now: the timeline's at the playhead while it is engaged, else
    /// the sliders'. Errs when a script key does not resolve on this rig.
    pub(in crate::app) fn posing_controls(&self) -> Result<Controls, String> {
        posing::posing_controls(&self.doc, &self.jobs, &self.view)
    }

    /// True while the simulation is posing the face for changed controls.
    pub fn posing(&self) -> bool {
        self.jobs
            .anim_runtime
            .as_ref()
            .is_some_and(|r| r.job.is_some())
    }
}

impl Editor {
    /// Poses the face with ARKit `weights` (exact names): the sliders take the mixed controls.
    pub fn apply_arkit_weights(&mut self, weights: &BTreeMap<String, f32>) -> Result<(), String> {
        if !self.ensure_anim_runtime(0.0) {
            return Err("open a generic model to animate it".into());
        }
        let Some(runtime) = self.jobs.anim_runtime.as_ref() else {
            return Err("open a generic model to animate it".into());
        };
        let shapes = ArkitShapes::bundled().map_err(|e| e.to_string())?;
        let controls = shapes
            .mix(weights, &runtime.resolver)
            .map_err(|e| e.to_string())?;
        self.doc.anim.set_controls(controls);
        self.doc.anim.blend = 0.0;
        // The sliders now pose the face, not the timeline.
        self.view.playback.engaged = false;
        self.view.playback.playing = false;
        Ok(())
    }

    /// Loads ARKit weights from `path` (the first frame of a capture) and poses the face with them.
    /// What the file holds that facefit does not make or read is said in a notice.
    pub fn load_arkit_weights(&mut self, path: &Path) -> Result<(), String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let shapes = ArkitShapes::bundled().map_err(|e| e.to_string())?;
        let source = path.display().to_string();
        let read = ArkitWeights::parse(&text, &source, shapes, 0).map_err(|e| e.to_string())?;
        self.apply_arkit_weights(&read.weights)?;
        let mut text = format!(
            "posed from {} ARKit weights in {}",
            read.weights.len(),
            path.display()
        );
        if !read.not_made.is_empty() {
            text.push_str(&format!(
                "; not made by this model: {}",
                read.not_made.join(", ")
            ));
        }
        if !read.skipped.is_empty() {
            text.push_str(&format!("; skipped: {}", read.skipped.join(", ")));
        }
        self.notify(Level::Info, text, None, 0.0);
        let name = path
            .file_name()
            .map_or(source.clone(), |n| n.to_string_lossy().into_owned());
        self.view.arkit.loaded = Some((name, read.weights));
        Ok(())
    }
}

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

    /// Advances the playhead by the clock while playing; returns the step of the dynamics to take
    /// (seconds), `None` when not playing.
    pub(in crate::app) fn advance_playhead(&mut self, now: f64) -> Option<f64> {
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
