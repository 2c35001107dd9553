//! facefit: adapts a generic, animatable face control model to a dense 3D face scan.
//!
//! Implements Zhang, Sim & Tan, "Rapid Modeling of 3D Faces for Animation Using an Efficient
//! Adaptation Algorithm" (2004). Equations are cited by number (`Eq. 17`) where they are implemented.
//!
//! Layers (see `docs/ARCHITECTURE.md`): `geom` → `io` → `model` → `synth` / `adapt` / `sim` (the core,
//! no GPU or UI) → `render` (wgpu) → `app` (eframe/egui); `cli` holds the headless subcommands.

pub mod adapt;
pub mod cli;
pub mod geom;
pub mod io;
pub mod model;
pub mod sim;
pub mod synth;

#[cfg(feature = "gui")]
pub mod app;
#[cfg(feature = "gui")]
pub mod render;
