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
        }
    }
}
