//! The editor driven like a user with `egui_kittest`: clicks on both landmark panes fill the landmark
//! table, a click on background is refused with a message, and the pipeline runs to the muscles stage.
//! The session here is a scripted one (a flat "mesh" under each image), so the checks are exact.
#![cfg(feature = "gui")]

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

mod app_common;

use app_common::click;
use egui::{Event, Modifiers, PointerButton};
use egui_kittest::kittest::Queryable as _;
use egui_kittest::Harness;
use facefit::adapt::landmarks::Located;
use facefit::adapt::{AdaptError, Method};
use facefit::app::session::{Fit, ProgressFn};
use facefit::app::state::{Side, StageMark};
use facefit::app::{Editor, PaneSource, Pipeline, PipelineOutput, Session};
use glam::{Vec2, Vec3};

const SIZE: usize = 256;

/// An image whose pixels map to the plane z = 0 (1 pixel = 1 unit), with a background border of 20 pixels
/// where the "mesh" is missing.
fn pane(name: &str) -> PaneSource {
    app_common::plane_pane(name, SIZE, 20.0)
}

/// A pipeline that returns the scan landmarks' centroid as its "skin", so a run is observable.
struct Centroid;

impl Pipeline for Centroid {
    fn run(
        &self,
        fit: Fit,
        _generic: [Located; 6],
        scan: [Located; 6],
        _progress: ProgressFn<'_>,
        _cancel: &AtomicBool,
    ) -> Result<PipelineOutput, AdaptError> {
        let c = scan.iter().map(|l| l.position).sum::<Vec3>() / 6.0;
        Ok(PipelineOutput {
            fit,
            stage_ms: [1.0, 2.0, 3.0],
            total_ms: 6.0,
            skin_vertices: 1,
            stage_positions: [Arc::new(vec![c]), Arc::new(vec![c]), Arc::new(vec![c])],
            model: None,
            adapted: None,
        })
    }
}

const PIXELS: [[f32; 2]; 6] = [
    [60.0, 100.0],
    [100.0, 100.0],
    [150.0, 100.0],
    [190.0, 100.0],
    [100.0, 180.0],
    [150.0, 180.0],
];

fn session() -> Session {
    Session {
        generic: Some(pane("generic")),
        scan: Some(pane("scan")),
        generic_preset: PIXELS.map(|p| Some(Vec2::from_array(p))),
        scan_triangles: 2,
        pipeline: Some(Arc::new(Centroid)),
        ..Default::default()
    }
}

fn harness() -> Harness<'static, Editor> {
    let mut harness = Harness::builder()
        .with_size([1400.0, 900.0])
        .build_ui_state(
            |ui, editor: &mut Editor| editor.ui(ui),
            Editor::new(session()),
        );
    harness.run_steps(3);
    harness
}

#[test]
fn generic_six_come_preset_and_six_clicks_on_the_scan_fill_the_table() {
    let mut harness = harness();
    assert_eq!(
        harness.state().landmarks().generic.placed(),
        6,
        "the generic's six come from the rig"
    );
    assert_eq!(harness.state().landmarks().scan.placed(), 0);
    for (i, p) in PIXELS.iter().enumerate() {
        let pixel = Vec2::from_array(*p) + Vec2::splat(0.5);
        let pos = harness
            .state()
            .pane_screen_pos(Side::Scan, pixel)
            .expect("the scan pane was drawn");
        click(&mut harness, pos);
        let pick =
            harness.state().landmarks().scan.picks[i].expect("the click placed the next landmark");
        // Recovered within a tenth of a pixel of where the click landed.
        assert!(
            (pick.pixel - pixel).length() < 0.1,
            "landmark {i}: {:?} vs {pixel:?}",
            pick.pixel
        );
        assert!((pick.point() - pixel.extend(0.0)).length() < 0.1);
    }
    assert!(harness.state().landmarks().complete());
    // Live is on in paper mode: the twelfth landmark ran the pipeline to the muscles stage.
    assert!(
        harness.state().reached_muscles(),
        "marks: {:?}",
        harness.state().marks()
    );
    assert!(matches!(harness.state().marks()[3], StageMark::Done { ms } if ms == 3.0));
    harness.get_by_label_contains("Landmarks 6/6 + 6/6");
}

#[test]
fn a_click_on_background_is_refused_with_a_message_and_places_nothing() {
    let mut harness = harness();
    let pos = harness
        .state()
        .pane_screen_pos(Side::Scan, Vec2::new(5.0, 5.0))
        .expect("pane drawn");
    click(&mut harness, pos);
    assert_eq!(harness.state().landmarks().scan.placed(), 0);
    let last = harness.state().notices().last().expect("a notice");
    // The locator's own error, naming the landmark being placed.
    assert!(
        last.text.contains("right_eye_outer") && last.text.contains("is not on the scan"),
        "{}",
        last.text
    );
    assert!(last.at.is_some(), "the message is shown at the cursor");
}

#[test]
fn run_without_all_landmarks_says_how_many_are_missing() {
    let mut harness = harness();
    harness.state_mut().run_pipeline(0.0);
    assert!(!harness.state().reached_muscles());
    let last = harness.state().notices().last().expect("a notice");
    assert!(last.text.contains("6 missing"), "{}", last.text);
}

/// Paper mode: the centroid at once. Refined mode: runs until its cancel flag is set (reporting the
/// refinement stage), then stops with an error, as the real pipeline does between iterations.
struct WaitsForCancel;

impl Pipeline for WaitsForCancel {
    fn run(
        &self,
        fit: Fit,
        generic: [Located; 6],
        scan: [Located; 6],
        progress: ProgressFn<'_>,
        cancel: &AtomicBool,
    ) -> Result<PipelineOutput, AdaptError> {
        if fit.method() == Method::Paper {
            return Centroid.run(fit, generic, scan, progress, cancel);
        }
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
        while !cancel.load(std::sync::atomic::Ordering::Relaxed) {
            assert!(
                std::time::Instant::now() < deadline,
                "the cancel flag never arrived"
            );
            progress(facefit::adapt::Progress {
                fraction: 0.4,
                stage: "refine",
            });
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        Err(AdaptError::Cancelled)
    }
}

#[test]
fn cancel_stops_a_refined_run_and_keeps_the_previous_result() {
    let mut harness = Harness::builder()
        .with_size([1400.0, 900.0])
        .build_ui_state(
            |ui, editor: &mut Editor| editor.ui(ui),
            Editor::new(Session {
                pipeline: Some(Arc::new(WaitsForCancel)),
                ..session()
            }),
        );
    harness.run_steps(3);
    for (i, p) in PIXELS.iter().enumerate() {
        harness
            .state_mut()
            .place_landmark(Side::Scan, i, Vec2::from_array(*p), 0.0)
            .expect("placed");
    }
    harness.state_mut().run_pipeline(0.0);
    let before = harness.state().output().expect("the paper result").clone();

    harness.state_mut().set_method(Method::Refined);
    harness.state_mut().run_pipeline(0.0);
    assert!(harness.state().busy());
    // The progress bar names the stage the worker reports (once its thread has started and reported:
    // on a loaded machine that can take more than a few frames).
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
    loop {
        harness.run_steps(1);
        if harness.query_by_label_contains("refine  40%").is_some() {
            break;
        }
        assert!(
            std::time::Instant::now() < deadline,
            "the progress bar never showed the worker's stage"
        );
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    harness.get_by_label("Cancel").click();
    harness.run_steps(2);
    assert!(!harness.state().busy(), "Cancel ends the run at once");

    // The worker saw the flag and ended (it would otherwise run on for a minute).
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
    while harness.state().stopping_runs() > 0 {
        assert!(
            std::time::Instant::now() < deadline,
            "the cancelled worker is still running"
        );
        std::thread::sleep(std::time::Duration::from_millis(10));
        harness.step();
    }
    let after = harness.state().output().expect("a result is still shown");
    assert_eq!(*after, before, "the previous result stays shown");
    assert!(
        matches!(harness.state().marks()[3], StageMark::Stale { .. }),
        "{:?}",
        harness.state().marks()
    );
}

fn ctrl(harness: &mut Harness<'_, Editor>, shift: bool) {
    let modifiers = if shift {
        Modifiers::COMMAND | Modifiers::SHIFT
    } else {
        Modifiers::COMMAND
    };
    harness.key_press_modifiers(modifiers, egui::Key::Z);
    harness.run_steps(2);
}

#[test]
fn undo_returns_the_exact_previous_state_and_redo_reapplies_it() {
    let mut harness = harness();
    let mut states = vec![harness.state().edit_state()];
    // Three clicks: three steps.
    for p in &PIXELS[..3] {
        let pos = harness
            .state()
            .pane_screen_pos(Side::Scan, Vec2::from_array(*p))
            .expect("pane drawn");
        click(&mut harness, pos);
        states.push(harness.state().edit_state());
    }
    // A drag of the second marker over many frames: one step.
    let from = harness
        .state()
        .pane_screen_pos(Side::Scan, Vec2::from_array(PIXELS[1]))
        .expect("pane drawn");
    harness.event(Event::PointerMoved(from));
    harness.event(Event::PointerButton {
        pos: from,
        button: PointerButton::Primary,
        pressed: true,
        modifiers: Modifiers::NONE,
    });
    harness.step();
    for i in 1..=8 {
        harness.event(Event::PointerMoved(from + egui::vec2(3.0 * i as f32, 2.0)));
        harness.step();
    }
    let to = from + egui::vec2(24.0, 2.0);
    harness.event(Event::PointerButton {
        pos: to,
        button: PointerButton::Primary,
        pressed: false,
        modifiers: Modifiers::NONE,
    });
    harness.run_steps(2);
    let dragged = harness.state().edit_state();
    assert_ne!(
        dragged.landmarks.scan.picks[1], states[3].landmarks.scan.picks[1],
        "the drag moved the marker"
    );
    states.push(dragged);
    // A parameter: the method.
    harness.get_by_label("refined").click();
    harness.run_steps(2);
    assert_eq!(harness.state().edit_state().method, Method::Refined);
    states.push(harness.state().edit_state());
    assert_eq!(harness.state().undo_depth(), (5, 0));

    for expected in states.iter().rev().skip(1) {
        ctrl(&mut harness, false);
        assert_eq!(harness.state().edit_state(), *expected);
    }
    // Nothing left to undo: the state stays.
    ctrl(&mut harness, false);
    assert_eq!(harness.state().edit_state(), states[0]);
    for expected in states.iter().skip(1) {
        ctrl(&mut harness, true);
        assert_eq!(harness.state().edit_state(), *expected);
    }
    // Edit > Undo does the same as Ctrl+Z, and is not itself recorded as an edit.
    harness.get_by_label("Edit").click();
    harness.run_steps(2);
    harness.get_by_label("Undo Ctrl+Z").click();
    harness.run_steps(2);
    assert_eq!(harness.state().edit_state(), states[4]);
    assert_eq!(harness.state().undo_depth(), (4, 1));
}
