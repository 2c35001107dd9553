//! Physically based facial animation (paper §2, after Zhang et al. 2003): mass–spring skin, muscles,
//! jaw and eyelids, expressions and animation scripts.
//!
//! Imports only `geom` and `model` (and `io`'s plain rig types through `model`); no GPU, no UI, no
//! global state; every result is deterministic.

pub mod anchor;
pub mod error;
pub mod law;
pub mod skin;

pub use error::SimError;
pub use law::Biphasic;
pub use skin::{EquilibriumReport, Pull, SimFrame, Skin, SkinParams};
