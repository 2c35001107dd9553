//! Cancel and progress for a long adaptation (the refined mode takes seconds): the caller hands
//! `run_prepared` a `Control`, the pipeline reports where it is and stops with `AdaptError::Cancelled`
//! at the next check (between stages and between refinement iterations) once the flag is set.

use std::sync::atomic::{AtomicBool, Ordering};

/// Where a run is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// Done so far, 0..=1.
    pub fraction: f32,
    /// The stage running now: `landmarks`, `global`, `local`, `refine`, `muscles`, `done`.
    pub stage: &'static str,
}

/// A run's cancel flag and progress callback; `Control::none()` has neither.
#[derive(Clone, Copy, Default)]
pub struct Control<'a> {
    cancel: Option<&'a AtomicBool>,
    progress: Option<&'a (dyn Fn(Progress) + Sync)>,
}

/// The run stopped because its cancel flag was set.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("cancelled")]
pub struct Cancelled;

impl<'a> Control<'a> {
    /// No cancel, no progress (the CLI's quiet runs, tests).
    pub fn none() -> Self {
        Self::default()
    }

    /// Stops when `cancel` becomes true; reports to `progress`.
    pub fn new(cancel: &'a AtomicBool, progress: &'a (dyn Fn(Progress) + Sync)) -> Self {
        Self {
            cancel: Some(cancel),
            progress: Some(progress),
        }
    }

    /// Reports that `stage` has started, with `fraction` of the run done.
    pub fn report(&self, fraction: f32, stage: &'static str) {
        if let Some(progress) = self.progress {
            progress(Progress {
                fraction: fraction.clamp(0.0, 1.0),
                stage,
            });
        }
    }

    /// `Err(Cancelled)` once the flag is set.
    pub fn check(&self) -> Result<(), Cancelled> {
        match self.cancel {
            Some(flag) if flag.load(Ordering::Relaxed) => Err(Cancelled),
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    #[test]
    fn check_fails_only_once_the_flag_is_set_and_reports_reach_the_callback() {
        let flag = AtomicBool::new(false);
        let seen = Mutex::new(Vec::new());
        let record = |p: Progress| seen.lock().unwrap().push(p);
        let control = Control::new(&flag, &record);
        assert_eq!(control.check(), Ok(()));
        control.report(1.5, "global");
        flag.store(true, Ordering::Relaxed);
        assert_eq!(control.check(), Err(Cancelled));
        assert_eq!(
            *seen.lock().unwrap(),
            vec![Progress {
                fraction: 1.0,
                stage: "global"
            }]
        );
        assert_eq!(Control::none().check(), Ok(()));
    }
}
