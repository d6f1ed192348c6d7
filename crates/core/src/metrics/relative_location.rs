//! Relative location error of boundary and seam vertices (§3.1 "proportion and scale": a
//! knee-length skirt stays knee-length, a side seam stays on the side).
//!
//! For each feature vertex with primary reference bone i: its bone coordinates (τ, θ, r)
//! relative to source bone i on the source and to target bone i on the result
//! (skeleton::frame). The error is reported in millimetres at the skin: along the bone
//! |Δτ| · L_target, around it |Δθ| · r_target (arc length at the result's distance).
//!
//! Notation: τ parameter along the bone, θ angle around it, r distance from it.

use glam::Vec3;

use crate::skeleton::{matched_bones, BoneFrame, BoneOptions, MatchedBones, Skeleton};

use super::WeightedStats;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RelativeLocationError {
    pub along_mm: WeightedStats,
    pub around_mm: WeightedStats,
}

/// `primary_bone[v] = (source bone index, τ)` as in `LayerResult::primary_bone`; bones are
/// indexed as `skeleton::matched_bones` lists them, as the transfer does.
#[allow(clippy::too_many_arguments)]
pub fn relative_location_error(
    source_skeleton: &Skeleton,
    target_skeleton: &Skeleton,
    bone_options: &BoneOptions,
    source: &[Vec3],
    result: &[Vec3],
    primary_bone: &[(usize, f64)],
    features: &[bool],
) -> RelativeLocationError {
    let Ok(MatchedBones { source: sb, target: tb, .. }) = matched_bones(source_skeleton, target_skeleton, bone_options, 1000.0) else {
        return RelativeLocationError::default();
    };
    let mut along = Vec::new();
    let mut around = Vec::new();
    for v in 0..source.len().min(result.len()).min(primary_bone.len()) {
        if !features.get(v).copied().unwrap_or(false) {
            continue;
        }
        let Some(s_bone) = sb.bones.get(primary_bone[v].0) else { continue };
        let (fs, ft) = (BoneFrame::of(s_bone), BoneFrame::of(&tb[primary_bone[v].0]));
        let cs = fs.coordinates(source[v].as_dvec3() * 1000.0);
        let ct = ft.coordinates(result[v].as_dvec3() * 1000.0);
        along.push(((ct.tau - cs.tau).abs() * ft.length, 1.0));
        let mut dtheta = (ct.angle - cs.angle).abs();
        if dtheta > std::f64::consts::PI {
            dtheta = 2.0 * std::f64::consts::PI - dtheta;
        }
        around.push((dtheta * ct.radius, 1.0));
    }
    RelativeLocationError { along_mm: WeightedStats::of(&along), around_mm: WeightedStats::of(&around) }
}
