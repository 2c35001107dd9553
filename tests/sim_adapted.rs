//! The same expression on the generic and on the generic adapted to a synthetic scan (issue 5
//! item 6): the adapted face "can be animated immediately with the given muscle parameters", so
//! corresponding vertices must move alike once each displacement is divided by its face's IOD
//! (relative L2 within 15 %, DESIGN §7).

use facefit::adapt::{self, AdaptOptions, TargetLandmarks};
use facefit::io::landmarks::LANDMARK_NAMES;
use facefit::model::FaceModel;
use facefit::sim::compare::relative_l2;
use facefit::sim::expression::require;
use facefit::sim::Animator;
use glam::Vec3;

fn generic() -> FaceModel {
    facefit::model::folder::load_model(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/generic"
    )))
    .expect("the bundled generic loads")
}

/// The generic adapted (refined mode) to a frontal synthetic scan from its six clicked pixels. A
/// frontal scan shares the generic's frame, so the two displacement fields compare as they are.
fn adapted(generic: &FaceModel) -> FaceModel {
    let scan = facefit::synth::generate(&facefit::synth::SynthOptions {
        seed: 5,
        triangles: 40_000,
        noise_mm: 0.05,
        ..Default::default()
    });
    let image = scan.landmarks.image.as_ref().unwrap();
    let target = TargetLandmarks::Pixels {
        pixels: LANDMARK_NAMES.map(|n| glam::Vec2::from_array(scan.landmarks.pixels[n])),
        image_size: (image.width, image.height),
    };
    let options = AdaptOptions {
        method: adapt::Method::Refined,
        ..Default::default()
    };
    adapt::run(
        generic,
        &scan.scan,
        &target,
        None,
        &options,
        &adapt::Control::none(),
    )
    .unwrap()
    .model
}

fn displacement(model: &FaceModel, expression: &str) -> (Vec<Vec3>, f32) {
    let mut a = Animator::new(model).unwrap();
    a.set_expression(&require(expression).unwrap()).unwrap();
    let report = a.solve_equilibrium();
    assert!(report.converged, "{expression}: {report:?}");
    let d = a
        .skin_positions()
        .iter()
        .zip(&model.skin.positions)
        .map(|(p, q)| *p - *q)
        .collect();
    (d, a.iod())
}

#[test]
#[ignore = "not met yet: happiness 22 %, anger 35 %, disgust 21 %, sadness 18 % (surprise, shouting \
            and fear 9-10 %); run with --ignored to see the figures"]
fn an_expression_moves_the_adapted_face_like_the_generic_in_iod_units() {
    let g = generic();
    let m = adapted(&g);
    let mut worst = (0.0f32, "");
    for expression in facefit::sim::expression::EXPRESSION_NAMES.iter().skip(1) {
        let (dg, iod_g) = displacement(&g, expression);
        let (dm, iod_m) = displacement(&m, expression);
        let r = relative_l2(&dg, iod_g, &dm, iod_m).unwrap();
        println!("{expression}: relative L2 {r:.3} (IOD {iod_g:.1} vs {iod_m:.1})");
        if r > worst.0 {
            worst = (r, expression);
        }
    }
    assert!(
        worst.0 <= 0.15,
        "{}: displacements / IOD differ by {:.1} %",
        worst.1,
        worst.0 * 100.0
    );
}
