//! Physically based facial animation (paper §2, after Zhang et al. 2003): mass–spring skin, muscles,
//! jaw and eyelids, expressions and animation scripts.
//!
//! - [`skin`]: the mass–spring skin and its integrators (playback `step`, `solve_equilibrium`);
//! - [`law`]: the biphasic stress–strain law of its springs; [`anchor`]: skull anchors;
//! - [`muscle`]: linear and sphincter muscle force fields; [`pose`]: jaw and eyelids;
//! - [`expression`]: expressions and blending; [`script`]: keyframed animation scripts;
//! - [`animator`]: a model wired up and driven by all of the above;
//! - [`align`]: the similarity between two faces' skins; [`compare`]: comparing displacement fields
//!   across faces (`expression_transfer`, DESIGN §5 and §7);
//! - [`gltf_export`]: a model with its shapes baked, as glTF 2.0 (`facefit export`, the editor's Export).
//!
//! Imports only `geom`, `io`'s plain rig types and its glTF writer, and `model`; no GPU, no UI, no global state; every
//! result is deterministic.

pub mod align;
pub mod anchor;
pub mod animator;
pub mod arkit;
pub mod bake;
pub mod compare;
pub mod error;
pub mod expression;
pub mod gltf_export;
pub mod law;
pub mod muscle;
pub mod pose;
pub mod script;
pub mod skin;

pub use animator::{Animator, Controls, PosedFace};
pub use error::SimError;
pub use expression::Expression;
pub use law::Biphasic;
pub use script::Script;
pub use skin::{EquilibriumReport, Pull, SimFrame, Skin, SkinParams};
