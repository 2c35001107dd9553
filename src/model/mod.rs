//! The control model (paper §2, Fig. 3): skin, skull, jaw, muscles, eyes, teeth and the rig; the
//! procedural builder of the bundled generic; loading and validating model folders (DESIGN §4).

pub mod bindings;
pub mod build;
pub mod bundled;
pub mod face;
pub mod folder;
pub mod keypoints;
pub mod rng;
pub mod shape;
pub mod tune;

pub use build::{build_generic, GenericBuild};
pub use face::{FaceModel, FaceParts};
pub use folder::{load_model, save_model, ModelError};
