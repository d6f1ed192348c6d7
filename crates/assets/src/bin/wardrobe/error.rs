//! Typed errors of the wardrobe builder: every failure names its cause (bad arguments,
//! unreadable body, a panel that cannot be flattened, a design that cannot be met).

use thiserror::Error;

#[derive(Debug, Error)]
pub enum WardrobeError {
    #[error("wardrobe: {0}")]
    Arguments(String),
    #[error("wardrobe: cannot read or write {path}: {source}")]
    Io { path: String, source: std::io::Error },
    #[error("wardrobe: the body file is not a usable character: {0}")]
    Format(#[from] regrade_formats::FormatError),
    #[error("wardrobe: the body lacks {0}")]
    Body(String),
    #[error("wardrobe: flattening failed: {0}")]
    Pattern(#[from] regrade_core::patterns::PatternError),
    #[error("wardrobe: cannot write the glTF: {0}")]
    Write(#[from] regrade_formats::GltfWriteError),
    #[error("wardrobe: JSON: {0}")]
    Json(#[from] serde_json::Error),
    #[error("wardrobe: design {garment} cannot be met: {reason}")]
    Design { garment: String, reason: String },
}
