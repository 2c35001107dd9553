//! Opens the editor in a native window (eframe + wgpu), and the `--smoke-test` path: place the
//! landmarks (the sample's true ones, or a `--landmarks` file on any scan), run to the muscles stage,
//! screenshot the whole window, save the PNG and exit; any failure on the way fails the run.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use anyhow::Context as _;

use super::editor::Editor;
use super::loader::{build_session, SessionSource};
use super::session::Session;
use super::state::Level;
use super::view_state::Tab;
use super::viewport_state::{AdaptedStyle, MuscleColors, ScanStyle};
use crate::render::GpuContext;
use crate::render::ViewPreset;

/// How the window is opened.
#[derive(Clone, Debug, Default)]
pub struct EditorOptions {
    /// `--smoke-test OUT.png`: screenshot the window once the pipeline has run, then exit.
    pub smoke_test: Option<PathBuf>,
    /// With `smoke_test`: also screenshot the Landmarks tab (all twelve placed) to this PNG first.
    pub smoke_landmarks: Option<PathBuf>,
    /// With `smoke_test`: also screenshot the part-2 views (muscle overlay, an expression, a tuned
    /// eye, the heatmap) into this folder as `window-*.png` (the docs' screenshots).
    pub smoke_docs: Option<PathBuf>,
    /// When the process started, to log how long the editor took to become ready.
    pub started: Option<std::time::Instant>,
    /// `--project P`: a project to open once the window is up.
    pub project: Option<PathBuf>,
    /// `--landmarks L`: the scan's six, placed once the session is open.
    pub landmarks: Option<PathBuf>,
    /// `--units U`: the scan's unit as stated.
    pub units: Option<String>,
}

/// A screenshot's outcome, set by egui's screenshot callback.
type ShotResult = Arc<Mutex<Option<Result<(), String>>>>;

/// What one smoke-test screenshot shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Shot {
    /// The Landmarks tab, all twelve placed.
    Landmarks,
    /// The adapted face alone, textured, three-quarter (`--smoke-test`'s own picture).
    Adapted,
    /// The muscle overlay over the skull layer, front view.
    Muscles,
    /// The Animate panel with an expression posed, the overlay coloured by activation.
    Expression(&'static str),
    /// The Tune panel with the left eye moved forward (mirrored) and the gizmo on it.
    TuneEye,
    /// The fit heatmap with its legend and histogram.
    Heatmap,
    /// The Cylindrical tab: the local stage in the (u, v) plane of Eq. 17, a vertex hovered.
    Cylindrical,
    /// The muscle points in the paper's Fig. 7 colours, with the legend.
    MusclePointsFig7,
}

impl Shot {
    /// The docs' window screenshots, with their file names.
    const DOCS: [(Shot, &'static str); 6] = [
        (Shot::Muscles, "window-muscle-overlay.png"),
        (
            Shot::Expression("happiness"),
            "window-animate-happiness.png",
        ),
        (Shot::TuneEye, "window-tune-eye.png"),
        (Shot::Heatmap, "window-fit-heatmap.png"),
        (Shot::Cylindrical, "cylindrical-view.png"),
        (Shot::MusclePointsFig7, "muscle-points-fig7.png"),
    ];
}

/// The smoke test's progress through its frames.
#[derive(Debug)]
struct Smoke {
    /// Screenshots still to take and where to save them; the last one is `--smoke-test`'s.
    shots: Vec<(Shot, PathBuf)>,
    frames: u32,
    /// Frames since the current shot's tab was shown (0: not shown yet).
    shown_for: u32,
    requested: bool,
    done: ShotResult,
    /// The landmarks came from a file (placed at start): the sample's truth is not placed.
    landmarks_given: bool,
    /// Why the run cannot go on (the session or the landmarks failed at start).
    failed: Option<String>,
}

/// The eframe application: the editor plus the smoke test's state.
struct EditorApp {
    editor: Editor,
    smoke: Option<Smoke>,
    /// The smoke test's outcome, read after the window closes.
    outcome: ShotResult,
    /// Logged once at the first frame: process start to the first frame drawn.
    started: Option<std::time::Instant>,
}

impl eframe::App for EditorApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.editor.ui(ui);
        if let Some(started) = self.started.take() {
            log::info!(
                "editor ready {:.0} ms after start",
                started.elapsed().as_secs_f64() * 1000.0
            );
        }
        let ctx = ui.ctx().clone();
        if self.smoke.is_some() {
            self.smoke_step(&ctx);
        }
    }
}

impl EditorApp {
    /// One frame of the smoke test: place the sample's landmarks and run, then show each shot's tab
    /// for a few frames and screenshot the window, then close.
    fn smoke_step(&mut self, ctx: &egui::Context) {
        let Some(smoke) = self.smoke.as_mut() else {
            return;
        };
        smoke.frames += 1;
        ctx.request_repaint();
        if let Some(message) = smoke.failed.take() {
            return self.finish(ctx, Err(message));
        }
        // Let the layout settle (first frames size the panels), then place and run.
        if smoke.frames == 3 {
            let time = ctx.input(|i| i.time);
            if !smoke.landmarks_given {
                self.editor.place_sample_truth(time);
            }
            self.editor.run_pipeline(time);
        }
        let finished = smoke.done.lock().unwrap_or_else(|e| e.into_inner()).take();
        match finished {
            Some(Err(message)) => return self.finish(ctx, Err(message)),
            Some(Ok(())) => {
                smoke.shots.remove(0);
                smoke.requested = false;
                smoke.shown_for = 0;
                if smoke.shots.is_empty() {
                    let result = self.pipeline_outcome();
                    return self.finish(ctx, result);
                }
            }
            None => {}
        }
        if smoke.frames < 8
            || smoke.requested
            || self.editor.busy()
            || self.editor.scan_render_busy()
            || self.editor.baking()
        {
            return;
        }
        let Some((shot, out)) = smoke.shots.first().cloned() else {
            return;
        };
        if smoke.shown_for == 0 {
            show_shot(&mut self.editor, shot);
        }
        smoke.shown_for += 1;
        // A posed expression is solved on a worker: wait for it.
        if smoke.shown_for < 4 || self.editor.posing() {
            return;
        }
        smoke.requested = true;
        let done = smoke.done.clone();
        let repaint = ctx.clone();
        ctx.request_screenshot(move |image| {
            *done.lock().unwrap_or_else(|e| e.into_inner()) = Some(save_png(&out, &image));
            repaint.request_repaint();
        });
    }

    /// Whether the pipeline reached the muscles stage, else the newest error (the picture shows why).
    fn pipeline_outcome(&self) -> Result<(), String> {
        if self.editor.reached_muscles() {
            return Ok(());
        }
        Err(self
            .editor
            .notices()
            .iter()
            .rev()
            .find(|n| n.level == Level::Error)
            .map_or_else(
                || "the pipeline did not reach the muscles stage".to_owned(),
                |n| n.text.clone(),
            ))
    }

    /// Records the smoke test's outcome and closes the window, discarding the smoke test's own edits
    /// (the close warning would otherwise hold the window open on them).
    fn finish(&mut self, ctx: &egui::Context, result: Result<(), String>) {
        self.smoke = None;
        *self.outcome.lock().unwrap_or_else(|e| e.into_inner()) = Some(result);
        self.editor.close_now(ctx);
    }
}

/// Sets the editor up to show `shot`: every toggle a shot uses is set, so shots do not depend on
/// their order.
fn show_shot(editor: &mut Editor, shot: Shot) {
    use super::state::SidePanel;
    let tab = match shot {
        Shot::Landmarks => Tab::Landmarks,
        Shot::Cylindrical => Tab::Cylindrical,
        _ => Tab::View3d,
    };
    editor.set_tab(tab);
    let (side, style, muscles, skull, preset) = match shot {
        Shot::Landmarks | Shot::Adapted => (
            SidePanel::Pipeline,
            AdaptedStyle::Textured,
            false,
            false,
            ViewPreset::ThreeQuarter,
        ),
        Shot::Muscles => (
            SidePanel::Pipeline,
            AdaptedStyle::Shaded,
            true,
            true,
            ViewPreset::Front,
        ),
        Shot::MusclePointsFig7 => (
            SidePanel::Pipeline,
            AdaptedStyle::Shaded,
            true,
            false,
            ViewPreset::ThreeQuarter,
        ),
        Shot::Cylindrical => (
            SidePanel::Pipeline,
            AdaptedStyle::Shaded,
            false,
            false,
            ViewPreset::Front,
        ),
        Shot::Expression(_) => (
            SidePanel::Animate,
            AdaptedStyle::Textured,
            true,
            false,
            ViewPreset::ThreeQuarter,
        ),
        Shot::TuneEye => (
            SidePanel::Tune,
            AdaptedStyle::Shaded,
            false,
            false,
            ViewPreset::ThreeQuarter,
        ),
        Shot::Heatmap => (
            SidePanel::Pipeline,
            AdaptedStyle::Heatmap,
            false,
            false,
            ViewPreset::Front,
        ),
    };
    editor.set_side_panel(side);
    let view = editor.view3d_mut();
    view.scan_style = ScanStyle::Hidden;
    view.adapted_style = style;
    view.show_muscles = muscles;
    view.show_skull = skull;
    view.preset = Some(preset);
    // Fig. 7 alone: its green is the key points' too.
    let fig7 = shot == Shot::MusclePointsFig7;
    view.muscle_colors = if fig7 {
        MuscleColors::Fig7
    } else {
        MuscleColors::Activation
    };
    view.show_landmarks = !fig7;
    view.show_key_points = !fig7;
    match shot {
        Shot::Expression(name) => {
            // A short script on the timeline (neutral, the expression, surprise), the playhead on
            // the expression's key: the face shows it, the track shows the keys.
            for (time, key) in [(0.0, "neutral"), (2.0, "surprise"), (1.0, name)] {
                editor.apply_expression(key);
                editor.scrub_to(time);
                editor.key_sliders();
            }
        }
        Shot::TuneEye => {
            editor.view.tune_panel.part = crate::model::tune::Part::LeftEye;
            let mut tuning = *editor.tuning();
            tuning.left_eye.translate_mm = [0.0, 0.0, 2.0];
            tuning.right_eye = tuning.left_eye.mirrored();
            editor.set_tuning(tuning);
        }
        _ => {}
    }
}

/// Writes an egui screenshot as PNG.
fn save_png(path: &std::path::Path, image: &egui::ColorImage) -> Result<(), String> {
    let [w, h] = image.size;
    let bytes: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
    let rgba = image::RgbaImage::from_raw(w as u32, h as u32, bytes)
        .ok_or_else(|| format!("{}: the screenshot has the wrong size", path.display()))?;
    let mut png = Vec::new();
    rgba.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| format!("{}: cannot encode PNG: {e}", path.display()))?;
    crate::io::atomic::write_atomic_bytes(path, &png).map_err(|e| e.to_string())
}

/// Opens the editor window on what `source` names and returns when it is closed. The session is built
/// with the window's own GPU device (the generic's landmark image is rendered on it); a failure opens
/// an empty editor with the error as a notice.
pub fn run(source: SessionSource, options: EditorOptions) -> anyhow::Result<()> {
    let outcome = Arc::new(Mutex::new(None));
    let smoke = options.smoke_test.clone().map(|out| Smoke {
        shots: options
            .smoke_landmarks
            .clone()
            .map(|p| (Shot::Landmarks, p))
            .into_iter()
            .chain(options.smoke_docs.iter().flat_map(|dir| {
                Shot::DOCS
                    .iter()
                    .map(|(shot, name)| (*shot, dir.join(name)))
            }))
            .chain([(Shot::Adapted, out)])
            .collect(),
        frames: 0,
        shown_for: 0,
        requested: false,
        done: Arc::new(Mutex::new(None)),
        landmarks_given: options.landmarks.is_some(),
        failed: None,
    });
    let native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("facefit")
            .with_inner_size([1440.0, 900.0])
            .with_min_inner_size([960.0, 600.0]),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    let app_outcome = outcome.clone();
    let started = options.started;
    let project = options.project.clone();
    let landmarks = options.landmarks.clone();
    let units = options.units.clone();
    let mut smoke = smoke;
    eframe::run_native(
        "facefit",
        native,
        Box::new(move |cc| {
            let session = match cc.wgpu_render_state.as_ref() {
                Some(state) => build_session(
                    &GpuContext {
                        adapter: state.adapter.clone(),
                        device: state.device.clone(),
                        queue: state.queue.clone(),
                    },
                    &source,
                ),
                None => Err("the window has no wgpu renderer".to_owned()),
            };
            let mut failed = None;
            let mut editor = match session {
                Ok(session) => Editor::new(session),
                Err(message) => {
                    let mut editor = Editor::new(Session::default());
                    editor.report_error(message.clone());
                    failed = Some(message);
                    editor
                }
            };
            if let Some(state) = cc.wgpu_render_state.clone() {
                editor.set_render_state(state);
            }
            // The smoke test is a scripted run and leaves the user's list alone.
            if smoke.is_none() {
                editor.persist_recent_in(&super::project_state::default_data_dir());
            }
            if failed.is_none() {
                failed = editor.apply_start_options(units.as_deref(), landmarks.as_deref());
            }
            if let Some(smoke) = smoke.as_mut() {
                smoke.failed = failed;
            }
            // The smoke test is a scripted run: no project, no recovery offer.
            if smoke.is_none() {
                if let Some(path) = &project {
                    editor.open_project(path, 0.0);
                }
                editor.check_recovery(project.as_deref());
            }
            Ok(Box::new(EditorApp {
                editor,
                smoke,
                outcome: app_outcome,
                started,
            }))
        }),
    )
    .map_err(|e| anyhow::anyhow!("cannot open the editor window: {e}"))?;
    if let Some(out) = options.smoke_test {
        let result = outcome.lock().unwrap_or_else(|e| e.into_inner()).take();
        match result {
            Some(Ok(())) => log::info!("smoke test: saved {}", out.display()),
            Some(Err(message)) => anyhow::bail!("smoke test failed: {message}"),
            None => anyhow::bail!(
                "smoke test failed: the window closed before the screenshot was saved"
            ),
        }
        let _ = std::fs::metadata(&out)
            .with_context(|| format!("{}: screenshot missing", out.display()))?;
    }
    Ok(())
}
