//! Runs the pipeline: inline for live paper-mode reruns (fast enough for a frame), or on a worker thread
//! with progress and Cancel for refined mode, so the UI never freezes.

use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;

use glam::Vec3;

use super::session::{Pipeline, PipelineOutput};
use super::state::MethodChoice;

/// A pipeline run in flight on a worker thread.
struct Job {
    handle: JoinHandle<Result<PipelineOutput, String>>,
    progress: Arc<AtomicU32>,
    cancel: Arc<AtomicBool>,
}

/// Owns at most one background run.
#[derive(Default)]
pub struct Runner {
    job: Option<Job>,
}

impl Runner {
    /// Runs the pipeline on this thread (live paper mode).
    pub fn run_inline(
        pipeline: &dyn Pipeline,
        method: MethodChoice,
        generic: [Vec3; 6],
        scan: [Vec3; 6],
    ) -> Result<PipelineOutput, String> {
        let cancel = AtomicBool::new(false);
        pipeline.run(method, generic, scan, &|_| {}, &cancel)
    }

    /// Starts a background run, cancelling (and detaching) any run in flight.
    pub fn start(
        &mut self,
        pipeline: Arc<dyn Pipeline>,
        method: MethodChoice,
        generic: [Vec3; 6],
        scan: [Vec3; 6],
    ) {
        self.cancel();
        let progress = Arc::new(AtomicU32::new(0));
        let cancel = Arc::new(AtomicBool::new(false));
        let (p, c) = (progress.clone(), cancel.clone());
        let handle = std::thread::spawn(move || {
            let report = |f: f32| p.store(f.clamp(0.0, 1.0).to_bits(), Ordering::Relaxed);
            pipeline.run(method, generic, scan, &report, &c)
        });
        self.job = Some(Job {
            handle,
            progress,
            cancel,
        });
    }

    /// True while a background run is in flight.
    pub fn busy(&self) -> bool {
        self.job.is_some()
    }

    /// Progress of the background run, 0..1.
    pub fn progress(&self) -> f32 {
        self.job
            .as_ref()
            .map_or(0.0, |j| f32::from_bits(j.progress.load(Ordering::Relaxed)))
    }

    /// Asks the background run to stop; its result is dropped.
    pub fn cancel(&mut self) {
        if let Some(job) = self.job.take() {
            job.cancel.store(true, Ordering::Relaxed);
        }
    }

    /// The background run's result once it has finished.
    pub fn poll(&mut self) -> Option<Result<PipelineOutput, String>> {
        if !self.job.as_ref()?.handle.is_finished() {
            return None;
        }
        let job = self.job.take()?;
        Some(
            job.handle
                .join()
                .unwrap_or_else(|_| Err("the pipeline worker crashed".to_owned())),
        )
    }
}
