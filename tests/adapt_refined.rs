//! The refined mode (optimal-step non-rigid ICP, `adapt::refine`) against the paper mode on a synthetic
//! scan with known answers: what a user of `--method refined` should see.

use facefit::adapt::eval::{evaluate, GroundTruth};
use facefit::adapt::{self, AdaptOptions, Method, TargetLandmarks};
use facefit::io::landmarks::LANDMARK_NAMES;
use glam::Vec3;

fn generic() -> facefit::model::FaceModel {
    facefit::model::folder::load_model(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/generic"
    )))
    .expect("the bundled generic loads")
}

struct Fit {
    correspondence_rms_iod: f64,
    /// The same over the vertices whose truth the scan covers.
    covered_rms_iod: f64,
    surface_rms_iod: f64,
    /// RMS distance to the truth of the vertices the paper's projection found no scan under / IOD.
    unmatched_rms_iod: f64,
    unmatched: usize,
    flipped: usize,
}

fn fit(method: Method, scan: &facefit::synth::SynthScan, g: &facefit::model::FaceModel) -> Fit {
    let image = scan.landmarks.image.as_ref().unwrap();
    let target = TargetLandmarks::Pixels {
        pixels: LANDMARK_NAMES.map(|n| glam::Vec2::from_array(scan.landmarks.pixels[n])),
        image_size: (image.width, image.height),
    };
    let options = AdaptOptions {
        method,
        ..Default::default()
    };
    let out = adapt::run(
        g,
        &scan.scan,
        &target,
        None,
        &options,
        &adapt::Control::none(),
    )
    .unwrap();
    let skin = &out.model.skin;
    assert!(skin.positions.iter().all(|p| p.is_finite()));
    let truth = &scan.truth;
    let eval = evaluate(
        skin,
        &out.model.rig,
        &GroundTruth {
            landmarks3d: &truth.landmarks3d,
            correspondence: &truth.correspondence,
            evaluation_points: &truth.evaluation_points,
            surface: &scan.truth_surface,
            scan: Some(&scan.scan),
        },
    )
    .unwrap();
    let (mut sum, mut unmatched) = (0.0f64, 0usize);
    for ((p, c), m) in skin
        .positions
        .iter()
        .zip(&truth.correspondence)
        .zip(&out.stages.matched)
    {
        if !m {
            sum += (p.distance(Vec3::from_array(*c)) as f64).powi(2);
            unmatched += 1;
        }
    }
    Fit {
        correspondence_rms_iod: eval.correspondence_rms_iod,
        covered_rms_iod: eval.correspondence_rms_iod_covered.unwrap(),
        surface_rms_iod: eval.surface_rms_iod,
        unmatched_rms_iod: (sum / unmatched.max(1) as f64).sqrt() / eval.iod,
        unmatched,
        flipped: facefit::geom::quality::flipped_triangle_ids(
            &skin.triangles,
            &out.stages.global_skin,
            &skin.positions,
        )
        .count(),
    }
}

#[test]
fn refined_mode_puts_vertices_closer_to_where_they_belong_than_the_paper_even_over_holes() {
    let g = generic();
    // The uniform family's person 1, where the paper's cylinder sends the sides of the head off the
    // scan's border (docs/ACCURACY.md); on the realistic family's person 1 refined mode still wins,
    // by less (correspondence 0.059 against 0.066 at 40k triangles).
    let scan = facefit::synth::generate(&facefit::synth::SynthOptions {
        family: facefit::synth::Family::Uniform,
        seed: 1,
        triangles: 40_000,
        noise_mm: 0.05,
        holes: true,
        pose: facefit::synth::Pose::Random,
        ..Default::default()
    });
    let paper = fit(Method::Paper, &scan, &g);
    let refined = fit(Method::Refined, &scan, &g);
    eprintln!(
        "paper: corr {:.4} surf {:.4} unmatched {} at {:.4} flipped {}; refined: corr {:.4} surf {:.4} unmatched at {:.4} flipped {}",
        paper.correspondence_rms_iod,
        paper.surface_rms_iod,
        paper.unmatched,
        paper.unmatched_rms_iod,
        paper.flipped,
        refined.correspondence_rms_iod,
        refined.surface_rms_iod,
        refined.unmatched_rms_iod,
        refined.flipped
    );
    // The scan's holes and border leave the paper's projection vertices with no scan under them.
    assert!(paper.unmatched > 100, "{} unmatched", paper.unmatched);
    assert!(
        refined.correspondence_rms_iod < 0.75 * paper.correspondence_rms_iod,
        "correspondence: refined {} vs paper {}",
        refined.correspondence_rms_iod,
        paper.correspondence_rms_iod
    );
    // Where the scan covers the truth, refined mode's vertices land much nearer their place (the
    // surface figure, scored over the whole region the truth skin covers, counts the holes and the
    // sides the scan never saw, where neither mode knows better).
    assert!(
        refined.covered_rms_iod < 0.6 * paper.covered_rms_iod,
        "covered correspondence: refined {} vs paper {}",
        refined.covered_rms_iod,
        paper.covered_rms_iod
    );
    // Where the scan has holes or ends, the stiffness carries the vertices from their matched
    // neighbours: closer to the truth than the paper's harmonic fill.
    assert!(
        refined.unmatched_rms_iod < paper.unmatched_rms_iod,
        "unmatched vertices: refined {} vs paper {}",
        refined.unmatched_rms_iod,
        paper.unmatched_rms_iod
    );
    assert_eq!(refined.flipped, 0);
}
