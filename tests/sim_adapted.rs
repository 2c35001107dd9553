//! The same expression on the generic and on the generic adapted to a scan: the adapted face "can
//! be animated immediately with the given muscle parameters" (paper §1, §4), so corresponding
//! vertices must move alike once the adapted displacement is turned and scaled into the generic's
//! frame (`expression_transfer`, DESIGN §5 and §7).

use facefit::adapt::{self, AdaptOptions, TargetLandmarks};
use facefit::geom::TriMesh;
use facefit::io::landmarks::LANDMARK_NAMES;
use facefit::model::shape::FaceParams;
use facefit::model::FaceModel;
use facefit::sim::compare::expression_transfer;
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

/// `generic` adapted to `scan` with `method`.
fn adapt_with(
    generic: &FaceModel,
    scan: &TriMesh,
    target: &TargetLandmarks,
    method: adapt::Method,
) -> FaceModel {
    let options = AdaptOptions {
        method,
        ..Default::default()
    };
    adapt::run(
        generic,
        scan,
        target,
        None,
        &options,
        &adapt::Control::none(),
    )
    .unwrap()
    .model
}

/// The generic's six landmarks, carried into a scan's frame by `to_scan`.
fn landmarks_3d(generic: &FaceModel, to_scan: impl Fn(Vec3) -> Vec3) -> TargetLandmarks {
    let skin = &generic.skin;
    TargetLandmarks::Points3d(
        LANDMARK_NAMES
            .map(|n| to_scan(generic.rig.landmarks[n].position(&skin.positions, &skin.triangles))),
    )
}

/// The six pixels a user clicks on a synthetic scan's reflectance image.
fn clicked_pixels(scan: &facefit::synth::SynthScan) -> TargetLandmarks {
    let image = scan.landmarks.image.as_ref().unwrap();
    TargetLandmarks::Pixels {
        pixels: LANDMARK_NAMES.map(|n| glam::Vec2::from_array(scan.landmarks.pixels[n])),
        image_size: (image.width, image.height),
    }
}

/// `expression_transfer` (DESIGN §5) of `model` against the generic: each built-in expression's
/// relative L2 difference, the adapted displacement turned and scaled into the generic's frame.
fn transfer(generic: &FaceModel, model: &FaceModel) -> Vec<(String, f32)> {
    expression_transfer(generic, model)
        .unwrap()
        .into_iter()
        .map(|(k, v)| (k, v as f32))
        .collect()
}

/// The generic adapted to a midpoint subdivision of its own skin (every generic vertex lies on it,
/// so the fit moves none): the adapted rig must animate exactly as the generic's. Eq. 29 taken in
/// the aligned frame, which Eq. 11 pitches from the generic's, moved orbicularis oculi's epicentre
/// 1.5 mm and shortened its `b` by 16 % here, and the smile moved 7 % differently.
#[test]
fn the_generic_adapted_to_itself_animates_as_the_generic() {
    let g = generic();
    let scan = facefit::geom::subdivide::subdivide_midpoint(&g.skin);
    let m = adapt_with(&g, &scan, &landmarks_3d(&g, |p| p), adapt::Method::Paper);
    assert_eq!(
        m.rig.tissue_anchors.as_ref().map(Vec::len),
        Some(g.skin.positions.len()),
        "the adapted rig carries one tissue anchor per skin vertex"
    );
    // The anchors survive the model folder.
    let dir = tempfile::tempdir().unwrap();
    facefit::model::save_model(dir.path(), &m, &image::RgbImage::new(4, 4)).unwrap();
    let reloaded = facefit::model::load_model(dir.path()).unwrap();
    assert_eq!(reloaded.rig.tissue_anchors, m.rig.tissue_anchors);
    // An anchor off the skull (a skull edited in another tool, say) is named, not simulated.
    let mut broken = m.rig.clone();
    broken.tissue_anchors.as_mut().unwrap()[7].triangle = m.skull.triangles.len() as u32;
    let broken_dir = tempfile::tempdir().unwrap();
    facefit::model::save_model(
        broken_dir.path(),
        &FaceModel {
            rig: broken,
            ..m.clone()
        },
        &image::RgbImage::new(4, 4),
    )
    .unwrap();
    let err = facefit::model::load_model(broken_dir.path())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("rig.json") && err.contains("tissue anchor 7") && err.contains("skull.obj"),
        "{err}"
    );
    for (expression, r) in transfer(&g, &reloaded) {
        println!("{expression}: relative L2 {r:.4}");
        assert!(
            r <= 0.01,
            "{expression}: the self-adapted face moves {:.1} % differently",
            r * 100.0
        );
    }
}

/// A scan in metres, turned and moved away from the origin: the adapted model lives in the scan's
/// frame and units (DESIGN §2), and once its displacements are turned back and divided by its IOD
/// it must move as the generic does. Here the scan is the generic's own skin (subdivided), so any
/// difference is the pipeline's or the simulation's handling of frame and unit.
///
/// Measured: 0.0000 for happiness, surprise, sadness and fear with both methods; disgust 0.011
/// (the outer eye corners, 0.9 mm: a bistable spot); shouting 0.002–0.003; anger 0.001 (paper)
/// and 0.062 (refined). Under orbicularis oris anger's upper lip bunches into one of several
/// equilibria, and rounding-level differences in the fitted skin (0.3 µm here) pick which; its
/// bound is wider for that reason only.
#[test]
fn a_turned_scan_in_metres_animates_as_the_generic() {
    let g = generic();
    let turn = glam::Mat3::from_rotation_y(0.5)
        * glam::Mat3::from_rotation_x(-0.3)
        * glam::Mat3::from_rotation_z(0.2);
    let to_scan = |p: Vec3| turn * p * 0.001 + Vec3::new(0.3, -1.2, 0.7);
    let mut scan = facefit::geom::subdivide::subdivide_midpoint(&g.skin);
    scan.map_positions(to_scan);
    let target = landmarks_3d(&g, to_scan);
    for method in [adapt::Method::Paper, adapt::Method::Refined] {
        let m = adapt_with(&g, &scan, &target, method);
        for (expression, r) in transfer(&g, &m) {
            println!("{method:?} {expression}: relative L2 {r:.4}");
            let bound = if expression == "anger" { 0.1 } else { 0.02 };
            assert!(
                r <= bound,
                "{method:?} {expression}: the turned metre-scale face moves {:.1} % differently",
                r * 100.0
            );
        }
    }
}

/// The generic adapted (refined mode) to a frontal synthetic scan of the face `params` from its six
/// clicked pixels (the scan's triangulation, noise and skin tone are those of seed 5). A frontal
/// scan shares the generic's frame, so the two displacement fields compare as they are.
fn adapted(generic: &FaceModel, params: FaceParams) -> FaceModel {
    let options = facefit::synth::SynthOptions {
        seed: 5,
        triangles: 40_000,
        noise_mm: 0.05,
        ..Default::default()
    };
    let scan = facefit::synth::generate_from(
        &facefit::synth::Person::with_params(params, options.seed),
        &facefit::synth::GenericCharts::of_bundled_generic(),
        &options,
    );
    adapt_with(
        generic,
        &scan.scan,
        &clicked_pixels(&scan),
        adapt::Method::Refined,
    )
}

/// The person of seed 5 (a ±20 % person): the generic's
/// muscle parameters move the adapted face as they move the generic, each expression within 25 %
/// (`expression_transfer`). The same person taken half way from the generic is printed beside it.
/// Anger comes nearest the bound: the lower lip under orbicularis oris, which the sphincter's pull
/// compresses until it bulges forward or rolls in, a buckling whose side the face's shape decides
/// (docs/ACCURACY.md has the figures).
#[test]
fn an_expression_moves_the_adapted_face_like_the_generic_in_iod_units() {
    let g = generic();
    let person = FaceParams::person(5);
    let m = adapted(&g, person.clone());
    let half = adapted(&g, FaceParams::generic().toward(&person, 0.5));
    let mut worst = (0.0f32, String::new());
    for ((expression, r), (_, r_half)) in transfer(&g, &m).into_iter().zip(transfer(&g, &half)) {
        println!("{expression}: relative L2 {r:.3} (half way from the generic: {r_half:.3})");
        if r > worst.0 {
            worst = (r, expression);
        }
    }
    assert!(
        worst.0 <= 0.25,
        "{}: the adapted face moves {:.1} % differently",
        worst.1,
        worst.0 * 100.0
    );
}

/// The generic adapted to a synthetic scan with the paper's method (the CLI's default): along
/// the chin the cylindrical projection leaves sliver triangles (shape quality down to 0.02, the
/// generic's are all ≥ 0.39).
fn adapted_paper(generic: &FaceModel) -> FaceModel {
    // The uniform family's person 1: the figures below (its slivers, the slack valley under its jaw)
    // are that person's.
    let scan = facefit::synth::generate(&facefit::synth::SynthOptions {
        family: facefit::synth::Family::Uniform,
        seed: 1,
        triangles: 60_000,
        ..Default::default()
    });
    adapt_with(
        generic,
        &scan.scan,
        &clicked_pixels(&scan),
        adapt::Method::Paper,
    )
}

/// Frame-by-frame playback (`Animator::step`) of an adapted model stays finite and comes to rest on
/// an equilibrium, over the face the one `solve_equilibrium` finds. It used to blow up within a few
/// frames of any expression that opens the jaw: the anti-inversion barrier on the slivers, and its
/// stiffness, went as `1 / A₀` (see `sim::skin::SLIVER_QUALITY` and `Skin::explicit_step_limit`).
/// 15 s of playback: the skin sliding under the jaw creeps for 10 s or so before it is still.
#[test]
fn playback_of_an_adapted_model_is_finite_and_settles_on_the_equilibrium() {
    let model = adapted_paper(&generic());
    for expression in ["surprise", "happiness"] {
        let mut a = Animator::new(&model).unwrap();
        a.set_expression(&require(expression).unwrap()).unwrap();
        let mut statics = a.clone();
        let report = statics.solve_equilibrium();
        assert!(report.converged, "{expression}: {report:?}");
        let iod = a.iod();
        let apart = |p: &[Vec3], q: &[Vec3]| {
            p.iter()
                .zip(q)
                .map(|(p, q)| p.distance(*q))
                .fold(0.0f32, f32::max)
                / iod
        };
        let (mut early, mut early_speed) = (0.0, 0.0);
        for frame in 1..=900 {
            a.step(1.0 / 60.0);
            assert!(
                a.skin_positions().iter().all(|p| p.is_finite()),
                "{expression}: not finite after frame {frame}"
            );
            if frame == 30 {
                early = apart(&a.skin_positions(), &statics.skin_positions());
                early_speed = a.skin().mean_speed();
            }
        }
        let late = apart(&a.skin_positions(), &statics.skin_positions());
        let rms = (a
            .skin_positions()
            .iter()
            .zip(statics.skin_positions())
            .map(|(p, q)| p.distance_squared(q))
            .sum::<f32>()
            / model.skin.positions.len() as f32)
            .sqrt()
            / iod;
        let late_speed = a.skin().mean_speed();
        // Where the dynamics came to rest is an equilibrium: Newton from there stays put (within
        // 0.01 IOD: it walks 0.4 mm along the flat valley under the jaw), and what still moves
        // creeps at a hundredth of the speed of the first half second (happiness: 1 µm/s).
        let mut settled = a.clone();
        settled.solve_equilibrium();
        let residual = apart(&a.skin_positions(), &settled.skin_positions());
        println!(
            "{expression}: from the equilibrium {early:.2e} IOD at 0.5 s, {late:.2e} at 15 s (RMS \
             {rms:.2e}); mean \
             speed {early_speed:.2e} -> {late_speed:.2e} IOD/s; Newton from there moves it \
             {residual:.2e} IOD; {} substeps in the last frame",
            a.skin().last_substeps()
        );
        assert!(
            late_speed < 1e-2 * early_speed && residual < 1e-2,
            "{expression}: not at rest after 15 s (speed {early_speed} -> {late_speed} IOD/s, \
             {residual} IOD from an equilibrium)"
        );
        // This model has neighbouring minima where its skin is slack: under the jaw, where the
        // scan's neck took no match and the fill placed the skin (surprise: 4.8 mm apart at the
        // worst vertex, and Newton from the resting state walks 0.4 mm along the flat valley) and
        // the outer corner of the left lower lid (happiness: 2.5 mm). Where the dynamics come to
        // rest there depends on the path, and any change of rig or fit moves it (the slivers that
        // used to hold the skin under the jaw kept surprise to 2.4 mm). Over the face the two
        // states agree to a third of a millimetre RMS (0.35 and 0.14 mm).
        assert!(
            late < 0.08 && rms < 6e-3,
            "{expression}: {early} IOD from the equilibrium at 0.5 s, {late} at 15 s (RMS {rms})"
        );
    }
}
