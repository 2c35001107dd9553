//! The landmarks JSON reader (`facefit-landmarks/1`) and what `facefit adapt` makes of a file: a
//! parsed file turns into target landmarks or a one-line error, and saving and re-reading it gives
//! the same file.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

use facefit::io::landmarks::LandmarksFile;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(file) = LandmarksFile::parse(text) else {
        return;
    };
    match LandmarksFile::parse(&file.to_json()) {
        Ok(again) => assert_eq!(again, file, "saving and re-reading changes the landmarks"),
        Err(e) => panic!("a parsed file does not re-read after saving: {e:?}"),
    }
    let path = Path::new("fuzz.landmarks.json");
    match facefit::cli::adapt::target_landmarks(&file, path) {
        Ok(_) => {}
        Err(e) => {
            let shown = format!("{e:#}");
            assert!(
                shown.contains("fuzz.landmarks.json") && !shown.contains('\n'),
                "{shown}"
            );
        }
    }
});
