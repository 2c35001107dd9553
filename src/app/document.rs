//! The document: what the user edits, saves, undoes and fits. The session it was opened on, the twelve
//! landmarks, the method, the animation and tuning edits, the unit, and what the fit made of them.

use std::sync::Arc;

use super::session::{PipelineOutput, Session};
use super::state::{AnimControls, Landmarks, Side, StageMark, TunedModel};
use super::undo::EditState;

use crate::adapt::report::scan_units;
use crate::adapt::Method;
use crate::model::keypoints::iod;
use crate::model::tune::{self, Tuning};
use crate::model::FaceModel;

/// The editor's document.
pub struct Document {
    /// What the editor was opened on: the two landmark images, the meshes, the pipeline.
    pub session: Session,
    /// Both sides' landmarks.
    pub landmarks: Landmarks,
    /// The adaptation method.
    pub method: Method,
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
            method: Method::Paper,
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

    /// The side and landmark the next click is for: the scan's first missing landmark, else the
    /// generic's (whose six normally come preset).
    pub fn next_to_place(&self) -> Option<(Side, usize)> {
        if let Some(i) = self.landmarks.scan.next_missing() {
            return Some((Side::Scan, i));
        }
        self.landmarks
            .generic
            .next_missing()
            .map(|i| (Side::Generic, i))
    }

    /// True when every stage is done for the current landmarks.
    pub fn reached_muscles(&self) -> bool {
        matches!(self.marks[3], StageMark::Done { .. })
    }

    /// Millimetres per scan unit as an export would estimate them without a stated unit: from the
    /// IOD of the scan's four eye corners. `None` until those are placed.
    pub fn estimated_mm_per_unit(&self) -> Option<f64> {
        let picks = &self.landmarks.scan.picks;
        let corner = |i: usize| picks[i].map(|p| p.point());
        // Eq. 2's eye centres from the four corners: the mouth need not be placed yet.
        let right = (corner(0)? + corner(1)?) * 0.5;
        let left = (corner(2)? + corner(3)?) * 0.5;
        let iod = f64::from(iod(right, left));
        (iod.is_finite() && iod > 0.0).then(|| scan_units(None, iod).1)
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

    /// The adapted model as the user tuned it (the pipeline's own while nothing is tuned), once the
    /// pipeline has reached the muscle stage.
    pub fn adapted_model(&self) -> Option<Arc<FaceModel>> {
        let model = self.output.as_ref()?.model.clone()?;
        match &self.tuned {
            Some(t) if t.source == Arc::as_ptr(&model) as usize && t.tuning == self.tuning => {
                Some(t.model.clone())
            }
            _ => Some(model),
        }
    }

    /// Rebuilds the tuned model when the pipeline's model or the tuning changed.
    pub fn refresh_tuned(&mut self) {
        let Some(model) = self.output.as_ref().and_then(|o| o.model.clone()) else {
            self.tuned = None;
            return;
        };
        let source = Arc::as_ptr(&model) as usize;
        if matches!(&self.tuned, Some(t) if t.source == source && t.tuning == self.tuning) {
            return;
        }
        // An untuned model stays the pipeline's own Arc, so nothing downstream rebuilds.
        let tuned = if self.tuning.is_identity() {
            model
        } else {
            Arc::new(tune::apply(&model, &self.tuning))
        };
        let clipping = tune::clipping(&tuned);
        self.tuned = Some(TunedModel {
            source,
            tuning: self.tuning,
            model: tuned,
            clipping,
        });
    }
}
