//! Fit error in tight regions: how much the garment–body distance of the vertices of the
//! tight triangles changed, |d_result − d_source| in millimetres, d = distance to the closest
//! body point (§3.1 "fit: preservation of local distance between the garment and the wearer").

use glam::Vec3;

use crate::spatial::Bvh;

use super::WeightedStats;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FitError {
    /// Per tight vertex, unweighted (weights 1), millimetres.
    pub millimetres: WeightedStats,
}

#[allow(clippy::too_many_arguments)]
pub fn fit_error(
    source_body: (&[Vec3], &[[u32; 3]]),
    target_body: (&[Vec3], &[[u32; 3]]),
    source: &[Vec3],
    result: &[Vec3],
    triangles: &[[u32; 3]],
    tight: &[bool],
) -> FitError {
    let sb = Bvh::new(source_body.0.iter().map(|p| p.as_dvec3()).collect(), source_body.1.to_vec());
    let tb = Bvh::new(target_body.0.iter().map(|p| p.as_dvec3()).collect(), target_body.1.to_vec());
    let mut is_tight = vec![false; source.len()];
    for (t, tri) in triangles.iter().enumerate() {
        if tight.get(t).copied().unwrap_or(false) {
            for &i in tri {
                if let Some(v) = is_tight.get_mut(i as usize) {
                    *v = true;
                }
            }
        }
    }
    let mut values = Vec::new();
    for v in 0..source.len().min(result.len()) {
        if !is_tight[v] {
            continue;
        }
        let ds = sb.closest_point(source[v].as_dvec3()).map(|c| c.distance_squared.sqrt()).unwrap_or(0.0);
        let dr = tb.closest_point(result[v].as_dvec3()).map(|c| c.distance_squared.sqrt()).unwrap_or(0.0);
        values.push(((dr - ds).abs() * 1000.0, 1.0));
    }
    FitError { millimetres: WeightedStats::of(&values) }
}
