//! The landmarks file `*.landmarks.json` (DESIGN §4, format `facefit-landmarks/1`) and the six landmark
//! names of DESIGN §3. `LandmarksFile::load` and `save`, which pick the format by extension, are in
//! `io::landmark_formats`, beside the other formats; this file imports none of them.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// The six landmarks of §3.1, in DESIGN §3's order. "Left/right" is the subject's side.
pub const LANDMARK_NAMES: [&str; 6] = [
    "right_eye_outer",
    "right_eye_inner",
    "left_eye_inner",
    "left_eye_outer",
    "mouth_right",
    "mouth_left",
];

/// The format tag written into every landmarks file.
pub const LANDMARKS_FORMAT: &str = "facefit-landmarks/1";

/// The image the pixels of a landmarks file are on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LandmarkImage {
    /// Image path, relative to the landmarks file's folder unless absolute.
    pub path: String,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

/// A `facefit-landmarks/1` document. Either `pixels` (with `image`) or `points3d` may be given.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LandmarksFile {
    /// Always `facefit-landmarks/1`.
    pub format: String,
    /// The image `pixels` refer to.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub image: Option<LandmarkImage>,
    /// Pixel positions (origin top-left, y down, pixel centres at +0.5).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub pixels: BTreeMap<String, [f32; 2]>,
    /// Surface points in the mesh's own coordinates.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub points3d: BTreeMap<String, [f32; 3]>,
}

impl LandmarksFile {
    /// Parses and checks the JSON text of a landmarks file.
    pub fn parse(text: &str) -> Result<Self, ParseProblem> {
        let file: LandmarksFile = serde_json::from_str(text).map_err(|e| ParseProblem::Json {
            line: e.line().max(1),
            message: format!("not a landmarks file: {e}"),
        })?;
        if file.format != LANDMARKS_FORMAT {
            return Err(ParseProblem::Content(format!(
                "format is {:?}, expected {LANDMARKS_FORMAT:?}",
                file.format
            )));
        }
        for name in file.pixels.keys().chain(file.points3d.keys()) {
            if !LANDMARK_NAMES.contains(&name.as_str()) {
                return Err(ParseProblem::Content(format!(
                    "unknown landmark {name:?}; the names are {}",
                    LANDMARK_NAMES.join(", ")
                )));
            }
        }
        if file.pixels.values().flatten().any(|v| !v.is_finite())
            || file.points3d.values().flatten().any(|v| !v.is_finite())
        {
            return Err(ParseProblem::Content(
                "a landmark has a NaN or infinite coordinate".into(),
            ));
        }
        if !file.pixels.is_empty() && file.image.is_none() {
            return Err(ParseProblem::Content(
                "\"pixels\" are given without the \"image\" they are on".into(),
            ));
        }
        for name in LANDMARK_NAMES {
            if !file.pixels.contains_key(name) && !file.points3d.contains_key(name) {
                return Err(ParseProblem::Content(format!(
                    "landmark {name:?} is missing (give it in \"pixels\" or \"points3d\")"
                )));
            }
        }
        Ok(file)
    }

    /// Serialises as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

/// Why a landmarks text did not parse.
#[derive(Debug, Clone, PartialEq)]
pub enum ParseProblem {
    /// Malformed JSON at a line.
    Json {
        /// 1-based line.
        line: usize,
        /// serde's message.
        message: String,
    },
    /// Well-formed JSON with wrong content.
    Content(String),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_with_points3d_only_parses() {
        let mut f = LandmarksFile {
            format: LANDMARKS_FORMAT.into(),
            ..Default::default()
        };
        for (i, n) in LANDMARK_NAMES.iter().enumerate() {
            f.points3d.insert(n.to_string(), [i as f32, 0.0, 1.0]);
        }
        assert_eq!(LandmarksFile::parse(&f.to_json()).unwrap(), f);
    }

    #[test]
    fn a_missing_or_unknown_landmark_is_named() {
        let text = r#"{"format":"facefit-landmarks/1","points3d":{"nose":[0,0,0]}}"#;
        let ParseProblem::Content(m) = LandmarksFile::parse(text).unwrap_err() else {
            panic!()
        };
        assert!(m.contains("nose"));
        let text = r#"{"format":"facefit-landmarks/1","points3d":{"mouth_left":[0,0,0]}}"#;
        let ParseProblem::Content(m) = LandmarksFile::parse(text).unwrap_err() else {
            panic!()
        };
        assert!(m.contains("right_eye_outer"));
    }
}
