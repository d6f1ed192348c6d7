//! Loading the MPFB2 data a character needs, and checking it is what DATA.md describes:
//! `3dobjs/base.obj` (19158 vertices; group `body` = vertices 0–13379 in 13378 quads;
//! `helper-skirt` 720 and `helper-tights` 2674 vertices among the helpers 13380–19149; 125
//! joint cubes of 8 vertices; `joint-ground` = the last 8 vertices), the game_engine rig (53
//! bones) and its weights, and the macro targets.

use std::collections::BTreeMap;
use std::path::Path;

use crate::group_mesh::{extract_group, GroupMesh};
use crate::morph::TargetLibrary;
use crate::obj_read::{parse_obj, ObjMesh};
use crate::rig_read::{parse_rig, parse_skin_weights, Rig, SkinWeights};
use crate::vertex_normals::vertex_normals;
use crate::AssetError;

pub const BODY: &str = "body";
pub const HELPER_SKIRT: &str = "helper-skirt";
pub const HELPER_TIGHTS: &str = "helper-tights";
pub const RIG_NAME: &str = "game_engine";

/// DATA.md's facts about the base mesh.
const VERTEX_COUNT: usize = 19158;
const BODY_VERTICES: u32 = 13380;
const BODY_QUADS: usize = 13378;
const HELPERS_END: u32 = 19150;
const SKIRT_VERTICES: usize = 720;
const TIGHTS_VERTICES: usize = 2674;
const RIG_BONES: usize = 53;
const JOINT_CUBES: usize = 125;

pub struct MpfbData {
    pub obj: ObjMesh,
    /// Triangulated groups, wound counter-clockwise seen from outside (see [`load`]).
    pub body: GroupMesh,
    pub skirt: GroupMesh,
    pub tights: GroupMesh,
    /// Joint cube group name → its 8 vertices.
    pub cubes: BTreeMap<String, Vec<u32>>,
    pub rig: Rig,
    pub weights: SkinWeights,
    pub targets: TargetLibrary,
}

fn read_text(path: &Path) -> Result<String, AssetError> {
    std::fs::read_to_string(path).map_err(AssetError::io(path))
}

fn check(condition: bool, message: impl FnOnce() -> String) -> Result<(), AssetError> {
    if condition {
        Ok(())
    } else {
        Err(AssetError::DataMismatch(message()))
    }
}

/// Signed volume of a triangle mesh (divergence theorem).
fn signed_volume(positions: &[glam::DVec3], triangles: &[[u32; 3]]) -> f64 {
    regrade_core::mesh::signed_volume(triangles.iter().map(|t| t.map(|i| positions[i as usize])))
}

/// Whether a helper's triangles face the same way as the body under it: the sum over the
/// helper's vertices of its normal · the normal of the nearest body vertex is positive.
fn faces_like_body(obj: &ObjMesh, body: &GroupMesh, helper: &GroupMesh) -> bool {
    let body_positions = body.positions_from(&obj.positions);
    let body_normals = vertex_normals(&body_positions, &body.triangles);
    let helper_positions = helper.positions_from(&obj.positions);
    let helper_normals = vertex_normals(&helper_positions, &helper.triangles);
    let agreement: f64 = helper_positions
        .iter()
        .zip(&helper_normals)
        .map(|(p, n)| {
            let nearest = (0..body_positions.len()).min_by(|&a, &b| p.distance_squared(body_positions[a]).total_cmp(&p.distance_squared(body_positions[b]))).unwrap_or(0);
            n.dot(body_normals[nearest])
        })
        .sum();
    agreement > 0.0
}

/// Loads and checks the data under `<…>/anny/data/mpfb2`.
pub fn load(mpfb2: &Path) -> Result<MpfbData, AssetError> {
    let obj_path = mpfb2.join("3dobjs/base.obj");
    let obj = parse_obj(&read_text(&obj_path)?, &obj_path.display().to_string())?;
    check(obj.positions.len() == VERTEX_COUNT, || format!("base.obj has {} vertices, not {VERTEX_COUNT}", obj.positions.len()))?;

    let body_vertices = obj.group_vertices(BODY);
    check(body_vertices.len() == BODY_VERTICES as usize && body_vertices.last() == Some(&(BODY_VERTICES - 1)), || {
        format!("group body has {} vertices, up to {:?}; DATA.md says 0–{}", body_vertices.len(), body_vertices.last(), BODY_VERTICES - 1)
    })?;
    let body_faces: Vec<_> = obj.group_faces(BODY).collect();
    check(body_faces.len() == BODY_QUADS && body_faces.iter().all(|f| f.vertices.len() == 4), || format!("group body has {} faces, not {BODY_QUADS} quads", body_faces.len()))?;
    for (name, expected) in [(HELPER_SKIRT, SKIRT_VERTICES), (HELPER_TIGHTS, TIGHTS_VERTICES)] {
        let v = obj.group_vertices(name);
        check(v.len() == expected, || format!("group {name} has {} vertices, not {expected}", v.len()))?;
        check(v.first().is_some_and(|&f| f >= BODY_VERTICES) && v.last().is_some_and(|&l| l < HELPERS_END), || format!("group {name} is not among the helper vertices"))?;
    }
    let mut cubes = BTreeMap::new();
    for name in obj.groups.iter().filter(|g| g.starts_with("joint-")) {
        let v = obj.group_vertices(name);
        check(v.len() == 8, || format!("joint cube {name} has {} vertices, not 8", v.len()))?;
        cubes.insert(name.clone(), v);
    }
    check(cubes.len() == JOINT_CUBES, || format!("{} joint cubes, not {JOINT_CUBES}", cubes.len()))?;
    check(cubes.get("joint-ground") == Some(&(HELPERS_END..VERTEX_COUNT as u32).collect()), || "joint-ground is not the last 8 vertices".into())?;

    // Wind the body outward (positive volume); the helpers like the body under them.
    let body = extract_group(&obj, BODY, false)?;
    let body = if signed_volume(&body.positions_from(&obj.positions), &body.triangles) < 0.0 { extract_group(&obj, BODY, true)? } else { body };
    let mut helpers = Vec::new();
    for name in [HELPER_SKIRT, HELPER_TIGHTS] {
        let helper = extract_group(&obj, name, false)?;
        helpers.push(if faces_like_body(&obj, &body, &helper) { helper } else { extract_group(&obj, name, true)? });
    }
    let tights = helpers.pop().ok_or_else(|| AssetError::DataMismatch("no tights".into()))?;
    let skirt = helpers.pop().ok_or_else(|| AssetError::DataMismatch("no skirt".into()))?;

    let rig_path = mpfb2.join(format!("rigs/standard/rig.{RIG_NAME}.json"));
    let rig = parse_rig(&read_text(&rig_path)?, &rig_path.display().to_string())?;
    check(rig.bones.len() == RIG_BONES, || format!("rig {RIG_NAME} has {} bones, not {RIG_BONES}", rig.bones.len()))?;
    let weights_path = mpfb2.join(format!("rigs/standard/weights.{RIG_NAME}.json"));
    let weights = parse_skin_weights(&read_text(&weights_path)?, &weights_path.display().to_string())?;
    let targets = TargetLibrary::open(mpfb2)?;
    Ok(MpfbData { obj, body, skirt, tights, cubes, rig, weights, targets })
}
