//! A landmark pane's seam: its image, and the function that turns a clicked pixel into the surface point
//! it shows, through the scan's UVs (`adapt::landmarks::locate_pixels`, the CLI's pixel route) or
//! through the camera of a rendered image (`locate_by_ray`).

use std::sync::Arc;

use glam::{Vec2, Vec3};

use crate::adapt::landmarks::{locate_by_ray, locate_pixels};
use crate::geom::bvh::MeshBvh;
use crate::geom::TriMesh;

/// Size of the landmark images: the generic's render and the scan's own render, portrait.
pub const LANDMARK_IMAGE_SIZE: (u32, u32) = (600, 720);

/// Turns an image pixel into the 3D surface point it shows, or a readable message when the pixel
/// misses the mesh (background, a hole).
pub type Locator = Arc<dyn Fn(Vec2) -> Result<Vec3, String> + Send + Sync>;

/// One landmark pane's input: the image and how to locate a pixel on the mesh it shows.
#[derive(Clone)]
pub struct PaneSource {
    /// A short name for the pane header (file name, "sample").
    pub name: String,
    /// The image, RGBA8.
    pub image: Arc<egui::ColorImage>,
    /// Pixel -> surface point.
    pub locate: Locator,
}

/// Clicks on the scan's reflectance image (`image_size` pixels) -> scan surface points, through its UVs.
pub fn reflectance_locator(scan: Arc<TriMesh>, image_size: (u32, u32)) -> Locator {
    Arc::new(move |pixel: Vec2| {
        // `locate_pixels` takes all six at once; one click is the same pixel six times (one pass).
        let located = locate_pixels(&scan, &[pixel; 6], image_size, Vec3::Z)
            .map_err(|e| miss_message(&e.to_string()))?;
        Ok(located[0].position)
    })
}

/// Clicks on a rendered image of `mesh` (whose BVH is `bvh`) -> surface points, given the render's
/// pixel -> ray mapping.
pub fn ray_locator(
    mesh: Arc<TriMesh>,
    bvh: Arc<MeshBvh>,
    ray_through_pixel: Arc<dyn Fn(Vec2) -> (Vec3, Vec3) + Send + Sync>,
) -> Locator {
    Arc::new(move |pixel: Vec2| {
        let (origin, dir) = ray_through_pixel(pixel);
        let sp = locate_by_ray(&bvh, origin, dir).map_err(|e| e.to_string())?;
        Ok(sp.position(&mesh.positions, &mesh.triangles))
    })
}

/// `locate_pixels` names the landmark it was given; for a single click the name is noise.
fn miss_message(message: &str) -> String {
    match message.split_once(" at pixel ") {
        Some((_, rest)) => format!("pixel {rest}"),
        None => message.to_owned(),
    }
}
