//! The adaptation pipeline end to end on the bundled generic and synthetic scans (issue 4, item 7).

use facefit::adapt::global::TransformF32 as _;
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
    let out = adapt::run(
        &g,
        &scan,
        &target,
        None,
        &AdaptOptions::default(),
        &adapt::Control::none(),
    )
    .unwrap();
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

fn synth_scan(seed: u64, pose: facefit::synth::Pose) -> facefit::synth::SynthScan {
    facefit::synth::generate(&facefit::synth::SynthOptions {
        seed,
        triangles: 40_000,
        noise_mm: 0.05,
        holes: true,
        pose,
        ..Default::default()
    })
}

fn pixel_target(scan: &facefit::synth::SynthScan) -> TargetLandmarks {
    let image = scan.landmarks.image.as_ref().unwrap();
    TargetLandmarks::Pixels {
        pixels: LANDMARK_NAMES.map(|n| glam::Vec2::from_array(scan.landmarks.pixels[n])),
        image_size: (image.width, image.height),
    }
}

#[test]
fn both_modes_fit_a_posed_noisy_scan_with_holes_without_nan_and_refined_is_closer() {
    let g = generic();
    let scan = synth_scan(3, facefit::synth::Pose::Random);
    let bvh = facefit::geom::bvh::MeshBvh::from_mesh(&scan.scan);
    let mut rms = Vec::new();
    for method in [adapt::Method::Paper, adapt::Method::Refined] {
        let options = AdaptOptions {
            method,
            ..Default::default()
        };
        let out = adapt::run(
            &g,
            &scan.scan,
            &pixel_target(&scan),
            None,
            &options,
            &adapt::Control::none(),
        )
        .unwrap();
        assert!(
            out.model.skin.positions.iter().all(|p| p.is_finite()),
            "{method:?}: NaN"
        );
        let report = adapt::report::build_report(&out, method, &bvh, None);
        assert!(
            report.unmatched_vertices > 0,
            "holes and the border leave vertices unmatched"
        );
        muscles_follow_the_skin(&g, &out, report.iod as f32);
        // The lowest triangle quality, recomputed from the model's skin: the report reads the skin
        // it writes, and a fit of this scan has no degenerate triangle.
        let skin = &out.model.skin;
        let worst = skin
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| skin.positions[i as usize].as_dvec3());
                let squares =
                    (b - c).length_squared() + (c - a).length_squared() + (a - b).length_squared();
                4.0 * 3f64.sqrt() * 0.5 * (b - a).cross(c - a).length() / squares
            })
            .fold(1.0f64, f64::min);
        assert!(
            (report.min_triangle_quality - worst).abs() < 1e-4,
            "{method:?}: {} vs {worst}",
            report.min_triangle_quality
        );
        assert!(worst > 0.0 && worst < 1.0, "{method:?}: {worst}");
        rms.push(report.surface_distance_iod.rms);
        if method == adapt::Method::Refined {
            assert_eq!(report.flipped_triangles, 0);
        }
    }
    assert!(rms[1] < rms[0], "refined {} vs paper {}", rms[1], rms[0]);
}

/// Eqs. 21–28 recomputed in the scan's frame from the generic's rig: each insertion keeps its surface
/// point (Eq. 22), and each attachment and sphincter axis point keeps the offset to the skin point above
/// it that it had after the global stage (Eqs. 23–28).
fn muscles_follow_the_skin(generic: &FaceModel, out: &adapt::Adapted, iod: f32) {
    use facefit::io::rig::Muscle;
    let stages = &out.stages;
    let final_skin = stages.refined_skin.as_ref().unwrap_or(&stages.local_skin);
    let triangles = &generic.skin.triangles;
    let expected = |generic_point: [f32; 3], skin: &facefit::geom::SurfacePoint| {
        let global = stages.scan_from_aligned.point(
            stages
                .global
                .aligned_from_generic
                .point(Vec3::from_array(generic_point)),
        );
        let offset = skin.position(&stages.global_skin, triangles) - global;
        skin.position(final_skin, triangles) - offset
    };
    let off = |got: [f32; 3], want: Vec3| Vec3::from_array(got).distance(want) / iod;
    assert_eq!(generic.rig.muscles.len(), out.model.rig.muscles.len());
    for (g, a) in generic.rig.muscles.iter().zip(&out.model.rig.muscles) {
        match (g, a) {
            (Muscle::Linear(g), Muscle::Linear(a)) => {
                assert_eq!(g.insertion, a.insertion, "{}", g.name);
                let e = off(a.attachment, expected(g.attachment, &g.attachment_skin));
                assert!(e < 1e-3, "{}'s attachment is {e} x IOD off Eq. 26", g.name);
            }
            (Muscle::Sphincter(g), Muscle::Sphincter(a)) => {
                for (got, point, skin) in [
                    (a.axis_point_a, g.axis_point_a, &g.axis_point_a_skin),
                    (a.axis_point_b, g.axis_point_b, &g.axis_point_b_skin),
                ] {
                    let e = off(got, expected(point, skin));
                    assert!(e < 1e-3, "{}'s axis point is {e} x IOD off Eq. 28", g.name);
                }
            }
            _ => panic!("muscle kinds differ"),
        }
    }
}

#[test]
fn a_refined_run_reports_its_stages_in_order_and_stops_when_cancelled() {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Mutex;
    let g = generic();
    let scan = subdivide_midpoint(&g.skin);
    let target = TargetLandmarks::Points3d(rig_landmarks(&g));
    let options = AdaptOptions {
        method: adapt::Method::Refined,
        ..AdaptOptions::default()
    };

    // Set before the run: nothing runs.
    let cancel = AtomicBool::new(true);
    let quiet = |_: adapt::Progress| {};
    let out = adapt::run(
        &g,
        &scan,
        &target,
        None,
        &options,
        &adapt::Control::new(&cancel, &quiet),
    );
    assert_eq!(out.err(), Some(adapt::AdaptError::Cancelled));

    // Set while the refinement runs (from its second iteration's report): it stops there, before the
    // muscle stage.
    let cancel = AtomicBool::new(false);
    let seen = Mutex::new(Vec::new());
    let refine_reports = std::sync::atomic::AtomicUsize::new(0);
    let record = |p: adapt::Progress| {
        seen.lock().unwrap().push(p);
        if p.stage == "refine" && refine_reports.fetch_add(1, Ordering::Relaxed) == 1 {
            cancel.store(true, Ordering::Relaxed);
        }
    };
    let out = adapt::run(
        &g,
        &scan,
        &target,
        None,
        &options,
        &adapt::Control::new(&cancel, &record),
    );
    assert_eq!(out.err(), Some(adapt::AdaptError::Cancelled));
    let seen = seen.into_inner().unwrap();
    let stages: Vec<&str> = seen.iter().map(|p| p.stage).collect();
    assert_eq!(
        stages,
        [
            "prepare",
            "landmarks",
            "global",
            "local",
            "refine",
            "refine"
        ],
        "{seen:?}"
    );
    assert!(
        seen.windows(2).all(|w| w[0].fraction <= w[1].fraction),
        "progress never goes back: {seen:?}"
    );

    // Not cancelled: it reaches the end, at 1.
    let cancel = AtomicBool::new(false);
    let last = Mutex::new(None);
    let keep = |p: adapt::Progress| *last.lock().unwrap() = Some(p);
    adapt::run(
        &g,
        &scan,
        &target,
        None,
        &options,
        &adapt::Control::new(&cancel, &keep),
    )
    .expect("the refined run completes");
    assert_eq!(
        *last.lock().unwrap(),
        Some(adapt::Progress {
            fraction: 1.0,
            stage: "done"
        })
    );
}
