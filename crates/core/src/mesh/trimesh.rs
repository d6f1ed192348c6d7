//! An indexed triangle mesh: flat positions and triangle vertex indices.

use glam::Vec3;

/// An indexed triangle mesh. Positions are in metres.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    pub fn new(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Self {
        Self { positions, triangles }
    }

    /// Builds a mesh from flat arrays (`xyz xyz …`, `abc abc …`), the layout used at every
    /// boundary of the crate. Returns `None` when the lengths are not multiples of three or
    /// an index is out of range.
    pub fn from_flat(positions: &[f32], indices: &[u32]) -> Option<Self> {
        if positions.len() % 3 != 0 || indices.len() % 3 != 0 {
            return None;
        }
        let vertex_count = positions.len() / 3;
        if indices.iter().any(|&i| i as usize >= vertex_count) {
            return None;
        }
        Some(Self {
            positions: positions.chunks_exact(3).map(|p| Vec3::new(p[0], p[1], p[2])).collect(),
            triangles: indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
        })
    }

    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The three corner positions of triangle `t`.
    pub fn corners(&self, t: usize) -> [Vec3; 3] {
        let [a, b, c] = self.triangles[t];
        [self.positions[a as usize], self.positions[b as usize], self.positions[c as usize]]
    }
}
