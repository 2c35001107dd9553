//! The model folder reader with a fuzzed `rig.json` (the other files are the bundled generic's): the
//! folder loads or gives a `ModelError`; a folder that loads adapts to a small synthetic scan with the
//! true landmarks, or says why not, and never gives NaN.
//!
//! There is no `.facefit` project reader yet (DESIGN §4 describes the format; the editor does not save
//! projects), so this target and `script` stand in for the "project JSON" target.
#![no_main]

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;
#[path = "fit.rs"]
mod fit;

/// A copy of the bundled generic folder in the scratch folder, made once.
fn folder() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = common::scratch().join("generic");
        std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
        for entry in std::fs::read_dir(fit::generic_dir()).unwrap_or_else(|e| panic!("{e}")) {
            let entry = entry.unwrap_or_else(|e| panic!("{e}"));
            std::fs::copy(entry.path(), dir.join(entry.file_name()))
                .unwrap_or_else(|e| panic!("{e}"));
        }
        dir
    })
}

fuzz_target!(|data: &[u8]| {
    let dir = folder();
    let rig = dir.join("rig.json");
    std::fs::write(&rig, data).unwrap_or_else(|e| panic!("{e}"));
    let model = match facefit::model::folder::load_model(dir) {
        Ok(m) => m,
        Err(e) => {
            let shown = e.to_string();
            assert!(!shown.contains('\n'), "error is not one line: {shown}");
            return;
        }
    };
    let scene = fit::scene();
    let target = fit::pixel_target(scene.pixels);
    let options = facefit::adapt::AdaptOptions::default();
    if let Ok(adapted) = facefit::adapt::run(
        &model,
        &scene.scan,
        &target,
        None,
        &options,
        &facefit::adapt::Control::none(),
    ) {
        fit::check_finite(&adapted);
    }
});
