//! Smooth vertex normals: at each vertex the normalised sum of the unnormalised normals
//! `(b − a) × (c − a)` of its triangles, so each triangle counts by its area.

use glam::DVec3;

/// Unit normals; a vertex with no area around it gets +Y.
pub fn vertex_normals(positions: &[DVec3], triangles: &[[u32; 3]]) -> Vec<DVec3> {
    regrade_core::mesh::vertex_normals(positions, triangles, DVec3::Y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tent_gets_area_weighted_normals() {
        // Two triangles sharing edge 0–1: one in the z = 0 plane (normal +Z), one twice as
        // large in the x = 0 plane (normal +X).
        let positions = [DVec3::ZERO, DVec3::Y, DVec3::X, DVec3::new(0.0, 0.0, -2.0)];
        let normals = vertex_normals(&positions, &[[0, 2, 1], [0, 3, 1]]);
        let expected = DVec3::new(2.0, 0.0, 1.0).normalize();
        assert!((normals[0] - expected).length() < 1e-12);
        assert!((normals[2] - DVec3::Z).length() < 1e-12);
        assert!((normals[3] - DVec3::X).length() < 1e-12);
    }
}
