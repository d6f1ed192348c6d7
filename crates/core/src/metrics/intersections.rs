//! Garment edges crossing the body surface: skin that shows through between garment
//! vertices, which a count of the vertices inside misses (both ends of an edge can be outside
//! while the edge passes through a knee or a hip). Each edge of the garment is tested against
//! the body's triangles on a BVH (segment–triangle, edges of the triangles included, so a
//! crossing through a shared edge is never missed and is counted once); hits that go opposite
//! ways at the same point, a graze, cancel.

use glam::DVec3;

use crate::mesh::unique_edges;
use crate::spatial::Bvh;

/// Edges of a mesh (`positions`, each edge once) that cross `surface` at least once.
fn edges_crossing(surface: &Bvh, positions: &[DVec3], triangles: &[[u32; 3]]) -> usize {
    let mut hits = Vec::new();
    unique_edges(triangles)
        .iter()
        .filter(|&&[a, b]| {
            surface.segment_hits_into(positions[a as usize], positions[b as usize], 1e-9, &mut hits);
            !hits.is_empty()
        })
        .count()
}

/// Garment edges (each once, whatever the triangles) that cross `body` at least once.
pub fn intersecting_edges(body: &Bvh, garment: &[DVec3], triangles: &[[u32; 3]]) -> usize {
    edges_crossing(body, garment, triangles)
}

/// Garment vertices inside `body` (winding number) and garment edges through its surface
/// ([`intersecting_edges`]), for garment positions in metres as meshes hold them.
pub fn intersections(body: &Bvh, garment: &[glam::Vec3], triangles: &[[u32; 3]]) -> (usize, usize) {
    let points: Vec<DVec3> = garment.iter().map(|p| p.as_dvec3()).collect();
    (points.iter().filter(|&&p| body.contains(p)).count(), intersecting_edges(body, &points, triangles))
}

/// Body edges (each once) that cross the garment's triangles: skin poking through the
/// garment between its vertices, which neither the vertices inside nor the garment edges
/// crossing the body see (a curved body bulges through a flat garment triangle). With
/// [`intersecting_edges`] it completes the triangle–triangle test of the two surfaces: two
/// triangles intersect only where an edge of one crosses the other.
pub fn body_edges_through(body_positions: &[DVec3], body_triangles: &[[u32; 3]], garment: &[DVec3], triangles: &[[u32; 3]]) -> usize {
    if triangles.is_empty() {
        return 0;
    }
    edges_crossing(&Bvh::new(garment.to_vec(), triangles.to_vec()), body_positions, body_triangles)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::uv_sphere;

    /// A strip of two triangles over a unit sphere: outside, none; pushed so that one edge runs
    /// through the sphere with both its ends outside, that edge (and only the edges that pass
    /// through) counts; a vertex inside makes its edges count.
    #[test]
    fn edges_through_the_body_count_even_with_both_ends_outside() {
        let (positions, sphere_triangles) = uv_sphere(1.0, 48, 24);
        let body = Bvh::new(positions, sphere_triangles);
        let triangles = [[0, 1, 2], [1, 3, 2]];
        let outside = [DVec3::new(-2.0, 1.5, 0.0), DVec3::new(2.0, 1.5, 0.0), DVec3::new(-2.0, 2.5, 0.0), DVec3::new(2.0, 2.5, 0.0)];
        assert_eq!(intersecting_edges(&body, &outside, &triangles), 0);
        // The edge 0–1 now runs through the sphere's middle; its ends stay outside.
        let through = [DVec3::new(-2.0, 0.0, 0.0), DVec3::new(2.0, 0.0, 0.0), DVec3::new(-2.0, 2.5, 0.0), DVec3::new(2.0, 2.5, 0.0)];
        assert!(!body.contains(through[0]) && !body.contains(through[1]));
        assert_eq!(intersecting_edges(&body, &through, &triangles), 1);
        // Vertex 1 inside: its three edges (0–1, 1–2, 1–3) each cross the surface once.
        let inside = [DVec3::new(-2.0, 0.0, 0.0), DVec3::new(0.2, 0.0, 0.0), DVec3::new(-2.0, 2.5, 0.0), DVec3::new(2.0, 2.5, 0.0)];
        assert_eq!(intersecting_edges(&body, &inside, &triangles), 3);
    }

    /// One large flat garment triangle over the sphere's top: clear of it, no body edge
    /// crosses; lowered so that the sphere's cap bulges through its middle (its edges far
    /// outside the cap), the body edges around the cap cross it though no garment edge
    /// crosses the body.
    #[test]
    fn a_body_bulging_through_a_garment_triangle_counts() {
        let (positions, sphere_triangles) = uv_sphere(1.0, 48, 24);
        let sheet = |y: f64| vec![DVec3::new(-3.0, y, -3.0), DVec3::new(3.0, y, -3.0), DVec3::new(0.0, y, 4.0)];
        let triangles = [[0, 2, 1]];
        assert_eq!(body_edges_through(&positions, &sphere_triangles, &sheet(1.05), &triangles), 0);
        let through = body_edges_through(&positions, &sphere_triangles, &sheet(0.97), &triangles);
        assert!(through >= 48, "{through}");
        let body = Bvh::new(positions.clone(), sphere_triangles.to_vec());
        assert_eq!(intersecting_edges(&body, &sheet(0.97), &triangles), 0, "the garment's own edges stay outside");
    }
}
