//! The bundled generic control model, compiled into the binary so that facefit works wherever it is
//! installed. Everything that reads a model reads a folder, so the bundled one is unpacked, once per
//! content, into the user's cache (`$XDG_CACHE_HOME/facefit/`, else `~/.cache/facefit/`, else the
//! system's temporary folder) and read from there; `--generic DIR` or `FACEFIT_GENERIC` name another.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// What projects record for the bundled generic, instead of a path.
pub const BUNDLED: &str = "bundled";

/// The bundled folder's files, as `facefit model build` writes them.
const FILES: [(&str, &[u8]); 8] = [
    (
        "albedo.png",
        include_bytes!("../../assets/generic/albedo.png"),
    ),
    ("eyes.obj", include_bytes!("../../assets/generic/eyes.obj")),
    ("jaw.obj", include_bytes!("../../assets/generic/jaw.obj")),
    ("rig.json", include_bytes!("../../assets/generic/rig.json")),
    ("skin.mtl", include_bytes!("../../assets/generic/skin.mtl")),
    ("skin.obj", include_bytes!("../../assets/generic/skin.obj")),
    (
        "skull.obj",
        include_bytes!("../../assets/generic/skull.obj"),
    ),
    (
        "teeth.obj",
        include_bytes!("../../assets/generic/teeth.obj"),
    ),
];

/// FNV-1a over every file's name and bytes: names the unpacked folder, so two builds with different
/// generics never share one.
fn content_hash() -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for (name, bytes) in FILES {
        for &b in name.as_bytes().iter().chain(bytes) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

fn cache_root() -> PathBuf {
    let from = |var: &str| {
        std::env::var_os(var)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    from("XDG_CACHE_HOME")
        .or_else(|| from("HOME").map(|h| h.join(".cache")))
        .or_else(|| from("LOCALAPPDATA"))
        .unwrap_or_else(std::env::temp_dir)
}

/// Where the bundled generic is unpacked (whether or not it is yet).
pub fn bundled_dir() -> PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        cache_root().join("facefit").join(format!(
            "generic-{}-{:016x}",
            env!("CARGO_PKG_VERSION"),
            content_hash()
        ))
    })
    .clone()
}

/// True for the bundled generic's folder.
pub fn is_bundled(dir: &Path) -> bool {
    dir == bundled_dir()
}

/// Writes the bundled files into `bundled_dir()` where one is missing or differs.
pub fn unpack() -> std::io::Result<PathBuf> {
    let dir = bundled_dir();
    std::fs::create_dir_all(&dir)?;
    for (name, bytes) in FILES {
        let path = dir.join(name);
        if std::fs::read(&path).ok().as_deref() != Some(bytes) {
            crate::io::atomic::write_atomic_bytes(&path, bytes)?;
        }
    }
    Ok(dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bundled_files_are_the_checkouts_and_unpack_into_a_loadable_folder() {
        let checkout = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/generic");
        for (name, bytes) in FILES {
            assert_eq!(std::fs::read(checkout.join(name)).unwrap(), bytes, "{name}");
        }
        let dir = unpack().unwrap();
        assert!(is_bundled(&dir));
        let model = crate::model::folder::load_model(&dir).unwrap();
        assert_eq!(model.skin.positions.len(), 3214);
    }
}
