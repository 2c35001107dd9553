//! The editor driven through `Command`s alone, no UI: the six scan landmarks placed at the pixels of a
//! synthetic scan's `landmarks.json` give the same fit as `facefit adapt` on the same file, and the
//! clicks pass the same checks as the file's pixels (a scan seen from behind is refused, overlapping UV
//! charts are warned about). Needs a wgpu adapter for the generic's landmark image (lavapipe will do);
//! skipped with a notice without one unless FACEFIT_REQUIRE_GPU is set.
#![cfg(feature = "gui")]

mod app_common;

use std::process::Command as Process;

use facefit::adapt::Method;
use facefit::app::command::Command;
use facefit::app::state::Side;
use facefit::app::{build_session, Editor, SessionSource};
use facefit::io::landmarks::{LandmarksFile, LANDMARK_NAMES};
use facefit::synth::{GenericCharts, SynthOptions, SynthScan};
use glam::{Vec2, Vec3};

/// A synthetic scan (seed 3, 20k triangles), edited by `edit`, written to `dir`.
fn write_scan(dir: &std::path::Path, edit: impl FnOnce(&mut SynthScan)) -> SynthScan {
    let options = SynthOptions {
        seed: 3,
        triangles: 20_000,
        ..SynthOptions::default()
    };
    let mut scan = facefit::synth::generate_with(&GenericCharts::of_family(), &options);
    edit(&mut scan);
    facefit::synth::write_scan(dir, &scan).expect("the scan is written");
    scan
}

/// `facefit adapt` (paper mode) on the scan and landmarks written to `dir`.
fn cli_adapt(dir: &std::path::Path) -> std::process::Output {
    Process::new(env!("CARGO_BIN_EXE_facefit"))
        .args(["--quiet", "adapt", "--scan"])
        .arg(dir.join("scan.obj"))
        .arg("--landmarks")
        .arg(dir.join("landmarks.json"))
        .arg("--out")
        .arg(dir.join("cli"))
        .output()
        .expect("facefit runs")
}

/// The editor on the scan written to `dir`, with its six pixels placed by commands (Live on, paper
/// mode: the sixth runs the fit).
fn editor_on(
    render_state: &egui_wgpu::RenderState,
    dir: &std::path::Path,
    scan: &SynthScan,
) -> Editor {
    let source = SessionSource::Scan {
        scan: dir.join("scan.obj"),
        texture: None,
        generic: facefit::app::loader::bundled_generic(),
    };
    let session =
        build_session(&app_common::gpu_of(render_state), &source).expect("the scan opens");
    let mut editor = Editor::new(session);
    editor
        .apply(Command::SetMethod(Method::Paper), 0.0)
        .unwrap();
    for (index, name) in LANDMARK_NAMES.iter().enumerate() {
        let [x, y] = scan.landmarks.pixels[*name];
        let place = Command::PlaceLandmark {
            side: Side::Scan,
            index,
            pixel: Vec2::new(x, y),
            dragging: false,
            screen: None,
        };
        editor.apply(place, 0.0).expect("the pixel is on the scan");
    }
    editor
}

#[test]
fn six_landmarks_placed_by_commands_fit_as_the_cli_does() {
    let Some(render_state) = app_common::render_state("app_commands") else {
        return;
    };
    let dir = tempfile::tempdir().expect("a temp dir");
    let scan = write_scan(dir.path(), |_| {});
    let landmarks = LandmarksFile::load(&dir.path().join("landmarks.json"))
        .expect("synth writes pixel landmarks");
    assert_eq!(landmarks.pixels, scan.landmarks.pixels);

    // The command line on the scan and its landmarks file.
    let run = cli_adapt(dir.path());
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let cli =
        facefit::model::folder::load_model(&dir.path().join("cli")).expect("the CLI's model loads");

    // The editor on the same scan, the same pixels given as commands.
    let editor = editor_on(&render_state, dir.path(), &scan);
    // Live is on: the sixth landmark ran paper mode inline.
    assert!(editor.reached_muscles(), "{:?}", editor.notices());
    let fitted = editor.adapted_model().expect("a fitted model");

    let iod = scan.truth.iod().expect("the truth has an IOD");
    let (a, b) = (&fitted.skin.positions, &cli.skin.positions);
    assert_eq!(a.len(), b.len());
    let worst = a
        .iter()
        .zip(b)
        .map(|(p, q)| p.distance(*q))
        .fold(0.0f32, f32::max);
    assert!(
        worst < 1e-4 * iod,
        "the editor's fit departs from the CLI's by {worst} (IOD {iod})"
    );
}

#[test]
fn a_scan_seen_from_behind_is_refused_by_the_editor_as_by_the_cli() {
    let Some(render_state) = app_common::render_state("app_commands") else {
        return;
    };
    // Half a turn about y with the image mirrored to match: every pixel lands on surface that faces
    // away from the reflectance camera.
    let dir = tempfile::tempdir().expect("a temp dir");
    let scan = write_scan(dir.path(), |s| {
        for p in &mut s.scan.positions {
            *p = Vec3::new(-p.x, p.y, -p.z);
        }
        for uv in s.scan.uvs.as_mut().expect("synth scans have UVs") {
            uv.x = 1.0 - uv.x;
        }
        let w = s.reflectance.width() as f32;
        for pixel in s.landmarks.pixels.values_mut() {
            pixel[0] = w - pixel[0];
        }
        image::imageops::flip_horizontal_in_place(&mut s.reflectance);
    });
    let needle = "faces away from the reflectance camera";
    let run = cli_adapt(dir.path());
    assert!(!run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains(needle));
    let editor = editor_on(&render_state, dir.path(), &scan);
    assert!(!editor.reached_muscles());
    assert!(
        editor.notices().iter().any(|n| n.text.contains(needle)),
        "{:?}",
        editor.notices()
    );
}

#[test]
fn overlapping_uv_charts_are_warned_about_by_the_editor_as_by_the_cli() {
    let Some(render_state) = app_common::render_state("app_commands") else {
        return;
    };
    // A second, inward-facing copy of the scan far behind it, on the same texture coordinates (an
    // atlas whose charts overlap): each pixel holds two surface points; the one facing the camera is
    // taken.
    let dir = tempfile::tempdir().expect("a temp dir");
    let scan = write_scan(dir.path(), |s| {
        let mesh = &mut s.scan;
        let n = mesh.positions.len() as u32;
        let back = mesh
            .positions
            .iter()
            .map(|p| p.z)
            .fold(f32::INFINITY, f32::min)
            - 50.0;
        let copies: Vec<Vec3> = mesh
            .positions
            .iter()
            .map(|p| Vec3::new(p.x, p.y, 2.0 * back - p.z))
            .collect();
        mesh.positions.extend(copies);
        let flipped: Vec<[u32; 3]> = mesh
            .triangles
            .iter()
            .map(|&[a, b, c]| [a + n, c + n, b + n])
            .collect();
        mesh.triangles.extend(flipped);
        let uvs = mesh.uvs.as_mut().expect("synth scans have UVs");
        uvs.extend_from_within(..);
        if let Some(normals) = mesh.normals.as_mut() {
            let copied: Vec<Vec3> = normals.iter().map(|n| Vec3::new(n.x, n.y, -n.z)).collect();
            normals.extend(copied);
        }
        if let Some(colors) = mesh.colors.as_mut() {
            colors.extend_from_within(..);
        }
        if let Some(source) = mesh.source_vertex.as_mut() {
            source.extend_from_within(..);
        }
    });
    let run = cli_adapt(dir.path());
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let report: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("cli/report.json")).expect("report.json"),
    )
    .expect("report.json parses");
    let cli_warned: Vec<String> = report["warnings"]
        .as_array()
        .expect("warnings")
        .iter()
        .filter_map(|w| w.as_str())
        .filter(|w| w.contains("overlapping charts"))
        .map(str::to_owned)
        .collect();
    assert_eq!(cli_warned.len(), 6, "{cli_warned:?}");
    let editor = editor_on(&render_state, dir.path(), &scan);
    assert!(editor.reached_muscles(), "{:?}", editor.notices());
    for warning in &cli_warned {
        assert!(
            editor.notices().iter().any(|n| &n.text == warning),
            "the editor does not say {warning:?}: {:?}",
            editor.notices()
        );
    }
}
