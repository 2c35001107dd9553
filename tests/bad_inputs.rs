//! The bad-input corpus of the reliability issue, beyond the loader fixtures of `io_bad_inputs.rs`:
//! the small files committed in `tests/bad_inputs/` (size claims, encodings, textures and landmark files
//! that are wrong), and scans and landmarks a user gets wrong, made from a synthetic scan by the helpers
//! below and run through the real `facefit adapt`. Each bad input ends the command with a non-zero exit
//! and one clear line on stderr and no panic; the ones facefit can work with (a scan in metres or
//! micrometres, upside down) proceed and say what they assumed.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use facefit::io::image::load_image;
use facefit::io::landmarks::{LandmarksFile, LANDMARK_NAMES};
use facefit::io::load_mesh;
use facefit::synth::{SynthOptions, SynthScan};
use glam::{Vec2, Vec3};

/// Records the largest single allocation made on a thread while that thread asks for it, so a test can
/// show a loader did not believe a size claim (a `Vec::with_capacity(2^31)` would show up here).
struct LargestAllocation;

thread_local! {
    static TRACKING: Cell<bool> = const { Cell::new(false) };
    static LARGEST: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for LargestAllocation {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(new_size);
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

fn note(size: usize) {
    // `try_with`: the allocator also runs while thread-locals are torn down.
    let _ = TRACKING.try_with(|t| {
        if t.get() {
            let _ = LARGEST.try_with(|l| l.set(l.get().max(size)));
        }
    });
}

#[global_allocator]
static ALLOCATOR: LargestAllocation = LargestAllocation;

/// Runs `f`, returning its result and the largest single allocation it made on this thread.
fn largest_allocation<T>(f: impl FnOnce() -> T) -> (T, usize) {
    LARGEST.with(|l| l.set(0));
    TRACKING.with(|t| t.set(true));
    let out = f();
    TRACKING.with(|t| t.set(false));
    (out, LARGEST.with(Cell::get))
}

/// The committed corpus.
fn corpus_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/bad_inputs"))
}

/// Which reader a committed file is for.
#[derive(Clone, Copy, Debug)]
enum Reader {
    Mesh,
    Image,
    Landmarks,
}

/// Every file of `tests/bad_inputs/`, its reader and words its error must contain.
const COMMITTED: &[(&str, Reader, &str)] = &[
    // Face counts that would need 2 GB and more: refused from the header, before any allocation.
    ("faces_2g_le.ply", Reader::Mesh, "2147483647 face"),
    ("faces_2g_ascii.ply", Reader::Mesh, "2147483647 face"),
    ("faces_2e40_be.ply", Reader::Mesh, "1099511627776 face"),
    // Text in an encoding the formats do not allow.
    ("utf16.ply", Reader::Mesh, "not a PLY file"),
    ("utf16.obj", Reader::Mesh, "not an OBJ text file"),
    ("half_written.obj", Reader::Mesh, "at least 3 vertices"),
    // Textures that are not images.
    ("not_an_image.png", Reader::Image, "image"),
    ("zero_bytes.jpg", Reader::Image, "image"),
    // Landmark files from an older version or hand-edited wrongly.
    (
        "old_format.landmarks.json",
        Reader::Landmarks,
        "expected \"facefit-landmarks/1\"",
    ),
    ("nan.landmarks.json", Reader::Landmarks, "line 14"),
    ("overflow.landmarks.json", Reader::Landmarks, "infinite"),
    (
        "missing.landmarks.json",
        Reader::Landmarks,
        "\"mouth_left\" is missing",
    ),
    ("wrong_shape.landmarks.json", Reader::Landmarks, "line 1"),
    (
        "no_image.landmarks.json",
        Reader::Landmarks,
        "without the \"image\"",
    ),
];

#[test]
fn every_committed_bad_input_gives_a_clear_error_naming_the_file() {
    let listed: Vec<String> = std::fs::read_dir(corpus_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    for name in &listed {
        assert!(
            COMMITTED.iter().any(|(n, ..)| n == name),
            "tests/bad_inputs/{name} is not in COMMITTED"
        );
    }
    let mut failures = Vec::new();
    for &(name, reader, needle) in COMMITTED {
        let path = corpus_dir().join(name);
        let (result, largest) = largest_allocation(|| match reader {
            Reader::Mesh => load_mesh(&path).map(|_| ()),
            Reader::Image => load_image(&path).map(|_| ()),
            Reader::Landmarks => LandmarksFile::load(&path).map(|_| ()),
        });
        let shown = match result {
            Ok(()) => {
                failures.push(format!("{name}: loaded but should fail"));
                continue;
            }
            Err(e) => e.to_string(),
        };
        if !shown.contains(name) || !shown.contains(needle) || shown.contains('\n') {
            failures.push(format!(
                "{name}: expected one line naming it with {needle:?}: {shown}"
            ));
        }
        // Reading a file of a few hundred bytes needs nothing near a megabyte.
        if largest > 1 << 20 {
            failures.push(format!(
                "{name}: allocated {largest} bytes at once: {shown}"
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_2gb_face_claim_is_refused_fast_without_allocating_it() {
    // The claim is in the header; the body holds one face. A loader that reserved the claimed faces
    // would allocate 2^31 × 12 bytes here.
    for name in ["faces_2g_le.ply", "faces_2g_ascii.ply", "faces_2e40_be.ply"] {
        let t = std::time::Instant::now();
        let (result, largest) = largest_allocation(|| load_mesh(&corpus_dir().join(name)));
        let e = result.unwrap_err();
        assert!(e.message.contains("but the file holds only"), "{e}");
        assert!(largest < 64 << 10, "{name}: {largest} bytes at once");
        // Generous: only a loader that walks the claimed count would take this long.
        assert!(t.elapsed().as_secs() < 5, "{name}: {:?}", t.elapsed());
    }
}

/// The synthetic scan every CLI case starts from: 10k triangles, frontal, millimetres, no holes.
fn base() -> &'static SynthScan {
    static SCAN: OnceLock<SynthScan> = OnceLock::new();
    SCAN.get_or_init(|| {
        facefit::synth::generate(&SynthOptions {
            seed: 4,
            triangles: facefit::synth::options::MIN_TRIANGLES,
            ..SynthOptions::default()
        })
    })
}

/// A folder holding every case's scan folder, removed when the test binary exits.
fn work() -> &'static Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| tempfile::tempdir().unwrap()).path()
}

/// The base scan changed by `edit`, written as a `facefit synth` folder named `name`.
fn variant(name: &str, edit: impl FnOnce(&mut SynthScan)) -> PathBuf {
    let mut scan = base().clone();
    edit(&mut scan);
    let dir = work().join(name);
    facefit::synth::write_scan(&dir, &scan).unwrap();
    dir
}

/// A landmark's pixel on the base scan's reflectance image.
fn pixel(name: &str) -> Vec2 {
    Vec2::from_array(base().landmarks.pixels[name])
}

fn set_pixel(scan: &mut SynthScan, name: &str, p: Vec2) {
    scan.landmarks.pixels.insert(name.to_string(), p.to_array());
}

/// `facefit --quiet adapt` on a scan folder (its scan.obj and landmarks.json), plus `extra` arguments.
fn adapt(dir: &Path, extra: &[&str]) -> std::process::Output {
    let out = dir.join("adapted");
    Command::new(env!("CARGO_BIN_EXE_facefit"))
        .arg("--quiet")
        .arg("adapt")
        .arg("--scan")
        .arg(dir.join("scan.obj"))
        .arg("--landmarks")
        .arg(dir.join("landmarks.json"))
        .arg("--out")
        .arg(&out)
        .args(extra)
        .env_remove("FACEFIT_MAX_TRIANGLES")
        .output()
        .unwrap()
}

/// The command failed with exactly one line on stderr, `error: ...` containing `needle`.
fn assert_refused(case: &str, run: &std::process::Output, needle: &str) {
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success(), "{case}: succeeded: {stderr}");
    assert!(!stderr.contains("panicked"), "{case}: {stderr}");
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{case}: not one line: {stderr}");
    assert!(
        lines[0].starts_with("error: ") && lines[0].contains(needle),
        "{case}: expected {needle:?} in: {stderr}"
    );
}

#[test]
fn a_texture_that_is_not_an_image_stops_adapt_with_one_line() {
    let dir = variant("texture", |_| {});
    let texture = corpus_dir().join("not_an_image.png");
    let run = adapt(&dir, &["--texture", texture.to_str().unwrap()]);
    assert_refused("texture", &run, "not_an_image.png");
    assert!(!dir.join("adapted").exists(), "a folder was written");
}

#[test]
fn bad_files_given_to_adapt_stop_it_with_one_line() {
    let dir = variant("files", |_| {});
    for (flag, file, needle) in [
        ("--scan", "faces_2g_le.ply", "faces_2g_le.ply"),
        ("--scan", "half_written.obj", "half_written.obj: line 6"),
        (
            "--landmarks",
            "old_format.landmarks.json",
            "facefit-landmarks/0",
        ),
        ("--landmarks", "nan.landmarks.json", "line 14"),
    ] {
        let path = corpus_dir().join(file);
        let mut args = vec![
            "--quiet".to_string(),
            "adapt".into(),
            "--out".into(),
            dir.join("adapted").display().to_string(),
        ];
        for (f, default) in [("--scan", "scan.obj"), ("--landmarks", "landmarks.json")] {
            args.push(f.into());
            args.push(if f == flag {
                path.display().to_string()
            } else {
                dir.join(default).display().to_string()
            });
        }
        let run = Command::new(env!("CARGO_BIN_EXE_facefit"))
            .args(&args)
            .output()
            .unwrap();
        assert_refused(file, &run, needle);
    }
}

/// Runs a landmark case: the base scan with `edit` applied, refused with `needle`.
fn refused_case(name: &str, needle: &str, edit: impl FnOnce(&mut SynthScan)) {
    let dir = variant(name, edit);
    assert_refused(name, &adapt(&dir, &[]), needle);
}

#[test]
fn a_landmark_outside_the_image_is_refused() {
    refused_case("outside", "outside the 640×480 image", |s| {
        set_pixel(s, "left_eye_outer", Vec2::new(655.0, 170.0));
    });
}

#[test]
fn a_landmark_on_the_background_is_refused() {
    refused_case(
        "background",
        "mouth_left at pixel (3.5, 3.5) is not on the scan",
        |s| {
            set_pixel(s, "mouth_left", Vec2::new(3.5, 3.5));
        },
    );
}

#[test]
fn a_landmark_in_a_hole_is_refused() {
    // Cut a hole of 6 pixels' radius around the left mouth corner out of the scan.
    refused_case("hole", "mouth_left at pixel", |s| {
        let (w, h) = (s.reflectance.width() as f32, s.reflectance.height() as f32);
        let to_pixel = |uv: Vec2| Vec2::new(uv.x * w, (1.0 - uv.y) * h);
        let centre = pixel("mouth_left");
        let uvs = s.scan.uvs.clone().unwrap();
        let before = s.scan.triangles.len();
        s.scan.triangles.retain(|t| {
            t.iter()
                .all(|&v| to_pixel(uvs[v as usize]).distance(centre) > 6.0)
        });
        assert!(s.scan.triangles.len() < before);
    });
}

#[test]
fn duplicated_landmarks_are_refused() {
    refused_case(
        "duplicated",
        "landmarks mouth_right and mouth_left are on top of each other",
        |s| set_pixel(s, "mouth_left", pixel("mouth_right")),
    );
}

#[test]
fn both_eyes_on_one_point_are_refused() {
    refused_case(
        "one_eye",
        "right eye and left eye are on top of each other",
        |s| {
            set_pixel(s, "left_eye_inner", pixel("right_eye_inner"));
            set_pixel(s, "left_eye_outer", pixel("right_eye_outer"));
        },
    );
}

#[test]
fn a_mouth_on_the_eye_line_is_refused() {
    // Each mouth corner in the middle of an eye: on the scan, and on the line through the eyes.
    refused_case(
        "mouth_on_eye_line",
        "mouth corners lie on the line through the eyes",
        |s| {
            let mid = |a: &str, b: &str| (pixel(a) + pixel(b)) * 0.5;
            set_pixel(s, "mouth_right", mid("right_eye_outer", "right_eye_inner"));
            set_pixel(s, "mouth_left", mid("left_eye_inner", "left_eye_outer"));
        },
    );
}

#[test]
fn a_scan_whose_back_faces_the_reflectance_camera_is_refused() {
    // The face turned away from the camera (half a turn about y): the camera, still on +z, sees the
    // scan from behind, so its image and the texture coordinates projected from it are mirrored; the
    // landmarks are clicked where the features show.
    refused_case("back", "faces away from the reflectance camera", |s| {
        for p in &mut s.scan.positions {
            *p = Vec3::new(-p.x, p.y, -p.z);
        }
        for uv in s.scan.uvs.as_mut().unwrap() {
            uv.x = 1.0 - uv.x;
        }
        let w = s.reflectance.width() as f32;
        for name in LANDMARK_NAMES {
            let p = pixel(name);
            set_pixel(s, name, Vec2::new(w - p.x, p.y));
        }
        image::imageops::flip_horizontal_in_place(&mut s.reflectance);
    });
}

#[test]
fn a_scan_over_the_triangle_limit_is_refused_before_it_is_read() {
    let dir = variant("limit", |_| {});
    let run = adapt(&dir, &["--max-triangles", "5000"]);
    assert_refused("limit flag", &run, "more than the limit of 5000");
    let run = Command::new(env!("CARGO_BIN_EXE_facefit"))
        .args(["--quiet", "adapt", "--scan"])
        .arg(dir.join("scan.obj"))
        .arg("--landmarks")
        .arg(dir.join("landmarks.json"))
        .arg("--out")
        .arg(dir.join("adapted"))
        .env("FACEFIT_MAX_TRIANGLES", "2_000")
        .output()
        .unwrap();
    assert_refused("limit env", &run, "more than the limit of 2000");
    let run = Command::new(env!("CARGO_BIN_EXE_facefit"))
        .args(["--quiet", "adapt", "--scan"])
        .arg(dir.join("scan.obj"))
        .arg("--landmarks")
        .arg(dir.join("landmarks.json"))
        .arg("--out")
        .arg(dir.join("adapted"))
        .env("FACEFIT_MAX_TRIANGLES", "many")
        .output()
        .unwrap();
    assert_refused("limit env word", &run, "FACEFIT_MAX_TRIANGLES=\"many\"");
}

/// What `facefit adapt` made of a scan that it could work with.
struct Proceeded {
    report: serde_json::Value,
    stderr: String,
}

fn proceeds(name: &str, edit: impl FnOnce(&mut SynthScan)) -> Proceeded {
    let dir = variant(name, edit);
    let run = Command::new(env!("CARGO_BIN_EXE_facefit"))
        .args(["adapt", "--scan"])
        .arg(dir.join("scan.obj"))
        .arg("--landmarks")
        .arg(dir.join("landmarks.json"))
        .arg("--out")
        .arg(dir.join("adapted"))
        .env_remove("FACEFIT_MAX_TRIANGLES")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr).into_owned();
    assert!(run.status.success(), "{name}: {stderr}");
    let text = std::fs::read_to_string(dir.join("adapted/report.json")).unwrap();
    Proceeded {
        report: serde_json::from_str(&text).unwrap(),
        stderr,
    }
}

#[test]
fn scans_in_metres_micrometres_or_upside_down_proceed_and_say_what_was_assumed() {
    let scaled = |factor: f32| {
        move |s: &mut SynthScan| {
            for p in &mut s.scan.positions {
                *p *= factor;
            }
        }
    };
    let mm = proceeds("mm", |_| {});
    let cases = [
        ("m", proceeds("m", scaled(1e-3)), 1000.0),
        ("um", proceeds("um", scaled(1e3)), 1e-3),
        (
            "upside_down",
            proceeds("upside_down", |s| {
                for p in &mut s.scan.positions {
                    *p = Vec3::new(-p.x, -p.y, p.z);
                }
            }),
            1.0,
        ),
    ];
    let mm_rms = mm.report["surface_distance_iod"]["rms"].as_f64().unwrap();
    let mm_per_unit_mm = mm.report["mm_per_unit"].as_f64().unwrap();
    for (name, run, mm_per_unit) in cases {
        let r = &run.report;
        // The OBJ does not state a unit: it is estimated from the IOD and said so, in report.json and on
        // the summary line.
        assert_eq!(r["units"], "unknown", "{name}");
        assert_eq!(r["mm_per_unit_estimated"], true, "{name}");
        let estimated = r["mm_per_unit"].as_f64().unwrap();
        let expected = mm_per_unit * mm_per_unit_mm;
        assert!(
            (estimated / expected - 1.0).abs() < 1e-3,
            "{name}: {estimated} mm per unit, expected {expected}"
        );
        assert!(
            run.stderr.contains("unit unknown, taken as"),
            "{name}: {}",
            run.stderr
        );
        assert!(run.stderr.contains("estimated"), "{name}: {}", run.stderr);
        // Scale and pose do not change the fit, measured in IODs.
        let rms = r["surface_distance_iod"]["rms"].as_f64().unwrap();
        assert!(
            (rms - mm_rms).abs() < 1e-3 * mm_rms.max(1e-3),
            "{name}: surface rms {rms} × IOD, {mm_rms} in mm"
        );
        assert_eq!(
            r["flipped_triangles"], mm.report["flipped_triangles"],
            "{name}"
        );
    }
}
