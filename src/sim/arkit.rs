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
    /// The bundled tuning (`assets/arkit.json`), parsed once: the editor's panel reads it every frame.
    pub fn bundled() -> Result<&'static Self, SimError> {
        static PARSED: std::sync::OnceLock<Result<ArkitShapes, SimError>> =
            std::sync::OnceLock::new();
        PARSED
            .get_or_init(|| Self::parse(BUNDLED, "the bundled assets/arkit.json"))
            .as_ref()
            .map_err(Clone::clone)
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

/// A set of ARKit weights read from a file, and what in it facefit does not make.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ArkitWeights {
    /// Weight per exact ARKit name.
    pub weights: BTreeMap<String, f32>,
    /// ARKit names in the file that facefit omits (`tongueOut`, `cheekPuff`, ...).
    pub not_made: Vec<String>,
    /// Columns or keys that are not ARKit names (a capture's timecode, head rotation), skipped.
    pub skipped: Vec<String>,
}

/// The exact ARKit name `key` stands for: capture apps write `EyeBlinkLeft` or `eyeBlinkLeft`.
pub fn arkit_name(key: &str) -> Option<&'static str> {
    let key = key.trim();
    ARKIT_NAMES
        .iter()
        .copied()
        .find(|n| n.eq_ignore_ascii_case(key))
}

impl ArkitWeights {
    /// Reads weights from a file's text: JSON `{name: weight}`, a CSV of `name,weight` rows, or a
    /// capture CSV (Live Link Face: a header of names, one row per frame; `frame` picks the row, 0
    /// the first). `source` names the file in errors.
    pub fn parse(
        text: &str,
        source: &str,
        shapes: &ArkitShapes,
        frame: usize,
    ) -> Result<Self, SimError> {
        let bad = |why: String| SimError::Shapes(format!("{source}: {why}"));
        // Each key with its weight (`None`: not a number).
        let pairs: Vec<(String, Option<f32>)> = if text.trim_start().starts_with('{') {
            let map: BTreeMap<String, serde_json::Value> = serde_json::from_str(text)
                .map_err(|e| bad(format!("not a JSON object of ARKit weights: {e}")))?;
            map.into_iter()
                .map(|(k, v)| {
                    let w = v.as_f64().map(|w| w as f32);
                    (k, w)
                })
                .collect()
        } else {
            let rows: Vec<Vec<&str>> = text
                .lines()
                .filter(|l| !l.trim().is_empty())
                .map(|l| l.split(',').map(str::trim).collect())
                .collect();
            let header_is_names = rows.first().is_some_and(|r| {
                r.len() > 2 && r.iter().filter(|c| arkit_name(c).is_some()).count() > 1
            });
            if header_is_names {
                let row = rows.get(1 + frame).ok_or_else(|| {
                    bad(format!(
                        "frame {frame} asked for, but the capture has {} rows",
                        rows.len().saturating_sub(1)
                    ))
                })?;
                rows[0]
                    .iter()
                    .zip(row)
                    .map(|(name, value)| ((*name).to_owned(), value.parse::<f32>().ok()))
                    .collect()
            } else {
                rows.iter()
                    .enumerate()
                    .filter_map(|(line, r)| match r.as_slice() {
                        [name, value] => match value.parse::<f32>() {
                            Ok(w) => Some(Ok(((*name).to_owned(), Some(w)))),
                            // A header row ("name,weight").
                            Err(_) if line == 0 => None,
                            Err(_) => Some(Err(bad(format!(
                                "line {}: \"{value}\" is not a weight",
                                line + 1
                            )))),
                        },
                        _ => Some(Err(bad(format!(
                            "line {}: expected name,weight (or a capture CSV with a header of ARKit names)",
                            line + 1
                        )))),
                    })
                    .collect::<Result<_, SimError>>()?
            }
        };
        let mut out = Self::default();
        for (key, w) in pairs {
            match arkit_name(&key) {
                Some(name) if shapes.made().any(|s| s.name == name) => {
                    let w = w
                        .filter(|w| w.is_finite())
                        .ok_or_else(|| bad(format!("the weight of {name} is not a number")))?;
                    out.weights.insert(name.to_owned(), w.clamp(0.0, 1.0));
                }
                Some(name) => out.not_made.push(name.to_owned()),
                None => out.skipped.push(key),
            }
        }
        if out.weights.is_empty() {
            return Err(bad("no ARKit weight in it".into()));
        }
        Ok(out)
    }
}

impl ArkitShapes {
    /// The controls of a weighted mix of shapes on `animator`'s rig: each shape's controls times its
    /// weight, summed (contractions clamped to [0, 1]), as an engine sums the morph targets.
    pub fn mix(
        &self,
        weights: &BTreeMap<String, f32>,
        animator: &Animator,
    ) -> Result<Controls, SimError> {
        let mut mixed = animator.controls_for(&Expression::default())?;
        for shape in self.made() {
            let Some(&w) = weights.get(&shape.name) else {
                continue;
            };
            let c = shape.controls(animator)?;
            for (m, v) in mixed.contractions.iter_mut().zip(&c.contractions) {
                *m += w * v;
            }
            mixed.jaw_deg += w * c.jaw_deg;
            mixed.eyelids += w * c.eyelids;
            for (m, v) in mixed.eyelids_each.iter_mut().zip(c.eyelids_each) {
                *m += w * v;
            }
        }
        mixed
            .contractions
            .iter_mut()
            .for_each(|c| *c = c.clamp(0.0, 1.0));
        Ok(mixed)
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

    #[test]
    fn capture_files_read_by_name_whatever_their_case_and_extra_columns() {
        let shapes = ArkitShapes::bundled().unwrap();
        let json = r#"{"eyeBlinkLeft": 0.5, "jawOpen": 2, "tongueOut": 1, "headYaw": 0.1}"#;
        let w = ArkitWeights::parse(json, "w.json", shapes, 0).unwrap();
        assert_eq!(w.weights["eyeBlinkLeft"], 0.5);
        assert_eq!(w.weights["jawOpen"], 1.0, "clamped to 1");
        assert_eq!(w.not_made, ["tongueOut"]);
        assert_eq!(w.skipped, ["headYaw"]);
        let pairs = "name,weight\nmouthSmileLeft,0.8\nbrowInnerUp,0.25\n";
        let w = ArkitWeights::parse(pairs, "w.csv", shapes, 0).unwrap();
        assert_eq!(w.weights.len(), 2);
        // Live Link Face: a header of capitalised names after a timecode, one row per frame.
        let capture = "Timecode,BlendShapeCount,EyeBlinkLeft,JawOpen,TongueOut\n\
                       00:00:00:01,52,0.1,0.2,0\n00:00:00:02,52,0.9,0.4,0\n";
        let w = ArkitWeights::parse(capture, "take.csv", shapes, 1).unwrap();
        assert_eq!(w.weights["eyeBlinkLeft"], 0.9);
        assert_eq!(w.weights["jawOpen"], 0.4);
        assert_eq!(w.skipped, ["Timecode", "BlendShapeCount"]);
        let err = ArkitWeights::parse(capture, "take.csv", shapes, 5)
            .unwrap_err()
            .to_string();
        assert!(err.contains("take.csv") && err.contains("frame 5"), "{err}");
        let err = ArkitWeights::parse("a,b,c\n", "x.csv", shapes, 0)
            .unwrap_err()
            .to_string();
        assert!(err.contains("x.csv"), "{err}");
    }
}
