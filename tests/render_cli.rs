//! `facefit render` end to end: the generic model's views are non-empty, centred PNGs of the asked
//! size; bad arguments fail with one clear line.
#![cfg(feature = "gui")]

use std::process::Command;

fn facefit() -> Command {
    Command::new(env!("CARGO_BIN_EXE_facefit"))
}

fn generic() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/generic")
}

#[test]
fn renders_the_generic_from_each_view_centred() {
    if facefit::render::gpu_available_or_skip("renders_the_generic_from_each_view_centred")
        .expect("FACEFIT_REQUIRE_GPU is set but no GPU adapter exists")
        .is_none()
    {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for view in ["front", "three-quarter", "side"] {
        let out = dir.path().join(format!("{view}.png"));
        let status = facefit()
            .args(["--quiet", "render", "--model"])
            .arg(generic())
            .args(["--view", view, "--size", "300x240", "--out"])
            .arg(&out)
            .status()
            .unwrap();
        assert!(status.success(), "{view}: {status}");
        let image = image::open(&out).unwrap().to_rgba8();
        assert_eq!(image.dimensions(), (300, 240));
        let bg = *image.get_pixel(0, 0);
        let fg: Vec<(u32, u32)> = image
            .enumerate_pixels()
            .filter(|(_, _, p)| (0..3).any(|c| p[c].abs_diff(bg[c]) > 8))
            .map(|(x, y, _)| (x, y))
            .collect();
        let share = fg.len() as f32 / (300.0 * 240.0);
        assert!(share > 0.2, "{view}: the face covers only {share}");
        let (lo_x, hi_x) = (
            fg.iter().map(|p| p.0).min().unwrap(),
            fg.iter().map(|p| p.0).max().unwrap(),
        );
        let (lo_y, hi_y) = (
            fg.iter().map(|p| p.1).min().unwrap(),
            fg.iter().map(|p| p.1).max().unwrap(),
        );
        // Centred: the face's bounding box is centred in the image within 6 % of its size.
        let cx = (lo_x + hi_x) as f32 / 2.0;
        let cy = (lo_y + hi_y) as f32 / 2.0;
        assert!((cx - 150.0).abs() < 18.0, "{view}: centre x {cx}");
        assert!((cy - 120.0).abs() < 15.0, "{view}: centre y {cy}");
    }
}

#[test]
fn bad_arguments_fail_with_a_clear_message() {
    let out = std::env::temp_dir().join("facefit-render-never-written.png");
    let run = |args: &[&str]| {
        let output = facefit().args(args).output().unwrap();
        assert!(!output.status.success(), "{args:?} should fail");
        String::from_utf8_lossy(&output.stderr).to_string()
    };
    let out_str = out.to_str().unwrap();
    let err = run(&["render", "--view", "front", "--out", out_str]);
    assert!(err.contains("--model") && err.contains("--scan"), "{err}");
    let err = run(&[
        "render", "--scan", "x.obj", "--view", "front", "--size", "12", "--out", out_str,
    ]);
    assert!(err.contains("expected WxH"), "{err}");
    let err = run(&[
        "render",
        "--scan",
        "/nonexistent/scan.obj",
        "--view",
        "side",
        "--out",
        out_str,
    ]);
    assert!(err.contains("/nonexistent/scan.obj"), "{err}");
    assert!(!out.exists());
}
