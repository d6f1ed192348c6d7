//! Identity correspondence for characters of the same topology: a source point given by
//! (triangle, barycentrics) maps to the same barycentrics of the same target triangle; bone
//! points map by their parameter along the matching target bone.
//!
//! Notation: `target_positions` ≙ target surface vertices; `target_bones[i]` ≙ target bone
//! matching source bone i.

use glam::DVec3;

use super::{Correspondence, SkinPoint};
use crate::skeleton::Bone;

#[derive(Clone, Debug)]
pub struct SameTopology {
    pub target_positions: Vec<DVec3>,
    pub triangles: Vec<[u32; 3]>,
    pub target_bones: Vec<Bone>,
}

impl Correspondence for SameTopology {
    fn skin_point(&self, p: &SkinPoint) -> DVec3 {
        match self.triangles.get(p.triangle as usize) {
            Some(&[a, b, c]) => {
                let get = |i: u32| self.target_positions.get(i as usize).copied().unwrap_or(DVec3::ZERO);
                p.barycentric.x * get(a) + p.barycentric.y * get(b) + p.barycentric.z * get(c)
            }
            None => p.position,
        }
    }

    fn bone_point(&self, bone: usize, tau: f64) -> DVec3 {
        self.target_bones.get(bone).map(|b| b.point(tau)).unwrap_or(DVec3::ZERO)
    }

    fn bone_direction(&self, bone: usize) -> DVec3 {
        self.target_bones.get(bone).map(|b| b.direction()).unwrap_or(DVec3::Y)
    }
}
