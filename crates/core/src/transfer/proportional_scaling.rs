//! Proportional scaling (paper §4.2): the initial garment p̂ on the target from the offset
//! vectors of the reference points.
//!
//! For each reference (p_b, p_m, o): p̂_b = target bone point at the same parameter,
//! p̂_m = the correspondence of p_m, v_bm = unit(p̂_m − p̂_b), and the reference proposes
//! p̂_m + o·v_bm; with two references p̂ is the weighted sum.
//!
//! Departure (ALGORITHM.md prototype findings): on the target, p̂_m − p̂_b is no longer
//! perpendicular to the bone, and with large loose offsets the lever arm drags hems along
//! the bone. When p_b lies inside its bone (0 < τ < 1, where the source v is perpendicular to
//! the bone by construction), v_bm is taken perpendicular to the target bone:
//! v_bm = unit(w − ⟨w, d̂_b⟩ d̂_b), w = p̂_m − p̂_b.
//!
//! Notation: `target_bone_point` ≙ p̂_b, `target_skin_point` ≙ p̂_m, `direction` ≙ v_bm.

use glam::DVec3;

use super::reference_points::VertexReferences;
use crate::correspondence::Correspondence;

/// Per reference: the target bone point p̂_b (needed again for the §5.2 frames).
#[derive(Clone, Debug, PartialEq)]
pub struct ScaledVertex {
    pub position: DVec3,
    pub target_bone_points: Vec<DVec3>,
}

/// Whether v_bm is taken perpendicular to the target bone (the ALGORITHM.md fix).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScalingOptions {
    pub perpendicular_to_target_bone: bool,
}

impl Default for ScalingOptions {
    fn default() -> Self {
        Self { perpendicular_to_target_bone: true }
    }
}

/// p̂ for every vertex.
pub fn proportional_scaling(
    references: &[VertexReferences],
    correspondence: &dyn Correspondence,
    options: &ScalingOptions,
) -> Vec<ScaledVertex> {
    references
        .iter()
        .map(|vr| {
            let mut position = DVec3::ZERO;
            let mut target_bone_points = Vec::with_capacity(vr.refs.len());
            for r in &vr.refs {
                let pb = correspondence.bone_point(r.bone, r.tau);
                let pm = correspondence.skin_point(&r.skin);
                let db = correspondence.bone_direction(r.bone);
                let mut w = pm - pb;
                if options.perpendicular_to_target_bone && r.tau > 0.0 && r.tau < 1.0 {
                    w -= w.dot(db) * db;
                }
                let dir = match w.try_normalize() {
                    Some(d) => d,
                    // Skin point on the bone (degenerate): keep the source direction.
                    None => (r.skin.position - r.bone_point).normalize_or(DVec3::X),
                };
                position += r.weight * (pm + r.offset * dir);
                target_bone_points.push(pb);
            }
            ScaledVertex { position, target_bone_points }
        })
        .collect()
}
