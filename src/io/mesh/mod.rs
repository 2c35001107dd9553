//! Loading a triangle mesh from any supported scan format (OBJ, PLY, STL, glTF/GLB), chosen by extension.
//!
//! Every loader returns the same `LoadedMesh`: a validated, triangulated `TriMesh` (positions split at
//! UV seams, with `source_vertex` pointing back to the file's vertices), the diffuse texture when the
//! file names one, the units when the format fixes them, and the warnings a user should see.
//!
//! Imports run one way: `load` (the dispatcher) → the loaders (`obj`, `ply`, `stl`, `gltf`) →
//! `loaded_mesh` (the shared types and helpers).

pub mod gltf;
mod load;
mod loaded_mesh;
pub mod obj;
pub mod ply;
pub mod stl;

pub use load::{load_mesh, load_mesh_with_limit, DEFAULT_MAX_TRIANGLES, MESH_EXTENSIONS};
pub use loaded_mesh::{LoadedMesh, TextureSource};
