//! Job errors: every failure names what is wrong and how to fix it, with a stable code.

use regrade_core::TransferError;
use regrade_formats::{FormatError, GltfWriteError};
use thiserror::Error;

#[derive(Debug, Error)]
pub enum JobError {
    #[error("{which}: {error}")]
    Input { which: String, error: FormatError },
    #[error("no garment: the source has no mesh besides its body and no --garment file was given")]
    NoGarment,
    #[error(transparent)]
    Transfer(#[from] TransferError),
    #[error("patterns of garment '{garment}': {message}")]
    Patterns { garment: String, message: String },
    #[error(transparent)]
    Write(#[from] GltfWriteError),
    #[error("bad option: {0}")]
    BadOption(String),
    #[error("cancelled")]
    Cancelled,
    #[error("time limit: the job took longer than its budget of {seconds} s (option time_limit_s)")]
    TimeLimit { seconds: f64 },
    #[error("too large: {0}")]
    TooLarge(String),
    #[error("scale mismatch: {0}")]
    ScaleMismatch(String),
    #[error("open body: {0}")]
    OpenBody(String),
    #[error("{0}")]
    GarmentInsideBody(String),
    #[error("{0}")]
    GarmentFarFromBody(String),
}

impl JobError {
    pub(crate) fn input(which: &str, error: FormatError) -> Self {
        JobError::Input { which: which.to_owned(), error }
    }

    /// A short, stable, machine-readable code (the wasm `Error.code`).
    pub fn code(&self) -> &'static str {
        match self {
            JobError::Input { error, .. } => error.code(),
            JobError::NoGarment => "no_garment",
            JobError::Transfer(e) => e.code(),
            JobError::Patterns { .. } => "patterns",
            JobError::Write(_) => "write",
            JobError::BadOption(_) => "bad_option",
            JobError::Cancelled => "cancelled",
            JobError::TimeLimit { .. } => "time_limit",
            JobError::TooLarge(_) => "too_large",
            JobError::ScaleMismatch(_) => "scale_mismatch",
            JobError::OpenBody(_) => "open_body",
            JobError::GarmentInsideBody(_) => "garment_inside_body",
            JobError::GarmentFarFromBody(_) => "garment_far_from_body",
        }
    }
}
