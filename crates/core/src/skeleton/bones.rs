//! Bones: segments from each joint to each of its children, with closest-point queries.
//!
//! Notation (paper §4.1): for a garment point p_g, `closest_point` returns p_b, the point of
//! bone i closest to p_g, and its parameter τ ∈ [0, 1] along the bone (τ = 0 at the parent
//! joint); v_b = `direction`.

use glam::DVec3;

use super::{HumanoidMap, Skeleton};

/// Which bones to keep.
#[derive(Clone, Debug, PartialEq)]
pub struct BoneOptions {
    /// Bones whose *parent* joint has one of these names (ASCII case-insensitive) are dropped:
    /// the game_engine rig's `Root` lies on the ground between the feet and would attract
    /// reference points of long hems.
    pub ignored_parent_joints: Vec<String>,
    /// Bones shorter than this (metres) are dropped as degenerate.
    pub min_length: f32,
    /// The user's joint → canonical humanoid bone names, for rigs no built-in convention
    /// covers (see `humanoid`).
    pub humanoid: HumanoidMap,
    /// Re-pose a target whose upper arms differ from the source's by more than
    /// `REST_POSE_TOLERANCE_DEGREES` (T-pose against A-pose) for the transfer.
    pub match_rest_pose: bool,
}

impl Default for BoneOptions {
    fn default() -> Self {
        Self { ignored_parent_joints: vec!["Root".to_string()], min_length: 1e-4, humanoid: HumanoidMap::default(), match_rest_pose: true }
    }
}

/// A bone: the segment from joint `parent` to joint `child`.
#[derive(Clone, Debug, PartialEq)]
pub struct Bone {
    pub parent: usize,
    pub child: usize,
    /// Stable name "parent>child", used to match bones between characters.
    pub name: String,
    pub head: DVec3,
    pub tail: DVec3,
}

impl Bone {
    pub fn length(&self) -> f64 {
        self.head.distance(self.tail)
    }

    /// Unit direction head → tail.
    pub fn direction(&self) -> DVec3 {
        (self.tail - self.head).normalize_or_zero()
    }

    /// Point at parameter τ.
    pub fn point(&self, tau: f64) -> DVec3 {
        self.head + tau * (self.tail - self.head)
    }

    /// Closest point of the bone to p: (parameter τ ∈ [0, 1], point).
    pub fn closest_point(&self, p: DVec3) -> (f64, DVec3) {
        let d = self.tail - self.head;
        let l2 = d.length_squared();
        let tau = if l2 > 0.0 { ((p - self.head).dot(d) / l2).clamp(0.0, 1.0) } else { 0.0 };
        (tau, self.head + tau * d)
    }
}

/// The bones of a skeleton, positions scaled by `scale` (the transfer works in cm).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bones {
    pub bones: Vec<Bone>,
}

impl Bones {
    pub fn new(skeleton: &Skeleton, options: &BoneOptions, scale: f64) -> Bones {
        let mut bones = Vec::new();
        for (child, joint) in skeleton.joints.iter().enumerate() {
            let Some(parent) = joint.parent else { continue };
            let Some(pj) = skeleton.joints.get(parent) else { continue };
            if options.ignored_parent_joints.iter().any(|n| n.eq_ignore_ascii_case(&pj.name)) {
                continue;
            }
            if pj.position.distance(joint.position) < options.min_length {
                continue;
            }
            bones.push(Bone {
                parent,
                child,
                name: format!("{}>{}", pj.name, joint.name),
                head: pj.position.as_dvec3() * scale,
                tail: joint.position.as_dvec3() * scale,
            });
        }
        Bones { bones }
    }

    pub fn len(&self) -> usize {
        self.bones.len()
    }

    pub fn is_empty(&self) -> bool {
        self.bones.is_empty()
    }

    pub fn find(&self, name: &str) -> Option<usize> {
        self.bones.iter().position(|b| b.name == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::Joint;
    use glam::Vec3;

    #[test]
    fn bones_are_parent_child_pairs_without_the_root() {
        let s = Skeleton {
            joints: vec![
                Joint { name: "Root".into(), parent: None, position: Vec3::ZERO },
                Joint { name: "Hips".into(), parent: Some(0), position: Vec3::Y },
                Joint { name: "Spine".into(), parent: Some(1), position: Vec3::Y * 2.0 },
                Joint { name: "Knee".into(), parent: Some(1), position: Vec3::Y * 0.5 },
            ],
            declared_humanoid: None,
        };
        let b = Bones::new(&s, &BoneOptions::default(), 1.0);
        assert_eq!(b.bones.iter().map(|b| b.name.as_str()).collect::<Vec<_>>(), ["Hips>Spine", "Hips>Knee"]);
        let (tau, p) = b.bones[0].closest_point(DVec3::new(3.0, 1.5, 0.0));
        assert!((tau - 0.5).abs() < 1e-12 && (p - DVec3::new(0.0, 1.5, 0.0)).length() < 1e-12);
        let (tau, _) = b.bones[0].closest_point(DVec3::new(0.0, 9.0, 0.0));
        assert_eq!(tau, 1.0);
    }
}
