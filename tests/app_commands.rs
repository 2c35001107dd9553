//! The editor driven through `Command`s alone, no UI: the six scan landmarks placed at the pixels of a
//! synthetic scan's `landmarks.json` give the same fit as `facefit adapt` on the same file. Needs a wgpu
//! adapter for the generic's landmark image (lavapipe will do); skipped with a notice without one unless
//! FACEFIT_REQUIRE_GPU is set.
#![cfg(feature = "gui")]

mod app_common;

use std::process::Command as Process;

use facefit::adapt::Method;
use facefit::app::command::Command;
use facefit::app::state::Side;
use facefit::app::{build_session, Editor, SessionSource};
use facefit::io::landmarks::{LandmarksFile, LANDMARK_NAMES};
use facefit::synth::{GenericCharts, SynthOptions};
use glam::Vec2;

#[test]
fn six_landmarks_placed_by_commands_fit_as_the_cli_does() {
    let Some(render_state) = app_common::render_state("app_commands") else {
        return;
    };
    let dir = tempfile::tempdir().expect("a temp dir");
    let options = SynthOptions {
        seed: 3,
        triangles: 20_000,
        ..SynthOptions::default()
    };
    let scan = facefit::synth::generate_with(&GenericCharts::of_family(), &options);
    facefit::synth::write_scan(dir.path(), &scan).expect("the scan is written");
    let landmarks_path = dir.path().join("landmarks.json");
    let landmarks = LandmarksFile::load(&landmarks_path).expect("synth writes pixel landmarks");

    // The command line on the scan and its landmarks file.
    let out = dir.path().join("cli");
    let status = Process::new(env!("CARGO_BIN_EXE_facefit"))
        .args(["--quiet", "adapt", "--scan"])
        .arg(dir.path().join("scan.obj"))
        .arg("--landmarks")
        .arg(&landmarks_path)
        .arg("--out")
        .arg(&out)
        .status()
        .expect("facefit runs");
    assert!(status.success());
    let cli = facefit::model::folder::load_model(&out).expect("the CLI's model loads");

    // The editor on the same scan, the same pixels given as commands.
    let source = SessionSource::Scan {
        scan: dir.path().join("scan.obj"),
        texture: None,
        generic: facefit::app::loader::bundled_generic(),
    };
    let session =
        build_session(&app_common::gpu_of(&render_state), &source).expect("the scan opens");
    let mut editor = Editor::new(session);
    editor
        .apply(Command::SetMethod(Method::Paper), 0.0)
        .unwrap();
    for (index, name) in LANDMARK_NAMES.iter().enumerate() {
        let [x, y] = landmarks.pixels[*name];
        let place = Command::PlaceLandmark {
            side: Side::Scan,
            index,
            pixel: Vec2::new(x, y),
            dragging: false,
            screen: None,
        };
        editor.apply(place, 0.0).expect("the pixel is on the scan");
    }
    // Live is on: the sixth landmark ran paper mode inline.
    assert!(editor.reached_muscles(), "{:?}", editor.notices());
    let fitted = editor.adapted_model().expect("a fitted model");

    let iod = scan.truth.iod().expect("the truth has an IOD");
    let (a, b) = (&fitted.skin.positions, &cli.skin.positions);
    assert_eq!(a.len(), b.len());
    let worst = a
        .iter()
        .zip(b)
        .map(|(p, q)| p.distance(*q))
        .fold(0.0f32, f32::max);
    assert!(
        worst < 1e-4 * iod,
        "the editor's fit departs from the CLI's by {worst} (IOD {iod})"
    );
}
