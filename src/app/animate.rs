//! The Animate panel: the expression presets as buttons, a blend slider from the current to a
//! target expression, the 23 muscle sliders grouped by region with a mirror lock for pairs, jaw and
//! eyelid sliders, Reset. The physics (`sim::animator::Animator`) runs live in the 3D view on the adapted
//! model, or on the generic before adaptation.

use std::sync::Arc;

use glam::Vec3;

use super::anim_runtime::AnimRuntime;
use super::arkit_panel::arkit_section_ui;
use super::command::Command;
use super::document::Document;
use super::editor::Editor;
use super::jobs::Jobs;
use super::state::{AnimControls, Level, ShownStage, SidePanel};
use super::timeline::timeline_ui;
use super::view_state::ViewState;
use crate::model::FaceModel;
use crate::sim::animator::Controls;
use crate::sim::expression::{blend, by_name, Expression, EXPRESSION_NAMES};

/// The regions the muscle sliders are grouped by, top of the face first (the rig's `region` values).
const REGIONS: [&str; 6] = ["brow", "eye", "nose", "cheek", "mouth", "chin"];

/// A muscle's slider label: the name without the side, which the column says.
fn short_name(name: &str) -> String {
    name.trim_end_matches("_left")
        .trim_end_matches("_right")
        .replace('_', " ")
}

impl Editor {
    /// The model the Animate panel animates: the adapted one once the pipeline has run, else the
    /// generic.
    fn animated_model(&self) -> Option<Arc<FaceModel>> {
        self.adapted_model()
            .or_else(|| self.doc.session.meshes.as_ref().map(|m| m.generic.clone()))
    }

    /// True while the Animate panel drives the 3D view.
    pub fn animating(&self) -> bool {
        self.view.side_panel == SidePanel::Animate
    }

    /// The Animate panel's values.
    pub fn anim_controls(&self) -> &AnimControls {
        &self.doc.anim
    }

    /// Where the mandible and lower teeth are while the Animate panel poses the face (`None` at rest
    /// or when not animating), as a model-space transform from rest.
    pub(super) fn posed_jaw(&self) -> Option<(f32, glam::DAffine3)> {
        if !self.animating() {
            return None;
        }
        let runtime = self.jobs.anim_runtime.as_ref()?;
        let jaw_deg = runtime.posed_jaw_deg;
        (jaw_deg != 0.0).then(|| (jaw_deg, runtime.resolver.jaw_transform(jaw_deg)))
    }

    /// The posed skin positions (model coordinates), once the panel has run the physics.
    pub fn posed_skin(&self) -> Option<Arc<Vec<Vec3>>> {
        self.jobs.anim_runtime.as_ref().map(|r| r.posed.1.clone())
    }

    /// Sets up the simulation of the model the panel animates, unless it is already set up for it;
    /// false (with a notice, back on the Pipeline panel) when the model cannot be animated.
    pub(super) fn ensure_anim_runtime(&mut self, time: f64) -> bool {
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
    pub(super) fn set_from_expression(&mut self) {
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
    pub(super) fn step_animation(&mut self, ctx: &egui::Context, time: f64) {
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
    pub(super) fn posing_controls(&self) -> Result<Controls, String> {
        let count = self.jobs.anim_runtime.as_ref().map_or(0, |r| r.names.len());
        if let (Some(expression), Some(runtime)) =
            (self.timeline_expression(), self.jobs.anim_runtime.as_ref())
        {
            let mut controls = runtime
                .resolver
                .controls_for(&expression)
                .map_err(|e| e.to_string())?;
            controls.contractions.resize(count, 0.0);
            return Ok(controls);
        }
        let mut contractions = self.doc.anim.contractions.clone();
        contractions.resize(count, 0.0);
        Ok(Controls {
            contractions,
            jaw_deg: self.doc.anim.jaw_deg,
            eyelids: self.doc.anim.eyelids,
            eyelids_each: self.doc.anim.eyelids_each,
        })
    }

    /// True while the simulation is posing the face for changed controls.
    pub fn posing(&self) -> bool {
        self.jobs
            .anim_runtime
            .as_ref()
            .is_some_and(|r| r.job.is_some())
    }
}

/// The Animate panel.
pub fn animate_panel_ui(
    ui: &mut egui::Ui,
    doc: &Document,
    jobs: &Jobs,
    view: &mut ViewState,
    out: &mut Vec<Command>,
) {
    let Some(runtime) = jobs.anim_runtime.as_ref() else {
        ui.weak("Open a generic model to animate it.");
        return;
    };
    let mut anim = doc.anim.clone();
    ui.label(if doc.output.is_some() {
        "Animating the adapted model"
    } else {
        "Animating the generic (no fit yet)"
    });
    let posing = runtime.job.is_some();
    let max_jaw = runtime.max_jaw_deg.max(1.0);
    let names = runtime.names.clone();
    let regions = runtime.regions.clone();
    let mirror = runtime.mirror.clone();
    let sliders_before = (
        anim.contractions.clone(),
        anim.jaw_deg,
        anim.eyelids,
        anim.eyelids_each,
    );
    ui.horizontal(|ui| {
        if posing {
            ui.spinner();
            ui.weak("posing the face...");
        } else {
            ui.weak("pose at rest under these controls");
        }
    });
    ui.add_space(4.0);
    ui.label("Expression");
    let mut chosen = None;
    ui.horizontal_wrapped(|ui| {
        for (index, name) in EXPRESSION_NAMES.iter().enumerate() {
            if ui
                .selectable_label(anim.current == index && anim.blend == 0.0, *name)
                .clicked()
            {
                chosen = Some(*name);
            }
        }
    });
    let mut reblend = false;
    ui.horizontal(|ui| {
        let label = ui.label("Blend to");
        egui::ComboBox::from_id_salt("blend_target")
            .selected_text(EXPRESSION_NAMES.get(anim.target).copied().unwrap_or(""))
            .show_ui(ui, |ui| {
                for (index, name) in EXPRESSION_NAMES.iter().enumerate() {
                    reblend |= ui
                        .selectable_value(&mut anim.target, index, *name)
                        .changed();
                }
            })
            .response
            .labelled_by(label.id);
    });
    reblend |= ui
        .add(egui::Slider::new(&mut anim.blend, 0.0..=1.0).text("blend"))
        .changed();
    egui::CollapsingHeader::new("ARKit")
        .default_open(false)
        .show(ui, |ui| arkit_section_ui(ui, view, out));
    ui.separator();
    egui::CollapsingHeader::new("Timeline")
        .default_open(true)
        .show(ui, |ui| timeline_ui(ui, doc, view, out));
    ui.separator();

    ui.add(egui::Slider::new(&mut anim.jaw_deg, 0.0..=max_jaw).text("jaw (deg)"));
    ui.add(egui::Slider::new(&mut anim.eyelids, -0.5..=1.0).text("eyelids"));
    ui.horizontal(|ui| {
        ui.checkbox(&mut anim.mirror, "Mirror lock")
            .on_hover_text("A slider of one side moves its twin on the other side too");
        if ui.button("Reset").clicked() {
            anim.contractions.iter_mut().for_each(|c| *c = 0.0);
            anim.jaw_deg = 0.0;
            anim.eyelids = 0.0;
            anim.eyelids_each = [0.0; 2];
            anim.current = 0;
            anim.blend = 0.0;
        }
    });
    ui.separator();

    let mut moved: Option<(usize, f32)> = None;
    egui::ScrollArea::vertical()
        .id_salt("muscle_sliders")
        .show(ui, |ui| {
            let others = regions
                .iter()
                .filter(|r| !REGIONS.contains(&r.as_str()))
                .cloned();
            let mut order: Vec<String> = REGIONS.iter().map(|r| (*r).to_owned()).collect();
            order.extend(others);
            order.dedup();
            for region in order {
                let members: Vec<usize> =
                    (0..names.len()).filter(|&i| regions[i] == region).collect();
                if members.is_empty() {
                    continue;
                }
                let selected = view.view3d.selected_muscle;
                // A muscle clicked in the view opens its region to show its slider.
                let reveal =
                    view.view3d.scroll_to_muscle && selected.is_some_and(|s| members.contains(&s));
                egui::CollapsingHeader::new(format!("{region} ({})", members.len()))
                    .default_open(true)
                    .open(reveal.then_some(true))
                    .show(ui, |ui| {
                        for i in members {
                            let Some(value) = anim.contractions.get_mut(i) else {
                                continue;
                            };
                            let side = if names[i].ends_with("_left") {
                                " L"
                            } else if names[i].ends_with("_right") {
                                " R"
                            } else {
                                ""
                            };
                            let slider = egui::Slider::new(value, 0.0..=1.0)
                                .text(format!("{}{side}", short_name(&names[i])));
                            let response = if selected == Some(i) {
                                egui::Frame::new()
                                    .fill(ui.visuals().selection.bg_fill.gamma_multiply(0.6))
                                    .corner_radius(3.0)
                                    .show(ui, |ui| ui.add(slider))
                                    .inner
                            } else {
                                ui.add(slider)
                            }
                            .on_hover_text(&names[i]);
                            if selected == Some(i)
                                && std::mem::take(&mut view.view3d.scroll_to_muscle)
                            {
                                response.scroll_to_me(Some(egui::Align::Center));
                            }
                            if response.changed() {
                                moved = Some((i, *value));
                                // The slider in hand is the muscle the overlay shows white.
                                view.view3d.selected_muscle = Some(i);
                            }
                        }
                    });
            }
        });
    if let Some((i, value)) = moved {
        if anim.mirror {
            if let Some(Some(twin)) = mirror.get(i) {
                if let Some(slot) = anim.contractions.get_mut(*twin) {
                    *slot = value;
                }
            }
        }
    }
    if anim != doc.anim {
        out.push(Command::SetControls(anim.clone()));
    }
    if let Some(name) = chosen {
        out.push(Command::ApplyExpression(name.to_owned()));
    } else if reblend {
        out.push(Command::Reblend);
    }
    let sliders_after = (
        anim.contractions.clone(),
        anim.jaw_deg,
        anim.eyelids,
        anim.eyelids_each,
    );
    if sliders_after != sliders_before || chosen.is_some() || reblend {
        // The user posed the face by hand: the sliders take it back from the timeline.
        view.playback.engaged = false;
        view.playback.playing = false;
    }
}
