//! The scan pane's offscreen render: the scan's own landmark image (`render::landmark_image`), for a
//! scan without a texture, or by choice beside its reflectance image. Orthographic, clay-shaded or in
//! the scan's vertex colours, from the front at first; the user may turn it (`OrbitJob`), and each
//! view is rendered on a worker through one kept `ImageRenderer`, so the scan is uploaded once.
//!
//! A click maps through the camera of the image shown, exactly as on the generic's landmark image
//! (`locate::ray_locator`); a placed landmark, a 3D point, is drawn where that camera projects it.

use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use glam::{Vec2, Vec3};

use super::locate::{ray_locator, PaneSource, LANDMARK_IMAGE_SIZE};
use crate::geom::bvh::MeshBvh;
use crate::geom::TriMesh;
use crate::render::landmark_image::{landmark_camera, scan_landmark_scene};
use crate::render::{Camera, GpuContext, ImageRenderer, Scene};

/// Size of the scan's render: portrait, like the generic's landmark image.
pub const SCAN_RENDER_SIZE: (u32, u32) = LANDMARK_IMAGE_SIZE;

/// One rendered view of the scan.
#[derive(Clone)]
pub struct RenderedView {
    /// The image, RGBA8.
    pub image: Arc<egui::ColorImage>,
    /// The camera that made it.
    pub camera: Camera,
    /// The orbit it was rendered for: yaw and pitch from the front, radians.
    pub orbit: (f32, f32),
}

/// A scan that can be rendered for its pane: the mesh, its BVH for clicks, the kept renderer and the
/// view shown now. Cloning shares everything (a worker renders on a clone).
#[derive(Clone)]
pub struct ScanRender {
    mesh: Arc<TriMesh>,
    bvh: Arc<MeshBvh>,
    scene: Scene,
    gpu: GpuContext,
    renderer: Arc<Mutex<ImageRenderer>>,
    /// The view the pane shows.
    pub shown: RenderedView,
}

impl ScanRender {
    /// Renders `mesh` from the front on `gpu` (its BVH `bvh` maps clicks back to the surface).
    pub fn new(gpu: &GpuContext, mesh: Arc<TriMesh>, bvh: Arc<MeshBvh>) -> Result<Self, String> {
        let renderer = ImageRenderer::new(gpu, SCAN_RENDER_SIZE)
            .map_err(|e| format!("cannot render the scan: {e}"))?;
        let scene = scan_landmark_scene(mesh.clone());
        let mut render = Self {
            mesh,
            bvh,
            scene,
            gpu: gpu.clone(),
            renderer: Arc::new(Mutex::new(renderer)),
            shown: RenderedView {
                image: Arc::new(egui::ColorImage::default()),
                camera: Camera::default(),
                orbit: (0.0, 0.0),
            },
        };
        render.shown = render.render_view((0.0, 0.0))?;
        Ok(render)
    }

    /// The scan mesh.
    pub fn mesh(&self) -> &Arc<TriMesh> {
        &self.mesh
    }

    /// The scan's BVH.
    pub fn bvh(&self) -> &Arc<MeshBvh> {
        &self.bvh
    }

    /// Renders the view `orbit = (yaw, pitch)` from the front, framing the whole scan (blocking: a
    /// worker's job while the user orbits).
    pub fn render_view(&self, orbit: (f32, f32)) -> Result<RenderedView, String> {
        let camera = landmark_camera(&self.mesh.positions, orbit.0, orbit.1)
            .ok_or("the scan has no finite vertex to render")?;
        let mut renderer = self
            .renderer
            .lock()
            .map_err(|_| "the scan renderer failed earlier".to_owned())?;
        let image = renderer
            .render(&self.gpu, &self.scene, &camera)
            .map_err(|e| format!("cannot render the scan: {e}"))?;
        Ok(RenderedView {
            image: Arc::new(egui::ColorImage::from_rgba_unmultiplied(
                [image.width() as usize, image.height() as usize],
                image.as_raw(),
            )),
            camera,
            orbit,
        })
    }

    /// The pane for the view shown: its image, and clicks cast through its camera at the scan.
    pub fn pane(&self, name: String) -> PaneSource {
        let camera = self.shown.camera;
        PaneSource {
            name,
            image: self.shown.image.clone(),
            locate: ray_locator(
                self.mesh.clone(),
                self.bvh.clone(),
                Arc::new(move |px| camera.ray_through_pixel(px, SCAN_RENDER_SIZE)),
            ),
        }
    }

    /// Where the view shown draws the scan point `point`, in image pixels; `None` when it is hidden
    /// behind the scan or outside the image (a landmark on the far side after an orbit).
    pub fn project(&self, point: Vec3) -> Option<Vec2> {
        let camera = &self.shown.camera;
        let pixel = camera.project(point, SCAN_RENDER_SIZE)?;
        let (w, h) = (SCAN_RENDER_SIZE.0 as f32, SCAN_RENDER_SIZE.1 as f32);
        if !(0.0..=w).contains(&pixel.x) || !(0.0..=h).contains(&pixel.y) {
            return None;
        }
        // Hidden when the first surface along the pixel's ray lies clearly before the point (the point
        // itself came from a ray or a snap, so it is on the surface within rounding).
        let (origin, dir) = camera.ray_through_pixel(pixel, SCAN_RENDER_SIZE);
        let along = (point - origin).dot(dir);
        let tolerance = camera.scene_radius.max(1e-6) * 1e-3;
        match self.bvh.ray_hit(origin, dir, f32::INFINITY) {
            Some(hit) if hit.t + tolerance < along => None,
            _ => Some(pixel),
        }
    }
}

/// The scan pane's orbit: the view asked for and the render in flight. Latest wins: while a view
/// renders, further drags only move the view asked for, rendered when the worker is free.
#[derive(Default)]
pub struct OrbitJob {
    /// The view asked for: yaw and pitch from the front, radians.
    pub wanted: (f32, f32),
    job: Option<JoinHandle<Result<RenderedView, String>>>,
}

impl OrbitJob {
    /// Turns the view asked for by `delta = (yaw, pitch)` radians; pitch stays within ±90°.
    pub fn turn(&mut self, delta: (f32, f32)) {
        let half_pi = std::f32::consts::FRAC_PI_2;
        self.wanted.0 = (self.wanted.0 + delta.0).rem_euclid(std::f32::consts::TAU);
        self.wanted.1 = (self.wanted.1 + delta.1).clamp(-half_pi, half_pi);
    }

    /// Asks for the front view again.
    pub fn front(&mut self) {
        self.wanted = (0.0, 0.0);
    }

    /// True while a view renders.
    pub fn busy(&self) -> bool {
        self.job.is_some()
    }

    /// Collects a finished render and starts the next one `render` needs; returns the new view when
    /// one finished (or the error that stopped it).
    pub fn poll(&mut self, render: &ScanRender) -> Option<Result<RenderedView, String>> {
        let finished = match self.job.take() {
            Some(job) if job.is_finished() => Some(
                job.join()
                    .unwrap_or_else(|_| Err("the scan render crashed".to_owned())),
            ),
            Some(job) => {
                self.job = Some(job);
                return None;
            }
            None => None,
        };
        let shown = match &finished {
            Some(Ok(view)) => view.orbit,
            _ => render.shown.orbit,
        };
        // A failed render is not retried until the view asked for changes.
        if shown != self.wanted && !matches!(finished, Some(Err(_))) {
            let worker = render.clone();
            let orbit = self.wanted;
            self.job = Some(std::thread::spawn(move || worker.render_view(orbit)));
        }
        finished
    }
}
