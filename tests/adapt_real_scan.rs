//! Issue 4: `facefit adapt` on a real scan, the Lee Perry-Smith head (`../shared/data/lee-perry-smith/`:
//! eyes closed, an atlas texture, arbitrary units), with the six landmarks placed on a rendered frontal
//! view of it and saved as `points3d` (`assets/real/lee-perry-smith.landmarks.json`). Skipped with a
//! notice when the scan is absent.

use std::path::{Path, PathBuf};

use facefit::adapt::{self, AdaptOptions, Method};
use facefit::geom::bvh::MeshBvh;
use facefit::io::landmarks::LandmarksFile;
use glam::Vec3;

fn scan_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/lee-perry-smith/head.obj")
}

#[test]
fn the_lee_perry_smith_scan_fits_with_its_eyes_covered_and_no_fold_in_refined_mode() {
    let path = scan_path();
    if !path.is_file() {
        println!("skipped: {} is absent", path.display());
        return;
    }
    let scan = facefit::io::mesh::load_mesh(&path).unwrap().mesh;
    let generic = facefit::model::folder::load_model(&facefit::cli::adapt::default_generic())
        .expect("the bundled generic loads");
    let landmarks_path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/real/lee-perry-smith.landmarks.json");
    let file = LandmarksFile::load(&landmarks_path).unwrap();
    let target = facefit::cli::adapt::target_landmarks(&file, &landmarks_path).unwrap();
    let bvh = MeshBvh::from_mesh(&scan);
    for method in [Method::Paper, Method::Refined] {
        let options = AdaptOptions {
            method,
            ..Default::default()
        };
        let adapted = adapt::run(
            &generic,
            &scan,
            &target,
            None,
            &options,
            &adapt::Control::none(),
        )
        .unwrap();
        let report = adapt::report::build_report(&adapted, method, &bvh, None);
        let skin = &adapted.model.skin.positions;
        assert!(
            skin.iter().all(|p| p.is_finite()),
            "{method:?}: NaN in the skin"
        );
        // The head is about 1.23 units between the eye centres: the unit is estimated, and said so.
        assert!(report.mm_per_unit_estimated);
        assert!((report.iod - 1.23).abs() < 0.05, "iod {}", report.iod);
        // Every adapted skin vertex that the scan covers lies on it.
        assert!(
            report.surface_distance_iod.rms < 0.02,
            "{method:?}: surface rms {} x IOD",
            report.surface_distance_iod.rms
        );
        // Auto-placement keeps both eyeballs behind the (closed) lids: no skin vertex in front of an
        // eyeball's centre lies inside it.
        // The scan looks toward +Z (its README), so "into the head" is -Z.
        let back = Vec3::NEG_Z;
        for eye in &adapted.model.rig.eyes {
            let c = Vec3::from_array(eye.centre);
            let inside = skin
                .iter()
                .filter(|&&v| (v - c).dot(back) < 0.0 && v.distance(c) < eye.radius)
                .count();
            assert_eq!(
                inside, 0,
                "{method:?}: skin inside the {} eyeball",
                eye.name
            );
        }
        let clipping = facefit::model::tune::clipping(&adapted.model);
        println!("{method:?}: clipping {:?}", clipping.messages());
        if method == Method::Refined {
            assert!(clipping.parts.is_empty(), "{:?}", clipping.messages());
            assert_eq!(report.flipped_triangles, 0, "refined mode leaves no fold");
            for (name, r) in &report.landmark_residuals_iod {
                assert!(*r < 0.002, "landmark {name} is {r} x IOD off its target");
            }
        }
    }
}
