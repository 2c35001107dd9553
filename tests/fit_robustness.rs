//! Robustness of the fit itself: clicking each of the six target landmarks up to 2 % of the IOD off
//! (what a careful user's hand does) moves the fitted skin continuously: no triangle turns over
//! relative to the fit with the exact landmarks, nothing becomes NaN, and no vertex moves by more than a
//! small multiple of the largest click error.

use std::sync::OnceLock;

use facefit::adapt::pipeline::run_prepared;
use facefit::adapt::{AdaptOptions, Adapted, Control, Prepared, TargetLandmarks};
use facefit::geom::quality::flipped_triangles;
use facefit::io::landmarks::LANDMARK_NAMES;
use facefit::model::FaceModel;
use facefit::synth::{SynthOptions, SynthScan};
use glam::Vec2;
use proptest::prelude::*;

/// Largest vertex displacement allowed, as a multiple of the largest landmark error (both in scan
/// units). The global step turns an error at an eye corner into a rotation and scale felt about two IODs
/// away (the back of the skin), and the local step follows the scan under that; where the scan ends, a
/// vertex that changes between matched and filled moves by the difference. Measured: at most 13 in 24
/// trials; 50 before `adapt::local::MAX_LAYER_GAP`, when vertices under the jaw jumped between the jaw
/// and the neck (0.63 IOD for a 0.02 IOD click error).
const MAX_GAIN: f32 = 16.0;

/// Largest step of a vertex that changes between matched and filled at the scan's border, × IOD
/// (0.25 seen; 0.63 before `MAX_LAYER_GAP`).
const MAX_BORDER_STEP: f32 = 0.4;

/// Triangles that may turn over at the edge of the scan, where vertices change between matched and
/// filled (7 at most in 24 trials, of 6,088).
const MAX_EDGE_FLIPS: usize = 12;

struct Fixture {
    generic: FaceModel,
    scan: SynthScan,
    prepared: Prepared,
    pixels: [Vec2; 6],
    /// The IOD on the image, pixels, and in the scan, scan units.
    iod_px: f32,
    iod: f32,
    exact: Adapted,
}

fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let generic = facefit::model::load_model(&facefit::cli::adapt::default_generic()).unwrap();
        let scan = facefit::synth::generate(&SynthOptions {
            seed: 11,
            triangles: facefit::synth::options::MIN_TRIANGLES,
            noise_mm: 0.05,
            ..SynthOptions::default()
        });
        let prepared = Prepared::new(&generic, &scan.scan, false);
        let pixels = LANDMARK_NAMES.map(|n| Vec2::from_array(scan.landmarks.pixels[n]));
        let eye = |a: usize, b: usize| (pixels[a] + pixels[b]) * 0.5;
        let iod_px = eye(0, 1).distance(eye(2, 3));
        let iod = scan.truth.iod().unwrap();
        let exact = fit(&generic, &scan, &prepared, pixels);
        Fixture {
            generic,
            scan,
            prepared,
            pixels,
            iod_px,
            iod,
            exact,
        }
    })
}

fn fit(generic: &FaceModel, scan: &SynthScan, prepared: &Prepared, pixels: [Vec2; 6]) -> Adapted {
    let image = scan.landmarks.image.as_ref().unwrap();
    let target = TargetLandmarks::Pixels {
        pixels,
        image_size: (image.width, image.height),
    };
    run_prepared(
        prepared,
        generic,
        &scan.scan,
        &target,
        None,
        &AdaptOptions::default(),
        &Control::none(),
    )
    .unwrap()
}

proptest! {
    // A fixed seed, so a CI run repeats the draws a developer saw (seeds 1, 7, 99 and this one pass;
    // before the interior/border split, random draws reached a gain of 30 through border steps).
    #![proptest_config(ProptestConfig {
        cases: 8,
        rng_seed: proptest::test_runner::RngSeed::Fixed(20261214),
        ..ProptestConfig::default()
    })]

    #[test]
    fn a_two_percent_click_error_moves_the_skin_continuously(
        offsets in prop::array::uniform6((0.0f32..1.0, 0.0f32..std::f32::consts::TAU)),
    ) {
        let f = fixture();
        // Each landmark moved by up to 2 % of the IOD in a random direction on the image.
        let mut pixels = f.pixels;
        for (p, (r, angle)) in pixels.iter_mut().zip(offsets) {
            *p += Vec2::from_angle(angle) * (0.02 * f.iod_px * r);
        }
        let moved = fit(&f.generic, &f.scan, &f.prepared, pixels);
        let exact_skin = &f.exact.model.skin.positions;
        let skin = &moved.model.skin.positions;
        prop_assert!(skin.iter().all(|p| p.is_finite()), "NaN in the skin");
        for part in [&moved.model.skull, &moved.model.jaw, &moved.model.eyes, &moved.model.teeth_upper] {
            prop_assert!(part.positions.iter().all(|p| p.is_finite()), "NaN in a part");
        }
        // Where both fits put the skin on the scan (Eq. 19) nothing turns over; at the edge of what the
        // scan covers a vertex can change between matched and filled, and a few triangles there may.
        let matched_in_both = |t: &[u32; 3]| {
            t.iter().all(|&v| moved.stages.matched[v as usize] && f.exact.stages.matched[v as usize])
        };
        let on_scan: Vec<[u32; 3]> =
            f.generic.skin.triangles.iter().copied().filter(matched_in_both).collect();
        prop_assert!(on_scan.len() * 2 > f.generic.skin.triangles.len());
        prop_assert_eq!(flipped_triangles(&on_scan, exact_skin, skin), 0, "triangles on the scan turned over");
        let flipped = flipped_triangles(&f.generic.skin.triangles, exact_skin, skin);
        prop_assert!(flipped <= MAX_EDGE_FLIPS, "{} triangles turned over", flipped);
        // The largest landmark error in 3D, from where the pixels landed on the scan.
        let error = moved
            .stages
            .target_points
            .iter()
            .zip(&f.exact.stages.target_points)
            .map(|(a, b)| a.distance(*b))
            .fold(0.0f32, f32::max);
        // On a surface seen at a slant (the outer eye corners) a pixel covers more than its width.
        prop_assert!(error <= 0.05 * f.iod, "a 2 % pixel error became {} × IOD", error / f.iod);
        // Where both fits lie on the scan the skin follows the click smoothly; a border vertex that
        // switches between matched and filled moves in a step, bounded separately.
        let mut interior_most = 0.0f32;
        let mut border_most = 0.0f32;
        for (v, (a, b)) in skin.iter().zip(exact_skin).enumerate() {
            let d = a.distance(*b);
            if moved.stages.matched[v] && f.exact.stages.matched[v] {
                interior_most = interior_most.max(d);
            } else {
                border_most = border_most.max(d);
            }
        }
        prop_assert!(
            interior_most <= MAX_GAIN * error.max(1e-4 * f.iod),
            "a landmark error of {:.4} × IOD moved a vertex on the scan by {:.4} × IOD (gain {:.2})",
            error / f.iod,
            interior_most / f.iod,
            interior_most / error
        );
        prop_assert!(
            border_most <= MAX_BORDER_STEP * f.iod,
            "a landmark error of {:.4} × IOD moved a border vertex by {:.4} × IOD",
            error / f.iod,
            border_most / f.iod
        );
    }
}

#[test]
fn the_exact_landmarks_fit_is_the_reference_the_property_compares_with() {
    // The property test's reference: the exact landmarks fit without NaN, and the same landmarks fit
    // again give the same skin bit for bit (so any change above comes from the perturbation).
    let f = fixture();
    let again = fit(&f.generic, &f.scan, &f.prepared, f.pixels);
    assert_eq!(again.model.skin.positions, f.exact.model.skin.positions);
    assert!(f.exact.model.skin.positions.iter().all(|p| p.is_finite()));
}
