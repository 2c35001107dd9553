//! Saving cannot lose work: a writer killed (SIGKILL, as by a crash or the OOM killer) in the middle of
//! a large `io::write_atomic` leaves the previous file intact under its name, and nothing half-written
//! is visible there. The writer is this test binary run again as a child process.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use facefit::io::atomic::write_atomic_bytes;
use facefit::io::write_atomic;

/// Set in the child: the file it must (slowly) overwrite.
const CHILD_ENV: &str = "FACEFIT_TEST_ATOMIC_CHILD";
const OLD: &[u8] = b"the project as last saved\n";

/// The child's work: write a large file over `path`, a megabyte at a time, never finishing before the
/// parent kills it (at most 2 GiB, so a parent that fails to kill it does not fill the disk forever).
#[test]
#[ignore = "the child process of a_writer_killed_mid_way_leaves_the_old_file_intact"]
fn child_writes_slowly() {
    let Some(path) = std::env::var_os(CHILD_ENV) else {
        return;
    };
    let chunk = vec![b'x'; 1 << 20];
    let _ = write_atomic(Path::new(&path), |w| {
        for _ in 0..2048 {
            w.write_all(&chunk)?;
            w.flush()?;
            std::thread::sleep(Duration::from_millis(2));
        }
        Ok(())
    });
}

/// Set in the child: the folder it must (slowly) replace.
const FOLDER_CHILD_ENV: &str = "FACEFIT_TEST_ATOMIC_FOLDER_CHILD";

/// The child's work for the folder test: replace the folder, writing its first file at once and then
/// a large second one slowly, never finishing before the parent kills it.
#[test]
#[ignore = "the child process of a_folder_writer_killed_mid_way_leaves_the_old_folder_whole"]
fn child_writes_folder_slowly() {
    let Some(dir) = std::env::var_os(FOLDER_CHILD_ENV) else {
        return;
    };
    let _ = facefit::io::atomic::write_folder_atomic(Path::new(&dir), |d| {
        std::fs::write(d.join("report.json"), "new report")?;
        write_atomic(&d.join("albedo.png"), |w| {
            let chunk = vec![b'x'; 1 << 20];
            for _ in 0..2048 {
                w.write_all(&chunk)?;
                w.flush()?;
                std::thread::sleep(Duration::from_millis(2));
            }
            Ok(())
        })?;
        Ok(Vec::new())
    });
}

/// The files in `dir` other than `name` (the temporary ones a killed writer leaves).
fn others(dir: &Path, name: &str) -> Vec<PathBuf> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().is_some_and(|n| n != name))
        .collect()
}

#[test]
fn a_writer_killed_mid_way_leaves_the_old_file_intact() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("head.facefit");
    write_atomic_bytes(&path, OLD).unwrap();

    let mut child = Command::new(std::env::current_exe().unwrap())
        .args(["--ignored", "--exact", "child_writes_slowly", "--nocapture"])
        .env(CHILD_ENV, &path)
        .spawn()
        .unwrap();
    // Wait until the child has written several megabytes into its temporary file.
    let started = Instant::now();
    let written = loop {
        let size: u64 = others(dir.path(), "head.facefit")
            .iter()
            .filter_map(|p| std::fs::metadata(p).ok())
            .map(|m| m.len())
            .sum();
        if size >= 8 << 20 {
            break size;
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the writer exited ({status}) before it was killed");
        }
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "the writer wrote only {size} bytes in a minute"
        );
        std::thread::sleep(Duration::from_millis(5));
    };
    child.kill().unwrap(); // SIGKILL: no destructor, no clean-up runs in the child
    child.wait().unwrap();

    // The old file is whole under its name; what the writer had written is only in its temporary file,
    // which is hidden and never carries the final name.
    assert_eq!(std::fs::read(&path).unwrap(), OLD);
    let leftovers = others(dir.path(), "head.facefit");
    assert_eq!(leftovers.len(), 1, "{leftovers:?}");
    let tmp = leftovers[0]
        .file_name()
        .unwrap()
        .to_string_lossy()
        .into_owned();
    assert!(
        tmp.starts_with(".head.facefit.") && tmp.ends_with(".tmp"),
        "unexpected temporary {tmp}"
    );
    assert!(std::fs::metadata(&leftovers[0]).unwrap().len() >= written);

    // The next save replaces the file as usual.
    write_atomic_bytes(&path, b"saved again\n").unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"saved again\n");
}

#[test]
fn a_folder_writer_killed_mid_way_leaves_the_old_folder_whole() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("adapted");
    facefit::io::atomic::write_folder_atomic(&dir, |d| {
        std::fs::write(d.join("report.json"), "old report")?;
        std::fs::write(d.join("albedo.png"), "old albedo")?;
        Ok(Vec::new())
    })
    .unwrap();
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args([
            "--ignored",
            "--exact",
            "child_writes_folder_slowly",
            "--nocapture",
        ])
        .env(FOLDER_CHILD_ENV, &dir)
        .spawn()
        .unwrap();
    // Wait until the child's staging folder holds several megabytes.
    let started = Instant::now();
    loop {
        let size: u64 = others(root.path(), "adapted")
            .iter()
            .flat_map(|staging| std::fs::read_dir(staging).into_iter().flatten())
            .filter_map(|e| e.ok()?.metadata().ok())
            .map(|m| m.len())
            .sum();
        if size >= 8 << 20 {
            break;
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the writer exited ({status}) before it was killed");
        }
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "the writer wrote only {size} bytes"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    // The old folder is whole: its own two files, nothing of the new one.
    assert_eq!(
        std::fs::read_to_string(dir.join("report.json")).unwrap(),
        "old report"
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("albedo.png")).unwrap(),
        "old albedo"
    );
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2);
    let leftovers = others(root.path(), "adapted");
    assert_eq!(leftovers.len(), 1, "{leftovers:?}");
    let name = leftovers[0]
        .file_name()
        .unwrap()
        .to_string_lossy()
        .into_owned();
    assert!(
        name.starts_with(".adapted.new."),
        "unexpected staging folder {name}"
    );
}
