//! Proportional scaling (paper §4.2): the initial garment p̂ on the target from the offset
//! vectors of the reference points.
//!
//! For each reference (p_b, p_m, o): p̂_b = target bone point at the same parameter,
//! p̂_m = the correspondence of p_m, v_bm = unit(p̂_m − p̂_b), and the reference proposes
//! p̂_m + o·v_bm; with two references p̂ is the weighted sum.
//!
//! Departure (ALGORITHM.md): on the target, p̂_m − p̂_b is no longer
//! perpendicular to the bone, and with large loose offsets the lever arm drags hems along
//! the bone. When p_b lies inside its bone (0 < τ < 1, where the source v is perpendicular to
//! the bone by construction), v_bm is taken perpendicular to the target bone:
//! v_bm = unit(w − ⟨w, d̂_b⟩ d̂_b), w = p̂_m − p̂_b. Beyond a bone end (τ ∈ {0, 1}) the
//! source offset is slanted, c = ⟨unit(p_m − p_b), d_b⟩ ≠ 0, and the same rule keeps that
//! slant: v_bm = c d̂_b + √(1 − c²) unit(w⊥). The direction is then continuous where p_b
//! reaches the end (c → 0), where unit(w) (the paper's rule) would jump by the target's own
//! slant and fold the garment across at the bone's end.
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
                let w = pm - pb;
                let perpendicular = (w - w.dot(db) * db).try_normalize();
                let dir = match (options.perpendicular_to_target_bone, perpendicular) {
                    (true, Some(across)) => {
                        let c = if r.tau > 0.0 && r.tau < 1.0 { 0.0 } else { r.bone_cosine.clamp(-1.0, 1.0) };
                        c * db + (1.0 - c * c).sqrt() * across
                    }
                    _ => match w.try_normalize() {
                        Some(d) => d,
                        // Skin point on the bone (degenerate): keep the source direction.
                        None => (r.skin.position - r.bone_point).normalize_or(DVec3::X),
                    },
                };
                position += r.weight * (pm + r.offset * dir);
                target_bone_points.push(pb);
            }
            ScaledVertex { position, target_bone_points }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::correspondence::SkinPoint;
    use crate::transfer::reference_points::Reference;

    /// The same bone on both sides (head at the origin, tail 10 below); the target skin is
    /// the source skin slanted downwards, so p̂_m − p̂_b is not perpendicular to the bone.
    struct Slanted;

    impl Correspondence for Slanted {
        fn skin_point(&self, point: &SkinPoint) -> DVec3 {
            point.position + DVec3::new(0.0, -0.2 * point.position.x, 0.0)
        }
        fn bone_point(&self, _bone: usize, tau: f64) -> DVec3 {
            DVec3::new(0.0, -10.0 * tau, 0.0)
        }
        fn bone_direction(&self, _bone: usize) -> DVec3 {
            DVec3::NEG_Y
        }
    }

    /// A garment point at 5 from the bone, skin at 3 on the way out.
    fn reference(pg: DVec3) -> VertexReferences {
        let tau = (-pg.y / 10.0).clamp(0.0, 1.0);
        let pb = DVec3::new(0.0, -10.0 * tau, 0.0);
        let v = (pg - pb).normalize();
        let pm = pb + 3.0 * v;
        let skin = SkinPoint { triangle: 0, barycentric: DVec3::new(1.0, 0.0, 0.0), position: pm, bone: 0, tau };
        let r = Reference { bone: 0, tau, bone_point: pb, skin, offset: pg.distance(pm), weight: 1.0, score: 1.0, bone_cosine: DVec3::NEG_Y.dot(v) };
        VertexReferences { refs: vec![r] }
    }

    /// Where p_b reaches the bone's end the scaled garment must not jump (the rule for
    /// interior τ and the one beyond the end agree there).
    #[test]
    fn scaling_is_continuous_across_the_end_of_a_bone() {
        let points: Vec<DVec3> = (0..=40).map(|k| DVec3::new(5.0, -8.0 - 0.1 * k as f64, 0.0)).collect();
        let refs: Vec<VertexReferences> = points.iter().map(|&p| reference(p)).collect();
        let scaled = proportional_scaling(&refs, &Slanted, &ScalingOptions::default());
        let steps: Vec<f64> = scaled.windows(2).map(|w| w[0].position.distance(w[1].position)).collect();
        let largest = steps.iter().cloned().fold(0.0, f64::max);
        // Inputs are 0.1 apart; the slanted skin stretches that by ~2 %, a jump would add ~0.4.
        assert!(largest < 0.12, "largest step {largest} (steps {steps:?})");
        // Inside the bone the offset stays perpendicular to it: the point keeps its height
        // relative to the slanted skin point.
        let inside = &scaled[10];
        let expected = Slanted.skin_point(&refs[10].refs[0].skin) + 2.0 * DVec3::X;
        assert!(inside.position.distance(expected) < 1e-9);
    }
}
