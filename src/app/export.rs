//! File > Export and File > Save screenshot.
//!
//! Export writes the adapted model on a worker thread, with the status bar showing what it is doing:
//! - the model folder of DESIGN §4 (OBJ + MTL + the scan's texture + rig.json + report.json) through
//!   `adapt::report::write_adapted_folder`, the code `facefit adapt` writes its output with;
//! - a glTF binary with the expressions baked as morph targets through `sim::gltf_export::export_glb`,
//!   what `facefit export` uses (seconds: one equilibrium solve per expression).
//!
//! The screenshot renders the 3D view's scene with its camera offscreen at the view's size or twice
//! it, and writes a PNG (atomically, like every file facefit writes).

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use super::editor::Editor;
use super::export_job::{ExportJob, ExportKind};
use super::state::{Level, NoticeSource, StageMark};
use crate::adapt::bake::DEFAULT_TEXTURE_SIZE;
use crate::adapt::report::{adapted_albedo, build_report, model_with_units, write_adapted_folder};
use crate::geom::bvh::MeshBvh;
use crate::sim::gltf_export::{export_glb, png_image};

impl Editor {
    /// Starts exporting the adapted model to `path` on a worker. Refused (with the reason) without a
    /// current result, or while another export runs.
    pub fn start_export(&mut self, kind: ExportKind, path: &Path) -> Result<(), String> {
        if let Some(job) = &self.jobs.export {
            return Err(format!(
                "still exporting {}; wait for it to finish",
                job.path.display()
            ));
        }
        let adapted = self
            .doc
            .output
            .as_ref()
            .and_then(|o| o.adapted.clone())
            .ok_or("nothing to export yet: place the twelve landmarks and run the pipeline")?;
        // The eyes and teeth as the Tune panel left them: the model the 3D view shows.
        self.doc.refresh_tuned();
        let tuned = if self.doc.tuning.is_identity() {
            None
        } else {
            self.adapted_model()
        };
        if !matches!(self.doc.marks[3], StageMark::Done { .. }) {
            return Err(
                "the fit is out of date with the landmarks: press Run in the Pipeline panel before \
                 exporting"
                    .into(),
            );
        }
        let meshes = self
            .doc
            .session
            .meshes
            .clone()
            .ok_or("the session has no meshes to export")?;
        let method = self.doc.method;
        let units = self.doc.units.clone();
        let path = match kind {
            ExportKind::Folder => path.to_path_buf(),
            ExportKind::Glb(_) if path.extension().is_none() => path.with_extension("glb"),
            ExportKind::Glb(_) => path.to_path_buf(),
        };
        if matches!(kind, ExportKind::Glb(_)) && path.is_dir() {
            return Err(format!(
                "{} is a folder; the glTF export writes one file (e.g. face.glb)",
                path.display()
            ));
        }
        if kind == ExportKind::Folder && path.is_file() {
            return Err(format!(
                "{} is a file; the model export writes a folder",
                path.display()
            ));
        }
        // Never over the scan or its texture, nor over a folder of someone else's files; an
        // earlier export the user picked again in the save dialog is replaced.
        {
            use crate::io::guard::{check_output_file, check_output_folder, Input, OutputKind};
            let mut inputs = Vec::new();
            if let Some(super::session::ScanOrigin::File { path, texture }) =
                &self.doc.session.scan_origin
            {
                inputs.push(Input::new("the scan", path));
                if let Some(texture) = texture {
                    inputs.push(Input::new("the scan's texture", texture));
                }
            }
            if let Some(generic) = &self.doc.session.generic_dir {
                inputs.push(Input::new("the generic model", generic));
            }
            match kind {
                ExportKind::Folder => {
                    check_output_folder(&path, OutputKind::Adapted, &inputs, true)
                }
                ExportKind::Glb(_) => check_output_file(&path, &inputs),
            }?;
        }
        let done = Arc::new(AtomicUsize::new(0));
        let total = Arc::new(AtomicUsize::new(0));
        let (worker_done, worker_total) = (done.clone(), total.clone());
        let out = path.clone();
        let handle = std::thread::spawn(move || -> Result<(String, Vec<String>), String> {
            let fail = |e: anyhow::Error| format!("cannot export to {}: {e:#}", out.display());
            let adapted = match tuned {
                None => adapted,
                Some(model) => {
                    let mut with_tuning = (*adapted).clone();
                    with_tuning.model = (*model).clone();
                    Arc::new(with_tuning)
                }
            };
            let bvh = MeshBvh::from_mesh(&meshes.scan);
            let mut report = build_report(&adapted, method, &bvh, units.as_deref());
            // The scan's colour baked into the generic's UV layout, as `facefit adapt` writes it.
            let albedo = adapted_albedo(
                &adapted,
                &mut report,
                &meshes.scan,
                &bvh,
                meshes.scan_texture.as_deref(),
                &meshes.generic,
                DEFAULT_TEXTURE_SIZE,
                &crate::adapt::Control::none(),
            )
            .map_err(fail)?;
            match kind {
                ExportKind::Folder => {
                    let written =
                        write_adapted_folder(&out, &adapted, &report, &albedo).map_err(fail)?;
                    let text = format!("exported {} files to {}", written.len(), out.display());
                    Ok((text, report.warnings))
                }
                ExportKind::Glb(shapes) => {
                    let model = model_with_units(&adapted, &report);
                    let rgba = image::DynamicImage::ImageRgb8(albedo).to_rgba8();
                    let image = Some(png_image(&rgba).map_err(fail)?);
                    let on_shape = |count: usize| {
                        worker_total.store(count, Ordering::Relaxed);
                        worker_done.fetch_add(1, Ordering::Relaxed);
                    };
                    let summary =
                        export_glb(&out, &model, shapes, image, None, &on_shape).map_err(fail)?;
                    let mut text = format!(
                        "exported {}: {} morph targets",
                        out.display(),
                        summary.targets
                    );
                    let mut warnings = report.warnings;
                    if !summary.unconverged.is_empty() {
                        text.push_str(&format!(
                            " ({} did not fully converge)",
                            summary.unconverged.join(", ")
                        ));
                        warnings.push(format!(
                            "morph targets that did not fully converge: {}",
                            summary.unconverged.join(", ")
                        ));
                    }
                    Ok((text, warnings))
                }
            }
        });
        log::info!("exporting {}", path.display());
        self.jobs.export = Some(ExportJob {
            kind,
            path,
            done,
            total,
            handle,
        });
        Ok(())
    }

    /// The export in flight, if any.
    pub fn exporting(&self) -> Option<&Path> {
        self.jobs.export.as_ref().map(|j| j.path.as_path())
    }

    /// Applies a finished export; called every frame.
    pub(super) fn poll_export(&mut self, time: f64) {
        if !self
            .jobs
            .export
            .as_ref()
            .is_some_and(|j| j.handle.is_finished())
        {
            return;
        }
        let Some(job) = self.jobs.export.take() else {
            return;
        };
        // The report's warnings first: the status bar shows the newest line, what was written.
        let items: Vec<_> = match job.handle.join() {
            Ok(Ok((text, warnings))) => warnings
                .into_iter()
                .map(|w| (Level::Warning, w, None))
                .chain([(Level::Info, text, None)])
                .collect(),
            Ok(Err(message)) => vec![(Level::Error, message, None)],
            Err(_) => {
                let text = format!("{}: the export crashed", job.path.display());
                vec![(Level::Error, text, None)]
            }
        };
        self.set_notices(NoticeSource::Export, items, time);
    }

    /// Renders the 3D view as it was last shown, at its size times `scale`, to the PNG `path`.
    /// Returns the image's size.
    pub fn save_screenshot(
        &mut self,
        path: &Path,
        scale: u32,
        time: f64,
    ) -> Result<(u32, u32), String> {
        let path = if path.extension().is_none() {
            path.with_extension("png")
        } else {
            path.to_path_buf()
        };
        let gpu = self
            .gpu_context()
            .ok_or("a screenshot needs the window's GPU renderer")?;
        let (Some((w, h)), Some(camera)) = (self.view.view3d.last_size, self.view.view3d.camera)
        else {
            return Err("show the 3D view (F1) before saving a screenshot of it".into());
        };
        let size = (w * scale.max(1), h * scale.max(1));
        let scene = crate::app::viewport::build_scene(&self.doc, &self.jobs, &mut self.view);
        let image = crate::render::offscreen::render_to_image(&gpu, &scene, &camera, size)
            .map_err(|e| format!("{}: cannot render the screenshot: {e}", path.display()))?;
        let mut png = Vec::new();
        image
            .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
            .map_err(|e| format!("{}: cannot encode PNG: {e}", path.display()))?;
        crate::io::atomic::write_atomic_bytes(&path, &png)
            .map_err(|e| format!("{}: cannot write: {e}", path.display()))?;
        self.notify(
            Level::Info,
            format!("saved {} ({} x {})", path.display(), size.0, size.1),
            None,
            time,
        );
        Ok(size)
    }
}
