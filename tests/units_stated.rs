//! `facefit adapt --units`: a unit the user states is recorded exactly (not estimated from the IOD) and
//! every export uses it: the glTF of a millimetre scan measures its adapted skin ÷ 1000 in metres.

use std::path::Path;
use std::process::Command;

use facefit::adapt::report::Report;
use glam::Vec3;

fn facefit(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_facefit"))
        .args(args)
        .arg("--quiet")
        .output()
        .unwrap()
}

fn ok(args: &[&str], paths: &[&Path]) {
    let mut all: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_ref()).collect();
    all.extend(paths.iter().map(|p| p.as_os_str()));
    let out = facefit(&all);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn report(dir: &Path) -> Report {
    serde_json::from_slice(&std::fs::read(dir.join("report.json")).unwrap()).unwrap()
}

fn adapt(scan: &Path, out: &Path, units: Option<&str>) {
    let mut args = vec!["adapt", "--texture-size", "256"];
    if let Some(u) = units {
        args.extend(["--units", u]);
    }
    let mut all: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_ref()).collect();
    let (s, l) = (scan.join("scan.obj"), scan.join("landmarks.json"));
    all.extend([
        "--scan".as_ref(),
        s.as_os_str(),
        "--landmarks".as_ref(),
        l.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    let run = facefit(&all);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
}

#[test]
fn a_stated_millimetre_unit_is_exact_in_the_report_and_the_gltf() {
    let dir = tempfile::tempdir().unwrap();
    let scan = dir.path().join("scan");
    ok(
        &["synth", "--seed", "3", "--triangles", "15000", "--out"],
        &[&scan],
    );

    let guessed = dir.path().join("guessed");
    adapt(&scan, &guessed, None);
    let r = report(&guessed);
    assert!(r.mm_per_unit_estimated, "no unit given: estimated");
    assert_eq!(r.units, "unknown");
    assert!(
        (r.mm_per_unit - 1.0).abs() > 1e-3,
        "the estimate is not exact: {}",
        r.mm_per_unit
    );

    let stated = dir.path().join("stated");
    adapt(&scan, &stated, Some("mm"));
    let r = report(&stated);
    assert!(!r.mm_per_unit_estimated);
    assert_eq!((r.units.as_str(), r.mm_per_unit), ("mm", 1.0));
    let model = facefit::model::load_model(&stated).unwrap();
    assert_eq!(
        (model.rig.units.as_str(), model.rig.mm_per_unit),
        ("mm", 1.0)
    );

    let glb = dir.path().join("face.glb");
    let out = facefit(&[
        "export".as_ref(),
        "--model".as_ref(),
        stated.as_os_str(),
        "--out".as_ref(),
        glb.as_os_str(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let loaded = facefit::io::load_mesh(&glb).unwrap();
    let skin_m: Vec<Vec3> = model.skin.positions.iter().map(|p| *p / 1000.0).collect();
    let all = &loaded.mesh.positions;
    let found = (0..=all.len() - skin_m.len()).any(|at| {
        all[at..at + skin_m.len()]
            .iter()
            .zip(&skin_m)
            .all(|(a, b)| a.distance(*b) < 1e-7)
    });
    assert!(found, "the glTF holds the adapted skin ÷ 1000, in metres");
}

#[test]
fn a_unit_that_is_not_one_of_the_four_is_refused_with_one_line() {
    let out = facefit(&[
        "adapt".as_ref(),
        "--units".as_ref(),
        "furlong".as_ref(),
        "--scan".as_ref(),
        "a.obj".as_ref(),
        "--landmarks".as_ref(),
        "l.json".as_ref(),
        "--out".as_ref(),
        "o".as_ref(),
    ]);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("furlong") && stderr.contains("mm"),
        "{stderr}"
    );
}
