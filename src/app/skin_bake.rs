//! The scan's colour baked onto the adapted skin for the 3D view, on a worker.
//!
//! Every new fit result (a live paper-mode rerun, a refined run) is baked into the generic's UV layout
//! by `adapt::report::adapted_albedo`, the code `facefit adapt` and File > Export use. A bake starts
//! once a result has stood for `SETTLE` (a landmark drag makes dozens a second), cancels the one in
//! flight for an older result, and runs beside the UI so the fit stays live; meanwhile the 3D view keeps
//! the newest finished bake, which shares the UV layout and is close to the new one.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::{Duration, Instant};

use super::editor::Editor;
use super::skin_bake_job::{bake, Job, SETTLE};
use super::state::Level;

impl Editor {
    /// Starts, finishes and cancels bakes for the current fit result; called every frame (`ctx`
    /// is repainted when a bake finishes or a result has settled).
    pub(super) fn poll_skin_bake(&mut self, ctx: Option<&egui::Context>, time: f64) {
        self.jobs.skin_bake.stopping.retain(|h| !h.is_finished());
        if let Some(job) = self
            .jobs
            .skin_bake
            .job
            .take_if(|job| job.handle.is_finished())
        {
            match job.handle.join() {
                Ok(Ok(baked)) => {
                    log::info!(
                        "baked the scan's colour onto the skin in {:.0} ms",
                        baked.ms
                    );
                    self.jobs.skin_bake.shown = Some(baked);
                }
                Ok(Err(message)) => {
                    self.jobs.skin_bake.failed = Some(job.adapted);
                    self.notify(Level::Error, message, None, time);
                }
                Err(_) => {
                    self.jobs.skin_bake.failed = Some(job.adapted);
                    self.notify(Level::Error, "the texture bake crashed".into(), None, time);
                }
            }
        }
        let (Some(adapted), Some(meshes)) = (
            self.doc.output.as_ref().and_then(|o| o.adapted.clone()),
            self.doc.session.meshes.clone(),
        ) else {
            self.jobs.skin_bake.clear();
            return;
        };
        // A scan without colour shows the generic's albedo; there is nothing to bake.
        if meshes.scan_texture.is_none() && meshes.scan.colors.is_none() {
            self.jobs.skin_bake.clear();
            return;
        }
        if self.jobs.skin_bake.is_for(&adapted) {
            return;
        }
        let settled_at = match &self.jobs.skin_bake.waiting {
            Some((waiting, at)) if Arc::ptr_eq(waiting, &adapted) => *at,
            _ => {
                let at = Instant::now() + SETTLE;
                self.jobs.skin_bake.waiting = Some((adapted.clone(), at));
                at
            }
        };
        let left = settled_at.saturating_duration_since(Instant::now());
        if !left.is_zero() {
            if let Some(ctx) = ctx {
                ctx.request_repaint_after(left);
            }
            return;
        }
        self.jobs.skin_bake.cancel();
        let method = self.doc.method;
        // The session's cached scan BVH, not a new one per bake.
        let Some(bvh) = self.scan_bvh() else {
            return;
        };
        let cancel = Arc::new(AtomicBool::new(false));
        let handle = {
            let (adapted, cancel) = (adapted.clone(), cancel.clone());
            let repaint = ctx.cloned();
            std::thread::spawn(move || {
                let baked = bake(&adapted, &meshes, &bvh, method, &cancel);
                if let Some(ctx) = repaint {
                    ctx.request_repaint();
                }
                baked
            })
        };
        self.jobs.skin_bake.job = Some(Job {
            adapted,
            cancel,
            handle,
        });
    }

    /// True while the skin's texture is being baked (or waits for the fit to settle).
    pub fn baking(&self) -> bool {
        self.jobs.skin_bake.busy()
    }

    /// Bakes the current fit result now, without waiting for it to settle, and blocks until the
    /// bake is shown (headless runs and tests, which need the frame a user would see once it is done).
    pub fn wait_for_skin_bake(&mut self, time: f64) {
        loop {
            if let Some((_, settled_at)) = &mut self.jobs.skin_bake.waiting {
                *settled_at = Instant::now();
            }
            self.poll_skin_bake(None, time);
            match &self.jobs.skin_bake.job {
                Some(job) => {
                    while !job.handle.is_finished() {
                        std::thread::sleep(Duration::from_millis(5));
                    }
                }
                None if !self.jobs.skin_bake.busy() => return,
                None => {}
            }
        }
    }
}
