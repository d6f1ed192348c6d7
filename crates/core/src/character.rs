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

    /// Garment with its pattern coordinates.
    pub fn with_uv(mut self, uv: Vec<Vec2>) -> Self {
        self.uv = Some(uv);
        self
    }
}
