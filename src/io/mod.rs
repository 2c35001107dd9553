//! File formats: OBJ (tobj) / PLY / glTF read, OBJ / glTF write, images, the JSON formats of DESIGN §4
//! (landmarks, rig, project) and the one atomic-write helper. Imports only `geom`.

pub mod atomic;
pub mod error;
pub mod landmarks;
pub mod obj_write;
pub mod rig;

pub use atomic::write_atomic;
pub use error::{FileError, Location};
