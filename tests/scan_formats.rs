//! The same scan as a scanner without colour delivers it: a geometry-only OBJ and a binary STL (a
//! triangle soup the loader welds) both fit from `points3d` landmarks through `facefit adapt`, as
//! closely as the textured original, and keep the generic's neutral albedo.

use std::io::Write as _;
use std::path::Path;
use std::process::Command;

use facefit::io::landmarks::LANDMARK_NAMES;

fn facefit(args: &[&std::ffi::OsStr]) -> std::process::Output {
    let run = Command::new(env!("CARGO_BIN_EXE_facefit"))
        .arg("--quiet")
        .args(args)
        .env_remove("FACEFIT_MAX_TRIANGLES")
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "facefit {args:?}: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    run
}

/// `mesh` as a geometry-only OBJ: `v` and `f` lines, nothing else.
fn write_plain_obj(mesh: &facefit::geom::TriMesh, path: &Path) {
    let mut out = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    for p in &mesh.positions {
        writeln!(out, "v {} {} {}", p.x, p.y, p.z).unwrap();
    }
    for t in &mesh.triangles {
        writeln!(out, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1).unwrap();
    }
}

/// `mesh` as a binary STL: every triangle with its own three corners and its facet normal.
fn write_binary_stl(mesh: &facefit::geom::TriMesh, path: &Path) {
    let mut bytes = vec![0u8; 80];
    bytes[..13].copy_from_slice(b"facefit test ");
    bytes.extend_from_slice(&(mesh.triangles.len() as u32).to_le_bytes());
    for t in 0..mesh.triangles.len() {
        let [a, b, c] = mesh.corners(t);
        let n = (b - a).cross(c - a).normalize_or_zero();
        for v in [n, a, b, c] {
            for x in v.to_array() {
                bytes.extend_from_slice(&x.to_le_bytes());
            }
        }
        bytes.extend_from_slice(&0u16.to_le_bytes());
    }
    std::fs::write(path, bytes).unwrap();
}

#[test]
fn a_geometry_only_obj_and_a_binary_stl_fit_from_points3d_like_the_textured_scan() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let synth = d.join("synth");
    facefit(&[
        "synth".as_ref(),
        "--seed".as_ref(),
        "5".as_ref(),
        "--triangles".as_ref(),
        "40000".as_ref(),
        "--out".as_ref(),
        synth.as_os_str(),
    ]);
    let loaded = facefit::io::mesh::load_mesh(&synth.join("scan.obj")).unwrap();
    // The textured scan is split at its UV seams; the plain files hold the welded surface.
    let source = loaded.mesh.source_vertex.clone();
    let mut plain = loaded.mesh.clone();
    if let Some(source) = source {
        let count = source.iter().max().map_or(0, |&m| m as usize + 1);
        let mut positions = vec![glam::Vec3::ZERO; count];
        for (v, &s) in source.iter().enumerate() {
            positions[s as usize] = loaded.mesh.positions[v];
        }
        plain = facefit::geom::TriMesh::new(
            positions,
            loaded
                .mesh
                .triangles
                .iter()
                .map(|t| t.map(|v| source[v as usize]))
                .collect(),
        );
    }
    write_plain_obj(&plain, &d.join("plain.obj"));
    write_binary_stl(&plain, &d.join("scan.stl"));
    let truth: serde_json::Value =
        serde_json::from_slice(&std::fs::read(synth.join("truth.json")).unwrap()).unwrap();
    let points: serde_json::Map<String, serde_json::Value> = LANDMARK_NAMES
        .iter()
        .map(|n| (n.to_string(), truth["landmarks3d"][n].clone()))
        .collect();
    let landmarks = d.join("points.landmarks.json");
    std::fs::write(
        &landmarks,
        serde_json::json!({ "format": "facefit-landmarks/1", "points3d": points }).to_string(),
    )
    .unwrap();

    let mut errors = Vec::new();
    for scan in [
        synth.join("scan.obj"),
        d.join("plain.obj"),
        d.join("scan.stl"),
    ] {
        let name = scan
            .file_name()
            .unwrap()
            .to_string_lossy()
            .replace('.', "-");
        let out = d.join(format!("adapted-{name}"));
        facefit(&[
            "adapt".as_ref(),
            "--scan".as_ref(),
            scan.as_os_str(),
            "--landmarks".as_ref(),
            landmarks.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
        ]);
        let eval = facefit(&[
            "eval".as_ref(),
            "--adapted".as_ref(),
            out.as_os_str(),
            "--truth".as_ref(),
            synth.join("truth.json").as_os_str(),
        ]);
        let figures: serde_json::Value = serde_json::from_slice(&eval.stdout).unwrap();
        let rms = figures["correspondence_rms_iod"].as_f64().unwrap();
        let report: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("report.json")).unwrap()).unwrap();
        println!("{}: correspondence rms {rms:.4} IOD", scan.display());
        errors.push((rms, report));
    }
    let textured = errors[0].0;
    for (rms, report) in &errors[1..] {
        assert!(
            *rms < 0.15 && (*rms - textured).abs() < 0.005,
            "plain {rms} vs textured {textured}"
        );
        let warnings = report["warnings"].to_string();
        assert!(warnings.contains("no colour"), "{warnings}");
    }
    // The OBJ and the STL are one surface: the welded STL fits the same to within rounding.
    assert!(
        (errors[1].0 - errors[2].0).abs() < 1e-4,
        "{} vs {}",
        errors[1].0,
        errors[2].0
    );
}
