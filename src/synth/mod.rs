//! Synthetic scans with exact ground truth (tests, demos, benchmarks): a different person from the same
//! parametric face family as the generic, sampled densely, with scanner artefacts on request.
//!
//! Imports `geom`, `io` (file formats) and `model` only.

pub mod artefacts;
pub mod generate;
pub mod grid;
pub mod options;
pub mod pose;
pub mod reflectance;
pub mod rng;
pub mod surface;
pub mod truth;

pub use generate::{generate_from, ScanParts};
pub use options::{Pose, SynthOptions, Units};
pub use surface::{FaceSurface, GenericCharts};
pub use truth::Truth;
