//! Reading glTF 2.0 (`.glb`, or `.gltf` with embedded / data-URI buffers) into triangle meshes.
//!
//! Each glTF mesh becomes one [`GltfMesh`]: all its triangle primitives concatenated, with
//! the node's world transform applied, so positions are in the scene's frame (metres, Y up).

use glam::{Mat4, Vec3};
use regrade_core::TriMesh;

use crate::FormatError;

/// One mesh of a glTF scene, in world coordinates.
#[derive(Clone, Debug)]
pub struct GltfMesh {
    /// The mesh's name, else its node's name, else `mesh<index>`.
    pub name: String,
    pub mesh: TriMesh,
    /// Whether the node carrying the mesh has a skin.
    pub skinned: bool,
}

/// The meshes of a glTF scene.
#[derive(Clone, Debug, Default)]
pub struct GltfScene {
    pub meshes: Vec<GltfMesh>,
}

/// Reads a glTF 2.0 asset from its bytes.
pub fn read_gltf(bytes: &[u8]) -> Result<GltfScene, FormatError> {
    let (document, buffers, _images) = gltf::import_slice(bytes).map_err(|e| FormatError::BadGltf(e.to_string()))?;
    let scene = document
        .default_scene()
        .or_else(|| document.scenes().next())
        .ok_or_else(|| FormatError::Unsupported("the file has no scene".into()))?;
    let mut meshes = Vec::new();
    for node in scene.nodes() {
        collect_meshes(&node, Mat4::IDENTITY, &buffers, &mut meshes)?;
    }
    Ok(GltfScene { meshes })
}

fn collect_meshes(
    node: &gltf::Node,
    parent: Mat4,
    buffers: &[gltf::buffer::Data],
    out: &mut Vec<GltfMesh>,
) -> Result<(), FormatError> {
    let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
    if let Some(mesh) = node.mesh() {
        let mut positions: Vec<Vec3> = Vec::new();
        let mut triangles: Vec<[u32; 3]> = Vec::new();
        for primitive in mesh.primitives() {
            if primitive.mode() != gltf::mesh::Mode::Triangles {
                return Err(FormatError::Unsupported(format!(
                    "mesh '{}' has a {:?} primitive; only triangles are supported",
                    mesh.name().unwrap_or(""),
                    primitive.mode()
                )));
            }
            let reader = primitive.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
            let Some(points) = reader.read_positions() else { continue };
            let base = positions.len() as u32;
            // A skinned mesh's vertices are in its bind pose; glTF ignores the node transform
            // of a skinned mesh, so only unskinned meshes are moved to world space here.
            let transform = if node.skin().is_some() { Mat4::IDENTITY } else { world };
            positions.extend(points.map(|p| transform.transform_point3(Vec3::from(p))));
            let count = positions.len() as u32 - base;
            let indices: Vec<u32> = match reader.read_indices() {
                Some(indices) => indices.into_u32().collect(),
                None => (0..count).collect(),
            };
            if indices.len() % 3 != 0 {
                return Err(FormatError::BadGltf(format!("mesh '{}': index count is not a multiple of 3", mesh.name().unwrap_or(""))));
            }
            for t in indices.chunks_exact(3) {
                if t.iter().any(|&i| i >= count) {
                    return Err(FormatError::BadGltf(format!("mesh '{}': index past the vertex count", mesh.name().unwrap_or(""))));
                }
                triangles.push([base + t[0], base + t[1], base + t[2]]);
            }
        }
        let name = mesh
            .name()
            .or(node.name())
            .map(str::to_owned)
            .unwrap_or_else(|| format!("mesh{}", mesh.index()));
        out.push(GltfMesh { name, mesh: TriMesh::new(positions, triangles), skinned: node.skin().is_some() });
    }
    for child in node.children() {
        collect_meshes(&child, world, buffers, out)?;
    }
    Ok(())
}
