//! The editor's project file `*.facefit` (DESIGN §4): where the scan, its texture and the generic come
//! from, both landmark sets, the method, and the Animate panel's controls, so that reopening a project
//! reruns the fit to the same result. JSON, written atomically (`write_atomic`).
//!
//! ```json
//! { "format": "facefit-project/1",
//!   "scan": { "path": "scan.obj", "texture": "reflectance.png" },
//!   "generic": "bundled",
//!   "landmarks": {
//!     "generic": { "right_eye_outer": { "pixel": [300.5, 280.5], "point": [x, y, z] }, "...": {} },
//!     "scan": { "...": {} } },
//!   "method": "paper",
//!   "live": true,
//!   "animation": { "contractions": { "frontalis_inner_left": 0.4 }, "jaw_deg": 0.0, "eyelids": 0.0,
//!                  "mirror": true, "current": "neutral", "target": "fear", "blend": 0.0 } }
//! ```
//! - `scan` is either a file (`path`, with an optional `texture`: the reflectance image when it is not
//!   the one the mesh names) or the bundled synthetic sample (`"sample": {"seed": 1, "triangles": 60000}`),
//!   with an optional `units`: the scan's unit as stated (absent: unknown, estimated from the IOD).
//! - Relative paths are relative to the project file's folder; paths inside that folder are written
//!   relative, so a project moves together with its scan.
//! - A landmark records the clicked `pixel` (on the landmark image of its side) and the surface `point`
//!   it recovered, in the mesh's own coordinates, and (optional, beyond DESIGN §4) its `surface`:
//!   `{"triangle", "bary", "route": "uv"|"ray"|"snap", "candidates"}`, the place on the mesh the fit
//!   takes, so a reopened project fits from the very same landmarks; a set may be partial (absent names
//!   are not placed).
//! - `contractions` are by muscle name (0 to 1); absent muscles are relaxed.
//! - A later facefit reads this version; a file of a newer version (`facefit-project/2`) is refused
//!   with a message rather than half read. Unknown keys are ignored.
//! - `tuning` holds the Tune panel's eye and teeth edits (`io::tuning`: per part `translate_mm`,
//!   `rotate_deg` and `scale` in the face frame); absent, nothing is tuned.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::landmarks::LANDMARK_NAMES;
use super::method::Method;
use super::FileError;

/// The format tag of the version this facefit writes.
pub const PROJECT_FORMAT: &str = "facefit-project/1";

/// The version number in `PROJECT_FORMAT`.
pub const PROJECT_VERSION: u32 = 1;

/// The file-name extension of a project (without the dot).
pub const PROJECT_EXTENSION: &str = "facefit";

/// A `facefit-project/1` document.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProjectFile {
    /// Always `PROJECT_FORMAT` when written.
    pub format: String,
    /// Where the scan comes from.
    pub scan: ScanSource,
    /// The generic model folder.
    pub generic: String,
    /// Both landmark sets.
    #[serde(default)]
    pub landmarks: ProjectLandmarks,
    /// The adaptation method.
    pub method: Method,
    /// Rerun the fit live while a landmark is dragged.
    #[serde(default = "yes")]
    pub live: bool,
    /// The Animate panel's controls.
    #[serde(default)]
    pub animation: AnimationRecord,
    /// The Tune panel's eye and teeth edits.
    #[serde(default)]
    pub tuning: super::tuning::Tuning,
}

fn yes() -> bool {
    true
}

/// Where a project's scan comes from: a file, or the bundled synthetic sample.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ScanSource {
    /// The scan mesh (OBJ, PLY, STL, glTF/GLB).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<String>,
    /// Its reflectance image, when not the texture the mesh names.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub texture: Option<String>,
    /// The synthetic sample instead of a file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample: Option<SampleScan>,
    /// The scan's unit as the user stated it (`"mm"`, `"cm"`, `"m"`, `"in"`); absent: unknown, so
    /// estimated from the IOD. Projects written before this field was added load as unknown.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub units: Option<String>,
}

/// The synthetic sample scan (`facefit synth` with these settings and the defaults otherwise).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct SampleScan {
    /// The person's seed.
    pub seed: u64,
    /// About this many triangles.
    pub triangles: usize,
}

/// The two landmark sets, by landmark name.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ProjectLandmarks {
    /// On the generic's rendered landmark image.
    #[serde(default)]
    pub generic: BTreeMap<String, PickRecord>,
    /// On the scan's reflectance image.
    #[serde(default)]
    pub scan: BTreeMap<String, PickRecord>,
}

/// One placed landmark.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PickRecord {
    /// The clicked pixel (origin top-left, pixel centres at +0.5).
    pub pixel: [f32; 2],
    /// The surface point it recovered, in the mesh's own coordinates.
    pub point: [f32; 3],
    /// Where on the mesh that point lies, as the fit takes it (absent in older projects: the point is
    /// then located again).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surface: Option<SurfaceRecord>,
}

/// A landmark's place on its mesh.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SurfaceRecord {
    /// The mesh triangle.
    pub triangle: u32,
    /// Barycentric weights of its corners.
    pub bary: [f32; 3],
    /// How it was found: `uv` (a pixel of the reflectance image through the UVs), `ray` (a click on a
    /// rendered image) or `snap` (a 3D point snapped onto the surface).
    pub route: String,
    /// How many surface points the UV chart held for the pixel (more than one: overlapping charts).
    pub candidates: usize,
}

/// The Animate panel's controls.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AnimationRecord {
    /// Contraction in [0, 1] by muscle name; absent muscles are relaxed. Empty: never touched.
    #[serde(default)]
    pub contractions: BTreeMap<String, f32>,
    /// Jaw opening, degrees.
    #[serde(default)]
    pub jaw_deg: f32,
    /// Eyelid closure: 0 as modelled, 1 closed, negative wider open.
    #[serde(default)]
    pub eyelids: f32,
    /// Closure added to one eye, the subject's right then left (ARKit's blinks).
    #[serde(default)]
    pub eyelids_each: [f32; 2],
    /// The mirror lock of paired sliders.
    #[serde(default = "yes")]
    pub mirror: bool,
    /// The expression the blend starts from.
    pub current: String,
    /// The expression the blend goes to.
    pub target: String,
    /// Blend from `current` (0) to `target` (1).
    #[serde(default)]
    pub blend: f32,
    /// The timeline's animation script, a `facefit-animation/1` document (`sim::script`), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub script: Option<serde_json::Value>,
}

impl Default for AnimationRecord {
    fn default() -> Self {
        Self {
            contractions: BTreeMap::new(),
            jaw_deg: 0.0,
            eyelids: 0.0,
            eyelids_each: [0.0; 2],
            mirror: true,
            current: "neutral".into(),
            target: "fear".into(),
            blend: 0.0,
            script: None,
        }
    }
}

/// Only the format tag, read first so that a newer version is refused before its content is judged.
#[derive(Deserialize)]
struct Head {
    format: Option<String>,
}

impl ProjectFile {
    /// Reads and checks a project file. Errors name the file and, for malformed JSON, the line.
    pub fn load(path: &Path) -> Result<Self, FileError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| FileError::new(path, format!("cannot read the project: {e}")))?;
        Self::parse(&text).map_err(|problem| match problem.line {
            Some(line) => FileError::at_line(path, line, problem.message),
            None => FileError::new(path, problem.message),
        })
    }

    /// Parses and checks the JSON text of a project.
    pub fn parse(text: &str) -> Result<Self, ProjectProblem> {
        let json = |e: serde_json::Error| ProjectProblem {
            line: Some(e.line().max(1)),
            message: format!("invalid project JSON: {e}"),
        };
        let head: Head = serde_json::from_str(text).map_err(json)?;
        let format = head
            .format
            .ok_or_else(|| ProjectProblem::content("no \"format\"; not a facefit project"))?;
        check_version(&format)?;
        let file: ProjectFile = serde_json::from_str(text).map_err(json)?;
        file.check()?;
        Ok(file)
    }

    /// The content checks beyond the JSON's shape.
    fn check(&self) -> Result<(), ProjectProblem> {
        self.tuning
            .check()
            .map_err(|m| ProjectProblem::content(format!("\"tuning\": {m}")))?;
        match (&self.scan.path, &self.scan.sample) {
            (Some(_), Some(_)) => {
                return Err(ProjectProblem::content(
                    "\"scan\" gives both a \"path\" and a \"sample\"; give one",
                ))
            }
            (None, None) => {
                return Err(ProjectProblem::content(
                    "\"scan\" gives neither a \"path\" nor a \"sample\"",
                ))
            }
            (Some(p), None) if p.trim().is_empty() => {
                return Err(ProjectProblem::content("\"scan\": \"path\" is empty"))
            }
            _ => {}
        }
        if self.scan.sample.is_some() && self.scan.texture.is_some() {
            return Err(ProjectProblem::content(
                "\"scan\": the sample makes its own reflectance image; remove \"texture\"",
            ));
        }
        if self
            .scan
            .units
            .as_deref()
            .is_some_and(|u| u.trim().is_empty())
        {
            return Err(ProjectProblem::content(
                "\"scan\": \"units\" is empty; remove it for an unknown unit",
            ));
        }
        if self.generic.trim().is_empty() {
            return Err(ProjectProblem::content(
                "\"generic\" (the model folder) is empty",
            ));
        }
        for (side, set) in [
            ("generic", &self.landmarks.generic),
            ("scan", &self.landmarks.scan),
        ] {
            for (name, pick) in set {
                if !LANDMARK_NAMES.contains(&name.as_str()) {
                    return Err(ProjectProblem::content(format!(
                        "landmarks.{side}: unknown landmark {name:?}; the names are {}",
                        LANDMARK_NAMES.join(", ")
                    )));
                }
                if pick.pixel.iter().chain(&pick.point).any(|v| !v.is_finite()) {
                    return Err(ProjectProblem::content(format!(
                        "landmarks.{side}.{name}: a NaN or infinite coordinate"
                    )));
                }
            }
        }
        let a = &self.animation;
        for (name, value) in &a.contractions {
            if !(0.0..=1.0).contains(value) {
                return Err(ProjectProblem::content(format!(
                    "animation.contractions.{name} is {value}; contractions are 0 to 1"
                )));
            }
        }
        for (key, value, range) in [
            ("jaw_deg", a.jaw_deg, -90.0..=90.0),
            ("eyelids", a.eyelids, -1.0..=1.0),
            ("eyelids_each[0]", a.eyelids_each[0], -1.0..=1.0),
            ("eyelids_each[1]", a.eyelids_each[1], -1.0..=1.0),
            ("blend", a.blend, 0.0..=1.0),
        ] {
            if !range.contains(&value) {
                return Err(ProjectProblem::content(format!(
                    "animation.{key} is {value}; expected {} to {}",
                    range.start(),
                    range.end()
                )));
            }
        }
        Ok(())
    }

    /// Serialises as pretty JSON with a final newline.
    pub fn to_json(&self) -> String {
        let mut text = serde_json::to_string_pretty(self).unwrap_or_default();
        text.push('\n');
        text
    }

    /// Writes the project to `path` atomically (a crash mid-write leaves the old file).
    pub fn save(&self, path: &Path) -> Result<(), FileError> {
        crate::io::atomic::write_atomic_bytes(path, self.to_json().as_bytes())
            .map_err(|e| FileError::new(path, format!("cannot write the project: {e}")))
    }
}

/// Refuses anything but `facefit-project/N` with `N <= PROJECT_VERSION`.
fn check_version(format: &str) -> Result<(), ProjectProblem> {
    let Some(version) = format.strip_prefix("facefit-project/") else {
        return Err(ProjectProblem::content(format!(
            "format is {format:?}, not a facefit project ({PROJECT_FORMAT:?})"
        )));
    };
    match version.parse::<u32>() {
        Ok(v) if (1..=PROJECT_VERSION).contains(&v) => Ok(()),
        Ok(v) if v > PROJECT_VERSION => Err(ProjectProblem::content(format!(
            "written by a newer facefit (format {format:?}); this version reads up to \
             {PROJECT_FORMAT:?}: update facefit to open it"
        ))),
        _ => Err(ProjectProblem::content(format!(
            "format {format:?} has no version this facefit knows (expected {PROJECT_FORMAT:?})"
        ))),
    }
}

/// Why a project text did not parse.
#[derive(Clone, Debug, PartialEq)]
pub struct ProjectProblem {
    /// 1-based line of malformed JSON, when the problem is there.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl ProjectProblem {
    fn content(message: impl Into<String>) -> Self {
        Self {
            line: None,
            message: message.into(),
        }
    }
}

/// `path` as the project in folder `dir` records it: relative when it lies inside `dir`.
pub fn relative_to(dir: &Path, path: &Path) -> String {
    let shown = match path.strip_prefix(dir) {
        Ok(inside) if !dir.as_os_str().is_empty() => inside,
        _ => path,
    };
    shown.to_string_lossy().into_owned()
}

/// A path recorded in the project in folder `dir`, as a path to open.
pub fn resolve(dir: &Path, recorded: &str) -> PathBuf {
    let path = Path::new(recorded);
    if path.is_absolute() {
        path.to_path_buf()
    } else {
        dir.join(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_project() -> ProjectFile {
        let mut landmarks = ProjectLandmarks::default();
        landmarks.scan.insert(
            "mouth_left".into(),
            PickRecord {
                pixel: [1.5, 2.25],
                point: [0.1, -3.0e-7, 12.5],
                surface: Some(SurfaceRecord {
                    triangle: 7,
                    bary: [0.25, 0.5, 0.25],
                    route: "uv".into(),
                    candidates: 2,
                }),
            },
        );
        ProjectFile {
            format: PROJECT_FORMAT.into(),
            scan: ScanSource {
                path: Some("scan.obj".into()),
                texture: None,
                sample: None,
                units: Some("cm".into()),
            },
            generic: "/models/generic".into(),
            landmarks,
            method: Method::Refined,
            live: false,
            animation: AnimationRecord::default(),
            tuning: super::super::tuning::Tuning {
                left_eye: super::super::tuning::PartTune {
                    translate_mm: [0.5, -0.25, 1.0],
                    rotate_deg: [0.0, 3.0, 0.0],
                    scale: 1.05,
                },
                ..Default::default()
            },
        }
    }

    #[test]
    fn a_project_with_a_bad_tuning_is_refused_naming_the_part() {
        let mut project = sample_project();
        project.tuning.upper_teeth.scale = -1.0;
        let e = ProjectFile::parse(&project.to_json()).unwrap_err();
        assert!(e.message.contains("upper teeth"), "{}", e.message);
    }

    #[test]
    fn a_project_round_trips_exactly() {
        let project = sample_project();
        assert_eq!(ProjectFile::parse(&project.to_json()).unwrap(), project);
    }

    #[test]
    fn a_project_without_units_loads_as_unknown_and_writes_none() {
        let mut project = sample_project();
        project.scan.units = None;
        let text = project.to_json();
        assert!(!text.contains("units"), "{text}");
        assert_eq!(ProjectFile::parse(&text).unwrap(), project);
        // A file from before the field existed.
        let old = r#"{"format": "facefit-project/1", "scan": {"path": "scan.obj"},
            "generic": "bundled", "method": "paper"}"#;
        assert_eq!(ProjectFile::parse(old).unwrap().scan.units, None);
        let with = sample_project().to_json();
        assert!(with.contains("\"units\": \"cm\""), "{with}");
    }

    #[test]
    fn a_newer_version_is_refused_and_names_the_versions() {
        let text = sample_project()
            .to_json()
            .replace(PROJECT_FORMAT, "facefit-project/2");
        let problem = ProjectFile::parse(&text).unwrap_err();
        assert!(problem.message.contains("newer facefit"), "{problem:?}");
        assert!(problem.message.contains("facefit-project/1"));
        // A newer version is refused even when its content would not parse as this version's.
        let problem =
            ProjectFile::parse(r#"{"format": "facefit-project/7", "scan": 3}"#).unwrap_err();
        assert!(problem.message.contains("newer facefit"), "{problem:?}");
        let problem = ProjectFile::parse(r#"{"format": "facefit-rig/1"}"#).unwrap_err();
        assert!(
            problem.message.contains("not a facefit project"),
            "{problem:?}"
        );
    }

    #[test]
    fn bad_content_is_named() {
        let project = sample_project();
        let bad = |edit: &dyn Fn(&mut ProjectFile), expect: &str| {
            let mut p = project.clone();
            edit(&mut p);
            let problem = ProjectFile::parse(&p.to_json()).unwrap_err();
            assert!(
                problem.message.contains(expect),
                "{problem:?} lacks {expect:?}"
            );
        };
        bad(&|p| p.scan.path = None, "neither");
        bad(
            &|p| {
                p.scan.sample = Some(SampleScan {
                    seed: 1,
                    triangles: 10,
                })
            },
            "both",
        );
        bad(
            &|p| {
                let pick = p.landmarks.scan["mouth_left"].clone();
                p.landmarks.scan.insert("nose".into(), pick);
            },
            "nose",
        );
        bad(
            &|p| {
                p.animation.contractions.insert("zygomatic".into(), 2.0);
            },
            "zygomatic",
        );
        bad(&|p| p.animation.blend = -0.5, "blend");
        // Malformed JSON gives its line.
        let problem = ProjectFile::parse("{\n \"format\": \"facefit-project/1\",\n x").unwrap_err();
        assert_eq!(problem.line, Some(3));
    }

    #[test]
    fn paths_inside_the_project_folder_are_written_relative() {
        let dir = Path::new("/work/faces");
        assert_eq!(
            relative_to(dir, Path::new("/work/faces/a/scan.obj")),
            "a/scan.obj"
        );
        assert_eq!(
            relative_to(dir, Path::new("/other/scan.obj")),
            "/other/scan.obj"
        );
        assert_eq!(
            resolve(dir, "a/scan.obj"),
            Path::new("/work/faces/a/scan.obj")
        );
        assert_eq!(
            resolve(dir, "/other/scan.obj"),
            Path::new("/other/scan.obj")
        );
    }
}
