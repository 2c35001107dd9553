//! Writing a synthetic scan as a folder (DESIGN §5): `scan.obj` + `scan.mtl` textured with
//! `reflectance.png`, `landmarks.json`, `truth.json` and `truth_surface.obj`, each written atomically.

use std::path::Path;

use image::ImageEncoder as _;

use crate::io::atomic::write_atomic_bytes;
use crate::io::obj_write::{write_obj_commented, ObjMaterial, ObjPart};
use crate::io::FileError;

use super::atlas::TWO_VIEW_YAW_DEG;
use super::generate::{SynthScan, REFLECTANCE_FILE, TRUTH_SURFACE_FILE};
use super::options::Atlas;

/// The files `write_scan` writes, in the order it writes them.
pub const SCAN_FILES: [&str; 6] = [
    REFLECTANCE_FILE,
    "scan.obj",
    "scan.mtl",
    "landmarks.json",
    "truth.json",
    TRUTH_SURFACE_FILE,
];

/// Writes `scan` into `dir` (created if missing). The same scan always gives the same bytes.
pub fn write_scan(dir: &Path, scan: &SynthScan) -> Result<(), FileError> {
    write_scan_with_progress(dir, scan, &mut |_| {})
}

/// `write_scan`, calling `progress` with each file's name after it is written.
pub fn write_scan_with_progress(
    dir: &Path,
    scan: &SynthScan,
    progress: &mut dyn FnMut(&str),
) -> Result<(), FileError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| FileError::new(dir, format!("cannot create the folder: {e}")))?;

    let png_path = dir.join(REFLECTANCE_FILE);
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(
            scan.reflectance.as_raw(),
            scan.reflectance.width(),
            scan.reflectance.height(),
            image::ExtendedColorType::Rgb8,
        )
        .map_err(|e| FileError::new(&png_path, format!("cannot encode PNG: {e}")))?;
    write_atomic_bytes(&png_path, &png)
        .map_err(|e| FileError::new(&png_path, format!("cannot write: {e}")))?;
    progress(REFLECTANCE_FILE);

    let units = format!("units: {}", scan.truth.units);
    let atlas = match scan.atlas {
        Atlas::Single => "texture coordinates project into reflectance.png".to_string(),
        Atlas::TwoView => format!(
            "texture coordinates: two-view atlas reflectance.png, the subject's right half in the left photo, the left half in the right photo (turned {TWO_VIEW_YAW_DEG} degrees); the seam at the midline has two vt per v"
        ),
    };
    let header = [
        "facefit synthetic scan (facefit synth)",
        units.as_str(),
        atlas.as_str(),
    ];
    let material = ObjMaterial {
        name: "scan".into(),
        diffuse: [1.0, 1.0, 1.0],
        texture: Some(png_path),
    };
    write_obj_commented(
        &dir.join("scan.obj"),
        &header,
        &[ObjPart {
            name: "scan",
            mesh: &scan.scan,
        }],
        Some(&material),
    )?;
    progress("scan.obj");
    progress("scan.mtl");

    let landmarks_path = dir.join("landmarks.json");
    write_atomic_bytes(&landmarks_path, scan.landmarks.to_json().as_bytes())
        .map_err(|e| FileError::new(&landmarks_path, format!("cannot write: {e}")))?;
    progress("landmarks.json");

    let truth_path = dir.join("truth.json");
    write_atomic_bytes(&truth_path, scan.truth.to_json().as_bytes())
        .map_err(|e| FileError::new(&truth_path, format!("cannot write: {e}")))?;
    progress("truth.json");

    let truth_units = format!("noise-free truth surface, units: {}", scan.truth.units);
    write_obj_commented(
        &dir.join(TRUTH_SURFACE_FILE),
        &[truth_units.as_str()],
        &[ObjPart {
            name: "truth_surface",
            mesh: &scan.truth_surface,
        }],
        None,
    )?;
    progress(TRUTH_SURFACE_FILE);
    Ok(())
}
