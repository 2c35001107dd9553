//! File > Recent files kept across runs: `recent.json` in facefit's data folder, read when the window
//! opens and rewritten (atomically) after each change. Headless sessions and tests keep theirs in
//! memory unless they ask for a file.

use std::path::{Path, PathBuf};

use super::editor::Editor;
use super::prompts::OpenKind;

/// The file's name inside the data folder.
const RECENT_FILE: &str = "recent.json";

fn key(kind: OpenKind) -> &'static str {
    match kind {
        OpenKind::Project => "project",
        OpenKind::Scan => "scan",
        OpenKind::Reflectance => "reflectance",
        OpenKind::Generic => "generic",
        OpenKind::AnimationScript => "animation",
        OpenKind::Landmarks => "landmarks",
    }
}

fn kind_of(key_text: &str) -> Option<OpenKind> {
    OpenKind::ALL.into_iter().find(|k| key(*k) == key_text)
}

/// The entries of `path`; none where it is missing or unreadable (a damaged list is not worth an
/// error at start).
fn load(path: &Path) -> Vec<(OpenKind, PathBuf)> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Vec::new();
    };
    let Ok(entries) = serde_json::from_str::<Vec<(String, PathBuf)>>(&text) else {
        log::warn!(
            "{}: not a recent-files list; starting a new one",
            path.display()
        );
        return Vec::new();
    };
    entries
        .into_iter()
        .filter_map(|(k, p)| Some((kind_of(&k)?, p)))
        .collect()
}

impl Editor {
    /// Keeps Recent files in `dir` from now on, starting with the list saved there.
    pub fn persist_recent_in(&mut self, dir: &Path) {
        let path = dir.join(RECENT_FILE);
        self.recent = load(&path);
        self.recent_file = Some(path);
    }

    /// Writes Recent files where `persist_recent_in` said; a failure is logged, not shown.
    pub(super) fn save_recent(&self) {
        let Some(path) = &self.recent_file else {
            return;
        };
        let entries: Vec<(&str, &Path)> = self
            .recent
            .iter()
            .map(|(k, p)| (key(*k), p.as_path()))
            .collect();
        let written = serde_json::to_string_pretty(&entries)
            .map_err(std::io::Error::other)
            .and_then(|text| {
                if let Some(dir) = path.parent() {
                    std::fs::create_dir_all(dir)?;
                }
                crate::io::atomic::write_atomic_bytes(path, text.as_bytes())
            });
        if let Err(e) = written {
            log::warn!("cannot save the recent files to {}: {e}", path.display());
        }
    }
}
