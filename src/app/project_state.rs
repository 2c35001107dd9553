//! The project's state beside the document: its file, what was last saved, autosave and recovery, the
//! close prompt; and the conversions between the editor's edits and the project file.

use std::path::{Path, PathBuf};

use glam::Vec2;

use super::session::ScanOrigin;
use super::state::AnimControls;
use super::state::{LandmarkSet, Landmarks, Pick, Side};
use super::undo::EditState;
use crate::adapt::landmarks::Located;
use crate::io::landmarks::LANDMARK_NAMES;
use crate::io::project::{
    resolve, AnimationRecord, PickRecord, ProjectFile, SampleScan, PROJECT_EXTENSION,
};
use crate::sim::expression::EXPRESSION_NAMES;
use crate::sim::script::Script;

/// Seconds between autosaves while there are unsaved changes.
pub const AUTOSAVE_SECONDS: f64 = 60.0;

/// What a project restores and dirtiness compares: the edits and where the two sides come from.
#[derive(Clone, Debug, PartialEq)]
pub struct Baseline {
    pub(super) edits: EditState,
    pub(super) scan: Option<ScanOrigin>,
    pub(super) generic: Option<PathBuf>,
}

/// The project, autosave and close state of an editor.
#[derive(Debug)]
pub struct ProjectState {
    /// The project file, once saved or opened.
    pub path: Option<PathBuf>,
    /// What was last saved or opened (`None`: never matches, as after a restore from recovery).
    pub(super) saved: Option<Baseline>,
    /// The folder of the untitled recovery file.
    pub(super) data_dir: PathBuf,
    /// Input time of the last autosave check.
    pub(super) last_autosave: f64,
    /// What the last recovery file holds, so an unchanged state is not written again.
    pub(super) autosaved: Option<Baseline>,
    /// A recovery file to offer at start.
    pub(super) offer: Option<PathBuf>,
    /// The close-with-unsaved-changes modal is open.
    pub(super) close_dialog: bool,
    /// The next close request may go through.
    pub(super) close_allowed: bool,
    /// Close the window once the Save As that the close modal started has succeeded.
    pub(super) close_after_save: bool,
    /// That Save As succeeded: the window closes at the end of the frame.
    pub(super) close_pending: bool,
    /// The title last sent to the window.
    pub(super) title_sent: String,
}

impl Default for ProjectState {
    fn default() -> Self {
        Self {
            path: None,
            saved: None,
            data_dir: default_data_dir(),
            last_autosave: 0.0,
            autosaved: None,
            offer: None,
            close_dialog: false,
            close_allowed: false,
            close_after_save: false,
            close_pending: false,
            title_sent: String::new(),
        }
    }
}

/// The platform's folder for facefit's own files (see the module doc).
pub fn default_data_dir() -> PathBuf {
    let env = |key: &str| {
        std::env::var_os(key)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    let base = if cfg!(windows) {
        env("LOCALAPPDATA")
    } else if cfg!(target_os = "macos") {
        env("HOME").map(|h| h.join("Library/Application Support"))
    } else {
        env("XDG_DATA_HOME").or_else(|| env("HOME").map(|h| h.join(".local/share")))
    };
    base.unwrap_or_else(std::env::temp_dir).join("facefit")
}

/// The recovery file of the project at `project` (beside it), or of an untitled session (in `data_dir`).
pub fn recovery_path(project: Option<&Path>, data_dir: &Path) -> PathBuf {
    match project {
        Some(p) => {
            let name = p
                .file_name()
                .map_or_else(|| "project".into(), |n| n.to_string_lossy().into_owned());
            p.with_file_name(format!("{name}.recovery"))
        }
        None => data_dir.join(format!("untitled.{PROJECT_EXTENSION}.recovery")),
    }
}

/// True when the autosave of `last` seconds ago is due again at `now`.
pub fn autosave_due(last: f64, now: f64) -> bool {
    now - last >= AUTOSAVE_SECONDS
}

/// The Animate panel's values as a project records them, on a rig with the muscles `names`.
pub(super) fn animation_record(
    a: &AnimControls,
    names: &[String],
) -> Result<AnimationRecord, String> {
    if a.contractions.len() > names.len() {
        return Err(format!(
            "the Animate panel has {} muscle values but the generic's rig {} muscles",
            a.contractions.len(),
            names.len()
        ));
    }
    Ok(AnimationRecord {
        contractions: names
            .iter()
            .cloned()
            .zip(a.contractions.iter().copied())
            .collect(),
        jaw_deg: a.jaw_deg,
        eyelids: a.eyelids,
        eyelids_each: a.eyelids_each,
        mirror: a.mirror,
        current: expression_name(a.current)?,
        target: expression_name(a.target)?,
        blend: a.blend,
        script: a.script.as_ref().map(Script::to_value),
    })
}

/// The Animate panel's values from a project's record, on a rig with the muscles `names`.
pub(super) fn anim_controls_of(
    a: &AnimationRecord,
    names: &[String],
) -> Result<AnimControls, String> {
    if let Some(unknown) = a.contractions.keys().find(|k| !names.contains(k)) {
        return Err(format!(
            "animation.contractions: the generic's rig has no muscle {unknown:?}"
        ));
    }
    // Never touched stays empty (the panel fills it from the rig when it first shows).
    let contractions = if a.contractions.is_empty() {
        Vec::new()
    } else {
        names
            .iter()
            .map(|n| a.contractions.get(n).copied().unwrap_or(0.0))
            .collect()
    };
    let expression = |key: &str, name: &str| {
        EXPRESSION_NAMES
            .iter()
            .position(|e| *e == name)
            .ok_or_else(|| {
                format!(
                    "animation.{key}: unknown expression {name:?}; the expressions are {}",
                    EXPRESSION_NAMES.join(", ")
                )
            })
    };
    Ok(AnimControls {
        contractions,
        jaw_deg: a.jaw_deg,
        eyelids: a.eyelids,
        eyelids_each: a.eyelids_each,
        mirror: a.mirror,
        current: expression("current", &a.current)?,
        target: expression("target", &a.target)?,
        blend: a.blend,
        script: a
            .script
            .clone()
            .map(|v| Script::from_value(v, "animation.script"))
            .transpose()
            .map_err(|e| e.to_string())?,
    })
}

/// Puts a recorded landmark (side, index, record) back on its mesh.
pub(super) type Relocate<'a> = &'a dyn Fn(Side, usize, &PickRecord) -> Result<Located, String>;

/// The edits a project records, on a session whose generic rig has the muscles `names`; each recorded
/// landmark is put back on its mesh by `relocate`.
pub(super) fn edit_state_of(
    project: &ProjectFile,
    names: &[String],
    relocate: Relocate<'_>,
) -> Result<EditState, String> {
    let set = |side: Side,
               records: &std::collections::BTreeMap<String, PickRecord>|
     -> Result<LandmarkSet, String> {
        let mut set = LandmarkSet::default();
        for (index, (slot, name)) in set.picks.iter_mut().zip(LANDMARK_NAMES).enumerate() {
            if let Some(r) = records.get(name) {
                let located = relocate(side, index, r)?;
                *slot = Some(Pick {
                    pixel: Vec2::from_array(r.pixel),
                    located,
                });
            }
        }
        Ok(set)
    };
    Ok(EditState {
        landmarks: Landmarks {
            generic: set(Side::Generic, &project.landmarks.generic)?,
            scan: set(Side::Scan, &project.landmarks.scan)?,
        },
        method: project.method,
        live: project.live,
        anim: anim_controls_of(&project.animation, names)?,
        tuning: project.tuning,
        units: match project.scan.units.as_deref() {
            Some(u) if crate::adapt::report::mm_per_named_unit(u).is_none() => {
                return Err(format!(
                    "scan.units is {u:?}; facefit knows mm, cm, m and in (remove it for unknown)"
                ))
            }
            units => units.map(str::to_owned),
        },
    })
}

/// The name of expression `index`.
pub(super) fn expression_name(index: usize) -> Result<String, String> {
    EXPRESSION_NAMES
        .get(index)
        .map(|n| (*n).to_owned())
        .ok_or_else(|| format!("there is no expression {index}"))
}

/// `path` with the `.facefit` extension when it has none.
pub(super) fn with_project_extension(path: &Path) -> PathBuf {
    if path.extension().is_some() {
        path.to_path_buf()
    } else {
        path.with_extension(PROJECT_EXTENSION)
    }
}

/// The session a project names, resolved against the folder `dir` of its file.
pub fn project_source(project: &ProjectFile, dir: &Path) -> super::SessionSource {
    let generic = if project.generic == crate::model::bundled::BUNDLED {
        crate::model::bundled::bundled_dir()
    } else {
        resolve(dir, &project.generic)
    };
    match (&project.scan.path, project.scan.sample) {
        (Some(scan), _) => super::SessionSource::Scan {
            scan: resolve(dir, scan),
            texture: project.scan.texture.as_deref().map(|t| resolve(dir, t)),
            generic,
        },
        (None, sample) => {
            let sample = sample.unwrap_or(SampleScan {
                seed: super::loader::SAMPLE_SEED,
                triangles: super::loader::SAMPLE_TRIANGLES,
            });
            super::SessionSource::Sample {
                generic,
                seed: sample.seed,
                triangles: sample.triangles,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::expression::Expression;
    use crate::sim::script::Keyframe;

    #[test]
    fn recovery_files_sit_beside_the_project_or_in_the_data_folder() {
        let data = Path::new("/data/facefit");
        assert_eq!(
            recovery_path(Some(Path::new("/faces/anna.facefit")), data),
            Path::new("/faces/anna.facefit.recovery")
        );
        assert_eq!(
            recovery_path(None, data),
            Path::new("/data/facefit/untitled.facefit.recovery")
        );
    }

    #[test]
    fn animation_controls_round_trip_by_muscle_name() {
        let names: Vec<String> = ["a_left", "a_right", "b"].map(String::from).to_vec();
        let anim = AnimControls {
            contractions: vec![0.25, 0.0, 1.0],
            jaw_deg: 7.5,
            eyelids: -0.25,
            eyelids_each: [0.0, 0.5],
            mirror: false,
            current: 2,
            target: 5,
            blend: 0.375,
            script: Some(Script {
                fps: 24.0,
                keyframes: vec![
                    Keyframe {
                        time: 0.0,
                        expression: Expression::default(),
                    },
                    Keyframe {
                        time: 1.5,
                        expression: Expression {
                            muscles: [("a_left".to_string(), 0.5)].into_iter().collect(),
                            jaw_deg: 4.0,
                            eyelids: 0.25,
                        },
                    },
                ],
            }),
        };
        let record = animation_record(&anim, &names).unwrap();
        assert_eq!(record.contractions["b"], 1.0);
        assert_eq!(record.current, EXPRESSION_NAMES[2]);
        assert_eq!(anim_controls_of(&record, &names).unwrap(), anim);
        // Untouched sliders stay untouched.
        let untouched = AnimControls::default();
        let record = animation_record(&untouched, &names).unwrap();
        assert!(record.contractions.is_empty());
        assert_eq!(anim_controls_of(&record, &names).unwrap(), untouched);
        // A muscle the rig does not have is named.
        let mut record = animation_record(&anim, &names).unwrap();
        record.contractions.insert("zygomatic".into(), 0.5);
        let err = anim_controls_of(&record, &names).unwrap_err();
        assert!(err.contains("zygomatic"), "{err}");
        record.contractions.remove("zygomatic");
        record.target = "boredom".into();
        assert!(anim_controls_of(&record, &names)
            .unwrap_err()
            .contains("boredom"));
    }

    #[test]
    fn autosave_waits_a_minute() {
        assert!(!autosave_due(0.0, 59.9));
        assert!(autosave_due(0.0, 60.0));
        assert!(autosave_due(100.0, 170.0));
    }

    #[test]
    fn a_project_without_an_extension_gets_one() {
        assert_eq!(
            with_project_extension(Path::new("/a/anna")),
            Path::new("/a/anna.facefit")
        );
        assert_eq!(
            with_project_extension(Path::new("/a/anna.json")),
            Path::new("/a/anna.json")
        );
    }
}
