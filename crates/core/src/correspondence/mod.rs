//! Source ↔ target correspondence (the paper's given "cross-parameterization", §3.2).
//!
//! The transfer needs it for two kinds of points only (§4.2): a skin point p_m (a point on a
//! source surface triangle) and a bone point p_b (a parameter along a source bone). The
//! [`Correspondence`] trait is that interface; [`SameTopology`] implements it by identity of
//! barycentric coordinates, valid when source and target share the mesh topology (all
//! MakeHuman characters do); [`SkeletonDriven`] maps through a skeleton-driven
//! registration of the source body onto the target body (`registration`), for characters
//! of different topology (ALGORITHM.md, last section).
//!
//! Notation: `SkinPoint { triangle, barycentric }` ≙ p_m; `bone_point(i, τ)` ≙ p̂_b.

mod registration;
mod same_topology;
mod skeleton_driven;

pub use registration::register_body;
pub use same_topology::SameTopology;
pub use skeleton_driven::SkeletonDriven;

use glam::DVec3;

/// A point on a source surface: triangle index and barycentric coordinates, with the source
/// position and the bone it was found from (for correspondences that need them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkinPoint {
    pub triangle: u32,
    pub barycentric: DVec3,
    pub position: DVec3,
    pub bone: usize,
    pub tau: f64,
}

/// Maps source skin and bone points to the target (internal unit).
pub trait Correspondence {
    /// p̂_m for a source skin point.
    fn skin_point(&self, point: &SkinPoint) -> DVec3;
    /// p̂_b: the point at parameter τ on the target bone matching source bone `bone`.
    fn bone_point(&self, bone: usize, tau: f64) -> DVec3;
    /// Unit direction of the target bone matching source bone `bone`.
    fn bone_direction(&self, bone: usize) -> DVec3;
}
