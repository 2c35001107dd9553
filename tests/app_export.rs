//! File > Export and File > Save screenshot on the fitted sample: the model folder loads back as a
//! model with its report, the GLB loads back with one morph target per expression, and the screenshot
//! is a PNG of the 3D view at its size and at twice it. Needs a wgpu adapter (lavapipe will do);
//! skipped with a notice without one unless FACEFIT_REQUIRE_GPU is set.
#![cfg(feature = "gui")]

use std::time::{Duration, Instant};

use egui_kittest::kittest::Queryable as _;
use egui_kittest::wgpu::WgpuTestRenderer;
use egui_kittest::Harness;
use facefit::adapt::report::Report;
use facefit::app::export_job::ExportKind;
use facefit::app::loader::bundled_generic;
use facefit::app::state::Level;
use facefit::app::viewport_state::{AdaptedStyle, ScanStyle};
use facefit::app::{build_session, Editor, SessionSource, Tab};
use facefit::sim::bake::ShapeSet;
use facefit::sim::expression::EXPRESSION_NAMES;

mod app_common;
use app_common::{gpu_of, render_state};

/// Steps the UI until the export in flight has finished.
fn wait_for_export(harness: &mut Harness<'_, Editor>) {
    let deadline = Instant::now() + Duration::from_secs(600);
    while harness.state().exporting().is_some() {
        assert!(Instant::now() < deadline, "the export never finished");
        std::thread::sleep(Duration::from_millis(50));
        harness.step();
    }
    harness.run_steps(2);
}

#[test]
fn exports_and_screenshots_write_files_that_load_back() {
    let Some(rs) = render_state("app_export") else {
        return;
    };
    let gpu = gpu_of(&rs);
    let source = SessionSource::Sample {
        generic: bundled_generic(),
        seed: 1,
        triangles: 15_000,
    };
    let session = build_session(&gpu, &source).expect("the sample opens");
    let mut editor = Editor::new(session);
    editor.set_render_state(rs.clone());
    let dir = tempfile::tempdir().expect("a temp dir");
    editor.set_data_dir(dir.path().to_path_buf());
    // Before a fit there is nothing to export, and the reason is given.
    let err = editor
        .start_export(ExportKind::Folder, &dir.path().join("early"))
        .unwrap_err();
    assert!(err.contains("run the pipeline"), "{err}");
    editor.place_sample_truth(0.0);
    editor.run_pipeline(0.0);
    assert!(editor.reached_muscles(), "{:?}", editor.notices());
    editor.set_tab(Tab::View3d);
    editor.view3d_mut().scan_style = ScanStyle::Hidden;
    editor.view3d_mut().adapted_style = AdaptedStyle::Textured;
    let mut harness = Harness::builder()
        .with_size([1200.0, 800.0])
        .renderer(WgpuTestRenderer::from_render_state(rs))
        .build_ui_state(|ui, editor: &mut Editor| editor.ui(ui), editor);
    harness.run_steps(3);

    // The model folder, from the menu.
    let folder = dir.path().join("anna");
    harness.get_by_label("File").click();
    harness.run_steps(2);
    harness.get_by_label("Export").click();
    harness.run_steps(2);
    harness
        .get_by_label("Adapted model folder (OBJ + rig.json)...")
        .click();
    harness.run_steps(2);
    harness.get_by_label("Folder:").focus();
    harness.step();
    harness
        .get_by_label("Folder:")
        .type_text(&folder.display().to_string());
    harness.step();
    harness.get_by_label("Save").click();
    harness.run_steps(2);
    wait_for_export(&mut harness);
    let notice = harness.state().notices().last().unwrap().clone();
    assert_eq!(notice.level, Level::Info, "{}", notice.text);
    let model = facefit::model::folder::load_model(&folder).expect("the folder loads as a model");
    let fitted = harness.state().output().unwrap().model.clone().unwrap();
    assert_eq!(model.skin.positions.len(), fitted.skin.positions.len());
    let max_moved = model
        .skin
        .positions
        .iter()
        .zip(&fitted.skin.positions)
        .map(|(a, b)| a.distance(*b))
        .fold(0.0f32, f32::max);
    assert!(
        max_moved < 1e-3,
        "the written skin is the fitted one ({max_moved})"
    );
    assert_eq!(model.rig.units, "mm", "the sample is in millimetres");
    let report: Report = serde_json::from_str(
        &std::fs::read_to_string(folder.join("report.json")).expect("report.json is written"),
    )
    .expect("report.json parses");
    assert_eq!(report.skin_vertices, model.skin.positions.len());
    assert!(folder.join("skin.mtl").exists() && folder.join("albedo.png").exists());
    image::open(folder.join("albedo.png")).expect("the texture loads");

    // A folder export onto a file is refused up front; one the worker cannot write names the path.
    let file = dir.path().join("a-file.txt");
    std::fs::write(&file, "x").unwrap();
    let err = harness
        .state_mut()
        .start_export(ExportKind::Folder, &file)
        .unwrap_err();
    assert!(
        err.contains("a-file.txt") && err.contains("is a file"),
        "{err}"
    );
    harness
        .state_mut()
        .start_export(ExportKind::Folder, &file.join("under"))
        .expect("the export starts");
    harness.step();
    wait_for_export(&mut harness);
    let notice = harness.state().notices().last().unwrap().clone();
    assert_eq!(notice.level, Level::Error, "{}", notice.text);
    assert!(
        notice.text.contains("a-file.txt/under") && !notice.text.contains('\n'),
        "{}",
        notice.text
    );

    // The GLB (expressions baked as morph targets).
    let glb = dir.path().join("anna.glb");
    harness
        .state_mut()
        .start_export(
            ExportKind::Glb(ShapeSet::Expressions),
            &dir.path().join("anna"),
        )
        .expect("the export starts");
    harness.step();
    wait_for_export(&mut harness);
    let notice = harness.state().notices().last().unwrap().clone();
    assert_eq!(notice.level, Level::Info, "{}", notice.text);
    let bytes = std::fs::read(&glb).expect("the GLB is written");
    let document = gltf::Gltf::from_slice(&bytes).expect("the GLB parses");
    let skin = document
        .meshes()
        .find(|m| m.name() == Some("skin"))
        .expect("a skin mesh");
    let primitive = skin.primitives().next().expect("a primitive");
    assert_eq!(
        primitive.morph_targets().count(),
        EXPRESSION_NAMES.len() - 1,
        "one target per expression but neutral"
    );
    assert_eq!(
        primitive
            .get(&gltf::Semantic::Positions)
            .expect("positions")
            .count(),
        fitted.skin.positions.len()
    );
    assert_eq!(
        document.images().count(),
        1,
        "the scan's texture is embedded"
    );
    // And facefit's own loader reads it back.
    facefit::io::mesh::load_mesh(&glb).expect("facefit loads the GLB");

    // ARKit's blendshapes, chosen in the glTF prompt: the targets carry ARKit's names.
    let arkit = dir.path().join("anna-arkit.glb");
    harness.get_by_label("File").click();
    harness.run_steps(2);
    harness.get_by_label("Export").click();
    harness.run_steps(2);
    harness.get_by_label("glTF binary (.glb)...").click();
    harness.run_steps(2);
    harness.get_by_label("ARKit").click();
    harness.step();
    harness.get_by_label("Path:").focus();
    harness.step();
    harness
        .get_by_label("Path:")
        .type_text(&arkit.display().to_string());
    harness.step();
    harness.get_by_label("Save").click();
    harness.run_steps(2);
    wait_for_export(&mut harness);
    let notice = harness.state().notices().last().unwrap().clone();
    assert_eq!(notice.level, Level::Info, "{}", notice.text);
    let document = gltf::Gltf::from_slice(&std::fs::read(&arkit).expect("the GLB is written"))
        .expect("the GLB parses");
    let skin = document
        .meshes()
        .find(|m| m.name() == Some("skin"))
        .expect("a skin mesh");
    let names = skin
        .extras()
        .as_ref()
        .map(|raw| serde_json::from_str::<serde_json::Value>(raw.get()).unwrap())
        .expect("the skin's extras");
    let names: Vec<&str> = names["targetNames"]
        .as_array()
        .expect("targetNames")
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    for name in ["eyeBlinkLeft", "jawOpen", "mouthSmileRight", "browInnerUp"] {
        assert!(names.contains(&name), "{name} not in {names:?}");
    }
    assert_eq!(
        skin.primitives().next().unwrap().morph_targets().count(),
        names.len()
    );

    // The screenshot, at the view's size and twice it.
    let one = dir.path().join("view.png");
    let (w, h) = harness
        .state_mut()
        .save_screenshot(&one, 1, 0.0)
        .expect("the screenshot is saved");
    let two = dir.path().join("view2x.png");
    let size2 = harness
        .state_mut()
        .save_screenshot(&two, 2, 0.0)
        .expect("the 2x screenshot is saved");
    assert_eq!(size2, (2 * w, 2 * h));
    let shot = image::open(&one).expect("the PNG loads").to_rgba8();
    assert_eq!(shot.dimensions(), (w, h));
    assert_eq!(
        image::open(&two).unwrap().to_rgba8().dimensions(),
        (2 * w, 2 * h)
    );
    assert!(w > 400 && h > 300, "the view's size: {w} x {h}");
    // The face is in it: a good share of the pixels differ from the background's corner.
    let corner = shot.get_pixel(2, 2).0;
    let face = shot
        .pixels()
        .filter(|p| {
            (0..3)
                .map(|i| (i32::from(p.0[i]) - i32::from(corner[i])).abs())
                .sum::<i32>()
                > 24
        })
        .count();
    let share = face as f64 / f64::from(w * h);
    assert!(share > 0.05 && share < 0.95, "face pixels {share:.3}");
    // Written through the atomic helper: no temporary is left.
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    if let Ok(keep) = std::env::var("FACEFIT_KEEP_SCREENSHOT") {
        std::fs::copy(&two, keep).unwrap();
    }
}
