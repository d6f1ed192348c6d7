//! A glTF scene as Regrade's inputs: the character (its skinned body mesh and skeleton) and
//! the garment layers (every other mesh).
//!
//! The body is the skinned mesh with the most triangles. Its skin gives the skeleton:
//! joints in skin order, parents from the node hierarchy, positions from the inverse bind
//! matrices (the bind pose the body's vertices are in), and the humanoid bones a VRM file
//! declares. The body is welded where glTF split it at UV or normal seams (coincident
//! vertices), so it is the closed surface the transfer's inside tests need; garments keep
//! their split vertices, which the transfer reads as seams.

use regrade_core::mesh::weld;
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
    /// The garments' glTF meshes (with their material names and extras).
    pub garment_meshes: Vec<GltfMesh>,
    /// The body's `extras` (the shipped characters keep their measurements there).
    pub body_extras: Option<serde_json::Value>,
}

/// Reads a character and the garments it wears from glTF bytes.
pub fn read_character(bytes: &[u8]) -> Result<DressedCharacter, FormatError> {
    character_from_scene(read_gltf(bytes)?)
}

/// Which mesh of a scene is the character's body: the skinned mesh with the most triangles
/// (the first of equals).
pub fn body_mesh_index(meshes: &[GltfMesh]) -> Option<usize> {
    meshes.iter().enumerate().filter(|(_, m)| m.skinned()).max_by_key(|(i, m)| (m.mesh.triangle_count(), std::cmp::Reverse(*i))).map(|(i, _)| i)
}

/// Splits a read scene into the character and its garments.
pub fn character_from_scene(scene: GltfScene) -> Result<DressedCharacter, FormatError> {
    let Some(body_index) = body_mesh_index(&scene.meshes) else {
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
    Ok(DressedCharacter { character, body_name: body.name, garment_meshes: meshes, body_extras: body.extras })
}
