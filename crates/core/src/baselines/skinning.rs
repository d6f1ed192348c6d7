//! Skinning-like transfer: every garment vertex p is bound to the closest point of the
//! source body (triangle t, barycentrics b) and its offset o = p − Σ bᵢvᵢ is stored in t's
//! orthonormal frame (e₁ along the first edge, n the normal, n × e₁). On the target the same
//! barycentrics of the same triangle plus the offset in the target triangle's frame give the
//! result. Exact on identical bodies and under rigid motion; it follows the body surface
//! everywhere, which is what loose garments must not do (paper Fig. 13).
//!
//! Notation: b = barycentrics, (e₁, e₂, n) triangle frame, o = offset coordinates.

use glam::{DVec3, Vec3};

use crate::mesh::TriMesh;
use crate::spatial::Bvh;

fn frame([a, b, c]: [DVec3; 3]) -> [DVec3; 3] {
    let e1 = (b - a).normalize_or(DVec3::X);
    let n = (b - a).cross(c - a).normalize_or(DVec3::Z);
    [e1, n.cross(e1), n]
}

/// Garment positions on the target body; `target_body` has the source body's topology (the
/// target itself, or the source body registered onto it).
pub fn skinning_transfer(source_body: &TriMesh, target_body: &TriMesh, garment: &[Vec3]) -> Vec<Vec3> {
    let bvh = Bvh::new(source_body.positions.iter().map(|p| p.as_dvec3()).collect(), source_body.triangles.clone());
    let tp: Vec<DVec3> = target_body.positions.iter().map(|p| p.as_dvec3()).collect();
    garment
        .iter()
        .map(|&p| {
            let q = p.as_dvec3();
            let Some(cp) = bvh.closest_point(q) else { return p };
            let t = cp.triangle as usize;
            let fs = frame(bvh.corners(t));
            let o = q - cp.point;
            let local = DVec3::new(o.dot(fs[0]), o.dot(fs[1]), o.dot(fs[2]));
            let Some(&[i, j, k]) = target_body.triangles.get(t) else { return p };
            let corners = [i, j, k].map(|v| tp.get(v as usize).copied().unwrap_or(DVec3::ZERO));
            let ft = frame(corners);
            let base = cp.barycentric.x * corners[0] + cp.barycentric.y * corners[1] + cp.barycentric.z * corners[2];
            (base + local.x * ft[0] + local.y * ft[1] + local.z * ft[2]).as_vec3()
        })
        .collect()
}
