//! File > Recent files survive a restart: a new editor that keeps its list in the same folder starts
//! with the files the last one opened, newest first.
#![cfg(feature = "gui")]

use std::path::Path;

use facefit::app::prompts::OpenKind;
use facefit::app::{Editor, Session};

#[test]
fn recent_files_survive_a_restart_of_the_editor() {
    let dir = tempfile::tempdir().unwrap();
    let mut first = Editor::new(Session::default());
    first.persist_recent_in(dir.path());
    assert!(first.recent_files().is_empty());
    first.add_recent(OpenKind::Scan, Path::new("/scans/head.obj"));
    first.add_recent(OpenKind::Project, Path::new("/work/head.facefit"));
    first.add_recent(OpenKind::Scan, Path::new("/scans/head.obj"));
    drop(first);
    let mut second = Editor::new(Session::default());
    second.persist_recent_in(dir.path());
    assert_eq!(
        second.recent_files(),
        &[
            (OpenKind::Scan, Path::new("/scans/head.obj").to_path_buf()),
            (
                OpenKind::Project,
                Path::new("/work/head.facefit").to_path_buf()
            ),
        ]
    );
    // An editor that keeps nothing does not touch the list.
    let mut memory_only = Editor::new(Session::default());
    memory_only.add_recent(OpenKind::Generic, Path::new("/models/generic"));
    let mut third = Editor::new(Session::default());
    third.persist_recent_in(dir.path());
    assert_eq!(third.recent_files().len(), 2);
}
