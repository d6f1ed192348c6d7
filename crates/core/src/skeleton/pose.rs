//! Posing by linear blend skinning, and the rest-pose check between two characters
//! (beyond the paper, which assumes both characters in one pose).
//!
//! A pose gives each joint j a rotation R_j about its rest position p_j, in the rest
//! (world) frame. Joint matrices compose down the hierarchy, S_j = S_parent(j) ·
//! T(p_j) R_j T(−p_j), and a skinned point moves by x' = Σ_j w_j S_j x (linear blend
//! skinning). Unposing inverts the blended matrix Σ_j w_j S_j of each point.
//!
//! Rest-pose check: the direction of each upper arm (canonical leftUpperArm →
//! leftLowerArm, see `humanoid`) on the source and the target, each in its body's frame
//! (hips, neck, upper legs), so a character turned as a whole is not re-posed. When the
//! directions differ by more than [`REST_POSE_TOLERANCE_DEGREES`] (as a T-pose and an
//! A-pose do), the target is re-posed: each upper arm turns onto the source's
//! upper-arm direction about its shoulder joint, then each forearm onto the source's
//! forearm direction about its elbow; every other joint keeps its rest.
//!
//! Notation: p_j rest joint position, R_j joint rotation, S_j joint matrix, w_j skin weight.

use glam::{DMat3, DMat4, DQuat, DVec3, Vec3};

use super::{HumanBone, HumanoidJoints, HumanoidMap, Skeleton};
use crate::character::{Character, SkinWeights};

/// Upper-arm directions closer than this (degrees) count as the same rest pose.
pub const REST_POSE_TOLERANCE_DEGREES: f64 = 15.0;

/// The joint matrices S_j of a pose (`rotations[j]` = R_j; missing entries are identity).
pub fn joint_matrices(skeleton: &Skeleton, rotations: &[DQuat]) -> Vec<DMat4> {
    let mut matrices: Vec<Option<DMat4>> = vec![None; skeleton.joints.len()];
    fn resolve(j: usize, skeleton: &Skeleton, rotations: &[DQuat], matrices: &mut Vec<Option<DMat4>>, depth: usize) -> DMat4 {
        if let Some(m) = matrices[j] {
            return m;
        }
        let joint = &skeleton.joints[j];
        // A parent cycle (invalid input) is cut after as many steps as there are joints.
        let parent = match joint.parent.filter(|&p| p < skeleton.joints.len() && depth < skeleton.joints.len()) {
            Some(p) => resolve(p, skeleton, rotations, matrices, depth + 1),
            None => DMat4::IDENTITY,
        };
        let p = joint.position.as_dvec3();
        let r = rotations.get(j).copied().unwrap_or(DQuat::IDENTITY);
        let m = parent * DMat4::from_translation(p) * DMat4::from_quat(r) * DMat4::from_translation(-p);
        matrices[j] = Some(m);
        m
    }
    (0..skeleton.joints.len()).map(|j| resolve(j, skeleton, rotations, &mut matrices, 0)).collect()
}

fn blended(weights: &SkinWeights, matrices: &[DMat4]) -> DMat4 {
    let mut m = DMat4::ZERO;
    let mut total = 0.0;
    for &(j, w) in weights.iter().filter(|e| e.1 > 0.0) {
        if let Some(s) = matrices.get(j as usize) {
            m += *s * w as f64;
            total += w as f64;
        }
    }
    if total > 0.0 {
        m * (1.0 / total)
    } else {
        DMat4::IDENTITY
    }
}

/// Linear blend skinning of `points` with their `weights`.
pub fn skin_points(points: &[Vec3], weights: &[SkinWeights], matrices: &[DMat4]) -> Vec<Vec3> {
    points.iter().zip(weights).map(|(p, w)| blended(w, matrices).transform_point3(p.as_dvec3()).as_vec3()).collect()
}

/// The inverse of [`skin_points`]: rest positions of posed points.
pub fn unskin_points(points: &[Vec3], weights: &[SkinWeights], matrices: &[DMat4]) -> Vec<Vec3> {
    points
        .iter()
        .zip(weights)
        .map(|(p, w)| {
            let m = blended(w, matrices);
            let inverse = if m.determinant().abs() > 1e-12 { m.inverse() } else { DMat4::IDENTITY };
            inverse.transform_point3(p.as_dvec3()).as_vec3()
        })
        .collect()
}

/// A character in a pose: its body skinned, its joints moved. `None` without skin weights.
pub fn posed_character(character: &Character, rotations: &[DQuat]) -> Option<(Character, Vec<DMat4>)> {
    let weights = character.skin_weights.as_ref().filter(|w| w.len() == character.body.vertex_count())?;
    let matrices = joint_matrices(&character.skeleton, rotations);
    let mut posed = character.clone();
    posed.body.positions = skin_points(&character.body.positions, weights, &matrices);
    for (joint, m) in posed.skeleton.joints.iter_mut().zip(&matrices) {
        joint.position = m.transform_point3(joint.position.as_dvec3()).as_vec3();
    }
    Some((posed, matrices))
}

/// How the target was re-posed to the source's rest pose.
#[derive(Clone, Debug, PartialEq)]
pub struct RestPoseChange {
    /// Angle between the source's and the target's upper arms before (left, right), degrees.
    pub upper_arm_degrees: (f64, f64),
    /// The joint matrices that took the target to the source's pose.
    pub matrices: Vec<DMat4>,
}

fn direction(skeleton: &Skeleton, joints: &HumanoidJoints, from: HumanBone, to: HumanBone) -> Option<DVec3> {
    let (a, b) = (joints.joints.get(&from)?, joints.joints.get(&to)?);
    (skeleton.joints[*b].position - skeleton.joints[*a].position).as_dvec3().try_normalize()
}

/// A body frame from the hips, the trunk and the upper legs: columns side (left → right
/// hip), up (hips → neck, or the highest spine joint the rig has, orthogonalised), forward.
/// It factors out a global rotation (a VRM 0.x avatar faces −Z) so only the pose is compared.
fn body_frame(skeleton: &Skeleton, joints: &HumanoidJoints) -> Option<DMat3> {
    let at = |h: HumanBone| joints.joints.get(&h).map(|&j| skeleton.joints[j].position.as_dvec3());
    let side = (at(HumanBone::RightUpperLeg)? - at(HumanBone::LeftUpperLeg)?).try_normalize()?;
    // The longest trunk line the rig has: a tilted pelvis barely turns it.
    let top = [HumanBone::Neck, HumanBone::UpperChest, HumanBone::Chest, HumanBone::Spine].into_iter().find_map(at)?;
    let up = top - at(HumanBone::Hips)?;
    let up = (up - side * up.dot(side)).try_normalize()?;
    Some(DMat3::from_cols(side, up, side.cross(up)))
}

/// The target re-posed to the source's arm pose when their upper arms differ by more than
/// [`REST_POSE_TOLERANCE_DEGREES`] (compared in each body's own frame); `None` when they
/// agree, when either lacks arms, or when the target has no skin weights to pose with.
pub fn match_rest_pose(source: &Character, target: &Character, user: &HumanoidMap) -> Option<(Character, RestPoseChange)> {
    let (s, t) = (HumanoidJoints::of(&source.skeleton, user), HumanoidJoints::of(&target.skeleton, user));
    let (source_frame, target_frame) = (body_frame(&source.skeleton, &s)?, body_frame(&target.skeleton, &t)?);
    // A source direction as the target's world direction with the same place in its body.
    let in_target = |d: DVec3| target_frame * (source_frame.transpose() * d);
    let sides = [
        (HumanBone::LeftUpperArm, HumanBone::LeftLowerArm, HumanBone::LeftHand),
        (HumanBone::RightUpperArm, HumanBone::RightLowerArm, HumanBone::RightHand),
    ];
    // Per side, when both characters have that arm (0 otherwise).
    let angles = sides.map(|(upper, lower, _)| match (direction(&source.skeleton, &s, upper, lower), direction(&target.skeleton, &t, upper, lower)) {
        (Some(a), Some(b)) => in_target(a).angle_between(b).to_degrees(),
        _ => 0.0,
    });
    if angles.iter().all(|&a| a <= REST_POSE_TOLERANCE_DEGREES) {
        return None;
    }
    let mut rotations = vec![DQuat::IDENTITY; target.skeleton.joints.len()];
    for &(upper, lower, hand) in &sides {
        let (Some(source_upper), Some(target_upper)) = (direction(&source.skeleton, &s, upper, lower), direction(&target.skeleton, &t, upper, lower)) else { continue };
        let turn = DQuat::from_rotation_arc(target_upper, in_target(source_upper));
        rotations[t.joints[&upper]] = turn;
        // The forearm, in the rest frame: R_lower takes it onto turn⁻¹ · source forearm.
        if let (Some(source_fore), Some(target_fore)) = (direction(&source.skeleton, &s, lower, hand), direction(&target.skeleton, &t, lower, hand)) {
            rotations[t.joints[&lower]] = DQuat::from_rotation_arc(target_fore, turn.inverse() * in_target(source_fore));
        }
    }
    let (posed, matrices) = posed_character(target, &rotations)?;
    Some((posed, RestPoseChange { upper_arm_degrees: (angles[0], angles[1]), matrices }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::TriMesh;
    use crate::skeleton::Joint;

    fn arm() -> Character {
        let j = |name: &str, parent: Option<usize>, p: Vec3| Joint { name: name.into(), parent, position: p };
        let skeleton = Skeleton {
            joints: vec![
                j("Hips", None, Vec3::ZERO),
                j("Spine", Some(0), Vec3::Y),
                j("LeftArm", Some(1), Vec3::new(0.2, 1.0, 0.0)),
                j("LeftForeArm", Some(2), Vec3::new(0.4, 0.8, 0.0)),
                j("LeftHand", Some(3), Vec3::new(0.6, 0.6, 0.0)),
                j("LeftUpLeg", Some(0), Vec3::new(0.1, -0.05, 0.0)),
                j("RightUpLeg", Some(0), Vec3::new(-0.1, -0.05, 0.0)),
            ],
            declared_humanoid: None,
        };
        let body = TriMesh::new(vec![Vec3::new(0.3, 0.9, 0.0), Vec3::new(0.5, 0.7, 0.0), Vec3::new(0.0, 0.5, 0.0)], vec![[0, 1, 2]]);
        let mut c = Character::new(body, skeleton);
        c.skin_weights = Some(vec![[(2, 1.0), (0, 0.0), (0, 0.0), (0, 0.0)], [(3, 0.5), (2, 0.5), (0, 0.0), (0, 0.0)], [(0, 1.0), (0, 0.0), (0, 0.0), (0, 0.0)]]);
        c
    }

    #[test]
    fn skinning_rotates_about_joints_down_the_hierarchy_and_unskinning_inverts_it() {
        let c = arm();
        let mut rotations = vec![DQuat::IDENTITY; 7];
        rotations[2] = DQuat::from_rotation_z(0.5);
        rotations[3] = DQuat::from_rotation_z(-0.3);
        let (posed, m) = posed_character(&c, &rotations).unwrap();
        // The shoulder stays, the elbow turns about it.
        assert!(posed.skeleton.joints[2].position.distance(c.skeleton.joints[2].position) < 1e-6);
        let elbow = c.skeleton.joints[2].position.as_dvec3() + DQuat::from_rotation_z(0.5) * (c.skeleton.joints[3].position - c.skeleton.joints[2].position).as_dvec3();
        assert!(posed.skeleton.joints[3].position.as_dvec3().distance(elbow) < 1e-6);
        // An unweighted-to-arm vertex stays; the others come back when unskinned.
        assert_eq!(posed.body.positions[2], c.body.positions[2]);
        let back = unskin_points(&posed.body.positions, c.skin_weights.as_ref().unwrap(), &m);
        for (b, p) in back.iter().zip(&c.body.positions) {
            assert!(b.distance(*p) < 1e-5);
        }
    }

    #[test]
    fn a_t_posed_target_is_reposed_to_the_source_arms() {
        let source = arm();
        let mut rotations = vec![DQuat::IDENTITY; 7];
        rotations[2] = DQuat::from_rotation_z(0.785);
        let (t_posed, _) = posed_character(&source, &rotations).unwrap();
        assert!(match_rest_pose(&source, &source, &HumanoidMap::default()).is_none(), "same pose: nothing to do");
        let (reposed, change) = match_rest_pose(&source, &t_posed, &HumanoidMap::default()).expect("45° apart");
        assert!((change.upper_arm_degrees.0 - 45.0).abs() < 0.1, "{:?}", change.upper_arm_degrees);
        for (a, b) in reposed.skeleton.joints.iter().zip(&source.skeleton.joints) {
            assert!(a.position.distance(b.position) < 1e-5, "{}: {:?} vs {:?}", a.name, a.position, b.position);
        }
        // Turned as a whole (a VRM 0.x avatar faces −Z), the same pose is not re-posed; the
        // T-pose still is, in the turned frame.
        let turn = DMat4::from_rotation_y(std::f64::consts::PI);
        let turned = |c: &Character| {
            let mut c = c.clone();
            c.body.positions = c.body.positions.iter().map(|p| turn.transform_point3(p.as_dvec3()).as_vec3()).collect();
            c.skeleton.joints.iter_mut().for_each(|j| j.position = turn.transform_point3(j.position.as_dvec3()).as_vec3());
            c
        };
        assert!(match_rest_pose(&source, &turned(&source), &HumanoidMap::default()).is_none());
        let (reposed, _) = match_rest_pose(&source, &turned(&t_posed), &HumanoidMap::default()).expect("45° apart");
        for (a, b) in reposed.skeleton.joints.iter().zip(&turned(&source).skeleton.joints) {
            assert!(a.position.distance(b.position) < 1e-5, "turned {}: {:?} vs {:?}", a.name, a.position, b.position);
        }
    }
}
