//! A glTF scene as Regrade's inputs: the character (its skinned body mesh and skeleton) and
//! the garment layers (every other mesh).
//!
//! The body is the skinned mesh with the most triangles. Its skin gives the skeleton:
//! joints in skin order, parents from the node hierarchy, positions from the inverse bind
//! matrices (the bind pose the body's vertices are in).

use regrade_core::{Character, Garment, Joint, Skeleton};

use crate::gltf_read::{read_gltf, GltfMesh, GltfScene};
use crate::FormatError;

/// A character read from glTF, with the garment meshes found beside its body.
#[derive(Clone, Debug)]
pub struct DressedCharacter {
    pub character: Character,
    /// Name of the body mesh.
    pub body_name: String,
    pub garments: Vec<Garment>,
    /// The garments' glTF meshes (material names, extras), in the order of `garments`.
    pub garment_meshes: Vec<GltfMesh>,
    /// The body's `extras` (the shipped characters keep their measurements there).
    pub body_extras: Option<serde_json::Value>,
}

/// Reads a character and the garments it wears from glTF bytes.
pub fn read_character(bytes: &[u8]) -> Result<DressedCharacter, FormatError> {
    character_from_scene(read_gltf(bytes)?)
}

/// Splits a read scene into the character and its garments.
pub fn character_from_scene(scene: GltfScene) -> Result<DressedCharacter, FormatError> {
    let body_index = scene
        .meshes
        .iter()
        .enumerate()
        .filter(|(_, m)| m.skinned())
        .max_by_key(|(i, m)| (m.mesh.triangle_count(), std::cmp::Reverse(*i)))
        .map(|(i, _)| i)
        .ok_or(FormatError::NoBody)?;
    let mut meshes = scene.meshes;
    let body = meshes.remove(body_index);
    let skin = &scene.skins[body.skin.expect("the body is skinned")];
    let skeleton = Skeleton {
        joints: skin
            .joint_names
            .iter()
            .zip(&skin.parents)
            .zip(&skin.bind_positions)
            .map(|((name, parent), position)| Joint { name: name.clone(), parent: *parent, position: *position })
            .collect(),
    };
    let mut character = Character::new(body.mesh, skeleton);
    character.skin_weights = body.influences;
    let garments = meshes
        .iter()
        .map(|m| {
            let garment = Garment::new(m.name.clone(), m.mesh.clone());
            match &m.uv {
                Some(uv) => garment.with_uv(uv.clone()),
                None => garment,
            }
        })
        .collect();
    Ok(DressedCharacter { character, body_name: body.name, garments, garment_meshes: meshes, body_extras: body.extras })
}
