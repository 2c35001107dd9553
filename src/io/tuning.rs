//! The Tune panel's edits of the eyes and teeth as data (`model::tune` applies them): what a `.facefit`
//! project stores under `tuning` (DESIGN §4, "eye/teeth tuning"). Every field has a default, so a
//! project from before a field existed, or with fields a later version added, still reads.

use serde::{Deserialize, Serialize};

/// A part the Tune panel moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Part {
    /// The subject's right eyeball.
    RightEye,
    /// The subject's left eyeball.
    LeftEye,
    /// The upper teeth row (fixed to the skull).
    UpperTeeth,
    /// The lower teeth row (rides on the jaw).
    LowerTeeth,
}

impl Part {
    /// Every part, in the panel's order.
    pub const ALL: [Part; 4] = [
        Part::RightEye,
        Part::LeftEye,
        Part::UpperTeeth,
        Part::LowerTeeth,
    ];

    /// The panel's label.
    pub fn label(self) -> &'static str {
        match self {
            Part::RightEye => "Right eye",
            Part::LeftEye => "Left eye",
            Part::UpperTeeth => "Upper teeth",
            Part::LowerTeeth => "Lower teeth",
        }
    }

    /// The other eye (teeth have no twin).
    pub fn twin(self) -> Option<Part> {
        match self {
            Part::RightEye => Some(Part::LeftEye),
            Part::LeftEye => Some(Part::RightEye),
            _ => None,
        }
    }
}

/// One part's edit in the face frame (module docs), applied about the part's pivot (an eyeball's centre,
/// a teeth row's centroid): scale, then rotate, then translate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PartTune {
    /// Translation, millimetres, face frame.
    pub translate_mm: [f32; 3],
    /// Rotation about the face frame's x, y, z axes (in that order), degrees.
    pub rotate_deg: [f32; 3],
    /// Uniform scale about the pivot.
    pub scale: f32,
}

impl Default for PartTune {
    fn default() -> Self {
        Self {
            translate_mm: [0.0; 3],
            rotate_deg: [0.0; 3],
            scale: 1.0,
        }
    }
}

impl PartTune {
    /// Whether this edit leaves the part where it is.
    pub fn is_identity(&self) -> bool {
        *self == Self::default()
    }

    /// The same edit seen in a mirror through the face's sagittal plane (x ↦ −x): x translation negated,
    /// rotations about y and z negated.
    pub fn mirrored(&self) -> Self {
        let [tx, ty, tz] = self.translate_mm;
        let [rx, ry, rz] = self.rotate_deg;
        Self {
            translate_mm: [-tx, ty, tz],
            rotate_deg: [rx, -ry, -rz],
            scale: self.scale,
        }
    }

    /// Whether every number is finite and the scale positive (a project file may say otherwise).
    pub fn is_valid(&self) -> bool {
        self.translate_mm
            .iter()
            .chain(&self.rotate_deg)
            .all(|v| v.is_finite())
            && self.scale.is_finite()
            && self.scale > 0.0
    }
}

/// The edits of all four parts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Tuning {
    /// The subject's right eyeball.
    pub right_eye: PartTune,
    /// The subject's left eyeball.
    pub left_eye: PartTune,
    /// The upper teeth row.
    pub upper_teeth: PartTune,
    /// The lower teeth row.
    pub lower_teeth: PartTune,
}

impl Tuning {
    /// One part's edit.
    pub fn get(&self, part: Part) -> &PartTune {
        match part {
            Part::RightEye => &self.right_eye,
            Part::LeftEye => &self.left_eye,
            Part::UpperTeeth => &self.upper_teeth,
            Part::LowerTeeth => &self.lower_teeth,
        }
    }

    /// One part's edit, to change.
    pub fn get_mut(&mut self, part: Part) -> &mut PartTune {
        match part {
            Part::RightEye => &mut self.right_eye,
            Part::LeftEye => &mut self.left_eye,
            Part::UpperTeeth => &mut self.upper_teeth,
            Part::LowerTeeth => &mut self.lower_teeth,
        }
    }

    /// Whether no part is edited.
    pub fn is_identity(&self) -> bool {
        Part::ALL.iter().all(|&p| self.get(p).is_identity())
    }

    /// Checks every part's numbers (`PartTune::is_valid`); the message names the part.
    pub fn check(&self) -> Result<(), String> {
        for part in Part::ALL {
            if !self.get(part).is_valid() {
                return Err(format!(
                    "the {} tuning has a non-finite value or a scale that is not positive",
                    part.label().to_lowercase()
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_numbers_from_a_project_are_refused_with_the_part_named() {
        let mut t = Tuning::default();
        t.upper_teeth.scale = 0.0;
        assert!(t.check().unwrap_err().contains("upper teeth"));
        t.upper_teeth.scale = 1.0;
        t.left_eye.rotate_deg[1] = f32::NAN;
        assert!(t.check().unwrap_err().contains("left eye"));
        let json = serde_json::to_string(&Tuning::default()).unwrap();
        let back: Tuning = serde_json::from_str(&json).unwrap();
        assert!(back.is_identity());
        // Fields a later version adds, or an older one lacks, do not break reading.
        let partial: Tuning = serde_json::from_str(r#"{"left_eye": {"scale": 1.2}}"#).unwrap();
        assert_eq!(partial.left_eye.scale, 1.2);
        assert_eq!(partial.left_eye.translate_mm, [0.0; 3]);
    }
}
