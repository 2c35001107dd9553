//! Projects (File > Save, Save As, Open project), the autosave to a recovery file and the offer to
//! restore it, and the warning before closing with unsaved changes.
//!
//! A project (`io::project`, DESIGN §4) records where the scan and the generic come from and the user's
//! edits (`EditState`): both landmark sets, the method, Live and the Animate panel. Opening one
//! rebuilds the session from its files on a worker, puts the edits back and reruns the fit, so the
//! result is the one that was saved.
//!
//! **Dirty** means the edits or the files differ from what was last saved or opened; the title shows
//! it with a `*`. **Autosave**: while dirty, the editor writes the project to a recovery file once a
//! minute (only when something changed since the last one):
//! - beside the project, `NAME.facefit.recovery`, once the project has been saved;
//! - before that, `untitled.facefit.recovery` in the platform data folder (`$XDG_DATA_HOME/facefit`,
//!   else `~/.local/share/facefit`; `%LOCALAPPDATA%\facefit` on Windows; `~/Library/Application
//!   Support/facefit` on macOS). DESIGN §4 names no place, so this is the choice.
//!
//! A clean save removes it, and so does closing the window (after Save or Discard). One left behind
//! means the editor did not close: at the next start, when it is newer than its project (or there is
//! no project), a modal offers to restore it.

use std::path::{Path, PathBuf};

use glam::{Vec2, Vec3};

use super::editor::Editor;
use super::project_state::{
    animation_record, autosave_due, edit_state_of, recovery_path, with_project_extension, Baseline,
};
use super::prompts::{OpenKind, SaveKind, SavePrompt};
use super::session::{ScanOrigin, Session};
use super::state::{
    landmark_label, LandmarkSet, Landmarks, Level, NoticeSource, ShownStage, Side, StageMark,
};
use crate::adapt::landmarks::{snap_point, Located, Route};
use crate::geom::bvh::MeshBvh;
use crate::geom::SurfacePoint;
use crate::io::landmarks::LANDMARK_NAMES;
use crate::io::project::{
    relative_to, PickRecord, ProjectFile, ProjectLandmarks, SampleScan, ScanSource, SurfaceRecord,
    PROJECT_FORMAT,
};

impl Editor {
    /// The state a project holds, for dirtiness.
    fn baseline(&self) -> Baseline {
        Baseline {
            edits: self.edit_state(),
            scan: self.doc.session.scan_origin.clone(),
            generic: self.doc.session.generic_dir.clone(),
        }
    }

    /// Takes the current state as the saved one (a new editor, a save, an open).
    pub(super) fn mark_saved(&mut self) {
        self.project.saved = Some(self.baseline());
    }

    /// True when there are changes since the project was last saved or opened.
    pub fn dirty(&self) -> bool {
        self.project.saved.as_ref() != Some(&self.baseline())
    }

    /// The project file, once saved or opened.
    pub fn project_path(&self) -> Option<&Path> {
        self.project.path.as_deref()
    }

    /// The window title: the project's name (or "untitled") and `*` when there are unsaved changes.
    pub fn title(&self) -> String {
        let name = self
            .project
            .path
            .as_ref()
            .and_then(|p| p.file_name())
            .map_or_else(|| "untitled".into(), |n| n.to_string_lossy().into_owned());
        let star = if self.dirty() { " *" } else { "" };
        format!("facefit - {name}{star}")
    }

    /// Sends the title to the window when it changed.
    pub(super) fn update_title(&mut self, ctx: &egui::Context) {
        let title = self.title();
        if title != self.project.title_sent {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.project.title_sent = title;
        }
    }

    /// Where the untitled recovery file goes (the platform data folder by default; tests use their own).
    pub fn set_data_dir(&mut self, dir: PathBuf) {
        self.project.data_dir = dir;
    }

    /// The recovery file for the current project (or the untitled one).
    pub fn recovery_path(&self) -> PathBuf {
        recovery_path(self.project.path.as_deref(), &self.project.data_dir)
    }

    /// The project document of the current state, with paths relative to `dir` where they lie inside it.
    pub fn project_document(&self, dir: &Path) -> Result<ProjectFile, String> {
        let scan = match &self.doc.session.scan_origin {
            Some(ScanOrigin::File { path, texture }) => ScanSource {
                path: Some(relative_to(dir, path)),
                texture: texture.as_deref().map(|t| relative_to(dir, t)),
                sample: None,
                units: self.doc.units.clone(),
            },
            Some(ScanOrigin::Sample { seed, triangles }) => ScanSource {
                path: None,
                texture: None,
                sample: Some(SampleScan {
                    seed: *seed,
                    triangles: *triangles,
                }),
                units: self.doc.units.clone(),
            },
            None => {
                return Err(
                    "the scan was not opened from a file (or its reflectance image was \
                            replaced on the sample), so a project cannot say where it is; open \
                            the scan with File > Open scan first"
                        .into(),
                )
            }
        };
        let generic = self.doc.session.generic_dir.as_deref().ok_or_else(|| {
            "the generic model was not opened from a folder; open it with File > Open generic \
             model folder first"
                .to_owned()
        })?;
        let state = self.edit_state();
        let set = |set: &LandmarkSet| -> std::collections::BTreeMap<String, PickRecord> {
            set.picks
                .iter()
                .zip(LANDMARK_NAMES)
                .filter_map(|(pick, name)| {
                    pick.map(|p| {
                        (
                            name.to_owned(),
                            PickRecord {
                                pixel: p.pixel.to_array(),
                                point: p.point().to_array(),
                                surface: Some(SurfaceRecord {
                                    triangle: p.located.surface.triangle,
                                    bary: p.located.surface.bary,
                                    route: p.located.route.name().into(),
                                    candidates: p.located.candidates,
                                }),
                            },
                        )
                    })
                })
                .collect()
        };
        let animation = animation_record(&state.anim, &self.rig_muscle_names())?;
        Ok(ProjectFile {
            format: PROJECT_FORMAT.into(),
            scan,
            generic: if crate::model::bundled::is_bundled(generic) {
                crate::model::bundled::BUNDLED.into()
            } else {
                relative_to(dir, generic)
            },
            landmarks: ProjectLandmarks {
                generic: set(&state.landmarks.generic),
                scan: set(&state.landmarks.scan),
            },
            method: state.method,
            live: state.live,
            animation,
            tuning: state.tuning,
        })
    }

    /// The generic rig's muscle names, in rig order (the order of the Animate panel's values).
    fn rig_muscle_names(&self) -> Vec<String> {
        self.doc.session.meshes.as_ref().map_or_else(Vec::new, |m| {
            m.generic
                .rig
                .muscles
                .iter()
                .map(|m| m.name().to_owned())
                .collect()
        })
    }

    /// Opens the project `path` on a worker (File > Open project, Ctrl+O, `--project`).
    pub fn open_project(&mut self, path: &Path, time: f64) {
        self.open_project_file(path, false, time);
    }

    /// Writes the project to `path` (atomically) and makes it the editor's project.
    pub fn save_project(&mut self, path: &Path, time: f64) -> Result<(), String> {
        let path = with_project_extension(path);
        let dir = path.parent().unwrap_or(Path::new(""));
        let document = self
            .project_document(dir)
            .map_err(|m| format!("cannot save {}: {m}", path.display()))?;
        document.save(&path).map_err(|e| e.to_string())?;
        // The recovery of the old name (or the untitled one) and of the new one are both out of date.
        self.remove_recovery();
        self.project.path = Some(path.clone());
        self.remove_recovery();
        self.mark_saved();
        self.add_recent(OpenKind::Project, &path);
        self.notify(Level::Info, format!("saved {}", path.display()), None, time);
        Ok(())
    }

    /// File > Save (Ctrl+S): to the project's file, or Save As for an untitled one.
    pub fn save(&mut self, time: f64) {
        match self.project.path.clone() {
            Some(path) => {
                if let Err(message) = self.save_project(&path, time) {
                    self.notify(Level::Error, message, None, time);
                }
            }
            None => self.save_as_prompt(),
        }
    }

    /// File > Save As (Ctrl+Shift+S): asks for the file.
    pub fn save_as_prompt(&mut self) {
        self.view.save_prompt = Some(SavePrompt::at(
            SaveKind::Project,
            self.project.path.as_deref(),
        ));
    }

    /// Writes the recovery file now (the autosave's work); returns where.
    pub fn write_recovery(&mut self) -> Result<PathBuf, String> {
        let path = self.recovery_path();
        let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
        std::fs::create_dir_all(&dir)
            .map_err(|e| format!("{}: cannot create the folder: {e}", dir.display()))?;
        let document = self
            .project_document(&dir)
            .map_err(|m| format!("autosave to {}: {m}", path.display()))?;
        document.save(&path).map_err(|e| e.to_string())?;
        self.project.autosaved = Some(self.baseline());
        log::info!("autosaved to {}", path.display());
        Ok(path)
    }

    /// Removes this editor's recovery file (after a clean save or exit); a missing one is fine.
    fn remove_recovery(&mut self) {
        let path = self.recovery_path();
        if path.exists() {
            if let Err(e) = std::fs::remove_file(&path) {
                log::warn!("{}: cannot remove the recovery file: {e}", path.display());
            }
        }
        self.project.autosaved = None;
    }

    /// Once a minute while dirty: writes the recovery file if the state changed since the last one.
    pub(super) fn autosave_tick(&mut self, time: f64) {
        if !autosave_due(self.project.last_autosave, time) {
            return;
        }
        self.project.last_autosave = time;
        if !self.dirty() || self.project.autosaved.as_ref() == Some(&self.baseline()) {
            return;
        }
        if let Err(message) = self.write_recovery() {
            // A scripted session has nothing to record; a real failure is worth a line in the log.
            log::warn!("{message}");
        }
    }

    /// At start, for the editor opened on `project` (or untitled): offers to restore a recovery file
    /// left by a session that did not close, when it is newer than its project (or there is no
    /// project). Returns the file offered.
    pub fn check_recovery(&mut self, project: Option<&Path>) -> Option<PathBuf> {
        let recovery = recovery_path(project, &self.project.data_dir);
        let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
        let found = modified(&recovery)?;
        let newer = match project {
            Some(project) => modified(project).is_none_or(|p| found > p),
            None => true,
        };
        if newer {
            self.project.offer = Some(recovery.clone());
            Some(recovery)
        } else {
            None
        }
    }

    /// The recovery file offered at start, while the offer is open.
    pub fn recovery_offer(&self) -> Option<&Path> {
        self.project.offer.as_deref()
    }

    /// Restores the offered recovery file: opens it like a project, keeping the project's name, with
    /// the changes unsaved.
    pub fn restore_recovery(&mut self, time: f64) {
        if let Some(path) = self.project.offer.take() {
            self.open_project_file(&path, true, time);
        }
    }

    /// Declines the offer and removes the recovery file.
    pub fn discard_recovery(&mut self) {
        if let Some(path) = self.project.offer.take() {
            if let Err(e) = std::fs::remove_file(&path) {
                log::warn!("{}: cannot remove: {e}", path.display());
            }
        }
    }

    /// Applies an opened project (or recovery file): the new session, then the recorded edits, then the
    /// fit rerun. A project that does not fit the session it names (an unknown muscle or expression)
    /// leaves the editor as it was.
    pub(super) fn apply_project(
        &mut self,
        path: &Path,
        project: &ProjectFile,
        session: Session,
        recovery: bool,
        time: f64,
    ) -> Result<(), String> {
        let names: Vec<String> = session.meshes.as_ref().map_or_else(Vec::new, |m| {
            m.generic
                .rig
                .muscles
                .iter()
                .map(|m| m.name().to_owned())
                .collect()
        });
        let edits = edit_state_of(project, &names, &relocator(&session))
            .map_err(|m| format!("{}: {m}", path.display()))?;
        self.replace_session(session);
        self.doc.landmarks = edits.landmarks;
        self.doc.method = edits.method;
        self.doc.live = edits.live;
        self.doc.anim = edits.anim;
        self.doc.tuning = edits.tuning;
        self.doc.units = edits.units;
        self.inputs_changed();
        if !recovery {
            self.project.path = Some(path.to_path_buf());
            self.mark_saved();
            self.add_recent(OpenKind::Project, path);
        } else {
            // The restored work is not in the project file: it stays unsaved (and autosaved).
            self.project.saved = None;
            self.project.autosaved = Some(self.baseline());
        }
        if self.doc.landmarks.complete() {
            self.run_pipeline(time);
        }
        Ok(())
    }

    /// Puts a whole new session in place of the old one; everything computed from the old goes.
    fn replace_session(&mut self, session: Session) {
        self.jobs.runner.cancel();
        self.undo.clear();
        self.doc.session = session;
        self.doc.landmarks = Landmarks::default();
        self.view.views = Default::default();
        self.view.mappings = [None, None];
        self.view.textures = [None, None];
        self.doc.output = None;
        self.doc.marks = std::array::from_fn(|_| StageMark::Pending);
        self.jobs.marks_before_run = None;
        self.view.shown = ShownStage::Generic;
        self.view.view3d.forget_scan();
        self.view.view3d.forget_generic();
        self.view.view3d.camera = None;
        self.jobs.anim_runtime = None;
        self.jobs.loose = Default::default();
        self.doc.units = self.doc.session.scan_units.clone();
        self.jobs.scan_orbit = Default::default();
        self.view.scan_pane_choice = Default::default();
        let warnings = std::mem::take(&mut self.doc.session.warnings);
        self.forget_fit_notices();
        self.set_notices(
            NoticeSource::Load,
            warnings.into_iter().map(|w| (Level::Warning, w, None)),
            0.0,
        );
    }

    /// A close request from the window: goes through when there is nothing to lose, else it is held
    /// and the Save / Discard / Cancel modal opens.
    pub fn request_close(&mut self, ctx: &egui::Context) {
        if self.project.close_allowed || !self.dirty() {
            self.project.close_allowed = true;
            if self.project.autosaved.is_some() {
                self.remove_recovery();
            }
            return;
        }
        ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
        self.project.close_dialog = true;
    }

    /// True once the window may close (nothing unsaved, or the user chose Save or Discard).
    pub fn close_allowed(&self) -> bool {
        self.project.close_allowed
    }

    /// True while the close-with-unsaved-changes modal is open.
    pub fn close_dialog_open(&self) -> bool {
        self.project.close_dialog
    }

    /// Lets the window close and closes it.
    pub(super) fn close_now(&mut self, ctx: &egui::Context) {
        self.project.close_dialog = false;
        self.project.close_allowed = true;
        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
    }

    /// The modals: the recovery offer and the close warning.
    pub(super) fn project_modals_ui(&mut self, ctx: &egui::Context, time: f64) {
        if let Some(path) = self.project.offer.clone() {
            let busy = self.jobs.opening.is_some();
            egui::Modal::new(egui::Id::unique("recovery_offer")).show(ctx, |ui| {
                ui.heading("Restore unsaved work?");
                ui.label("facefit did not close normally last time. It kept the unsaved work in");
                ui.monospace(path.display().to_string());
                ui.add_space(6.0);
                ui.horizontal(|ui| {
                    if ui
                        .add_enabled(!busy, egui::Button::new("Restore"))
                        .on_disabled_hover_text("wait for the project to finish opening")
                        .clicked()
                    {
                        self.restore_recovery(time);
                    }
                    if ui.button("Discard").clicked() {
                        self.discard_recovery();
                    }
                });
            });
        }
        if self.project.close_dialog {
            let name = self
                .project
                .path
                .as_ref()
                .and_then(|p| p.file_name())
                .map_or_else(
                    || "the untitled project".into(),
                    |n| n.to_string_lossy().into_owned(),
                );
            egui::Modal::new(egui::Id::unique("close_unsaved")).show(ctx, |ui| {
                ui.heading("Unsaved changes");
                ui.label(format!("Save the changes to {name} before closing?"));
                ui.add_space(6.0);
                ui.horizontal(|ui| {
                    if ui.button("Save").clicked() {
                        match self.project.path.clone() {
                            Some(path) => match self.save_project(&path, time) {
                                Ok(()) => self.close_now(ctx),
                                Err(message) => {
                                    self.project.close_dialog = false;
                                    self.notify(Level::Error, message, None, time);
                                }
                            },
                            None => {
                                self.project.close_dialog = false;
                                self.project.close_after_save = true;
                                self.save_as_prompt();
                            }
                        }
                    }
                    if ui.button("Discard").clicked() {
                        self.remove_recovery();
                        self.close_now(ctx);
                    }
                    if ui.button("Cancel").clicked() {
                        self.project.close_dialog = false;
                    }
                });
            });
        }
    }
}

/// How `session` puts a project's recorded landmarks back on its meshes: the recorded surface point
/// where it is still on the same place of the mesh (the landmark is then the click it was, route and
/// all); else (an older project, or a mesh file that changed) the saved point snapped onto the mesh. A
/// scripted session without meshes locates the saved pixel through its pane.
fn relocator(
    session: &Session,
) -> impl Fn(Side, usize, &PickRecord) -> Result<Located, String> + '_ {
    // Built only for a landmark that must be snapped (an older project, a changed mesh): a project saved
    // by this version restores every landmark from its record without one.
    let (generic_bvh, scan_bvh) = (std::cell::OnceCell::new(), std::cell::OnceCell::new());
    move |side, index, record| {
        let name = landmark_label(index);
        let point = Vec3::from_array(record.point);
        let Some(meshes) = session.meshes.as_ref() else {
            let pane = match side {
                Side::Generic => session.generic.as_ref(),
                Side::Scan => session.scan.as_ref(),
            }
            .ok_or_else(|| format!("landmark {name}: no {} image is loaded", side.title()))?;
            return (pane.locate)(index, Vec2::from_array(record.pixel)).map_err(|e| e.to_string());
        };
        let mesh = match side {
            Side::Generic => &meshes.generic.skin,
            Side::Scan => meshes.scan.as_ref(),
        };
        if let Some(recorded) = record.surface.as_ref() {
            let surface = SurfacePoint {
                triangle: recorded.triangle,
                bary: recorded.bary,
            };
            let on_mesh = mesh
                .triangles
                .get(surface.triangle as usize)
                .is_some_and(|t| t.iter().all(|&v| (v as usize) < mesh.positions.len()));
            if let (true, Some(route)) = (on_mesh, Route::from_name(&recorded.route)) {
                let position = surface.position(&mesh.positions, &mesh.triangles);
                if position.distance(point) <= 1e-4 * point.length().max(1.0) {
                    return Ok(Located {
                        surface,
                        position: point,
                        candidates: recorded.candidates.max(1),
                        route,
                    });
                }
            }
        }
        let bvh = match side {
            Side::Generic => &generic_bvh,
            Side::Scan => &scan_bvh,
        }
        .get_or_init(|| MeshBvh::from_mesh(mesh));
        snap_point(bvh, point).ok_or_else(|| format!("landmark {name}: its point is not finite"))
    }
}
