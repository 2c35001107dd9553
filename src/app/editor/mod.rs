//! The editor: owns the state and lays out the menu bar, the Pipeline panel, the central tabs
//! (3D view | Landmarks) and the status bar. `Editor::ui` is the whole frame, shared by the eframe
//! window and the `egui_kittest` tests.

mod animation;
mod notices;
mod prompts;
mod scan;
mod tuning;

use std::path::PathBuf;
use std::time::Instant;

use glam::Vec2;

use crate::adapt::{AdaptError, Method};
use crate::app::animate::animate_panel_ui;
use crate::app::cylindrical_view::{cylindrical_tab_ui, CylindricalView};
use crate::app::document::Document;
use crate::app::jobs::Jobs;
use crate::app::landmarks_view::landmarks_view_ui;
use crate::app::menu::{menu_ui, open_prompt_ui, save_prompt_ui};
use crate::app::notices::{cursor_notice_ui, notices_ui};
use crate::app::pipeline_panel::pipeline_panel_ui;
use crate::app::project_state::{ProjectState, AUTOSAVE_SECONDS};
use crate::app::prompts::OpenKind;
use crate::app::runner::Runner;
use crate::app::session::{Fit, PipelineOutput, Session};
use crate::app::shortcuts::{shortcuts, shortcuts_window_ui};
use crate::app::state::{
    landmark_label, Landmarks, Level, Notice, NoticeSource, Pick, ShownStage, Side, SidePanel,
    StageMark,
};
use crate::app::status_bar::status_bar_ui;
use crate::app::tune_panel::tune_panel_ui;
use crate::app::undo::{EditState, UndoStack};
use crate::app::view_state::{Tab, ViewState};
use crate::app::viewport::viewport_ui;
use crate::app::viewport_state::Viewport3d;

/// The editor window: the document, the work in flight and the view of it.
pub struct Editor {
    /// What is saved, undone and fitted.
    pub(super) doc: Document,
    /// The fit, opens, export, bake and simulation in flight.
    pub(super) jobs: Jobs,
    /// Tabs, panes, cameras, toggles, prompts and notices.
    pub(super) view: ViewState,
    /// Undo / redo of the edits.
    pub(super) undo: UndoStack<EditState>,
    /// Set by `undo` / `redo` for the rest of the frame.
    pub(super) history_moved: bool,
    /// The project file, autosave, recovery and close state.
    pub(super) project: ProjectState,
    /// Recent files, newest first.
    pub(super) recent: Vec<(OpenKind, PathBuf)>,
    /// Where Recent files are kept across runs; `None`: in memory only.
    pub(super) recent_file: Option<PathBuf>,
    /// The window's wgpu device, queue and egui renderer, for the 3D view.
    pub(super) render_state: Option<egui_wgpu::RenderState>,
}

impl Editor {
    /// An editor on `session`, with the generic's six preset from the rig.
    pub fn new(mut session: Session) -> Self {
        let warnings = std::mem::take(&mut session.warnings);
        let mut editor = Self {
            doc: Document::new(session),
            jobs: Jobs::default(),
            view: ViewState::default(),
            undo: UndoStack::default(),
            history_moved: false,
            project: ProjectState::default(),
            recent: Vec::new(),
            recent_file: None,
            render_state: None,
        };
        editor.set_notices(
            NoticeSource::Load,
            warnings.into_iter().map(|w| (Level::Warning, w, None)),
            0.0,
        );
        editor.apply_generic_preset(0.0);
        // A new session has nothing unsaved.
        editor.mark_saved();
        editor
    }

    /// Places the generic's six where the rig puts them.
    pub(in crate::app) fn apply_generic_preset(&mut self, time: f64) {
        let preset = self.doc.session.generic_preset;
        for (index, pixel) in preset.iter().enumerate() {
            if let Some(pixel) = pixel {
                if let Err(message) = self.place(Side::Generic, index, *pixel, time) {
                    self.notify(
                        Level::Error,
                        format!("generic preset {}: {message}", landmark_label(index)),
                        None,
                        time,
                    );
                }
            }
        }
    }

    /// The side and landmark the next click is for: the scan's first missing landmark, else the
    /// generic's (whose six normally come preset).
    pub fn next_to_place(&self) -> Option<(Side, usize)> {
        self.doc.next_to_place()
    }

    /// Both sides' landmarks.
    pub fn landmarks(&self) -> &Landmarks {
        &self.doc.landmarks
    }

    /// The state mark of each stage, in `Stage::ALL` order.
    pub fn marks(&self) -> &[StageMark; 4] {
        &self.doc.marks
    }

    /// The last pipeline result, if any.
    pub fn output(&self) -> Option<&PipelineOutput> {
        self.doc.output.as_ref()
    }

    /// Recent files, newest first (what File > Recent files lists).
    pub fn recent_files(&self) -> &[(OpenKind, PathBuf)] {
        &self.recent
    }

    /// The notices raised so far (newest last).
    pub fn notices(&self) -> &[Notice] {
        &self.view.notices
    }

    /// Where image pixel `pixel` of `side`'s pane was drawn in the last Landmarks frame (for tests and
    /// scripted clicks); `None` before the pane was first shown.
    pub fn pane_screen_pos(&self, side: Side, pixel: Vec2) -> Option<egui::Pos2> {
        let slot = match side {
            Side::Generic => 0,
            Side::Scan => 1,
        };
        self.view.mappings[slot].map(|m| m.to_screen(pixel))
    }

    /// Gives the 3D view the window's wgpu renderer (eframe's `Frame::wgpu_render_state`).
    pub fn set_render_state(&mut self, render_state: egui_wgpu::RenderState) {
        self.render_state = Some(render_state);
    }

    /// The 3D view's state (camera, display toggles, muscle hover and selection).
    pub fn view3d(&self) -> &Viewport3d {
        &self.view.view3d
    }

    /// The 3D view's state, to change.
    pub fn view3d_mut(&mut self) -> &mut Viewport3d {
        &mut self.view.view3d
    }

    /// The Cylindrical tab's state (its chart, hover and framing).
    pub fn cylindrical(&self) -> &CylindricalView {
        &self.view.cylindrical
    }

    /// The session the editor was opened on.
    pub fn session(&self) -> &Session {
        &self.doc.session
    }

    /// Places landmark `index` of `side` at image pixel `pixel`, as a click there would (without
    /// guided picking's choice of the next landmark).
    pub fn place_landmark(
        &mut self,
        side: Side,
        index: usize,
        pixel: Vec2,
        time: f64,
    ) -> Result<(), String> {
        self.place(side, index, pixel, time)
    }

    /// Places the scan's six at the sample's true pixels (the smoke test; nothing without a truth).
    pub fn place_sample_truth(&mut self, time: f64) {
        let Some(truth) = self.doc.session.truth else {
            return;
        };
        for (index, pixel) in truth.pixels.iter().enumerate() {
            if let Err(message) = self.place(Side::Scan, index, *pixel, time) {
                self.notify(
                    Level::Error,
                    format!("{}: {message}", landmark_label(index)),
                    None,
                    time,
                );
            }
        }
    }

    /// Shows `message` as an error notice (a session that could not be opened).
    pub fn report_error(&mut self, message: String) {
        self.notify(Level::Error, message, None, 0.0);
    }

    /// The central tab shown.
    pub fn tab(&self) -> Tab {
        self.view.tab
    }

    /// Switches the central tab.
    pub fn set_tab(&mut self, tab: Tab) {
        self.view.tab = tab;
    }

    /// Chooses which stage's skin the 3D view shows (as the Pipeline panel's selector does).
    pub fn set_shown(&mut self, stage: ShownStage) {
        self.view.shown = stage;
    }

    /// What the left panel shows.
    pub fn side_panel(&self) -> SidePanel {
        self.view.side_panel
    }

    /// Switches the left panel (Pipeline or Animate); Animate shows its physics in the 3D view.
    pub fn set_side_panel(&mut self, panel: SidePanel) {
        self.view.side_panel = panel;
        if panel == SidePanel::Animate {
            self.view.tab = Tab::View3d;
        }
    }

    /// Switches the adaptation method.
    pub fn set_method(&mut self, method: Method) {
        self.doc.method = method;
    }

    /// True when every stage is done for the current landmarks.
    pub fn reached_muscles(&self) -> bool {
        self.doc.reached_muscles()
    }

    /// True while a background run is in flight.
    pub fn busy(&self) -> bool {
        self.jobs.runner.busy()
    }

    /// Shows wall-clock figures (frame, stage and pipeline times) as dashes, so that two renders of the
    /// same state are the same pixels (the committed snapshot tests).
    pub fn set_stable_display(&mut self, on: bool) {
        self.view.stable_display = on;
    }

    /// How many cancelled background runs have not stopped yet.
    pub fn stopping_runs(&self) -> usize {
        self.jobs.runner.stopping()
    }

    /// Locates `pixel` on `side`'s mesh and stores it as landmark `index`.
    pub(in crate::app) fn place(
        &mut self,
        side: Side,
        index: usize,
        pixel: Vec2,
        _time: f64,
    ) -> Result<(), String> {
        let source = match side {
            Side::Generic => self.doc.session.generic.clone(),
            Side::Scan => self.scan_pane_source(),
        }
        .ok_or_else(|| format!("no {} image is loaded", side.title()))?;
        let located = (source.locate)(index, pixel).map_err(|e| e.to_string())?;
        let slot = self
            .doc
            .landmarks
            .side_mut(side)
            .picks
            .get_mut(index)
            .ok_or_else(|| format!("there is no landmark {index}"))?;
        *slot = Some(Pick { pixel, located });
        self.inputs_changed();
        Ok(())
    }

    /// With Live on, reruns the fit after a landmark edit. Paper mode reruns at once, every drag frame.
    /// Refined mode, while a landmark is dragged, shows paper mode's result at once and starts a warm
    /// refined re-fit from the last refined result (the next drag frame cancels it if it is stale);
    /// when the drag ends a full, cold refined fit confirms the result.
    pub(in crate::app) fn after_edit(&mut self, dragging: bool, time: f64) {
        if !self.doc.live || !self.doc.landmarks.complete() || self.doc.session.pipeline.is_none() {
            return;
        }
        match (self.doc.method, dragging) {
            (Method::Refined, true) => {
                self.run_fit(Fit::PaperPreview, time);
                self.run_fit(Fit::RefinedWarm, time);
            }
            (method, _) => self.run_fit(Fit::of(method), time),
        }
    }

    /// Removes landmark `index` on `side`.
    pub(in crate::app) fn remove(&mut self, side: Side, index: usize) {
        if let Some(slot) = self.doc.landmarks.side_mut(side).picks.get_mut(index) {
            *slot = None;
            self.inputs_changed();
        }
    }

    /// Marks results stale after an edit of the landmarks or the method.
    pub(in crate::app) fn inputs_changed(&mut self) {
        self.doc.inputs_changed();
    }

    /// Runs the pipeline now: inline in paper mode, on the worker in refined mode.
    pub fn run_pipeline(&mut self, time: f64) {
        self.run_fit(Fit::of(self.doc.method), time);
    }

    /// Runs `fit` now: paper mode inline, refined mode on the worker (replacing a run in flight).
    fn run_fit(&mut self, fit: Fit, time: f64) {
        let Some(pipeline) = self.doc.session.pipeline.clone() else {
            self.notify(
                Level::Error,
                "no pipeline: load a scan and a generic model first".into(),
                None,
                time,
            );
            return;
        };
        let (Some(generic), Some(scan)) = (
            self.doc.landmarks.generic.located(),
            self.doc.landmarks.scan.located(),
        ) else {
            let missing =
                12 - self.doc.landmarks.generic.placed() - self.doc.landmarks.scan.placed();
            self.notify(
                Level::Error,
                format!("place all twelve landmarks first ({missing} missing)"),
                None,
                time,
            );
            return;
        };
        match fit.method() {
            Method::Paper => {
                let result = Runner::run_inline(pipeline.as_ref(), fit, generic, scan);
                self.finish(result, time);
            }
            Method::Refined => {
                // A warm re-fit while dragging keeps the marks of the preview on screen; a cold run
                // replacing a run in flight keeps the marks from before the first.
                if fit == Fit::Refined {
                    if self.jobs.marks_before_run.is_none() {
                        self.jobs.marks_before_run = Some(self.doc.marks.clone());
                    }
                    for mark in self.doc.marks.iter_mut().skip(1) {
                        *mark = StageMark::Running;
                    }
                }
                self.jobs.runner.start(pipeline, fit, generic, scan);
            }
        }
    }

    /// Cancels a background run.
    pub(in crate::app) fn cancel_run(&mut self, time: f64) {
        if self.jobs.runner.busy() {
            self.jobs.runner.cancel();
            // The result still shown is the one before the run: its marks come back, out of date.
            if let Some(marks) = self.jobs.marks_before_run.take() {
                self.doc.marks = marks;
            }
            self.inputs_changed();
            self.notify(Level::Info, "pipeline cancelled".into(), None, time);
        }
    }

    /// Records a pipeline result (or its error) in the stage marks.
    fn finish(&mut self, result: Result<PipelineOutput, AdaptError>, time: f64) {
        self.jobs.marks_before_run = None;
        match result {
            Ok(output) => {
                for (mark, ms) in self.doc.marks.iter_mut().skip(1).zip(output.stage_ms) {
                    *mark = StageMark::Done { ms };
                }
                if self.view.shown == ShownStage::Generic {
                    self.view.shown = ShownStage::Muscles;
                }
                self.set_fit_notices(output.adapted.as_deref(), time);
                self.doc.output = Some(output);
            }
            Err(error) => {
                let message = error.to_string();
                for mark in self.doc.marks.iter_mut().skip(1) {
                    *mark = StageMark::Failed(message.clone());
                }
                let text = format!("pipeline failed: {message}");
                self.set_notices(NoticeSource::Fit, [(Level::Error, text, None)], time);
            }
        }
    }

    /// Polls the worker and records its result.
    fn poll_runner(&mut self, time: f64) {
        if let Some(result) = self.jobs.runner.poll() {
            self.finish(result, time);
        }
    }

    /// The whole editor frame.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let now = Instant::now();
        if let Some(last) = self.view.last_frame {
            let ms = now.duration_since(last).as_secs_f32() * 1000.0;
            // Smoothed so the number is readable.
            self.view.frame_ms = if self.view.frame_ms == 0.0 {
                ms
            } else {
                self.view.frame_ms * 0.9 + ms * 0.1
            };
        }
        self.view.last_frame = Some(now);
        let time = ui.input(|i| i.time);
        self.poll_runner(time);
        self.poll_opening(time);
        self.doc.refresh_tuned();
        self.poll_export(time);
        self.poll_scan_render(ui.ctx(), time);
        self.poll_skin_bake(Some(ui.ctx()), time);
        if self.jobs.active() {
            ui.ctx().request_repaint();
        }
        if ui.input(|i| i.viewport().close_requested()) {
            self.request_close(ui.ctx());
        }
        let mut out = Vec::new();
        shortcuts(ui, &self.jobs, &mut self.view, &mut out);
        self.apply_all(out, time);
        self.dropped_files_ui(ui.ctx(), time);
        self.step_animation(ui.ctx(), time);
        let before = self.edit_state();

        let mut out = Vec::new();
        let undo_depth = self.undo_depth();
        egui::Panel::top("menu_bar").show(ui, |ui| {
            menu_ui(
                ui,
                &self.doc,
                &self.jobs,
                &mut self.view,
                &self.recent,
                undo_depth,
                &mut out,
            )
        });
        self.apply_all(out, time);
        egui::Panel::bottom("status_bar").show(ui, |ui| {
            status_bar_ui(ui, &self.doc, &self.jobs, &self.view)
        });
        let mut out = Vec::new();
        notices_ui(ui, &self.doc, &mut self.view, &mut out);
        self.apply_all(out, time);
        egui::Panel::left("pipeline_panel")
            .default_size(260.0)
            .resizable(true)
            .show(ui, |ui| {
                ui.horizontal(|ui| {
                    ui.selectable_value(&mut self.view.side_panel, SidePanel::Pipeline, "Pipeline");
                    if ui
                        .selectable_value(&mut self.view.side_panel, SidePanel::Animate, "Animate")
                        .clicked()
                    {
                        // The physics shows in the 3D view.
                        self.view.tab = Tab::View3d;
                    }
                    if ui
                        .selectable_value(&mut self.view.side_panel, SidePanel::Tune, "Tune")
                        .clicked()
                    {
                        self.view.tab = Tab::View3d;
                    }
                });
                ui.separator();
                match self.view.side_panel {
                    SidePanel::Pipeline => {
                        let mut out = Vec::new();
                        pipeline_panel_ui(ui, &self.doc, &self.jobs, &mut self.view, &mut out);
                        self.apply_all(out, time);
                    }
                    SidePanel::Animate => {
                        let mut out = Vec::new();
                        animate_panel_ui(ui, &self.doc, &self.jobs, &mut self.view, &mut out);
                        self.apply_all(out, time);
                    }
                    SidePanel::Tune => {
                        let mut out = Vec::new();
                        tune_panel_ui(ui, &self.doc, &mut self.view, &mut out);
                        self.apply_all(out, time);
                    }
                }
            });
        egui::CentralPanel::default().show(ui, |ui| {
            ui.horizontal(|ui| {
                ui.selectable_value(&mut self.view.tab, Tab::View3d, "3D view");
                ui.selectable_value(&mut self.view.tab, Tab::Landmarks, "Landmarks");
                ui.selectable_value(&mut self.view.tab, Tab::Cylindrical, "Cylindrical");
            });
            ui.separator();
            match self.view.tab {
                Tab::View3d => {
                    let mut out = Vec::new();
                    let render_state = self.render_state.clone();
                    viewport_ui(
                        ui,
                        &self.doc,
                        &self.jobs,
                        &mut self.view,
                        render_state.as_ref(),
                        &mut out,
                    );
                    self.apply_all(out, time);
                }
                Tab::Landmarks => {
                    let mut out = Vec::new();
                    landmarks_view_ui(ui, &self.doc, &self.jobs, &mut self.view, &mut out);
                    self.apply_all(out, time);
                }
                Tab::Cylindrical => {
                    let view = &mut self.view;
                    cylindrical_tab_ui(
                        ui,
                        &self.doc,
                        &mut view.cylindrical,
                        &mut view.view3d.selected_vertex,
                    )
                }
            }
        });
        let mut out = Vec::new();
        shortcuts_window_ui(ui.ctx(), &mut self.view);
        open_prompt_ui(ui.ctx(), &mut self.view, &mut out);
        save_prompt_ui(ui.ctx(), &mut self.view, &mut out);
        self.apply_all(out, time);
        self.project_modals_ui(ui.ctx(), time);
        if std::mem::take(&mut self.project.close_pending) {
            self.close_now(ui.ctx());
        }
        cursor_notice_ui(ui.ctx(), &self.view, time);
        // A held button is a gesture in progress: its changes become one undo step when it ends.
        let gesture = ui.input(|i| i.pointer.any_down());
        // An undo or redo from the Edit menu moved the history itself: not an edit to record.
        if !std::mem::take(&mut self.history_moved) {
            let after = self.edit_state();
            self.undo.observe(&before, &after, gesture);
        }
        self.autosave_tick(time);
        self.update_title(ui.ctx());
        // The autosave clock runs on input time: keep frames coming while there is work to keep.
        if self.dirty() {
            ui.ctx()
                .request_repaint_after(std::time::Duration::from_secs_f64(AUTOSAVE_SECONDS));
        }
    }

    /// The editable state an undo step restores.
    pub fn edit_state(&self) -> EditState {
        self.doc.edit_state()
    }

    /// Goes back one edit (Ctrl+Z); false when there is nothing to undo.
    pub fn undo(&mut self, time: f64) -> bool {
        let current = self.edit_state();
        match self.undo.undo(&current) {
            Some(previous) => {
                self.restore(previous, time);
                true
            }
            None => false,
        }
    }

    /// Reapplies the edit undone last (Ctrl+Shift+Z); false when there is nothing to redo.
    pub fn redo(&mut self, time: f64) -> bool {
        let current = self.edit_state();
        match self.undo.redo(&current) {
            Some(next) => {
                self.restore(next, time);
                true
            }
            None => false,
        }
    }

    /// How many edits can be undone and redone.
    pub fn undo_depth(&self) -> (usize, usize) {
        (self.undo.undo_len(), self.undo.redo_len())
    }

    /// Puts an undone or redone state back, and (with Live) refits to it.
    fn restore(&mut self, state: EditState, time: f64) {
        self.history_moved = true;
        // Only a change of the fit's inputs refits; an animation slider does not.
        let refit = self.doc.landmarks != state.landmarks || self.doc.method != state.method;
        self.doc.landmarks = state.landmarks;
        self.doc.method = state.method;
        self.doc.live = state.live;
        self.doc.anim = state.anim;
        self.doc.tuning = state.tuning;
        self.doc.units = state.units;
        self.doc.refresh_tuned();
        if !refit {
            return;
        }
        self.inputs_changed();
        self.after_edit(false, time);
    }
}
