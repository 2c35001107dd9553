//! The wgpu renderer (no egui): the camera, the scene description, GPU meshes and overlays, the
//! offscreen target with read-back, and the paper's landmark image (§3.1, Fig. 4a).
//!
//! Shaped like rerun's `re_renderer`: one file per primitive or phase. May import `geom`, `model`
//! (and later `adapt`, `sim`); never egui.
//!
//! One-shot (CLI, tests): `render_to_image(&GpuContext::headless()?, &scene, &camera, (w, h))`.
//!
//! Every frame (the editor): keep a `ViewTarget` made on the window's `wgpu::Device` (sample count
//! from `context::msaa_samples(&adapter)`); `resize(device, size)`, then `draw(device, queue, &scene,
//! &camera)`, and show `display_view()` through the UI's texture registration (again when `resize`
//! returns true). Build the `Scene` each frame from `Arc`s kept in the app state: an unchanged `Arc` is
//! not uploaded again. Clicks map back with `Camera::ray_through_pixel`.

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
pub mod view_target;

pub use camera::{Camera, Projection, ViewPreset};
pub use context::{gpu_available_or_skip, GpuContext};
pub use error::RenderError;
pub use offscreen::{render_to_image, ImageRenderer, OffscreenTarget};
pub use renderer::SceneRenderer;
pub use scene::{Depth, LineSet, MeshStyle, PointSet, Scene, SceneMesh, Surface};
pub use view_target::ViewTarget;
