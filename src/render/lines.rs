//! Line and point overlays (muscle fibres, landmarks, key points): screen-space quads of a width in
//! pixels, depth-tested or drawn on top. All sets of a frame share one instance buffer per kind,
//! rewritten each frame and grown only when a frame needs more room.

use bytemuck::{Pod, Zeroable};

use super::scene::{rgba_to_linear, Depth, LineSet, PointSet};

/// One segment; layout matches `LineIn` in shaders/overlay.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct LineInstance {
    start: [f32; 3],
    width_px: f32,
    end: [f32; 3],
    pad: f32,
    color: [f32; 4],
}

/// One marker; layout matches `PointIn` in shaders/overlay.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
struct PointInstance {
    position: [f32; 3],
    size_px: f32,
    color: [f32; 4],
}

/// A growable instance buffer.
#[derive(Debug)]
struct InstanceBuffer {
    label: &'static str,
    buffer: Option<wgpu::Buffer>,
    /// Instances drawn depth-tested (first in the buffer), then on top.
    occluded: u32,
    on_top: u32,
}

impl InstanceBuffer {
    fn new(label: &'static str) -> Self {
        Self {
            label,
            buffer: None,
            occluded: 0,
            on_top: 0,
        }
    }

    fn write(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        bytes: &[u8],
        occluded: u32,
        on_top: u32,
    ) {
        self.occluded = occluded;
        self.on_top = on_top;
        if bytes.is_empty() {
            return;
        }
        let needed = bytes.len() as u64;
        let big_enough = self.buffer.as_ref().is_some_and(|b| b.size() >= needed);
        if !big_enough {
            self.buffer = Some(device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(self.label),
                // Room to grow, so a slowly growing overlay does not re-create the buffer each frame.
                size: needed.next_power_of_two().max(1024),
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }));
        }
        if let Some(buffer) = &self.buffer {
            queue.write_buffer(buffer, 0, bytes);
        }
    }
}

/// Pipelines and per-frame instance data of the overlays.
#[derive(Debug)]
pub struct OverlayRenderer {
    line_occluded: wgpu::RenderPipeline,
    line_on_top: wgpu::RenderPipeline,
    point_occluded: wgpu::RenderPipeline,
    point_on_top: wgpu::RenderPipeline,
    lines: InstanceBuffer,
    points: InstanceBuffer,
}

impl OverlayRenderer {
    /// Creates the pipelines for targets with `sample_count` samples; `frame_layout` is group 0.
    pub fn new(
        device: &wgpu::Device,
        frame_layout: &wgpu::BindGroupLayout,
        sample_count: u32,
    ) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("facefit overlay.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/overlay.wgsl").into()),
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("facefit overlay pipeline layout"),
            bind_group_layouts: &[Some(frame_layout)],
            immediate_size: 0,
        });
        const LINE_ATTRIBUTES: [wgpu::VertexAttribute; 4] = wgpu::vertex_attr_array![
            0 => Float32x3, 1 => Float32, 2 => Float32x3, 3 => Float32x4
        ];
        // The padding float between `end` and `color` is skipped by giving explicit offsets.
        let line_attributes = [
            LINE_ATTRIBUTES[0],
            LINE_ATTRIBUTES[1],
            LINE_ATTRIBUTES[2],
            wgpu::VertexAttribute {
                offset: 32,
                ..LINE_ATTRIBUTES[3]
            },
        ];
        const POINT_ATTRIBUTES: [wgpu::VertexAttribute; 3] =
            wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32, 2 => Float32x4];
        let pipeline = |label: &str,
                        vs: &str,
                        fs: &str,
                        stride: u64,
                        attributes: &[wgpu::VertexAttribute],
                        depth: Depth| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some(vs),
                    compilation_options: Default::default(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: stride,
                        step_mode: wgpu::VertexStepMode::Instance,
                        attributes,
                    })],
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: super::offscreen::DEPTH_FORMAT,
                    depth_write_enabled: Some(depth == Depth::Occluded),
                    depth_compare: Some(match depth {
                        Depth::Occluded => wgpu::CompareFunction::LessEqual,
                        Depth::OnTop => wgpu::CompareFunction::Always,
                    }),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: wgpu::MultisampleState {
                    count: sample_count,
                    mask: !0,
                    alpha_to_coverage_enabled: false,
                },
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: super::offscreen::COLOR_FORMAT,
                        blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let line_stride = std::mem::size_of::<LineInstance>() as u64;
        let point_stride = std::mem::size_of::<PointInstance>() as u64;
        Self {
            line_occluded: pipeline(
                "facefit lines occluded",
                "vs_line",
                "fs_line",
                line_stride,
                &line_attributes,
                Depth::Occluded,
            ),
            line_on_top: pipeline(
                "facefit lines on top",
                "vs_line",
                "fs_line",
                line_stride,
                &line_attributes,
                Depth::OnTop,
            ),
            point_occluded: pipeline(
                "facefit points occluded",
                "vs_point",
                "fs_point",
                point_stride,
                &POINT_ATTRIBUTES,
                Depth::Occluded,
            ),
            point_on_top: pipeline(
                "facefit points on top",
                "vs_point",
                "fs_point",
                point_stride,
                &POINT_ATTRIBUTES,
                Depth::OnTop,
            ),
            lines: InstanceBuffer::new("facefit line instances"),
            points: InstanceBuffer::new("facefit point instances"),
        }
    }

    /// Writes this frame's overlays: depth-tested sets first, on-top sets after.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        lines: &[LineSet],
        points: &[PointSet],
    ) {
        let mut line_instances = Vec::new();
        let mut counts = [0u32; 2];
        for (slot, depth) in [Depth::Occluded, Depth::OnTop].into_iter().enumerate() {
            for set in lines.iter().filter(|s| s.depth == depth) {
                let color = rgba_to_linear(set.color);
                for [start, end] in &set.segments {
                    line_instances.push(LineInstance {
                        start: start.to_array(),
                        width_px: set.width_px.max(0.0),
                        end: end.to_array(),
                        pad: 0.0,
                        color,
                    });
                    counts[slot] += 1;
                }
            }
        }
        self.lines.write(
            device,
            queue,
            bytemuck::cast_slice(&line_instances),
            counts[0],
            counts[1],
        );
        let mut point_instances = Vec::new();
        let mut counts = [0u32; 2];
        for (slot, depth) in [Depth::Occluded, Depth::OnTop].into_iter().enumerate() {
            for set in points.iter().filter(|s| s.depth == depth) {
                let color = rgba_to_linear(set.color);
                for position in &set.positions {
                    point_instances.push(PointInstance {
                        position: position.to_array(),
                        size_px: set.size_px.max(0.0),
                        color,
                    });
                    counts[slot] += 1;
                }
            }
        }
        self.points.write(
            device,
            queue,
            bytemuck::cast_slice(&point_instances),
            counts[0],
            counts[1],
        );
    }

    /// Records the overlays of one depth mode (lines, then points over them).
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>, depth: Depth) {
        let passes = [
            (&self.lines, &self.line_occluded, &self.line_on_top),
            (&self.points, &self.point_occluded, &self.point_on_top),
        ];
        for (instances, occluded, on_top) in passes {
            let Some(buffer) = &instances.buffer else {
                continue;
            };
            let (pipeline, range) = match depth {
                Depth::Occluded => (occluded, 0..instances.occluded),
                Depth::OnTop => (
                    on_top,
                    instances.occluded..instances.occluded + instances.on_top,
                ),
            };
            if range.is_empty() {
                continue;
            }
            pass.set_pipeline(pipeline);
            pass.set_vertex_buffer(0, buffer.slice(..));
            pass.draw(0..6, range);
        }
    }
}
