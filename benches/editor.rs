//! Editor frame timings with a 120k-triangle scan (the sample's synthetic person at 120k triangles),
//! on whatever adapter exists (say which one when quoting them): the editor driven by `egui_kittest`
//! through egui-wgpu at 1440×900, the way the window draws it.
//!
//! - 3D view frame: the editor's `ui` (scene built, scan + adapted skin + parts drawn into the view's
//!   MSAA target and submitted) and then egui's paint of the window with the GPU finished
//!   (`Harness::render`, which also reads the window back: an upper bound of a real frame).
//! - Landmark drag frame: a marker dragged one pixel per frame in the Landmarks tab with Live on; each
//!   frame reruns the paper-mode pipeline (`Editor::ui` includes it), and the pipeline's own time.
//!
//! Wall time (the software adapter runs on several threads); medians of 30 frames after 5 warm-up
//! frames. `cargo bench --bench editor`.

use std::time::Instant;

use egui::{Event, Modifiers, PointerButton, Pos2};
use egui_kittest::wgpu::{create_render_state, default_wgpu_setup, WgpuTestRenderer};
use egui_kittest::Harness;
use facefit::app::loader::{bundled_generic, sample_session_with};
use facefit::app::state::Side;
use facefit::app::{Editor, Tab};
use facefit::render::GpuContext;

mod common;
use common::median_ms;

const TRIANGLES: usize = 120_000;
const WARM_UP: usize = 5;
const FRAMES: usize = 30;

fn ms_since(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

fn main() {
    let render_state = create_render_state(
        default_wgpu_setup(),
        egui_wgpu::RendererOptions::PREDICTABLE,
    );
    let info = render_state.adapter.get_info();
    println!("adapter: {} ({:?})", info.name, info.backend);
    let gpu = GpuContext {
        adapter: render_state.adapter.clone(),
        device: render_state.device.clone(),
        queue: render_state.queue.clone(),
    };
    let session = match sample_session_with(&gpu, &bundled_generic(), TRIANGLES) {
        Ok(session) => session,
        Err(message) => {
            eprintln!("cannot make the sample: {message}");
            std::process::exit(1);
        }
    };
    println!("scan: {} triangles", session.scan_triangles);
    let mut editor = Editor::new(session);
    editor.set_render_state(render_state.clone());
    editor.place_sample_truth(0.0);
    editor.run_pipeline(0.0);
    if !editor.reached_muscles() {
        eprintln!("the pipeline did not run: {:?}", editor.notices().last());
        std::process::exit(1);
    }
    editor.set_tab(Tab::View3d);
    let mut harness = Harness::builder()
        .with_size([1440.0, 900.0])
        .renderer(WgpuTestRenderer::from_render_state(render_state))
        .build_ui_state(|ui, editor: &mut Editor| editor.ui(ui), editor);

    // 3D view: orbit a little each frame so every frame really redraws.
    let (mut ui_ms, mut frame_ms) = (Vec::new(), Vec::new());
    let centre = Pos2::new(860.0, 450.0);
    harness.event(Event::PointerMoved(centre));
    harness.event(Event::PointerButton {
        pos: centre,
        button: PointerButton::Primary,
        pressed: true,
        modifiers: Modifiers::NONE,
    });
    let mut gpu_ms = Vec::new();
    for i in 0..WARM_UP + FRAMES {
        harness.event(Event::PointerMoved(centre + egui::vec2(i as f32, 0.0)));
        let t = Instant::now();
        harness.step();
        let ui = ms_since(t);
        wait_idle(&gpu);
        let drawn = ms_since(t);
        if harness.render().is_err() {
            eprintln!("the window does not render");
            std::process::exit(1);
        }
        if i >= WARM_UP {
            ui_ms.push(ui);
            gpu_ms.push(drawn);
            frame_ms.push(ms_since(t));
        }
    }
    harness.event(Event::PointerButton {
        pos: centre,
        button: PointerButton::Primary,
        pressed: false,
        modifiers: Modifiers::NONE,
    });
    harness.step();
    println!(
        "3D view frame: ui + 3D draw submitted {:.1} ms, 3D draw finished on the GPU {:.1} ms, \
         with egui paint and window read-back {:.1} ms",
        median_ms(ui_ms),
        median_ms(gpu_ms.clone()),
        median_ms(frame_ms)
    );

    // Landmarks: drag the scan's mouth-left marker; Live reruns the paper pipeline every frame.
    harness.state_mut().set_tab(Tab::Landmarks);
    harness.run_steps(3);
    let Some(truth) = harness.state().session().truth else {
        eprintln!("the sample has no truth");
        std::process::exit(1);
    };
    let Some(start) = harness.state().pane_screen_pos(Side::Scan, truth.pixels[5]) else {
        eprintln!("the scan pane was not drawn");
        std::process::exit(1);
    };
    harness.event(Event::PointerMoved(start));
    harness.event(Event::PointerButton {
        pos: start,
        button: PointerButton::Primary,
        pressed: true,
        modifiers: Modifiers::NONE,
    });
    harness.step();
    let (mut drag_ms, mut pipeline_ms) = (Vec::new(), Vec::new());
    for i in 0..WARM_UP + FRAMES {
        // Back and forth over two screen pixels, staying on the lips.
        let dx = (i % 4) as f32 * 0.5;
        harness.event(Event::PointerMoved(start + egui::vec2(dx + 0.5, 0.0)));
        let t = Instant::now();
        harness.step();
        let ms = ms_since(t);
        if i >= WARM_UP {
            drag_ms.push(ms);
            if let Some(out) = harness.state().output() {
                pipeline_ms.push(out.total_ms);
            }
        }
    }
    let drag = median_ms(drag_ms);
    let pipeline = median_ms(pipeline_ms);
    println!(
        "landmark drag frame (Live, paper): ui {drag:.1} ms, of which the pipeline rerun {pipeline:.1} ms"
    );
    // egui's paint and the read-back of the window without the 3D view (the Landmarks tab): what
    // `Harness::render` adds over a real window's present.
    let mut paint_ms = Vec::new();
    for i in 0..WARM_UP + FRAMES {
        let t = Instant::now();
        if harness.render().is_err() {
            eprintln!("the window does not render");
            std::process::exit(1);
        }
        if i >= WARM_UP {
            paint_ms.push(ms_since(t));
        }
    }
    println!(
        "egui paint + window read-back alone (Landmarks tab): {:.1} ms",
        median_ms(paint_ms)
    );
    println!(
        "3D view drawn on the GPU + live paper rerun: {:.1} ms",
        median_ms(gpu_ms) + pipeline
    );
}

/// Waits until the GPU has finished all submitted work, polling (a blocking wait can sleep in
/// coarse ticks on software adapters, which would be measured instead of the work).
fn wait_idle(ctx: &GpuContext) {
    let done = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let flag = done.clone();
    ctx.queue
        .on_submitted_work_done(move || flag.store(true, std::sync::atomic::Ordering::Release));
    while !done.load(std::sync::atomic::Ordering::Acquire) {
        if ctx.device.poll(wgpu::PollType::Poll).is_err() {
            return;
        }
        std::thread::yield_now();
    }
}
