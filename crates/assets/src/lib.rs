//! Builds Regrade's shipped CC0 demo characters from the MakeHuman/MPFB2 data in the PyPI
//! package `anny` 0.6.2 (see `shared/DATA.md`): our own readers for its OBJ, targets, macro
//! recipe, rig and weights, then skinned `.glb` bodies, helper-garment baselines and
//! `public/manifest.json`.
//!
//! Pipeline: [`wheel`] → [`obj_read`], [`target_read`], [`rig_read`] → [`macro_weights`] →
//! [`morph`] → [`bone_placement`], [`group_mesh`], [`vertex_normals`], [`skin_influences`]
//! → [`body_measurements`] ([`cross_section`], [`convex_hull`]) → [`build`].
//!
//! Frame of the output: metres, Y up, facing +Z, +X = the character's left, soles at y = 0.

pub mod body_measurements;
pub mod bone_placement;
pub mod build;
pub mod cast;
pub mod convex_hull;
pub mod cross_section;
mod error;
pub mod group_mesh;
pub mod macro_weights;
pub mod morph;
pub mod mpfb_data;
pub mod obj_read;
pub mod rig_read;
pub mod skin_influences;
pub mod target_read;
pub mod vertex_normals;
pub mod wheel;

pub use error::AssetError;
