//! What the editor's `egui_kittest` tests share: scripted landmark panes, pointer gestures, and the
//! bundled sample fitted in a harness that renders through egui-wgpu like the window. Each test binary
//! uses some of it.
#![allow(dead_code)]

use std::sync::Arc;

use egui::{Event, Modifiers, PointerButton, Pos2};
use egui_kittest::wgpu::{create_render_state, default_wgpu_setup, WgpuTestRenderer};
use egui_kittest::Harness;
use facefit::adapt::landmarks::{LocateError, Located, Route};
use facefit::app::viewport_state::ScanStyle;
use facefit::app::{build_session, Editor, PaneSource, SessionSource, Tab};
use facefit::geom::SurfacePoint;
use facefit::io::landmarks::LANDMARK_NAMES;
use facefit::render::{gpu_available_or_skip, GpuContext};
use glam::{Vec2, Vec3};

/// A grey `size`² image whose pixels map to the plane z = 0 (1 pixel = 1 unit); within `border`
/// pixels of its edge it is background, where the "mesh" is missing.
pub fn plane_pane(name: &str, size: usize, border: f32) -> PaneSource {
    let image = egui::ColorImage::new(
        [size, size],
        vec![egui::Color32::from_gray(120); size * size],
    );
    let far = size as f32 - border;
    PaneSource {
        name: name.into(),
        image: Arc::new(image),
        locate: Arc::new(move |index: usize, p: Vec2| {
            if p.x < border || p.y < border || p.x > far || p.y > far {
                Err(LocateError::OffSurface {
                    name: LANDMARK_NAMES[index],
                    x: p.x,
                    y: p.y,
                })
            } else {
                Ok(plane_point(Vec3::new(p.x, p.y, 0.0)))
            }
        }),
    }
}

/// `position` as a plane pane locates it (the plane has no triangles to name).
pub fn plane_point(position: Vec3) -> Located {
    Located {
        surface: SurfacePoint {
            triangle: 0,
            bary: [1.0, 0.0, 0.0],
        },
        position,
        candidates: 1,
        route: Route::Ray,
    }
}

/// The primary button pressed or released at `pos`.
pub fn button(pos: Pos2, pressed: bool) -> Event {
    Event::PointerButton {
        pos,
        button: PointerButton::Primary,
        pressed,
        modifiers: Modifiers::NONE,
    }
}

/// A click at `pos`: the pointer moves there, presses, a frame, releases, two frames.
pub fn click(harness: &mut Harness<'_, Editor>, pos: Pos2) {
    harness.event(Event::PointerMoved(pos));
    harness.event(button(pos, true));
    harness.step();
    harness.event(button(pos, false));
    harness.step();
    harness.step();
}

/// Presses the primary button at `from`, drags to `to` in `steps` frames, and (with `release`) lets
/// go.
pub fn drag(harness: &mut Harness<'_, Editor>, from: Pos2, to: Pos2, steps: u32, release: bool) {
    harness.event(Event::PointerMoved(from));
    harness.step();
    harness.event(button(from, true));
    harness.step();
    for k in 1..=steps {
        harness.event(Event::PointerMoved(
            from + (to - from) * (k as f32 / steps as f32),
        ));
        harness.step();
    }
    if release {
        harness.event(button(to, false));
        harness.step();
        harness.step();
    }
}

/// The window's wgpu renderer (as eframe gives it), or `None` (with a notice) to skip without an
/// adapter, unless FACEFIT_REQUIRE_GPU is set.
pub fn render_state(test: &str) -> Option<egui_wgpu::RenderState> {
    gpu_available_or_skip(test)
        .expect("FACEFIT_REQUIRE_GPU is set")
        .map(|_| {
            create_render_state(
                default_wgpu_setup(),
                egui_wgpu::RendererOptions::PREDICTABLE,
            )
        })
}

/// The editor's GPU context on `render_state`'s device, so its textures are the renderer's.
pub fn gpu_of(render_state: &egui_wgpu::RenderState) -> GpuContext {
    GpuContext {
        adapter: render_state.adapter.clone(),
        device: render_state.device.clone(),
        queue: render_state.queue.clone(),
    }
}

/// The bundled sample fitted (paper mode) in a 1440×900 harness that renders with the editor's own
/// device: the 3D view shown, the scan hidden, wall-clock figures as dashes. `None` (with a notice)
/// without a wgpu adapter, unless FACEFIT_REQUIRE_GPU is set.
pub fn fitted_sample(test: &str) -> Option<Harness<'static, Editor>> {
    let render_state = render_state(test)?;
    let session =
        build_session(&gpu_of(&render_state), &SessionSource::sample()).expect("the sample opens");
    let mut editor = Editor::new(session);
    editor.set_render_state(render_state.clone());
    editor.set_stable_display(true);
    editor.place_sample_truth(0.0);
    editor.run_pipeline(0.0);
    assert!(editor.reached_muscles(), "{:?}", editor.notices());
    editor.wait_for_skin_bake(0.0);
    editor.view3d_mut().scan_style = ScanStyle::Hidden;
    editor.set_tab(Tab::View3d);
    Some(
        Harness::builder()
            .with_size([1440.0, 900.0])
            .renderer(WgpuTestRenderer::from_render_state(render_state))
            .build_ui_state(|ui, editor: &mut Editor| editor.ui(ui), editor),
    )
}

/// Lets the skin's texture bake for the current fit finish, then draws a frame: the view a user sees
/// once the worker is done, whatever the machine's speed.
pub fn settle_bake(harness: &mut Harness<'_, Editor>) {
    harness.state_mut().wait_for_skin_bake(0.0);
    harness.step();
}

/// Steps the UI until `done` holds (a worker's open, render, export or pose), for at most `limit`.
pub fn wait_until(
    harness: &mut Harness<'_, Editor>,
    what: &str,
    limit: std::time::Duration,
    done: impl Fn(&Editor) -> bool,
) {
    let deadline = std::time::Instant::now() + limit;
    while !done(harness.state()) {
        assert!(
            std::time::Instant::now() < deadline,
            "{what} never finished"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
        harness.step();
    }
    harness.run_steps(2);
}

/// Waits for the Animate panel's equilibrium solve on its worker (the UI keeps drawing meanwhile)
/// and returns the posed skin.
pub fn settle_pose(harness: &mut Harness<'_, Editor>) -> std::sync::Arc<Vec<glam::Vec3>> {
    wait_until(
        harness,
        "the pose",
        std::time::Duration::from_secs(120),
        |e| !e.posing(),
    );
    harness.state().posed_skin().expect("posed")
}
