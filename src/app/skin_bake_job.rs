//! The scan's colour baked onto the adapted skin on a worker, once per fit: the job, and the texture it
//! made for the 3D view.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::session::SessionMeshes;
use crate::adapt::bake::DEFAULT_TEXTURE_SIZE;
use crate::adapt::fidelity::TextureFidelity;
use crate::adapt::report::{adapted_albedo, build_report};
use crate::adapt::{Adapted, Control, Method};
use crate::geom::bvh::MeshBvh;

/// How long a fit result must stand before it is baked.
pub(super) const SETTLE: Duration = Duration::from_millis(250);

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

pub(super) struct Job {
    pub(super) adapted: Arc<Adapted>,
    pub(super) cancel: Arc<AtomicBool>,
    pub(super) handle: JoinHandle<Result<SkinTexture, String>>,
}

/// The editor's bake: the newest finished one, the one in flight, and the cancelled ones stopping.
#[derive(Default)]
pub struct SkinBake {
    pub(super) shown: Option<SkinTexture>,
    pub(super) job: Option<Job>,
    pub(super) stopping: Vec<JoinHandle<Result<SkinTexture, String>>>,
    /// The result waiting to settle, and when it will have.
    pub(super) waiting: Option<(Arc<Adapted>, Instant)>,
    /// The result whose bake failed (not retried).
    pub(super) failed: Option<Arc<Adapted>>,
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

    pub(super) fn cancel(&mut self) {
        self.waiting = None;
        if let Some(job) = self.job.take() {
            job.cancel.store(true, Ordering::Relaxed);
            self.stopping.push(job.handle);
        }
    }

    pub(super) fn is_for(&self, adapted: &Arc<Adapted>) -> bool {
        let same = |a: &Arc<Adapted>| Arc::ptr_eq(a, adapted);
        self.shown.as_ref().is_some_and(|s| same(&s.adapted))
            || self.job.as_ref().is_some_and(|j| same(&j.adapted))
            || self.failed.as_ref().is_some_and(same)
    }
}

/// Bakes `adapted`'s albedo on this thread.
pub(super) fn bake(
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
