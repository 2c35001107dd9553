//! The project reader (`*.facefit`, `facefit-project/1`): any text is a project or a readable error
//! (with a line for malformed JSON), never a panic; a parsed project saves and re-reads as itself; and
//! the paths it names resolve against a folder without panicking.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

use facefit::io::project::{resolve, ProjectFile};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let project = match ProjectFile::parse(text) {
        Ok(p) => p,
        Err(problem) => {
            assert!(!problem.message.is_empty(), "an empty message for {text:?}");
            assert!(problem.line.is_none_or(|l| l >= 1));
            return;
        }
    };
    match ProjectFile::parse(&project.to_json()) {
        Ok(again) => assert_eq!(again, project, "saving and re-reading changes the project"),
        Err(e) => panic!("a parsed project does not re-read after saving: {e:?}"),
    }
    let dir = Path::new("/projects");
    let _ = resolve(dir, &project.generic);
    for path in project.scan.path.iter().chain(&project.scan.texture) {
        let _ = resolve(dir, path);
    }
});
