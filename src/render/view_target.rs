//! An interactive view's GPU side: a `SceneRenderer`, its multisampled `OffscreenTarget`, and a
//! single-sample display texture that a UI samples. The UI toolkit's own texture registration stays
//! with the caller, so this file knows wgpu only.

use super::camera::Camera;
use super::error::RenderError;
use super::offscreen::OffscreenTarget;
use super::renderer::SceneRenderer;
use super::scene::Scene;

/// What one view draws into, kept between frames.
pub struct ViewTarget {
    renderer: SceneRenderer,
    target: OffscreenTarget,
    /// What the UI samples: egui-wgpu wants `Rgba8Unorm` textures holding sRGB-encoded bytes, while
    /// the target is `Rgba8UnormSrgb`; a copy between the two keeps the bytes and so the colours.
    display: wgpu::Texture,
}

impl ViewTarget {
    /// A view of `size` pixels with `samples` MSAA samples (`context::msaa_samples`).
    pub fn new(device: &wgpu::Device, samples: u32, size: (u32, u32)) -> Result<Self, RenderError> {
        Ok(Self {
            renderer: SceneRenderer::new(device, samples),
            target: OffscreenTarget::new(device, size, samples)?,
            display: display_texture(device, size),
        })
    }

    /// The display texture's view, for the UI to sample.
    pub fn display_view(&self) -> wgpu::TextureView {
        self.display
            .create_view(&wgpu::TextureViewDescriptor::default())
    }

    /// Resizes to `size`; true when the display texture was made anew (the UI must re-register it).
    pub fn resize(&mut self, device: &wgpu::Device, size: (u32, u32)) -> Result<bool, RenderError> {
        let resized = self.target.resize(device, size)?;
        if resized {
            self.display = display_texture(device, size);
        }
        Ok(resized)
    }

    /// Draws `scene` seen by `camera` and copies it into the display texture.
    pub fn draw(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        camera: &Camera,
    ) -> Result<(), RenderError> {
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("facefit 3D view"),
        });
        self.renderer
            .draw(device, queue, &mut encoder, &self.target, scene, camera)?;
        let (width, height) = self.target.size();
        encoder.copy_texture_to_texture(
            self.target.color_texture().as_image_copy(),
            self.display.as_image_copy(),
            wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
        );
        queue.submit([encoder.finish()]);
        Ok(())
    }
}

/// A texture of `size` that a UI can sample and the target can be copied into.
fn display_texture(device: &wgpu::Device, size: (u32, u32)) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("facefit 3D view display"),
        size: wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8Unorm,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    })
}
