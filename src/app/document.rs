//! The document: what the user edits, saves, undoes and fits. The session it was opened on, the twelve
//! landmarks, the method, the animation and tuning edits, the unit, and what the fit made of them.

use super::session::{PipelineOutput, Session};
use super::state::{AnimControls, Landmarks, MethodChoice, StageMark, TunedModel};
use super::undo::EditState;
use crate::model::tune::Tuning;

/// The editor's document.
pub struct Document {
    /// What the editor was opened on: the two landmark images, the meshes, the pipeline.
    pub session: Session,
    /// Both sides' landmarks.
    pub landmarks: Landmarks,
    /// The adaptation method.
    pub method: MethodChoice,
    /// Rerun the fit while a landmark is dragged.
    pub live: bool,
    /// The state of each stage, in `Stage::ALL` order.
    pub marks: [StageMark; 4],
    /// The last fit.
    pub output: Option<PipelineOutput>,
    /// The Animate panel's values.
    pub anim: AnimControls,
    /// The Tune panel's eye and teeth edits.
    pub tuning: Tuning,
    /// The fit's model with `tuning` applied, and its clipping check.
    pub tuned: Option<TunedModel>,
    /// The scan's unit as stated (by its file, `--units`, the Scan panel or a project); `None`:
    /// unknown, estimated from the IOD.
    pub units: Option<String>,
}

impl Document {
    /// A document on `session` with nothing placed or fitted.
    pub fn new(session: Session) -> Self {
        let units = session.scan_units.clone();
        Self {
            session,
            landmarks: Landmarks::default(),
            method: MethodChoice::Paper,
            live: true,
            marks: std::array::from_fn(|_| StageMark::Pending),
            output: None,
            anim: AnimControls::default(),
            tuning: Tuning::default(),
            tuned: None,
            units,
        }
    }

    /// The editable state an undo step restores.
    pub fn edit_state(&self) -> EditState {
        EditState {
            landmarks: self.landmarks,
            method: self.method,
            live: self.live,
            anim: self.anim.clone(),
            tuning: self.tuning,
            units: self.units.clone(),
        }
    }

    /// True when every stage is done for the current landmarks.
    pub fn reached_muscles(&self) -> bool {
        matches!(self.marks[3], StageMark::Done { .. })
    }

    /// Marks results stale after an edit of the landmarks or the method.
    pub fn inputs_changed(&mut self) {
        for mark in self.marks.iter_mut().skip(1) {
            *mark = match mark {
                StageMark::Done { ms } | StageMark::Stale { ms } => StageMark::Stale { ms: *ms },
                _ => StageMark::Pending,
            };
        }
        self.marks[0] = if self.landmarks.complete() {
            StageMark::Done { ms: 0.0 }
        } else {
            StageMark::Pending
        };
    }
}
