//! Loading a triangle mesh from any supported scan format (OBJ, PLY, STL, glTF/GLB), chosen by extension.
//!
//! Every loader returns the same `LoadedMesh`: a validated, triangulated `TriMesh` (positions split at
//! UV seams, with `source_vertex` pointing back to the file's vertices), the diffuse texture when the
//! file names one, the units when the format fixes them, and the warnings a user should see.

use std::path::{Path, PathBuf};

use crate::geom::mesh::MeshError;
use crate::geom::TriMesh;

use super::FileError;

/// The largest mesh `load_mesh` accepts. A 2 M-triangle scan is the biggest the pipeline is sized for;
/// 5 M leaves headroom while refusing files that would exhaust memory.
pub const DEFAULT_MAX_TRIANGLES: usize = 5_000_000;

/// A mesh read from a file, with what the file says about it.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedMesh {
    /// Triangulated; positions split at UV seams with `mesh.source_vertex` set.
    pub mesh: TriMesh,
    /// The diffuse / base-colour texture the file refers to, when it exists.
    pub texture: Option<TextureSource>,
    /// The unit the file states (glTF is metres: `Some("m")`); `None` when the file does not say.
    pub units: Option<String>,
    /// Things the user should know that did not stop the load ("12 degenerate triangles",
    /// "MTL file missing: head.mtl").
    pub warnings: Vec<String>,
}

/// Where a texture's pixels are.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TextureSource {
    /// An image file on disk (already resolved against the mesh or MTL file's folder).
    File(PathBuf),
    /// Encoded image bytes embedded in the mesh file (GLB buffer view or data URI).
    Embedded {
        /// The encoded image (PNG, JPEG).
        bytes: Vec<u8>,
        /// Its MIME type, e.g. `image/png`.
        mime: String,
    },
}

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

/// Validates a freshly loaded mesh: index or finiteness problems become an error about `path`,
/// degenerate triangles a warning. Shared by all loaders so they report alike.
pub(crate) fn finish(
    path: &Path,
    mesh: TriMesh,
    texture: Option<TextureSource>,
    units: Option<String>,
    mut warnings: Vec<String>,
) -> Result<LoadedMesh, FileError> {
    let stats = mesh.validate().map_err(|e| match e {
        MeshError::Empty => FileError::new(
            path,
            "has no triangles (a point cloud?); facefit needs a triangle mesh, so mesh the points first",
        ),
        other => FileError::new(path, other.to_string()),
    })?;
    if stats.degenerate_triangles > 0 {
        warnings.push(format!(
            "{} degenerate triangle{} (zero area or a repeated vertex)",
            stats.degenerate_triangles,
            if stats.degenerate_triangles == 1 {
                ""
            } else {
                "s"
            }
        ));
    }
    Ok(LoadedMesh {
        mesh,
        texture,
        units,
        warnings,
    })
}

/// The error for a file with more triangles than the caller allows.
pub(crate) fn too_many_triangles(path: &Path, count: usize, max: usize) -> FileError {
    FileError::new(
        path,
        format!("has {count} or more triangles, more than the limit of {max}; decimate the scan or raise the limit"),
    )
}

/// Reads a whole file, naming it in the error.
pub(crate) fn read_file(path: &Path) -> Result<Vec<u8>, FileError> {
    std::fs::read(path).map_err(|e| FileError::new(path, format!("cannot read: {e}")))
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
