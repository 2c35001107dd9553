//! The warm re-fit: refined mode as the editor runs it while a landmark is dragged.
//!
//! The scan's and the generic's structures are built once, in `Prepared`: the scan's BVH, the
//! generic's bindings and the refinement's normal-equation pattern with its ordering and symbolic
//! factorisation (`refine_normal::PatternCache`, built on the first refined fit). A refined fit can
//! also hand back a `WarmStart`, the record of what its refinement did (`refine::RefineTrace`), and the
//! next fit of the same `Prepared` replays that schedule instead of running it blind:
//!
//! - a closest-point query at the same point as in the same pass of the previous fit takes its answer;
//!   any other query's search starts bounded by the distance to the previous answer (a point on the
//!   scan, so the bound never cuts the true answer off);
//! - a solve whose matrix is the one the previous fit factored at that step (the same stiffness,
//!   stiffening and correspondence weights) solves with the kept factor instead of refactoring; one
//!   whose matrix differs in a few vertices' weights or stiffenings solves with the kept factor through
//!   a low-rank (Sherman–Morrison–Woodbury) update.
//!
//! Each reuse returns what the work it skips would have (the low-rank update up to rounding), so the
//! warm fit is the cold fit of the same landmarks, not an approximation of it. Approximate reuse (the
//! previous closest point for a vertex that moved little, a shortened schedule) was not taken: the
//! refinement's threshold decisions make the fit jump where a correspondence changes slightly.
//! `tests/adapt_warm.rs` checks both cases the editor meets, an unchanged landmark set and a landmark
//! moved by 1 mm.

use super::control::Control;
use super::pipeline::{run_stages, AdaptError, AdaptOptions, Adapted, Prepared, TargetLandmarks};
use super::refine::RefineTrace;
use crate::geom::{SurfacePoint, TriMesh};
use crate::model::FaceModel;

/// What a refined fit leaves for the next fit of the same scan: its refinement's record and what that
/// record is valid for (the `Prepared` it ran on, its options and the generic's six landmarks).
#[derive(Clone)]
pub struct WarmStart {
    prepared_id: u64,
    options: AdaptOptions,
    source: [SurfacePoint; 6],
    trace: RefineTrace,
}

impl WarmStart {
    pub(super) fn new(
        prepared: &Prepared,
        options: &AdaptOptions,
        source: &[SurfacePoint; 6],
        trace: RefineTrace,
    ) -> Self {
        Self {
            prepared_id: prepared.id(),
            options: options.clone(),
            source: *source,
            trace,
        }
    }

    /// The record to replay for a fit on `prepared` with `options` and the generic's landmarks
    /// `source`, if this start belongs to it (otherwise the fit runs cold).
    pub(super) fn trace_for(
        &self,
        prepared: &Prepared,
        options: &AdaptOptions,
        source: &[SurfacePoint; 6],
    ) -> Option<&RefineTrace> {
        (self.prepared_id == prepared.id() && &self.options == options && &self.source == source)
            .then_some(&self.trace)
    }

    /// The refinement's record (for inspection: passes and solves kept).
    pub fn trace(&self) -> &RefineTrace {
        &self.trace
    }
}

/// `run_prepared` with a warm start: the same `Adapted` as `run_prepared` with these arguments (the
/// whole model: skin, muscles, bones, eyes, teeth; every stage; the warnings), computed faster when
/// `warm` is the `WarmStart` of an earlier refined fit on the same `prepared` with the same options and
/// generic landmarks (any other `warm` is ignored and the fit runs cold). Returns the next fit's
/// `WarmStart` in refined mode (`None` in paper mode, or when the refinement fell back to the local
/// skin). The result is the cold fit's: with the previous fit's landmarks bit for bit (its `timings`
/// aside), after a move up to the rounding of the low-rank factor updates (far below 1e-3 IOD per
/// vertex; a rounding difference could in principle tip one of the refinement's threshold decisions,
/// as any change of summation order could).
///
/// The editor keeps one `Prepared` per scan and, on each landmark move, passes the `WarmStart` the
/// previous fit returned; a cancelled fit returns none, so the caller keeps the one it had.
#[allow(clippy::too_many_arguments)]
pub fn run_prepared_warm(
    prepared: &Prepared,
    generic: &FaceModel,
    scan: &TriMesh,
    target: &TargetLandmarks,
    source: Option<[SurfacePoint; 6]>,
    options: &AdaptOptions,
    control: &Control<'_>,
    warm: Option<&WarmStart>,
) -> Result<(Adapted, Option<WarmStart>), AdaptError> {
    run_stages(
        prepared, generic, scan, target, source, options, control, warm, true,
    )
}
