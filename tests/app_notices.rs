//! What the editor tells the user, through its own UI (kittest): the Notices area with the unit
//! estimate and "Set unit...", the fit's unmatched vertices with "Show unmatched", files dropped on
//! the window, and Help > Shortcuts. Needs a wgpu adapter (lavapipe will do); skipped with a notice
//! without one unless FACEFIT_REQUIRE_GPU is set.
#![cfg(feature = "gui")]

mod app_common;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

/// How long a worker (open, render, export) may take here.
const WORKER_LIMIT: Duration = Duration::from_secs(300);

use egui_kittest::kittest::Queryable as _;
use egui_kittest::wgpu::WgpuTestRenderer;
use egui_kittest::Harness;
use facefit::app::loader::bundled_generic;
use facefit::app::state::{NoticeAction, Side};
use facefit::app::viewport_state::AdaptedStyle;
use facefit::app::{build_session, Editor, SessionSource, Tab};
use facefit::synth::{GenericCharts, SynthOptions, SynthScan};
use glam::Vec2;

/// A synthetic scan written as a user's files (OBJ + texture + landmarks, no unit stated).
fn write_synth(dir: &Path) -> SynthScan {
    let options = SynthOptions {
        seed: 3,
        triangles: 20_000,
        ..SynthOptions::default()
    };
    let scan = facefit::synth::generate_with(&GenericCharts::of_family(), &options);
    facefit::synth::write_scan(dir, &scan).expect("the scan is written");
    scan
}

fn harness_on(rs: egui_wgpu::RenderState, editor: Editor) -> Harness<'static, Editor> {
    let mut harness = Harness::builder()
        .with_size([1440.0, 900.0])
        .renderer(WgpuTestRenderer::from_render_state(rs))
        .build_ui_state(|ui, editor: &mut Editor| editor.ui(ui), editor);
    harness.run_steps(3);
    harness
}

fn editor_on(rs: &egui_wgpu::RenderState, obj: &Path, data: &Path) -> Editor {
    let source = SessionSource::Scan {
        scan: obj.to_path_buf(),
        texture: None,
        generic: bundled_generic(),
    };
    let session = build_session(&app_common::gpu_of(rs), &source).expect("the scan opens");
    let mut editor = Editor::new(session);
    editor.set_render_state(rs.clone());
    editor.set_data_dir(data.to_path_buf());
    editor.set_stable_display(true);
    editor
}

#[test]
fn an_unstated_unit_and_unmatched_vertices_show_as_notices_with_their_actions() {
    let Some(rs) = app_common::render_state("app_notices") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let synth = write_synth(dir.path());
    let editor = editor_on(&rs, &dir.path().join("scan.obj"), dir.path());
    assert_eq!(editor.units(), None, "an OBJ states no unit");
    let mut harness = harness_on(rs, editor);
    harness.get_by_label_contains("Scan unit unknown: it is estimated from the IOD once");

    // The six at the scan's true pixels, then a paper-mode fit.
    for (index, name) in facefit::io::landmarks::LANDMARK_NAMES.iter().enumerate() {
        let px = Vec2::from_array(synth.landmarks.pixels[*name]);
        harness
            .state_mut()
            .place_landmark(Side::Scan, index, px, 0.0)
            .expect("the true pixel is on the scan");
    }
    harness.state_mut().run_pipeline(0.0);
    assert!(harness.state().reached_muscles());
    harness.run_steps(3);

    let area = harness.state().notice_area();
    let unit = area
        .iter()
        .find(|n| n.action == Some(NoticeAction::SetUnit))
        .expect("the unit notice");
    assert!(
        unit.text.contains("mm per unit from the IOD"),
        "{}",
        unit.text
    );
    let unmatched = area
        .iter()
        .find(|n| n.action == Some(NoticeAction::ShowUnmatched))
        .unwrap_or_else(|| panic!("no unmatched notice in {area:?}"));
    assert!(unmatched.text.contains("no scan under them"));
    harness.get_by_label_contains("skin vertices had no scan under them");

    // "Show unmatched" shows the heat map, where they are grey.
    app_common::settle_bake(&mut harness);
    // The Notices panel takes a frame or two to grow to its list (its Dismiss row).
    harness.run_steps(3);
    harness.get_by_label("Show unmatched").click();
    harness.run_steps(3);
    assert_eq!(harness.state().tab(), Tab::View3d);
    assert_eq!(
        harness.state().view3d().adapted_style,
        AdaptedStyle::Heatmap
    );
    let heat = harness.state().fit_heat().expect("the heat map is shown");
    assert!(!heat.issues.unmatched.is_empty());

    // "Set unit..." states the unit nearest the estimate (the synthetic scan is in mm).
    harness.get_by_label("Set unit...").click();
    harness.run_steps(2);
    harness.snapshot("notices_set_unit");
    harness
        .get_by_label_contains("nearest the estimate")
        .click();
    harness.run_steps(2);
    assert_eq!(harness.state().units(), Some("mm"));
    assert!(harness
        .state()
        .notice_area()
        .iter()
        .all(|n| n.action != Some(NoticeAction::SetUnit)));
    assert!(harness
        .query_by_label_contains("Scan unit unknown")
        .is_none());
}

/// A file as a window system hands it to egui when dropped.
#[derive(Debug)]
struct Dropped(PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &Path {
        &self.0
    }

    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

#[test]
fn a_scan_dropped_with_its_landmarks_opens_and_gets_them() {
    let Some(mut harness) = app_common::fitted_sample("app_notices_drop") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let synth = write_synth(dir.path());
    let landmarks = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.to_string_lossy().ends_with("landmarks.json"))
        .expect("synth writes the landmarks");
    let notes = dir.path().join("notes.txt");
    std::fs::write(&notes, "not a scan").unwrap();
    for path in [landmarks, dir.path().join("scan.obj"), notes] {
        harness
            .input_mut()
            .dropped_files
            .push(Arc::new(Dropped(path)));
    }
    harness.step();
    app_common::wait_until(&mut harness, "the dropped scan", WORKER_LIMIT, |e| {
        e.opening().is_none() && e.dropped_queue().is_empty()
    });
    let editor = harness.state();
    assert_eq!(
        editor.session().scan_triangles,
        synth.scan.triangles.len(),
        "{:?}",
        editor.notices()
    );
    assert_eq!(
        editor.landmarks().scan.placed(),
        6,
        "{:?}",
        editor.notices()
    );
    assert!(
        editor
            .notices()
            .iter()
            .any(|n| n.text.contains("notes.txt")),
        "{:?}",
        editor.notices()
    );
}

#[test]
fn help_shortcuts_lists_navigation_and_the_gizmo_keys_and_menus_show_shortcut_text() {
    let Some(mut harness) = app_common::fitted_sample("app_notices_shortcuts") else {
        return;
    };
    harness.key_press(egui::Key::F12);
    harness.run_steps(2);
    harness.snapshot("help_shortcuts");
    for words in [
        "orbit",
        "right drag, Shift + middle drag",
        "place its next missing landmark",
        "frame everything",
        "front view",
        "G / R / S",
        "move / rotate / scale mode",
        "Ctrl+Shift+Z / Ctrl+Y",
        "drop files on the window",
    ] {
        harness.get_by_label_contains(words);
    }
    harness.key_press(egui::Key::F12);
    harness.run_steps(2);
    assert!(harness.query_by_label_contains("G / R / S").is_none());

    // The File menu's items carry their shortcut beside the label, not in it.
    harness.get_by_label("File").click();
    harness.run_steps(2);
    harness.get_by_label("Save project Ctrl+S");
    harness.get_by_label("Save project as... Ctrl+Shift+S");
    assert!(harness.query_by_label_contains("(Ctrl+").is_none());
}
