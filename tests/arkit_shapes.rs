//! ARKit's blendshapes made by the muscle model (`assets/arkit.json`, `sim::arkit`): on the generic
//! they carry the exact names, each moves its region the way its name says, and each Left/Right pair
//! is a mirror image; `facefit export --morph-targets arkit` writes them by name.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

use facefit::model::FaceModel;
use facefit::sim::bake::{bake, ShapeSet};
use glam::Vec3;

/// The 31 shapes every ARKit-driven rig needs (eyes, jaw, mouth, brows, cheeks, nose).
const CORE: [&str; 31] = [
    "eyeBlinkLeft",
    "eyeBlinkRight",
    "eyeSquintLeft",
    "eyeSquintRight",
    "eyeWideLeft",
    "eyeWideRight",
    "jawOpen",
    "mouthClose",
    "mouthFunnel",
    "mouthPucker",
    "mouthSmileLeft",
    "mouthSmileRight",
    "mouthFrownLeft",
    "mouthFrownRight",
    "mouthStretchLeft",
    "mouthStretchRight",
    "mouthPressLeft",
    "mouthPressRight",
    "mouthLowerDownLeft",
    "mouthLowerDownRight",
    "mouthUpperUpLeft",
    "mouthUpperUpRight",
    "browDownLeft",
    "browDownRight",
    "browInnerUp",
    "browOuterUpLeft",
    "browOuterUpRight",
    "cheekSquintLeft",
    "cheekSquintRight",
    "noseSneerLeft",
    "noseSneerRight",
];

fn generic() -> FaceModel {
    facefit::model::folder::load_model(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/generic"
    )))
    .unwrap()
}

/// Each vertex's mirror image across x = 0 (the generic is mirrored by construction).
fn mirror_map(positions: &[Vec3]) -> Vec<usize> {
    positions
        .iter()
        .map(|p| {
            let m = Vec3::new(-p.x, p.y, p.z);
            (0..positions.len())
                .min_by(|&a, &b| {
                    positions[a]
                        .distance_squared(m)
                        .total_cmp(&positions[b].distance_squared(m))
                })
                .unwrap()
        })
        .collect()
}

#[test]
fn the_generic_gets_every_core_shape_mirrored_and_moving_the_right_way() {
    let model = generic();
    let baked = bake(&model, ShapeSet::Arkit).unwrap();
    let delta: BTreeMap<&str, Vec<Vec3>> = baked
        .shapes
        .iter()
        .map(|s| {
            let d = s.skin.iter().zip(&baked.neutral).map(|(p, n)| *p - *n);
            (s.name.as_str(), d.collect())
        })
        .collect();
    for name in CORE {
        assert!(delta.contains_key(name), "{name} is missing");
    }
    let iod = facefit::sim::animator::Animator::new(&model).unwrap().iod();
    for (name, d) in &delta {
        let moved = d.iter().map(|v| v.length()).fold(0.0f32, f32::max);
        assert!(moved > 0.01 * iod, "{name} moves the skin only {moved} mm");
    }

    // Left/Right pairs are mirror images: the right shape, mirrored, is the left one within 5 %.
    let mirror = mirror_map(&model.skin.positions);
    let flip = |v: Vec3| Vec3::new(-v.x, v.y, v.z);
    let mut asymmetric = Vec::new();
    for (name, left) in &delta {
        if name.ends_with("Right") {
            continue;
        }
        // An unpaired shape (jawOpen, mouthPucker) is its own mirror image.
        let stem = name.strip_suffix("Left").unwrap_or(name);
        let right = delta.get(format!("{stem}Right").as_str()).unwrap_or(left);
        let (mut diff, mut norm) = (0.0f64, 0.0f64);
        for (v, l) in left.iter().enumerate() {
            let r = flip(right[mirror[v]]);
            diff += f64::from((*l - r).length_squared());
            norm += f64::from(l.length_squared());
        }
        let relative = (diff / norm).sqrt();
        println!("{stem}: {:.1} % from mirror images", 100.0 * relative);
        if relative >= 0.05 {
            asymmetric.push(format!("{stem} {:.1} %", 100.0 * relative));
        }
    }
    assert!(
        asymmetric.is_empty(),
        "Left and Right differ from mirror images: {asymmetric:?}"
    );

    // The subject's left is +x: the left blink moves lid skin at +x, downwards.
    let skin = &model.skin;
    let most_moved = |d: &[Vec3]| {
        (0..d.len())
            .max_by(|&a, &b| d[a].length().total_cmp(&d[b].length()))
            .unwrap()
    };
    let v = most_moved(&delta["eyeBlinkLeft"]);
    assert!(
        skin.positions[v].x > 0.0,
        "eyeBlinkLeft moves the right eye"
    );
    assert!(
        delta["eyeBlinkLeft"][v].y < 0.0,
        "eyeBlinkLeft raises a lid"
    );
    // A smile lifts that mouth corner; jawOpen lowers the chin; browInnerUp raises the brows.
    let point_delta =
        |shape: &str, sp: &facefit::geom::SurfacePoint| sp.position(&delta[shape], &skin.triangles);
    let corner = &model.rig.landmarks["mouth_left"];
    let lift = point_delta("mouthSmileLeft", corner);
    assert!(lift.y > 0.01 * iod && lift.x > 0.0, "smile: {lift}");
    let other = point_delta("mouthSmileLeft", &model.rig.landmarks["mouth_right"]);
    assert!(
        other.length() < 0.5 * lift.length(),
        "the left smile moves the right corner {other}"
    );
    let chin = point_delta("jawOpen", &model.rig.evaluation_points["gnathion"]);
    assert!(chin.y < -0.05 * iod, "jawOpen: the chin moves {chin}");
    let frown = point_delta("mouthFrownLeft", corner);
    assert!(frown.y < 0.0, "frown: {frown}");
    let brow = point_delta("browInnerUp", &model.rig.evaluation_points["left_brow_mid"]);
    assert!(brow.y > 0.0, "browInnerUp: {brow}");
}

#[test]
fn export_writes_the_arkit_names_into_the_gltf() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("arkit.glb");
    let run = Command::new(env!("CARGO_BIN_EXE_facefit"))
        .args(["--quiet", "export", "--model"])
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/generic"))
        .arg("--out")
        .arg(&out)
        .args(["--morph-targets", "arkit"])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let glb = std::fs::read(&out).unwrap();
    // GLB: 12-byte header, then the JSON chunk (length, type, data).
    let length = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let json: serde_json::Value = serde_json::from_slice(&glb[20..20 + length]).unwrap();
    let skin = json["meshes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["extras"]["targetNames"].is_array())
        .expect("a mesh with target names");
    let names: Vec<&str> = skin["extras"]["targetNames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    for name in CORE {
        assert!(names.contains(&name), "{name} not in {names:?}");
    }
    let made = facefit::sim::arkit::ArkitShapes::bundled()
        .unwrap()
        .made()
        .count();
    assert_eq!(names.len(), made);
    // Engines play ARKit weights by name and turn no jaw node: the lower teeth carry the same
    // targets, and jawOpen lowers them.
    let (document, buffers, _) = gltf::import_slice(&glb).unwrap();
    let teeth = document
        .meshes()
        .find(|m| m.name() == Some("teeth_lower"))
        .expect("the lower teeth");
    let teeth_names: serde_json::Value =
        serde_json::from_str(teeth.extras().as_ref().expect("extras").get()).unwrap();
    assert_eq!(teeth_names["targetNames"], skin["extras"]["targetNames"]);
    let primitive = teeth.primitives().next().unwrap();
    let reader = primitive.reader(|b| Some(&buffers[b.index()]));
    let jaw = names.iter().position(|n| *n == "jawOpen").unwrap();
    let (deltas, _, _) = reader.read_morph_targets().nth(jaw).unwrap();
    let mean_dy = {
        let d: Vec<[f32; 3]> = deltas.unwrap().collect();
        d.iter().map(|v| v[1]).sum::<f32>() / d.len() as f32
    };
    assert!(
        mean_dy < -0.003,
        "jawOpen moves the lower teeth {mean_dy} m in y"
    );
    // With an animation script there is nothing to key the ARKit weights by: refused, one line.
    let clip = dir.path().join("clip.json");
    std::fs::write(
        &clip,
        r#"{"format": "facefit-animation/1", "fps": 30, "keyframes": [{"time": 0, "expression": "neutral"}]}"#,
    )
    .unwrap();
    let run = Command::new(env!("CARGO_BIN_EXE_facefit"))
        .args(["--quiet", "export", "--model"])
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/generic"))
        .arg("--out")
        .arg(dir.path().join("clip.glb"))
        .args(["--morph-targets", "arkit", "--animation"])
        .arg(&clip)
        .output()
        .unwrap();
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("arkit"), "{err}");
}
