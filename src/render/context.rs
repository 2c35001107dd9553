//! `GpuContext`: the wgpu adapter, device and queue for offscreen work (CLI renders, tests, the
//! landmark image). The editor does not create one: it passes eframe's own device and queue to the
//! renderer instead, so both draw on the same GPU objects.

use super::RenderError;

/// Environment variable that turns "no GPU adapter" from a skipped test into a failed one (CI sets it).
pub const REQUIRE_GPU_ENV: &str = "FACEFIT_REQUIRE_GPU";

/// An adapter with its device and queue.
#[derive(Debug, Clone)]
pub struct GpuContext {
    /// The adapter the device was made from (a GPU, or lavapipe where there is none).
    pub adapter: wgpu::Adapter,
    /// The device all resources are created on.
    pub device: wgpu::Device,
    /// The queue commands are submitted to.
    pub queue: wgpu::Queue,
}

impl GpuContext {
    /// Picks any adapter (a real GPU first, else a software one such as lavapipe) and opens a device
    /// with the adapter's own texture-size limits, so large renders are possible where it allows.
    pub fn headless() -> Result<Self, RenderError> {
        // Vulkan / Metal / DX12 first; OpenGL only where none of those has an adapter (probing GL
        // first would print EGL's complaints about a missing display on headless machines).
        // `WGPU_BACKEND` overrides both.
        let backend_sets = match wgpu::Backends::from_env() {
            Some(backends) => vec![backends],
            None => vec![wgpu::Backends::PRIMARY, wgpu::Backends::SECONDARY],
        };
        let mut failures = Vec::new();
        let mut found = None;
        'search: for backends in backend_sets {
            let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
            descriptor.backends = backends;
            let instance = wgpu::Instance::new(descriptor);
            for force_fallback_adapter in [false, true] {
                let options = wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::HighPerformance,
                    force_fallback_adapter,
                    compatible_surface: None,
                    apply_limit_buckets: false,
                };
                match pollster::block_on(instance.request_adapter(&options)) {
                    Ok(adapter) => {
                        found = Some(adapter);
                        break 'search;
                    }
                    Err(e) => failures.push(format!("{backends:?}: {e}")),
                }
            }
        }
        let adapter = found.ok_or_else(|| RenderError::NoAdapter(failures.join("; ")))?;
        let required_limits = wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits());
        let descriptor = wgpu::DeviceDescriptor {
            label: Some("facefit headless device"),
            required_limits,
            ..Default::default()
        };
        let (device, queue) = pollster::block_on(adapter.request_device(&descriptor))
            .map_err(|e| RenderError::RequestDevice(e.to_string()))?;
        // wgpu's default handler panics on an error no scope caught; log it instead. Offscreen
        // renders catch their errors in scopes (`render_to_image`) and return them.
        device.on_uncaptured_error(std::sync::Arc::new(|error: wgpu::Error| {
            log::error!("GPU error: {error}");
        }));
        Ok(Self {
            adapter,
            device,
            queue,
        })
    }

    /// The adapter's name and backend, for logs and status bars (e.g. "llvmpipe (LLVM 15.0.7, 256 bits) (Vulkan)").
    pub fn adapter_description(&self) -> String {
        let info = self.adapter.get_info();
        format!("{} ({:?})", info.name, info.backend)
    }

    /// The largest MSAA sample count up to 4 that the colour and depth formats of the offscreen
    /// target both support on this adapter.
    pub fn msaa_samples(&self) -> u32 {
        msaa_samples(&self.adapter)
    }
}

/// The largest MSAA sample count up to 4 that `super::offscreen::COLOR_FORMAT` and
/// `super::offscreen::DEPTH_FORMAT` both support on `adapter` (1 when neither 4 nor 2 is).
///
/// On a software adapter (`is_software`) 4× costs about three times a 1× frame (lavapipe, 120k
/// triangles at 1280×800: benches/render.rs); an interactive viewport may prefer 1 there.
pub fn msaa_samples(adapter: &wgpu::Adapter) -> u32 {
    let colour = adapter.get_texture_format_features(super::offscreen::COLOR_FORMAT);
    let depth = adapter.get_texture_format_features(super::offscreen::DEPTH_FORMAT);
    [4, 2]
        .into_iter()
        .find(|&n| colour.flags.sample_count_supported(n) && depth.flags.sample_count_supported(n))
        .unwrap_or(1)
}

/// For GPU tests: `Ok(Some(ctx))` when an adapter exists; `Ok(None)` after printing a notice when
/// none does and `FACEFIT_REQUIRE_GPU` is unset (the test should return early: skipped); `Err` when
/// none does and the variable is set (the test should fail).
pub fn gpu_available_or_skip(test_name: &str) -> Result<Option<GpuContext>, RenderError> {
    match GpuContext::headless() {
        Ok(ctx) => Ok(Some(ctx)),
        Err(e) if std::env::var_os(REQUIRE_GPU_ENV).is_none() => {
            eprintln!("SKIPPED {test_name}: {e}. Set {REQUIRE_GPU_ENV}=1 to make this a failure.");
            Ok(None)
        }
        Err(e) => Err(e),
    }
}

/// Whether `adapter` rasterises on the CPU (lavapipe, llvmpipe, WARP), where fill rate is scarce.
pub fn is_software(adapter: &wgpu::Adapter) -> bool {
    adapter.get_info().device_type == wgpu::DeviceType::Cpu
}
