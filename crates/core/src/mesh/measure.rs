//! Surface area, enclosed volume and bounding box of a triangle mesh.
//!
//! Sums are accumulated in f64 so the results do not depend on the triangle order beyond
//! rounding of the last digit.

use glam::{DVec3, Vec3};

use super::TriMesh;

/// Axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    /// The empty box: `min = +∞`, `max = −∞`, so that growing it by any point gives that point.
    pub const EMPTY: Aabb = Aabb { min: Vec3::INFINITY, max: Vec3::NEG_INFINITY };

    pub fn from_points(points: impl IntoIterator<Item = Vec3>) -> Aabb {
        points.into_iter().fold(Aabb::EMPTY, |b, p| b.grown(p))
    }

    pub fn grown(self, p: Vec3) -> Aabb {
        Aabb { min: self.min.min(p), max: self.max.max(p) }
    }

    pub fn is_empty(&self) -> bool {
        self.min.cmpgt(self.max).any()
    }

    pub fn size(&self) -> Vec3 {
        if self.is_empty() {
            Vec3::ZERO
        } else {
            self.max - self.min
        }
    }
}

/// Area, volume and bounds of a mesh: the numbers the app shows for a loaded mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshSummary {
    pub vertices: usize,
    pub triangles: usize,
    /// Total surface area, m².
    pub area: f64,
    /// Signed enclosed volume, m³ (divergence theorem). Meaningful for closed meshes only;
    /// positive when the triangles wind counter-clockwise seen from outside.
    pub signed_volume: f64,
    pub bounds: Aabb,
}

/// Signed volume enclosed by triangles given by their corners: Σ a · (b × c) / 6
/// (divergence theorem); positive when they wind outward.
pub fn signed_volume(corners: impl IntoIterator<Item = [DVec3; 3]>) -> f64 {
    corners.into_iter().map(|[a, b, c]| a.dot(b.cross(c)) / 6.0).sum()
}

/// Area-weighted normal sums: for each of `group_count` groups (vertices, or the welded
/// groups of a split mesh, `group` of a vertex) the sum of the unnormalised normals
/// (b − a) × (c − a) of the triangles at its vertices, so each triangle counts by its area.
pub fn normal_sums(positions: &[DVec3], triangles: &[[u32; 3]], group_count: usize, group: impl Fn(u32) -> usize) -> Vec<DVec3> {
    let mut sums = vec![DVec3::ZERO; group_count];
    for t in triangles {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        let n = (b - a).cross(c - a);
        for &i in t {
            sums[group(i)] += n;
        }
    }
    sums
}

/// Smooth unit vertex normals (area-weighted, [`normal_sums`]); `fallback` where a vertex has
/// no area around it.
pub fn vertex_normals(positions: &[DVec3], triangles: &[[u32; 3]], fallback: DVec3) -> Vec<DVec3> {
    normal_sums(positions, triangles, positions.len(), |i| i as usize).into_iter().map(|n| n.normalize_or(fallback)).collect()
}

impl TriMesh {
    /// Total surface area, m².
    pub fn area(&self) -> f64 {
        (0..self.triangle_count()).map(|t| triangle_area(self.corners(t))).sum()
    }

    /// Signed volume enclosed by the mesh, m³ ([`signed_volume`]).
    pub fn signed_volume(&self) -> f64 {
        signed_volume((0..self.triangle_count()).map(|t| self.corners(t).map(|p| p.as_dvec3())))
    }

    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(self.positions.iter().copied())
    }

    pub fn summary(&self) -> MeshSummary {
        MeshSummary {
            vertices: self.vertex_count(),
            triangles: self.triangle_count(),
            area: self.area(),
            signed_volume: self.signed_volume(),
            bounds: self.bounds(),
        }
    }
}

/// Area of one triangle, m².
pub fn triangle_area([a, b, c]: [Vec3; 3]) -> f64 {
    let (a, b, c): (DVec3, DVec3, DVec3) = (a.as_dvec3(), b.as_dvec3(), c.as_dvec3());
    0.5 * (b - a).cross(c - a).length()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit cube, outward winding.
    fn cube(size: f32, offset: Vec3) -> TriMesh {
        let p = |x: f32, y: f32, z: f32| Vec3::new(x, y, z) * size + offset;
        let positions = vec![
            p(0., 0., 0.), p(1., 0., 0.), p(1., 1., 0.), p(0., 1., 0.),
            p(0., 0., 1.), p(1., 0., 1.), p(1., 1., 1.), p(0., 1., 1.),
        ];
        let quads = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [2, 3, 7, 6], [1, 2, 6, 5], [0, 4, 7, 3]];
        let triangles = quads.iter().flat_map(|&[a, b, c, d]| [[a, b, c], [a, c, d]]).collect();
        TriMesh::new(positions, triangles)
    }

    #[test]
    fn cube_area_volume_and_bounds() {
        let m = cube(2.0, Vec3::new(1.0, -3.0, 0.5));
        let s = m.summary();
        assert!((s.area - 24.0).abs() < 1e-9);
        assert!((s.signed_volume - 8.0).abs() < 1e-9);
        assert_eq!(s.bounds.min, Vec3::new(1.0, -3.0, 0.5));
        assert_eq!(s.bounds.size(), Vec3::splat(2.0));
    }

    #[test]
    fn flipped_winding_negates_volume_but_not_area() {
        let mut m = cube(1.0, Vec3::ZERO);
        for t in &mut m.triangles {
            t.swap(1, 2);
        }
        assert!((m.signed_volume() + 1.0).abs() < 1e-9);
        assert!((m.area() - 6.0).abs() < 1e-9);
    }

    #[test]
    fn from_flat_rejects_out_of_range_indices() {
        assert!(TriMesh::from_flat(&[0.0; 9], &[0, 1, 3]).is_none());
        assert!(TriMesh::from_flat(&[0.0; 8], &[0, 1, 2]).is_none());
        assert_eq!(TriMesh::from_flat(&[0.0; 9], &[0, 1, 2]).unwrap().triangle_count(), 1);
    }

    #[test]
    fn empty_mesh_has_empty_bounds() {
        let m = TriMesh::default();
        assert!(m.bounds().is_empty());
        assert_eq!(m.area(), 0.0);
    }
}
