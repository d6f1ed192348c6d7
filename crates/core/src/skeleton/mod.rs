//! Skeletons as glTF gives them (joints with a parent and a rest position), the bones the
//! method uses (every parent → child pair, ALGORITHM.md "Inputs"), the humanoid mapping
//! that matches bones between different rigs, posing by linear blend skinning with the
//! rest-pose check, bone frames, and skin weights for the transferred garment.

mod bones;
mod frame;
mod humanoid;
mod pose;
mod skin_weights;

pub use bones::{Bone, BoneOptions, Bones};
pub use frame::{BoneCoordinates, BoneFrame};
pub use pose::{joint_matrices, match_rest_pose, posed_character, skin_points, unskin_points, RestPoseChange, REST_POSE_TOLERANCE_DEGREES};
pub use humanoid::{matched_bones, BoneMatching, HumanBone, HumanoidError, HumanoidJoints, HumanoidMap, MatchedBones};
pub use skin_weights::garment_skin_weights;

use glam::Vec3;

/// One joint: name, parent index, rest position in metres.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    pub name: String,
    pub parent: Option<usize>,
    pub position: Vec3,
}

/// A skeleton in rest pose.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Skeleton {
    pub joints: Vec<Joint>,
    /// Canonical humanoid bones the file itself names (a VRM humanoid extension): (bone,
    /// joint index). `None` when the file declares none; see [`HumanoidJoints`].
    pub declared_humanoid: Option<Vec<(HumanBone, usize)>>,
}

impl Skeleton {
    /// Builds a skeleton from parallel arrays (names, parent indices with −1 for none,
    /// flat positions `xyz xyz …` in metres) as the bindings hand them over.
    pub fn from_flat(names: &[String], parents: &[i32], positions: &[f32]) -> Option<Skeleton> {
        if names.len() != parents.len() || positions.len() != 3 * names.len() {
            return None;
        }
        let mut joints = Vec::with_capacity(names.len());
        for (i, name) in names.iter().enumerate() {
            let parent = match parents[i] {
                p if p < 0 => None,
                p if (p as usize) < names.len() && p as usize != i => Some(p as usize),
                _ => return None,
            };
            let position = Vec3::new(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]);
            joints.push(Joint { name: name.clone(), parent, position });
        }
        Some(Skeleton { joints, declared_humanoid: None })
    }

    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }
}
