//! GPU meshes and the pipelines that draw them: lit surfaces (shaded, textured, vertex-coloured;
//! opaque or translucent) and wireframe overlays. A `GpuMesh` is uploaded once; `update_positions`
//! rewrites only its positions and normals (animation, live fitting), never re-creating buffers.

use std::sync::Arc;

use bytemuck::{Pod, Zeroable};
use glam::{Vec2, Vec3};

use super::scene::{rgba_to_linear, MeshStyle, SceneMesh, Surface, CLAY};
use super::RenderError;
use crate::geom::TriMesh;

/// Position and normal: the part of a vertex that changes when the mesh moves.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct SurfaceVertex {
    position: [f32; 3],
    normal: [f32; 3],
}

/// UV and colour: the part of a vertex that never changes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct AttributeVertex {
    uv: [f32; 2],
    color: [f32; 3],
}

/// Per-mesh uniform; layout matches `MeshUniform` in shaders/mesh.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct MeshUniform {
    base_color: [f32; 4],
    wire_color: [f32; 4],
    mode: u32,
    pad: [u32; 3],
}

const MODE_SHADED: u32 = 0;
const MODE_TEXTURED: u32 = 1;
const MODE_VERTEX_COLORED: u32 = 2;

/// The pipelines and layouts shared by all meshes.
#[derive(Debug)]
pub struct MeshPipelines {
    /// Layout of group 1: the mesh uniform, its texture and sampler.
    mesh_layout: wgpu::BindGroupLayout,
    opaque: wgpu::RenderPipeline,
    translucent: wgpu::RenderPipeline,
    wireframe: wgpu::RenderPipeline,
    sampler: wgpu::Sampler,
    /// 1×1 white, bound where a mesh has no texture (a bind group needs some texture).
    blank_texture: wgpu::TextureView,
}

fn surface_layout() -> wgpu::VertexBufferLayout<'static> {
    const ATTRIBUTES: [wgpu::VertexAttribute; 2] =
        wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
    wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<SurfaceVertex>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &ATTRIBUTES,
    }
}

fn attribute_layout() -> wgpu::VertexBufferLayout<'static> {
    const ATTRIBUTES: [wgpu::VertexAttribute; 2] =
        wgpu::vertex_attr_array![2 => Float32x2, 3 => Float32x3];
    wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<AttributeVertex>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &ATTRIBUTES,
    }
}

impl MeshPipelines {
    /// Creates the pipelines for targets of `super::offscreen::COLOR_FORMAT` with `sample_count`
    /// samples; `frame_layout` is group 0 (the per-frame uniform).
    pub fn new(
        device: &wgpu::Device,
        frame_layout: &wgpu::BindGroupLayout,
        sample_count: u32,
    ) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("facefit mesh.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/mesh.wgsl").into()),
        });
        let mesh_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("facefit mesh group"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: wgpu::BufferSize::new(
                            std::mem::size_of::<MeshUniform>() as u64
                        ),
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        multisampled: false,
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("facefit mesh pipeline layout"),
            bind_group_layouts: &[Some(frame_layout), Some(&mesh_layout)],
            immediate_size: 0,
        });
        let multisample = wgpu::MultisampleState {
            count: sample_count,
            mask: !0,
            alpha_to_coverage_enabled: false,
        };
        let surface = |label: &str, blend: Option<wgpu::BlendState>, depth_write: bool| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_mesh"),
                    compilation_options: Default::default(),
                    buffers: &[Some(surface_layout()), Some(attribute_layout())],
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    // Two-sided: scans are open and their winding is not to be trusted.
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: super::offscreen::DEPTH_FORMAT,
                    depth_write_enabled: Some(depth_write),
                    depth_compare: Some(wgpu::CompareFunction::LessEqual),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample,
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs_mesh"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: super::offscreen::COLOR_FORMAT,
                        blend,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let opaque = surface("facefit mesh opaque", None, true);
        let translucent = surface(
            "facefit mesh translucent",
            Some(wgpu::BlendState::ALPHA_BLENDING),
            false,
        );
        let wireframe = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("facefit mesh wireframe"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_wire"),
                compilation_options: Default::default(),
                buffers: &[Some(surface_layout())],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::LineList,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: super::offscreen::DEPTH_FORMAT,
                depth_write_enabled: Some(false),
                depth_compare: Some(wgpu::CompareFunction::LessEqual),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample,
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_wire"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: super::offscreen::COLOR_FORMAT,
                    blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("facefit albedo sampler"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let blank_texture = create_texture(
            device,
            &image::RgbaImage::from_pixel(1, 1, image::Rgba([255, 255, 255, 255])),
            None,
        );
        Self {
            mesh_layout,
            opaque,
            translucent,
            wireframe,
            sampler,
            blank_texture,
        }
    }
}

/// Uploads `image` as an sRGB texture (through `queue` when given; a 1×1 blank needs none). An image
/// larger than the device allows is downscaled to fit, keeping its aspect ratio, rather than refused.
fn create_texture(
    device: &wgpu::Device,
    image: &image::RgbaImage,
    queue: Option<&wgpu::Queue>,
) -> wgpu::TextureView {
    let max = device.limits().max_texture_dimension_2d.max(1);
    let fitted;
    let image = if image.width() > max || image.height() > max {
        let scale = f64::from(max) / f64::from(image.width().max(image.height()));
        let w = ((f64::from(image.width()) * scale) as u32).clamp(1, max);
        let h = ((f64::from(image.height()) * scale) as u32).clamp(1, max);
        log::warn!(
            "texture of {}x{} exceeds the GPU's {max} px limit; downscaled to {w}x{h}",
            image.width(),
            image.height()
        );
        fitted = image::imageops::resize(image, w, h, image::imageops::FilterType::Triangle);
        &fitted
    } else {
        image
    };
    let size = wgpu::Extent3d {
        width: image.width().max(1),
        height: image.height().max(1),
        depth_or_array_layers: 1,
    };
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("facefit albedo"),
        size,
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8UnormSrgb,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let write = |queue: &wgpu::Queue| {
        queue.write_texture(
            texture.as_image_copy(),
            image.as_raw(),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(4 * size.width),
                rows_per_image: None,
            },
            size,
        )
    };
    if let Some(queue) = queue {
        write(queue);
    }
    texture.create_view(&wgpu::TextureViewDescriptor::default())
}

/// One mesh on the GPU.
#[derive(Debug)]
pub struct GpuMesh {
    /// The scene mesh this was uploaded from (identity decides whether to re-upload).
    source: Arc<TriMesh>,
    /// The texture this was uploaded with.
    texture_source: Option<Arc<image::RgbaImage>>,
    /// Positions and triangles as last uploaded, for recomputing normals after `update_positions`.
    working: TriMesh,
    surface_buffer: wgpu::Buffer,
    attribute_buffer: wgpu::Buffer,
    index_buffer: wgpu::Buffer,
    index_count: u32,
    /// Edge list for the wireframe, built the first time a wireframe is asked for.
    edges: Option<(wgpu::Buffer, u32)>,
    uniform_buffer: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    has_uvs: bool,
    has_colors: bool,
    /// Style of the current frame.
    style: MeshStyle,
}

fn surface_vertices(positions: &[Vec3], normals: &[Vec3]) -> Vec<SurfaceVertex> {
    positions
        .iter()
        .zip(normals)
        .map(|(p, n)| SurfaceVertex {
            position: p.to_array(),
            normal: n.to_array(),
        })
        .collect()
}

fn buffer_init(
    device: &wgpu::Device,
    label: &str,
    contents: &[u8],
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    use wgpu::util::DeviceExt as _;
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents,
        usage,
    })
}

impl GpuMesh {
    /// Validates and uploads `scene_mesh`.
    pub fn upload(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        pipelines: &MeshPipelines,
        scene_mesh: &SceneMesh,
    ) -> Result<Self, RenderError> {
        let mesh = &scene_mesh.mesh;
        mesh.validate().map_err(|source| RenderError::BadMesh {
            name: scene_mesh.name.clone(),
            source,
        })?;
        let working = TriMesh::new(mesh.positions.clone(), mesh.triangles.clone());
        let normals = match &mesh.normals {
            Some(n) => n.clone(),
            None => working.compute_vertex_normals(),
        };
        let surface_buffer = buffer_init(
            device,
            "facefit mesh positions",
            bytemuck::cast_slice(&surface_vertices(&mesh.positions, &normals)),
            wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        );
        let n = mesh.vertex_count();
        let attributes: Vec<AttributeVertex> = (0..n)
            .map(|i| AttributeVertex {
                uv: mesh
                    .uvs
                    .as_ref()
                    .map_or(Vec2::ZERO, |uvs| uvs[i])
                    .to_array(),
                color: mesh
                    .colors
                    .as_ref()
                    .map_or(Vec3::ONE, |colors| colors[i])
                    .to_array(),
            })
            .collect();
        let attribute_buffer = buffer_init(
            device,
            "facefit mesh attributes",
            bytemuck::cast_slice(&attributes),
            wgpu::BufferUsages::VERTEX,
        );
        let index_buffer = buffer_init(
            device,
            "facefit mesh indices",
            bytemuck::cast_slice(&mesh.triangles),
            wgpu::BufferUsages::INDEX,
        );
        let uniform_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("facefit mesh uniform"),
            size: std::mem::size_of::<MeshUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let texture_view = scene_mesh
            .texture
            .as_ref()
            // An empty image has no texel to sample: the blank texture stands in.
            .filter(|image| image.width() > 0 && image.height() > 0)
            .map(|image| create_texture(device, image, Some(queue)));
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("facefit mesh group"),
            layout: &pipelines.mesh_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: uniform_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(
                        texture_view.as_ref().unwrap_or(&pipelines.blank_texture),
                    ),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&pipelines.sampler),
                },
            ],
        });
        Ok(Self {
            source: Arc::clone(mesh),
            texture_source: scene_mesh.texture.clone(),
            working,
            surface_buffer,
            attribute_buffer,
            index_buffer,
            index_count: (mesh.triangles.len() * 3) as u32,
            edges: None,
            uniform_buffer,
            bind_group,
            has_uvs: mesh.uvs.is_some(),
            has_colors: mesh.colors.is_some(),
            style: scene_mesh.style,
        })
    }

    /// Whether this upload still shows `scene_mesh` (same geometry and texture `Arc`s).
    pub fn is_upload_of(&self, scene_mesh: &SceneMesh) -> bool {
        Arc::ptr_eq(&self.source, &scene_mesh.mesh)
            && match (&self.texture_source, &scene_mesh.texture) {
                (None, None) => true,
                (Some(a), Some(b)) => Arc::ptr_eq(a, b),
                _ => false,
            }
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.working.positions.len()
    }

    /// Replaces the positions (same count, same order) and recomputes the normals; the buffers are
    /// rewritten in place.
    pub fn update_positions(
        &mut self,
        queue: &wgpu::Queue,
        positions: &[Vec3],
    ) -> Result<(), String> {
        if positions.len() != self.working.positions.len() {
            return Err(format!(
                "{} positions given, the mesh has {}",
                positions.len(),
                self.working.positions.len()
            ));
        }
        self.working.positions.copy_from_slice(positions);
        let normals = self.working.compute_vertex_normals();
        queue.write_buffer(
            &self.surface_buffer,
            0,
            bytemuck::cast_slice(&surface_vertices(positions, &normals)),
        );
        Ok(())
    }

    /// Sets this frame's style and writes the mesh uniform; builds the wireframe's edge list the first
    /// time one is asked for.
    pub fn set_style(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, style: MeshStyle) {
        self.style = style;
        let grey = rgba_to_linear(CLAY);
        let (mode, base) = match style.surface {
            Surface::Shaded(color) => (MODE_SHADED, rgba_to_linear(color)),
            Surface::Textured if self.has_uvs && self.texture_source.is_some() => {
                (MODE_TEXTURED, grey)
            }
            Surface::VertexColored if self.has_colors => (MODE_VERTEX_COLORED, grey),
            Surface::Textured | Surface::VertexColored | Surface::Hidden => (MODE_SHADED, grey),
        };
        let uniform = MeshUniform {
            base_color: [base[0], base[1], base[2], style.alpha.clamp(0.0, 1.0)],
            wire_color: rgba_to_linear(style.wireframe.unwrap_or([0.0; 4])),
            mode,
            pad: [0; 3],
        };
        queue.write_buffer(&self.uniform_buffer, 0, bytemuck::bytes_of(&uniform));
        if style.wireframe.is_some() && self.edges.is_none() {
            let edges: Vec<u32> = self
                .working
                .edges()
                .into_iter()
                .flat_map(|(a, b)| [a, b])
                .collect();
            let buffer = buffer_init(
                device,
                "facefit mesh edges",
                bytemuck::cast_slice(&edges),
                wgpu::BufferUsages::INDEX,
            );
            self.edges = Some((buffer, edges.len() as u32));
        }
    }

    /// Whether the surface is drawn in the translucent pass.
    pub fn is_translucent(&self) -> bool {
        self.style.surface != Surface::Hidden && self.style.alpha < 1.0
    }

    /// Whether the surface is drawn in the opaque pass.
    pub fn is_opaque(&self) -> bool {
        self.style.surface != Surface::Hidden && self.style.alpha >= 1.0
    }

    /// Records the surface draw with the matching pipeline (opaque or translucent).
    pub fn draw_surface(&self, pass: &mut wgpu::RenderPass<'_>, pipelines: &MeshPipelines) {
        if self.style.surface == Surface::Hidden || self.style.alpha <= 0.0 {
            return;
        }
        let pipeline = if self.is_translucent() {
            &pipelines.translucent
        } else {
            &pipelines.opaque
        };
        pass.set_pipeline(pipeline);
        pass.set_bind_group(1, &self.bind_group, &[]);
        pass.set_vertex_buffer(0, self.surface_buffer.slice(..));
        pass.set_vertex_buffer(1, self.attribute_buffer.slice(..));
        pass.set_index_buffer(self.index_buffer.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..self.index_count, 0, 0..1);
    }

    /// Records the wireframe draw, if this frame's style has one.
    pub fn draw_wireframe(&self, pass: &mut wgpu::RenderPass<'_>, pipelines: &MeshPipelines) {
        let (Some(_), Some((edges, count))) = (self.style.wireframe, &self.edges) else {
            return;
        };
        pass.set_pipeline(&pipelines.wireframe);
        pass.set_bind_group(1, &self.bind_group, &[]);
        pass.set_vertex_buffer(0, self.surface_buffer.slice(..));
        pass.set_index_buffer(edges.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..*count, 0, 0..1);
    }
}
