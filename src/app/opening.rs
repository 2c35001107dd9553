//! Opening files without freezing the UI: File > Open scan, Open reflectance image and Open generic
//! model folder read and prepare on a worker thread (a large scan takes seconds to parse and index),
//! the status bar says what is loading, and the result replaces its side of the session only when it
//! is complete. A failure is a notice naming the file and the problem; the session stays as it was.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::thread::JoinHandle;

use super::editor::Editor;
use super::loader::{
    build_session, load_generic_part, load_reflectance, load_scan, prepare_pipeline, GenericPart,
    ScanPart,
};
use super::menu::OpenKind;
use super::session::{Pipeline, ScanOrigin, Session, SessionMeshes};
use super::state::{Level, NoticeSource, ShownStage, StageMark};
use crate::render::GpuContext;

/// What a finished open produced.
pub enum Opened {
    /// A new scan (or the same scan with a new reflectance image), and the pipeline on it when a
    /// generic is loaded.
    Scan {
        /// The scan side.
        part: ScanPart,
        /// The pipeline on the current generic and this scan.
        pipeline: Option<Arc<dyn Pipeline>>,
        /// True when only the reflectance image changed (the mesh, and so the pipeline, is the same).
        reflectance_only: bool,
    },
    /// A project (or recovery file) and the whole session it names.
    Project {
        /// The project as read.
        project: Box<crate::io::project::ProjectFile>,
        /// The session built from its files.
        session: Box<Session>,
    },
    /// A new generic model, and the pipeline on it when a scan is loaded.
    Generic {
        /// The generic side.
        part: GenericPart,
        /// The pipeline on this generic and the current scan.
        pipeline: Option<Arc<dyn Pipeline>>,
    },
}

/// An open in flight on a worker thread.
pub struct Opening {
    /// What is being opened.
    pub kind: OpenKind,
    /// The file or folder.
    pub path: PathBuf,
    /// The reflectance image opened with a scan.
    texture: Option<PathBuf>,
    /// A recovery file opened as a project: the project keeps its name and the changes stay unsaved.
    recovery: bool,
    handle: JoinHandle<Result<Opened, String>>,
}

/// What a worker needs from the current session to prepare the new side.
struct Current {
    generic: Option<Arc<crate::model::FaceModel>>,
    scan: Option<Arc<crate::geom::TriMesh>>,
    gpu: Option<GpuContext>,
}

impl Opening {
    /// Starts reading `path` as `kind` (with the reflectance image `texture` for a scan).
    fn start(kind: OpenKind, path: &Path, texture: Option<PathBuf>, current: Current) -> Self {
        let file = path.to_path_buf();
        let scan_texture = texture.clone();
        let handle = std::thread::spawn(move || -> Result<Opened, String> {
            match kind {
                OpenKind::Project => {
                    let project =
                        crate::io::project::ProjectFile::load(&file).map_err(|e| e.to_string())?;
                    let gpu = current.gpu.ok_or_else(|| {
                        format!(
                            "{}: opening a project needs the window's GPU (the generic's landmark \
                             image is rendered)",
                            file.display()
                        )
                    })?;
                    let dir = file.parent().unwrap_or(Path::new(""));
                    let source = super::project::project_source(&project, dir);
                    let session = build_session(&gpu, &source)
                        .map_err(|m| format!("{}: {m}", file.display()))?;
                    Ok(Opened::Project {
                        project: Box::new(project),
                        session: Box::new(session),
                    })
                }
                OpenKind::Scan => {
                    let part = load_scan(current.gpu.as_ref(), &file, texture.as_deref())?;
                    let pipeline = current.generic.map(|g| prepare_pipeline(&g, &part.mesh));
                    Ok(Opened::Scan {
                        part,
                        pipeline,
                        reflectance_only: false,
                    })
                }
                OpenKind::Reflectance => {
                    let scan = current.scan.ok_or_else(|| {
                        format!(
                            "{}: open a scan before its reflectance image",
                            file.display()
                        )
                    })?;
                    Ok(Opened::Scan {
                        part: load_reflectance(&scan, &file)?,
                        pipeline: None,
                        reflectance_only: true,
                    })
                }
                OpenKind::Generic => {
                    let gpu = current.gpu.ok_or_else(|| {
                        format!(
                            "{}: opening a generic model needs the window's GPU (its landmark \
                             image is rendered)",
                            file.display()
                        )
                    })?;
                    let part = load_generic_part(&gpu, &file)?;
                    let pipeline = current.scan.map(|s| prepare_pipeline(&part.model, &s));
                    Ok(Opened::Generic { part, pipeline })
                }
                // Read at once by `open_file_with`: small files that change no meshes.
                OpenKind::AnimationScript | OpenKind::Landmarks => {
                    Err(format!("{}: not opened on a worker", file.display()))
                }
            }
        });
        Self {
            kind,
            path: path.to_path_buf(),
            texture: scan_texture,
            recovery: false,
            handle,
        }
    }
}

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
                    self.side_panel = super::animate::SidePanel::Animate;
                    self.tab = super::editor::Tab::View3d;
                }
                Err(message) => self.notify(Level::Error, message, None, time),
            }
            return;
        }
        if let Some(busy) = &self.opening {
            let message = format!(
                "still opening {}; wait for it before opening {}",
                busy.path.display(),
                path.display()
            );
            self.notify(Level::Error, message, None, time);
            return;
        }
        let meshes = self.session.meshes.as_ref();
        let current = Current {
            generic: meshes
                .map(|m| m.generic.clone())
                .or_else(|| self.loose.generic.as_ref().map(|g| g.model.clone())),
            scan: meshes
                .map(|m| m.scan.clone())
                .or_else(|| self.loose.scan.as_ref().map(|s| s.mesh.clone())),
            gpu: self.gpu_context(),
        };
        // A scan without a generic still loads (its pane works); the pipeline waits for a generic.
        self.opening = Some(Opening::start(kind, path, texture, current));
        log::info!("opening {}", path.display());
    }

    /// Opens `path` as `kind` with no separate reflectance image.
    pub fn open_file(&mut self, kind: OpenKind, path: &Path, time: f64) {
        self.open_file_with(kind, path, None, time);
    }

    /// Opens the project (or, with `recovery`, the recovery file) `path` on a worker.
    pub(super) fn open_project_file(&mut self, path: &Path, recovery: bool, time: f64) {
        self.open_file_with(OpenKind::Project, path, None, time);
        if let Some(job) = self.opening.as_mut().filter(|j| j.path == path) {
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
        self.opening.as_ref().map(|o| o.path.as_path())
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
        }) = self.opening.take()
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
        self.runner.cancel();
        self.undo.clear();
        match opened {
            Opened::Scan {
                part,
                pipeline,
                reflectance_only,
            } => {
                self.session.scan = part.pane.clone();
                self.session.scan_triangles = part.mesh.triangles.len();
                if !reflectance_only {
                    self.session.scan_units = part.units.clone();
                    self.units = part.units.clone();
                    self.session.scan_render = part.render.clone();
                    self.scan_orbit = Default::default();
                    self.scan_pane_choice = Default::default();
                }
                let warnings = part
                    .warnings
                    .iter()
                    .map(|w| (Level::Warning, w.clone(), None));
                self.set_notices(NoticeSource::Load, warnings, 0.0);
                if let Some(meshes) = self.session.meshes.as_mut() {
                    meshes.scan = part.mesh.clone();
                    meshes.scan_texture = part.texture.clone();
                } else if let Some(generic) = self.loose.generic.take() {
                    self.session.meshes = Some(meshes_for(&generic, &part));
                } else {
                    self.loose.scan = Some(part);
                }
                if reflectance_only {
                    // A file scan records its new reflectance image; the sample makes its own, so a
                    // project cannot name this one.
                    self.session.scan_origin = match self.session.scan_origin.take() {
                        Some(ScanOrigin::File { path: scan, .. }) => Some(ScanOrigin::File {
                            path: scan,
                            texture: Some(path.to_path_buf()),
                        }),
                        _ => None,
                    };
                } else {
                    self.session.scan_origin = Some(ScanOrigin::File {
                        path: path.to_path_buf(),
                        texture,
                    });
                    self.session.pipeline = pipeline;
                    self.session.truth = None;
                    self.output = None;
                    self.forget_fit_notices();
                    self.view3d.forget_scan();
                }
                self.textures[1] = None;
                self.views[1] = Default::default();
                self.landmarks.scan = Default::default();
            }
            // A project replaces the whole session: `poll_opening` gives it to `apply_project`.
            Opened::Project { .. } => {}
            Opened::Generic { part, pipeline } => {
                self.session.generic_dir = Some(part.dir.clone());
                self.session.generic = Some(part.pane.clone());
                self.session.generic_preset = part.preset;
                self.session.pipeline = pipeline;
                if let Some(meshes) = self.session.meshes.as_mut() {
                    meshes.generic = part.model.clone();
                    meshes.generic_albedo = part.albedo.clone();
                } else if let Some(scan) = self.loose.scan.take() {
                    self.session.meshes = Some(meshes_for(&part, &scan));
                } else {
                    self.loose.generic = Some(part);
                }
                self.output = None;
                self.forget_fit_notices();
                self.textures[0] = None;
                self.views[0] = Default::default();
                self.landmarks.generic = Default::default();
                self.view3d.forget_generic();
                self.apply_generic_preset(0.0);
            }
        }
        if self.output.is_none() {
            self.shown = ShownStage::Generic;
            self.marks = std::array::from_fn(|_| StageMark::Pending);
        }
        self.inputs_changed();
    }
}

/// One side of a session opened while the other is missing (the editor started without a session):
/// kept until the other side arrives.
#[derive(Default)]
pub struct LooseParts {
    /// A scan waiting for a generic.
    pub scan: Option<ScanPart>,
    /// A generic waiting for a scan.
    pub generic: Option<GenericPart>,
}

/// The session's meshes from its two sides.
fn meshes_for(part: &GenericPart, scan: &ScanPart) -> SessionMeshes {
    SessionMeshes {
        generic: part.model.clone(),
        generic_albedo: part.albedo.clone(),
        scan: scan.mesh.clone(),
        scan_texture: scan.texture.clone(),
    }
}
