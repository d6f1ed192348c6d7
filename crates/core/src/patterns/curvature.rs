//! Angle defects of a 3D panel: K_v = 2π − Σ θ_v,t at every interior vertex v (θ_v,t the
//! corner angle of triangle t at v), the discrete Gaussian curvature integrated around v.
//! It is intrinsic: zero on a developable (flattenable) panel, unchanged by folding or
//! bending, and no flattening method can remove it. A panel whose graded 3D surface has
//! large defects where its source panel had none was made non-developable by the transfer,
//! and its L² stretch (§5.5, Sander et al. 2001) must grow there, whatever the flattening.

use glam::DVec3;

use super::seams::boundary_edges;

/// Σ θ_v,t at every vertex: the corner angles of its triangles, radians.
pub fn corner_angle_sums(positions: &[DVec3], triangles: &[[u32; 3]]) -> Vec<f64> {
    let mut angle_sum = vec![0.0; positions.len()];
    for t in triangles {
        for k in 0..3 {
            let (a, b, c) = (positions[t[k] as usize], positions[t[(k + 1) % 3] as usize], positions[t[(k + 2) % 3] as usize]);
            let (u, v) = (b - a, c - a);
            angle_sum[t[k] as usize] += u.cross(v).length().atan2(u.dot(v));
        }
    }
    angle_sum
}

/// The largest |K_v| over the interior vertices of a panel (radians) and its vertex, or
/// `None` when every vertex is on the boundary.
pub fn max_angle_defect(positions: &[DVec3], triangles: &[[u32; 3]]) -> Option<(f64, u32)> {
    let angle_sum = corner_angle_sums(positions, triangles);
    let mut on_boundary = vec![false; positions.len()];
    boundary_edges(triangles).iter().flatten().for_each(|&v| on_boundary[v as usize] = true);
    let mut used = vec![false; positions.len()];
    triangles.iter().flatten().for_each(|&v| used[v as usize] = true);
    (0..positions.len())
        .filter(|&v| used[v] && !on_boundary[v])
        .map(|v| ((std::f64::consts::TAU - angle_sum[v]).abs(), v as u32))
        .max_by(|a, b| a.0.total_cmp(&b.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fan of `n` triangles around an apex at height `h` over a unit circle: its defect
    /// is 2π minus n apex angles, zero when flat.
    fn fan(n: usize, h: f64) -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let mut positions = vec![DVec3::new(0.0, 0.0, h)];
        positions.extend((0..n).map(|i| {
            let a = i as f64 / n as f64 * std::f64::consts::TAU;
            DVec3::new(a.cos(), a.sin(), 0.0)
        }));
        let triangles = (0..n as u32).map(|i| [0, 1 + i, 1 + (i + 1) % n as u32]).collect();
        (positions, triangles)
    }

    #[test]
    fn a_flat_fan_has_no_defect_and_a_cone_has_its_apex_deficit() {
        let (flat, triangles) = fan(12, 0.0);
        assert!(max_angle_defect(&flat, &triangles).unwrap().0 < 1e-12);
        let (cone, triangles) = fan(12, 1.0);
        let (defect, vertex) = max_angle_defect(&cone, &triangles).unwrap();
        let chord = 2.0 * (std::f64::consts::PI / 12.0).sin();
        let apex = 2.0 * (chord / 2.0 / 2f64.sqrt()).asin();
        assert_eq!(vertex, 0);
        assert!((defect - (std::f64::consts::TAU - 12.0 * apex)).abs() < 1e-12);
    }
}
