//! Triangle meshes and their basic measures.

mod measure;
mod trimesh;

pub use measure::{Aabb, MeshSummary};
pub use trimesh::TriMesh;
