//! Other tools' landmark files: the same six points as `facefit-landmarks/1`, as MeshLab PickPoints
//! (`.pp`) and as CSV, converted by `facefit landmarks convert`, give bit-identical fits; CSV pixels
//! lie on the scan's texture.

use std::path::Path;
use std::process::{Command, Output};

use facefit::io::landmarks::{LandmarksFile, LANDMARKS_FORMAT, LANDMARK_NAMES};

fn facefit(args: &[&str], paths: &[&Path]) -> Output {
    let run = Command::new(env!("CARGO_BIN_EXE_facefit"))
        .arg("--quiet")
        .args(args)
        .args(paths)
        .env_remove("FACEFIT_MAX_TRIANGLES")
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    run
}

fn adapt(scan: &Path, landmarks: &Path, out: &Path) -> Vec<u8> {
    facefit(
        &["adapt", "--texture-size", "64"],
        &[
            Path::new("--scan"),
            scan,
            Path::new("--landmarks"),
            landmarks,
            Path::new("--out"),
            out,
        ],
    );
    std::fs::read(out.join("skin.obj")).unwrap()
}

#[test]
fn the_same_points_as_json_pick_points_and_csv_fit_bit_for_bit() {
    let root = tempfile::tempdir().unwrap();
    let synth = root.path().join("synth");
    facefit(
        &["synth", "--seed", "2", "--triangles", "15000", "--out"],
        &[&synth],
    );
    let scan = synth.join("scan.obj");
    let truth: serde_json::Value =
        serde_json::from_slice(&std::fs::read(synth.join("truth.json")).unwrap()).unwrap();
    let mut file = LandmarksFile {
        format: LANDMARKS_FORMAT.into(),
        ..Default::default()
    };
    for name in LANDMARK_NAMES {
        let p = &truth["landmarks3d"][name];
        let p = [0, 1, 2].map(|k| p[k].as_f64().unwrap() as f32);
        file.points3d.insert(name.into(), p);
    }
    let json = root.path().join("six.json");
    std::fs::write(&json, file.to_json()).unwrap();
    let pp = root.path().join("six.pp");
    let csv = root.path().join("six.csv");
    facefit(&["landmarks", "convert"], &[&json, &pp]);
    facefit(&["landmarks", "convert"], &[&pp, &csv]);
    assert_eq!(LandmarksFile::load(&pp).unwrap(), file);
    assert_eq!(LandmarksFile::load(&csv).unwrap(), file);
    let from_json = adapt(&scan, &json, &root.path().join("a-json"));
    assert_eq!(adapt(&scan, &pp, &root.path().join("a-pp")), from_json);
    assert_eq!(adapt(&scan, &csv, &root.path().join("a-csv")), from_json);

    // Pixels as CSV (name,u,v) are on the scan's texture: the same fit as synth's own pixel file.
    let own = LandmarksFile::load(&synth.join("landmarks.json")).unwrap();
    let pixels_csv = root.path().join("pixels.csv");
    facefit(
        &["landmarks", "convert"],
        &[&synth.join("landmarks.json"), &pixels_csv],
    );
    let back = LandmarksFile::load(&pixels_csv).unwrap();
    assert_eq!(back.pixels, own.pixels);
    assert_eq!(
        adapt(&scan, &pixels_csv, &root.path().join("a-pixels-csv")),
        adapt(
            &scan,
            &synth.join("landmarks.json"),
            &root.path().join("a-pixels")
        )
    );
}
