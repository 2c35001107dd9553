//! A file opening on a worker: a project, a generic model folder, a scan with its reflectance image,
//! or a reflectance image alone, read and prepared off the frame loop; and the side of a session opened
//! before the other side exists.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::thread::JoinHandle;

use super::loader::{
    build_session, load_generic_part, load_reflectance, load_scan, prepare_pipeline, GenericPart,
    ScanPart,
};
use super::prompts::OpenKind;
use super::session::{Pipeline, Session, SessionMeshes};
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
    pub(super) texture: Option<PathBuf>,
    /// A recovery file opened as a project: the project keeps its name and the changes stay unsaved.
    pub(super) recovery: bool,
    pub(super) handle: JoinHandle<Result<Opened, String>>,
}

/// What a worker needs from the current session to prepare the new side.
pub(super) struct Current {
    pub(super) generic: Option<Arc<crate::model::FaceModel>>,
    pub(super) scan: Option<Arc<crate::geom::TriMesh>>,
    pub(super) gpu: Option<GpuContext>,
}

impl Opening {
    /// Starts reading `path` as `kind` (with the reflectance image `texture` for a scan).
    pub(super) fn start(
        kind: OpenKind,
        path: &Path,
        texture: Option<PathBuf>,
        current: Current,
    ) -> Self {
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
                    let source = super::project_state::project_source(&project, dir);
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
pub(super) fn meshes_for(part: &GenericPart, scan: &ScanPart) -> SessionMeshes {
    SessionMeshes {
        generic: part.model.clone(),
        generic_albedo: part.albedo.clone(),
        scan: scan.mesh.clone(),
        scan_texture: scan.texture.clone(),
    }
}
