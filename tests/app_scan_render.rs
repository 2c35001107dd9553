//! Scans without a texture in the editor, driven with `egui_kittest`: a geometry-only OBJ opens on its
//! own render in the scan pane; a click there places the landmark where the render's ray meets the
//! mesh (checked against a brute-force ray cast and the synthetic truth); an orbit re-renders and the
//! markers follow their 3D points; a click on the scan in the 3D view places the next landmark; a
//! vertex-coloured scan renders in its colours; `points3d` landmarks fit, the Scan panel's unit field
//! makes the exported report exact, and a project keeps the unit. Needs a wgpu adapter (lavapipe will
//! do); skipped with a notice without one unless FACEFIT_REQUIRE_GPU is set.
#![cfg(feature = "gui")]

use std::path::{Path, PathBuf};
use std::time::Duration;

/// How long a worker (open, render, export) may take here.
const WORKER_LIMIT: Duration = Duration::from_secs(300);

use egui::{Event, Modifiers, PointerButton, Pos2};
use egui_kittest::kittest::Queryable as _;
use egui_kittest::wgpu::WgpuTestRenderer;
use egui_kittest::Harness;
use facefit::app::export_job::ExportKind;
use facefit::app::loader::bundled_generic;
use facefit::app::scan_render::SCAN_RENDER_SIZE;
use facefit::app::state::{ScanPaneMode, Side};
use facefit::app::viewport_state::{AdaptedStyle, ScanStyle};
use facefit::app::{build_session, Editor, SessionSource, Tab};
use facefit::geom::TriMesh;
use facefit::io::landmarks::{LandmarksFile, LANDMARKS_FORMAT, LANDMARK_NAMES};
use facefit::io::obj_write::{write_obj, ObjPart};
use facefit::render::ViewPreset;
use facefit::synth::{GenericCharts, SynthOptions, SynthScan};
use glam::Vec3;

mod app_common;
use app_common::{click, gpu_of, render_state};

/// A noise-free synthetic scan of about 12k triangles written as a geometry-only OBJ (no texture
/// coordinates, no material), in vertex colours when `colour` is given.
fn plain_scan(dir: &Path, colour: Option<Vec3>) -> (PathBuf, SynthScan) {
    let options = SynthOptions {
        seed: 3,
        triangles: 12_000,
        noise_mm: 0.0,
        ..SynthOptions::default()
    };
    let synth = facefit::synth::generate_with(&GenericCharts::of_family(), &options);
    let mut mesh: TriMesh = synth.scan.clone();
    mesh.uvs = None;
    mesh.normals = None;
    mesh.colors = colour.map(|c| vec![c; mesh.positions.len()]);
    let path = dir.join("plain.obj");
    write_obj(
        &path,
        &[ObjPart {
            name: "scan",
            mesh: &mesh,
        }],
        None,
    )
    .expect("the OBJ is written");
    (path, synth)
}

/// An editor on the scan `obj` (no texture) with the bundled generic.
fn editor_on(rs: &egui_wgpu::RenderState, obj: &Path, data: &Path) -> Editor {
    let source = SessionSource::Scan {
        scan: obj.to_path_buf(),
        texture: None,
        generic: bundled_generic(),
    };
    let session = build_session(&gpu_of(rs), &source).expect("the untextured scan opens");
    let mut editor = Editor::new(session);
    editor.set_render_state(rs.clone());
    editor.set_data_dir(data.to_path_buf());
    editor.set_stable_display(true);
    editor
}

fn harness_of(rs: egui_wgpu::RenderState, editor: Editor) -> Harness<'static, Editor> {
    let mut harness = Harness::builder()
        .with_size([1400.0, 900.0])
        .renderer(WgpuTestRenderer::from_render_state(rs))
        .build_ui_state(|ui, editor: &mut Editor| editor.ui(ui), editor);
    harness.run_steps(3);
    harness
}

/// The nearest hit of the ray `origin + t dir` on `mesh`, by testing every triangle.
fn brute_force_hit(mesh: &TriMesh, origin: Vec3, dir: Vec3) -> Option<Vec3> {
    let mut best: Option<f32> = None;
    for [a, b, c] in &mesh.triangles {
        let (a, b, c) = (
            mesh.positions[*a as usize],
            mesh.positions[*b as usize],
            mesh.positions[*c as usize],
        );
        // Möller–Trumbore.
        let (e1, e2) = (b - a, c - a);
        let p = dir.cross(e2);
        let det = e1.dot(p);
        if det.abs() < 1e-12 {
            continue;
        }
        let s = origin - a;
        let u = s.dot(p) / det;
        let q = s.cross(e1);
        let v = dir.dot(q) / det;
        let t = e2.dot(q) / det;
        if u >= -1e-6 && v >= -1e-6 && u + v <= 1.0 + 1e-6 && t > 0.0 && best.is_none_or(|b| t < b)
        {
            best = Some(t);
        }
    }
    best.map(|t| origin + dir * t)
}

/// Writes `image` into the folder `FACEFIT_TEST_IMAGES` names, if any, for a person to look at.
fn save_for_review(name: &str, image: &egui::ColorImage) {
    let Some(dir) = std::env::var_os("FACEFIT_TEST_IMAGES") else {
        return;
    };
    let [w, h] = image.size;
    let bytes: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
    let rgba = image::RgbaImage::from_raw(w as u32, h as u32, bytes).expect("sized");
    rgba.save(Path::new(&dir).join(name)).expect("written");
}

/// The truth's 3D landmark `index`.
fn truth_point(synth: &SynthScan, index: usize) -> Vec3 {
    synth
        .truth
        .landmark(LANDMARK_NAMES[index])
        .expect("the truth has every landmark")
}

#[test]
fn an_untextured_scan_opens_on_its_render_and_clicks_place_landmarks_on_the_mesh() {
    let Some(rs) = render_state("app_scan_render") else {
        return;
    };
    let dir = tempfile::tempdir().expect("a temp dir");
    let (obj, synth) = plain_scan(dir.path(), None);
    let editor = editor_on(&rs, &obj, dir.path());
    assert!(editor.session().scan.is_none(), "no reflectance image");
    assert_eq!(editor.scan_pane_mode(), ScanPaneMode::Render);
    let render = editor.session().scan_render.clone().expect("a render");
    // The render shows the scan: clay in the middle, background in the corner.
    let image = render.shown.image.clone();
    let [w, h] = image.size;
    assert_eq!((w as u32, h as u32), SCAN_RENDER_SIZE);
    let centre = image.pixels[(h / 2) * w + w / 2];
    let corner = image.pixels[2 * w + 2];
    assert_ne!(centre, corner, "the face is drawn over the background");
    assert!(
        centre.r() > 60 && centre.r() > centre.b(),
        "clay: {centre:?}"
    );
    save_for_review("scan-render-front.png", &image);

    let mut harness = harness_of(rs, editor);
    harness.state_mut().set_tab(Tab::Landmarks);
    harness.run_steps(3);
    harness.get_by_label("Front");

    // A click where the render shows the truth's right eye corner places it there.
    let camera = render.shown.camera;
    let target = truth_point(&synth, 0);
    let pixel = camera.project(target, SCAN_RENDER_SIZE).expect("in view");
    let screen = harness
        .state()
        .pane_screen_pos(Side::Scan, pixel)
        .expect("the pane was drawn");
    click(&mut harness, screen);
    let pick = harness.state().landmarks().scan.picks[0]
        .unwrap_or_else(|| panic!("the click placed nothing: {:?}", harness.state().notices()));
    let (origin, dir_ray) = camera.ray_through_pixel(pick.pixel, SCAN_RENDER_SIZE);
    let expected = brute_force_hit(render.mesh(), origin, dir_ray).expect("the ray meets the mesh");
    assert!(
        pick.point().distance(expected) < 1e-3,
        "{} vs the mesh's {expected}",
        pick.point()
    );
    assert!(
        pick.point().distance(target) < 1.5,
        "{} is {} mm from the truth",
        pick.point(),
        pick.point().distance(target)
    );

    // A right drag turns the render; the marker follows its 3D point to the new view.
    let before = harness.state().scan_marker(0).expect("shown");
    let from = screen + egui::vec2(40.0, 60.0);
    let to = from + egui::vec2(90.0, 0.0);
    side_drag(&mut harness, from, to);
    app_common::wait_until(&mut harness, "the orbit's render", WORKER_LIMIT, |e| {
        !e.scan_render_busy()
    });
    let turned = harness.state().session().scan_render.clone().unwrap();
    assert!(turned.shown.orbit.0.abs() > 0.1, "{:?}", turned.shown.orbit);
    let after = harness.state().scan_marker(0).expect("still in view");
    let projected = turned
        .shown
        .camera
        .project(pick.point(), SCAN_RENDER_SIZE)
        .unwrap();
    assert!(after.distance(projected) < 1e-3);
    assert!(after.distance(before) > 5.0, "{before} -> {after}");
    // A click on the turned view lands on the mesh too.
    let target = truth_point(&synth, 1);
    let pixel = turned
        .shown
        .camera
        .project(target, SCAN_RENDER_SIZE)
        .unwrap();
    let screen = harness.state().pane_screen_pos(Side::Scan, pixel).unwrap();
    click(&mut harness, screen);
    let pick = harness.state().landmarks().scan.picks[1].expect("placed");
    assert!(pick.point().distance(target) < 1.5, "{}", pick.point());
    // Front turns it back.
    harness.get_by_label("Front").click();
    harness.step();
    app_common::wait_until(&mut harness, "the front render", WORKER_LIMIT, |e| {
        !e.scan_render_busy()
    });
    let front = harness.state().session().scan_render.clone().unwrap();
    assert_eq!(front.shown.orbit, (0.0, 0.0));

    // In the 3D view, a click on the scan places the next missing landmark.
    {
        let editor = harness.state_mut();
        editor.set_tab(Tab::View3d);
        let view = editor.view3d_mut();
        view.scan_style = ScanStyle::Shaded;
        view.adapted_style = AdaptedStyle::Hidden;
        view.preset = Some(ViewPreset::Front);
    }
    harness.run_steps(3);
    let target = truth_point(&synth, 2);
    let screen = harness.state().view3d().on_screen(target).expect("in view");
    click(&mut harness, screen);
    let pick = harness.state().landmarks().scan.picks[2].unwrap_or_else(|| {
        panic!(
            "the 3D click placed nothing: {:?}",
            harness.state().notices()
        )
    });
    assert!(pick.point().distance(target) < 1.5, "{}", pick.point());
}

/// A drag with the secondary button from `from` to `to`.
fn side_drag(harness: &mut Harness<'_, Editor>, from: Pos2, to: Pos2) {
    let button = |pos, pressed| Event::PointerButton {
        pos,
        button: PointerButton::Secondary,
        pressed,
        modifiers: Modifiers::NONE,
    };
    harness.event(Event::PointerMoved(from));
    harness.step();
    harness.event(button(from, true));
    harness.step();
    for k in 1..=6 {
        harness.event(Event::PointerMoved(from + (to - from) * (k as f32 / 6.0)));
        harness.step();
    }
    harness.event(button(to, false));
    harness.run_steps(2);
}

#[test]
fn a_vertex_coloured_scan_renders_in_its_colours_in_the_pane_and_the_3d_view() {
    let Some(rs) = render_state("app_scan_render") else {
        return;
    };
    let dir = tempfile::tempdir().expect("a temp dir");
    let green = Vec3::new(0.1, 0.8, 0.2);
    let (obj, _) = plain_scan(dir.path(), Some(green));
    let editor = editor_on(&rs, &obj, dir.path());
    let render = editor.session().scan_render.clone().expect("a render");
    let [w, h] = render.shown.image.size;
    let centre = render.shown.image.pixels[(h / 2) * w + w / 2];
    assert!(
        centre.g() > centre.r() + 40 && centre.g() > centre.b() + 40,
        "{centre:?}"
    );
    save_for_review("scan-render-vertex-colours.png", &render.shown.image);
    let mut harness = harness_of(rs, editor);
    {
        let editor = harness.state_mut();
        editor.set_tab(Tab::View3d);
        let view = editor.view3d_mut();
        view.scan_style = ScanStyle::Textured;
        view.adapted_style = AdaptedStyle::Hidden;
        view.preset = Some(ViewPreset::Front);
    }
    harness.run_steps(3);
    let shot = dir.path().join("view.png");
    harness
        .state_mut()
        .save_screenshot(&shot, 1, 0.0)
        .expect("the screenshot is written");
    let image = image::open(&shot).expect("a PNG").to_rgba8();
    let p = image.get_pixel(image.width() / 2, image.height() / 2);
    assert!(p[1] > p[0] + 40 && p[1] > p[2] + 40, "{p:?}");
}

#[test]
fn points3d_landmarks_fit_the_unit_field_makes_the_report_exact_and_a_project_keeps_it() {
    let Some(rs) = render_state("app_scan_render") else {
        return;
    };
    let dir = tempfile::tempdir().expect("a temp dir");
    let (obj, synth) = plain_scan(dir.path(), None);
    let mut editor = editor_on(&rs, &obj, dir.path());
    assert_eq!(editor.units(), None, "an OBJ without a unit comment");
    // The truth's 3D landmarks as a file, as scanners ship them.
    let mut file = LandmarksFile {
        format: LANDMARKS_FORMAT.into(),
        ..Default::default()
    };
    for (i, name) in LANDMARK_NAMES.iter().enumerate() {
        file.points3d
            .insert(name.to_string(), truth_point(&synth, i).to_array());
    }
    let landmarks = dir.path().join("plain.landmarks.json");
    std::fs::write(&landmarks, file.to_json()).unwrap();
    editor
        .apply_landmarks_file(&landmarks, 0.0)
        .expect("the points snap onto the scan");
    for (i, name) in LANDMARK_NAMES.iter().enumerate() {
        let pick = editor.landmarks().scan.picks[i].expect("placed");
        let off = pick.point().distance(truth_point(&synth, i));
        assert!(off < 1.5, "{name} is {off} mm from the truth");
    }
    // A file that misses the scan is refused, naming it, and changes nothing.
    let mut far = file.clone();
    far.points3d.insert("mouth_left".into(), [0.0, 0.0, 500.0]);
    let far_path = dir.path().join("far.landmarks.json");
    std::fs::write(&far_path, far.to_json()).unwrap();
    let before = *editor.landmarks();
    let err = editor.apply_landmarks_file(&far_path, 0.0).unwrap_err();
    assert!(
        err.contains("far.landmarks.json") && err.contains("mouth_left"),
        "{err}"
    );
    assert_eq!(*editor.landmarks(), before);

    editor.run_pipeline(0.0);
    assert!(editor.reached_muscles(), "{:?}", editor.notices());
    let mut harness = harness_of(rs.clone(), editor);
    // Unknown: the panel and the Notices area show the estimate; the field states a unit.
    harness.get_by_label_contains("mm per unit from the IOD (nearest: mm)");
    harness.get_by_label_contains("Scan unit unknown: estimated");
    harness.get_by_label("cm").click();
    harness.run_steps(2);
    assert_eq!(harness.state().units(), Some("cm"));
    assert!(harness
        .query_by_label_contains("Scan unit unknown")
        .is_none());

    let out = dir.path().join("adapted");
    harness
        .state_mut()
        .start_export(ExportKind::Folder, &out)
        .expect("the export starts");
    app_common::wait_until(&mut harness, "the export", WORKER_LIMIT, |e| {
        e.exporting().is_none()
    });
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["units"], "cm");
    assert_eq!(report["mm_per_unit"], 10.0);
    assert_eq!(report["mm_per_unit_estimated"], false);

    // The project keeps the unit, and reopens on the render.
    let project = dir.path().join("plain.facefit");
    harness
        .state_mut()
        .save_project(&project, 0.0)
        .expect("saved");
    let text = std::fs::read_to_string(&project).unwrap();
    assert!(text.contains("\"units\": \"cm\""), "{text}");
    let mut empty = Editor::new(facefit::app::Session::default());
    empty.set_render_state(rs);
    empty.set_data_dir(dir.path().to_path_buf());
    // A harness that does not paint: the editor renders with its own state's device.
    let mut second = Harness::builder()
        .with_size([1400.0, 900.0])
        .build_ui_state(|ui, editor: &mut Editor| editor.ui(ui), empty);
    second.state_mut().open_project(&project, 0.0);
    app_common::wait_until(&mut second, "the open", WORKER_LIMIT, |e| {
        e.opening().is_none()
    });
    assert_eq!(
        second.state().units(),
        Some("cm"),
        "{:?}",
        second.state().notices()
    );
    assert_eq!(second.state().scan_pane_mode(), ScanPaneMode::Render);
    assert_eq!(
        second.state().landmarks().scan,
        harness.state().landmarks().scan
    );
    assert!(second.state().reached_muscles());
}
