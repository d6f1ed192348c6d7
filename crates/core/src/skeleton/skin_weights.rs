//! Skin weights for a transferred garment, so it animates with the target skeleton
//! (DESIGN.md: the output glTF carries skin weights for the target skeleton).
//!
//! Each garment vertex takes the weights of its closest point on the body: the barycentric
//! blend of that triangle's three vertices' influences, keeping the four largest joints and
//! renormalising (glTF's JOINTS_0/WEIGHTS_0).
//!
//! Notation: q garment vertex; (t, b) closest body triangle and barycentrics; w_j influence of
//! joint j.

use glam::Vec3;

use crate::character::SkinWeights;
use crate::mesh::TriMesh;
use crate::spatial::Bvh;

/// Weights for `points` from the skinned `body` (`weights` per body vertex). Points with no
/// usable body get joint 0 with weight 1.
pub fn garment_skin_weights(body: &TriMesh, weights: &[SkinWeights], points: &[Vec3]) -> Vec<SkinWeights> {
    let fallback: SkinWeights = [(0, 1.0), (0, 0.0), (0, 0.0), (0, 0.0)];
    if weights.len() != body.vertex_count() {
        return vec![fallback; points.len()];
    }
    let bvh = Bvh::new(body.positions.iter().map(|p| p.as_dvec3()).collect(), body.triangles.clone());
    points
        .iter()
        .map(|p| {
            let Some(cp) = bvh.closest_point(p.as_dvec3()) else { return fallback };
            let tri = body.triangles[cp.triangle as usize];
            let mut acc: Vec<(u16, f32)> = Vec::with_capacity(12);
            for (k, &v) in tri.iter().enumerate() {
                let b = cp.barycentric[k] as f32;
                for &(j, w) in &weights[v as usize] {
                    if w <= 0.0 {
                        continue;
                    }
                    match acc.iter_mut().find(|(jj, _)| *jj == j) {
                        Some(e) => e.1 += b * w,
                        None => acc.push((j, b * w)),
                    }
                }
            }
            acc.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
            acc.truncate(4);
            let total: f32 = acc.iter().map(|e| e.1).sum();
            if !(total > 0.0) {
                return fallback;
            }
            let mut out = [(0u16, 0.0f32); 4];
            for (o, e) in out.iter_mut().zip(&acc) {
                *o = (e.0, e.1 / total);
            }
            out
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::BodyParams;

    #[test]
    fn weights_follow_the_nearest_body_region_and_sum_to_one() {
        let body = BodyParams::default().body();
        let h = 1.6f32;
        // Joint 1 below the hips, joint 2 above.
        let weights: Vec<SkinWeights> = body
            .positions
            .iter()
            .map(|p| if p.y < 0.52 * h { [(1, 1.0), (0, 0.0), (0, 0.0), (0, 0.0)] } else { [(2, 0.7), (3, 0.3), (0, 0.0), (0, 0.0)] })
            .collect();
        let w = garment_skin_weights(&body, &weights, &[Vec3::new(0.2, 0.3, 0.0), Vec3::new(0.2, 1.2, 0.0)]);
        assert_eq!(w[0][0].0, 1);
        assert_eq!((w[1][0].0, w[1][1].0), (2, 3));
        for ws in &w {
            assert!((ws.iter().map(|e| e.1).sum::<f32>() - 1.0).abs() < 1e-5);
        }
    }
}
