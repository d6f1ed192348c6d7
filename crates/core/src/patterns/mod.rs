//! Sewing patterns (paper §5.5): cut the garment along its seams into panels, flatten each
//! panel, align it to its source panel and measure how faithful the flattening is.
//!
//! The garment is given *split* at its seams, the way glTF stores it: every panel has its
//! own vertices, so panels are the connected components of the triangle mesh, and a
//! `weld` map sends each split vertex to its welded (3D) vertex. A vertex on a seam thus
//! appears once in each panel it borders.
//!
//! Pipeline: [`charts::panels`] → [`lscm::flatten_lscm`] (or the source pattern as the start)
//! → [`arap::refine_arap`] (stretch-minimising refinement towards an isometry of the graded
//! 3D panel) or, by default where the source pattern is a true-scale pattern of its panel,
//! [`arap::refine_arap_to_shapes`] (towards the source pattern under the garment's in-plane
//! strain, [`grade::PatternRest::Source`]) → where that pattern stretches above
//! `GradeOptions::stretch_limit` or folds, [`least_stretch::refine_least_stretch`] (Sander's
//! L² stretch itself, seams and area kept) → [`align::align_rigid`] onto the source panel →
//! [`stretch::l2_stretch`], [`curvature::max_angle_defect`] (what no flattening can remove)
//! and [`seams::seam_lengths`].

pub mod align;
pub mod arap;
pub mod charts;
pub mod curvature;
pub mod fairness;
pub mod grade;
pub mod least_stretch;
pub mod lscm;
pub mod seams;
pub mod stretch;
mod option_schema;
mod triangle_frame;

pub use grade::{grade_patterns, grade_patterns_from_source, GradeOptions, GradedPanel, GradedPatterns, PatternRest, PatternStart};

use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum PatternError {
    #[error("panel {panel} cannot be flattened: {reason}")]
    Flattening { panel: usize, reason: String },
    #[error("pattern input is inconsistent: {0}")]
    BadInput(String),
}
