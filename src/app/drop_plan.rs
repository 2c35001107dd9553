//! Files dropped on the window: what each one opens as, and the order they open in (project, generic,
//! scan with an image beside it as its texture, reflectance, landmarks, animation script), whatever the
//! order they were dropped in.

use std::path::{Path, PathBuf};

use super::prompts::OpenKind;
use crate::io::image::IMAGE_EXTENSIONS;
use crate::io::landmarks::LANDMARKS_FORMAT;
use crate::io::mesh::MESH_EXTENSIONS;
use crate::sim::script::SCRIPT_FORMAT;

/// One dropped file waiting to open.
#[derive(Clone, Debug, PartialEq)]
pub struct DroppedOpen {
    /// What it opens as.
    pub kind: OpenKind,
    /// The file (or folder).
    pub path: PathBuf,
    /// A scan's texture, dropped with it.
    pub texture: Option<PathBuf>,
}

/// What `path` opens as when dropped, from its extension (and, for `.json`, its `format` key), or
/// why it cannot open.
pub fn dropped_kind(path: &Path) -> Result<OpenKind, String> {
    if path.is_dir() {
        return if path.join("rig.json").is_file() {
            Ok(OpenKind::Generic)
        } else {
            Err(format!(
                "{}: a folder opens only as a generic model (one with rig.json)",
                path.display()
            ))
        };
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    match ext.as_str() {
        "facefit" => Ok(OpenKind::Project),
        "pp" | "csv" => Ok(OpenKind::Landmarks),
        "json" => json_kind(path),
        e if MESH_EXTENSIONS.contains(&e) => Ok(OpenKind::Scan),
        e if IMAGE_EXTENSIONS.contains(&e) => Ok(OpenKind::Reflectance),
        _ => Err(format!(
            "{}: facefit opens scans ({}), images ({}), .facefit projects and landmarks \
             (.json, .pp, .csv)",
            path.display(),
            MESH_EXTENSIONS.join(", "),
            IMAGE_EXTENSIONS.join(", ")
        )),
    }
}

/// A `.json` file is landmarks or an animation script, by its `format` key.
pub(super) fn json_kind(path: &Path) -> Result<OpenKind, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let format = serde_json::from_str::<serde_json::Value>(&text)
        .ok()
        .and_then(|v| v.get("format").and_then(|f| f.as_str()).map(str::to_owned));
    match format.as_deref() {
        Some(LANDMARKS_FORMAT) => Ok(OpenKind::Landmarks),
        Some(SCRIPT_FORMAT) => Ok(OpenKind::AnimationScript),
        _ => Err(format!(
            "{}: a JSON file opens as facefit-landmarks/1 or facefit-animation/1, and this one \
             has neither format",
            path.display()
        )),
    }
}

/// The order dropped files open in: what the others are placed on first.
pub(super) fn open_rank(kind: OpenKind) -> u8 {
    match kind {
        OpenKind::Project => 0,
        OpenKind::Generic => 1,
        OpenKind::Scan => 2,
        OpenKind::Reflectance => 3,
        OpenKind::Landmarks => 4,
        OpenKind::AnimationScript => 5,
    }
}

/// The dropped `paths` as opens, in order (an image dropped with a scan becomes its texture), and
/// the lines for those that cannot open.
pub fn plan_drop(paths: &[PathBuf]) -> (Vec<DroppedOpen>, Vec<String>) {
    let mut opens = Vec::new();
    let mut refused = Vec::new();
    for path in paths {
        match dropped_kind(path) {
            Ok(kind) => opens.push(DroppedOpen {
                kind,
                path: path.clone(),
                texture: None,
            }),
            Err(message) => refused.push(message),
        }
    }
    let scans = opens.iter().filter(|o| o.kind == OpenKind::Scan).count();
    let images = opens
        .iter()
        .filter(|o| o.kind == OpenKind::Reflectance)
        .count();
    if scans == 1 && images == 1 {
        let image = opens
            .iter()
            .position(|o| o.kind == OpenKind::Reflectance)
            .map(|i| opens.remove(i).path);
        if let Some(scan) = opens.iter_mut().find(|o| o.kind == OpenKind::Scan) {
            scan.texture = image;
        }
    }
    opens.sort_by_key(|o| open_rank(o.kind));
    (opens, refused)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scan_dropped_with_an_image_and_landmarks_opens_first_with_the_image_as_texture() {
        let dir = tempfile::tempdir().unwrap();
        let landmarks = dir.path().join("six.json");
        std::fs::write(&landmarks, r#"{"format": "facefit-landmarks/1"}"#).unwrap();
        let paths = [
            landmarks.clone(),
            dir.path().join("albedo.PNG"),
            dir.path().join("head.obj"),
            dir.path().join("notes.txt"),
        ];
        let (opens, refused) = plan_drop(&paths);
        assert_eq!(opens.len(), 2, "{opens:?}");
        assert_eq!(opens[0].kind, OpenKind::Scan);
        assert_eq!(opens[0].texture.as_deref(), Some(paths[1].as_path()));
        assert_eq!(opens[1].kind, OpenKind::Landmarks);
        assert_eq!(refused.len(), 1);
        assert!(refused[0].contains("notes.txt"), "{}", refused[0]);
    }

    #[test]
    fn a_json_of_another_format_is_refused_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let other = dir.path().join("report.json");
        std::fs::write(&other, r#"{"format": "facefit-report/1"}"#).unwrap();
        let message = dropped_kind(&other).unwrap_err();
        assert!(message.contains("report.json"), "{message}");
        let script = dir.path().join("smile.json");
        std::fs::write(&script, r#"{"format": "facefit-animation/1", "keys": []}"#).unwrap();
        assert_eq!(dropped_kind(&script), Ok(OpenKind::AnimationScript));
        assert!(dropped_kind(dir.path()).is_err());
    }
}
