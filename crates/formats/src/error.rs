//! Errors of the format readers and writers. Each has a stable code that the wasm bindings
//! and the command line pass on.

use thiserror::Error;

#[derive(Debug, Error)]
pub enum FormatError {
    /// The bytes are not a glTF 2.0 asset (binary `.glb` or JSON `.gltf`).
    #[error("not a glTF 2.0 file: {0}")]
    BadGltf(String),
    /// The glTF parsed but holds content Regrade cannot use.
    #[error("unsupported glTF content: {0}")]
    Unsupported(String),
    /// The file declares more than the limits allow (`validate::Limits`).
    #[error("too large: {0}")]
    TooLarge(String),
    /// No skinned mesh: Regrade needs a rigged character body.
    #[error("no skinned body mesh: the character must be a rigged (skinned) mesh; export it with its armature")]
    NoBody,
}

impl FormatError {
    /// A short, stable, machine-readable code.
    pub fn code(&self) -> &'static str {
        match self {
            FormatError::BadGltf(_) => "bad_gltf",
            FormatError::Unsupported(_) => "unsupported_gltf",
            FormatError::NoBody => "no_body",
            FormatError::TooLarge(_) => "too_large",
        }
    }
}
