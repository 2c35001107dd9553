//! Inputs are never written over, nor folders of other files: `facefit adapt --out` at the scan's own
//! folder or at a folder of foreign files exits non-zero with one line and leaves every file
//! byte-identical; an earlier output is replaced only with `--force`; the file commands refuse to
//! write over their inputs.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn facefit(args: &[&str], paths: &[&Path]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_facefit"))
        .arg("--quiet")
        .args(args)
        .args(paths)
        .env_remove("FACEFIT_MAX_TRIANGLES")
        .output()
        .unwrap()
}

/// Every file under `dir` with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut files = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                files.insert(p.clone(), std::fs::read(&p).unwrap());
            }
        }
    }
    files
}

fn refused(run: &Output, says: &str) {
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success(), "it ran: {stderr}");
    assert!(stderr.contains(says), "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "one line: {stderr}");
}

#[test]
fn adapt_never_writes_over_its_scan_or_foreign_files_and_replaces_its_own_output_with_force() {
    let root = tempfile::tempdir().unwrap();
    let scan_dir = root.path().join("person");
    assert!(facefit(
        &["synth", "--seed", "2", "--triangles", "15000", "--out"],
        &[&scan_dir]
    )
    .status
    .success());
    // The scan named skin.obj, as an adapted folder's own skin is.
    std::fs::rename(scan_dir.join("scan.obj"), scan_dir.join("skin.obj")).unwrap();
    let scan = scan_dir.join("skin.obj");
    let landmarks = scan_dir.join("landmarks.json");
    let adapt = |out: &Path, force: bool| {
        let mut args = vec!["adapt", "--texture-size", "256"];
        if force {
            args.push("--force");
        }
        let mut paths: Vec<&Path> = vec![Path::new("--scan"), &scan];
        paths.extend([
            Path::new("--landmarks"),
            &landmarks,
            Path::new("--out"),
            out,
        ]);
        facefit(&args, &paths)
    };
    let before = snapshot(root.path());
    refused(&adapt(&scan_dir, false), "holds the scan");
    refused(&adapt(&scan_dir, true), "holds the scan");
    assert_eq!(snapshot(root.path()), before, "nothing changed");

    let foreign = root.path().join("photos");
    std::fs::create_dir(&foreign).unwrap();
    std::fs::write(foreign.join("holiday.jpg"), b"not really a jpeg").unwrap();
    let before = snapshot(root.path());
    refused(&adapt(&foreign, false), "not a facefit output");
    refused(&adapt(&foreign, true), "not a facefit output");
    assert_eq!(snapshot(root.path()), before, "nothing changed");

    let out = root.path().join("adapted");
    let first = adapt(&out, false);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    assert!(out.join("facefit-output.json").is_file());
    let written = snapshot(&out);
    refused(&adapt(&out, false), "--force");
    assert_eq!(snapshot(&out), written);
    let again = adapt(&out, true);
    assert!(
        again.status.success(),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    assert_eq!(snapshot(&out).len(), written.len());
    // With --json the report is on stdout, as written into the folder.
    let printed = facefit(
        &["adapt", "--texture-size", "256", "--force", "--json"],
        &[
            Path::new("--scan"),
            &scan,
            Path::new("--landmarks"),
            &landmarks,
            Path::new("--out"),
            &out,
        ],
    );
    assert!(printed.status.success());
    let printed: serde_json::Value = serde_json::from_slice(&printed.stdout).unwrap();
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(printed["mm_per_unit"], report["mm_per_unit"]);
    assert_eq!(printed["skin_vertices"], report["skin_vertices"]);
    // No staging or old folder is left beside it.
    let names: Vec<String> = std::fs::read_dir(root.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.starts_with('.')), "{names:?}");

    // The file commands refuse their inputs as outputs.
    let skin = out.join("skin.obj");
    let skin_bytes = std::fs::read(&skin).unwrap();
    refused(
        &facefit(
            &["animate", "--expression", "happiness"],
            &[Path::new("--model"), &out, Path::new("--out"), &skin],
        ),
        "it is the model",
    );
    refused(
        &facefit(
            &["render", "--view", "front"],
            &[Path::new("--scan"), &scan, Path::new("--out"), &scan],
        ),
        "it is the scan",
    );
    assert_eq!(std::fs::read(&skin).unwrap(), skin_bytes);
}
