//! Projects, autosave and recovery, and the close warning, driven like a user with `egui_kittest`.
//!
//! - A project saved on the sample and reopened in a fresh editor gives back every field of the edit
//!   state, the same sources and the same fit (bit for bit).
//! - Bad project files (malformed JSON, a newer format version, unknown content, a scan that is not
//!   there) give a notice naming the file and the problem, and leave the session as it was.
//! - A simulated crash: the autosave writes the recovery file after a minute of unsaved work, the editor
//!   is dropped without saving, a new editor offers the file, and restoring it gives the same state.
//! - Closing with unsaved changes opens the Save / Discard / Cancel modal.
//!
//! The sample needs a wgpu adapter (lavapipe will do) for the generic's landmark image; those tests
//! skip with a notice without one unless FACEFIT_REQUIRE_GPU is set.
#![cfg(feature = "gui")]

use std::path::Path;

use std::time::{Duration, Instant};

mod app_common;

use app_common::{gpu_of, render_state};
use egui::{ViewportEvent, ViewportId};
use egui_kittest::kittest::Queryable as _;
use egui_kittest::wgpu::WgpuTestRenderer;
use egui_kittest::Harness;
use facefit::app::loader::bundled_generic;
use facefit::app::state::{Level, Side};
use facefit::app::{build_session, Editor, PaneSource, Session, SessionSource};
use glam::Vec2;

/// Triangles of the test sample: small, so each session builds in a second or two.
const TRIANGLES: usize = 15_000;

fn sample_source() -> SessionSource {
    SessionSource::Sample {
        generic: bundled_generic(),
        seed: 1,
        triangles: TRIANGLES,
    }
}

fn harness_of(editor: Editor) -> Harness<'static, Editor> {
    let mut harness = Harness::builder()
        .with_size([1400.0, 900.0])
        .build_ui_state(|ui, editor: &mut Editor| editor.ui(ui), editor);
    harness.run_steps(2);
    harness
}

/// Steps the UI until the open in flight has been applied (the worker runs on its own thread).
fn wait_for_open(harness: &mut Harness<'_, Editor>) {
    let deadline = Instant::now() + Duration::from_secs(180);
    while harness.state().opening().is_some() {
        assert!(Instant::now() < deadline, "the open never finished");
        std::thread::sleep(Duration::from_millis(20));
        harness.step();
    }
    harness.run_steps(2);
}

/// An editor on the test sample with the scan's six at their true pixels and the fit run; the
/// recovery files go to `data`.
fn fitted_editor(rs: &egui_wgpu::RenderState, data: &Path) -> Editor {
    let session = build_session(&gpu_of(rs), &sample_source()).expect("the sample opens");
    let mut editor = Editor::new(session);
    editor.set_render_state(rs.clone());
    editor.set_data_dir(data.to_path_buf());
    editor.place_sample_truth(0.0);
    editor.run_pipeline(0.0);
    assert!(editor.reached_muscles(), "{:?}", editor.notices());
    editor
}

/// An editor opened on nothing (as after a failed start), ready to open a project.
fn empty_editor(rs: Option<&egui_wgpu::RenderState>, data: &Path) -> Editor {
    let mut editor = Editor::new(Session::default());
    if let Some(rs) = rs {
        editor.set_render_state(rs.clone());
    }
    editor.set_data_dir(data.to_path_buf());
    editor
}

/// The fields a project restores, and the fit they lead to, are the same in `a` and `b`.
fn assert_same_work(a: &Editor, b: &Editor) {
    let (sa, sb) = (a.edit_state(), b.edit_state());
    assert_eq!(
        sa.landmarks.generic, sb.landmarks.generic,
        "generic landmarks"
    );
    assert_eq!(sa.landmarks.scan, sb.landmarks.scan, "scan landmarks");
    assert_eq!(sa.method, sb.method, "method");
    assert_eq!(sa.live, sb.live, "live");
    assert_eq!(sa.anim, sb.anim, "animation controls");
    assert_eq!(a.session().scan_origin, b.session().scan_origin, "scan");
    assert_eq!(a.session().generic_dir, b.session().generic_dir, "generic");
    assert_eq!(a.session().scan_triangles, b.session().scan_triangles);
    let (oa, ob) = (
        a.output().expect("a fit in a"),
        b.output().expect("the reopened project reran the fit"),
    );
    for stage in 0..3 {
        assert_eq!(
            oa.stage_positions[stage], ob.stage_positions[stage],
            "stage {stage} of the fit"
        );
    }
}

#[test]
fn a_saved_project_reopens_field_by_field_and_refits_to_the_same_result() {
    let Some(rs) = render_state("app_project") else {
        return;
    };
    let dir = tempfile::tempdir().expect("a temp dir");
    let mut editor = fitted_editor(&rs, dir.path());
    // Edits beyond the landmarks: Live off, the Animate panel's expressions.
    editor.apply_expression("surprise");
    let mut first = harness_of(editor);
    first.get_by_label("Live").click();
    first.run_steps(2);
    assert!(!first.state().edit_state().live);
    assert!(first.state().dirty());
    assert_eq!(first.state().title(), "facefit - untitled *");

    // File > Save project on an untitled project asks where (Save As).
    let path = dir.path().join("anna.facefit");
    first.get_by_label("File").click();
    first.run_steps(2);
    first.get_by_label("Save project Ctrl+S").click();
    first.run_steps(2);
    first.get_by_label("Path:").focus();
    first.step();
    first
        .get_by_label("Path:")
        .type_text(&dir.path().join("anna").display().to_string());
    first.step();
    first.get_by_label("Save").click();
    first.run_steps(2);
    assert_eq!(
        first.state().project_path(),
        Some(path.as_path()),
        "{:?}",
        first.state().notices()
    );
    assert!(!first.state().dirty());
    assert_eq!(first.state().title(), "facefit - anna.facefit");
    let text = std::fs::read_to_string(&path).expect("the project was written");
    assert!(text.contains("\"format\": \"facefit-project/1\""), "{text}");
    assert!(text.contains("\"surprise\""), "{text}");
    assert!(
        std::fs::read_dir(dir.path()).unwrap().count() == 1,
        "only the project is left (no temporary, no recovery)"
    );

    // A fresh editor opens it from File > Open project and reruns the fit.
    let mut second = harness_of(empty_editor(Some(&rs), dir.path()));
    second.get_by_label("File").click();
    second.run_steps(2);
    second.get_by_label("Open project... Ctrl+O").click();
    second.run_steps(2);
    second.get_by_label("Path:").focus();
    second.step();
    second
        .get_by_label("Path:")
        .type_text(&path.display().to_string());
    second.step();
    second.get_by_label("Open").click();
    second.step();
    wait_for_open(&mut second);
    assert_same_work(first.state(), second.state());
    assert_eq!(second.state().project_path(), Some(path.as_path()));
    assert!(
        !second.state().dirty(),
        "a project just opened has nothing unsaved"
    );
    assert_eq!(second.state().title(), "facefit - anna.facefit");
    second.get_by_label_contains("opened");

    // A project naming a scan that is not there says so and keeps what was open.
    let missing = dir.path().join("missing.facefit");
    let edited = text.replace(
        "\"sample\": {\n      \"seed\": 1,\n      \"triangles\": 15000\n    }",
        "\"path\": \"gone/scan.obj\"",
    );
    assert_ne!(edited, text, "the test edits the scan source");
    std::fs::write(&missing, edited).unwrap();
    second.state_mut().open_project(&missing, 0.0);
    wait_for_open(&mut second);
    let notice = second.state().notices().last().unwrap().clone();
    assert_eq!(notice.level, Level::Error);
    assert!(
        notice.text.contains("missing.facefit") && notice.text.contains("scan.obj"),
        "{}",
        notice.text
    );
    assert_eq!(second.state().project_path(), Some(path.as_path()));
    assert_same_work(first.state(), second.state());
}

/// A scripted pane whose pixels map to the plane z = 0.
fn pane(name: &str) -> PaneSource {
    app_common::plane_pane(name, 64, 0.0)
}

fn scripted_session() -> Session {
    Session {
        generic: Some(pane("generic")),
        scan: Some(pane("scan")),
        scan_triangles: 2,
        ..Default::default()
    }
}

#[test]
fn bad_project_files_name_the_file_and_the_problem_and_change_nothing() {
    let dir = tempfile::tempdir().expect("a temp dir");
    let mut editor = Editor::new(scripted_session());
    editor.set_data_dir(dir.path().to_path_buf());
    let mut harness = harness_of(editor);
    let cases = [
        (
            "truncated.facefit",
            "{\n  \"format\": \"facefit-project/1\",\n  \"scan\": {",
            "line 3",
        ),
        (
            "newer.facefit",
            r#"{"format": "facefit-project/2", "whatever": []}"#,
            "newer facefit",
        ),
        (
            "other.facefit",
            r#"{"format": "facefit-landmarks/1"}"#,
            "not a facefit project",
        ),
        (
            "nose.facefit",
            r#"{"format": "facefit-project/1", "scan": {"path": "s.obj"}, "generic": "g",
                "method": "paper", "landmarks": {"scan": {"nose": {"pixel": [1, 2], "point": [0, 0, 0]}}}}"#,
            "unknown landmark \"nose\"",
        ),
        (
            "method.facefit",
            r#"{"format": "facefit-project/1", "scan": {"path": "s.obj"}, "generic": "g", "method": "fast"}"#,
            "unknown variant",
        ),
        ("empty.facefit", "", "line 1"),
    ];
    for (name, text, expect) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        harness.state_mut().open_project(&path, 0.0);
        wait_for_open(&mut harness);
        let notice = harness.state().notices().last().unwrap().clone();
        assert_eq!(notice.level, Level::Error, "{name}: {}", notice.text);
        assert!(
            notice.text.contains(name) && notice.text.contains(expect),
            "{name}: {:?} lacks the file or {expect:?}",
            notice.text
        );
        assert_eq!(harness.state().session().scan_triangles, 2, "{name}");
        assert_eq!(harness.state().project_path(), None, "{name}");
    }
    // A file that is not there.
    harness
        .state_mut()
        .open_project(&dir.path().join("absent.facefit"), 0.0);
    wait_for_open(&mut harness);
    let notice = harness.state().notices().last().unwrap().text.clone();
    assert!(
        notice.contains("absent.facefit") && notice.contains("cannot read"),
        "{notice}"
    );
    // A scripted session cannot say where its files are: Save refuses with the reason.
    let err = harness
        .state_mut()
        .save_project(&dir.path().join("x.facefit"), 0.0)
        .unwrap_err();
    assert!(
        err.contains("x.facefit") && err.contains("not opened from a file"),
        "{err}"
    );
    assert!(!dir.path().join("x.facefit").exists());
}

#[test]
fn the_recovery_file_restores_the_work_after_a_simulated_crash() {
    let Some(rs) = render_state("app_project") else {
        return;
    };
    let dir = tempfile::tempdir().expect("a temp dir");
    let recovery = dir.path().join("untitled.facefit.recovery");
    let mut editor = fitted_editor(&rs, dir.path());
    editor.apply_expression("anger");
    // Move one landmark a little, as a drag would.
    let pick = editor.landmarks().scan.picks[4].expect("placed");
    editor
        .place_landmark(Side::Scan, 4, pick.pixel + Vec2::new(1.5, -1.0), 0.0)
        .expect("the moved pixel is on the scan");
    editor.run_pipeline(0.0);
    let mut harness = harness_of(editor);
    assert!(harness.state().dirty());
    // Less than a minute of unsaved work: nothing written yet.
    harness.input_mut().time = Some(30.0);
    harness.step();
    assert!(!recovery.exists(), "the autosave waits a minute");
    harness.input_mut().time = Some(61.0);
    harness.step();
    assert!(
        recovery.exists(),
        "the autosave wrote {}",
        recovery.display()
    );
    // The crash: the editor goes without saving or closing.
    let crashed = harness.state().edit_state();
    let crashed_fit = harness.state().output().unwrap().stage_positions.clone();
    let crashed_origin = harness.state().session().scan_origin.clone();
    drop(harness);
    assert!(recovery.exists(), "a crash leaves the recovery file");

    // The next start offers it; Restore puts the work back.
    let mut editor = empty_editor(Some(&rs), dir.path());
    assert_eq!(editor.check_recovery(None), Some(recovery.clone()));
    let mut harness = Harness::builder()
        .with_size([1400.0, 900.0])
        .renderer(WgpuTestRenderer::from_render_state(rs.clone()))
        .build_ui_state(|ui, editor: &mut Editor| editor.ui(ui), editor);
    harness.run_steps(2);
    harness.get_by_label("Restore unsaved work?");
    // To look at the offer: FACEFIT_SHOT_DIR=DIR writes the window as DIR/recovery-offer.png.
    if let Some(out) = std::env::var_os("FACEFIT_SHOT_DIR") {
        let image = harness.render().expect("the window renders");
        image
            .save(Path::new(&out).join("recovery-offer.png"))
            .expect("the picture is saved");
    }
    harness.get_by_label("Restore").click();
    harness.step();
    wait_for_open(&mut harness);
    let restored = harness.state();
    assert_eq!(restored.edit_state(), crashed, "every edit is back");
    assert_eq!(restored.session().scan_origin, crashed_origin);
    assert_eq!(
        restored.output().expect("the fit reran").stage_positions,
        crashed_fit
    );
    assert_eq!(restored.recovery_offer(), None);
    assert!(restored.dirty(), "restored work is still unsaved");
    assert_eq!(restored.title(), "facefit - untitled *");
    // A clean save removes the recovery file; the next start offers nothing.
    let project = dir.path().join("restored.facefit");
    harness.state_mut().save_project(&project, 0.0).unwrap();
    assert!(!recovery.exists(), "a clean save removes the recovery file");
    let mut later = empty_editor(None, dir.path());
    assert_eq!(later.check_recovery(Some(&project)), None);
    assert_eq!(later.check_recovery(None), None);
    // Closing with a change: the modal's Save writes the project, then lets the window close.
    harness.state_mut().apply_expression("happiness");
    assert!(harness.state().dirty());
    request_close(&mut harness);
    assert!(harness.state().close_dialog_open());
    harness.get_by_label("Save").click();
    harness.run_steps(2);
    assert!(
        harness.state().close_allowed(),
        "{:?}",
        harness.state().notices()
    );
    assert!(!harness.state().dirty());
    let text = std::fs::read_to_string(&project).unwrap();
    assert!(text.contains("\"current\": \"happiness\""), "{text}");
}

/// Sends the window's close request (the title bar's close button) and steps one frame.
fn request_close(harness: &mut Harness<'_, Editor>) {
    harness
        .input_mut()
        .viewports
        .entry(ViewportId::ROOT)
        .or_default()
        .events
        .push(ViewportEvent::Close);
    harness.run_steps(2);
}

#[test]
fn closing_with_unsaved_changes_asks_first() {
    let dir = tempfile::tempdir().expect("a temp dir");
    // Nothing unsaved: the window closes.
    let mut editor = Editor::new(scripted_session());
    editor.set_data_dir(dir.path().to_path_buf());
    let mut harness = harness_of(editor);
    request_close(&mut harness);
    assert!(harness.state().close_allowed());
    assert!(!harness.state().close_dialog_open());

    // One landmark placed: the close is held and the modal asks.
    let mut editor = Editor::new(scripted_session());
    editor.set_data_dir(dir.path().to_path_buf());
    editor
        .place_landmark(Side::Scan, 0, Vec2::new(10.5, 10.5), 0.0)
        .unwrap();
    let mut harness = harness_of(editor);
    assert!(harness.state().dirty());
    request_close(&mut harness);
    assert!(harness.state().close_dialog_open());
    assert!(!harness.state().close_allowed());
    harness.get_by_label("Unsaved changes");
    harness.get_by_label("Cancel").click();
    harness.run_steps(2);
    assert!(!harness.state().close_dialog_open());
    assert!(!harness.state().close_allowed(), "Cancel keeps the window");
    request_close(&mut harness);
    assert!(harness.state().close_dialog_open());
    harness.get_by_label("Discard").click();
    harness.run_steps(2);
    assert!(harness.state().close_allowed(), "Discard lets it close");
}
