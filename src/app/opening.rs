//! Opening files without freezing the UI: File > Open scan, Open reflectance image and Open generic
//! model folder read and prepare on a worker thread (a large scan takes seconds to parse and index),
//! the status bar says what is loading, and the result replaces its side of the session only when it
//! is complete. A failure is a notice naming the file and the problem; the session stays as it was.

use std::path::{Path, PathBuf};

use super::editor::Editor;
use super::open_job::{meshes_for, Current, Opened, Opening};
use super::prompts::OpenKind;
use super::session::ScanOrigin;
use super::state::{Level, NoticeSource, ShownStage, StageMark};
use crate::render::GpuContext;

impl Editor {
    /// Starts opening `path` as `kind` on a worker (a scan with `texture` as its reflectance image, else
    /// the one it names). Refused with a notice while another open is in flight.
    pub fn open_file_with(
        &mut self,
        kind: OpenKind,
        path: &Path,
        texture: Option<PathBuf>,
        time: f64,
    ) {
        if kind == OpenKind::Landmarks {
            match self.apply_landmarks_file(path, time) {
                Ok(()) => {
                    let message = format!("imported the scan's landmarks from {}", path.display());
                    self.notify(Level::Info, message, None, time);
                }
                Err(message) => self.notify(Level::Error, message, None, time),
            }
            return;
        }
        if kind == OpenKind::AnimationScript {
            match self.load_script(path) {
                Ok(()) => {
                    let message = format!("opened the animation script {}", path.display());
                    self.notify(Level::Info, message, None, time);
                    self.view.side_panel = super::state::SidePanel::Animate;
                    self.view.tab = super::view_state::Tab::View3d;
                }
                Err(message) => self.notify(Level::Error, message, None, time),
            }
            return;
        }
        if let Some(busy) = &self.jobs.opening {
            let message = format!(
                "still opening {}; wait for it before opening {}",
                busy.path.display(),
                path.display()
            );
            self.notify(Level::Error, message, None, time);
            return;
        }
        let meshes = self.doc.session.meshes.as_ref();
        let current = Current {
            generic: meshes
                .map(|m| m.generic.clone())
                .or_else(|| self.jobs.loose.generic.as_ref().map(|g| g.model.clone())),
            scan: meshes
                .map(|m| m.scan.clone())
                .or_else(|| self.jobs.loose.scan.as_ref().map(|s| s.mesh.clone())),
            gpu: self.gpu_context(),
        };
        // A scan without a generic still loads (its pane works); the pipeline waits for a generic.
        self.jobs.opening = Some(Opening::start(kind, path, texture, current));
        log::info!("opening {}", path.display());
    }

    /// Opens `path` as `kind` with no separate reflectance image.
    pub fn open_file(&mut self, kind: OpenKind, path: &Path, time: f64) {
        self.open_file_with(kind, path, None, time);
    }

    /// Opens the project (or, with `recovery`, the recovery file) `path` on a worker.
    pub(super) fn open_project_file(&mut self, path: &Path, recovery: bool, time: f64) {
        self.open_file_with(OpenKind::Project, path, None, time);
        if let Some(job) = self.jobs.opening.as_mut().filter(|j| j.path == path) {
            job.recovery = recovery;
        }
    }

    /// Puts `path` first in Recent files (and saves the list where it is kept).
    pub fn add_recent(&mut self, kind: OpenKind, path: &Path) {
        self.recent.retain(|(_, p)| p != path);
        self.recent.insert(0, (kind, path.to_path_buf()));
        self.recent.truncate(8);
        self.save_recent();
    }

    /// The file an open in flight is reading.
    pub fn opening(&self) -> Option<&Path> {
        self.jobs.opening.as_ref().map(|o| o.path.as_path())
    }

    /// The window's GPU, for rendering a new generic's landmark image.
    pub(super) fn gpu_context(&self) -> Option<GpuContext> {
        self.render_state.as_ref().map(|rs| GpuContext {
            adapter: rs.adapter.clone(),
            device: rs.device.clone(),
            queue: rs.queue.clone(),
        })
    }

    /// Applies a finished open; called every frame.
    pub(super) fn poll_opening(&mut self, time: f64) {
        if !self
            .jobs
            .opening
            .as_ref()
            .is_some_and(|o| o.handle.is_finished())
        {
            return;
        }
        let Some(Opening {
            kind,
            path,
            texture,
            recovery,
            handle,
        }) = self.jobs.opening.take()
        else {
            return;
        };
        let result = handle
            .join()
            .unwrap_or_else(|_| Err(format!("{}: the loader crashed", path.display())));
        match result {
            Ok(Opened::Project { project, session }) => {
                match self.apply_project(&path, &project, *session, recovery, time) {
                    Ok(()) => {
                        let what = if recovery { "restored" } else { "opened" };
                        let text = format!("{what} {}", path.display());
                        self.notify(Level::Info, text, None, time);
                    }
                    Err(message) => self.notify(Level::Error, message, None, time),
                }
            }
            Ok(opened) => {
                self.apply_opened(opened, &path, texture);
                self.add_recent(kind, &path);
                self.notify(
                    Level::Info,
                    format!("opened {}", path.display()),
                    None,
                    time,
                );
            }
            Err(message) => self.notify(Level::Error, message, None, time),
        }
    }

    /// Replaces one side of the session and clears what depended on the old one.
    fn apply_opened(&mut self, opened: Opened, path: &Path, texture: Option<PathBuf>) {
        // A background run belongs to the old inputs, and so does the history: its landmark pixels
        // are on the old images.
        self.jobs.runner.cancel();
        self.undo.clear();
        match opened {
            Opened::Scan {
                part,
                pipeline,
                reflectance_only,
            } => {
                self.doc.session.scan = part.pane.clone();
                self.doc.session.scan_triangles = part.mesh.triangles.len();
                if !reflectance_only {
                    self.doc.session.scan_units = part.units.clone();
                    self.doc.units = part.units.clone();
                    self.doc.session.scan_render = part.render.clone();
                    self.jobs.scan_orbit = Default::default();
                    self.view.scan_pane_choice = Default::default();
                }
                let warnings = part
                    .warnings
                    .iter()
                    .map(|w| (Level::Warning, w.clone(), None));
                self.set_notices(NoticeSource::Load, warnings, 0.0);
                if let Some(meshes) = self.doc.session.meshes.as_mut() {
                    meshes.scan = part.mesh.clone();
                    meshes.scan_texture = part.texture.clone();
                } else if let Some(generic) = self.jobs.loose.generic.take() {
                    self.doc.session.meshes = Some(meshes_for(&generic, &part));
                } else {
                    self.jobs.loose.scan = Some(part);
                }
                if reflectance_only {
                    // A file scan records its new reflectance image; the sample makes its own, so a
                    // project cannot name this one.
                    self.doc.session.scan_origin = match self.doc.session.scan_origin.take() {
                        Some(ScanOrigin::File { path: scan, .. }) => Some(ScanOrigin::File {
                            path: scan,
                            texture: Some(path.to_path_buf()),
                        }),
                        _ => None,
                    };
                } else {
                    self.doc.session.scan_origin = Some(ScanOrigin::File {
                        path: path.to_path_buf(),
                        texture,
                    });
                    self.doc.session.pipeline = pipeline;
                    self.doc.session.truth = None;
                    self.doc.output = None;
                    self.forget_fit_notices();
                    self.view.view3d.forget_scan();
                }
                self.view.textures[1] = None;
                self.view.views[1] = Default::default();
                self.doc.landmarks.scan = Default::default();
            }
            // A project replaces the whole session: `poll_opening` gives it to `apply_project`.
            Opened::Project { .. } => {}
            Opened::Generic { part, pipeline } => {
                self.doc.session.generic_dir = Some(part.dir.clone());
                self.doc.session.generic = Some(part.pane.clone());
                self.doc.session.generic_preset = part.preset;
                self.doc.session.pipeline = pipeline;
                if let Some(meshes) = self.doc.session.meshes.as_mut() {
                    meshes.generic = part.model.clone();
                    meshes.generic_albedo = part.albedo.clone();
                } else if let Some(scan) = self.jobs.loose.scan.take() {
                    self.doc.session.meshes = Some(meshes_for(&part, &scan));
                } else {
                    self.jobs.loose.generic = Some(part);
                }
                self.doc.output = None;
                self.forget_fit_notices();
                self.view.textures[0] = None;
                self.view.views[0] = Default::default();
                self.doc.landmarks.generic = Default::default();
                self.view.view3d.forget_generic();
                self.apply_generic_preset(0.0);
            }
        }
        if self.doc.output.is_none() {
            self.view.shown = ShownStage::Generic;
            self.doc.marks = std::array::from_fn(|_| StageMark::Pending);
        }
        self.inputs_changed();
    }
}
