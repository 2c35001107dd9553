//! The scan's colour baked onto the adapted skin for the 3D view, on a worker.
//!
//! Every new fit result (a live paper-mode rerun, a refined run) is baked into the generic's UV layout
//! by `adapt::report::adapted_albedo`, the code `facefit adapt` and File > Export use. A bake starts
//! once a result has stood for `SETTLE` (a landmark drag makes dozens a second), cancels the one in
//! flight for an older result, and runs beside the UI so the fit stays live; meanwhile the 3D view keeps
//! the newest finished bake, which shares the UV layout and is close to the new one.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::editor::Editor;
use super::session::SessionMeshes;
use super::state::Level;
use crate::adapt::bake::DEFAULT_TEXTURE_SIZE;
use crate::adapt::fidelity::TextureFidelity;
use crate::adapt::report::{adapted_albedo, build_report};
use crate::adapt::{Adapted, Control, Method};
use crate::geom::bvh::MeshBvh;

/// How long a fit result must stand before it is baked.
const SETTLE: Duration = Duration::from_millis(250);

/// A finished bake.
#[derive(Clone)]
pub struct SkinTexture {
    /// The fit result it was baked for.
    pub adapted: Arc<Adapted>,
    /// The albedo in the generic's UV layout.
    pub image: Arc<image::RgbaImage>,
    /// Its texture fidelity against the scan, where the scan has colour.
    pub fidelity: Option<TextureFidelity>,
    /// Wall time of the bake, milliseconds.
    pub ms: f64,
}

struct Job {
    adapted: Arc<Adapted>,
    cancel: Arc<AtomicBool>,
    handle: JoinHandle<Result<SkinTexture, String>>,
}

/// The editor's bake: the newest finished one, the one in flight, and the cancelled ones stopping.
#[derive(Default)]
pub struct SkinBake {
    shown: Option<SkinTexture>,
    job: Option<Job>,
    stopping: Vec<JoinHandle<Result<SkinTexture, String>>>,
    /// The result waiting to settle, and when it will have.
    waiting: Option<(Arc<Adapted>, Instant)>,
    /// The result whose bake failed (not retried).
    failed: Option<Arc<Adapted>>,
}

impl SkinBake {
    /// The newest finished bake.
    pub fn shown(&self) -> Option<&SkinTexture> {
        self.shown.as_ref()
    }

    /// True while a bake runs or waits to start.
    pub fn busy(&self) -> bool {
        self.job.is_some() || self.waiting.is_some()
    }

    /// Forgets every bake (a new session: the UV layout may differ).
    pub fn clear(&mut self) {
        self.cancel();
        self.shown = None;
        self.failed = None;
    }

    fn cancel(&mut self) {
        self.waiting = None;
        if let Some(job) = self.job.take() {
            job.cancel.store(true, Ordering::Relaxed);
            self.stopping.push(job.handle);
        }
    }

    fn is_for(&self, adapted: &Arc<Adapted>) -> bool {
        let same = |a: &Arc<Adapted>| Arc::ptr_eq(a, adapted);
        self.shown.as_ref().is_some_and(|s| same(&s.adapted))
            || self.job.as_ref().is_some_and(|j| same(&j.adapted))
            || self.failed.as_ref().is_some_and(same)
    }
}

impl Editor {
    /// Starts, finishes and cancels bakes for the current fit result; called every frame (`ctx`
    /// is repainted when a bake finishes or a result has settled).
    pub(super) fn poll_skin_bake(&mut self, ctx: Option<&egui::Context>, time: f64) {
        self.skin_bake.stopping.retain(|h| !h.is_finished());
        if let Some(job) = self.skin_bake.job.take_if(|job| job.handle.is_finished()) {
            match job.handle.join() {
                Ok(Ok(baked)) => {
                    log::info!(
                        "baked the scan's colour onto the skin in {:.0} ms",
                        baked.ms
                    );
                    self.skin_bake.shown = Some(baked);
                }
                Ok(Err(message)) => {
                    self.skin_bake.failed = Some(job.adapted);
                    self.notify(Level::Error, message, None, time);
                }
                Err(_) => {
                    self.skin_bake.failed = Some(job.adapted);
                    self.notify(Level::Error, "the texture bake crashed".into(), None, time);
                }
            }
        }
        let (Some(adapted), Some(meshes)) = (
            self.output.as_ref().and_then(|o| o.adapted.clone()),
            self.session.meshes.clone(),
        ) else {
            self.skin_bake.clear();
            return;
        };
        // A scan without colour shows the generic's albedo; there is nothing to bake.
        if meshes.scan_texture.is_none() && meshes.scan.colors.is_none() {
            self.skin_bake.clear();
            return;
        }
        if self.skin_bake.is_for(&adapted) {
            return;
        }
        let settled_at = match &self.skin_bake.waiting {
            Some((waiting, at)) if Arc::ptr_eq(waiting, &adapted) => *at,
            _ => {
                let at = Instant::now() + SETTLE;
                self.skin_bake.waiting = Some((adapted.clone(), at));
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
        self.skin_bake.cancel();
        let method = self.method.method();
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
        self.skin_bake.job = Some(Job {
            adapted,
            cancel,
            handle,
        });
    }

    /// True while the skin's texture is being baked (or waits for the fit to settle).
    pub fn baking(&self) -> bool {
        self.skin_bake.busy()
    }

    /// Bakes the current fit result now, without waiting for it to settle, and blocks until the
    /// bake is shown (headless runs and tests, which need the frame a user would see once it is done).
    pub fn wait_for_skin_bake(&mut self, time: f64) {
        loop {
            if let Some((_, settled_at)) = &mut self.skin_bake.waiting {
                *settled_at = Instant::now();
            }
            self.poll_skin_bake(None, time);
            match &self.skin_bake.job {
                Some(job) => {
                    while !job.handle.is_finished() {
                        std::thread::sleep(Duration::from_millis(5));
                    }
                }
                None if !self.skin_bake.busy() => return,
                None => {}
            }
        }
    }
}

/// Bakes `adapted`'s albedo on this thread.
fn bake(
    adapted: &Arc<Adapted>,
    meshes: &SessionMeshes,
    bvh: &MeshBvh,
    method: Method,
    cancel: &AtomicBool,
) -> Result<SkinTexture, String> {
    let started = Instant::now();
    let mut report = build_report(adapted, method, bvh, None);
    let progress = |_| {};
    let image = adapted_albedo(
        adapted,
        &mut report,
        &meshes.scan,
        bvh,
        meshes.scan_texture.as_deref(),
        &meshes.generic,
        DEFAULT_TEXTURE_SIZE,
        &Control::new(cancel, &progress),
    )
    .map_err(|e| format!("cannot bake the scan's colour onto the skin: {e:#}"))?;
    Ok(SkinTexture {
        adapted: adapted.clone(),
        image: Arc::new(image::DynamicImage::ImageRgb8(image).to_rgba8()),
        fidelity: report.texture_fidelity,
        ms: started.elapsed().as_secs_f64() * 1e3,
    })
}
