//! Triangle meshes, their basic measures and their topology.

mod fast_hash;
mod measure;
mod topology;
mod trimesh;

pub use fast_hash::{FastHasher, FastMap};
pub use measure::{normal_sums, signed_volume, triangle_area, vertex_normals, Aabb, MeshSummary};
pub use topology::{topology, triangle_normals_and_areas, triangles_by_edge, triangles_wound_against_their_piece, unique_edges, weld, TopologyInfo, Welded};
pub use trimesh::TriMesh;
