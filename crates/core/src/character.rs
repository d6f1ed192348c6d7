//! The inputs of a transfer: characters (body + skeleton) and garment layers.
//!
//! Everything here is in metres, Y up, as glTF gives it. The transfer converts to its
//! internal unit (centimetres, see `transfer`) on entry and back on exit.

use glam::Vec2;

use crate::mesh::TriMesh;
use crate::skeleton::Skeleton;

/// Up to four skin influences per body vertex: (joint index, weight).
pub type SkinWeights = [(u16, f32); 4];

/// A character in rest pose: a closed body mesh and its skeleton.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Character {
    /// Closed, outward-wound triangle mesh (metres). Characters that are compared must share
    /// its topology for the identity correspondence.
    pub body: TriMesh,
    pub skeleton: Skeleton,
    /// Optional skin weights per body vertex (for a skeleton-driven correspondence and for
    /// skinning the result; unused by the identity correspondence).
    pub skin_weights: Option<Vec<SkinWeights>>,
}

impl Character {
    pub fn new(body: TriMesh, skeleton: Skeleton) -> Self {
        Self { body, skeleton, skin_weights: None }
    }

    /// From the flat arrays the bindings hand over: body positions `xyz…` (metres) and
    /// triangle indices, joint names, parent indices (−1 for none) and joint positions
    /// `xyz…` (metres). `None` when lengths or indices are inconsistent.
    pub fn from_flat(
        positions: &[f32],
        indices: &[u32],
        joint_names: &[String],
        joint_parents: &[i32],
        joint_positions: &[f32],
    ) -> Option<Self> {
        Some(Self::new(
            TriMesh::from_flat(positions, indices)?,
            Skeleton::from_flat(joint_names, joint_parents, joint_positions)?,
        ))
    }
}

/// One garment layer as authored: the mesh may be split at UV seams (one vertex per pattern
/// corner); the transfer welds it and reports positions for these same vertices.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Garment {
    pub name: String,
    /// The garment surface on the source character (metres).
    pub mesh: TriMesh,
    /// Per-vertex pattern coordinates in metres (the source 2D patterns), if any. Vertices
    /// that weld together but carry different UVs mark seams.
    pub uv: Option<Vec<Vec2>>,
    /// Extra seam vertices (indices into `mesh`) known to the caller, e.g. from material
    /// boundaries; merged with the seams found from the UVs.
    pub seam_vertices: Vec<u32>,
}

impl Garment {
    pub fn new(name: impl Into<String>, mesh: TriMesh) -> Self {
        Self { name: name.into(), mesh, uv: None, seam_vertices: Vec::new() }
    }

    /// From flat arrays: positions `xyz…` (metres), indices, optional UVs `uv…` (metres).
    pub fn from_flat(name: impl Into<String>, positions: &[f32], indices: &[u32], uv: Option<&[f32]>) -> Option<Self> {
        let mesh = TriMesh::from_flat(positions, indices)?;
        let uv = match uv {
            Some(uv) if uv.len() == 2 * mesh.vertex_count() => Some(uv.chunks_exact(2).map(|c| Vec2::new(c[0], c[1])).collect()),
            Some(_) => return None,
            None => None,
        };
        Some(Self { name: name.into(), mesh, uv, seam_vertices: Vec::new() })
    }

    /// Garment with its pattern coordinates.
    pub fn with_uv(mut self, uv: Vec<Vec2>) -> Self {
        self.uv = Some(uv);
        self
    }
}
