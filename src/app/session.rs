//! What the editor works on: the two landmark images with the functions that turn a clicked pixel into
//! a surface point, and the pipeline that adapts the generic to the scan. The views only see these
//! seams, so the same editor runs on the sample, a user's scan, or a scripted test.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::locate::PaneSource;
use crate::adapt::landmarks::Located;
use crate::adapt::{AdaptError, Method};

/// Which fit a pipeline run makes, and so which result is on screen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fit {
    /// The paper's method (§3.3).
    Paper,
    /// The paper's method, shown at once while a landmark is dragged in refined mode.
    PaperPreview,
    /// The refined method started from the previous refined result, while a landmark is dragged.
    RefinedWarm,
    /// The refined method from the global stage (a full, cold fit).
    Refined,
}

impl Fit {
    /// The adaptation method it runs.
    pub fn method(self) -> Method {
        match self {
            Fit::Paper | Fit::PaperPreview => Method::Paper,
            Fit::RefinedWarm | Fit::Refined => Method::Refined,
        }
    }

    /// The fit a method makes when nothing is being dragged.
    pub fn of(method: Method) -> Self {
        match method {
            Method::Paper => Fit::Paper,
            Method::Refined => Fit::Refined,
        }
    }

    /// What the status bar calls it.
    pub fn label(self) -> &'static str {
        match self {
            Fit::Paper => "paper",
            Fit::PaperPreview => "paper preview",
            Fit::RefinedWarm => "refined (warm)",
            Fit::Refined => "refined",
        }
    }
}

/// The pipeline's answer for one set of landmarks.
#[derive(Clone, Debug, PartialEq)]
pub struct PipelineOutput {
    /// The fit that made it.
    pub fit: Fit,
    /// Wall time of global, local and muscle adaptation, milliseconds.
    pub stage_ms: [f64; 3],
    /// Total wall time, milliseconds.
    pub total_ms: f64,
    /// Vertices of the adapted skin.
    pub skin_vertices: usize,
    /// The skin after each stage (global, local, muscles), positions in scan coordinates.
    pub stage_positions: [Arc<Vec<Vec3>>; 3],
    /// The adapted control model (skin, eyes, teeth, rig), in scan coordinates, when the pipeline
    /// builds one.
    pub model: Option<Arc<crate::model::FaceModel>>,
    /// The whole adaptation (stages, timings, warnings) behind `model`, for File > Export's
    /// `report.json`, when the pipeline is the real one.
    pub adapted: Option<Arc<crate::adapt::Adapted>>,
}

/// Reports progress (fraction done and the stage running) from the worker.
pub type ProgressFn<'a> = &'a (dyn Fn(crate::adapt::Progress) + Sync);

/// Adapts the generic to the scan from the twelve landmarks (generic's six, scan's six), each as it
/// was located when placed.
pub trait Pipeline: Send + Sync {
    /// Runs all stages of `fit`; `cancel` set to true stops it at its next check with an error.
    fn run(
        &self,
        fit: Fit,
        generic: [Located; 6],
        scan: [Located; 6],
        progress: ProgressFn<'_>,
        cancel: &AtomicBool,
    ) -> Result<PipelineOutput, AdaptError>;
}

/// Everything the editor was opened on.
#[derive(Clone, Default)]
pub struct Session {
    /// Left pane: the generic's landmark image.
    pub generic: Option<PaneSource>,
    /// Right pane: the scan's reflectance image, when it has one.
    pub scan: Option<PaneSource>,
    /// The scan's own render, for the right pane of a scan without a texture (or by choice).
    pub scan_render: Option<super::scan_render::ScanRender>,
    /// The generic's six, preset from the rig (pixels on the generic's landmark image).
    pub generic_preset: [Option<Vec2>; 6],
    /// Triangles of the scan (for the status bar).
    pub scan_triangles: usize,
    /// The adaptation pipeline, when the generic and scan are both loaded.
    pub pipeline: Option<Arc<dyn Pipeline>>,
    /// The meshes the 3D view shows; `None` in scripted sessions without geometry.
    pub meshes: Option<SessionMeshes>,
    /// The exact landmarks of a synthetic sample (the smoke test places them; tests check against them).
    pub truth: Option<SampleTruth>,
    /// Where the scan came from, for the project file; `None` for a scripted session.
    pub scan_origin: Option<ScanOrigin>,
    /// The generic model folder, for the project file; `None` for a scripted session.
    pub generic_dir: Option<std::path::PathBuf>,
    /// The unit the scan file names (`report.json`'s `units`), if it names one.
    pub scan_units: Option<String>,
    /// What went oddly while loading (shown as notices when the editor opens the session).
    pub warnings: Vec<String>,
}

/// Where a session's scan came from.
#[derive(Clone, Debug, PartialEq)]
pub enum ScanOrigin {
    /// A mesh file, with its reflectance image when that is not the texture the file names.
    File {
        /// The scan mesh.
        path: std::path::PathBuf,
        /// The reflectance image given beside it.
        texture: Option<std::path::PathBuf>,
    },
    /// The synthetic sample.
    Sample {
        /// The person's seed.
        seed: u64,
        /// About this many triangles.
        triangles: usize,
    },
}

/// The geometry behind a session, for the 3D view.
#[derive(Clone)]
pub struct SessionMeshes {
    /// The generic control model.
    pub generic: Arc<crate::model::FaceModel>,
    /// The generic's albedo texture.
    pub generic_albedo: Option<Arc<image::RgbaImage>>,
    /// The scan.
    pub scan: Arc<crate::geom::TriMesh>,
    /// The scan's texture (its reflectance image), over its UVs.
    pub scan_texture: Option<Arc<image::RgbaImage>>,
}

/// Ground truth of the synthetic sample's six landmarks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampleTruth {
    /// Their pixels on the scan's reflectance image, `LANDMARK_NAMES` order.
    pub pixels: [Vec2; 6],
    /// Their 3D positions on the scan.
    pub points: [Vec3; 6],
    /// The inter-ocular distance, scan units.
    pub iod: f32,
}
