//! Animation behaviour on a small stand-in face (tests/sim_fixture): rest without drift, muscles
//! moving the skin the way they should, mirror symmetry, robustness at the limits, scale invariance
//! and script playback.

mod sim_fixture;

use facefit::sim::expression::Expression;
use facefit::sim::{Animator, Script};
use glam::Vec3;

fn expression(muscles: &[(&str, f32)], jaw_deg: f32, eyelids: f32) -> Expression {
    Expression {
        muscles: muscles
            .iter()
            .map(|(k, v)| ((*k).to_string(), *v))
            .collect(),
        jaw_deg,
        eyelids,
    }
}

fn displacement(anim: &Animator) -> Vec<Vec3> {
    anim.skin_positions()
        .iter()
        .zip(&anim.model().skin.positions)
        .map(|(p, q)| *p - *q)
        .collect()
}

#[test]
fn no_muscle_active_stays_at_rest_for_ten_thousand_steps() {
    let model = sim_fixture::face();
    let mut anim = Animator::new(&model).unwrap();
    anim.set_expression(&Expression::default()).unwrap();
    for _ in 0..10_000 {
        anim.step(1.0 / 600.0);
    }
    let drift = displacement(&anim)
        .iter()
        .map(|d| d.length())
        .fold(0.0, f32::max);
    assert!(drift <= 1e-3, "rest shape drifted by {drift} mm");
}

#[test]
fn zygomaticus_lifts_the_mouth_corner_up_and_out_and_frontalis_raises_the_brow() {
    let model = sim_fixture::face();
    let mut anim = Animator::new(&model).unwrap();
    let corner = sim_fixture::vertex_at(24.0, -40.0);
    anim.set_expression(&expression(&[("zygomaticus_major_left", 1.0)], 0.0, 0.0))
        .unwrap();
    let report = anim.solve_equilibrium();
    assert!(report.converged, "{report:?}");
    let d = displacement(&anim)[corner];
    assert!(
        d.y > 1.0 && d.x > 0.5,
        "left mouth corner moved {d:?} (expected up and out, +x)"
    );

    let brow = sim_fixture::vertex_at(14.0, 24.0);
    anim.set_expression(&expression(&[("frontalis_inner", 1.0)], 0.0, 0.0))
        .unwrap();
    anim.solve_equilibrium();
    let d = displacement(&anim)[brow];
    assert!(d.y > 1.0, "brow moved {d:?} (expected up)");
}

#[test]
fn orbicularis_oris_narrows_the_mouth() {
    let model = sim_fixture::face();
    let mut anim = Animator::new(&model).unwrap();
    let (l, r) = (
        sim_fixture::vertex_at(24.0, -40.0),
        sim_fixture::vertex_at(-24.0, -40.0),
    );
    let rest = model.skin.positions[l].distance(model.skin.positions[r]);
    anim.set_expression(&expression(&[("orbicularis_oris", 1.0)], 0.0, 0.0))
        .unwrap();
    anim.solve_equilibrium();
    let p = anim.skin_positions();
    let width = p[l].distance(p[r]);
    assert!(width < rest - 2.0, "mouth width {rest} → {width} mm");
}

#[test]
fn left_and_right_twins_move_the_skin_as_mirror_images() {
    let model = sim_fixture::face();
    let mut left = Animator::new(&model).unwrap();
    let mut right = Animator::new(&model).unwrap();
    left.set_expression(&expression(&[("zygomaticus_major_left", 0.8)], 0.0, 0.0))
        .unwrap();
    right
        .set_expression(&expression(&[("zygomaticus_major_right", 0.8)], 0.0, 0.0))
        .unwrap();
    left.solve_equilibrium();
    right.solve_equilibrium();
    let (dl, dr) = (displacement(&left), displacement(&right));
    let iod = left.iod();
    let mut worst = 0.0f32;
    for &[i, j] in &model.rig.mirror_pairs {
        let a = dl[i as usize];
        let b = dr[j as usize];
        worst = worst.max((a - Vec3::new(-b.x, b.y, b.z)).length());
    }
    assert!(
        worst <= 1e-3 * iod,
        "mirror mismatch {worst} mm (IOD {iod})"
    );
    assert!(dl.iter().map(|d| d.length()).fold(0.0, f32::max) > 1.0);
}

#[test]
fn everything_at_full_contraction_with_the_jaw_at_its_limit_stays_finite_and_uninverted() {
    let model = sim_fixture::face();
    let mut anim = Animator::new(&model).unwrap();
    let all: Vec<(String, f32)> = model
        .rig
        .muscles
        .iter()
        .map(|m| (m.name().to_string(), 1.0))
        .collect();
    let e = Expression {
        muscles: all.into_iter().collect(),
        jaw_deg: anim.max_jaw_deg(),
        eyelids: 1.0,
    };
    anim.set_expression(&e).unwrap();
    let report = anim.solve_equilibrium();
    assert!(report.converged, "{report:?}");
    assert!(anim.skin_positions().iter().all(|p| p.is_finite()));
    assert_eq!(anim.skin().inverted_triangles(), 0);
    // The same under playback: a second of dynamics from rest.
    anim.skin_mut().reset();
    for _ in 0..60 {
        anim.step(1.0 / 60.0);
    }
    assert!(anim.skin_positions().iter().all(|p| p.is_finite()));
    assert_eq!(anim.skin().inverted_triangles(), 0);
    // The chin followed the jaw down.
    let chin = sim_fixture::vertex_at(0.0, -76.0);
    assert!(displacement(&anim)[chin].y < -5.0);
}

#[test]
fn a_face_in_metres_moves_like_the_same_face_in_millimetres() {
    let e = expression(
        &[("zygomaticus_major", 0.7), ("frontalis_inner_right", 0.5)],
        10.0,
        0.5,
    );
    let mut mm = Animator::new(&sim_fixture::face()).unwrap();
    let mut m = Animator::new(&sim_fixture::scaled_face(1e-3)).unwrap();
    for a in [&mut mm, &mut m] {
        a.set_expression(&e).unwrap();
        a.solve_equilibrium();
    }
    let (dmm, dm) = (displacement(&mm), displacement(&m));
    let mut worst = 0.0f32;
    let mut largest = 0.0f32;
    for (a, b) in dmm.iter().zip(&dm) {
        worst = worst.max((*a / mm.iod() - *b / m.iod()).length());
        largest = largest.max(a.length() / mm.iod());
    }
    assert!(largest > 0.02, "the expression barely moved the face");
    assert!(worst < 1e-3, "displacements / IOD differ by {worst}");
}

#[test]
fn a_script_plays_back_at_its_rate_and_ends_near_the_last_keyframe() {
    let script = Script::parse(
        r#"{ "format": "facefit-animation/1", "fps": 60,
             "keyframes": [ { "time": 0.0, "expression": "neutral" },
                            { "time": 0.25, "muscles": { "zygomaticus_major": 1.0 } },
                            { "time": 1.5, "muscles": { "zygomaticus_major": 1.0 } } ] }"#,
        "test.json",
    )
    .unwrap();
    let model = sim_fixture::face();
    let mut anim = Animator::new(&model).unwrap();
    let mut frames = 0;
    let mut first_move = None;
    let corner = sim_fixture::vertex_at(24.0, -40.0);
    anim.play(&script, |frame, _, a| {
        frames += 1;
        let d = a.skin_positions()[corner] - a.model().skin.positions[corner];
        if first_move.is_none() && d.y > 0.1 {
            first_move = Some(frame);
        }
    })
    .unwrap();
    assert_eq!(frames, 91);
    assert!(
        first_move.is_some_and(|f| f > 0 && f < 30),
        "{first_move:?}"
    );
    let played = anim.skin_positions();
    let mut still = anim.clone();
    still.solve_equilibrium();
    let settled = still.skin_positions();
    let gap = played
        .iter()
        .zip(&settled)
        .map(|(a, b)| a.distance(*b))
        .fold(0.0, f32::max);
    assert!(gap < 0.05, "playback ended {gap} mm from equilibrium");
}

#[test]
fn unknown_muscles_are_named_in_the_error() {
    let anim = Animator::new(&sim_fixture::face()).unwrap();
    let err = anim
        .controls_for(&expression(&[("buccinator", 1.0)], 0.0, 0.0))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("buccinator") && err.contains("zygomaticus_major_left"),
        "{err}"
    );
}
