//! The 3D view on the real sample, rendered through egui-wgpu like the window does: after the pipeline
//! has run, the view shows the adapted face, the stage selector changes what it shows, and a drag orbits
//! the camera. Needs a wgpu adapter (lavapipe will do); skipped with a notice without one unless
//! FACEFIT_REQUIRE_GPU is set.
#![cfg(feature = "gui")]

mod app_common;

use egui::Pos2;
use egui_kittest::SnapshotOptions;
use facefit::app::state::ShownStage;
use facefit::app::viewport_state::AdaptedStyle;

/// Pixels of the rendered window (inside the 3D view's area) whose colour is not the view's background.
fn face_pixels(image: &image::RgbaImage) -> Vec<(u32, u32, [u8; 4])> {
    // The view's background, `render::scene::BACKGROUND` in sRGB bytes.
    let bg = [59i32, 61, 66];
    let mut out = Vec::new();
    // Well inside the central area: right of the Pipeline panel, below the toolbar, above the status bar.
    for y in 150..image.height().saturating_sub(60) {
        for x in 320..image.width().saturating_sub(40) {
            let p = image.get_pixel(x, y).0;
            let d: i32 = (0..3).map(|i| (i32::from(p[i]) - bg[i]).abs()).sum();
            if d > 24 {
                out.push((x, y, p));
            }
        }
    }
    out
}

#[test]
fn the_view_shows_the_adapted_face_and_the_stage_selector_changes_it() {
    let Some(mut harness) = app_common::fitted_sample("app_view3d") else {
        return;
    };
    harness.state_mut().view3d_mut().adapted_style = AdaptedStyle::Shaded;
    harness.run_steps(3);
    // The committed picture of the 3D view after adaptation (adapted skin shaded, scan hidden).
    // Wall-clock figures print as dashes so the pixels repeat exactly; after a deliberate change,
    // regenerate with `UPDATE_SNAPSHOTS=1 cargo test --test app_view3d` and look at
    // tests/snapshots/view3d_adapted.png before committing it.
    harness.snapshot_options(
        "view3d_adapted",
        &SnapshotOptions::new().threshold(0.1).max_failed_pixels(0),
    );
    let muscles = harness.render().expect("the window renders");
    let face = face_pixels(&muscles);
    let area = ((muscles.width() - 360) * (muscles.height() - 210)) as usize;
    // The face fills a good part of the view, and the background shows around it (so this is the
    // rendered scene, not a placeholder filling the view).
    assert!(
        face.len() > area / 10 && face.len() < area * 9 / 10,
        "the adapted face covers {} of {area} view pixels",
        face.len()
    );

    // The skin after global adaptation alone is a different shape: the picture changes.
    harness.state_mut().set_shown(ShownStage::Global);
    harness.run_steps(2);
    let global = harness.render().expect("the window renders");
    let changed = (150..global.height() - 60)
        .flat_map(|y| (320..global.width() - 40).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let a = global.get_pixel(x, y).0;
            let b = muscles.get_pixel(x, y).0;
            (0..3)
                .map(|i| (i32::from(a[i]) - i32::from(b[i])).abs())
                .sum::<i32>()
                > 24
        })
        .count();
    assert!(
        changed > 500,
        "only {changed} pixels differ between the global and muscle stages"
    );

    // A left drag across the view orbits the camera.
    let yaw_before = harness
        .state_mut()
        .view3d_mut()
        .camera
        .expect("the view made its camera")
        .yaw_rad;
    let from = Pos2::new(800.0, 450.0);
    let to = Pos2::new(900.0, 450.0);
    app_common::drag(&mut harness, from, to, 10, true);
    let yaw_after = harness
        .state_mut()
        .view3d_mut()
        .camera
        .expect("camera")
        .yaw_rad;
    assert!(
        (yaw_after - yaw_before).abs() > 0.05,
        "yaw {yaw_before} -> {yaw_after}"
    );
}
