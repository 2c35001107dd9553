//! The Animate panel driven like a user with `egui_kittest` on the bundled generic (before any fit):
//! an expression button sets the muscle sliders and the physics moves the skin; the mirror lock moves a
//! muscle's twin; Reset relaxes everything; Ctrl+Z undoes an expression exactly. No GPU needed (the panes
//! are scripted; the 3D view is not drawn without the window's renderer).
#![cfg(feature = "gui")]

use std::sync::Arc;

mod app_common;

use egui::accesskit::Role;
use egui::Modifiers;
use egui_kittest::kittest::Queryable as _;
use egui_kittest::Harness;
use facefit::app::state::SidePanel;
use facefit::app::{Editor, PaneSource, Session, SessionMeshes};
use facefit::geom::TriMesh;
use facefit::model::FaceModel;
use glam::Vec3;

fn pane(name: &str) -> PaneSource {
    app_common::plane_pane(name, 64, 0.0)
}

fn generic() -> FaceModel {
    facefit::model::folder::load_model(&facefit::app::loader::bundled_generic())
        .expect("the bundled generic loads")
}

fn harness() -> Harness<'static, Editor> {
    let scan = TriMesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        triangles: vec![[0, 1, 2]],
        ..Default::default()
    };
    let session = Session {
        generic: Some(pane("generic")),
        scan: Some(pane("scan")),
        scan_triangles: 1,
        meshes: Some(SessionMeshes {
            generic: Arc::new(generic()),
            generic_albedo: None,
            scan: Arc::new(scan),
            scan_texture: None,
        }),
        ..Default::default()
    };
    let mut harness = Harness::builder()
        .with_size([1400.0, 1000.0])
        .build_ui_state(
            |ui, editor: &mut Editor| editor.ui(ui),
            Editor::new(session),
        );
    harness.run_steps(2);
    harness.get_by_label("Animate").click();
    harness.run_steps(3);
    harness
}

fn muscle(model: &FaceModel, name: &str) -> usize {
    model
        .rig
        .muscles
        .iter()
        .position(|m| m.name() == name)
        .expect("the rig has the muscle")
}

#[test]
fn an_expression_button_sets_the_sliders_and_the_physics_moves_the_mouth() {
    let mut harness = harness();
    let model = generic();
    assert_eq!(harness.state().anim_controls().contractions.len(), 23);
    let rest = harness.state().posed_skin().expect("the physics is set up");
    harness.get_by_label("Animating the generic (no fit yet)");

    harness.get_by_label("happiness").click();
    harness.run_steps(2);
    let zyg = muscle(&model, "zygomaticus_major_left");
    let controls = harness.state().anim_controls().clone();
    assert!(
        (controls.contractions[zyg] - 0.9).abs() < 1e-6,
        "happiness pulls zygomaticus major at 0.9: {:?}",
        controls.contractions
    );
    assert_eq!(controls.jaw_deg, 3.0);
    // The pose is solved on a worker; the UI keeps drawing meanwhile.
    let posed = settled_pose(&mut harness);
    let moved = rest
        .iter()
        .zip(posed.iter())
        .map(|(a, b)| a.distance(*b))
        .fold(0.0f32, f32::max);
    let iod = Vec3::from(model.rig.eyes[0].centre).distance(Vec3::from(model.rig.eyes[1].centre));
    assert!(
        moved > 0.03 * iod,
        "the smile moves the skin by {moved} (IOD {iod})"
    );

    // Reset relaxes every slider.
    harness.get_by_label("Reset").click();
    harness.run_steps(2);
    let reset = harness.state().anim_controls();
    assert!(reset.contractions.iter().all(|c| *c == 0.0));
    assert_eq!((reset.jaw_deg, reset.eyelids), (0.0, 0.0));
}

/// Waits for the worker's equilibrium solve and returns the posed skin.
fn settled_pose(harness: &mut Harness<'static, Editor>) -> Arc<Vec<Vec3>> {
    harness.run_steps(2);
    app_common::settle_pose(harness)
}

/// What `facefit animate --expression NAME` writes: the skin at rest under the expression.
fn equilibrium_from_rest(model: &FaceModel, name: &str) -> Vec<Vec3> {
    let mut a = facefit::sim::Animator::new(model).unwrap();
    a.set_expression(&facefit::sim::expression::require(name).unwrap())
        .unwrap();
    a.solve_equilibrium_from_rest();
    a.skin_positions()
}

/// The pose the panel shows is a function of its controls: the face reached from another expression,
/// or again after undo, is the one `facefit animate` writes from rest. The skin has neighbouring
/// equilibria (where it bunches up), and solving from the previous pose ended anger up to millimetres
/// from the command line's.
#[test]
fn an_expression_looks_the_same_whatever_was_shown_before() {
    let mut harness = harness();
    let model = generic();
    let apart = |a: &[Vec3], b: &[Vec3]| {
        a.iter()
            .zip(b)
            .map(|(p, q)| p.distance(*q))
            .fold(0.0f32, f32::max)
    };
    harness.get_by_label("happiness").click();
    let happy = settled_pose(&mut harness);
    harness.get_by_label("anger").click();
    let angry = settled_pose(&mut harness);
    let gap = apart(&angry, &equilibrium_from_rest(&model, "anger"));
    assert!(
        gap < 1e-3,
        "anger after happiness is {gap} mm from anger at rest"
    );
    harness.key_press_modifiers(Modifiers::COMMAND, egui::Key::Z);
    let undone = settled_pose(&mut harness);
    let gap = apart(&undone, &happy);
    assert!(
        gap < 1e-3,
        "undo brought back a smile {gap} mm from the one shown"
    );
}

#[test]
fn the_mirror_lock_moves_the_twin_and_undo_restores_the_exact_sliders() {
    let mut harness = harness();
    let model = generic();
    let before = harness.state().edit_state();
    let left = muscle(&model, "zygomaticus_major_left");
    let right = muscle(&model, "zygomaticus_major_right");
    harness
        .get_by_role_and_label(Role::Slider, "zygomaticus major L")
        .set_value_accesskit(0.5);
    harness.run_steps(2);
    let c = &harness.state().anim_controls().contractions;
    assert_eq!(
        (c[left], c[right]),
        (0.5, 0.5),
        "the mirror lock is on by default"
    );

    harness.get_by_label("Mirror lock").click();
    harness.run_steps(2);
    harness
        .get_by_role_and_label(Role::Slider, "zygomaticus major L")
        .set_value_accesskit(0.25);
    harness.run_steps(2);
    let c = &harness.state().anim_controls().contractions;
    assert_eq!((c[left], c[right]), (0.25, 0.5), "unlocked, the twin stays");

    harness.get_by_label("surprise").click();
    harness.run_steps(2);
    let surprised = harness.state().edit_state();
    assert_ne!(surprised, before);
    // Undo walks back through surprise, the unlocked slider, the lock, the locked slider.
    for _ in 0..4 {
        harness.key_press_modifiers(Modifiers::COMMAND, egui::Key::Z);
        harness.run_steps(2);
    }
    assert_eq!(harness.state().edit_state(), before);
    for _ in 0..4 {
        harness.key_press_modifiers(Modifiers::COMMAND | Modifiers::SHIFT, egui::Key::Z);
        harness.run_steps(2);
    }
    assert_eq!(harness.state().edit_state(), surprised);
    assert_eq!(harness.state().side_panel(), SidePanel::Animate);
}

#[test]
fn the_timeline_keys_the_sliders_plays_the_script_and_saves_it() {
    let mut harness = harness();
    let model = generic();
    let zyg = muscle(&model, "zygomaticus_major_left");
    harness.get_by_label("Key sliders").click();
    harness.run_steps(2);
    assert_eq!(harness.state().script().map(|s| s.keyframes.len()), Some(1));
    // A smile keyed one second in.
    harness.state_mut().scrub_to(1.0);
    harness.get_by_label("happiness").click();
    harness.run_steps(2);
    assert!(
        !harness.state().playback().engaged,
        "an expression hands the face back to the sliders"
    );
    harness.get_by_label("Key sliders").click();
    harness.run_steps(2);
    let script = harness.state().script().expect("a script").clone();
    let times: Vec<f32> = script.keyframes.iter().map(|k| k.time).collect();
    assert_eq!(times, [0.0, 1.0]);
    assert_eq!(
        script.keyframes[1].expression.muscles["zygomaticus_major_left"],
        0.9
    );
    while harness.state().posing() {
        std::thread::sleep(std::time::Duration::from_millis(20));
        harness.step();
    }

    // Played from the start, the face goes from rest toward the smile frame by frame.
    harness.get_by_label("|<").click();
    harness.run_steps(2);
    while harness.state().posing() {
        std::thread::sleep(std::time::Duration::from_millis(20));
        harness.step();
    }
    harness.run_steps(2);
    let rest = harness.state().posed_skin().expect("posed");
    harness.get_by_label("Play").click();
    harness.step();
    assert!(harness.state().playback().playing);
    let mut frames = 0;
    let mut last = rest.clone();
    let mut changed = 0;
    while harness.state().playback().playing {
        assert!(frames < 400, "playback never reached the last key");
        harness.step();
        let now = harness.state().posed_skin().expect("posed");
        if !Arc::ptr_eq(&now, &last) {
            changed += 1;
        }
        last = now;
        frames += 1;
    }
    assert!(
        changed >= 10,
        "playback showed {changed} poses in {frames} frames"
    );
    assert_eq!(harness.state().playback().time, 1.0);
    let mouth = model.rig.landmarks["mouth_left"];
    let tris = &model.skin.triangles;
    let lift = mouth.position(&last, tris).y - mouth.position(&rest, tris).y;
    let iod = Vec3::from(model.rig.eyes[0].centre).distance(Vec3::from(model.rig.eyes[1].centre));
    assert!(
        lift > 0.005 * iod,
        "the played smile lifts the mouth corner by {lift} (IOD {iod})"
    );
    assert!(harness.state().anim_controls().contractions[zyg] > 0.0);

    // Saved and read back, the script is the same; a broken one is refused naming the file.
    let dir = tempfile::tempdir().expect("a temp dir");
    let path = dir.path().join("smile.json");
    harness.state_mut().save_script(&path).expect("saved");
    harness.state_mut().load_script(&path).expect("loaded");
    assert_eq!(harness.state().script(), Some(&script));
    let broken = dir.path().join("broken.json");
    std::fs::write(&broken, "{ \"format\": \"facefit-animation/1\", \"fps\": 30, \"keyframes\": [ { \"time\": 0, \"muscles\": { \"nosuch\": 1 } } ] }").unwrap();
    let err = harness.state_mut().load_script(&broken).unwrap_err();
    assert!(
        err.contains("broken.json") && err.contains("nosuch"),
        "{err}"
    );
    assert_eq!(
        harness.state().script(),
        Some(&script),
        "the old script stays"
    );

    // Undo takes the second key back out.
    harness.state_mut().scrub_to(1.0);
    harness.get_by_label("Delete key").click();
    harness.run_steps(2);
    assert_eq!(harness.state().script().map(|s| s.keyframes.len()), Some(1));
    harness.key_press_modifiers(Modifiers::COMMAND, egui::Key::Z);
    harness.run_steps(2);
    assert_eq!(harness.state().script(), Some(&script));
}

#[test]
fn the_arkit_section_drives_one_shape_and_poses_the_face_from_a_capture_file() {
    let mut harness = harness();
    let model = generic();
    let rest = harness.state().posed_skin().expect("the physics is set up");
    harness.get_by_label("ARKit").click();
    harness.run_steps(2);

    // One shape, picked by its ARKit name: a left blink closes the subject's left lid only.
    harness.get_by_label("Shape").click();
    harness.run_steps(2);
    harness.get_by_label("eyeBlinkLeft").click();
    harness.run_steps(2);
    let controls = harness.state().anim_controls().clone();
    assert_eq!(controls.eyelids_each, [0.0, 1.0], "right eye, then left");
    let posed = settled_pose(&mut harness);
    let left_lid = (0..rest.len())
        .max_by(|&a, &b| {
            rest[a]
                .distance(posed[a])
                .total_cmp(&rest[b].distance(posed[b]))
        })
        .unwrap();
    assert!(
        model.skin.positions[left_lid].x > 0.0,
        "the blink moved the right eye"
    );

    // A Live Link Face capture: capitalised names after a timecode; its first frame poses the face.
    let dir = tempfile::tempdir().unwrap();
    let capture = dir.path().join("take.csv");
    std::fs::write(
        &capture,
        "Timecode,BlendShapeCount,MouthSmileLeft,MouthSmileRight,JawOpen,TongueOut\n\
         00:00:01:00.000,52,0.8,0.8,0.2,0.5\n00:00:01:01.000,52,0.1,0.1,0.0,0.0\n",
    )
    .unwrap();
    harness.get_by_label("Weights file").focus();
    harness.step();
    harness
        .get_by_label("Weights file")
        .type_text(&capture.display().to_string());
    harness.step();
    harness.get_by_label("Load weights...").click();
    harness.run_steps(2);
    let controls = harness.state().anim_controls().clone();
    let zyg = muscle(&model, "zygomaticus_major_left");
    assert!(
        (controls.contractions[zyg] - 0.8).abs() < 1e-6,
        "mouthSmileLeft 0.8 pulls zygomaticus major at 0.8: {:?}",
        controls.contractions
    );
    assert!(
        (controls.jaw_deg - 0.2 * 25.0).abs() < 1e-4,
        "{}",
        controls.jaw_deg
    );
    assert_eq!(controls.eyelids_each, [0.0, 0.0], "the blink is gone");
    let notice = harness.state().notices().last().unwrap().clone();
    assert!(
        notice.text.contains("take.csv")
            && notice.text.contains("tongueOut")
            && notice.text.contains("Timecode"),
        "{}",
        notice.text
    );
    // A file that is not ARKit weights: one line naming it, the sliders kept.
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "x,y,z\n1,2,3\n").unwrap();
    assert!(harness
        .state_mut()
        .load_arkit_weights(&bad)
        .unwrap_err()
        .contains("bad.csv"));
    assert_eq!(harness.state().anim_controls().contractions[zyg], 0.8);
}
