//! Shared by the pipeline and rig targets: the bundled generic, a small synthetic scan of it built once
//! per process, and the check every successful adaptation must pass.

#![allow(dead_code)]

use std::path::PathBuf;
use std::sync::OnceLock;

use facefit::adapt::{Adapted, TargetLandmarks};
use facefit::io::landmarks::LANDMARK_NAMES;
use facefit::model::FaceModel;
use facefit::synth::options::SynthOptions;
use glam::{Vec2, Vec3};

/// The bundled generic folder.
pub fn generic_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/generic"))
}

/// The bundled generic, loaded once.
pub fn generic() -> &'static FaceModel {
    static MODEL: OnceLock<FaceModel> = OnceLock::new();
    MODEL.get_or_init(|| {
        facefit::model::folder::load_model(&generic_dir())
            .unwrap_or_else(|e| panic!("cannot load the bundled generic: {e}"))
    })
}

/// A small synthetic scan (10k triangles, holes, a little noise, a random pose) with its true
/// landmark pixels and 3D points.
pub struct Scene {
    /// The scan.
    pub scan: facefit::geom::TriMesh,
    /// The reflectance image's size.
    pub image_size: (u32, u32),
    /// The six true pixels, `LANDMARK_NAMES` order.
    pub pixels: [Vec2; 6],
    /// The six true 3D landmarks, scan coordinates.
    pub points: [Vec3; 6],
    /// The true IOD in scan units.
    pub iod: f32,
}

/// The scene, built once.
pub fn scene() -> &'static Scene {
    static SCENE: OnceLock<Scene> = OnceLock::new();
    SCENE.get_or_init(|| {
        let options = SynthOptions {
            seed: 7,
            triangles: facefit::synth::options::MIN_TRIANGLES,
            noise_mm: 0.1,
            holes: true,
            pose: facefit::synth::options::Pose::Random,
            ..SynthOptions::default()
        };
        let synth = facefit::synth::generate(&options);
        let px = |n: &str| Vec2::from_array(synth.landmarks.pixels[n]);
        let pt = |n: &str| Vec3::from_array(synth.truth.landmarks3d[n]);
        let image = synth
            .landmarks
            .image
            .as_ref()
            .unwrap_or_else(|| panic!("the synthetic landmarks have no image"));
        Scene {
            image_size: (image.width, image.height),
            pixels: LANDMARK_NAMES.map(px),
            points: LANDMARK_NAMES.map(pt),
            iod: synth.truth.iod().unwrap_or(1.0),
            scan: synth.scan,
        }
    })
}

fn finite_points(what: &str, points: &[Vec3]) {
    if let Some(i) = points.iter().position(|p| !p.is_finite()) {
        panic!("{what}: point {i} is {:?} in an Ok result", points[i]);
    }
}

/// Every number a user gets from a successful adaptation is finite.
pub fn check_finite(adapted: &Adapted) {
    let m = &adapted.model;
    finite_points("skin", &m.skin.positions);
    finite_points("skull", &m.skull.positions);
    finite_points("jaw", &m.jaw.positions);
    finite_points("eyes", &m.eyes.positions);
    finite_points("teeth_upper", &m.teeth_upper.positions);
    finite_points("teeth_lower", &m.teeth_lower.positions);
    if let Some(uvs) = &m.skin.uvs {
        assert!(uvs.iter().all(|u| u.is_finite()), "skin UVs not finite");
    }
    let rig = serde_json::to_value(&m.rig.muscles).unwrap_or_default();
    assert!(
        !has_null(&rig),
        "a muscle parameter is not finite (serialised as null)"
    );
    assert!(m
        .rig
        .jaw
        .pivot
        .iter()
        .chain(&m.rig.jaw.axis)
        .all(|v| v.is_finite()));
    for eye in &m.rig.eyes {
        assert!(eye.centre.iter().all(|v| v.is_finite()) && eye.radius.is_finite());
    }
}

/// NaN and infinities serialise as `null`; muscles have no optional numbers, only `mirror` names.
fn has_null(v: &serde_json::Value) -> bool {
    match v {
        serde_json::Value::Null => true,
        serde_json::Value::Array(a) => a.iter().any(has_null),
        serde_json::Value::Object(o) => o.iter().any(|(k, v)| k != "mirror" && has_null(v)),
        _ => false,
    }
}

/// Pixel landmarks as the CLI would pass them.
pub fn pixel_target(pixels: [Vec2; 6]) -> TargetLandmarks {
    TargetLandmarks::Pixels {
        pixels,
        image_size: scene().image_size,
    }
}
