//! A landmark pane's seam: its image, and the function that turns a clicked pixel into the surface point
//! it shows, through the scan's UVs (`adapt::landmarks::locate_pixel`, the CLI's pixel route) or
//! through the camera of a rendered image (`adapt::landmarks::locate_by_ray`).

use std::sync::Arc;

use glam::{Vec2, Vec3};

use crate::adapt::landmarks::{locate_by_ray, locate_pixel, LocateError, Located};
use crate::geom::bvh::MeshBvh;
use crate::geom::TriMesh;

/// Size of the landmark images: the generic's render and the scan's own render, portrait.
pub const LANDMARK_IMAGE_SIZE: (u32, u32) = (600, 720);

/// Turns a click for landmark `index` at an image pixel into the surface point it shows, or says why
/// it misses the mesh (background, a hole), naming the landmark.
pub type Locator = Arc<dyn Fn(usize, Vec2) -> Result<Located, LocateError> + Send + Sync>;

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
    Arc::new(move |index, pixel| locate_pixel(&scan, index, pixel, image_size, Vec3::Z))
}

/// Clicks on a rendered image of `mesh` (whose BVH is `bvh`) -> surface points, given the render's
/// pixel -> ray mapping.
pub fn ray_locator(
    mesh: Arc<TriMesh>,
    bvh: Arc<MeshBvh>,
    ray_through_pixel: Arc<dyn Fn(Vec2) -> (Vec3, Vec3) + Send + Sync>,
) -> Locator {
    Arc::new(move |_, pixel| {
        let (origin, dir) = ray_through_pixel(pixel);
        locate_by_ray(&mesh, &bvh, origin, dir)
    })
}
