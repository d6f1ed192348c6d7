//! The garment layers of a job: the source's garment meshes plus separate garment files,
//! ordered inner to outer (§5.4) by `extras.layer` when given, else by which lies outside
//! which where they overlap, then by their mean distance to the source body.

use glam::DVec3;
use regrade_core::spatial::Bvh;
use regrade_core::{Garment, TriMesh};
use regrade_formats::{sew_garment_meshes, DressedCharacter, GltfMesh, GltfScene, MeshPart};

/// One source garment with what the output keeps of its glTF mesh (material, extras).
#[derive(Clone, Debug)]
pub struct JobGarment {
    pub garment: Garment,
    pub material: Option<String>,
    pub material_color: Option<[f32; 4]>,
    pub extras: Option<serde_json::Value>,
    /// The unit of the file's texture coordinates per metre (1 for metres, 100 for
    /// centimetres, …): `garment.uv` is in metres, the output's in the file's unit.
    pub uv_unit: f32,
    /// The file's texture coordinates when they are no sewing pattern at true scale (a texture
    /// atlas): written back unchanged, while `garment.uv` holds the islands at true scale
    /// that the patterns are graded from.
    pub texture_uv: Option<Vec<glam::Vec2>>,
    /// The glTF objects the garment was sewn from (`regrade_formats::sewing`), written back
    /// as separate objects; empty for a garment of one object.
    pub parts: Vec<MeshPart>,
}

impl JobGarment {
    /// A garment without material or extras.
    pub fn new(garment: Garment) -> JobGarment {
        JobGarment { garment, material: None, material_color: None, extras: None, uv_unit: 1.0, texture_uv: None, parts: Vec::new() }
    }
}

fn from_mesh(mesh: &GltfMesh) -> JobGarment {
    let garment = Garment::new(mesh.name.clone(), mesh.mesh.clone());
    JobGarment {
        garment: match &mesh.uv {
            Some(uv) => garment.with_uv(uv.clone()),
            None => garment,
        },
        material: mesh.material.clone(),
        material_color: mesh.material_color,
        extras: mesh.extras.clone(),
        uv_unit: 1.0,
        texture_uv: None,
        parts: mesh.parts.clone(),
    }
}

/// Garments from glTF meshes, objects whose edges meet sewn into one garment; `notes` gets
/// a line per sewn garment.
fn sewn_garments(meshes: Vec<GltfMesh>, notes: &mut Vec<String>) -> Vec<JobGarment> {
    let sewn = sew_garment_meshes(meshes.into_iter().filter(|m| m.mesh.triangle_count() > 0).collect());
    notes.extend(sewn.notes);
    sewn.meshes.iter().map(from_mesh).collect()
}

/// The garments a dressed source character wears.
pub fn garments_of(dressed: &DressedCharacter, notes: &mut Vec<String>) -> Vec<JobGarment> {
    sewn_garments(dressed.garment_meshes.clone(), notes)
}

/// Every mesh of a garment file is a garment (skinned or not).
pub(crate) fn garments_of_scene(scene: GltfScene, notes: &mut Vec<String>) -> Vec<JobGarment> {
    sewn_garments(scene.meshes, notes)
}

fn declared_layer(g: &JobGarment) -> Option<f64> {
    g.extras.as_ref()?.get("layer")?.as_f64()
}

fn mean_distance(bvh: &Bvh, mesh: &TriMesh) -> f64 {
    let step = (mesh.positions.len() / 500).max(1);
    let distances: Vec<f64> = mesh
        .positions
        .iter()
        .step_by(step)
        .filter_map(|p| bvh.closest_point(p.as_dvec3()).map(|c| c.distance_squared.sqrt()))
        .collect();
    distances.iter().sum::<f64>() / distances.len().max(1) as f64
}

/// Where two garments overlap (a vertex of one within this of the other's surface, metres),
/// the one farther from the body there is the outer.
const OVERLAP: f64 = 0.03;

/// Whether garment `a` lies outside garment `b` where they overlap: of `a`'s sampled vertices
/// near `b`'s surface, more are farther from the body than that surface than nearer.
fn outside_of(body: &Bvh, a: &TriMesh, b: &Bvh) -> bool {
    let step = (a.positions.len() / 300).max(1);
    let distance = |p: DVec3| body.closest_point(p).map_or(0.0, |c| c.distance_squared.sqrt());
    let (mut outer, mut inner) = (0, 0);
    for p in a.positions.iter().step_by(step).map(|p| p.as_dvec3()) {
        let Some(near) = b.closest_point_within(p, OVERLAP) else { continue };
        match distance(p) - distance(near.point) {
            d if d > 5e-4 => outer += 1,
            d if d < -5e-4 => inner += 1,
            _ => {}
        }
    }
    outer >= 3 && outer > inner
}

/// Sorts inner to outer: declared layers first by their number; then a garment lying outside
/// more of the others where they overlap goes later (buttons on a dress, whose skirt is far
/// from the body, are still outside it); then by mean distance to the body.
/// `body` is the source body's tree.
pub(crate) fn order_inner_to_outer(garments: &mut [JobGarment], body: &Bvh) {
    let bvh = body;
    let undeclared: Vec<usize> = (0..garments.len()).filter(|&i| declared_layer(&garments[i]).is_none()).collect();
    let mut outside_count = vec![0usize; garments.len()];
    if undeclared.len() > 1 {
        let bvhs: Vec<Bvh> = undeclared.iter().map(|&i| Bvh::of_mesh(&garments[i].garment.mesh)).collect();
        for (x, &i) in undeclared.iter().enumerate() {
            outside_count[i] = (0..undeclared.len()).filter(|&y| y != x && outside_of(bvh, &garments[i].garment.mesh, &bvhs[y])).count();
        }
    }
    let mut keyed: Vec<(f64, usize, f64, usize)> = garments
        .iter()
        .enumerate()
        .map(|(i, g)| (declared_layer(g).unwrap_or(f64::INFINITY), outside_count[i], mean_distance(bvh, &g.garment.mesh), i))
        .collect();
    keyed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.total_cmp(&b.2)).then(a.3.cmp(&b.3)));
    let sorted: Vec<JobGarment> = keyed.iter().map(|&(_, _, _, i)| garments[i].clone()).collect();
    garments.clone_from_slice(&sorted);
}
