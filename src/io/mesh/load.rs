//! `load_mesh`: a triangle mesh from any supported scan format (OBJ, PLY, STL, glTF/GLB), the loader
//! chosen by the file's extension.

use std::path::Path;

use crate::io::error::FileError;

use super::loaded_mesh::LoadedMesh;

/// The largest mesh `load_mesh` accepts. A 2 M-triangle scan is the biggest the pipeline is sized for;
/// 5 M leaves headroom while refusing files that would exhaust memory.
pub const DEFAULT_MAX_TRIANGLES: usize = 5_000_000;

/// The mesh file extensions `load_mesh` reads (lower case, without the dot), for file dialogs.
pub const MESH_EXTENSIONS: [&str; 5] = ["obj", "ply", "stl", "gltf", "glb"];

/// The extensions `load_mesh` reads, as its errors list them.
const EXPECTED: &str = ".obj, .ply, .stl, .gltf or .glb";

/// Loads a mesh by extension (`.obj`, `.ply`, `.stl`, `.gltf`, `.glb`) with `DEFAULT_MAX_TRIANGLES`.
pub fn load_mesh(path: &Path) -> Result<LoadedMesh, FileError> {
    load_mesh_with_limit(path, DEFAULT_MAX_TRIANGLES)
}

/// Loads a mesh by extension, refusing files with more than `max_triangles` triangles before they
/// exhaust memory.
pub fn load_mesh_with_limit(path: &Path, max_triangles: usize) -> Result<LoadedMesh, FileError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    match ext.as_str() {
        "obj" => super::obj::load_obj(path, max_triangles),
        "ply" => super::ply::load_ply(path, max_triangles),
        "stl" => super::stl::load_stl(path, max_triangles),
        "gltf" | "glb" => super::gltf::load_gltf(path, max_triangles),
        "" => Err(FileError::new(
            path,
            format!("no file extension; expected {EXPECTED}"),
        )),
        other => Err(FileError::new(
            path,
            format!("unsupported mesh format .{other}; expected {EXPECTED}"),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_extension_names_the_supported_formats() {
        let e = load_mesh(Path::new("scan.3mf")).unwrap_err();
        assert!(e.to_string().contains("scan.3mf"), "{e}");
        assert!(e.message.contains(".obj, .ply, .stl, .gltf or .glb"), "{e}");
        let e = load_mesh(Path::new("scan")).unwrap_err();
        assert!(e.message.contains("no file extension"), "{e}");
    }
}
