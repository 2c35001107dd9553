//! File > Open scan driven like a user with `egui_kittest`: the menu, the typed path, the worker that
//! loads it. Opening a synthetic scan saved with `synth::write_scan` replaces the scan, clears the scan's
//! landmarks and shows the new triangle count in the status bar; opening a broken OBJ shows a notice
//! naming the file and keeps the old scan. No GPU needed (the generic is loaded without its landmark
//! image; the panes are scripted).
#![cfg(feature = "gui")]

use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

mod app_common;

use egui_kittest::kittest::Queryable as _;
use egui_kittest::Harness;
use facefit::app::prompts::OpenKind;
use facefit::app::state::{Level, Side};
use facefit::app::{Editor, PaneSource, Session, SessionMeshes};
use facefit::geom::TriMesh;
use facefit::synth::{GenericCharts, SynthOptions};
use glam::{Vec2, Vec3};

const SIZE: usize = 256;

/// A scripted pane whose pixels map to the plane z = 0.
fn pane(name: &str) -> PaneSource {
    app_common::plane_pane(name, SIZE, 0.0)
}

/// The bundled generic (without its rendered image) beside a two-triangle "scan".
fn session() -> Session {
    let generic = facefit::model::folder::load_model(&facefit::app::loader::bundled_generic())
        .expect("the bundled generic loads");
    let scan = TriMesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::ONE],
        triangles: vec![[0, 1, 2], [1, 3, 2]],
        ..Default::default()
    };
    Session {
        generic: Some(pane("generic")),
        scan: Some(pane("old scan")),
        scan_triangles: 2,
        meshes: Some(SessionMeshes {
            generic: Arc::new(generic),
            generic_albedo: None,
            scan: Arc::new(scan),
            scan_texture: None,
        }),
        ..Default::default()
    }
}

fn harness() -> Harness<'static, Editor> {
    let mut harness = Harness::builder()
        .with_size([1400.0, 900.0])
        .build_ui_state(
            |ui, editor: &mut Editor| editor.ui(ui),
            Editor::new(session()),
        );
    harness.run_steps(3);
    harness
}

/// Steps the UI until the open in flight has been applied (the worker runs on its own thread).
fn wait_for_open(harness: &mut Harness<'_, Editor>) {
    let deadline = Instant::now() + Duration::from_secs(120);
    while harness.state().opening().is_some() {
        assert!(Instant::now() < deadline, "the open never finished");
        std::thread::sleep(Duration::from_millis(20));
        harness.step();
    }
    harness.run_steps(2);
}

/// Writes a synthetic scan of about `triangles` triangles into `dir`; returns its OBJ and its count.
fn write_scan(dir: &Path, triangles: usize) -> (std::path::PathBuf, usize) {
    let options = SynthOptions {
        seed: 7,
        triangles,
        ..SynthOptions::default()
    };
    let scan = facefit::synth::generate_with(&GenericCharts::of_family(), &options);
    facefit::synth::write_scan(dir, &scan).expect("the scan is written");
    (dir.join("scan.obj"), scan.scan.triangles.len())
}

#[test]
fn open_scan_from_the_menu_replaces_the_scan_and_clears_its_landmarks() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let (obj, triangles) = write_scan(dir.path(), 8_000);
    let mut harness = harness();
    harness
        .state_mut()
        .place_landmark(Side::Scan, 0, Vec2::new(50.0, 50.0), 0.0)
        .expect("the scripted pane places anything");
    assert_eq!(harness.state().landmarks().scan.placed(), 1);
    harness.get_by_label("scan 2 triangles");

    harness.get_by_label("File").click();
    harness.run_steps(2);
    harness.get_by_label("Open scan...").click();
    harness.run_steps(2);
    harness.get_by_label("Path:").focus();
    harness.step();
    harness
        .get_by_label("Path:")
        .type_text(&obj.display().to_string());
    harness.step();
    harness.get_by_label("Open").click();
    harness.step();
    assert!(
        harness.state().opening().is_some() || harness.state().session().scan_triangles != 2,
        "Open started loading: {:?}",
        harness.state().notices()
    );
    wait_for_open(&mut harness);

    let editor = harness.state();
    assert_eq!(
        editor.session().scan_triangles,
        triangles,
        "{:?}",
        editor.notices()
    );
    let meshes = editor.session().meshes.as_ref().expect("meshes");
    assert_eq!(meshes.scan.triangles.len(), triangles);
    assert!(meshes.scan_texture.is_some(), "the texture scan.mtl names");
    assert_eq!(
        editor.landmarks().scan.placed(),
        0,
        "the old scan's picks are gone"
    );
    assert_eq!(
        editor.session().scan.as_ref().map(|p| p.name.as_str()),
        Some("scan.obj")
    );
    assert!(
        editor.session().pipeline.is_some(),
        "the pipeline is prepared on the new scan"
    );
    harness.get_by_label(&format!("scan {triangles} triangles"));
    harness.get_by_label_contains("opened");
}

#[test]
fn opening_a_broken_obj_names_the_file_and_keeps_the_old_scan() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let broken = dir.path().join("broken.obj");
    std::fs::write(&broken, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n").expect("written");
    let mut harness = harness();
    harness
        .state_mut()
        .place_landmark(Side::Scan, 0, Vec2::new(50.0, 50.0), 0.0)
        .expect("placed");
    harness.state_mut().open_file(OpenKind::Scan, &broken, 0.0);
    wait_for_open(&mut harness);

    let editor = harness.state();
    let last = editor.notices().last().expect("a notice");
    assert_eq!(last.level, Level::Error);
    assert!(
        last.text.contains("broken.obj") && last.text.contains("line 4"),
        "the notice names the file and the line: {}",
        last.text
    );
    assert_eq!(editor.session().scan_triangles, 2, "the old scan stays");
    assert_eq!(editor.landmarks().scan.placed(), 1, "its landmarks stay");
    assert_eq!(
        editor.session().scan.as_ref().map(|p| p.name.as_str()),
        Some("old scan")
    );
    harness.get_by_label("scan 2 triangles");
    // The status bar and the Notices area both name the file.
    assert_eq!(harness.get_all_by_label_contains("broken.obj").count(), 2);
    assert!(
        !editor.recent_files().iter().any(|(_, p)| p == &broken),
        "a file that failed is not a recent file"
    );
}
