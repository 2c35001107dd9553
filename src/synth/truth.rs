//! `truth.json` (DESIGN §4): the exact answer for a synthetic scan, in scan.obj's coordinates and units.
//! `facefit eval` reads it with `Truth::load`.

use std::collections::BTreeMap;
use std::path::Path;

use glam::{Mat4, Vec3};
use serde::{Deserialize, Serialize};

use crate::io::landmarks::LANDMARK_NAMES;
use crate::io::FileError;
use crate::model::keypoints::{KeyPoints, Landmarks};

/// The format tag written into truth.json.
pub const TRUTH_FORMAT: &str = "facefit-truth/1";

/// Ground truth of one synthetic scan. Every 3D point is in scan.obj's coordinates and units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Truth {
    /// Always `facefit-truth/1`.
    #[serde(default)]
    pub format: String,
    /// The scan's length unit, `mm` or `m`.
    #[serde(default)]
    pub units: String,
    /// The seed that made the scan.
    #[serde(default)]
    pub seed: u64,
    /// The six landmarks of DESIGN §3 on the noise-free person.
    pub landmarks3d: BTreeMap<String, [f32; 3]>,
    /// The same landmarks in reflectance.png, pixels (origin top-left, centres at +0.5).
    pub landmarks_px: BTreeMap<String, [f32; 2]>,
    /// One point per generic skin vertex, in the generic's vertex order: where that vertex truly belongs on
    /// the noise-free person (also where the scan has a hole).
    pub correspondence: Vec<[f32; 3]>,
    /// The generic's evaluation points (DESIGN §3) on the noise-free person.
    pub evaluation_points: BTreeMap<String, [f32; 3]>,
    /// The noise-free truth surface's file name, beside truth.json.
    pub truth_surface: String,
    /// `scan_from_generic`: the rigid pose and unit scale that took the person from the generic's frame
    /// (millimetres, Y up, face toward +Z) into the scan's, column-major 4×4.
    #[serde(default = "identity")]
    pub scan_from_generic: [f32; 16],
}

fn identity() -> [f32; 16] {
    Mat4::IDENTITY.to_cols_array()
}

impl Truth {
    /// Reads and checks a truth.json: well-formed, all six landmarks present, every coordinate finite.
    pub fn load(path: &Path) -> Result<Self, FileError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| FileError::new(path, format!("cannot read: {e}")))?;
        let truth: Truth = serde_json::from_str(&text).map_err(|e| {
            FileError::at_line(path, e.line().max(1), format!("not a truth.json: {e}"))
        })?;
        truth
            .check()
            .map_err(|message| FileError::new(path, message))?;
        Ok(truth)
    }

    /// Checks what `load` checks; the message says what is wrong.
    pub fn check(&self) -> Result<(), String> {
        for name in LANDMARK_NAMES {
            if !self.landmarks3d.contains_key(name) {
                return Err(format!("\"landmarks3d\" lacks landmark {name:?}"));
            }
        }
        let finite = self
            .landmarks3d
            .values()
            .chain(self.evaluation_points.values())
            .chain(&self.correspondence)
            .flatten()
            .chain(self.landmarks_px.values().flatten())
            .chain(&self.scan_from_generic)
            .all(|v| v.is_finite());
        if !finite {
            return Err("a coordinate is NaN or infinite".into());
        }
        Ok(())
    }

    /// Serialises as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// A landmark's 3D position (`None` for an unknown name).
    pub fn landmark(&self, name: &str) -> Option<Vec3> {
        self.landmarks3d.get(name).map(|&p| Vec3::from_array(p))
    }

    /// The six landmarks in `LANDMARK_NAMES` order (`None` when one is missing).
    pub fn landmarks(&self) -> Option<Landmarks> {
        let mut out = [Vec3::ZERO; 6];
        for (slot, name) in out.iter_mut().zip(LANDMARK_NAMES) {
            *slot = self.landmark(name)?;
        }
        Some(out)
    }

    /// The inter-ocular distance (DESIGN §2), in scan units: the distance between the eye centres of
    /// Eq. 2.
    pub fn iod(&self) -> Option<f32> {
        self.landmarks()
            .map(|l| KeyPoints::from_landmarks(&l).iod())
    }

    /// `scan_from_generic` as a matrix.
    pub fn scan_from_generic(&self) -> Mat4 {
        Mat4::from_cols_array(&self.scan_from_generic)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn truth() -> Truth {
        let mut landmarks3d = BTreeMap::new();
        for (i, name) in LANDMARK_NAMES.iter().enumerate() {
            landmarks3d.insert(name.to_string(), [i as f32 * 10.0, 0.0, 0.0]);
        }
        Truth {
            format: TRUTH_FORMAT.into(),
            units: "mm".into(),
            seed: 1,
            landmarks3d,
            landmarks_px: BTreeMap::new(),
            correspondence: vec![[0.0, 1.0, 2.0]],
            evaluation_points: BTreeMap::new(),
            truth_surface: "truth_surface.obj".into(),
            scan_from_generic: identity(),
        }
    }

    #[test]
    fn truth_round_trips_and_knows_its_iod() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("truth.json");
        let t = truth();
        std::fs::write(&path, t.to_json()).unwrap();
        assert_eq!(Truth::load(&path).unwrap(), t);
        // Eye centres at x = 5 and x = 25.
        assert!((t.iod().unwrap() - 20.0).abs() < 1e-6);
    }

    #[test]
    fn a_broken_truth_names_the_file_and_the_problem() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("truth.json");
        std::fs::write(&path, "{\n \"landmarks3d\": 3 }").unwrap();
        let e = Truth::load(&path).unwrap_err().to_string();
        assert!(e.contains("truth.json: line 2"), "{e}");
        let mut t = truth();
        t.landmarks3d.remove("mouth_left");
        std::fs::write(&path, t.to_json()).unwrap();
        let e = Truth::load(&path).unwrap_err().to_string();
        assert!(e.contains("mouth_left"), "{e}");
    }
}
