//! Penetrations: garment vertices inside the target body, by generalized winding number
//! (> ½; robust to the few flipped and self-intersecting triangles of morphed bodies), and
//! outer-layer vertices behind an inner layer.
//!
//! An inner layer is an open surface, so its winding number means nothing; a vertex q of an
//! outer layer is behind it when its closest point c on the inner layer (within
//! `search_radius`) has ⟨q − c, n_c⟩ < −`tolerance`, n_c the inner layer's outward normal
//! there (the orientation the transfer reports in `LayerResult::outward_winding`), and c
//! lies inside a triangle (not on an edge: below an inner hem the closest point is on the
//! hem edge and its side is meaningless).

use glam::{DVec3, Vec3};

use crate::spatial::Bvh;

/// Vertices with winding number > ½ against the closed `body`.
pub fn penetrating_vertices(body_positions: &[Vec3], body_triangles: &[[u32; 3]], garment: &[Vec3]) -> Vec<usize> {
    let bvh = Bvh::new(body_positions.iter().map(|p| p.as_dvec3()).collect(), body_triangles.to_vec());
    garment.iter().enumerate().filter(|(_, p)| bvh.contains(p.as_dvec3())).map(|(i, _)| i).collect()
}

/// Outer-layer vertices behind the inner layer (metres).
pub fn penetrating_layer_vertices(
    inner_positions: &[Vec3],
    inner_triangles: &[[u32; 3]],
    inner_outward: &[bool],
    outer: &[Vec3],
    search_radius: f32,
    tolerance: f32,
) -> Vec<usize> {
    let bvh = Bvh::new(inner_positions.iter().map(|p| p.as_dvec3()).collect(), inner_triangles.to_vec());
    outer
        .iter()
        .enumerate()
        .filter(|(_, p)| {
            let q = p.as_dvec3();
            let Some(cp) = bvh.closest_point_within(q, search_radius as f64) else { return false };
            // A closest point on an edge or corner (e.g. past the inner layer's hem) says
            // nothing about sides: only face-interior closest points count.
            if cp.barycentric.min_element() <= 1e-6 {
                return false;
            }
            let [a, b, c] = bvh.corners(cp.triangle as usize);
            let mut n: DVec3 = (b - a).cross(c - a).normalize_or_zero();
            if !inner_outward.get(cp.triangle as usize).copied().unwrap_or(true) {
                n = -n;
            }
            (q - cp.point).dot(n) < -(tolerance as f64)
        })
        .map(|(i, _)| i)
        .collect()
}
