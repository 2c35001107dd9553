//! The editor's pipeline seam (`session::Pipeline`) implemented with the real `adapt` layer.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use glam::Vec3;

use super::session::{Pipeline, PipelineOutput, ProgressFn};
use crate::adapt::landmarks::snap_points;
use crate::adapt::Method;
use crate::adapt::{AdaptOptions, Control, Prepared, TargetLandmarks};
use crate::geom::bvh::MeshBvh;
use crate::geom::TriMesh;
use crate::model::FaceModel;

/// The adaptation pipeline on one generic and one scan, with the scan's acceleration structures built
/// once (so the live paper-mode rerun pays only for the stages).
pub struct AdaptPipeline {
    generic: Arc<FaceModel>,
    scan: Arc<TriMesh>,
    prepared: Prepared,
    generic_bvh: MeshBvh,
}

impl AdaptPipeline {
    /// Prepares the pipeline for `generic` and `scan`.
    pub fn new(generic: Arc<FaceModel>, scan: Arc<TriMesh>) -> Self {
        let prepared = Prepared::new(&generic, &scan, true);
        let generic_bvh = MeshBvh::from_mesh(&generic.skin);
        Self {
            generic,
            scan,
            prepared,
            generic_bvh,
        }
    }
}

impl Pipeline for AdaptPipeline {
    fn run(
        &self,
        method: Method,
        generic: [Vec3; 6],
        scan: [Vec3; 6],
        progress: ProgressFn<'_>,
        cancel: &AtomicBool,
    ) -> Result<PipelineOutput, String> {
        // The generic's six were located on its own skin, so snapping recovers their surface points exactly.
        let source = snap_points(&self.generic_bvh, &generic)
            .map_err(|e| format!("generic landmarks: {e}"))?;
        let options = AdaptOptions {
            method,
            ..AdaptOptions::default()
        };
        let adapted = crate::adapt::pipeline::run_prepared(
            &self.prepared,
            &self.generic,
            &self.scan,
            &TargetLandmarks::Points3d(scan),
            Some(source.map(|l| l.surface)),
            &options,
            &Control::new(cancel, progress),
        )
        .map_err(|e| e.to_string())?;
        let t = &adapted.timings;
        let local = adapted
            .stages
            .refined_skin
            .clone()
            .unwrap_or_else(|| adapted.stages.local_skin.clone());
        Ok(PipelineOutput {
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
