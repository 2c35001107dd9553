//! The editor's work in flight: the fit on its worker, files opening, an export, the skin bake, the
//! scan render's orbit and the animation's simulation.

use super::anim_runtime::AnimRuntime;
use super::drop_plan::DroppedOpen;
use super::export_job::ExportJob;
use super::open_job::{LooseParts, Opening};
use super::runner::Runner;
use super::scan_render::OrbitJob;
use super::skin_bake_job::SkinBake;
use super::state::StageMark;

/// What runs beside the frame loop.
#[derive(Default)]
pub struct Jobs {
    /// The fit on its worker.
    pub runner: Runner,
    /// The stage marks before a background run started, restored if it is cancelled.
    pub marks_before_run: Option<[StageMark; 4]>,
    /// The simulation behind the Animate panel.
    pub anim_runtime: Option<AnimRuntime>,
    /// A file being opened on a worker.
    pub opening: Option<Opening>,
    /// One side of a session opened before the other exists.
    pub loose: LooseParts,
    /// An export in flight.
    pub export: Option<ExportJob>,
    /// The scan's colour baked onto the adapted skin.
    pub skin_bake: SkinBake,
    /// The scan render's orbit and the view rendering on a worker.
    pub scan_orbit: OrbitJob,
    /// Files dropped on the window, waiting to open one after another.
    pub dropped: Vec<DroppedOpen>,
}

impl Jobs {
    /// True while any job wants frames to keep coming.
    pub fn active(&self) -> bool {
        self.runner.busy()
            || self.runner.stopping() > 0
            || self.opening.is_some()
            || self.export.is_some()
            || self.skin_bake.busy()
    }
}
