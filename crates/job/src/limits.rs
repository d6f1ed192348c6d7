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
use serde_json::{json, Value};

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
        // 10 minutes: the slowest shipped case (the dress on the man) takes about 36 s in
        // wasm on this machine (BENCHMARKS.md).
        Self { input: Limits::default(), max_garment_triangles: 200_000, time_limit_s: Some(600.0) }
    }
}

fn positive(value: &Value, key: &str) -> Result<f64, JobError> {
    value.as_f64().filter(|v| v.is_finite() && *v > 0.0).ok_or_else(|| JobError::BadOption(format!("'{key}' must be a positive number")))
}

impl JobLimits {
    /// The option keys read by [`JobLimits::set`].
    pub const KEYS: [&'static str; 5] = ["time_limit_s", "max_input_vertices", "max_input_triangles", "max_input_mb", "max_garment_triangles"];

    /// Sets one limit from its JSON option (`time_limit_s: null` removes the budget).
    pub fn set(&mut self, key: &str, value: &Value) -> Result<(), JobError> {
        match key {
            "time_limit_s" => self.time_limit_s = if value.is_null() { None } else { Some(positive(value, key)?) },
            "max_input_vertices" => self.input.max_vertices = positive(value, key)? as u64,
            "max_input_triangles" => self.input.max_triangles = positive(value, key)? as u64,
            "max_input_mb" => {
                let bytes = positive(value, key)? * (1u64 << 20) as f64;
                self.input.max_decoded_bytes = bytes as u64;
                self.input.max_file_bytes = bytes.min(usize::MAX as f64) as usize;
            }
            "max_garment_triangles" => self.max_garment_triangles = positive(value, key)? as usize,
            other => return Err(JobError::BadOption(format!("unknown limit '{other}'"))),
        }
        Ok(())
    }

    /// The limits as used, for the report.
    pub fn to_json(&self) -> Value {
        json!({
            "time_limit_s": self.time_limit_s,
            "max_input_vertices": self.input.max_vertices,
            "max_input_triangles": self.input.max_triangles,
            "max_input_mb": self.input.max_decoded_bytes as f64 / (1u64 << 20) as f64,
            "max_garment_triangles": self.max_garment_triangles,
        })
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
