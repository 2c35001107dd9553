//! Outputs never replace their own inputs or someone else's files (DESIGN §4, §5).
//!
//! A folder facefit writes carries a small manifest, `facefit-output.json` (`{"format":
//! "facefit-output/1", "kind": "adapted"}`), so that a later run can tell its own earlier output, which
//! `--force` may replace, from a folder of foreign files, which nothing replaces. Adapted folders that
//! predate the manifest are recognised by their `report.json` and `rig.json`.

use std::path::{Path, PathBuf};

/// The manifest's file name inside an output folder.
pub const MANIFEST: &str = "facefit-output.json";

/// The manifest's format tag.
const FORMAT: &str = "facefit-output/1";

/// What kind of folder a command writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputKind {
    /// `facefit adapt`'s (and File > Export's) adapted model folder.
    Adapted,
    /// `facefit synth`'s synthetic scan folder.
    Synth,
    /// `facefit export --format obj`'s model folder.
    Model,
}

impl OutputKind {
    /// The name the manifest records.
    pub fn name(self) -> &'static str {
        match self {
            OutputKind::Adapted => "adapted",
            OutputKind::Synth => "synth",
            OutputKind::Model => "model",
        }
    }

    /// The manifest's text.
    pub fn manifest(self) -> String {
        format!(
            "{{\"format\": \"{FORMAT}\", \"kind\": \"{}\", \"version\": \"{}\"}}\n",
            self.name(),
            env!("CARGO_PKG_VERSION")
        )
    }
}

/// One input of a command: what it is ("the scan") and where.
#[derive(Clone, Copy, Debug)]
pub struct Input<'a> {
    pub label: &'static str,
    pub path: &'a Path,
}

impl<'a> Input<'a> {
    pub fn new(label: &'static str, path: &'a Path) -> Self {
        Input { label, path }
    }
}

/// `path` made absolute with its links resolved, as far as it exists (a file that is not there yet is
/// its resolved folder joined with its name).
fn resolved(path: &Path) -> PathBuf {
    if let Ok(p) = path.canonicalize() {
        return p;
    }
    match (path.parent(), path.file_name()) {
        (Some(parent), Some(name)) => {
            let parent = if parent.as_os_str().is_empty() {
                Path::new(".")
            } else {
                parent
            };
            resolved(parent).join(name)
        }
        _ => std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf()),
    }
}

/// Refuses an output file that is one of the inputs (or inside an input folder, such as the generic
/// model's).
pub fn check_output_file(out: &Path, inputs: &[Input<'_>]) -> Result<(), String> {
    let target = resolved(out);
    for input in inputs {
        let source = resolved(input.path);
        if target == source || (input.path.is_dir() && target.starts_with(&source)) {
            return Err(format!(
                "refusing to write {}: it is {} ({}); choose another output",
                out.display(),
                input.label,
                input.path.display()
            ));
        }
    }
    Ok(())
}

/// What an existing folder holds, as far as replacing it goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Holds {
    Nothing,
    Output(Option<OutputKind>),
    Foreign,
}

fn holds(dir: &Path) -> Holds {
    let Ok(mut entries) = std::fs::read_dir(dir) else {
        return Holds::Nothing;
    };
    if entries.next().is_none() {
        return Holds::Nothing;
    }
    if let Ok(text) = std::fs::read_to_string(dir.join(MANIFEST)) {
        let kind = serde_json::from_str::<serde_json::Value>(&text)
            .ok()
            .filter(|v| v["format"] == FORMAT)
            .map(|v| match v["kind"].as_str() {
                Some("adapted") => Some(OutputKind::Adapted),
                Some("synth") => Some(OutputKind::Synth),
                Some("model") => Some(OutputKind::Model),
                _ => None,
            });
        if let Some(kind) = kind {
            return Holds::Output(kind);
        }
    }
    // An adapted folder written before the manifest.
    let report = std::fs::read_to_string(dir.join("report.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok());
    if report.is_some_and(|r| r.get("mm_per_unit").is_some() && r.get("method").is_some())
        && dir.join("rig.json").is_file()
    {
        return Holds::Output(Some(OutputKind::Adapted));
    }
    Holds::Foreign
}

/// Refuses an output folder that holds (or is) one of the inputs, that is a file, or that is not
/// empty and not an earlier facefit output of `kind`; an earlier output is replaced only with
/// `force`.
pub fn check_output_folder(
    out: &Path,
    kind: OutputKind,
    inputs: &[Input<'_>],
    force: bool,
) -> Result<(), String> {
    let target = resolved(out);
    for input in inputs {
        let source = resolved(input.path);
        if source.starts_with(&target) || (input.path.is_dir() && target.starts_with(&source)) {
            return Err(format!(
                "refusing to write {}: it holds {} ({}); choose another output folder",
                out.display(),
                input.label,
                input.path.display()
            ));
        }
    }
    if out.is_file() {
        return Err(format!(
            "refusing to write {}: it is a file, and the output is a folder",
            out.display()
        ));
    }
    match holds(out) {
        Holds::Nothing => Ok(()),
        Holds::Output(Some(k)) if k == kind && force => Ok(()),
        Holds::Output(Some(k)) if k == kind => Err(format!(
            "refusing to write {}: it holds an earlier facefit {} output; pass --force to replace it",
            out.display(),
            kind.name()
        )),
        Holds::Output(_) => Err(format!(
            "refusing to write {}: it holds another kind of facefit output; choose another folder",
            out.display()
        )),
        Holds::Foreign => Err(format!(
            "refusing to write {}: it is not empty and not a facefit output, so files facefit did \
             not write would be lost; choose an empty or new folder (--force replaces only \
             facefit's own output)",
            out.display()
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_folder_holding_the_scan_is_refused_and_an_earlier_output_needs_force() {
        let root = tempfile::tempdir().unwrap();
        let scan = root.path().join("skin.obj");
        std::fs::write(&scan, "v 0 0 0\n").unwrap();
        let inputs = [Input::new("the scan", &scan)];
        let err = check_output_folder(root.path(), OutputKind::Adapted, &inputs, true).unwrap_err();
        assert!(err.contains("holds the scan"), "{err}");
        let err = check_output_file(&scan, &inputs).unwrap_err();
        assert!(err.contains("it is the scan"), "{err}");
        // Through another spelling of the same path.
        let dotted = root.path().join(".").join("skin.obj");
        assert!(check_output_file(&dotted, &inputs).is_err());

        let out = root.path().join("adapted");
        assert!(check_output_folder(&out, OutputKind::Adapted, &inputs, false).is_ok());
        std::fs::create_dir(&out).unwrap();
        assert!(check_output_folder(&out, OutputKind::Adapted, &inputs, false).is_ok());
        std::fs::write(out.join(MANIFEST), OutputKind::Adapted.manifest()).unwrap();
        let err = check_output_folder(&out, OutputKind::Adapted, &inputs, false).unwrap_err();
        assert!(err.contains("--force"), "{err}");
        assert!(check_output_folder(&out, OutputKind::Adapted, &inputs, true).is_ok());
        assert!(check_output_folder(&out, OutputKind::Synth, &inputs, true).is_err());

        let foreign = root.path().join("photos");
        std::fs::create_dir(&foreign).unwrap();
        std::fs::write(foreign.join("holiday.jpg"), "jpeg").unwrap();
        let err = check_output_folder(&foreign, OutputKind::Adapted, &inputs, true).unwrap_err();
        assert!(err.contains("not a facefit output"), "{err}");
    }
}
