//! The editor on the real sample (a synthetic scan of seed 1 and the bundled generic), driven like a user
//! with `egui_kittest`: clicks at the six true landmark pixels of the scan's reflectance image fill the
//! landmark table, recover the scan's 3D landmarks to within 0.002 x IOD, and (Live, paper mode) run the
//! pipeline to the muscles stage. Needs a wgpu adapter (lavapipe will do) for the generic's landmark
//! image; skipped with a notice without one unless FACEFIT_REQUIRE_GPU is set.
#![cfg(feature = "gui")]

mod app_common;

use app_common::click;
use egui_kittest::kittest::Queryable as _;
use egui_kittest::{Harness, SnapshotOptions};
use facefit::app::state::{Side, StageMark};
use facefit::app::{build_session, Editor, SessionSource};
use facefit::io::landmarks::LANDMARK_NAMES;
use facefit::render::gpu_available_or_skip;

/// Lavapipe renders the same state to the same pixels, run after run and machine to machine (CI runs
/// a fresh identical one): a per-pixel tolerance far below kittest's default 0.6, and no pixel over it.
fn tight_snapshot() -> SnapshotOptions {
    SnapshotOptions::new().threshold(0.1).max_failed_pixels(0)
}

#[test]
fn clicks_at_the_true_pixels_recover_the_sample_landmarks_and_reach_the_muscles_stage() {
    let Some(gpu) = gpu_available_or_skip("app_sample").expect("FACEFIT_REQUIRE_GPU is set") else {
        return;
    };
    let session = build_session(&gpu, &SessionSource::sample()).expect("the sample opens");
    let truth = session.truth.expect("the sample has ground truth");
    assert!(truth.iod > 0.0);
    let mut harness = Harness::builder()
        .with_size([1440.0, 900.0])
        .build_ui_state(
            |ui, editor: &mut Editor| editor.ui(ui),
            Editor::new(session),
        );
    harness.run_steps(3);
    assert_eq!(
        harness.state().landmarks().generic.placed(),
        6,
        "the generic's six come preset from the rig: {:?}",
        harness.state().notices()
    );
    harness.get_by_label_contains("Next: right eye outer");
    let mut worst = 0.0f32;
    for (i, pixel) in truth.pixels.iter().enumerate() {
        let pos = harness
            .state()
            .pane_screen_pos(Side::Scan, *pixel)
            .expect("the scan pane was drawn");
        click(&mut harness, pos);
        let pick = harness.state().landmarks().scan.picks[i].unwrap_or_else(|| {
            panic!(
                "the click placed {}: {:?}",
                LANDMARK_NAMES[i],
                harness.state().notices().last()
            )
        });
        let error = pick.point().distance(truth.points[i]);
        worst = worst.max(error / truth.iod);
        assert!(
            error <= 0.002 * truth.iod,
            "{}: recovered {:?}, truth {:?}: {error} > 0.002 x IOD ({})",
            LANDMARK_NAMES[i],
            pick.point(),
            truth.points[i],
            0.002 * truth.iod
        );
    }
    eprintln!("worst landmark error: {worst:.2e} x IOD");
    harness.get_by_label_contains("Landmarks 6/6 + 6/6");
    harness.get_by_label_contains("All twelve landmarks placed");
    // Live is on in paper mode: the twelfth click ran every stage.
    let marks = harness.state().marks().clone();
    assert!(
        marks[1..]
            .iter()
            .all(|m| matches!(m, StageMark::Done { .. })),
        "marks: {marks:?}; notices: {:?}",
        harness.state().notices()
    );
    // The committed picture of the Landmarks view with all twelve placed (the loupe sits under the
    // last click). Wall-clock figures print as dashes so the pixels repeat exactly; after a deliberate
    // UI change, regenerate with `UPDATE_SNAPSHOTS=1 cargo test --test app_sample` and look at
    // tests/snapshots/landmarks_view.png before committing it.
    harness.state_mut().set_stable_display(true);
    harness.run_steps(2);
    app_common::settle_bake(&mut harness);
    harness.snapshot_options("landmarks_view", &tight_snapshot());
    let output = harness.state().output().expect("a pipeline result");
    let vertices = harness
        .state()
        .session()
        .meshes
        .as_ref()
        .expect("the sample has meshes")
        .generic
        .skin
        .positions
        .len();
    assert_eq!(output.skin_vertices, vertices);
    assert!(output.stage_positions.iter().all(|p| p.len() == vertices));
}
