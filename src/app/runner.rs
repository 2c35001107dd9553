//! Runs the pipeline: inline for live paper-mode reruns (fast enough for a frame), or on a worker thread
//! with progress and Cancel for refined mode, so the UI never freezes. Cancel sets the run's flag (the
//! pipeline stops at its next check, between stages or refinement iterations) and drops its result; the
//! stopping thread is kept until it has ended.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use super::session::{Fit, Pipeline, PipelineOutput};
use crate::adapt::landmarks::Located;
use crate::adapt::{AdaptError, Progress};

/// A pipeline run in flight on a worker thread.
struct Job {
    fit: Fit,
    handle: JoinHandle<Result<PipelineOutput, AdaptError>>,
    progress: Arc<Mutex<Progress>>,
    cancel: Arc<AtomicBool>,
}

/// Owns at most one background run, and the cancelled ones still stopping.
#[derive(Default)]
pub struct Runner {
    job: Option<Job>,
    stopping: Vec<JoinHandle<Result<PipelineOutput, AdaptError>>>,
}

impl Runner {
    /// Runs the pipeline on this thread (live paper mode).
    pub fn run_inline(
        pipeline: &dyn Pipeline,
        fit: Fit,
        generic: [Located; 6],
        scan: [Located; 6],
    ) -> Result<PipelineOutput, AdaptError> {
        let cancel = AtomicBool::new(false);
        pipeline.run(fit, generic, scan, &|_| {}, &cancel)
    }

    /// Starts a background run, cancelling any run in flight.
    pub fn start(
        &mut self,
        pipeline: Arc<dyn Pipeline>,
        fit: Fit,
        generic: [Located; 6],
        scan: [Located; 6],
    ) {
        self.cancel();
        let progress = Arc::new(Mutex::new(Progress {
            fraction: 0.0,
            stage: "starting",
        }));
        let cancel = Arc::new(AtomicBool::new(false));
        let (p, c) = (progress.clone(), cancel.clone());
        let handle = std::thread::spawn(move || {
            let report = |now: Progress| *p.lock().unwrap_or_else(|e| e.into_inner()) = now;
            pipeline.run(fit, generic, scan, &report, &c)
        });
        self.job = Some(Job {
            fit,
            handle,
            progress,
            cancel,
        });
    }

    /// True while a background run is in flight.
    pub fn busy(&self) -> bool {
        self.job.is_some()
    }

    /// The fit of the background run in flight.
    pub fn running(&self) -> Option<Fit> {
        self.job.as_ref().map(|j| j.fit)
    }

    /// How many cancelled runs have not stopped yet.
    pub fn stopping(&self) -> usize {
        self.stopping.len()
    }

    /// Progress of the background run.
    pub fn progress(&self) -> Progress {
        self.job.as_ref().map_or(
            Progress {
                fraction: 0.0,
                stage: "idle",
            },
            |j| *j.progress.lock().unwrap_or_else(|e| e.into_inner()),
        )
    }

    /// Asks the background run to stop; its result is dropped.
    pub fn cancel(&mut self) {
        if let Some(job) = self.job.take() {
            job.cancel.store(true, Ordering::Relaxed);
            self.stopping.push(job.handle);
        }
    }

    /// The background run's result once it has finished; reaps cancelled runs that have stopped.
    pub fn poll(&mut self) -> Option<Result<PipelineOutput, AdaptError>> {
        self.stopping.retain(|h| !h.is_finished());
        if !self.job.as_ref()?.handle.is_finished() {
            return None;
        }
        let job = self.job.take()?;
        Some(
            job.handle.join().unwrap_or_else(|_| {
                Err(AdaptError::Internal("the pipeline worker crashed".into()))
            }),
        )
    }
}
