//! Issue 4 item 7: a scan in metres, and a turned and moved scan, give the same fit as the frontal scan
//! in millimetres, up to that transform; the report says which unit it assumed.

use facefit::adapt::{self, AdaptOptions, Adapted, TargetLandmarks};
use facefit::geom::bvh::MeshBvh;
use facefit::geom::TriMesh;
use facefit::io::landmarks::LANDMARK_NAMES;
use facefit::model::FaceModel;
use glam::{Mat3, Vec3};

fn generic() -> FaceModel {
    facefit::model::folder::load_model(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/generic"
    )))
    .expect("the bundled generic loads")
}

fn fit(generic: &FaceModel, scan: &TriMesh, target: &TargetLandmarks) -> Adapted {
    adapt::run(
        generic,
        scan,
        target,
        None,
        &AdaptOptions::default(),
        &adapt::Control::none(),
    )
    .expect("the fit runs")
}

/// Largest and RMS distance between two skins, after mapping `b` back with `back`.
fn skin_gap(a: &Adapted, b: &Adapted, back: impl Fn(Vec3) -> Vec3) -> (f32, f32) {
    let (mut max, mut sum) = (0.0f32, 0.0f64);
    let pa = &a.model.skin.positions;
    for (p, q) in pa.iter().zip(&b.model.skin.positions) {
        let d = p.distance(back(*q));
        max = max.max(d);
        sum += (d as f64).powi(2);
    }
    (max, (sum / pa.len() as f64).sqrt() as f32)
}

#[test]
fn a_scan_in_metres_or_turned_fits_like_the_frontal_scan_in_millimetres() {
    let g = generic();
    let synth = facefit::synth::generate(&facefit::synth::SynthOptions {
        seed: 2,
        triangles: 30_000,
        noise_mm: 0.05,
        holes: true,
        pose: facefit::synth::Pose::Frontal,
        ..Default::default()
    });
    let image = synth.landmarks.image.as_ref().unwrap();
    // The same pixels on the same texture map onto every copy (the UVs travel with the vertices).
    let target = TargetLandmarks::Pixels {
        pixels: LANDMARK_NAMES.map(|n| glam::Vec2::from_array(synth.landmarks.pixels[n])),
        image_size: (image.width, image.height),
    };
    let mm = fit(&g, &synth.scan, &target);
    let iod = mm.stages.global.target_iod;

    let mut metres = synth.scan.clone();
    for p in &mut metres.positions {
        *p *= 1e-3;
    }
    let in_metres = fit(&g, &metres, &target);
    let (max, rms) = skin_gap(&mm, &in_metres, |q| q * 1e3);
    assert!(
        max < 0.01 * iod && rms < 1e-3 * iod,
        "metres: max {max} rms {rms} mm (IOD {iod})"
    );

    // Turned 30° about a tilted axis and moved; still facing the reflectance camera's side (+z).
    let turn = Mat3::from_axis_angle(Vec3::new(0.3, 1.0, 0.2).normalize(), 30f32.to_radians());
    let shift = Vec3::new(120.0, -40.0, 310.0);
    let mut turned = synth.scan.clone();
    for p in &mut turned.positions {
        *p = turn * *p + shift;
    }
    let in_turn = fit(&g, &turned, &target);
    let (max, rms) = skin_gap(&mm, &in_turn, |q| turn.transpose() * (q - shift));
    assert!(
        max < 0.01 * iod && rms < 1e-3 * iod,
        "turned: max {max} rms {rms} mm (IOD {iod})"
    );
    assert_eq!(
        mm.stages.matched.iter().filter(|m| !**m).count(),
        in_turn.stages.matched.iter().filter(|m| !**m).count()
    );

    // The report says what it assumed: an unknown unit, estimated as metres from the IOD.
    let bvh = MeshBvh::from_mesh(&metres);
    let report = adapt::report::build_report(&in_metres, adapt::Method::Paper, &bvh, None);
    assert_eq!(report.units, "unknown");
    assert!(report.mm_per_unit_estimated);
    // The estimate assumes the adult mean IOD, so it is off by this person's difference from it, but
    // the same for both copies: a thousand times the millimetre scan's.
    let mm_bvh = MeshBvh::from_mesh(&synth.scan);
    let mm_report = adapt::report::build_report(&mm, adapt::Method::Paper, &mm_bvh, None);
    let ratio = report.mm_per_unit / mm_report.mm_per_unit;
    assert!((ratio / 1000.0 - 1.0).abs() < 1e-4, "{ratio}");
    assert!(
        (mm_report.mm_per_unit - 1.0).abs() < 0.2,
        "{}",
        mm_report.mm_per_unit
    );
    assert!(report
        .warnings
        .iter()
        .any(|w| w.contains("unit is unknown")));
    let named = adapt::report::build_report(&in_metres, adapt::Method::Paper, &bvh, Some("m"));
    assert_eq!(
        (named.mm_per_unit, named.mm_per_unit_estimated),
        (1000.0, false)
    );
}
