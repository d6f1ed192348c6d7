//! The limits of one job, so that no input makes it crash, exhaust memory or run forever:
//! - declared input sizes, checked on each file's raw bytes before anything is decoded
//!   (`regrade_formats::validate::Limits`: vertices, triangles, decoded bytes);
//! - the triangles of one garment layer (the solver's sparse factor and collision
//!   structures grow with it);
//! - iteration caps: `TransferOptions::max_iterations` per optimisation and
//!   `collisions.max_steps` collision steps (options `max_iterations`,
//!   `max_collision_steps`), so the transfer's loops are bounded;
//! - a wall-clock budget for the whole job, enforced between iterations through the
//!   progress callback (needs `TransferOptions::clock`; without a clock there is none).

use std::cell::Cell;
use std::ops::ControlFlow;

use regrade_formats::validate::Limits;

use crate::JobError;

/// Size and time limits of a job.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JobLimits {
    /// What each input file may declare.
    pub input: Limits,
    /// Triangles of one garment layer.
    pub max_garment_triangles: usize,
    /// Wall-clock budget in seconds; `None` for none.
    pub time_limit_s: Option<f64>,
}

impl Default for JobLimits {
    fn default() -> Self {
        // 10 minutes: far above what the shipped pairs need, so only a runaway job meets it.
        Self { input: Limits::default(), max_garment_triangles: 200_000, time_limit_s: Some(600.0) }
    }
}

/// The job's wall-clock budget: `check` breaks once the deadline has passed and remembers
/// it, so that the cancellation it causes is reported as `time_limit`.
pub(crate) struct Budget {
    clock: Option<fn() -> f64>,
    deadline: Option<f64>,
    limit_s: f64,
    exceeded: Cell<bool>,
}

impl Budget {
    pub fn start(limits: &JobLimits, clock: Option<fn() -> f64>, started: Option<f64>) -> Budget {
        let deadline = match (limits.time_limit_s, started) {
            (Some(limit), Some(start)) => Some(start + limit),
            _ => None,
        };
        Budget { clock, deadline, limit_s: limits.time_limit_s.unwrap_or(0.0), exceeded: Cell::new(false) }
    }

    /// `Break` once the budget is spent.
    pub fn check(&self) -> ControlFlow<()> {
        if let (Some(deadline), Some(clock)) = (self.deadline, self.clock) {
            if clock() > deadline {
                self.exceeded.set(true);
            }
        }
        if self.exceeded.get() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }

    /// A cancellation caused by the budget becomes `time_limit`.
    pub fn explain(&self, error: JobError) -> JobError {
        let cancelled = matches!(error, JobError::Cancelled | JobError::Transfer(regrade_core::TransferError::Cancelled));
        if cancelled && self.exceeded.get() {
            JobError::TimeLimit { seconds: self.limit_s }
        } else {
            error
        }
    }
}
