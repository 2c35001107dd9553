//! Opens the editor in a native window (eframe + wgpu), and the `--smoke-test` path: run the sample to
//! the muscles stage, screenshot the whole window, save the PNG and exit.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use anyhow::Context as _;

use super::editor::{Editor, Tab};
use super::session::Session;
use super::state::Level;

/// How the window is opened.
#[derive(Clone, Debug, Default)]
pub struct EditorOptions {
    /// `--smoke-test OUT.png`: screenshot the window once the pipeline has run, then exit.
    pub smoke_test: Option<PathBuf>,
}

/// The smoke test's progress through its frames.
#[derive(Debug)]
struct Smoke {
    out: PathBuf,
    frames: u32,
    requested: bool,
    /// Set by the screenshot callback: the save's outcome.
    done: Arc<Mutex<Option<Result<(), String>>>>,
}

/// The eframe application: the editor plus the smoke test's state.
struct EditorApp {
    editor: Editor,
    smoke: Option<Smoke>,
    /// The smoke test's outcome, read after the window closes.
    outcome: Arc<Mutex<Option<Result<(), String>>>>,
}

impl eframe::App for EditorApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.editor.ui(ui);
        let ctx = ui.ctx().clone();
        let Some(smoke) = self.smoke.as_mut() else {
            return;
        };
        smoke.frames += 1;
        ctx.request_repaint();
        // Let the layout settle (first frames size the panels), then run and wait for the result.
        if smoke.frames == 3 {
            let time = ctx.input(|i| i.time);
            self.editor.run_pipeline(time);
        }
        // Screenshot once the pipeline has finished (or has failed: the picture shows why), then
        // report whether it reached the muscles stage.
        if smoke.frames >= 8 && !smoke.requested && !self.editor.busy() {
            smoke.requested = true;
            let reached = self.editor.reached_muscles();
            let failure = (!reached).then(|| {
                self.editor
                    .notices()
                    .iter()
                    .rev()
                    .find(|n| n.level == Level::Error)
                    .map_or_else(
                        || "the pipeline did not reach the muscles stage".to_owned(),
                        |n| n.text.clone(),
                    )
            });
            let out = smoke.out.clone();
            let done = smoke.done.clone();
            let repaint = ctx.clone();
            ctx.request_screenshot(move |image| {
                let result = save_png(&out, &image).and_then(|()| failure.map_or(Ok(()), Err));
                *done.lock().unwrap_or_else(|e| e.into_inner()) = Some(result);
                repaint.request_repaint();
            });
        }
        let finished = smoke.done.lock().unwrap_or_else(|e| e.into_inner()).take();
        if let Some(result) = finished {
            *self.outcome.lock().unwrap_or_else(|e| e.into_inner()) = Some(result);
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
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

/// Opens the editor window on `session` and returns when it is closed.
pub fn run(session: Session, options: EditorOptions) -> anyhow::Result<()> {
    let mut editor = Editor::new(session);
    if options.smoke_test.is_some() {
        editor.set_tab(Tab::Landmarks);
    }
    let outcome = Arc::new(Mutex::new(None));
    let smoke = options.smoke_test.clone().map(|out| Smoke {
        out,
        frames: 0,
        requested: false,
        done: Arc::new(Mutex::new(None)),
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
    eframe::run_native(
        "facefit",
        native,
        Box::new(move |_cc| {
            Ok(Box::new(EditorApp {
                editor,
                smoke,
                outcome: app_outcome,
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
