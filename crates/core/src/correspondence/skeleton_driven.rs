//! Skeleton-driven correspondence for characters of different topology (beyond the paper;
//! ALGORITHM.md, last section).
//!
//! A bone point maps by its parameter along the matching target bone, as in the identity
//! correspondence. A skin point p_m found from bone i maps by direction: the source direction
//! d = unit(p_m − p_b) is turned by the shortest-arc rotation R_i taking the source bone's
//! direction onto the target bone's, and p̂_m is the first exit of the ray p̂_b + s·R_i d
//! through the target body whose triangle belongs to bone i (a corner vertex weighted > 0.1
//! to the bone's parent joint, the joint that drives it); without skin weights, or when no
//! exit belongs to the bone, the first exit. Points on inner garment layers (triangles from
//! `source_body_triangles` on) map by identity onto the transferred layers.
//!
//! Notation: p_b, p_m source bone and skin points; p̂_b, p̂_m their images; R_i the bone
//! rotation.

use glam::{DQuat, DVec3};

use super::{Correspondence, SkinPoint};
use crate::character::SkinWeights;
use crate::skeleton::Bone;
use crate::spatial::Bvh;

pub struct SkeletonDriven {
    pub source_bones: Vec<Bone>,
    pub target_bones: Vec<Bone>,
    /// The target *body* only.
    pub target_body: Bvh,
    pub target_weights: Option<Vec<SkinWeights>>,
    /// Combined target surface (body then layers) for the identity part.
    pub target_surface_positions: Vec<DVec3>,
    pub surface_triangles: Vec<[u32; 3]>,
    /// Leading body triangles of the source and target surfaces; later triangles are layers,
    /// in the same order on both sides.
    pub source_body_triangles: usize,
    pub target_body_triangles: usize,
}

impl SkeletonDriven {
    fn rotation(&self, bone: usize) -> DQuat {
        match (self.source_bones.get(bone), self.target_bones.get(bone)) {
            (Some(s), Some(t)) => {
                let (a, b) = (s.direction(), t.direction());
                if a.length_squared() > 0.0 && b.length_squared() > 0.0 {
                    DQuat::from_rotation_arc(a, b)
                } else {
                    DQuat::IDENTITY
                }
            }
            _ => DQuat::IDENTITY,
        }
    }

    fn belongs(&self, triangle: u32, bone: usize) -> bool {
        let (Some(weights), Some(b)) = (&self.target_weights, self.target_bones.get(bone)) else { return true };
        let Some(tri) = self.target_body.triangles.get(triangle as usize) else { return false };
        tri.iter().any(|&v| {
            weights
                .get(v as usize)
                .map(|w| w.iter().any(|&(j, wt)| j as usize == b.parent && wt > 0.1))
                .unwrap_or(false)
        })
    }
}

impl Correspondence for SkeletonDriven {
    fn skin_point(&self, p: &SkinPoint) -> DVec3 {
        if p.triangle as usize >= self.source_body_triangles {
            let t = p.triangle as usize - self.source_body_triangles + self.target_body_triangles;
            let Some(&[a, b, c]) = self.surface_triangles.get(t) else { return p.position };
            let get = |i: u32| self.target_surface_positions.get(i as usize).copied().unwrap_or(DVec3::ZERO);
            return p.barycentric.x * get(a) + p.barycentric.y * get(b) + p.barycentric.z * get(c);
        }
        let Some(source_bone) = self.source_bones.get(p.bone) else { return p.position };
        let pb = source_bone.point(p.tau);
        let offset = p.position - pb;
        let length = offset.length();
        let Some(dir) = offset.try_normalize() else { return self.bone_point(p.bone, p.tau) };
        let dir = self.rotation(p.bone) * dir;
        let origin = self.bone_point(p.bone, p.tau);
        let reach = 3.0 * length + 50.0;
        let hits = self.target_body.segment_hits(origin, origin + dir * reach, 1e-10);
        let exits: Vec<_> = hits.iter().filter(|h| h.exiting).collect();
        let chosen = exits.iter().find(|h| self.belongs(h.triangle, p.bone)).or(exits.first()).copied();
        match chosen {
            Some(h) => origin + dir * (h.s * reach),
            None => origin + dir * length,
        }
    }

    fn bone_point(&self, bone: usize, tau: f64) -> DVec3 {
        self.target_bones.get(bone).map(|b| b.point(tau)).unwrap_or(DVec3::ZERO)
    }

    fn bone_direction(&self, bone: usize) -> DVec3 {
        self.target_bones.get(bone).map(|b| b.direction()).unwrap_or(DVec3::Y)
    }
}
