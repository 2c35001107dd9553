//! Refined mode while a landmark is dragged, in the editor's own UI: paper mode's result is on screen
//! at once, the warm refined re-fit replaces it when the pointer rests, and letting go confirms it with
//! a cold refined fit. The status bar names the fit shown. Needs a wgpu adapter (lavapipe will do);
//! skipped with a notice without one unless FACEFIT_REQUIRE_GPU is set.
#![cfg(feature = "gui")]

mod app_common;

use std::time::Duration;

use egui::Event;
use egui_kittest::kittest::Queryable as _;
use facefit::adapt::Method;
use facefit::app::session::Fit;
use facefit::app::state::Side;
use facefit::app::Tab;

fn shown(harness: &egui_kittest::Harness<'_, facefit::app::Editor>) -> Option<Fit> {
    harness.state().output().map(|o| o.fit)
}

#[test]
fn a_refined_drag_shows_paper_at_once_then_the_warm_refit_then_the_cold_one() {
    let Some(mut harness) = app_common::fitted_sample("app_refined_drag") else {
        return;
    };
    harness.state_mut().set_stable_display(false);
    harness.state_mut().set_method(Method::Refined);
    harness.state_mut().run_pipeline(0.0);
    harness.state_mut().set_tab(Tab::Landmarks);
    app_common::wait_until(
        &mut harness,
        "the cold refined fit",
        Duration::from_secs(60),
        |e| e.output().is_some_and(|o| o.fit == Fit::Refined) && !e.busy(),
    );

    // Press on the scan's mouth-right marker and move it a few pixels, frame by frame.
    let pick = harness.state().landmarks().scan.picks[4].expect("placed");
    let from = harness
        .state()
        .pane_screen_pos(Side::Scan, pick.pixel)
        .expect("the scan pane is drawn");
    harness.event(Event::PointerMoved(from));
    harness.step();
    harness.event(app_common::button(from, true));
    harness.step();
    let step = egui::vec2(6.0, 3.0);
    for k in 1..=4 {
        harness.event(Event::PointerMoved(from + step * k as f32));
        harness.step();
        // Once the press is a drag (past egui's click distance), every frame shows paper mode's
        // answer for where the marker is now.
        if k > 1 {
            assert_eq!(shown(&harness), Some(Fit::PaperPreview), "frame {k}");
        }
    }
    // The pointer rests, still pressed: the warm re-fit lands.
    app_common::wait_until(
        &mut harness,
        "the warm re-fit",
        Duration::from_secs(30),
        |e| e.output().is_some_and(|o| o.fit == Fit::RefinedWarm),
    );
    harness.get_by_label_contains("refined (warm)");
    let warm = harness.state().output().expect("a result").clone();
    let dragged = harness.state().landmarks().scan.picks[4].expect("placed");
    assert_ne!(dragged.pixel, pick.pixel, "the marker moved");

    // Letting go confirms it with a cold fit of the same landmarks.
    let to = from + step * 4.0;
    harness.event(app_common::button(to, false));
    harness.step();
    app_common::wait_until(&mut harness, "the cold fit", Duration::from_secs(60), |e| {
        e.output().is_some_and(|o| o.fit == Fit::Refined) && !e.busy()
    });
    assert_eq!(
        harness.state().landmarks().scan.picks[4].map(|p| p.pixel),
        Some(dragged.pixel),
        "the release does not move the marker"
    );
    let cold = harness.state().output().expect("a result").clone();
    let iod = harness
        .state()
        .adapted_model()
        .map(|m| {
            let eyes = &m.rig.eyes;
            glam::Vec3::from(eyes[0].centre).distance(glam::Vec3::from(eyes[1].centre))
        })
        .expect("a fitted model");
    let worst = warm.stage_positions[2]
        .iter()
        .zip(cold.stage_positions[2].iter())
        .map(|(a, b)| a.distance(*b))
        .fold(0.0f32, f32::max);
    assert!(
        worst < 1e-3 * iod,
        "the warm result departs from the cold one by {worst} (IOD {iod})"
    );
}
