//! File formats for Regrade: glTF 2.0 in and out, and SVG sewing patterns.
//!
//! Everything here turns bytes into `regrade-core` types and back; no algorithm lives here.

mod error;
pub mod character;
pub mod gltf_read;
pub mod gltf_write;
pub mod nest;
pub mod sewing;
pub mod svg;
pub mod validate;

pub use character::{body_mesh_index, character_from_scene, read_character, DressedCharacter};
pub use error::FormatError;
pub use gltf_read::{read_gltf, GltfMesh, GltfScene, GltfSkin};
pub use sewing::{sew_garment_meshes, MeshPart, Sewn};
pub use gltf_write::{write_glb, GlbJoint, GlbMaterial, GlbMesh, GlbScene, GlbSkeleton, GlbSkinWeights, GltfWriteError};
