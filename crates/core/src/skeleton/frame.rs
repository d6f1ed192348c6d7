//! Bone frames and bone coordinates of a point, for the relative-location metric.
//!
//! A point's coordinates relative to a bone are (τ, θ, r): parameter along the bone, angle
//! around it and distance from it. θ is measured from a reference direction perpendicular to
//! the bone, the projection of a fixed world axis (forward +Z, or +X when the bone is nearly
//! parallel to Z), so the same rule gives comparable angles on two characters in one pose.

use glam::DVec3;

use super::Bone;

/// Orthonormal frame of a bone: `axis` along the bone, `reference` and `binormal` across it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoneFrame {
    pub origin: DVec3,
    pub axis: DVec3,
    pub reference: DVec3,
    pub binormal: DVec3,
    pub length: f64,
}

/// (τ, θ, r) of a point relative to a bone.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoneCoordinates {
    pub tau: f64,
    pub angle: f64,
    pub radius: f64,
}

impl BoneFrame {
    pub fn of(bone: &Bone) -> BoneFrame {
        let axis = bone.direction();
        let seed = if axis.z.abs() < 0.9 { DVec3::Z } else { DVec3::X };
        let reference = (seed - axis * seed.dot(axis)).normalize_or(DVec3::X);
        let binormal = axis.cross(reference);
        BoneFrame { origin: bone.head, axis, reference, binormal, length: bone.length() }
    }

    pub fn coordinates(&self, p: DVec3) -> BoneCoordinates {
        let r = p - self.origin;
        let along = r.dot(self.axis);
        let across = r - along * self.axis;
        BoneCoordinates {
            tau: if self.length > 0.0 { along / self.length } else { 0.0 },
            angle: across.dot(self.binormal).atan2(across.dot(self.reference)),
            radius: across.length(),
        }
    }
}
