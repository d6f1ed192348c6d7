//! Garments exported one object per panel (CLO3D, Marvelous Designer, game asset packs):
//! glTF meshes whose open boundaries meet vertex to vertex are one sewn garment, and are
//! read as one [`GltfMesh`] whose [`GltfMesh::parts`] keep each object's name, material and
//! extras (the graded file writes them back as separate objects).
//!
//! Two meshes are sewn when at least [`MIN_SEAM_VERTICES`] boundary vertices of one lie
//! within [`SEW_TOLERANCE`] of boundary vertices of the other, and they declare the same
//! layer (`extras.layer`, or none). Sewn vertices are snapped to one position, so the
//! transfer's weld joins them into seams; vertices that are not on both boundaries are left
//! alone (a pocket lying on a panel stays a separate surface).

use std::collections::HashMap;
use std::ops::Range;

use glam::Vec3;
use regrade_core::mesh::{topology, weld};
use regrade_core::TriMesh;

use crate::gltf_read::GltfMesh;

/// Boundary vertices of two meshes closer than this (metres) are sewn together.
pub const SEW_TOLERANCE: f32 = 1e-4;
/// Shared boundary vertices from which two meshes count as sewn (one seam edge).
pub const MIN_SEAM_VERTICES: usize = 2;

/// One glTF object of a sewn garment: its vertices are `vertices` of the garment's mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshPart {
    pub name: String,
    pub vertices: Range<u32>,
    pub material: Option<String>,
    pub material_color: Option<[f32; 4]>,
    pub extras: Option<serde_json::Value>,
}

/// The garment meshes after sewing, and one line per sewn garment saying what was joined.
#[derive(Clone, Debug)]
pub struct Sewn {
    pub meshes: Vec<GltfMesh>,
    pub notes: Vec<String>,
}

/// Per vertex of `mesh`: whether it lies on an open boundary (coincident copies welded).
fn boundary_vertices(mesh: &TriMesh) -> Vec<bool> {
    let welded = weld(mesh, None, 1e-6);
    let boundary = topology(&welded.mesh).boundary;
    welded.welded_from.iter().map(|&w| boundary[w as usize]).collect()
}

fn declared_layer(mesh: &GltfMesh) -> Option<String> {
    mesh.extras.as_ref()?.get("layer").map(|l| l.to_string())
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// The longest common prefix of the names, without trailing separators or digits; the first
/// name and the count when they share none.
fn sewn_name(names: &[&str]) -> String {
    let first = names[0];
    let mut length = first.len();
    for name in &names[1..] {
        length = first.char_indices().zip(name.chars()).take_while(|((_, a), b)| a == b).map(|((i, a), _)| i + a.len_utf8()).last().unwrap_or(0).min(length);
    }
    let prefix = first[..length].trim_end_matches(|c: char| !c.is_alphabetic());
    if prefix.chars().count() >= 2 {
        prefix.to_owned()
    } else {
        format!("{first} and {} sewn parts", names.len() - 1)
    }
}

/// Sews garment meshes whose boundaries meet (module header). Meshes that meet no other
/// come back as they were, in their order; a sewn garment takes the place of its first part.
pub fn sew_garment_meshes(meshes: Vec<GltfMesh>) -> Sewn {
    if meshes.len() < 2 {
        return Sewn { meshes, notes: Vec::new() };
    }
    // Every boundary vertex of every mesh, welded across meshes at the sewing tolerance.
    let mut owner: Vec<(usize, u32)> = Vec::new();
    let mut points: Vec<Vec3> = Vec::new();
    for (m, mesh) in meshes.iter().enumerate() {
        for (v, on_boundary) in boundary_vertices(&mesh.mesh).into_iter().enumerate() {
            if on_boundary {
                owner.push((m, v as u32));
                points.push(mesh.mesh.positions[v]);
            }
        }
    }
    let welded = weld(&TriMesh::new(points, Vec::new()), None, SEW_TOLERANCE);
    let mut at_point: HashMap<u32, Vec<usize>> = HashMap::new();
    for (k, &w) in welded.welded_from.iter().enumerate() {
        at_point.entry(w).or_default().push(k);
    }
    // Shared boundary points per pair of meshes.
    let mut shared: HashMap<(usize, usize), usize> = HashMap::new();
    for members in at_point.values() {
        let mut present: Vec<usize> = members.iter().map(|&k| owner[k].0).collect();
        present.sort_unstable();
        present.dedup();
        for (i, &a) in present.iter().enumerate() {
            for &b in &present[i + 1..] {
                *shared.entry((a, b)).or_default() += 1;
            }
        }
    }
    let mut parent: Vec<usize> = (0..meshes.len()).collect();
    let mut seams = vec![0usize; meshes.len()];
    let mut pairs: Vec<(&(usize, usize), &usize)> = shared.iter().collect();
    pairs.sort_unstable();
    for (&(a, b), &count) in pairs {
        if count >= MIN_SEAM_VERTICES && declared_layer(&meshes[a]) == declared_layer(&meshes[b]) {
            let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
            if ra != rb {
                parent[ra.max(rb)] = ra.min(rb);
            }
            seams[a] += 1;
        }
    }
    let roots: Vec<usize> = (0..meshes.len()).map(|m| find(&mut parent, m)).collect();
    if roots.iter().enumerate().all(|(m, &r)| r == m) {
        return Sewn { meshes, notes: Vec::new() };
    }
    // Snap each point where parts of one garment meet to one position, their first copy's
    // (points of a single mesh stay: two close vertices of one panel are no seam).
    let mut meshes = meshes;
    for members in at_point.values() {
        let mut first_of_garment: HashMap<usize, (usize, Vec3)> = HashMap::new();
        for &k in members {
            let (m, v) = owner[k];
            let (first_mesh, p) = *first_of_garment.entry(roots[m]).or_insert((m, meshes[m].mesh.positions[v as usize]));
            if first_mesh != m {
                meshes[m].mesh.positions[v as usize] = p;
            }
        }
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut group_of_root: HashMap<usize, usize> = HashMap::new();
    for (m, &r) in roots.iter().enumerate() {
        let g = *group_of_root.entry(r).or_insert_with(|| {
            groups.push(Vec::new());
            groups.len() - 1
        });
        groups[g].push(m);
    }
    let mut slots: Vec<Option<GltfMesh>> = meshes.into_iter().map(Some).collect();
    let mut out = Vec::with_capacity(groups.len());
    let mut notes = Vec::new();
    for group in groups {
        if group.len() == 1 {
            out.extend(slots[group[0]].take());
            continue;
        }
        let parts: Vec<GltfMesh> = group.iter().filter_map(|&m| slots[m].take()).collect();
        let names: Vec<&str> = parts.iter().map(|p| p.name.as_str()).collect();
        let name = sewn_name(&names);
        let seam_count: usize = group.iter().map(|&m| seams[m]).sum();
        notes.push(format!(
            "garment '{name}': sewn from {} objects ({}) along {seam_count} seams where their edges meet within {:.1} mm",
            parts.len(),
            names.join(", "),
            SEW_TOLERANCE * 1000.0
        ));
        out.push(join(name, parts));
    }
    Sewn { meshes: out, notes }
}

/// One mesh of the parts, in order: positions and triangles concatenated; texture
/// coordinates and skin influences kept when every part has them.
fn join(name: String, parts: Vec<GltfMesh>) -> GltfMesh {
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    let mut uv = parts.iter().all(|p| p.uv.is_some()).then(Vec::new);
    let same_skin = parts.iter().all(|p| p.skin == parts[0].skin);
    let mut influences = (same_skin && parts.iter().all(|p| p.influences.is_some())).then(Vec::new);
    let mut records = Vec::with_capacity(parts.len());
    for part in &parts {
        let base = positions.len() as u32;
        positions.extend_from_slice(&part.mesh.positions);
        triangles.extend(part.mesh.triangles.iter().map(|t| t.map(|v| v + base)));
        if let (Some(all), Some(own)) = (uv.as_mut(), part.uv.as_ref()) {
            all.extend_from_slice(own);
        }
        if let (Some(all), Some(own)) = (influences.as_mut(), part.influences.as_ref()) {
            all.extend_from_slice(own);
        }
        records.push(MeshPart {
            name: part.name.clone(),
            vertices: base..positions.len() as u32,
            material: part.material.clone(),
            material_color: part.material_color,
            extras: part.extras.clone(),
        });
    }
    let first = &parts[0];
    GltfMesh {
        name,
        mesh: TriMesh::new(positions, triangles),
        uv,
        skin: if same_skin { first.skin } else { None },
        influences,
        material: first.material.clone(),
        material_color: first.material_color,
        extras: first.extras.clone(),
        parts: records,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit square panel of 2×2 quads in the plane z = 0, shifted by `x`.
    fn panel(name: &str, x: f32) -> GltfMesh {
        let positions: Vec<Vec3> = (0..9).map(|i| Vec3::new(x + (i % 3) as f32 * 0.5, (i / 3) as f32 * 0.5, 0.0)).collect();
        let mut triangles = Vec::new();
        for r in 0..2u32 {
            for c in 0..2u32 {
                let a = 3 * r + c;
                triangles.push([a, a + 1, a + 4]);
                triangles.push([a, a + 4, a + 3]);
            }
        }
        GltfMesh {
            name: name.into(),
            mesh: TriMesh::new(positions, triangles),
            uv: None,
            skin: None,
            influences: None,
            material: Some(format!("{name}-cloth")),
            material_color: None,
            extras: None,
            parts: Vec::new(),
        }
    }

    #[test]
    fn panels_meeting_along_an_edge_are_one_garment_and_keep_their_parts() {
        let mut right = panel("shirt-back", 1.0);
        // Exported seams are rarely bit-exact.
        right.mesh.positions.iter_mut().for_each(|p| *p += Vec3::splat(3e-5));
        let sewn = sew_garment_meshes(vec![panel("shirt-front", 0.0), right, panel("scarf", 5.0)]);
        assert_eq!(sewn.meshes.len(), 2, "the shirt's panels sewn, the scarf alone");
        let shirt = &sewn.meshes[0];
        assert_eq!(shirt.name, "shirt");
        assert_eq!(shirt.parts.iter().map(|p| p.name.as_str()).collect::<Vec<_>>(), ["shirt-front", "shirt-back"]);
        assert_eq!(shirt.parts[1].vertices, 9..18);
        assert_eq!(shirt.parts[1].material.as_deref(), Some("shirt-back-cloth"));
        // The three vertices of the shared edge now coincide exactly: one welded surface.
        let welded = weld(&shirt.mesh, None, 1e-6);
        assert_eq!(welded.mesh.vertex_count(), 15);
        assert!(topology(&welded.mesh).is_edge_manifold());
        assert_eq!(sewn.meshes[1].name, "scarf");
        assert!(sewn.meshes[1].parts.is_empty());
        assert!(sewn.notes[0].contains("sewn from 2 objects"), "{:?}", sewn.notes);
    }

    #[test]
    fn panels_that_touch_at_a_corner_or_sit_on_different_layers_stay_apart() {
        let mut corner = panel("b", 1.0);
        corner.mesh.positions.iter_mut().for_each(|p| p.y += 1.0);
        assert_eq!(sew_garment_meshes(vec![panel("a", 0.0), corner]).meshes.len(), 2, "one shared corner is no seam");
        let mut outer = panel("coat", 1.0);
        outer.extras = Some(serde_json::json!({ "layer": 2 }));
        let sewn = sew_garment_meshes(vec![panel("shirt", 0.0), outer]);
        assert_eq!(sewn.meshes.len(), 2, "declared layers are kept apart");
        assert!(sewn.notes.is_empty());
    }
}
