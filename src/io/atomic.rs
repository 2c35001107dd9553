//! The one way facefit writes a file or a folder: into a temporary sibling, flushed and synced, then
//! renamed over the target, so a crash mid-write leaves the old file (or folder) or the new one, never
//! a mix.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The folder `path` lies in (`.` for a bare file name).
fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// Syncs a folder, so a rename inside it survives a power cut (a no-op where folders cannot be
/// opened, as on Windows).
fn sync_folder(dir: &Path) -> std::io::Result<()> {
    #[cfg(unix)]
    File::open(dir)?.sync_all()?;
    #[cfg(not(unix))]
    let _ = dir;
    Ok(())
}

/// Writes `path` atomically with the bytes `write` produces. The temporary file (a unique name in
/// the same folder) is removed on failure; a file replaced keeps its permissions.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    if path.file_name().is_none() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("{} is not a file path", path.display()),
        ));
    }
    let dir = parent_of(path);
    let name = path.file_name().unwrap_or_default().to_string_lossy();
    let prefix = format!(".{name}.");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    // A new file gets the mode any new file gets (0666 less the umask), not tempfile's private 0600.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        builder.permissions(fs::Permissions::from_mode(0o666));
    }
    let tmp = builder.tempfile_in(dir)?;
    let permissions = fs::metadata(path).ok().map(|m| m.permissions());
    let mut out = BufWriter::new(tmp);
    write(&mut out)?;
    let tmp = out.into_inner().map_err(|e| e.into_error())?;
    tmp.as_file().sync_all()?;
    if let Some(permissions) = permissions {
        tmp.as_file().set_permissions(permissions)?;
    }
    tmp.persist(path).map_err(|e| e.error)?;
    sync_folder(dir)
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomic_bytes(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_atomic(path, |w| w.write_all(bytes))
}

/// Writes the folder `dir` as a whole: `fill` writes into a fresh temporary sibling, which then takes
/// `dir`'s place (the old folder, if any, is moved aside first and removed last). A failure or a crash
/// leaves the old folder as it was, or the new one complete; returns the files written, under `dir`.
pub fn write_folder_atomic(
    dir: &Path,
    fill: impl FnOnce(&Path) -> anyhow::Result<Vec<PathBuf>>,
) -> anyhow::Result<Vec<PathBuf>> {
    use anyhow::Context as _;
    let name = dir
        .file_name()
        .with_context(|| format!("{} is not a folder path", dir.display()))?
        .to_string_lossy()
        .into_owned();
    let parent = parent_of(dir);
    fs::create_dir_all(parent).with_context(|| format!("cannot create {}", parent.display()))?;
    // Named by hand rather than by `tempfile::tempdir`, whose folders are private (0700): the
    // new folder keeps the mode the user's umask gives any folder.
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let unique = format!(
        "{}.{}",
        std::process::id(),
        NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
    );
    let staged = parent.join(format!(".{name}.new.{unique}"));
    fs::create_dir(&staged).with_context(|| format!("cannot write in {}", parent.display()))?;
    let written = match fill(&staged) {
        Ok(written) => written,
        Err(e) => {
            let _ = fs::remove_dir_all(&staged);
            return Err(e);
        }
    };
    let old = dir
        .exists()
        .then(|| parent.join(format!(".{name}.old.{unique}")));
    let swap = (|| -> std::io::Result<()> {
        if let Some(old) = &old {
            fs::rename(dir, old)?;
        }
        if let Err(e) = fs::rename(&staged, dir) {
            if let Some(old) = &old {
                let _ = fs::rename(old, dir);
            }
            return Err(e);
        }
        sync_folder(parent)
    })();
    if let Err(e) = swap {
        let _ = fs::remove_dir_all(&staged);
        return Err(e).with_context(|| format!("cannot replace {}", dir.display()));
    }
    if let Some(old) = old {
        let _ = fs::remove_dir_all(old);
    }
    Ok(written
        .into_iter()
        .map(|p| match p.strip_prefix(&staged) {
            Ok(rest) => dir.join(rest),
            Err(_) => p,
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failing_writer_leaves_the_old_file_and_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("project.facefit");
        write_atomic_bytes(&path, b"old").unwrap();
        let err = write_atomic(&path, |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("disk full"))
        });
        assert!(err.is_err());
        assert_eq!(fs::read(&path).unwrap(), b"old");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
        write_atomic_bytes(&path, b"new").unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"new");
    }

    #[cfg(unix)]
    #[test]
    fn a_new_file_is_readable_by_others_and_a_replaced_one_keeps_its_permissions() {
        use std::os::unix::fs::PermissionsExt as _;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("run.sh");
        write_atomic_bytes(&path, b"old").unwrap();
        // Under the usual umasks (022, 002) a new file is readable by others.
        let mode = fs::metadata(&path).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode & 0o044, 0o044, "{mode:o}");
        fs::set_permissions(&path, fs::Permissions::from_mode(0o750)).unwrap();
        write_atomic_bytes(&path, b"new").unwrap();
        assert_eq!(
            fs::metadata(&path).unwrap().permissions().mode() & 0o777,
            0o750
        );
    }

    #[test]
    fn threads_writing_one_file_each_finish_whole() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("shared.json");
        std::thread::scope(|s| {
            for k in 0..8u8 {
                let path = &path;
                s.spawn(move || write_atomic_bytes(path, &[k; 4096]).unwrap());
            }
        });
        let bytes = fs::read(&path).unwrap();
        assert_eq!(bytes.len(), 4096);
        assert!(bytes.iter().all(|&b| b == bytes[0]));
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_folder_is_replaced_whole_or_not_at_all() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("adapted");
        write_folder_atomic(&dir, |d| {
            fs::write(d.join("a.txt"), "old a")?;
            fs::write(d.join("b.txt"), "old b")?;
            Ok(vec![d.join("a.txt"), d.join("b.txt")])
        })
        .unwrap();
        // A fill that fails half way leaves the old folder as it was, and no staging folder.
        let failed = write_folder_atomic(&dir, |d| {
            fs::write(d.join("a.txt"), "new a")?;
            anyhow::bail!("disk full")
        });
        assert!(failed.is_err());
        assert_eq!(fs::read_to_string(dir.join("a.txt")).unwrap(), "old a");
        assert_eq!(fs::read_to_string(dir.join("b.txt")).unwrap(), "old b");
        assert_eq!(fs::read_dir(root.path()).unwrap().count(), 1);
        let written = write_folder_atomic(&dir, |d| {
            fs::write(d.join("a.txt"), "new a")?;
            Ok(vec![d.join("a.txt")])
        })
        .unwrap();
        assert_eq!(written, vec![dir.join("a.txt")]);
        assert_eq!(fs::read_to_string(dir.join("a.txt")).unwrap(), "new a");
        assert!(
            !dir.join("b.txt").exists(),
            "the old folder's files go with it"
        );
        assert_eq!(fs::read_dir(root.path()).unwrap().count(), 1);
    }
}
