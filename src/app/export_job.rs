//! An export in flight: what File > Export writes, where, and the worker writing it.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;

use crate::sim::bake::ShapeSet;

/// What File > Export writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExportKind {
    /// The adapted model folder.
    Folder,
    /// One `.glb` file with this set of morph targets.
    Glb(ShapeSet),
}

/// An export in flight.
pub struct ExportJob {
    /// What is written.
    pub kind: ExportKind,
    /// Where.
    pub path: PathBuf,
    /// Shapes baked so far and in all (GLB); zeros while there is nothing to count.
    pub done: Arc<AtomicUsize>,
    pub total: Arc<AtomicUsize>,
    /// The worker: what it wrote, and the report's warnings.
    pub handle: JoinHandle<Result<(String, Vec<String>), String>>,
}

impl ExportJob {
    /// The status bar's line for the export in flight.
    pub fn progress_text(&self) -> String {
        let job = self;
        let (done, total) = (
            job.done.load(Ordering::Relaxed),
            job.total.load(Ordering::Relaxed),
        );
        match job.kind {
            ExportKind::Glb(_) if total > 0 => format!(
                "exporting {}: baking morph target {}/{total}...",
                job.path.display(),
                (done + 1).min(total)
            ),
            _ => format!("exporting {}...", job.path.display()),
        }
    }
}
