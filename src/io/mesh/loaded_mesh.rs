//! What every mesh loader returns (`LoadedMesh`, `TextureSource`) and the helpers they share, so the
//! loaders report alike. Imports none of the loaders: they and the dispatcher (`load`) import this.

use std::path::{Path, PathBuf};

use crate::geom::mesh::MeshError;
use crate::geom::TriMesh;
use crate::io::error::FileError;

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
