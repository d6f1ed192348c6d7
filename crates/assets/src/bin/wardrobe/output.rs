//! Writes a garment as GLB: one glTF mesh per layer (split at the seams: every panel has its
//! own vertices), NORMAL (area-weighted over the welded surface, so seams shade smoothly),
//! TEXCOORD_0 = the sewing pattern in metres, u32 indices, a named material, and mesh extras
//! naming the garment, its panels (vertex and triangle ranges, measured stretch), its seams,
//! its layer index and its design numbers.

use std::collections::BTreeMap;

use glam::DVec3;
use serde_json::{json, Value};

use crate::error::WardrobeError;
use crate::flatten::Flattened;
use crate::garments::{Garment, Layer};
use glam::Vec2;
use regrade_formats::{write_glb, GlbMaterial, GlbMesh, GlbScene};
use crate::panels::SplitMesh;

/// Smooth normals over the seams: vertices with the same key (one 3D point) share one.
fn smooth_normals(mesh: &SplitMesh) -> Vec<DVec3> {
    let mut group: BTreeMap<(usize, usize), usize> = BTreeMap::new();
    let groups: Vec<usize> = mesh.keys.iter().map(|k| { let next = group.len(); *group.entry(*k).or_insert(next) }).collect();
    let sums = regrade_core::mesh::normal_sums(&mesh.positions, &mesh.triangles, group.len(), |v| groups[v as usize]);
    groups.iter().map(|&g| sums[g].normalize_or(DVec3::Y)).collect()
}

pub fn layer_mesh(garment: &Garment, index: usize, layer: &Layer, mesh: &SplitMesh, flat: &Flattened) -> GlbMesh {
    let panels: Vec<Value> = mesh
        .panels
        .iter()
        .zip(&flat.stretch)
        .map(|((name, vertices, triangles), s)| {
            json!({
                "name": name,
                "first_vertex": vertices.start,
                "vertex_count": vertices.len(),
                "first_triangle": triangles.start,
                "triangle_count": triangles.len(),
                "l2_stretch": s.l2,
                "l2_stretch_normalised": s.l2_normalised,
            })
        })
        .collect();
    let seams: Vec<Value> = layer.seams.iter().map(|s| json!({ "name": s.name, "panels": s.panels })).collect();
    GlbMesh {
        name: layer.name.clone(),
        positions: mesh.positions.iter().map(|p| p.as_vec3()).collect(),
        normals: smooth_normals(mesh).iter().map(|n| n.as_vec3()).collect(),
        uvs: Some(flat.uv.iter().map(|p| Vec2::new(p.x as f32, p.y as f32)).collect()),
        skin: None,
        triangles: mesh.triangles.clone(),
        material: GlbMaterial { name: layer.material.0.clone(), base_color: layer.material.1, metallic: 0.0, roughness: 0.85, double_sided: true },
        node_extras: None,
        extras: Some(json!({
            "garment": garment.id,
            "name": garment.name,
            "layer": index,
            "layer_name": layer.name,
            "panels": panels,
            "seams": seams,
            "design": layer.design,
            "uv_units": "m",
        })),
    }
}

/// The garment's layers as one `.glb` (u32 indices, as the wardrobe's files promise).
pub fn write(garment: &Garment, meshes: Vec<GlbMesh>) -> Result<Vec<u8>, WardrobeError> {
    Ok(write_glb(&GlbScene {
        name: garment.name.clone(),
        copyright: Some("CC0: Regrade wardrobe, modelled on the MakeHuman (anny 0.6.2) source woman".into()),
        extras: Some(json!({ "garment": garment.id, "character": "woman", "units": "m", "up": "+Y", "forward": "+Z" })),
        skeleton: None,
        meshes,
        wide_indices: true,
    })?)
}
