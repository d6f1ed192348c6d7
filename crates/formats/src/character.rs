//! A glTF scene as Regrade's inputs: the character (its skinned body mesh and skeleton) and
//! the garment layers (every other mesh).
//!
//! The body is the skinned mesh ([`body_mesh_index`]: of several, the one enclosing the most
//! joints). Its skin gives the skeleton:
//! joints in skin order, parents from the node hierarchy, positions from the inverse bind
//! matrices (the bind pose the body's vertices are in), and the humanoid bones a VRM file
//! declares. The body is welded where glTF split it at UV or normal seams (coincident
//! vertices), so it is the closed surface the transfer's inside tests need; garments keep
//! their split vertices, which the transfer reads as seams.

use regrade_core::mesh::weld;
use regrade_core::spatial::Bvh;
use regrade_core::{Character, Joint, Skeleton};

use crate::gltf_read::{read_gltf, GltfMesh, GltfScene};
use crate::FormatError;

/// Body vertices closer than this (metres) are one vertex: glTF's seam copies coincide.
const BODY_WELD_TOLERANCE: f32 = 1e-6;

/// A character read from glTF, with the garment meshes found beside its body.
#[derive(Clone, Debug)]
pub struct DressedCharacter {
    pub character: Character,
    /// Name of the body mesh.
    pub body_name: String,
    /// Why that mesh is the body ([`body_mesh_index`]).
    pub body_choice: String,
    /// The garments' glTF meshes (with their material names and extras).
    pub garment_meshes: Vec<GltfMesh>,
    /// The body's `extras` (the shipped characters keep their measurements there).
    pub body_extras: Option<serde_json::Value>,
}

/// Reads a character and the garments it wears from glTF bytes.
pub fn read_character(bytes: &[u8]) -> Result<DressedCharacter, FormatError> {
    character_from_scene(read_gltf(bytes)?)
}

/// Which mesh of a scene is the character's body, and why. One skinned mesh is the body. Of
/// several (eyes, teeth, hair and clothes exported skinned beside the body), the body is the
/// one that encloses the most of its skin's joints by generalized winding number (robust to
/// holes and overlapping pieces), ties broken by the larger area, then the first.
pub fn body_mesh_index(scene: &GltfScene) -> Option<(usize, String)> {
    let skinned: Vec<usize> = scene.meshes.iter().enumerate().filter(|(_, m)| m.skinned()).map(|(i, _)| i).collect();
    match skinned.as_slice() {
        [] => return None,
        [only] => return Some((*only, "the only skinned mesh".into())),
        _ => {}
    }
    let enclosed = |m: &GltfMesh| {
        let joints = m.skin.and_then(|s| scene.skins.get(s)).map_or(&[][..], |s| &s.bind_positions[..]);
        let bvh = Bvh::new(m.mesh.positions.iter().map(|p| p.as_dvec3()).collect(), m.mesh.triangles.clone());
        (joints.iter().filter(|j| bvh.winding_number(j.as_dvec3(), 2.0).abs() > 0.5).count(), joints.len())
    };
    let scored: Vec<(usize, (usize, usize), f64)> = skinned.iter().map(|&i| (i, enclosed(&scene.meshes[i]), scene.meshes[i].mesh.area())).collect();
    let &(index, (inside, joints), _) = scored
        .iter()
        .max_by(|a, b| a.1 .0.cmp(&b.1 .0).then(a.2.total_cmp(&b.2)).then(b.0.cmp(&a.0)))?;
    Some((index, format!("encloses {inside} of its {joints} joints, the most of the {} skinned meshes", skinned.len())))
}

/// Splits a read scene into the character and its garments.
pub fn character_from_scene(scene: GltfScene) -> Result<DressedCharacter, FormatError> {
    let Some((body_index, body_choice)) = body_mesh_index(&scene) else {
        return Err(match scene.morph_target_meshes.first() {
            Some(name) => FormatError::Unsupported(format!(
                "mesh '{name}' has morph targets but no skin: Regrade needs a body skinned to a skeleton, not shape keys alone"
            )),
            None => FormatError::NoBody,
        });
    };
    let mut meshes = scene.meshes;
    let body = meshes.remove(body_index);
    let skin = body.skin.and_then(|s| scene.skins.get(s)).ok_or(FormatError::NoBody)?;
    let joint_of_node = |node: usize| skin.joint_nodes.iter().position(|&n| n == node);
    let skeleton = Skeleton {
        joints: skin
            .joint_names
            .iter()
            .zip(&skin.parents)
            .zip(&skin.bind_positions)
            .map(|((name, parent), position)| Joint { name: name.clone(), parent: *parent, position: *position })
            .collect(),
        declared_humanoid: scene
            .humanoid
            .as_ref()
            .map(|bones| bones.iter().filter_map(|&(bone, node)| Some((bone, joint_of_node(node)?))).collect::<Vec<_>>())
            .filter(|bones| !bones.is_empty()),
    };
    let welded = weld(&body.mesh, None, BODY_WELD_TOLERANCE);
    let mut character = Character::new(welded.mesh, skeleton);
    character.skin_weights = body.influences.map(|influences| {
        let mut kept = vec![[(0, 0.0); 4]; character.body.vertex_count()];
        // Each welded vertex keeps the influences of its first copy, as it keeps its position.
        for (original, &w) in welded.welded_from.iter().enumerate().rev() {
            kept[w as usize] = influences[original];
        }
        kept
    });
    Ok(DressedCharacter { character, body_name: body.name, body_choice, garment_meshes: meshes, body_extras: body.extras })
}

#[cfg(test)]
mod tests {
    use glam::{Mat4, Vec3};
    use regrade_core::TriMesh;

    use crate::gltf_read::GltfSkin;

    use super::*;

    /// An axis-aligned box as a closed, outward-wound mesh.
    fn cube(centre: Vec3, half: f32) -> TriMesh {
        let corners: Vec<Vec3> = (0..8).map(|i| centre + half * Vec3::new([-1.0, 1.0][i & 1], [-1.0, 1.0][(i >> 1) & 1], [-1.0, 1.0][(i >> 2) & 1])).collect();
        let triangles = vec![[0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4], [2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5]];
        TriMesh::new(corners, triangles)
    }

    fn skinned(name: &str, mesh: TriMesh) -> GltfMesh {
        GltfMesh { name: name.into(), mesh, uv: None, skin: Some(0), influences: None, material: None, material_color: None, extras: None, parts: Vec::new() }
    }

    /// Of two skinned meshes the body is the one around the joints, even when the other (hair
    /// exported skinned beside the body) is larger; one skinned mesh is the body whatever it
    /// encloses.
    #[test]
    fn the_body_is_the_skinned_mesh_around_the_joints_not_the_largest() {
        let joints = vec![Vec3::new(0.0, 0.9, 0.0), Vec3::new(0.0, 1.2, 0.0)];
        let skin = GltfSkin {
            joint_names: vec!["hips".into(), "spine".into()],
            joint_nodes: vec![0, 1],
            parents: vec![None, Some(0)],
            bind_positions: joints,
            inverse_bind_matrices: vec![Mat4::IDENTITY; 2],
            bind_to_scene: Mat4::IDENTITY,
        };
        let body = skinned("body", cube(Vec3::new(0.0, 1.0, 0.0), 0.4));
        let hair = skinned("hair", cube(Vec3::new(0.0, 2.5, 0.0), 0.8));
        let scene = GltfScene { meshes: vec![hair.clone(), body], skins: vec![skin.clone()], ..GltfScene::default() };
        let (index, why) = body_mesh_index(&scene).expect("a body");
        assert_eq!(index, 1, "{why}");
        assert!(why.contains("encloses 2 of its 2 joints"), "{why}");
        let alone = GltfScene { meshes: vec![hair], skins: vec![skin], ..GltfScene::default() };
        assert_eq!(body_mesh_index(&alone).map(|(i, _)| i), Some(0));
    }
}
