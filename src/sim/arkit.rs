//! ARKit's 52 blendshapes, made by the muscle model. `assets/arkit.json` gives each shape as a set of
//! controls (muscle contractions, jaw opening, eyelid closure for both eyes or one); `bake` solves
//! each to equilibrium on the model being exported, so an adapted face gets its own shapes, driven by
//! the names every engine and capture app expects. Shapes the muscles can only hint at are marked
//! approximate; the few they cannot make at all are omitted, each with its reason.

use std::collections::{BTreeMap, BTreeSet};

use serde::Deserialize;

use super::animator::{Animator, Controls};
use super::error::SimError;
use super::expression::Expression;

/// The `format` of an ARKit shape file.
pub const ARKIT_FORMAT: &str = "facefit-arkit/1";

/// ARKit's blendshape names (`ARFaceAnchor.BlendShapeLocation`), in Apple's order.
pub const ARKIT_NAMES: [&str; 52] = [
    "eyeBlinkLeft",
    "eyeLookDownLeft",
    "eyeLookInLeft",
    "eyeLookOutLeft",
    "eyeLookUpLeft",
    "eyeSquintLeft",
    "eyeWideLeft",
    "eyeBlinkRight",
    "eyeLookDownRight",
    "eyeLookInRight",
    "eyeLookOutRight",
    "eyeLookUpRight",
    "eyeSquintRight",
    "eyeWideRight",
    "jawForward",
    "jawLeft",
    "jawRight",
    "jawOpen",
    "mouthClose",
    "mouthFunnel",
    "mouthPucker",
    "mouthLeft",
    "mouthRight",
    "mouthSmileLeft",
    "mouthSmileRight",
    "mouthFrownLeft",
    "mouthFrownRight",
    "mouthDimpleLeft",
    "mouthDimpleRight",
    "mouthStretchLeft",
    "mouthStretchRight",
    "mouthRollLower",
    "mouthRollUpper",
    "mouthShrugLower",
    "mouthShrugUpper",
    "mouthPressLeft",
    "mouthPressRight",
    "mouthLowerDownLeft",
    "mouthLowerDownRight",
    "mouthUpperUpLeft",
    "mouthUpperUpRight",
    "browDownLeft",
    "browDownRight",
    "browInnerUp",
    "browOuterUpLeft",
    "browOuterUpRight",
    "cheekPuff",
    "cheekSquintLeft",
    "cheekSquintRight",
    "noseSneerLeft",
    "noseSneerRight",
    "tongueOut",
];

/// The shape file bundled with facefit.
const BUNDLED: &str = include_str!("../../assets/arkit.json");

/// An ARKit shape file: every one of the 52 names, made or omitted.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArkitShapes {
    /// `facefit-arkit/1`.
    pub format: String,
    /// The tuning's version, raised whenever a shape's controls change.
    pub version: u32,
    /// What the file is, for a reader.
    #[serde(default)]
    pub about: String,
    /// The shapes, in ARKit's order.
    pub shapes: Vec<ArkitShape>,
}

/// One ARKit shape as controls of the muscle model.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArkitShape {
    /// The exact ARKit name.
    pub name: String,
    /// Contraction in [0, 1] per muscle key (a full rig name, or a bare name for both sides).
    #[serde(default)]
    pub muscles: BTreeMap<String, f32>,
    /// Jaw opening, degrees (clamped to the rig's `max_open_deg`).
    #[serde(default)]
    pub jaw_deg: f32,
    /// Closure of both eyes' lids: 0 as modelled, 1 closed, negative wider open.
    #[serde(default)]
    pub eyelids: f32,
    /// Closure added to the subject's left eye (+x).
    #[serde(default)]
    pub eyelid_left: f32,
    /// Closure added to the subject's right eye.
    #[serde(default)]
    pub eyelid_right: f32,
    /// Why the shape only approximates ARKit's, when it does.
    #[serde(default)]
    pub approximate: Option<String>,
    /// Why the shape is not made, when it is not.
    #[serde(default)]
    pub omitted: Option<String>,
}

impl ArkitShapes {
    /// The bundled tuning (`assets/arkit.json`).
    pub fn bundled() -> Result<Self, SimError> {
        Self::parse(BUNDLED, "the bundled assets/arkit.json")
    }

    /// Reads and checks a shape file's text; `source` names it in errors.
    pub fn parse(text: &str, source: &str) -> Result<Self, SimError> {
        let shapes: Self =
            serde_json::from_str(text).map_err(|e| SimError::Shapes(format!("{source}: {e}")))?;
        shapes
            .check()
            .map_err(|e| SimError::Shapes(format!("{source}: {e}")))?;
        Ok(shapes)
    }

    fn check(&self) -> Result<(), String> {
        if self.format != ARKIT_FORMAT {
            return Err(format!(
                "format is \"{}\", expected \"{ARKIT_FORMAT}\"",
                self.format
            ));
        }
        let mut seen = BTreeSet::new();
        for shape in &self.shapes {
            if !ARKIT_NAMES.contains(&shape.name.as_str()) {
                return Err(format!(
                    "\"{}\" is not an ARKit blendshape name",
                    shape.name
                ));
            }
            if !seen.insert(shape.name.as_str()) {
                return Err(format!("\"{}\" is given twice", shape.name));
            }
            let controlled = !shape.muscles.is_empty()
                || shape.jaw_deg != 0.0
                || shape.eyelids != 0.0
                || shape.eyelid_left != 0.0
                || shape.eyelid_right != 0.0;
            match (&shape.omitted, controlled) {
                (Some(_), true) => {
                    return Err(format!("\"{}\" is omitted but has controls", shape.name))
                }
                (None, false) => {
                    return Err(format!(
                        "\"{}\" has no controls; give some, or say why it is omitted",
                        shape.name
                    ))
                }
                _ => {}
            }
        }
        if let Some(missing) = ARKIT_NAMES.iter().find(|n| !seen.contains(**n)) {
            return Err(format!(
                "\"{missing}\" is missing; list every ARKit name, with \"omitted\" where it is not made"
            ));
        }
        Ok(())
    }

    /// The shapes that are made, in file order.
    pub fn made(&self) -> impl Iterator<Item = &ArkitShape> {
        self.shapes.iter().filter(|s| s.omitted.is_none())
    }
}

impl ArkitShape {
    /// The shape's controls on `animator`'s rig.
    pub fn controls(&self, animator: &Animator) -> Result<Controls, SimError> {
        let mut controls = animator.controls_for(&Expression {
            muscles: self.muscles.clone(),
            jaw_deg: self.jaw_deg,
            eyelids: self.eyelids,
        })?;
        for (what, value) in [
            ("eyelid_right", self.eyelid_right),
            ("eyelid_left", self.eyelid_left),
        ] {
            if !value.is_finite() {
                return Err(SimError::NotFinite {
                    what: format!("{} of {}", what, self.name),
                    value,
                });
            }
        }
        controls.eyelids_each = [self.eyelid_right, self.eyelid_left];
        Ok(controls)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bundled_file_names_all_52_and_says_why_each_omitted_one_is() {
        let shapes = ArkitShapes::bundled().unwrap();
        assert_eq!(shapes.shapes.len(), 52);
        for s in &shapes.shapes {
            if let Some(why) = &s.omitted {
                assert!(why.len() > 10, "{}: {why}", s.name);
            }
        }
        assert!(shapes.made().count() >= 43);
    }

    #[test]
    fn a_misspelt_or_missing_name_is_refused_with_the_name() {
        let text = BUNDLED.replace("\"eyeBlinkLeft\"", "\"eyeblinkLeft\"");
        let err = ArkitShapes::parse(&text, "my.json")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("my.json") && err.contains("eyeblinkLeft"),
            "{err}"
        );
        let text = BUNDLED.replace("\"tongueOut\"", "\"eyeBlinkLeft\"");
        let err = ArkitShapes::parse(&text, "my.json")
            .unwrap_err()
            .to_string();
        assert!(err.contains("twice"), "{err}");
    }
}
