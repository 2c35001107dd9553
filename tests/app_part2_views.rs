//! The editor's part-2 views on the real sample after a fit, rendered through egui-wgpu like the window:
//! the Animate panel with an expression applied and the muscle overlay on, and the fit-quality heatmap
//! with its legend and histogram. Committed snapshots (regenerate after a deliberate change with
//! `UPDATE_SNAPSHOTS=1 cargo test --test app_part2_views`, then look at tests/snapshots/*.png).
//! Needs a wgpu adapter (lavapipe will do); skipped with a notice without one unless
//! FACEFIT_REQUIRE_GPU is set.
#![cfg(feature = "gui")]

mod app_common;

use app_common::{button, click, drag};
use egui_kittest::kittest::Queryable as _;
use egui_kittest::{Harness, SnapshotOptions};
use facefit::app::state::ShownStage;
use facefit::app::state::SidePanel;
use facefit::app::viewport_state::AdaptedStyle;
use facefit::app::Editor;

/// The sample fitted (paper mode), in a harness that renders with the editor's own device.
fn fitted() -> Option<Harness<'static, Editor>> {
    app_common::fitted_sample("app_part2_views")
}

fn tight() -> SnapshotOptions {
    SnapshotOptions::new().threshold(0.1).max_failed_pixels(0)
}

#[test]
fn the_animate_panel_poses_the_adapted_face_with_the_muscle_overlay() {
    let Some(mut harness) = fitted() else { return };
    harness.state_mut().view3d_mut().adapted_style = AdaptedStyle::Shaded;
    harness.state_mut().view3d_mut().show_muscles = true;
    harness.state_mut().set_side_panel(SidePanel::Animate);
    harness.run_steps(2);
    harness.get_by_label("Animating the adapted model");
    let rest = harness.state().posed_skin().expect("the physics runs");
    let t = std::time::Instant::now();
    harness.get_by_label("fear").click();
    harness.run_steps(2);
    assert!(harness.state().posing(), "the pose is solved on a worker");
    let posed = app_common::settle_pose(&mut harness);
    eprintln!("fear posed in {:.0} ms", t.elapsed().as_secs_f64() * 1e3);
    assert!(
        posed.iter().all(|p| p.is_finite()),
        "{:?}",
        harness.state().notices().last()
    );
    let moved = rest
        .iter()
        .zip(posed.iter())
        .map(|(a, b)| a.distance(*b))
        .fold(0.0f32, f32::max);
    assert!(moved > 1.0, "fear moves the adapted skin by {moved} mm");
    app_common::settle_bake(&mut harness);
    harness.snapshot_options("animate_fear_muscles", &tight());
}

#[test]
fn the_arkit_section_poses_the_adapted_face_by_an_arkit_name() {
    let Some(mut harness) = fitted() else { return };
    harness.state_mut().view3d_mut().adapted_style = AdaptedStyle::Shaded;
    harness.state_mut().set_side_panel(SidePanel::Animate);
    harness.run_steps(2);
    let rest = harness.state().posed_skin().expect("the physics runs");
    harness.get_by_label("ARKit").click();
    harness.run_steps(2);
    harness.get_by_label("Shape").click();
    harness.run_steps(2);
    harness.get_by_label("mouthSmileLeft").click();
    harness.run_steps(2);
    assert!(harness.state().posing(), "the smile is solved on a worker");
    let posed = app_common::settle_pose(&mut harness);
    let skin = &harness
        .state()
        .output()
        .unwrap()
        .model
        .as_ref()
        .unwrap()
        .skin;
    let (most, moved) = rest
        .iter()
        .zip(posed.iter())
        .map(|(a, b)| a.distance(*b))
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    assert!(
        moved > 1.0,
        "the smile moves the adapted skin by {moved} mm"
    );
    // The subject's left is +x in the model's frame, whatever the scan's pose: compare with the
    // left mouth corner's side of the midline.
    let corner = |name: &str| {
        let rig = &harness
            .state()
            .output()
            .unwrap()
            .model
            .as_ref()
            .unwrap()
            .rig;
        rig.landmarks[name].position(&skin.positions, &skin.triangles)
    };
    let (left, right) = (corner("mouth_left"), corner("mouth_right"));
    assert!(
        skin.positions[most].distance(left) < skin.positions[most].distance(right),
        "mouthSmileLeft moves the right side of the mouth most"
    );
    app_common::settle_bake(&mut harness);
    harness.snapshot_options("animate_arkit_smile", &tight());
}

#[test]
fn the_heatmap_colours_the_fit_and_its_legend_reads_in_scan_units_and_iod() {
    let Some(mut harness) = fitted() else { return };
    harness.state_mut().view3d_mut().adapted_style = AdaptedStyle::Heatmap;
    harness.run_steps(3);
    let heat = harness.state().fit_heat().expect("the heatmap is measured");
    let vertices = harness.state().output().expect("fitted").skin_vertices;
    assert_eq!(heat.distances.len(), vertices);
    assert_eq!(heat.histogram.iter().sum::<u32>() as usize, vertices);
    // Local adaptation brings the skin onto the scan: the final skin lies much closer than the
    // globally adapted one.
    let muscles_mean = heat.mean;
    harness.state_mut().set_shown(ShownStage::Global);
    harness.run_steps(2);
    let global = harness
        .state()
        .fit_heat()
        .expect("the global stage's heatmap");
    eprintln!(
        "mean distance: global {:.2} ({:.2}% IOD), final {:.2} ({:.2}% IOD)",
        global.mean,
        global.percent_iod(global.mean),
        muscles_mean,
        heat.percent_iod(muscles_mean)
    );
    assert!(
        muscles_mean < 0.6 * global.mean,
        "final {muscles_mean} vs global {}",
        global.mean
    );
    harness.state_mut().set_shown(ShownStage::Muscles);
    harness.run_steps(2);
    harness.get_by_label("Fit: distance to the scan");
    app_common::settle_bake(&mut harness);
    harness.snapshot_options("view3d_heatmap", &tight());
}

#[test]
fn the_tune_panel_moves_an_eye_warns_when_it_clips_and_undo_puts_it_back() {
    use facefit::model::tune::Part;
    let Some(mut harness) = fitted() else { return };
    harness.state_mut().view3d_mut().adapted_style = AdaptedStyle::Shaded;
    harness.state_mut().set_side_panel(SidePanel::Tune);
    harness.run_steps(3);
    harness.get_by_label("Tune eyes and teeth");
    // Auto-placement leaves the sample's eyes and teeth behind the skin.
    harness.get_by_label("Nothing pokes through the skin.");
    let placed = harness.state().adapted_model().expect("fitted");
    let before = harness.state().edit_state();

    // The left eye pushed 3 mm forward (an edit as the fields make it), mirrored to the right eye.
    harness.get_by_label("Left eye").click();
    harness.run_steps(1);
    let mut tuning = *harness.state().tuning();
    tuning.left_eye.translate_mm = [0.0, 0.0, 3.0];
    harness.state_mut().set_tuning(tuning);
    harness.run_steps(2);
    harness
        .get_by_label("Copy mirrored to the right eye")
        .click();
    harness.run_steps(2);
    let tuned = harness.state().adapted_model().expect("fitted");
    let centre = |m: &facefit::model::FaceModel, name: &str| {
        glam::Vec3::from_array(m.rig.eyes.iter().find(|e| e.name == name).unwrap().centre)
    };
    let mm = placed.rig.mm_per_unit;
    for eye in ["left", "right"] {
        let moved = (centre(&tuned, eye) - centre(&placed, eye)).length() * mm;
        assert!((moved - 3.0).abs() < 1e-3, "the {eye} eye moved {moved} mm");
    }
    let clipping = harness.state().clipping().expect("checked").clone();
    let parts: Vec<Part> = clipping.parts.iter().map(|(p, _)| *p).collect();
    assert_eq!(
        parts,
        [Part::RightEye, Part::LeftEye],
        "{:?}",
        clipping.messages()
    );
    harness.get_by_label(&clipping.messages()[1]);
    app_common::settle_bake(&mut harness);
    harness.snapshot_options("tune_eye", &tight());

    // Undo walks back the mirror copy and the move, to the exact state before.
    assert!(harness.state_mut().undo(0.0));
    assert!(harness.state_mut().undo(0.0));
    harness.run_steps(2);
    assert_eq!(harness.state().edit_state(), before);
    assert_eq!(harness.state().adapted_model().unwrap().eyes, placed.eyes);
    // Auto-place puts one part back; the others keep their edits.
    harness.state_mut().set_tuning(tuning);
    harness.run_steps(1);
    harness.get_by_label("Auto-place").click();
    harness.run_steps(2);
    assert!(harness.state().tuning().left_eye.is_identity());
}

#[test]
fn hovering_a_muscle_names_it_and_clicking_selects_it_with_the_skull_showing_through() {
    let Some(mut harness) = fitted() else { return };
    harness.state_mut().view3d_mut().adapted_style = AdaptedStyle::Shaded;
    harness.state_mut().view3d_mut().show_muscles = true;
    harness.state_mut().view3d_mut().show_skull = true;
    harness.run_steps(3);
    let name = "zygomaticus_major_left";
    let at = harness
        .state()
        .view3d()
        .muscle_on_screen(name)
        .expect("the overlay draws the muscle in view");
    harness.hover_at(at);
    harness.run_steps(2);
    let model = harness.state().adapted_model().expect("fitted");
    let index = model
        .rig
        .muscles
        .iter()
        .position(|m| m.name() == name)
        .expect("the rig has it");
    assert_eq!(harness.state().view3d().hovered_muscle, Some(index));
    app_common::settle_bake(&mut harness);
    harness.snapshot_options("view3d_muscle_hover_skull", &tight());

    // A click selects it: the Animate panel opens with its slider in view.
    click(&mut harness, at);
    harness.run_steps(2);
    assert_eq!(harness.state().view3d().selected_muscle, Some(index));
    assert_eq!(harness.state().side_panel(), SidePanel::Animate);
    harness.get_by_label("Animating the adapted model");
    // Away from every line (above the head), the pointer names nothing; a click there clears the
    // selection.
    let empty = egui::pos2(at.x, 140.0);
    harness.hover_at(empty);
    harness.run_steps(2);
    assert_eq!(harness.state().view3d().hovered_muscle, None);
    click(&mut harness, empty);
    assert_eq!(harness.state().view3d().selected_muscle, None);
}

#[test]
fn dragging_the_tune_gizmo_moves_the_eye_along_the_axis_mirrored_and_undo_takes_it_back() {
    use facefit::model::tune::Part;
    let Some(mut harness) = fitted() else { return };
    harness.state_mut().view3d_mut().adapted_style = AdaptedStyle::Shaded;
    harness.state_mut().set_side_panel(SidePanel::Tune);
    harness.run_steps(2);
    harness.get_by_label("Left eye").click();
    harness.run_steps(3);
    let before = harness.state().edit_state();
    // x runs from the right eye to the left: toward screen right in the front view.
    let handle = harness
        .state()
        .gizmo_handle_on_screen(0)
        .expect("the gizmo is drawn on the left eye");
    drag(
        &mut harness,
        handle,
        handle + egui::vec2(40.0, 0.0),
        4,
        false,
    );
    harness.get_by_label("Move (G)");
    app_common::settle_bake(&mut harness);
    harness.snapshot_options("tune_gizmo_drag", &tight());
    harness.event(button(handle + egui::vec2(40.0, 0.0), false));
    harness.run_steps(2);
    let tuning = *harness.state().tuning();
    let [x, y, z] = tuning.left_eye.translate_mm;
    assert!(x > 0.5 && x < 20.0, "the eye moved {x} mm along x");
    assert!(
        y.abs() < 0.05 * x && z.abs() < 0.05 * x,
        "only along x: {y} {z}"
    );
    assert_eq!(
        tuning.right_eye,
        tuning.left_eye.mirrored(),
        "the mirror lock moves the twin"
    );
    assert_eq!(*tuning.get(Part::UpperTeeth), Default::default());
    // The whole drag is one undo step.
    assert!(harness.state_mut().undo(0.0));
    harness.run_steps(2);
    assert_eq!(harness.state().edit_state(), before);

    // S over the view switches to scaling; dragging right grows the eye.
    harness.hover_at(handle + egui::vec2(0.0, 60.0));
    harness.step();
    harness.key_press(egui::Key::S);
    harness.run_steps(2);
    let handle = harness.state().gizmo_handle_on_screen(0).expect("drawn");
    drag(
        &mut harness,
        handle,
        handle + egui::vec2(50.0, 0.0),
        4,
        true,
    );
    let scale = harness.state().tuning().left_eye.scale;
    assert!((scale - 1.1).abs() < 0.02, "scaled to {scale}");
}
