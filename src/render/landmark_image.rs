//! Landmark images: orthographic renders on which a user clicks landmarks. The paper's one is the
//! generic model from the front (§3.1, Fig. 4a); a scan without a texture gets the same kind of image
//! of itself (clay-shaded, or in its vertex colours), which the editor may turn to another view. The
//! camera comes back with each image, so a clicked pixel maps to a ray (`Camera::ray_through_pixel`)
//! that is cast against the mesh to recover the 3D landmark, and a 3D landmark maps back to its pixel
//! (`Camera::project`).

use std::sync::Arc;

use glam::Vec3;

use super::model_scene::model_scene;
use super::scene::{MeshStyle, Scene, SceneMesh, Surface, CLAY};
use super::{render_to_image, Camera, GpuContext, Projection, RenderError, ViewPreset};
use crate::geom::TriMesh;
use crate::model::FaceModel;

/// Scene mesh name of the scan in its landmark image.
pub const SCAN: &str = "scan";

/// An orthographic camera looking from `yaw_rad`, `pitch_rad` (0, 0: the front) that frames
/// `points` tightly and centred. `None` when no point is finite.
pub fn landmark_camera(points: &[Vec3], yaw_rad: f32, pitch_rad: f32) -> Option<Camera> {
    let finite = points.iter().copied().filter(|p| p.is_finite());
    let bounds = finite
        .map(|p| (p, p))
        .reduce(|(a, b), (p, q)| (a.min(p), b.max(q)))?;
    let mut camera = Camera::preset(ViewPreset::Front, bounds, Projection::Orthographic);
    camera.orbit(yaw_rad, pitch_rad);
    camera.frame_points(points);
    Some(camera)
}

/// The surface a scan is shown with when it has no texture: its vertex colours where it has them,
/// else clay.
pub fn untextured_scan_surface(scan: &TriMesh) -> Surface {
    if scan.colors.is_some() {
        Surface::VertexColored
    } else {
        Surface::Shaded(CLAY)
    }
}

/// The scene of a scan's landmark image: the scan alone, untextured (`untextured_scan_surface`).
pub fn scan_landmark_scene(scan: Arc<TriMesh>) -> Scene {
    let style = MeshStyle {
        surface: untextured_scan_surface(&scan),
        ..MeshStyle::default()
    };
    Scene {
        meshes: vec![SceneMesh::new(SCAN, scan, style)],
        ..Scene::default()
    }
}

/// Renders `scene` from the front, orthographic, framing `points`, into a `size = (width, height)`
/// image; returns the image and the camera that made it.
fn render_front(
    ctx: &GpuContext,
    scene: &Scene,
    points: &[Vec3],
    name: &str,
    size: (u32, u32),
) -> Result<(image::RgbaImage, Camera), RenderError> {
    let camera = landmark_camera(points, 0.0, 0.0).ok_or_else(|| RenderError::BadMesh {
        name: name.into(),
        source: crate::geom::mesh::MeshError::Empty,
    })?;
    let image = render_to_image(ctx, scene, &camera, size)?;
    Ok((image, camera))
}

/// Renders `model` from the front, orthographic, framing its skin, into a `size = (width, height)`
/// image; returns the image and the camera that made it. `albedo` is the skin texture (loaded by the
/// caller from `model.texture`), or `None` for the clay-shaded look.
pub fn render_landmark_image(
    ctx: &GpuContext,
    model: &FaceModel,
    albedo: Option<Arc<image::RgbaImage>>,
    size: (u32, u32),
) -> Result<(image::RgbaImage, Camera), RenderError> {
    let scene = model_scene(model, albedo);
    render_front(
        ctx,
        &scene,
        &model.skin.positions,
        super::model_scene::SKIN,
        size,
    )
}
