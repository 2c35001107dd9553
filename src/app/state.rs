//! The editor's plain state: the six landmarks on each side, the pipeline's stage marks, what the
//! viewport shows and the notices. No egui types here, so the state can be saved, compared and undone.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::gizmo_math::GizmoMode;
use crate::adapt::landmarks::Located;
use crate::io::landmarks::LANDMARK_NAMES;
use crate::model::tune::{Clipping, Part, Tuning};
use crate::model::FaceModel;
use crate::sim::animator::Controls;
use crate::sim::expression::EXPRESSION_NAMES;
use crate::sim::script::Script;

/// Which image pane a landmark belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    /// The generic model's offscreen-rendered landmark image (§3.1, Fig. 4a).
    Generic,
    /// The scan's reflectance image.
    Scan,
}

impl Side {
    /// The pane's title.
    pub fn title(self) -> &'static str {
        match self {
            Side::Generic => "Generic (rendered)",
            Side::Scan => "Scan (reflectance)",
        }
    }
}

/// What the scan's pane shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ScanPaneMode {
    /// The reflectance image (a scan with a texture).
    #[default]
    Image,
    /// The scan's offscreen render (always, for a scan without a texture).
    Render,
}

/// One placed landmark: where it was clicked and the surface point it recovered, which the fit takes
/// as it is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pick {
    /// Pixel position on the pane's image (origin top-left, pixel centres at +0.5).
    pub pixel: Vec2,
    /// The surface point (triangle, barycentric, position in the mesh's own coordinates) and how it
    /// was found.
    pub located: Located,
}

impl Pick {
    /// The 3D surface point, in the mesh's own coordinates.
    pub fn point(&self) -> Vec3 {
        self.located.position
    }
}

/// The six landmarks of one side, in `LANDMARK_NAMES` order; `None` where not placed yet.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LandmarkSet {
    /// One entry per landmark name.
    pub picks: [Option<Pick>; 6],
}

impl LandmarkSet {
    /// How many of the six are placed.
    pub fn placed(&self) -> usize {
        self.picks.iter().filter(|p| p.is_some()).count()
    }

    /// The first landmark not placed yet: the one guided picking asks for next.
    pub fn next_missing(&self) -> Option<usize> {
        self.picks.iter().position(|p| p.is_none())
    }

    /// All six located surface points, once all six are placed.
    pub fn located(&self) -> Option<[Located; 6]> {
        let [a, b, c, d, e, f] = self.picks;
        Some([a?, b?, c?, d?, e?, f?].map(|p| p.located))
    }

    /// All six 3D points, once all six are placed.
    pub fn points(&self) -> Option<[Vec3; 6]> {
        self.located().map(|l| l.map(|l| l.position))
    }
}

/// The user-facing name of landmark `index` ("right eye outer").
pub fn landmark_label(index: usize) -> String {
    LANDMARK_NAMES
        .get(index)
        .map(|name| name.replace('_', " "))
        .unwrap_or_default()
}

/// The pipeline's stages as the Pipeline panel lists them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stage {
    /// Landmarks on both sides (6/6 + 6/6).
    Landmarks,
    /// Global adaptation (§3.2).
    Global,
    /// Local adaptation (§3.3).
    Local,
    /// Muscle adaptation (§3.4).
    Muscles,
}

impl Stage {
    /// The stages in pipeline order.
    pub const ALL: [Stage; 4] = [
        Stage::Landmarks,
        Stage::Global,
        Stage::Local,
        Stage::Muscles,
    ];

    /// The stage's name in the panel.
    pub fn label(self) -> &'static str {
        match self {
            Stage::Landmarks => "Landmarks",
            Stage::Global => "Global adaptation",
            Stage::Local => "Local adaptation",
            Stage::Muscles => "Muscle adaptation",
        }
    }
}

/// A stage's state mark.
#[derive(Clone, Debug, PartialEq)]
pub enum StageMark {
    /// Not run for the current inputs.
    Pending,
    /// Running now (on the worker in refined mode).
    Running,
    /// Finished for the current inputs in this many milliseconds.
    Done {
        /// Wall time of the stage.
        ms: f64,
    },
    /// Finished, but the inputs have changed since.
    Stale {
        /// Wall time of the last run.
        ms: f64,
    },
    /// Failed with a readable message.
    Failed(String),
}

/// Which model the viewport shows: the generic, or the skin after a stage.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShownStage {
    /// The generic model as loaded.
    Generic,
    /// After global adaptation.
    Global,
    /// After local adaptation.
    Local,
    /// After muscle adaptation (the final model).
    Muscles,
}

impl ShownStage {
    /// All choices of the stage selector, in pipeline order.
    pub const ALL: [ShownStage; 4] = [
        ShownStage::Generic,
        ShownStage::Global,
        ShownStage::Local,
        ShownStage::Muscles,
    ];

    /// The selector's label.
    pub fn label(self) -> &'static str {
        match self {
            ShownStage::Generic => "generic",
            ShownStage::Global => "global",
            ShownStage::Local => "local",
            ShownStage::Muscles => "muscles",
        }
    }
}

/// How serious a notice is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    /// Something that happened.
    Info,
    /// Something was assumed or unusual; the result stands.
    Warning,
    /// Something was refused or went wrong; the editor kept its state.
    Error,
}

/// What raised a notice. Each source's notices are replaced when it runs again, so the Notices area
/// shows the current load, fit and export, not the history.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoticeSource {
    /// Opening a scan, an image, a generic or a project.
    Load,
    /// A pipeline run.
    Fit,
    /// File > Export.
    Export,
    /// A click, a menu or a key: what the user just did.
    Edit,
}

impl NoticeSource {
    /// The tag the Notices area shows before the text.
    pub fn tag(self) -> &'static str {
        match self {
            NoticeSource::Load => "load",
            NoticeSource::Fit => "fit",
            NoticeSource::Export => "export",
            NoticeSource::Edit => "edit",
        }
    }
}

/// What the Notices area offers to do about a notice.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoticeAction {
    /// State the scan's unit (a menu of units, the estimate's nearest first).
    SetUnit,
    /// Show the fit's heat map, where unmatched vertices are grey.
    ShowUnmatched,
}

/// A message in the status bar and the Notices area (and, with `at`, beside the cursor where it
/// happened).
#[derive(Clone, Debug, PartialEq)]
pub struct Notice {
    /// The text, one readable line.
    pub text: String,
    /// Info, warning or error.
    pub level: Level,
    /// What raised it.
    pub source: NoticeSource,
    /// What the Notices area offers to do about it.
    pub action: Option<NoticeAction>,
    /// Screen position the notice refers to (a refused click), if any.
    pub at: Option<Vec2>,
    /// Seconds (of `egui` input time) when it was raised, to fade it.
    pub time: f64,
}

/// The editor's landmark state: both sides.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Landmarks {
    /// The generic's six (preset from the rig, editable).
    pub generic: LandmarkSet,
    /// The scan's six (placed by the user).
    pub scan: LandmarkSet,
}

impl Landmarks {
    /// One side's set.
    pub fn side(&self, side: Side) -> &LandmarkSet {
        match side {
            Side::Generic => &self.generic,
            Side::Scan => &self.scan,
        }
    }

    /// One side's set, mutable.
    pub fn side_mut(&mut self, side: Side) -> &mut LandmarkSet {
        match side {
            Side::Generic => &mut self.generic,
            Side::Scan => &mut self.scan,
        }
    }

    /// True when all twelve are placed: the pipeline can run.
    pub fn complete(&self) -> bool {
        self.generic.placed() == 6 && self.scan.placed() == 6
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::adapt::landmarks::Route;

    #[test]
    fn guided_picking_asks_for_the_first_missing_landmark() {
        let mut set = LandmarkSet::default();
        assert_eq!(set.next_missing(), Some(0));
        let pick = |position| Pick {
            pixel: Vec2::ZERO,
            located: Located {
                surface: crate::geom::SurfacePoint {
                    triangle: 0,
                    bary: [1.0, 0.0, 0.0],
                },
                position,
                candidates: 1,
                route: Route::Ray,
            },
        };
        set.picks[0] = Some(pick(Vec3::X));
        set.picks[2] = Some(pick(Vec3::Y));
        assert_eq!(set.next_missing(), Some(1));
        assert_eq!(set.placed(), 2);
        assert!(set.points().is_none());
    }

    #[test]
    fn labels_read_as_words() {
        assert_eq!(landmark_label(0), "right eye outer");
        assert_eq!(landmark_label(5), "mouth left");
    }
}

/// What the left panel shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SidePanel {
    /// The adaptation pipeline.
    Pipeline,
    /// Expressions and muscle sliders.
    Animate,
    /// Eye and teeth fine-tuning.
    Tune,
}

/// The Animate panel's values: what the user set, not what the simulation made of it.
#[derive(Clone, Debug, PartialEq)]
pub struct AnimControls {
    /// Contraction in [0, 1] per rig muscle, in the rig's order (empty: all relaxed).
    pub contractions: Vec<f32>,
    /// Jaw opening, degrees.
    pub jaw_deg: f32,
    /// Eyelid closure: 0 as modelled, 1 closed, negative wider open.
    pub eyelids: f32,
    /// Closure added to one eye, the subject's right then left (set by ARKit's shapes).
    pub eyelids_each: [f32; 2],
    /// A slider of one side moves its mirror twin too.
    pub mirror: bool,
    /// The expression the blend starts from (an index into `EXPRESSION_NAMES`).
    pub current: usize,
    /// The expression the blend goes to.
    pub target: usize,
    /// Blend from `current` (0) to `target` (1).
    pub blend: f32,
    /// The timeline's animation script (`app::timeline`).
    pub script: Option<Script>,
}

impl AnimControls {
    /// Takes resolved controls as the panel's values (the sliders show them).
    pub fn set_controls(&mut self, controls: Controls) {
        self.contractions = controls.contractions;
        self.jaw_deg = controls.jaw_deg;
        self.eyelids = controls.eyelids;
        self.eyelids_each = controls.eyelids_each;
    }
}

impl Default for AnimControls {
    fn default() -> Self {
        Self {
            contractions: Vec::new(),
            jaw_deg: 0.0,
            eyelids: 0.0,
            eyelids_each: [0.0; 2],
            mirror: true,
            current: 0,
            // Fear: the expression beyond the paper's six.
            target: EXPRESSION_NAMES.len() - 1,
            blend: 0.0,
            script: None,
        }
    }
}

/// The section's state.
#[derive(Clone, Debug, Default)]
pub struct ArkitPanel {
    /// The shape the slider drives (an ARKit name; empty until one is picked).
    pub shape: String,
    /// Its weight.
    pub weight: f32,
    /// The typed path of a weights file.
    pub path: String,
    /// What the last loaded file held: its name and weights.
    pub loaded: Option<(String, BTreeMap<String, f32>)>,
}

/// The playhead and what the timeline is doing (not undo state).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Playback {
    /// The playhead, seconds.
    pub time: f32,
    /// Playing (the playhead advances with the clock).
    pub playing: bool,
    /// At the last keyframe playback starts over rather than stopping.
    pub looping: bool,
    /// The timeline, not the sliders, poses the face.
    pub engaged: bool,
    /// The clock at the last played frame.
    pub(super) last_tick: Option<f64>,
    /// Where the script was loaded from or last saved to.
    pub path: Option<PathBuf>,
}

/// The panel's own choices (not undo state): which part the fields edit, and the mirror lock.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TunePanel {
    /// The part the fields edit.
    pub part: Part,
    /// An edit of one eye moves the other as its mirror image.
    pub mirror: bool,
    /// What dragging a gizmo axis in the 3D view does.
    pub mode: GizmoMode,
}

impl Default for TunePanel {
    fn default() -> Self {
        Self {
            part: Part::RightEye,
            mirror: true,
            mode: GizmoMode::Move,
        }
    }
}

/// The pipeline's model with the tuning applied, and its clipping check.
pub struct TunedModel {
    /// The address of the pipeline's model it was derived from.
    pub(super) source: usize,
    /// The tuning it carries.
    pub(super) tuning: Tuning,
    /// The tuned model.
    pub model: Arc<FaceModel>,
    /// What pokes through the skin.
    pub clipping: Clipping,
}

impl Playback {
    /// Starts or pauses playing `script`; a play at the end starts from the beginning.
    pub fn toggle(&mut self, script: &Script) {
        if self.playing {
            self.playing = false;
            return;
        }
        if self.time >= script.duration() {
            self.time = 0.0;
        }
        self.playing = true;
        self.engaged = true;
        self.last_tick = None;
    }

    /// Moves the playhead to `time` and pauses there: the face shows the script's pose at that time.
    pub fn scrub_to(&mut self, time: f32) {
        self.time = time.max(0.0);
        self.playing = false;
        self.engaged = true;
    }
}
