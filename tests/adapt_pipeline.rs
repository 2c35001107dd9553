//! The adaptation pipeline end to end on the bundled generic and synthetic scans (issue 4, item 7).

use facefit::adapt::{self, AdaptOptions, TargetLandmarks};
use facefit::geom::subdivide::subdivide_midpoint;
use facefit::io::landmarks::LANDMARK_NAMES;
use facefit::model::FaceModel;
use glam::Vec3;

fn generic() -> FaceModel {
    facefit::model::folder::load_model(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/generic"
    )))
    .expect("the bundled generic loads")
}

fn rig_landmarks(model: &FaceModel) -> [Vec3; 6] {
    LANDMARK_NAMES
        .map(|n| model.rig.landmarks[n].position(&model.skin.positions, &model.skin.triangles))
}

#[test]
fn local_adaptation_onto_a_subdivided_copy_of_the_generic_moves_no_vertex() {
    // Every generic vertex is a vertex of its midpoint subdivision, so Eqs. 17–19 must find it exactly.
    let g = generic();
    let scan = subdivide_midpoint(&g.skin);
    let target = TargetLandmarks::Points3d(rig_landmarks(&g));
    let out = adapt::run(&g, &scan, &target, None, &AdaptOptions::default()).unwrap();
    let worst = out
        .model
        .skin
        .positions
        .iter()
        .zip(&g.skin.positions)
        .map(|(a, b)| a.distance(*b))
        .fold(0.0f32, f32::max);
    assert!(worst <= 1e-4, "a vertex moved {worst} mm");
    assert!(out.stages.matched.iter().all(|m| *m));
}
