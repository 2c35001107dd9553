//! `facefit export` round trips: the GLB read back with the project's own glTF loader has the
//! model's parts where the model has them (in metres), its morph targets are the simulator's
//! equilibria, the jaw node turns the lower teeth as the simulator's jaw does, and `--format obj`
//! writes a folder that loads back as the same model.

use std::path::{Path, PathBuf};
use std::process::Command;

use facefit::cli::export::{run, ExportArgs, FormatArg, TargetsArg};
use facefit::model::{load_model, FaceModel};
use facefit::sim::bake::{bake, ShapeSet};
use facefit::sim::{Animator, Expression};
use glam::{Quat, Vec3};
use serde_json::Value;

fn generic_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/generic"))
}

fn export(model: &Path, out: &Path, targets: TargetsArg, format: FormatArg) {
    run(
        &ExportArgs {
            model: model.to_path_buf(),
            out: out.to_path_buf(),
            morph_targets: targets,
            format,
            animation: None,
            force: false,
        },
        true,
    )
    .unwrap();
}

/// The JSON chunk and the BIN chunk of a GLB.
fn glb_parts(bytes: &[u8]) -> (Value, Vec<u8>) {
    let word = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
    assert_eq!(&bytes[0..4], b"glTF");
    assert_eq!(word(8), bytes.len(), "the header's length is the file's");
    let json_len = word(12);
    let json = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
    let bin_at = 20 + json_len;
    let bin_len = word(bin_at);
    (json, bytes[bin_at + 8..bin_at + 8 + bin_len].to_vec())
}

/// A float VEC3 accessor's values.
fn vec3s(json: &Value, bin: &[u8], accessor: usize) -> Vec<Vec3> {
    let a = &json["accessors"][accessor];
    assert_eq!(a["componentType"], 5126);
    assert_eq!(a["type"], "VEC3");
    let view = &json["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
    let start = view["byteOffset"].as_u64().unwrap_or(0) as usize
        + a["byteOffset"].as_u64().unwrap_or(0) as usize;
    let f = |at: usize| f32::from_le_bytes(bin[at..at + 4].try_into().unwrap());
    (0..a["count"].as_u64().unwrap() as usize)
        .map(|k| {
            let at = start + k * 12;
            Vec3::new(f(at), f(at + 4), f(at + 8))
        })
        .collect()
}

fn max_gap(a: &[Vec3], b: &[Vec3]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(p, q)| p.distance(*q))
        .fold(0.0, f32::max)
}

/// Where `part` sits as a contiguous block of `all` (within `tol`), so the test does not depend on
/// the order in which the loader walks the node tree.
fn find_block(all: &[Vec3], part: &[Vec3], tol: f32) -> Option<usize> {
    (0..=all.len().saturating_sub(part.len()))
        .filter(|&off| all[off].distance(part[0]) <= tol)
        .find(|&off| max_gap(&all[off..off + part.len()], part) <= tol)
}

fn scaled(points: &[Vec3], s: f32) -> Vec<Vec3> {
    points.iter().map(|p| *p * s).collect()
}

/// Checks one exported GLB against its model: parts in metres, morph deltas against a fresh bake,
/// target names and bounds, and the jaw hierarchy.
fn check_glb(model: &FaceModel, glb: &Path, set: ShapeSet) {
    let s = model.rig.mm_per_unit / 1000.0;
    let (lo, hi) = model.skin.bounds().unwrap();
    let extent = hi - lo;
    let tol = 1e-6 * extent.length() * s;

    // 1. Positions, through the project's own loader (glTF is metres: units "m").
    let loaded = facefit::io::load_mesh(glb).unwrap();
    assert_eq!(loaded.units.as_deref(), Some("m"));
    let total = model.skin.vertex_count()
        + model.eyes.vertex_count()
        + model.teeth_upper.vertex_count()
        + model.teeth_lower.vertex_count();
    assert_eq!(loaded.mesh.vertex_count(), total);
    assert!(loaded.texture.is_some(), "the albedo is embedded");
    let skin_m = scaled(&model.skin.positions, s);
    let at = find_block(&loaded.mesh.positions, &skin_m, tol).expect("the skin, in metres");
    let uvs = loaded.mesh.uvs.as_ref().unwrap();
    let model_uvs = model.skin.uvs.as_ref().unwrap();
    for (k, uv) in model_uvs.iter().enumerate() {
        assert!(uv.distance(uvs[at + k]) < 1e-6, "skin UV {k}");
    }
    for part in [&model.eyes, &model.teeth_upper, &model.teeth_lower] {
        // teeth_lower goes through jaw (+pivot) and its own node (−pivot): still where it was.
        assert!(
            find_block(&loaded.mesh.positions, &scaled(&part.positions, s), tol).is_some(),
            "a part of {} vertices is not where the model has it",
            part.vertex_count()
        );
    }

    // 2. Morph targets: named, bounded, and equal to the simulator's equilibria minus neutral.
    let (json, bin) = glb_parts(&std::fs::read(glb).unwrap());
    let skin_mesh = json["meshes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["name"] == "skin")
        .unwrap();
    let baked = bake(model, set).unwrap();
    let names: Vec<&str> = skin_mesh["extras"]["targetNames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    let expected: Vec<&str> = baked.shapes.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, expected);
    let targets = skin_mesh["primitives"][0]["targets"].as_array().unwrap();
    assert_eq!(targets.len(), baked.shapes.len());
    for (target, shape) in targets.iter().zip(&baked.shapes) {
        let a = target["POSITION"].as_u64().unwrap() as usize;
        let deltas = vec3s(&json, &bin, a);
        let want: Vec<Vec3> = shape
            .skin
            .iter()
            .zip(&baked.neutral)
            .map(|(p, n)| (*p - *n) * s)
            .collect();
        assert!(max_gap(&deltas, &want) <= tol, "{} deltas", shape.name);
        let largest = want.iter().map(|d| d.length()).fold(0.0, f32::max);
        assert!(
            largest > 1e-4 * extent.length() * s,
            "{} does nothing",
            shape.name
        );
        let (min, max) = (&json["accessors"][a]["min"], &json["accessors"][a]["max"]);
        for c in 0..3 {
            let lo = deltas.iter().map(|d| d[c]).fold(f32::INFINITY, f32::min);
            let hi = deltas
                .iter()
                .map(|d| d[c])
                .fold(f32::NEG_INFINITY, f32::max);
            assert_eq!(min[c].as_f64().unwrap() as f32, lo, "{} min", shape.name);
            assert_eq!(max[c].as_f64().unwrap() as f32, hi, "{} max", shape.name);
        }
    }

    // 3. The jaw: turning the `jaw` node about its hinge axis puts the lower teeth where the
    // simulator's jaw at that angle puts them.
    let nodes = json["nodes"].as_array().unwrap();
    let node = |name: &str| nodes.iter().find(|n| n["name"] == name).unwrap();
    let v3 = |v: &Value| {
        Vec3::new(
            v[0].as_f64().unwrap() as f32,
            v[1].as_f64().unwrap() as f32,
            v[2].as_f64().unwrap() as f32,
        )
    };
    let jaw = node("jaw");
    let pivot = v3(&jaw["translation"]);
    let axis = v3(&jaw["extras"]["hinge_axis"]);
    let offset = v3(&node("teeth_lower")["translation"]);
    let angle = 12.0f32;
    let turn = Quat::from_axis_angle(axis, angle.to_radians());
    let mut animator = Animator::new(model).unwrap();
    animator
        .set_expression(&Expression {
            jaw_deg: angle,
            ..Default::default()
        })
        .unwrap();
    let want = scaled(&animator.posed().teeth_lower.positions, s);
    let got: Vec<Vec3> = model
        .teeth_lower
        .positions
        .iter()
        .map(|p| pivot + turn * (offset + *p * s))
        .collect();
    assert!(max_gap(&got, &want) <= 1e-5 * extent.length() * s, "jaw");
    let moved = max_gap(&want, &scaled(&model.teeth_lower.positions, s));
    assert!(
        moved > 0.01 * extent.length() * s,
        "the jaw opened by {moved} m"
    );
}

#[test]
fn generic_glb_round_trips_with_expression_targets_and_a_working_jaw() {
    let dir = tempfile::tempdir().unwrap();
    let glb = dir.path().join("generic.glb");
    export(
        &generic_dir(),
        &glb,
        TargetsArg::Expressions,
        FormatArg::Glb,
    );
    let model = load_model(&generic_dir()).unwrap();
    check_glb(&model, &glb, ShapeSet::Expressions);
}

#[test]
fn adapted_synthetic_scan_round_trips_in_metres_with_muscle_targets() {
    let dir = tempfile::tempdir().unwrap();
    let exe = env!("CARGO_BIN_EXE_facefit");
    let scan = dir.path().join("scan");
    let adapted = dir.path().join("adapted");
    let ok = |args: &[&str]| {
        let out = Command::new(exe)
            .args(args)
            .arg("--quiet")
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    let p = |p: &Path| p.to_str().unwrap().to_string();
    ok(&[
        "synth",
        "--out",
        &p(&scan),
        "--seed",
        "5",
        "--triangles",
        "20000",
    ]);
    ok(&[
        "adapt",
        "--scan",
        &p(&scan.join("scan.obj")),
        "--landmarks",
        &p(&scan.join("landmarks.json")),
        "--out",
        &p(&adapted),
    ]);
    let glb = dir.path().join("adapted.glb");
    export(&adapted, &glb, TargetsArg::Muscles, FormatArg::Glb);
    let model = load_model(&adapted).unwrap();
    assert_ne!(
        model.rig.mm_per_unit, 1.0,
        "the test needs a unit conversion"
    );
    check_glb(&model, &glb, ShapeSet::Muscles);
}

#[test]
fn obj_format_writes_a_folder_that_loads_back_as_the_same_model() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("folder");
    export(
        &generic_dir(),
        &out,
        TargetsArg::Expressions,
        FormatArg::Obj,
    );
    let original = load_model(&generic_dir()).unwrap();
    let copy = load_model(&out).unwrap();
    assert_eq!(copy.skin.positions, original.skin.positions);
    assert_eq!(copy.skin.triangles, original.skin.triangles);
    assert_eq!(copy.rig, original.rig);
    assert_eq!(copy.teeth_lower, original.teeth_lower);
    assert_eq!(copy.eyes.positions, original.eyes.positions);
}

#[test]
fn a_glb_export_into_a_folder_says_to_name_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let e = run(
        &ExportArgs {
            model: generic_dir(),
            out: dir.path().to_path_buf(),
            morph_targets: TargetsArg::Expressions,
            format: FormatArg::Glb,
            animation: None,
            force: false,
        },
        true,
    )
    .unwrap_err();
    assert!(format!("{e:#}").contains("is a folder"), "{e:#}");
}

/// A scalar float accessor's values.
fn floats(json: &Value, bin: &[u8], accessor: usize) -> Vec<f32> {
    let a = &json["accessors"][accessor];
    let view = &json["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
    let start = view["byteOffset"].as_u64().unwrap_or(0) as usize;
    let width = if a["type"] == "VEC4" { 4 } else { 1 };
    (0..a["count"].as_u64().unwrap() as usize * width)
        .map(|k| f32::from_le_bytes(bin[start + 4 * k..start + 4 * k + 4].try_into().unwrap()))
        .collect()
}

#[test]
fn an_animation_script_becomes_a_clip_of_target_weights_and_jaw_turns() {
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("clip.json");
    std::fs::write(
        &script,
        r#"{ "format": "facefit-animation/1", "fps": 30, "keyframes": [
             { "time": 0.0, "expression": "neutral" }, { "time": 0.5, "expression": "happiness" },
             { "time": 1.5, "expression": "surprise" } ] }"#,
    )
    .unwrap();
    let glb = dir.path().join("clip.glb");
    let args = |targets| ExportArgs {
        model: generic_dir(),
        out: glb.clone(),
        morph_targets: targets,
        format: FormatArg::Glb,
        animation: Some(script.clone()),
        force: false,
    };
    run(&args(TargetsArg::Expressions), true).unwrap();
    let (json, bin) = glb_parts(&std::fs::read(&glb).unwrap());
    let clip = &json["animations"][0];
    assert_eq!(clip["name"], "clip");
    let sampler = |c: usize| {
        let s = &clip["samplers"][clip["channels"][c]["sampler"].as_u64().unwrap() as usize];
        assert_eq!(s["interpolation"], "LINEAR");
        (
            floats(&json, &bin, s["input"].as_u64().unwrap() as usize),
            floats(&json, &bin, s["output"].as_u64().unwrap() as usize),
        )
    };
    assert_eq!(clip["channels"][0]["target"]["path"], "weights");
    let (times, weights) = sampler(0);
    assert_eq!(times, [0.0, 0.5, 1.5]);
    // 7 targets: happiness is target 0, surprise target 2.
    let key = |k: usize| &weights[7 * k..7 * k + 7];
    assert_eq!(key(0), [0.0; 7]);
    assert_eq!(key(1), [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    assert_eq!(key(2), [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
    // The jaw turns by surprise's opening about the hinge axis at the last key.
    assert_eq!(clip["channels"][1]["target"]["path"], "rotation");
    let (_, q) = sampler(1);
    let last = Quat::from_slice(&q[8..12]);
    let surprise = facefit::sim::expression::by_name("surprise").unwrap();
    assert!((last.angle_between(Quat::IDENTITY).to_degrees() - surprise.jaw_deg).abs() < 1e-3);

    // Raw muscle controls cannot be replayed through expression targets: said before baking.
    std::fs::write(
        &script,
        r#"{ "format": "facefit-animation/1", "fps": 30, "keyframes": [
             { "time": 0.0, "muscles": { "zygomaticus_major_left": 0.7 } } ] }"#,
    )
    .unwrap();
    let e = run(&args(TargetsArg::Expressions), true).unwrap_err();
    assert!(
        format!("{e:#}").contains("--morph-targets muscles"),
        "{e:#}"
    );
    run(&args(TargetsArg::Muscles), true).unwrap();
    let (json, bin) = glb_parts(&std::fs::read(&glb).unwrap());
    let clip = &json["animations"][0];
    let s = &clip["samplers"][0];
    let weights = floats(&json, &bin, s["output"].as_u64().unwrap() as usize);
    let names = json["meshes"][0]["extras"]["targetNames"]
        .as_array()
        .unwrap();
    let k = names
        .iter()
        .position(|n| n == "zygomaticus_major_left")
        .unwrap();
    assert_eq!(weights.len(), names.len());
    assert!((weights[k] - 0.7).abs() < 1e-6);
    assert_eq!(weights.iter().filter(|w| **w != 0.0).count(), 1);
}
