//! The paper's four adaptation steps (§3.1–3.4) and the refined mode that goes beyond it.
//!
//! `pipeline::run` is the entry point: generic model + scan + landmarks in, adapted model with every
//! stage's result, timings and warnings out. `report` and `eval` measure the result. Imports only `geom`,
//! `io` data types and `model`: no GPU, no UI, deterministic.

pub mod bake;
pub mod control;
pub mod eval;
pub mod fidelity;
pub mod fill;
pub mod global;
pub mod keypoints;
pub mod landmarks;
pub mod local;
pub mod muscles;
pub mod pipeline;
pub mod place;
pub mod refine;
pub mod refine_normal;
pub mod report;
pub mod spd;
pub mod texture;
pub mod warm;

pub use control::{Cancelled, Control, Progress};
pub use pipeline::{run, AdaptError, AdaptOptions, Adapted, Method, Prepared, TargetLandmarks};
