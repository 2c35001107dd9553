//! The editor's pipeline seam (`session::Pipeline`) implemented with the real `adapt` layer.

use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};

use super::session::{Fit, Pipeline, PipelineOutput, ProgressFn};
use crate::adapt::landmarks::Located;
use crate::adapt::warm::{run_prepared_warm, WarmStart};
use crate::adapt::{AdaptError, AdaptOptions, Control, Prepared, TargetLandmarks};
use crate::geom::TriMesh;
use crate::model::FaceModel;

/// The adaptation pipeline on one generic and one scan, with the scan's acceleration structures built
/// once (so the live paper-mode rerun pays only for the stages).
pub struct AdaptPipeline {
    generic: Arc<FaceModel>,
    scan: Arc<TriMesh>,
    prepared: Prepared,
    /// What the last refined fit leaves for a warm re-fit (`adapt::warm`).
    warm: Mutex<Option<Arc<WarmStart>>>,
}

impl AdaptPipeline {
    /// Prepares the pipeline for `generic` and `scan`.
    pub fn new(generic: Arc<FaceModel>, scan: Arc<TriMesh>) -> Self {
        let prepared = Prepared::new(&generic, &scan, true);
        Self {
            generic,
            scan,
            prepared,
            warm: Mutex::new(None),
        }
    }
}

impl Pipeline for AdaptPipeline {
    fn run(
        &self,
        fit: Fit,
        generic: [Located; 6],
        scan: [Located; 6],
        progress: ProgressFn<'_>,
        cancel: &AtomicBool,
    ) -> Result<PipelineOutput, AdaptError> {
        let options = AdaptOptions {
            method: fit.method(),
            ..AdaptOptions::default()
        };
        // A warm re-fit replays the last refined fit; the cold one that confirms a drag does not, but
        // leaves its record for the next drag.
        let start = match fit {
            Fit::RefinedWarm => self.warm.lock().unwrap_or_else(|e| e.into_inner()).clone(),
            _ => None,
        };
        let (adapted, next) = run_prepared_warm(
            &self.prepared,
            &self.generic,
            &self.scan,
            &TargetLandmarks::Located(scan),
            Some(generic.map(|l| l.surface)),
            &options,
            &Control::new(cancel, progress),
            start.as_deref(),
        )?;
        if let Some(next) = next {
            *self.warm.lock().unwrap_or_else(|e| e.into_inner()) = Some(Arc::new(next));
        }
        let t = &adapted.timings;
        let local = adapted
            .stages
            .refined_skin
            .clone()
            .unwrap_or_else(|| adapted.stages.local_skin.clone());
        Ok(PipelineOutput {
            fit,
            stage_ms: [t.global, t.local + t.refine, t.muscles],
            total_ms: t.total,
            skin_vertices: adapted.model.skin.positions.len(),
            stage_positions: [
                Arc::new(adapted.stages.global_skin.clone()),
                Arc::new(local),
                Arc::new(adapted.model.skin.positions.clone()),
            ],
            model: Some(Arc::new(adapted.model.clone())),
            adapted: Some(Arc::new(adapted)),
        })
    }
}
