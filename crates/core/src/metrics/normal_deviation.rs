//! Normal deviation: the angle between each triangle's normal on the source garment and on
//! the result, area-weighted by the source triangle area (the shape criterion of §3.1:
//! "preservation of garment surface normals").
//!
//! Notation: θ_t = ∠(n_t^source, n_t^result) in degrees; reported over the loose triangles
//! (not in the initial tight set F, where the method does not try to keep normals) and over
//! all triangles.

use glam::Vec3;

use super::WeightedStats;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NormalDeviation {
    pub loose: WeightedStats,
    pub all: WeightedStats,
}

/// θ_t of one triangle, degrees, with its source area; `None` where either normal is degenerate.
fn triangle_angle(source: &[Vec3], result: &[Vec3], tri: &[u32; 3]) -> Option<(f64, f64)> {
    let get = |p: &[Vec3]| tri.map(|i| p.get(i as usize).copied().unwrap_or(Vec3::ZERO).as_dvec3());
    let [a, b, c] = get(source);
    let [d, e, f] = get(result);
    let ns = (b - a).cross(c - a);
    let nr = (e - d).cross(f - d);
    let area = 0.5 * ns.length();
    if area <= 0.0 || nr.length_squared() == 0.0 {
        return None;
    }
    Some((ns.angle_between(nr).to_degrees(), area))
}

/// θ_t of every triangle in degrees (0 where a normal is degenerate), for a heat map.
pub fn triangle_deviations(source: &[Vec3], result: &[Vec3], triangles: &[[u32; 3]]) -> Vec<f32> {
    triangles.iter().map(|tri| triangle_angle(source, result, tri).map_or(0.0, |(angle, _)| angle as f32)).collect()
}

/// Normal deviation in degrees. `tight` marks triangles left out of `loose` (may be empty).
pub fn normal_deviation(source: &[Vec3], result: &[Vec3], triangles: &[[u32; 3]], tight: &[bool]) -> NormalDeviation {
    let mut loose = Vec::new();
    let mut all = Vec::new();
    for (t, tri) in triangles.iter().enumerate() {
        let Some((angle, area)) = triangle_angle(source, result, tri) else { continue };
        all.push((angle, area));
        if !tight.get(t).copied().unwrap_or(false) {
            loose.push((angle, area));
        }
    }
    NormalDeviation { loose: WeightedStats::of(&loose), all: WeightedStats::of(&all) }
}
