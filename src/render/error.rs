//! `RenderError`: what can go wrong between asking for a GPU and getting pixels back.

/// A renderer failure, with what to do about it where there is something to do.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No wgpu adapter (GPU or software rasteriser) could be found.
    #[error(
        "no GPU adapter found ({0}); install a Vulkan driver (on Linux without a GPU: Mesa's lavapipe, \
         package mesa-vulkan-drivers)"
    )]
    NoAdapter(String),
    /// The adapter refused to create a device.
    #[error("the GPU adapter refused to create a device: {0}")]
    RequestDevice(String),
    /// An image size of zero or beyond the adapter's limit.
    #[error("image size {width}x{height} is not possible: each side must be 1 to {max} pixels")]
    BadSize {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// The adapter's largest 2D texture side.
        max: u32,
    },
    /// A mesh of the scene is unusable (bad indices, mismatched attributes, no triangles).
    #[error("mesh `{name}`: {source}")]
    BadMesh {
        /// The scene mesh's name.
        name: String,
        /// What is wrong with it.
        source: crate::geom::mesh::MeshError,
    },
    /// `update_positions` was called with a name the renderer does not hold or a wrong vertex count.
    #[error("cannot update mesh `{name}`: {problem}")]
    UpdatePositions {
        /// The mesh's name.
        name: String,
        /// What did not match.
        problem: String,
    },
    /// Reading the rendered image back from the GPU failed.
    #[error("reading the rendered image back from the GPU failed: {0}")]
    ReadBack(String),
    /// wgpu reported a validation or out-of-memory error while rendering.
    #[error("the GPU reported an error while rendering: {0}")]
    Gpu(String),
}
