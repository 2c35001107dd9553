//! The warm re-fit (`adapt::warm::run_prepared_warm`): what the editor runs in refined mode while a
//! landmark is dragged must be the refined fit of the landmarks where they now are, as a cold fit
//! computes it.

use facefit::adapt::pipeline::run_prepared;
use facefit::adapt::warm::{run_prepared_warm, WarmStart};
use facefit::adapt::{self, AdaptOptions, Adapted, Method, Prepared, TargetLandmarks};
use facefit::geom::bvh::MeshBvh;
use facefit::io::landmarks::LANDMARK_NAMES;
use facefit::model::keypoints::KeyPoints;
use glam::Vec3;

fn generic() -> facefit::model::FaceModel {
    facefit::model::folder::load_model(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/generic"
    )))
    .expect("the bundled generic loads")
}

fn scan() -> facefit::synth::SynthScan {
    facefit::synth::generate(&facefit::synth::SynthOptions {
        seed: 2,
        triangles: 40_000,
        noise_mm: 0.05,
        holes: true,
        pose: facefit::synth::Pose::Random,
        ..Default::default()
    })
}

/// The scan's six target landmarks as 3D points (as the editor holds them), from the pixels of its
/// landmarks file.
fn target_points(
    g: &facefit::model::FaceModel,
    scan: &facefit::synth::SynthScan,
    options: &AdaptOptions,
) -> [Vec3; 6] {
    let image = scan.landmarks.image.as_ref().unwrap();
    let target = TargetLandmarks::Pixels {
        pixels: LANDMARK_NAMES.map(|n| glam::Vec2::from_array(scan.landmarks.pixels[n])),
        image_size: (image.width, image.height),
    };
    let out = adapt::run(
        g,
        &scan.scan,
        &target,
        None,
        options,
        &adapt::Control::none(),
    )
    .unwrap();
    out.stages.target_points
}

/// `points` with the right mouth corner dragged 1 mm along the scan, away from the left one.
fn drag_mouth_corner(bvh: &MeshBvh, mesh: &facefit::geom::TriMesh, points: [Vec3; 6]) -> [Vec3; 6] {
    let hit = bvh.closest_point(points[4]).unwrap();
    let normal = mesh
        .triangle_normal_scaled(hit.triangle as usize)
        .normalize();
    let outwards = points[4] - points[5];
    let along = (outwards - normal * outwards.dot(normal)).normalize();
    let mut moved = points;
    moved[4] = points[4] + along;
    moved
}

fn refined() -> AdaptOptions {
    AdaptOptions {
        method: Method::Refined,
        ..Default::default()
    }
}

/// Everything but the timings.
fn assert_same_fit(warm: &Adapted, cold: &Adapted, what: &str) {
    assert_eq!(warm.model, cold.model, "{what}: the adapted models differ");
    assert_eq!(warm.stages, cold.stages, "{what}: the stages differ");
    assert_eq!(warm.warnings, cold.warnings, "{what}: the warnings differ");
}

fn largest_vertex_distance(a: &Adapted, b: &Adapted) -> f32 {
    a.model
        .skin
        .positions
        .iter()
        .zip(&b.model.skin.positions)
        .map(|(p, q)| p.distance(*q))
        .fold(0.0, f32::max)
}

#[test]
fn a_warm_refit_after_a_1_mm_drag_is_the_cold_fit_of_the_dragged_landmarks() {
    let g = generic();
    let scan = scan();
    let options = refined();
    let points = target_points(&g, &scan, &options);
    let prepared = Prepared::new(&g, &scan.scan, true);
    let bvh = prepared.scan_bvh.as_ref().unwrap();
    let dragged = drag_mouth_corner(bvh, &scan.scan, points);
    let control = adapt::Control::none();
    let fit = |targets: [Vec3; 6], warm: Option<&WarmStart>| {
        run_prepared_warm(
            &prepared,
            &g,
            &scan.scan,
            &TargetLandmarks::Points3d(targets),
            None,
            &options,
            &control,
            warm,
        )
        .unwrap()
    };
    let (first, start) = fit(points, None);
    let start = start.expect("a refined fit leaves a warm start");
    assert!(start.trace().passes() > 0 && start.trace().solves() > 0);
    // On a fresh `Prepared`: nothing from the fits above is reused.
    let cold = |targets: [Vec3; 6]| {
        let fresh = Prepared::new(&g, &scan.scan, true);
        run_prepared(
            &fresh,
            &g,
            &scan.scan,
            &TargetLandmarks::Points3d(targets),
            None,
            &options,
            &control,
        )
        .unwrap()
    };
    assert_same_fit(&first, &cold(points), "recording fit");

    let (warm, next) = fit(dragged, Some(&start));
    assert!(next.is_some());
    let cold_dragged = cold(dragged);
    // The drag moved the fit (so the replay had something to redo) ...
    let iod = KeyPoints::from_landmarks(&cold_dragged.stages.target_points).iod();
    let moved = largest_vertex_distance(&cold_dragged, &first);
    assert!(moved > 0.005 * iod, "the drag moved the skin by {moved}");
    // ... and the warm re-fit is the cold fit of the dragged landmarks: the same decisions (matches,
    // warnings) and, up to the rounding of the factor updates, the same skin.
    let apart = largest_vertex_distance(&warm, &cold_dragged);
    assert!(
        apart <= 1e-3 * iod,
        "warm and cold differ by {apart} ({iod} IOD)"
    );
    assert_eq!(warm.stages.matched, cold_dragged.stages.matched);
    assert_eq!(warm.warnings, cold_dragged.warnings);
    // The layers that ride on the skin (bones, eyes, teeth) follow it.
    let layers = |a: &Adapted| -> Vec<Vec3> {
        let m = &a.model;
        [&m.skull, &m.jaw, &m.eyes, &m.teeth_upper, &m.teeth_lower]
            .iter()
            .flat_map(|mesh| mesh.positions.iter().copied())
            .collect()
    };
    for (p, q) in layers(&warm).iter().zip(&layers(&cold_dragged)) {
        assert!(p.distance(*q) <= 1e-3 * iod, "{p} against {q}");
    }
}

#[test]
fn a_warm_refit_of_unchanged_landmarks_returns_the_cold_fit_and_a_foreign_start_is_ignored() {
    let g = generic();
    let scan = scan();
    let options = refined();
    let points = target_points(&g, &scan, &options);
    let control = adapt::Control::none();
    let target = TargetLandmarks::Points3d(points);
    let prepared = Prepared::new(&g, &scan.scan, true);
    let run = |prepared: &Prepared, options: &AdaptOptions, warm: Option<&WarmStart>| {
        run_prepared_warm(
            prepared, &g, &scan.scan, &target, None, options, &control, warm,
        )
        .unwrap()
    };
    let (cold, start) = run(&prepared, &options, None);
    let start = start.unwrap();
    let (again, _) = run(&prepared, &options, Some(&start));
    assert_same_fit(&again, &cold, "unchanged landmarks");

    // A start from another scan's `Prepared`, or for other options, is not replayed.
    let other_scan = facefit::synth::generate(&facefit::synth::SynthOptions {
        seed: 3,
        triangles: 20_000,
        ..Default::default()
    });
    let other = Prepared::new(&g, &other_scan.scan, true);
    let (_, foreign) = run_prepared_warm(
        &other,
        &g,
        &other_scan.scan,
        &TargetLandmarks::Points3d(target_points(&g, &other_scan, &options)),
        None,
        &options,
        &control,
        None,
    )
    .unwrap();
    let (ignored, _) = run(&prepared, &options, foreign.as_ref());
    assert_same_fit(&ignored, &cold, "foreign start");
    let stiffer = AdaptOptions {
        refine: adapt::refine::RefineOptions {
            stiffness_end: 3.0,
            ..options.refine.clone()
        },
        ..options.clone()
    };
    let (with_start, _) = run(&prepared, &stiffer, Some(&start));
    let (without, _) = run(&Prepared::new(&g, &scan.scan, true), &stiffer, None);
    assert_same_fit(&with_start, &without, "other options");

    // Paper mode leaves no warm start.
    let paper = AdaptOptions::default();
    let (_, none) = run(&prepared, &paper, Some(&start));
    assert!(none.is_none());
}
