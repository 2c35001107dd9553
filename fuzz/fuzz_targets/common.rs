//! Shared by the loader targets: the loaders read paths, so each input is written to a file in one
//! temporary folder per fuzzing process (on tmpfs when `/dev/shm` exists) and loaded from there.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The folder the inputs are written to; removed when the process exits normally.
pub fn scratch() -> &'static Path {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    DIR.get_or_init(|| {
        let shm = Path::new("/dev/shm");
        let made = if shm.is_dir() {
            tempfile::Builder::new()
                .prefix("facefit-fuzz")
                .tempdir_in(shm)
        } else {
            tempfile::Builder::new().prefix("facefit-fuzz").tempdir()
        };
        made.unwrap_or_else(|e| panic!("cannot make the fuzzing folder: {e}"))
    })
    .path()
}

/// Writes `data` to `name` in the scratch folder.
pub fn write(name: &str, data: &[u8]) -> PathBuf {
    let path = scratch().join(name);
    std::fs::write(&path, data).unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
    path
}

/// Loads `data` as the mesh file `name` and checks what a caller relies on: an error names the file
/// and is one line; a loaded mesh validates (indices in range, finite coordinates, attribute lengths)
/// and survives what `facefit adapt` does next with it: normals, the BVH, a closest-point query and a
/// ray, and decoding an embedded texture.
pub fn load_as(name: &str, data: &[u8]) {
    let path = write(name, data);
    match facefit::io::load_mesh_with_limit(&path, 200_000) {
        Err(e) => {
            let shown = e.to_string();
            assert!(
                shown.contains(name),
                "error does not name the file: {shown}"
            );
            assert!(!shown.contains('\n'), "error is not one line: {shown}");
        }
        Ok(loaded) => {
            let m = &loaded.mesh;
            if let Err(e) = m.validate() {
                panic!("a loaded mesh does not validate: {e}");
            }
            let _ = m.compute_vertex_normals();
            let bvh = facefit::geom::bvh::MeshBvh::from_mesh(m);
            if let Some((lo, hi)) = m.bounds() {
                let centre = (lo + hi) * 0.5;
                let _ = bvh.closest_point(centre);
                let _ = bvh.ray_hits(
                    centre + glam::Vec3::Z * (hi - lo).length(),
                    -glam::Vec3::Z,
                    f32::INFINITY,
                );
            }
            if let Some(source @ facefit::io::TextureSource::Embedded { .. }) = &loaded.texture {
                let _ = facefit::io::image::load_texture(source);
            }
        }
    }
}
