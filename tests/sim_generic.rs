//! Animation on the generic control model (issue 5 item 6): rest without drift, each muscle moving
//! the skin near its insertion the anatomically right way, mirror twins, and everything at full
//! contraction with the jaw at its limit.

use facefit::geom::SurfacePoint;
use facefit::model::FaceModel;
use facefit::sim::expression::Expression;
use facefit::sim::Animator;
use glam::Vec3;

fn generic() -> FaceModel {
    facefit::model::build::build_generic().model
}

fn only(name: &str) -> Expression {
    Expression {
        muscles: [(name.to_string(), 1.0)].into_iter().collect(),
        ..Default::default()
    }
}

/// The skin at equilibrium under `e`.
fn posed(model: &FaceModel, e: &Expression) -> Vec<Vec3> {
    let mut a = Animator::new(model).unwrap();
    a.set_expression(e).unwrap();
    let report = a.solve_equilibrium();
    assert!(report.converged, "{e:?}: {report:?}");
    a.skin_positions()
}

fn at(point: &SurfacePoint, positions: &[Vec3], model: &FaceModel) -> Vec3 {
    point.position(positions, &model.skin.triangles)
}

fn landmark_motion(model: &FaceModel, e: &Expression, name: &str) -> Vec3 {
    let p = posed(model, e);
    let s = model
        .rig
        .landmarks
        .get(name)
        .or_else(|| model.rig.evaluation_points.get(name))
        .unwrap_or_else(|| panic!("the generic has no point {name}"));
    at(s, &p, model) - at(s, &model.skin.positions, model)
}

fn insertion_motion(model: &FaceModel, e: &Expression, muscle: &str) -> Vec3 {
    let p = posed(model, e);
    let m = model
        .rig
        .muscles
        .iter()
        .find(|m| m.name() == muscle)
        .unwrap();
    let facefit::io::rig::Muscle::Linear(l) = m else {
        panic!("{muscle} is not linear")
    };
    at(&l.insertion, &p, model) - at(&l.insertion, &model.skin.positions, model)
}

fn iod(model: &FaceModel) -> f32 {
    Vec3::from(model.rig.eyes[0].centre).distance(Vec3::from(model.rig.eyes[1].centre))
}

#[test]
fn no_muscle_active_gives_the_rest_shape_without_drift() {
    let model = generic();
    let mut a = Animator::new(&model).unwrap();
    let dt = a.skin().substep_s();
    for _ in 0..10_000 {
        a.step(dt);
    }
    let drift = a
        .skin_positions()
        .iter()
        .zip(&model.skin.positions)
        .map(|(p, q)| p.distance(*q))
        .fold(0.0, f32::max);
    assert!(drift <= 1e-3, "drift {drift} mm");
}

#[test]
fn zygomaticus_major_lifts_the_mouth_corner_up_and_out() {
    let model = generic();
    let d = landmark_motion(&model, &only("zygomaticus_major_left"), "mouth_left");
    let u = iod(&model);
    assert!(d.y > 0.02 * u && d.x > 0.01 * u, "mouth_left moved {d:?}");
}

#[test]
fn depressor_anguli_oris_pulls_the_mouth_corner_down() {
    let model = generic();
    let d = landmark_motion(&model, &only("depressor_anguli_oris_left"), "mouth_left");
    assert!(d.y < -0.01 * iod(&model), "mouth_left moved {d:?}");
}

#[test]
fn frontalis_raises_the_brow() {
    let model = generic();
    for muscle in ["frontalis_inner_left", "frontalis_outer_left"] {
        let d = insertion_motion(&model, &only(muscle), muscle);
        assert!(d.y > 0.02 * iod(&model), "{muscle}: brow moved {d:?}");
    }
    let d = landmark_motion(&model, &only("frontalis_inner"), "left_brow_mid");
    assert!(d.y > 0.005 * iod(&model), "left_brow_mid moved {d:?}");
}

#[test]
fn corrugator_draws_the_brows_together_and_down() {
    let model = generic();
    let d = insertion_motion(
        &model,
        &only("corrugator_supercilii_left"),
        "corrugator_supercilii_left",
    );
    let u = iod(&model);
    // The subject's left is +x: together is −x, down is −y. The floors (0.3 and 0.06 mm on a 61.5 mm
    // IOD) only keep numerical noise from passing as motion; the test is about direction.
    assert!(
        d.x < -0.005 * u && d.y < -0.001 * u,
        "left brow moved {d:?}"
    );
}

#[test]
fn orbicularis_oris_narrows_the_mouth() {
    let model = generic();
    let p = posed(&model, &only("orbicularis_oris"));
    let width = |pos: &[Vec3]| {
        at(&model.rig.landmarks["mouth_left"], pos, &model).distance(at(
            &model.rig.landmarks["mouth_right"],
            pos,
            &model,
        ))
    };
    let (before, after) = (width(&model.skin.positions), width(&p));
    assert!(
        after < before - 0.03 * iod(&model),
        "mouth width {before} → {after}"
    );
}

#[test]
fn orbicularis_oculi_narrows_the_eye() {
    let model = generic();
    let p = posed(&model, &only("orbicularis_oculi_left"));
    let height = |pos: &[Vec3]| {
        let ys: Vec<f32> = model
            .rig
            .regions
            .eye_loop_left
            .iter()
            .map(|&v| pos[v as usize].y)
            .collect();
        ys.iter().copied().fold(f32::MIN, f32::max) - ys.iter().copied().fold(f32::MAX, f32::min)
    };
    let (before, after) = (height(&model.skin.positions), height(&p));
    // A clear narrowing (the built generic gives about 10 %), not noise.
    assert!(after < before * 0.95, "eye opening {before} → {after}");
}

#[test]
fn left_and_right_twins_give_mirror_motion() {
    let model = generic();
    let u = iod(&model);
    // One twin pair per kind of motion (a lifter, a brow muscle, a depressor, a sphincter): each
    // solve takes a while in a debug build.
    for name in [
        "zygomaticus_major_left",
        "corrugator_supercilii_left",
        "depressor_anguli_oris_left",
        "orbicularis_oculi_left",
    ] {
        let twin = name.replace("_left", "_right");
        let rest = &model.skin.positions;
        let dl: Vec<Vec3> = posed(&model, &only(name))
            .iter()
            .zip(rest)
            .map(|(p, q)| *p - *q)
            .collect();
        let dr: Vec<Vec3> = posed(&model, &only(&twin))
            .iter()
            .zip(rest)
            .map(|(p, q)| *p - *q)
            .collect();
        let worst = model
            .rig
            .mirror_pairs
            .iter()
            .map(|&[i, j]| {
                let (a, b) = (dl[i as usize], dr[j as usize]);
                (a - Vec3::new(-b.x, b.y, b.z)).length()
            })
            .fold(0.0, f32::max);
        assert!(worst <= 1e-3 * u, "{name} vs {twin}: {worst} (IOD {u})");
    }
}

#[test]
fn everything_at_full_contraction_with_the_jaw_at_its_limit_is_finite_and_uninverted() {
    let model = generic();
    let mut a = Animator::new(&model).unwrap();
    let e = Expression {
        muscles: model
            .rig
            .muscles
            .iter()
            .map(|m| (m.name().to_string(), 1.0))
            .collect(),
        jaw_deg: model.rig.jaw.max_open_deg,
        eyelids: 1.0,
    };
    a.set_expression(&e).unwrap();
    a.solve_equilibrium();
    assert!(a.skin_positions().iter().all(|p| p.is_finite()));
    assert_eq!(a.skin().inverted_triangles(), 0);
    let posed = a.posed();
    assert!(posed.teeth_lower.positions.iter().all(|p| p.is_finite()));
}

#[test]
fn every_built_in_expression_settles_without_inverted_triangles() {
    let model = generic();
    let mut a = Animator::new(&model).unwrap();
    for name in facefit::sim::expression::EXPRESSION_NAMES {
        a.skin_mut().reset();
        a.set_expression(&facefit::sim::expression::require(name).unwrap())
            .unwrap();
        let r = a.solve_equilibrium();
        assert!(r.converged, "{name}: {r:?}");
        assert_eq!(a.skin().inverted_triangles(), 0, "{name}");
    }
}

/// The lids and the skin around the eyes slide over the eyeballs but never sink into them: under
/// every built-in expression (the smile's orbicularis oculi used to draw the lower lids and the outer
/// corners through the eyeballs, whose white and iris showed through the skin in renders).
#[test]
fn no_expression_pushes_the_skin_into_an_eyeball() {
    let model = generic();
    let iod = iod(&model);
    let mut a = Animator::new(&model).unwrap();
    let rest = model.skin.positions.clone();
    let mut worst = (0.0f32, "");
    for name in facefit::sim::expression::EXPRESSION_NAMES {
        a.skin_mut().reset();
        a.set_expression(&facefit::sim::expression::require(name).unwrap())
            .unwrap();
        assert!(a.solve_equilibrium().converged, "{name}");
        for eye in &model.rig.eyes {
            let centre = Vec3::from(eye.centre);
            for (p, q) in a.skin_positions().iter().zip(&rest) {
                // Skin that starts outside the eyeball (all of it on the generic) must stay there.
                if q.distance(centre) >= eye.radius {
                    let depth = eye.radius - p.distance(centre);
                    if depth > worst.0 {
                        worst = (depth, name);
                    }
                }
            }
        }
    }
    println!("deepest: {:.4} mm under {}", worst.0, worst.1);
    assert!(
        worst.0 <= 1e-3 * iod,
        "{}: the skin sinks {:.3} mm into an eyeball",
        worst.1,
        worst.0
    );
}
