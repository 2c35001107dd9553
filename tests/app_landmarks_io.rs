//! File > Export landmarks and File > Import landmarks in the editor: the scan's six written as
//! `facefit-landmarks/1`, MeshLab PickPoints and CSV, and read back into a fresh session at the same
//! points. Needs a wgpu adapter (lavapipe will do); skipped with a notice without one unless
//! FACEFIT_REQUIRE_GPU is set.
#![cfg(feature = "gui")]

mod app_common;

use facefit::app::prompts::OpenKind;
use facefit::app::{build_session, Editor, SessionSource};

#[test]
fn the_scans_landmarks_export_and_import_as_json_pick_points_and_csv() {
    let Some(render_state) = app_common::render_state("app_landmarks_io") else {
        return;
    };
    let gpu = app_common::gpu_of(&render_state);
    let sample =
        || Editor::new(build_session(&gpu, &SessionSource::sample()).expect("the sample opens"));
    let mut editor = sample();
    editor.place_sample_truth(0.0);
    let placed = editor.landmarks().scan;
    assert_eq!(placed.placed(), 6);
    let dir = tempfile::tempdir().unwrap();
    for name in ["six.json", "six.pp", "six.csv"] {
        let path = dir.path().join(name);
        editor.export_landmarks(&path).unwrap();
        let mut fresh = sample();
        assert_eq!(fresh.landmarks().scan.placed(), 0);
        fresh.open_file(OpenKind::Landmarks, &path, 0.0);
        for (a, b) in placed.picks.iter().zip(fresh.landmarks().scan.picks.iter()) {
            let (a, b) = (a.unwrap(), b.expect("imported"));
            assert!(
                a.point().distance(b.point()) < 1e-4,
                "{name}: {a:?} vs {b:?}"
            );
        }
    }
    // A file that is not one of the three, or is broken, changes nothing and says so.
    let broken = dir.path().join("broken.pp");
    std::fs::write(&broken, "<PickedPoints><point x=\"1\"/></PickedPoints>").unwrap();
    let mut fresh = sample();
    fresh.open_file(OpenKind::Landmarks, &broken, 0.0);
    assert_eq!(fresh.landmarks().scan.placed(), 0);
    assert!(
        fresh.notices().iter().any(|n| n.text.contains("broken.pp")),
        "{:?}",
        fresh.notices()
    );
}
