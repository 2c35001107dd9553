//! The editor's seams (`session`) implemented with the real layers: `adapt` for the pipeline,
//! `adapt::landmarks::locate_pixels` for clicks on the reflectance image, and `locate_by_ray` for clicks
//! on a rendered image of the generic.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::session::{Locator, Pipeline, PipelineOutput, ProgressFn};
use super::state::MethodChoice;
use crate::adapt::landmarks::{locate_by_ray, locate_pixels, snap_points};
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
        method: MethodChoice,
        generic: [Vec3; 6],
        scan: [Vec3; 6],
        progress: ProgressFn<'_>,
        cancel: &AtomicBool,
    ) -> Result<PipelineOutput, String> {
        // The generic's six were located on its own skin, so snapping recovers their surface points exactly.
        let source = snap_points(&self.generic_bvh, &generic)
            .map_err(|e| format!("generic landmarks: {e}"))?;
        let options = AdaptOptions {
            method: method.method(),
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

/// Clicks on the scan's reflectance image (`image_size` pixels) -> scan surface points, through its UVs.
pub fn reflectance_locator(scan: Arc<TriMesh>, image_size: (u32, u32)) -> Locator {
    Arc::new(move |pixel: Vec2| {
        // `locate_pixels` takes all six at once; one click is the same pixel six times (one pass).
        let located = locate_pixels(&scan, &[pixel; 6], image_size, Vec3::Z)
            .map_err(|e| miss_message(&e.to_string()))?;
        Ok(located[0].position)
    })
}

/// Clicks on a rendered image of `mesh` (whose BVH is `bvh`) -> surface points, given the render's
/// pixel -> ray mapping.
pub fn ray_locator(
    mesh: Arc<TriMesh>,
    bvh: Arc<MeshBvh>,
    ray_through_pixel: Arc<dyn Fn(Vec2) -> (Vec3, Vec3) + Send + Sync>,
) -> Locator {
    Arc::new(move |pixel: Vec2| {
        let (origin, dir) = ray_through_pixel(pixel);
        let sp = locate_by_ray(&bvh, origin, dir).map_err(|e| e.to_string())?;
        Ok(sp.position(&mesh.positions, &mesh.triangles))
    })
}

/// `locate_pixels` names the landmark it was given; for a single click the name is noise.
fn miss_message(message: &str) -> String {
    match message.split_once(" at pixel ") {
        Some((_, rest)) => format!("pixel {rest}"),
        None => message.to_owned(),
    }
}
