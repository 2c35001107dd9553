//! Synthetic scans with exact ground truth (tests, demos, benchmarks): a different person from the same
//! parametric face family as the generic (realistic: correlated proportions, asymmetry, tissue
//! thickness and a smooth warp of space; or the uniform family of earlier figures), sampled densely, with scanner artefacts on request, and a
//! frontal reflectance image or a two-view atlas.
//!
//! Imports `geom`, `io` (file formats) and `model` only.

pub mod artefacts;
pub mod atlas;
pub mod charts;
pub mod generate;
pub mod grid;
pub mod options;
pub mod person;
pub mod pose;
pub mod refine;
pub mod reflectance;
pub mod rng;
pub mod truth;
pub mod warp;
pub mod write;

pub use charts::GenericCharts;
pub use generate::{generate, generate_from, generate_with, SynthScan};
pub use options::{Atlas, Family, Pose, SynthOptions, Units};
pub use person::Person;
pub use truth::Truth;
pub use write::write_scan;
