//! A garment layer made ready for the transfer: its input checked, its coincident vertices
//! welded (the two sides of each seam become one vertex), its topology, and its feature
//! vertices: boundaries and seams, which keep their place on the body (the strong α of §5.2).

use glam::DVec3;

use super::{TransferError, INTERNAL_PER_METRE};
use crate::character::Garment;
use crate::mesh::{topology, weld, TopologyInfo, TriMesh, Welded};

/// The welded garment of one layer.
pub(super) struct PreparedGarment {
    pub welded: Welded,
    pub topology: TopologyInfo,
    /// Boundary or seam vertex (welded).
    pub feature_vertex: Vec<bool>,
    /// Welded source positions, internal units.
    pub source: Vec<DVec3>,
}

/// Index and finiteness checks of an input mesh.
pub(super) fn check_mesh(mesh: &TriMesh, what: &str) -> Result<(), TransferError> {
    let n = mesh.vertex_count();
    if mesh.triangles.iter().any(|t| t.iter().any(|&i| i as usize >= n)) {
        return Err(TransferError::BadInput(format!("{what}: triangle index out of range")));
    }
    if mesh.positions.iter().any(|p| !p.is_finite()) {
        return Err(TransferError::BadInput(format!("{what}: non-finite vertex position")));
    }
    Ok(())
}

/// Checks, welds and analyses one garment layer; seams are the welded UV seams and the
/// garment's own `seam_vertices`.
pub(super) fn prepare_garment(garment: &Garment, weld_tolerance: f32) -> Result<PreparedGarment, TransferError> {
    check_mesh(&garment.mesh, &format!("garment {:?}", garment.name))?;
    if garment.mesh.triangle_count() == 0 {
        return Err(TransferError::BadInput(format!("garment {:?} has no triangles", garment.name)));
    }
    if let Some(uv) = &garment.uv {
        if uv.len() != garment.mesh.vertex_count() {
            return Err(TransferError::BadInput(format!("garment {:?}: uv count differs from vertex count", garment.name)));
        }
    }
    let welded = weld(&garment.mesh, garment.uv.as_deref(), weld_tolerance);
    let topology = topology(&welded.mesh);
    if !topology.is_edge_manifold() {
        return Err(TransferError::NonManifold { garment: garment.name.clone(), edges: topology.non_manifold_edges });
    }
    let mut feature_vertex = topology.boundary.clone();
    for &v in &welded.seam_vertices {
        feature_vertex[v as usize] = true;
    }
    for &v in &garment.seam_vertices {
        if let Some(&w) = welded.welded_from.get(v as usize) {
            feature_vertex[w as usize] = true;
        }
    }
    let source = welded.mesh.positions.iter().map(|p| p.as_dvec3() * INTERNAL_PER_METRE).collect();
    Ok(PreparedGarment { welded, topology, feature_vertex, source })
}
