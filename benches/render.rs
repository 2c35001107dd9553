//! Renderer timings on whatever adapter exists (say which one when quoting them): one frame of a
//! 120k-triangle shaded mesh with a wireframe-free overlay set into a 1280×800 MSAA target (upload
//! excluded, GPU finished), `update_positions` of that mesh (normals recomputed, buffer rewritten),
//! and a 1024×1024 `render_to_image` including set-up and read-back. Prints medians.

use std::sync::Arc;
use std::time::Instant;

use facefit::geom::TriMesh;
use facefit::render::{
    render_to_image, Camera, Depth, GpuContext, MeshStyle, OffscreenTarget, PointSet, Scene,
    SceneMesh, SceneRenderer,
};
use glam::Vec3;

mod common;
use common::median_ms;

/// A UV sphere of about `2 * rings * segments` triangles.
fn sphere(rings: u32, segments: u32) -> TriMesh {
    let mut positions = Vec::new();
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..=segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            positions.push(
                Vec3::new(
                    theta.sin() * phi.sin(),
                    theta.cos(),
                    theta.sin() * phi.cos(),
                ) * 100.0,
            );
        }
    }
    let row = segments + 1;
    let mut triangles = Vec::new();
    for r in 0..rings {
        for s in 0..segments {
            let a = r * row + s;
            triangles.push([a, a + row, a + row + 1]);
            triangles.push([a, a + row + 1, a + 1]);
        }
    }
    TriMesh::new(positions, triangles)
}

/// Waits until the GPU has finished all submitted work, polling (a blocking wait can sleep in
/// coarse ticks on software adapters, which would be measured instead of the work).
fn wait_idle(ctx: &GpuContext) {
    let done = Arc::new(std::sync::atomic::AtomicBool::new(false));
    let flag = Arc::clone(&done);
    ctx.queue
        .on_submitted_work_done(move || flag.store(true, std::sync::atomic::Ordering::Release));
    while !done.load(std::sync::atomic::Ordering::Acquire) {
        if ctx.device.poll(wgpu::PollType::Poll).is_err() {
            return;
        }
        std::thread::yield_now();
    }
}

fn main() {
    let ctx = match GpuContext::headless() {
        Ok(ctx) => ctx,
        Err(e) => {
            eprintln!("no GPU adapter, nothing to measure: {e}");
            return;
        }
    };
    let mesh = sphere(200, 300);
    println!(
        "adapter: {}; mesh: {} triangles, {} vertices",
        ctx.adapter_description(),
        mesh.triangle_count(),
        mesh.vertex_count()
    );
    let camera = Camera::three_quarter(mesh.bounds().unwrap_or((Vec3::ZERO, Vec3::ONE)));
    let positions = mesh.positions.clone();
    let scene = Scene {
        meshes: vec![SceneMesh::new("mesh", Arc::new(mesh), MeshStyle::default())],
        points: vec![PointSet {
            positions: vec![Vec3::new(0.0, 0.0, 100.0); 12],
            color: [1.0, 0.2, 0.2, 1.0],
            size_px: 8.0,
            depth: Depth::OnTop,
        }],
        ..Default::default()
    };
    // FACEFIT_BENCH_MSAA=1 measures without multisampling (what a software adapter may want).
    let samples = std::env::var("FACEFIT_BENCH_MSAA")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| ctx.msaa_samples());
    let target = match OffscreenTarget::new(&ctx.device, (1280, 800), samples) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("{e}");
            return;
        }
    };
    let mut renderer = SceneRenderer::new(&ctx.device, target.sample_count());
    let frame = |renderer: &mut SceneRenderer| {
        let mut encoder = ctx.device.create_command_encoder(&Default::default());
        if let Err(e) = renderer.draw(
            &ctx.device,
            &ctx.queue,
            &mut encoder,
            &target,
            &scene,
            &camera,
        ) {
            eprintln!("{e}");
        }
        ctx.queue.submit([encoder.finish()]);
        wait_idle(&ctx);
    };
    frame(&mut renderer); // the upload
    let draws: Vec<f64> = (0..15)
        .map(|_| {
            let t = Instant::now();
            frame(&mut renderer);
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    println!(
        "frame 1280x800, {}x MSAA: median {:.2} ms",
        target.sample_count(),
        median_ms(draws)
    );
    let updates: Vec<f64> = (0..15)
        .map(|i| {
            let moved: Vec<Vec3> = positions
                .iter()
                .map(|p| *p * (1.0 + i as f32 * 1e-3))
                .collect();
            let t = Instant::now();
            let _ = renderer.update_positions(&ctx.queue, "mesh", &moved);
            ctx.queue.submit([]);
            wait_idle(&ctx);
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    println!("update_positions: median {:.2} ms", median_ms(updates));
    let one_shots: Vec<f64> = (0..5)
        .map(|_| {
            let t = Instant::now();
            let _ = render_to_image(&ctx, &scene, &camera, (1024, 1024));
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    println!(
        "render_to_image 1024x1024 (set-up, upload, draw, read-back): median {:.2} ms",
        median_ms(one_shots)
    );
}
