//! File formats: OBJ (tobj) / PLY / STL / glTF read, OBJ / glTF write, images, the JSON formats of DESIGN §4
//! (landmarks, rig, project) and the one atomic-write helper. Imports only `geom`.

pub mod atomic;
pub mod error;
pub mod gltf_write;
pub mod guard;
pub mod image;
pub mod landmark_formats;
pub mod landmarks;
pub mod mesh;
pub mod method;
pub mod obj_write;
pub mod project;
pub mod rig;
pub mod tuning;

pub use atomic::write_atomic;
pub use error::{FileError, Location};
// The loaders keep their paths from before they moved under `mesh`.
pub use mesh::{gltf, obj, ply, stl};
pub use mesh::{load_mesh, load_mesh_with_limit, LoadedMesh, TextureSource, DEFAULT_MAX_TRIANGLES};
