//! Animation scripts: timed keyframes of expressions or raw controls, interpolated and played back
//! at a fixed frame rate (paper §2: "controlled … by muscle and jaw parameters from an animation
//! script").
//!
//! # Format (`facefit-animation/1`, JSON)
//! ```json
//! { "format": "facefit-animation/1",
//!   "fps": 30,
//!   "keyframes": [
//!     { "time": 0.0, "expression": "neutral" },
//!     { "time": 0.5, "expression": "happiness" },
//!     { "time": 1.2, "expression": "surprise", "jaw_deg": 6.0 },
//!     { "time": 2.0, "muscles": { "zygomaticus_major_left": 0.8 }, "jaw_deg": 0.0, "eyelids": 1.0 } ] }
//! ```
//! - `time` in seconds, strictly increasing, at most an hour; `fps` in (0, 1000] is the playback rate.
//! - A keyframe is a built-in expression (`expression`, see [`super::expression::EXPRESSION_NAMES`]),
//!   raw controls (`muscles` keyed by full or bare muscle names, `jaw_deg`, `eyelids`), or both:
//!   the raw controls then override the expression's.
//! - Between keyframes the controls are interpolated linearly ([`super::expression::blend`]);
//!   before the first and after the last they hold.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::error::SimError;
use super::expression::{blend, require, Expression};

/// The format tag of an animation script.
pub const SCRIPT_FORMAT: &str = "facefit-animation/1";

/// The latest keyframe time accepted, seconds: an hour at up to 1000 fps is 3.6 M frames, so a typo
/// (`3e38`) cannot ask for more frames than a machine can count or simulate.
pub const MAX_SCRIPT_SECONDS: f32 = 3600.0;

/// One keyframe: the controls at `time`.
#[derive(Clone, Debug, PartialEq)]
pub struct Keyframe {
    /// Seconds from the start.
    pub time: f32,
    /// The controls.
    pub expression: Expression,
}

/// A parsed, validated animation script.
#[derive(Clone, Debug, PartialEq)]
pub struct Script {
    /// Playback frames per second.
    pub fps: f32,
    /// Keyframes in increasing time.
    pub keyframes: Vec<Keyframe>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScript {
    format: String,
    fps: f32,
    keyframes: Vec<RawKeyframe>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawKeyframe {
    time: f32,
    expression: Option<String>,
    muscles: Option<BTreeMap<String, f32>>,
    jaw_deg: Option<f32>,
    eyelids: Option<f32>,
}

impl Script {
    /// Parses and validates a script; `source` (a file name) prefixes every error message.
    pub fn parse(text: &str, source: &str) -> Result<Self, SimError> {
        let raw: RawScript = serde_json::from_str(text)
            .map_err(|e| SimError::Script(format!("{source}: line {}: {e}", e.line())))?;
        Self::validate(raw, source)
    }

    /// [`Script::parse`] for a document already read as JSON (a project embeds one).
    pub fn from_value(value: serde_json::Value, source: &str) -> Result<Self, SimError> {
        let raw: RawScript = serde_json::from_value(value)
            .map_err(|e| SimError::Script(format!("{source}: {e}")))?;
        Self::validate(raw, source)
    }

    fn validate(raw: RawScript, source: &str) -> Result<Self, SimError> {
        if raw.format != SCRIPT_FORMAT {
            return Err(SimError::Script(format!(
                "{source}: format is `{}`, expected `{SCRIPT_FORMAT}`",
                raw.format
            )));
        }
        if !(raw.fps.is_finite() && raw.fps > 0.0 && raw.fps <= 1000.0) {
            return Err(SimError::Script(format!(
                "{source}: fps is {}, it must be in (0, 1000]",
                raw.fps
            )));
        }
        if raw.keyframes.is_empty() {
            return Err(SimError::Script(format!("{source}: no keyframes")));
        }
        let mut keyframes = Vec::with_capacity(raw.keyframes.len());
        for (index, k) in raw.keyframes.into_iter().enumerate() {
            let at = |msg: String| SimError::Script(format!("{source}: keyframe {index}: {msg}"));
            if !k.time.is_finite() || k.time < 0.0 {
                return Err(at(format!("time {} must be a finite number ≥ 0", k.time)));
            }
            if k.time > MAX_SCRIPT_SECONDS {
                return Err(at(format!(
                    "time {} s is past the longest script facefit plays ({MAX_SCRIPT_SECONDS} s)",
                    k.time
                )));
            }
            if let Some(prev) = keyframes.last().map(|p: &Keyframe| p.time) {
                if k.time <= prev {
                    return Err(at(format!(
                        "time {} is not after the previous keyframe's {prev}",
                        k.time
                    )));
                }
            }
            if k.expression.is_none()
                && k.muscles.is_none()
                && k.jaw_deg.is_none()
                && k.eyelids.is_none()
            {
                return Err(at(
                    "has neither `expression` nor `muscles`/`jaw_deg`/`eyelids`".to_string(),
                ));
            }
            let mut expression = match &k.expression {
                Some(name) => require(name).map_err(|e| at(e.to_string()))?,
                None => Expression::default(),
            };
            for (name, value) in k.muscles.unwrap_or_default() {
                if !value.is_finite() {
                    return Err(at(format!("muscle {name} has a non-finite contraction")));
                }
                expression.muscles.insert(name, value);
            }
            if let Some(jaw) = k.jaw_deg {
                if !jaw.is_finite() {
                    return Err(at("jaw_deg is not finite".to_string()));
                }
                expression.jaw_deg = jaw;
            }
            if let Some(lids) = k.eyelids {
                if !lids.is_finite() {
                    return Err(at("eyelids is not finite".to_string()));
                }
                expression.eyelids = lids;
            }
            keyframes.push(Keyframe {
                time: k.time,
                expression,
            });
        }
        Ok(Self {
            fps: raw.fps,
            keyframes,
        })
    }

    /// The script as `facefit-animation/1` JSON text (see [`Script::to_value`]).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(&self.to_value()).unwrap_or_default()
    }

    /// The script as a `facefit-animation/1` JSON document: every keyframe as raw controls
    /// (`muscles`, `jaw_deg`, `eyelids`), which [`Script::from_value`] reads back to the same script.
    pub fn to_value(&self) -> serde_json::Value {
        #[derive(Serialize)]
        struct Out<'a> {
            format: &'a str,
            fps: f32,
            keyframes: Vec<KeyOut<'a>>,
        }
        #[derive(Serialize)]
        struct KeyOut<'a> {
            time: f32,
            muscles: &'a BTreeMap<String, f32>,
            jaw_deg: f32,
            eyelids: f32,
        }
        let out = Out {
            format: SCRIPT_FORMAT,
            fps: self.fps,
            keyframes: self
                .keyframes
                .iter()
                .map(|k| KeyOut {
                    time: k.time,
                    muscles: &k.expression.muscles,
                    jaw_deg: k.expression.jaw_deg,
                    eyelids: k.expression.eyelids,
                })
                .collect(),
        };
        // Plain data of strings and numbers: serialising cannot fail.
        serde_json::to_value(&out).unwrap_or_default()
    }

    /// Sets the controls at `time` (clamped to [0, `MAX_SCRIPT_SECONDS`]): replaces the keyframe
    /// within half a frame of it, else inserts one in time order. Returns the keyframe's index.
    pub fn set_key(&mut self, time: f32, expression: Expression) -> usize {
        let time = if time.is_finite() {
            time.clamp(0.0, MAX_SCRIPT_SECONDS)
        } else {
            0.0
        };
        if let Some(index) = self.key_near(time) {
            self.keyframes[index].expression = expression;
            return index;
        }
        let index = self.keyframes.partition_point(|k| k.time < time);
        self.keyframes.insert(index, Keyframe { time, expression });
        index
    }

    /// The keyframe within half a frame of `time`, if any.
    pub fn key_near(&self, time: f32) -> Option<usize> {
        let tolerance = 0.5 / self.fps.max(1.0);
        self.keyframes
            .iter()
            .position(|k| (k.time - time).abs() <= tolerance)
    }

    /// Removes the keyframe within half a frame of `time`, unless it is the last one left (a script
    /// has at least one). Returns whether one was removed.
    pub fn remove_key_near(&mut self, time: f32) -> bool {
        match self.key_near(time) {
            Some(index) if self.keyframes.len() > 1 => {
                self.keyframes.remove(index);
                true
            }
            _ => false,
        }
    }

    /// Time of the last keyframe, seconds.
    pub fn duration(&self) -> f32 {
        self.keyframes.last().map(|k| k.time).unwrap_or(0.0)
    }

    /// Number of frames played back: one at t = 0 and one every `1/fps` through `duration`.
    pub fn frame_count(&self) -> usize {
        // `parse` bounds duration and fps; saturate anyway for a `Script` built by hand.
        ((self.duration() * self.fps + 1e-4).floor() as usize).saturating_add(1)
    }

    /// The controls at `time` seconds.
    pub fn sample(&self, time: f32) -> Expression {
        let keys = &self.keyframes;
        let Some(first) = keys.first() else {
            return Expression::default();
        };
        if time <= first.time {
            return first.expression.clone();
        }
        for pair in keys.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            if time <= b.time {
                let t = (time - a.time) / (b.time - a.time);
                return blend(&a.expression, &b.expression, t);
            }
        }
        keys.last()
            .map(|k| k.expression.clone())
            .unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCRIPT: &str = r#"{ "format": "facefit-animation/1", "fps": 10,
        "keyframes": [ { "time": 0.0, "expression": "neutral" },
                       { "time": 1.0, "expression": "happiness", "jaw_deg": 10.0 },
                       { "time": 2.0, "muscles": { "frontalis_inner": 1.0 }, "eyelids": 1.0 } ] }"#;

    #[test]
    fn samples_interpolate_between_keyframes_and_hold_outside() {
        let s = Script::parse(SCRIPT, "a.json").unwrap();
        assert_eq!(s.frame_count(), 21);
        assert_eq!(s.sample(-1.0), s.keyframes[0].expression);
        let mid = s.sample(0.5);
        assert!((mid.jaw_deg - 5.0).abs() < 1e-5);
        assert!((mid.muscles["zygomaticus_major"] - 0.45).abs() < 1e-5);
        let late = s.sample(1.5);
        assert!((late.eyelids - 0.5 - 0.5 * 0.2).abs() < 1e-5, "{late:?}");
        assert_eq!(s.sample(5.0).muscles["frontalis_inner"], 1.0);
    }

    #[test]
    fn a_saved_script_reads_back_the_same_and_keys_edit_in_time_order() {
        let mut s = Script::parse(SCRIPT, "a.json").unwrap();
        let back = Script::parse(&s.to_json(), "saved.json").unwrap();
        assert_eq!(back, s);
        // Half a frame (0.05 s at 10 fps) from the keyframe at 1 s: replaced, not duplicated.
        let lids = Expression {
            eyelids: 0.7,
            ..Expression::default()
        };
        assert_eq!(s.set_key(1.04, lids.clone()), 1);
        assert_eq!(s.keyframes.len(), 3);
        assert_eq!(s.keyframes[1].expression, lids);
        assert_eq!(s.set_key(0.5, Expression::default()), 1);
        let times: Vec<f32> = s.keyframes.iter().map(|k| k.time).collect();
        assert_eq!(times, [0.0, 0.5, 1.0, 2.0]);
        assert!(s.remove_key_near(0.52));
        assert!(!s.remove_key_near(0.7));
        assert_eq!(s.keyframes.len(), 3);
        let back = Script::parse(&s.to_json(), "edited.json").unwrap();
        assert_eq!(back, s);
    }

    #[test]
    fn bad_scripts_say_where_and_what() {
        let e = Script::parse(&SCRIPT.replace("\"time\": 1.0", "\"time\": 0.0"), "a.json")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("a.json: keyframe 1") && e.contains("not after"),
            "{e}"
        );
        let e = Script::parse(&SCRIPT.replace("happiness", "glee"), "a.json")
            .unwrap_err()
            .to_string();
        assert!(e.contains("glee"), "{e}");
        let e = Script::parse("{ \"format\": 1 }", "b.json")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("b.json: line 1"), "{e}");
        // Found by fuzzing (fuzz/ script target): 3e38 s at 1000 fps overflowed the frame count.
        let e = Script::parse(&SCRIPT.replace("\"time\": 2.0", "\"time\": 3e38"), "a.json")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("keyframe 2") && e.contains("longest script"),
            "{e}"
        );
        let e = Script::parse(&SCRIPT.replace("/1", "/9"), "a.json")
            .unwrap_err()
            .to_string();
        assert!(e.contains("expected `facefit-animation/1`"), "{e}");
    }
}
