//! The wgpu renderer (no egui): the camera, the scene description, GPU meshes and overlays, the
//! offscreen target with read-back, and the paper's landmark image (§3.1, Fig. 4a).
//!
//! Shaped like rerun's `re_renderer`: one file per primitive or phase. May import `geom`, `model`
//! (and later `adapt`, `sim`); never egui. The editor composites `OffscreenTarget::color_view`.

pub mod camera;
pub mod context;
pub mod error;
pub mod landmark_image;
pub mod lines;
pub mod mesh_renderer;
pub mod model_scene;
pub mod offscreen;
pub mod renderer;
pub mod scene;

pub use camera::{Camera, Projection, ViewPreset};
pub use context::{gpu_available_or_skip, GpuContext};
pub use error::RenderError;
pub use offscreen::{render_to_image, OffscreenTarget};
pub use renderer::SceneRenderer;
pub use scene::{Depth, LineSet, MeshStyle, PointSet, Scene, SceneMesh, Surface};
