//! Skeleton-driven correspondence for characters of different topology (beyond the paper;
//! ALGORITHM.md, last section).
//!
//! A bone point maps by its parameter along the matching target bone, as in the identity
//! correspondence. A skin point p_m on a source body triangle maps through the registration
//! of the source body onto the target body (`registration`): the same barycentrics of the
//! registered corners, projected onto the target body. Points on inner garment layers
//! (triangles from `source_body_triangles` on) map by identity onto the transferred layers.
//!
//! ALGORITHM.md describes rays: rotate unit(p_m − p_b) into the target bone frame and take
//! the first exit through skin belonging to the bone. The registration follows those rays
//! locally and smooths them over the body, so no point lands on the wrong limb. Its
//! agreement with the identity is checked by `crates/job/tests/correspondence_agreement.rs`.
//!
//! Notation: p_b, p_m source bone and skin points; p̂_b, p̂_m their images.

use glam::DVec3;

use super::registration::register_body;
use super::{Correspondence, SkinPoint};
use crate::skeleton::Bone;
use crate::spatial::Bvh;

pub struct SkeletonDriven {
    pub target_bones: Vec<Bone>,
    /// Image on the target body of every source body vertex.
    pub registered: Vec<DVec3>,
    /// The source body's triangles (indices into `registered`).
    pub source_body: Vec<[u32; 3]>,
    /// The target *body* only.
    pub target_body: Bvh,
    /// Combined target surface (body then layers) for the identity part.
    pub target_surface_positions: Vec<DVec3>,
    pub surface_triangles: Vec<[u32; 3]>,
    /// Leading body triangles of the target surface; later triangles are layers, in the
    /// same order as the source's layers after `source_body`.
    pub target_body_triangles: usize,
}

impl SkeletonDriven {
    /// Registers the source body (`source_positions`, `source_triangles`) onto `target_body`
    /// through the matched bones (parallel lists), for bodies alone (no layers yet).
    pub fn new(source_positions: &[DVec3], source_triangles: &[[u32; 3]], source_bones: &[Bone], target_bones: &[Bone], target_body: Bvh) -> SkeletonDriven {
        let registered = register_body(source_positions, source_triangles, source_bones, target_bones, &target_body);
        SkeletonDriven {
            target_bones: target_bones.to_vec(),
            registered,
            source_body: source_triangles.to_vec(),
            target_surface_positions: target_body.positions.clone(),
            surface_triangles: target_body.triangles.clone(),
            target_body_triangles: target_body.triangles.len(),
            target_body,
        }
    }
}

impl Correspondence for SkeletonDriven {
    fn skin_point(&self, p: &SkinPoint) -> DVec3 {
        let interpolate = |positions: &[DVec3], [a, b, c]: [u32; 3]| {
            let get = |i: u32| positions.get(i as usize).copied().unwrap_or(DVec3::ZERO);
            p.barycentric.x * get(a) + p.barycentric.y * get(b) + p.barycentric.z * get(c)
        };
        match self.source_body.get(p.triangle as usize) {
            Some(&corners) => {
                let q = interpolate(&self.registered, corners);
                self.target_body.closest_point(q).map_or(q, |cp| cp.point)
            }
            None => {
                let t = p.triangle as usize - self.source_body.len() + self.target_body_triangles;
                match self.surface_triangles.get(t) {
                    Some(&corners) => interpolate(&self.target_surface_positions, corners),
                    None => p.position,
                }
            }
        }
    }

    fn bone_point(&self, bone: usize, tau: f64) -> DVec3 {
        self.target_bones.get(bone).map(|b| b.point(tau)).unwrap_or(DVec3::ZERO)
    }

    fn bone_direction(&self, bone: usize) -> DVec3 {
        self.target_bones.get(bone).map(|b| b.direction()).unwrap_or(DVec3::Y)
    }
}
