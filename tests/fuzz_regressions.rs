//! Inputs the fuzzers of `fuzz/` found crashing or hanging facefit, kept as regression tests (see
//! docs/RELIABILITY.md). Each must now give an error or a result, never a panic.

use facefit::sim::script::Script;

/// `fuzz/ script`: a keyframe at 3e38 s made `frame_count` overflow (`usize::MAX + 1`; a panic in
/// debug builds, 0 frames in release) and would have asked the animator for ~10^41 frames.
#[test]
fn a_script_lasting_longer_than_any_machine_can_play_is_refused() {
    let text = r#"{"format":"facefit-animation/1","fps":1000,"keyframes":[{"time":0,"eyelids":0},{"time":3e38,"eyelids":1}]}"#;
    let e = Script::parse(text, "long.json").unwrap_err().to_string();
    assert!(e.contains("long.json: keyframe 1"), "{e}");
    assert!(e.contains("longest script"), "{e}");
    // The longest accepted script still counts its frames.
    let text = r#"{"format":"facefit-animation/1","fps":1000,"keyframes":[{"time":0,"eyelids":0},{"time":3600,"eyelids":1}]}"#;
    let s = Script::parse(text, "hour.json").unwrap();
    assert_eq!(s.frame_count(), 3_600_001);
}

/// Seen while writing the `gltf` target: a buffer URI naming a device (`file:///dev/zero`) was read
/// to the end, which never comes, until memory ran out.
#[test]
fn a_gltf_buffer_that_is_a_device_is_refused_not_read_forever() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("device.gltf");
    let json = r#"{"asset": {"version": "2.0"}, "buffers": [{"uri": "file:///dev/zero", "byteLength": 4}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "bufferViews": [{"buffer": 0, "byteLength": 4}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 1, "type": "VEC3", "min": [0, 0, 0], "max": [0, 0, 0]}]}"#;
    std::fs::write(&path, json).unwrap();
    let e = facefit::io::load_mesh(&path).unwrap_err().to_string();
    assert!(
        e.contains("device.gltf") && e.contains("not a regular file"),
        "{e}"
    );
    // A folder is refused the same way.
    std::fs::write(&path, json.replace("file:///dev/zero", ".")).unwrap();
    let e = facefit::io::load_mesh(&path).unwrap_err().to_string();
    assert!(e.contains("not a regular file"), "{e}");
}

/// `fuzz/ pipeline` (a timeout): 3D landmarks 1e34 away from the scan were snapped onto it, because
/// the IOD and distances overflowed `f32` and `distance > 0.02 × inf` is false; the refinement then
/// ran on that nonsense for a minute. They are refused now.
#[test]
fn landmarks_far_beyond_f32_range_are_not_snapped_onto_the_scan() {
    use facefit::adapt::landmarks::{snap_points, LocateError};
    use facefit::geom::bvh::MeshBvh;
    use glam::Vec3;
    let positions = vec![
        Vec3::new(-100.0, -100.0, 0.0),
        Vec3::new(100.0, -100.0, 0.0),
        Vec3::new(100.0, 100.0, 0.0),
        Vec3::new(-100.0, 100.0, 0.0),
    ];
    let bvh = MeshBvh::build(&positions, &[[0, 1, 2], [0, 2, 3]]);
    let mut points = [
        Vec3::new(-45.0, 30.0, 0.0),
        Vec3::new(-15.0, 30.0, 0.0),
        Vec3::new(15.0, 30.0, 0.0),
        Vec3::new(45.0, 30.0, 0.0),
        Vec3::new(-25.0, -35.0, 0.0),
        Vec3::new(25.0, -35.0, 0.0),
    ];
    assert!(snap_points(&bvh, &points).is_ok());
    points[2] = Vec3::new(-2.868_071_6e34, 5.262_661e-13, 1.793_267_5e25);
    points[3] = Vec3::new(-3.6e-26, 7.4e-7, 3.6e-16);
    match snap_points(&bvh, &points) {
        Err(LocateError::FarFromSurface { name, .. }) => assert_eq!(name, "left_eye_inner"),
        other => panic!("expected left_eye_inner refused, got {other:?}"),
    }
    points[2] = Vec3::splat(f32::MAX);
    assert!(snap_points(&bvh, &points).is_err());
}
