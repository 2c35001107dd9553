//! The paper's "landmark image" of the generic model (§3.1, Fig. 4a): a frontal orthographic render
//! on which a user clicks the six landmarks. The camera comes back with it, so a clicked pixel maps to
//! a ray (`Camera::ray_through_pixel`) that is cast against the skin to recover the 3D landmark.

use std::sync::Arc;

use super::model_scene::model_scene;
use super::{render_to_image, Camera, GpuContext, Projection, RenderError, ViewPreset};
use crate::model::FaceModel;

/// Renders `model` from the front, orthographic, framing its skin, into a `size = (width, height)`
/// image; returns the image and the camera that made it. `albedo` is the skin texture (loaded by the
/// caller from `model.texture`), or `None` for the clay-shaded look.
pub fn render_landmark_image(
    ctx: &GpuContext,
    model: &FaceModel,
    albedo: Option<Arc<image::RgbaImage>>,
    size: (u32, u32),
) -> Result<(image::RgbaImage, Camera), RenderError> {
    let bounds = model.skin.bounds().ok_or_else(|| RenderError::BadMesh {
        name: super::model_scene::SKIN.into(),
        source: crate::geom::mesh::MeshError::Empty,
    })?;
    let mut camera = Camera::preset(ViewPreset::Front, bounds, Projection::Orthographic);
    camera.frame_points(&model.skin.positions);
    let scene = model_scene(model, albedo);
    let image = render_to_image(ctx, &scene, &camera, size)?;
    Ok((image, camera))
}
