//! `SceneRenderer`: draws a `Scene` into an `OffscreenTarget`, keeping GPU meshes between frames.
//!
//! Draw order: opaque surfaces, wireframes, depth-tested overlays, translucent surfaces (so fibres
//! under a translucent skin show through it), then overlays drawn on top.
//!
//! The editor holds one `SceneRenderer` (made with eframe's device) and calls `draw` each frame in
//! its paint callback's `prepare`; meshes whose `Arc`s did not change are not uploaded again, and
//! `update_positions` moves a mesh without re-creating its buffers.

use std::collections::HashMap;

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

use super::lines::OverlayRenderer;
use super::mesh_renderer::{GpuMesh, MeshPipelines};
use super::scene::{rgba_to_linear, Depth, Scene};
use super::{Camera, OffscreenTarget, Projection, RenderError};

/// Per-frame uniform; layout matches `Frame` in the shaders.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct FrameUniform {
    clip_from_world: [[f32; 4]; 4],
    eye: [f32; 4],
    key_light: [f32; 4],
    fill_light: [f32; 4],
    up_ambient: [f32; 4],
    viewport: [f32; 4],
}

/// Direction toward the key light in view space (x right, y up, z toward the viewer): upper left,
/// in front, the classic portrait key.
const KEY_LIGHT_IN_VIEW: Vec3 = Vec3::new(-0.45, 0.55, 0.70);
/// Direction toward the fill light in view space: from the right, lower, softer.
const FILL_LIGHT_IN_VIEW: Vec3 = Vec3::new(0.85, -0.10, 0.50);
const KEY_INTENSITY: f32 = 0.90;
const FILL_INTENSITY: f32 = 0.25;
const AMBIENT_INTENSITY: f32 = 0.16;

/// Overlay lift toward the eye as a share of the camera distance: enough to win the depth test
/// against the surface an overlay lies on, far too little to be seen.
const OVERLAY_LIFT: f32 = 2e-3;

/// Draws scenes; see the module docs.
#[derive(Debug)]
pub struct SceneRenderer {
    sample_count: u32,
    frame_buffer: wgpu::Buffer,
    frame_bind_group: wgpu::BindGroup,
    mesh_pipelines: MeshPipelines,
    overlays: OverlayRenderer,
    meshes: HashMap<String, GpuMesh>,
    /// Mesh names in this frame's scene order.
    draw_order: Vec<String>,
    background: wgpu::Color,
}

impl SceneRenderer {
    /// A renderer for targets with `sample_count` samples per pixel (`OffscreenTarget::sample_count`),
    /// on `device` (the headless context's, or the editor's own).
    pub fn new(device: &wgpu::Device, sample_count: u32) -> Self {
        let sample_count = sample_count.max(1);
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("facefit frame group"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(
                        std::mem::size_of::<FrameUniform>() as u64
                    ),
                },
                count: None,
            }],
        });
        let frame_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("facefit frame uniform"),
            size: std::mem::size_of::<FrameUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let frame_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("facefit frame group"),
            layout: &frame_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: frame_buffer.as_entire_binding(),
            }],
        });
        Self {
            sample_count,
            frame_buffer,
            frame_bind_group,
            mesh_pipelines: MeshPipelines::new(device, &frame_layout, sample_count),
            overlays: OverlayRenderer::new(device, &frame_layout, sample_count),
            meshes: HashMap::new(),
            draw_order: Vec::new(),
            background: wgpu::Color::BLACK,
        }
    }

    /// Samples per pixel the pipelines were made for.
    pub fn sample_count(&self) -> u32 {
        self.sample_count
    }

    /// Uploads what changed in `scene` (new names, different mesh or texture `Arc`s), drops meshes
    /// no longer in it, and writes this frame's uniforms for `camera` on an image of `viewport` pixels.
    /// Use `Surface::Hidden` to hide a mesh without losing its upload.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        camera: &Camera,
        viewport: (u32, u32),
    ) -> Result<(), RenderError> {
        self.meshes
            .retain(|name, _| scene.meshes.iter().any(|m| &m.name == name));
        self.draw_order.clear();
        for scene_mesh in &scene.meshes {
            let current = self
                .meshes
                .get(&scene_mesh.name)
                .is_some_and(|gpu| gpu.is_upload_of(scene_mesh));
            if !current {
                let gpu = GpuMesh::upload(device, queue, &self.mesh_pipelines, scene_mesh)?;
                self.meshes.insert(scene_mesh.name.clone(), gpu);
            }
            if let Some(gpu) = self.meshes.get_mut(&scene_mesh.name) {
                gpu.set_style(device, queue, scene_mesh.style);
            }
            if !self.draw_order.contains(&scene_mesh.name) {
                self.draw_order.push(scene_mesh.name.clone());
            }
        }
        self.overlays
            .prepare(device, queue, &scene.lines, &scene.points);
        let bg = rgba_to_linear(scene.background);
        self.background = wgpu::Color {
            r: f64::from(bg[0]),
            g: f64::from(bg[1]),
            b: f64::from(bg[2]),
            a: f64::from(bg[3]),
        };
        let world_from_view = camera.world_from_view();
        let to_world = |v: Vec3| world_from_view.transform_vector3(v).normalize();
        let eye = match camera.projection {
            Projection::Perspective => camera.eye().extend(1.0),
            Projection::Orthographic => (-camera.forward()).extend(0.0),
        };
        let uniform = FrameUniform {
            clip_from_world: camera.clip_from_world(viewport).to_cols_array_2d(),
            eye: eye.to_array(),
            key_light: to_world(KEY_LIGHT_IN_VIEW).extend(KEY_INTENSITY).to_array(),
            fill_light: to_world(FILL_LIGHT_IN_VIEW)
                .extend(FILL_INTENSITY)
                .to_array(),
            up_ambient: camera.up().extend(AMBIENT_INTENSITY).to_array(),
            viewport: [
                viewport.0 as f32,
                viewport.1 as f32,
                OVERLAY_LIFT * camera.distance,
                0.0,
            ],
        };
        queue.write_buffer(&self.frame_buffer, 0, bytemuck::bytes_of(&uniform));
        Ok(())
    }

    /// Moves mesh `name` to `positions` (same count and order as its upload) and recomputes its
    /// normals, rewriting its vertex buffer in place. The scene's `Arc<TriMesh>` for it may stay the
    /// same; the GPU copy keeps the new positions until the mesh is uploaded again.
    pub fn update_positions(
        &mut self,
        queue: &wgpu::Queue,
        name: &str,
        positions: &[Vec3],
    ) -> Result<(), RenderError> {
        let problem = |problem: String| RenderError::UpdatePositions {
            name: name.to_string(),
            problem,
        };
        let gpu = self
            .meshes
            .get_mut(name)
            .ok_or_else(|| problem("no mesh of that name has been drawn".into()))?;
        gpu.update_positions(queue, positions).map_err(problem)
    }

    /// Records the frame prepared by `prepare` into `target` (whose size should be the `viewport`
    /// given there, and whose sample count this renderer's).
    pub fn record(&self, encoder: &mut wgpu::CommandEncoder, target: &OffscreenTarget) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("facefit scene"),
            color_attachments: &[Some(target.color_attachment(self.background))],
            depth_stencil_attachment: Some(target.depth_attachment()),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.frame_bind_group, &[]);
        let meshes: Vec<&GpuMesh> = self
            .draw_order
            .iter()
            .filter_map(|name| self.meshes.get(name))
            .collect();
        for mesh in meshes.iter().filter(|m| m.is_opaque()) {
            mesh.draw_surface(&mut pass, &self.mesh_pipelines);
        }
        for mesh in &meshes {
            mesh.draw_wireframe(&mut pass, &self.mesh_pipelines);
        }
        self.overlays.draw(&mut pass, Depth::Occluded);
        for mesh in meshes.iter().filter(|m| m.is_translucent()) {
            mesh.draw_surface(&mut pass, &self.mesh_pipelines);
        }
        self.overlays.draw(&mut pass, Depth::OnTop);
    }

    /// `prepare` for `target`'s size, then `record`: one frame of `scene` seen by `camera`.
    pub fn draw(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target: &OffscreenTarget,
        scene: &Scene,
        camera: &Camera,
    ) -> Result<(), RenderError> {
        self.prepare(device, queue, scene, camera, target.size())?;
        self.record(encoder, target);
        Ok(())
    }
}
