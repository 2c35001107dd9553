//! `OffscreenTarget`: the colour + depth textures a scene is drawn into (multisampled where the adapter
//! allows, resolved into a single-sample colour texture), its read-back into an `RgbaImage`, and
//! `render_to_image`, the one-call path of the CLI, the tests and the landmark image.
//!
//! The editor shows the resolved colour texture in egui (`egui_wgpu::Renderer::register_native_texture`
//! with `OffscreenTarget::color_view`); it is sRGB like egui's own textures.

use super::{Camera, GpuContext, RenderError, Scene, SceneRenderer};

/// Colour format of every target: 8-bit sRGB, so lighting is computed in linear light and the stored
/// bytes are what a PNG holds.
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// Depth format of every target.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// wgpu requires rows of a texture-to-buffer copy to start at multiples of this many bytes.
const ROW_ALIGNMENT: u32 = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;

/// A render target: resolved colour (what is shown and read back), the multisampled colour it is
/// resolved from (when `sample_count > 1`) and depth.
#[derive(Debug)]
pub struct OffscreenTarget {
    size: (u32, u32),
    sample_count: u32,
    color: wgpu::Texture,
    color_view: wgpu::TextureView,
    msaa_view: Option<wgpu::TextureView>,
    depth_view: wgpu::TextureView,
}

impl OffscreenTarget {
    /// A target of `size = (width, height)` pixels with `sample_count` samples per pixel (1, 2 or 4;
    /// see `context::msaa_samples`). Fails for a zero size or one beyond the device's limit.
    pub fn new(
        device: &wgpu::Device,
        size: (u32, u32),
        sample_count: u32,
    ) -> Result<Self, RenderError> {
        let max = device.limits().max_texture_dimension_2d;
        let (width, height) = size;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::BadSize { width, height, max });
        }
        let extent = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let texture = |label: &str, format, samples, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: extent,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let color = texture(
            "facefit colour target",
            COLOR_FORMAT,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::TEXTURE_BINDING
                | wgpu::TextureUsages::COPY_SRC,
        );
        let color_view = color.create_view(&wgpu::TextureViewDescriptor::default());
        let sample_count = sample_count.max(1);
        let msaa_view = (sample_count > 1).then(|| {
            texture(
                "facefit MSAA colour target",
                COLOR_FORMAT,
                sample_count,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            )
            .create_view(&wgpu::TextureViewDescriptor::default())
        });
        let depth_view = texture(
            "facefit depth target",
            DEPTH_FORMAT,
            sample_count,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        )
        .create_view(&wgpu::TextureViewDescriptor::default());
        Ok(Self {
            size,
            sample_count,
            color,
            color_view,
            msaa_view,
            depth_view,
        })
    }

    /// Re-creates the textures when `size` differs from the current one; returns whether it did (the
    /// editor then re-registers `color_view` with egui).
    pub fn resize(&mut self, device: &wgpu::Device, size: (u32, u32)) -> Result<bool, RenderError> {
        if size == self.size {
            return Ok(false);
        }
        *self = Self::new(device, size, self.sample_count)?;
        Ok(true)
    }

    /// `(width, height)` in pixels.
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// Samples per pixel of the colour and depth attachments.
    pub fn sample_count(&self) -> u32 {
        self.sample_count
    }

    /// The resolved colour texture (single-sample, `COLOR_FORMAT`, usable as a texture binding).
    pub fn color_texture(&self) -> &wgpu::Texture {
        &self.color
    }

    /// A view of the resolved colour texture, for egui or for sampling.
    pub fn color_view(&self) -> &wgpu::TextureView {
        &self.color_view
    }

    /// The colour attachment of a pass drawing into this target: the multisampled texture resolving
    /// into the colour texture, or the colour texture itself without MSAA.
    pub fn color_attachment(&self, clear: wgpu::Color) -> wgpu::RenderPassColorAttachment<'_> {
        let (view, resolve_target) = match &self.msaa_view {
            Some(msaa) => (msaa, Some(&self.color_view)),
            None => (&self.color_view, None),
        };
        wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(clear),
                // The multisampled samples are not needed once resolved.
                store: if resolve_target.is_some() {
                    wgpu::StoreOp::Discard
                } else {
                    wgpu::StoreOp::Store
                },
            },
        }
    }

    /// The depth attachment, cleared to the far plane.
    pub fn depth_attachment(&self) -> wgpu::RenderPassDepthStencilAttachment<'_> {
        wgpu::RenderPassDepthStencilAttachment {
            view: &self.depth_view,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Discard,
            }),
            stencil_ops: None,
        }
    }

    /// Copies the resolved colour texture to the CPU, waiting for the GPU. Rows are copied at the
    /// 256-byte alignment wgpu requires and unpadded here, so any width works.
    pub fn read_rgba(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<image::RgbaImage, RenderError> {
        let (width, height) = self.size;
        let unpadded = width * 4;
        let padded = unpadded.div_ceil(ROW_ALIGNMENT) * ROW_ALIGNMENT;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("facefit read-back"),
            size: u64::from(padded) * u64::from(height),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("facefit read-back"),
        });
        encoder.copy_texture_to_buffer(
            self.color.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded),
                    rows_per_image: None,
                },
            },
            self.color.size(),
        );
        queue.submit([encoder.finish()]);
        let (sender, receiver) = std::sync::mpsc::channel();
        buffer.map_async(wgpu::MapMode::Read, .., move |result| {
            // The receiver outlives this callback (we wait on it below); nothing to do if not.
            let _ = sender.send(result);
        });
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::ReadBack(e.to_string()))?;
        receiver
            .recv()
            .map_err(|e| RenderError::ReadBack(e.to_string()))?
            .map_err(|e| RenderError::ReadBack(e.to_string()))?;
        let mut pixels = Vec::with_capacity((unpadded * height) as usize);
        {
            let mapped = buffer
                .get_mapped_range(..)
                .map_err(|e| RenderError::ReadBack(e.to_string()))?;
            for row in mapped.chunks_exact(padded as usize) {
                pixels.extend_from_slice(&row[..unpadded as usize]);
            }
        }
        buffer.unmap();
        image::RgbaImage::from_raw(width, height, pixels)
            .ok_or_else(|| RenderError::ReadBack("the copied image has the wrong size".into()))
    }
}

/// Runs `f` inside out-of-memory and validation error scopes on `device`, so a GPU error becomes a
/// `RenderError` instead of wgpu's uncaptured-error handler.
fn in_error_scopes<T>(
    device: &wgpu::Device,
    f: impl FnOnce() -> Result<T, RenderError>,
) -> Result<T, RenderError> {
    let out_of_memory = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let result = f();
    // Scopes pop innermost first.
    for scope in [validation, out_of_memory] {
        if let Some(error) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Gpu(error.to_string()));
        }
    }
    result
}

/// A renderer and a target of one size kept together, for repeated offscreen renders read back to the
/// CPU (the scan pane re-renders as the user orbits it): meshes are uploaded once, not per image.
#[derive(Debug)]
pub struct ImageRenderer {
    renderer: SceneRenderer,
    target: OffscreenTarget,
}

impl ImageRenderer {
    /// A renderer of `size = (width, height)` images on `ctx`.
    pub fn new(ctx: &GpuContext, size: (u32, u32)) -> Result<Self, RenderError> {
        in_error_scopes(&ctx.device, || {
            let target = OffscreenTarget::new(&ctx.device, size, ctx.msaa_samples())?;
            let renderer = SceneRenderer::new(&ctx.device, target.sample_count());
            Ok(Self { renderer, target })
        })
    }

    /// `(width, height)` of the images it renders.
    pub fn size(&self) -> (u32, u32) {
        self.target.size()
    }

    /// Renders `scene` seen by `camera` and reads the image back (waiting for the GPU).
    pub fn render(
        &mut self,
        ctx: &GpuContext,
        scene: &Scene,
        camera: &Camera,
    ) -> Result<image::RgbaImage, RenderError> {
        in_error_scopes(&ctx.device, || {
            let mut encoder = ctx
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("facefit ImageRenderer"),
                });
            self.renderer.draw(
                &ctx.device,
                &ctx.queue,
                &mut encoder,
                &self.target,
                scene,
                camera,
            )?;
            ctx.queue.submit([encoder.finish()]);
            Ok(())
        })?;
        self.target.read_rgba(&ctx.device, &ctx.queue)
    }
}

/// Renders `scene` seen by `camera` into a new `size = (width, height)` image: the offscreen path of
/// the CLI and the tests. (The editor keeps a `SceneRenderer` and an `OffscreenTarget` alive instead.)
pub fn render_to_image(
    ctx: &GpuContext,
    scene: &Scene,
    camera: &Camera,
    size: (u32, u32),
) -> Result<image::RgbaImage, RenderError> {
    ImageRenderer::new(ctx, size)?.render(ctx, scene, camera)
}
