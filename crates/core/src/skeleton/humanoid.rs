//! Humanoid bone mapping: the joints of any common humanoid rig named as one canonical
//! humanoid, so two characters rigged by different tools get corresponding bones (beyond
//! the paper, which assumes one skeleton; ALGORITHM.md, last section).
//!
//! The canonical humanoid is VRM's (hips, spine, chest, upperChest, neck, head, shoulders,
//! upper/lower arms, hands, upper/lower legs, feet, toes). A skeleton's joints are named
//! as canonical bones, in this order of precedence: the user's map (joint name → canonical
//! name), the bones the file itself declares (a VRM humanoid extension, see
//! [`Skeleton::declared_humanoid`]), then the built-in convention that names most of the
//! canonical bones: Mixamo (`mixamorig:Hips`, three.js's sanitised `mixamorigHips`, MPFB's
//! `mixamo` rig), the UE4 mannequin (also MPFB's `game_engine` rig) or MPFB's `default` rig.
//! Names compare ASCII case-insensitively with the characters three.js strips from node
//! names (`[ ] . : /`) removed.
//!
//! [`matched_bones`] gives the bones of the method for a source and a target: when every
//! source bone (parent > child joint names) exists on the target, those bones (the same rig,
//! every joint kept); otherwise one canonical bone per canonical joint both skeletons have,
//! from its nearest canonical ancestor both have. Missing essential bones (hips, spine,
//! upper and lower arms and legs) are a [`HumanoidError`] naming them.
//!
//! Notation: `HumanBone` ≙ a canonical joint; a canonical bone runs from the joint of its
//! canonical parent to its own joint.

use std::collections::HashMap;

use super::{Bone, BoneOptions, Bones, Skeleton};

macro_rules! human_bones {
    ($($variant:ident = $name:literal, parent $parent:expr;)*) => {
        /// A joint of the canonical humanoid (VRM's names).
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum HumanBone { $($variant),* }

        impl HumanBone {
            /// Every canonical joint, parents before children.
            pub const ALL: &'static [HumanBone] = &[$(HumanBone::$variant),*];

            /// VRM's name of the joint (`leftUpperArm`).
            pub fn name(self) -> &'static str {
                match self { $(HumanBone::$variant => $name),* }
            }

            /// The canonical parent (`None` for the hips).
            pub fn parent(self) -> Option<HumanBone> {
                match self { $(HumanBone::$variant => $parent),* }
            }
        }
    };
}

use HumanBone as H;

human_bones! {
    Hips = "hips", parent None;
    Spine = "spine", parent Some(H::Hips);
    Chest = "chest", parent Some(H::Spine);
    UpperChest = "upperChest", parent Some(H::Chest);
    Neck = "neck", parent Some(H::UpperChest);
    Head = "head", parent Some(H::Neck);
    LeftShoulder = "leftShoulder", parent Some(H::UpperChest);
    LeftUpperArm = "leftUpperArm", parent Some(H::LeftShoulder);
    LeftLowerArm = "leftLowerArm", parent Some(H::LeftUpperArm);
    LeftHand = "leftHand", parent Some(H::LeftLowerArm);
    RightShoulder = "rightShoulder", parent Some(H::UpperChest);
    RightUpperArm = "rightUpperArm", parent Some(H::RightShoulder);
    RightLowerArm = "rightLowerArm", parent Some(H::RightUpperArm);
    RightHand = "rightHand", parent Some(H::RightLowerArm);
    LeftUpperLeg = "leftUpperLeg", parent Some(H::Hips);
    LeftLowerLeg = "leftLowerLeg", parent Some(H::LeftUpperLeg);
    LeftFoot = "leftFoot", parent Some(H::LeftLowerLeg);
    LeftToes = "leftToes", parent Some(H::LeftFoot);
    RightUpperLeg = "rightUpperLeg", parent Some(H::Hips);
    RightLowerLeg = "rightLowerLeg", parent Some(H::RightUpperLeg);
    RightFoot = "rightFoot", parent Some(H::RightLowerLeg);
    RightToes = "rightToes", parent Some(H::RightFoot);
}

impl HumanBone {
    /// The joints a garment transfer cannot do without.
    pub const ESSENTIAL: &'static [HumanBone] = &[
        H::Hips,
        H::Spine,
        H::LeftUpperLeg,
        H::LeftLowerLeg,
        H::RightUpperLeg,
        H::RightLowerLeg,
        H::LeftUpperArm,
        H::LeftLowerArm,
        H::RightUpperArm,
        H::RightLowerArm,
    ];

    /// Parses VRM's name (ASCII case-insensitive: VRM 0.x and 1.0 spell them alike).
    pub fn parse(name: &str) -> Option<HumanBone> {
        HumanBone::ALL.iter().copied().find(|h| h.name().eq_ignore_ascii_case(name))
    }

    fn is_left(self) -> bool {
        self.name().starts_with("left")
    }
}

/// A built-in rig naming convention: the joint name of each canonical bone it has, the
/// left side's; the right side's follows by [`Convention::mirror`].
struct Convention {
    name: &'static str,
    /// (canonical bone, joint name) for the centre and the left side.
    joints: &'static [(HumanBone, &'static str)],
    /// (left, right) name fragments, replaced in the left names to get the right ones.
    mirror: (&'static str, &'static str),
}

const CONVENTIONS: &[Convention] = &[
    Convention {
        name: "mixamo",
        joints: &[
            (H::Hips, "Hips"),
            (H::Spine, "Spine"),
            (H::Chest, "Spine1"),
            (H::UpperChest, "Spine2"),
            (H::Neck, "Neck"),
            (H::Head, "Head"),
            (H::LeftShoulder, "LeftShoulder"),
            (H::LeftUpperArm, "LeftArm"),
            (H::LeftLowerArm, "LeftForeArm"),
            (H::LeftHand, "LeftHand"),
            (H::LeftUpperLeg, "LeftUpLeg"),
            (H::LeftLowerLeg, "LeftLeg"),
            (H::LeftFoot, "LeftFoot"),
            (H::LeftToes, "LeftToeBase"),
        ],
        mirror: ("Left", "Right"),
    },
    Convention {
        name: "ue_mannequin",
        joints: &[
            (H::Hips, "pelvis"),
            (H::Spine, "spine_01"),
            (H::Chest, "spine_02"),
            (H::UpperChest, "spine_03"),
            (H::Neck, "neck_01"),
            (H::Head, "head"),
            (H::LeftShoulder, "clavicle_l"),
            (H::LeftUpperArm, "upperarm_l"),
            (H::LeftLowerArm, "lowerarm_l"),
            (H::LeftHand, "hand_l"),
            (H::LeftUpperLeg, "thigh_l"),
            (H::LeftLowerLeg, "calf_l"),
            (H::LeftFoot, "foot_l"),
            (H::LeftToes, "ball_l"),
        ],
        mirror: ("_l", "_r"),
    },
    Convention {
        name: "mpfb_default",
        joints: &[
            (H::Hips, "root"),
            (H::Spine, "spine04"),
            (H::Chest, "spine02"),
            (H::UpperChest, "spine01"),
            (H::Neck, "neck01"),
            (H::Head, "head"),
            (H::LeftShoulder, "clavicle.L"),
            (H::LeftUpperArm, "upperarm01.L"),
            (H::LeftLowerArm, "lowerarm01.L"),
            (H::LeftHand, "wrist.L"),
            (H::LeftUpperLeg, "upperleg01.L"),
            (H::LeftLowerLeg, "lowerleg01.L"),
            (H::LeftFoot, "foot.L"),
            (H::LeftToes, "toe1-1.L"),
        ],
        mirror: (".L", ".R"),
    },
];

/// The comparison key of a joint name: lower case, without three.js's reserved characters
/// and without a Mixamo namespace (`mixamorig:`, `mixamorig1:`, sanitised `mixamorig`).
fn name_key(name: &str) -> String {
    let kept: String = name.chars().filter(|c| !matches!(c, '[' | ']' | '.' | ':' | '/')).collect::<String>().to_ascii_lowercase();
    match kept.strip_prefix("mixamorig") {
        Some(rest) => rest.trim_start_matches(|c: char| c.is_ascii_digit()).to_owned(),
        None => kept,
    }
}

impl Convention {
    fn joint_names(&self) -> impl Iterator<Item = (HumanBone, String)> + '_ {
        self.joints.iter().flat_map(move |&(h, name)| {
            let left = (h, name.to_owned());
            let right = h.is_left().then(|| {
                let right = HumanBone::parse(&format!("right{}", &h.name()["left".len()..])).expect("every left bone has a right twin");
                (right, name.replace(self.mirror.0, self.mirror.1))
            });
            std::iter::once(left).chain(right)
        })
    }
}

/// A user's map from joint names to canonical bone names, applied to both skeletons.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HumanoidMap {
    pub joints: Vec<(String, HumanBone)>,
}

/// The canonical bones found on one skeleton and how they were named.
#[derive(Clone, Debug, PartialEq)]
pub struct HumanoidJoints {
    /// Joint index of each canonical bone found.
    pub joints: HashMap<HumanBone, usize>,
    /// "vrm", a built-in convention's name, "user" (only the user's map), or "none".
    pub convention: &'static str,
}

impl HumanoidJoints {
    /// Names the joints of `skeleton` as canonical bones (see the module header).
    pub fn of(skeleton: &Skeleton, user: &HumanoidMap) -> HumanoidJoints {
        let keys: Vec<String> = skeleton.joints.iter().map(|j| name_key(&j.name)).collect();
        let find = |name: &str| {
            let key = name_key(name);
            keys.iter().position(|k| *k == key)
        };
        let (mut joints, mut convention): (HashMap<HumanBone, usize>, &'static str) = match &skeleton.declared_humanoid {
            Some(declared) => {
                (declared.iter().filter(|(_, j)| *j < skeleton.joints.len()).map(|&(h, j)| (h, j)).collect(), "vrm")
            }
            None => CONVENTIONS
                .iter()
                .map(|c| (c.joint_names().filter_map(|(h, name)| find(&name).map(|j| (h, j))).collect::<HashMap<_, _>>(), c.name))
                .max_by_key(|(found, _)| found.len())
                .filter(|(found, _)| !found.is_empty())
                .unwrap_or_else(|| (HashMap::new(), "none")),
        };
        for (name, h) in &user.joints {
            if let Some(j) = skeleton.joints.iter().position(|joint| joint.name == *name).or_else(|| find(name)) {
                joints.retain(|_, &mut other| other != j);
                joints.insert(*h, j);
                if convention == "none" {
                    convention = "user";
                }
            }
        }
        HumanoidJoints { joints, convention }
    }

    fn missing_essential(&self) -> Vec<HumanBone> {
        HumanBone::ESSENTIAL.iter().copied().filter(|h| !self.joints.contains_key(h)).collect()
    }
}

/// Essential canonical bones that one of the skeletons lacks.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "the {which} skeleton has no joint for the essential humanoid bones {} (its joints read as the '{convention}' convention); \
     name its joints like Mixamo, the UE mannequin, MPFB or VRM, or map them with the bone_map option",
    .missing.iter().map(|h| h.name()).collect::<Vec<_>>().join(", ")
)]
pub struct HumanoidError {
    pub which: &'static str,
    pub missing: Vec<HumanBone>,
    pub convention: &'static str,
}

/// How the source bones found their target bones.
#[derive(Clone, Debug, PartialEq)]
pub enum BoneMatching {
    /// Same joint names: every bone of the rig.
    ByName,
    /// Through the canonical humanoid, with each side's convention.
    Humanoid { source_convention: &'static str, target_convention: &'static str },
}

/// The source bones the method uses and the matching target bone of each.
#[derive(Clone, Debug, PartialEq)]
pub struct MatchedBones {
    pub source: Bones,
    pub target: Vec<Bone>,
    pub matching: BoneMatching,
}

/// The bones of the method for a source and a target skeleton, positions scaled by `scale`.
pub fn matched_bones(source: &Skeleton, target: &Skeleton, options: &BoneOptions, scale: f64) -> Result<MatchedBones, HumanoidError> {
    let source_bones = Bones::new(source, options, scale);
    let target_bones = Bones::new(target, options, scale);
    let by_name: Option<Vec<Bone>> = source_bones.bones.iter().map(|b| target_bones.find(&b.name).map(|i| target_bones.bones[i].clone())).collect();
    // A source without bones has nothing to match: the caller reports it.
    if let Some(target) = by_name.filter(|t| !t.is_empty() || source_bones.is_empty()) {
        return Ok(MatchedBones { source: source_bones, target, matching: BoneMatching::ByName });
    }
    let mut s = HumanoidJoints::of(source, &options.humanoid);
    let mut t = HumanoidJoints::of(target, &options.humanoid);
    for (which, joints) in [("source", &s), ("target", &t)] {
        let missing = joints.missing_essential();
        if !missing.is_empty() {
            return Err(HumanoidError { which, missing, convention: joints.convention });
        }
    }
    align_head_with_neck(source, &mut s, target, &mut t);
    let both = |h: HumanBone| s.joints.contains_key(&h) && t.joints.contains_key(&h);
    let mut source_out = Vec::new();
    let mut target_out = Vec::new();
    for &h in HumanBone::ALL.iter().filter(|&&h| both(h)) {
        let mut parent = h.parent();
        while let Some(p) = parent.filter(|&p| !both(p)) {
            parent = p.parent();
        }
        let Some(p) = parent else { continue };
        let name = format!("{}>{}", p.name(), h.name());
        let bone = |skeleton: &Skeleton, joints: &HumanoidJoints| {
            let (head, tail) = (joints.joints[&p], joints.joints[&h]);
            Bone {
                parent: head,
                child: tail,
                name: name.clone(),
                head: skeleton.joints[head].position.as_dvec3() * scale,
                tail: skeleton.joints[tail].position.as_dvec3() * scale,
            }
        };
        let (sb, tb) = (bone(source, &s), bone(target, &t));
        // A degenerate bone on either side is dropped on both, keeping the lists parallel.
        if sb.length() < options.min_length as f64 * scale || tb.length() < options.min_length as f64 * scale {
            continue;
        }
        source_out.push(sb);
        target_out.push(tb);
    }
    Ok(MatchedBones {
        source: Bones { bones: source_out },
        target: target_out,
        matching: BoneMatching::Humanoid { source_convention: s.convention, target_convention: t.convention },
    })
}

/// Where one skeleton has no neck joint, its head joint may stand where the other's neck is:
/// coarse rigs often put their last spine joint at the base of the neck (the neck and the head
/// are one bone there). Each joint's height along the trunk is measured as its projection on
/// hips → the middle of the upper arms, over that length; when the neckless side's head lies
/// nearer the other side's neck than its head, the other side's neck joint takes the canonical
/// head's place (so the bone to the head ends where the neckless side's does). Without that, a
/// collar made at the base of the neck would be carried up the other body's whole neck.
fn align_head_with_neck(source: &Skeleton, s: &mut HumanoidJoints, target: &Skeleton, t: &mut HumanoidJoints) {
    if !align_one_side(source, s, target, t) {
        align_one_side(target, t, source, s);
    }
}

/// [`align_head_with_neck`] with `neckless` the side without a neck; whether it applied.
fn align_one_side(neckless: &Skeleton, neckless_joints: &HumanoidJoints, other: &Skeleton, other_joints: &mut HumanoidJoints) -> bool {
    if neckless_joints.joints.contains_key(&HumanBone::Neck) || !other_joints.joints.contains_key(&HumanBone::Neck) {
        return false;
    }
    let height = |skeleton: &Skeleton, joints: &HumanoidJoints, h: HumanBone| -> Option<f64> {
        let at = |h: HumanBone| joints.joints.get(&h).and_then(|&j| skeleton.joints.get(j)).map(|j| j.position.as_dvec3());
        let hips = at(HumanBone::Hips)?;
        let shoulders = 0.5 * (at(HumanBone::LeftUpperArm)? + at(HumanBone::RightUpperArm)?);
        let axis = shoulders - hips;
        let length2 = axis.length_squared();
        let joint = at(h)?;
        (length2 > 0.0).then(|| (joint - hips).dot(axis) / length2)
    };
    let (Some(head), Some(other_neck), Some(other_head)) =
        (height(neckless, neckless_joints, HumanBone::Head), height(other, other_joints, HumanBone::Neck), height(other, other_joints, HumanBone::Head))
    else {
        return true;
    };
    if (head - other_neck).abs() < (head - other_head).abs() {
        let neck = other_joints.joints.remove(&HumanBone::Neck).expect("checked above");
        other_joints.joints.insert(HumanBone::Head, neck);
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::skeleton::Joint;
    use glam::{DVec3, Vec3};

    /// A humanoid with the given joint names in canonical order (None: the rig lacks it),
    /// positions of a plain A-posed figure.
    fn rig(names: &[(&str, HumanBone)]) -> Skeleton {
        let place = |h: HumanBone| -> Vec3 {
            let side = if h.name().starts_with("left") { 1.0 } else { -1.0 };
            match h {
                H::Hips => Vec3::new(0.0, 1.0, 0.0),
                H::Spine => Vec3::new(0.0, 1.1, 0.0),
                H::Chest => Vec3::new(0.0, 1.2, 0.0),
                H::UpperChest => Vec3::new(0.0, 1.3, 0.0),
                H::Neck => Vec3::new(0.0, 1.5, 0.0),
                H::Head => Vec3::new(0.0, 1.6, 0.0),
                H::LeftShoulder | H::RightShoulder => Vec3::new(side * 0.05, 1.45, 0.0),
                H::LeftUpperArm | H::RightUpperArm => Vec3::new(side * 0.18, 1.42, 0.0),
                H::LeftLowerArm | H::RightLowerArm => Vec3::new(side * 0.35, 1.2, 0.0),
                H::LeftHand | H::RightHand => Vec3::new(side * 0.5, 1.0, 0.0),
                H::LeftUpperLeg | H::RightUpperLeg => Vec3::new(side * 0.1, 0.95, 0.0),
                H::LeftLowerLeg | H::RightLowerLeg => Vec3::new(side * 0.1, 0.5, 0.0),
                H::LeftFoot | H::RightFoot => Vec3::new(side * 0.1, 0.08, 0.0),
                H::LeftToes | H::RightToes => Vec3::new(side * 0.1, 0.02, 0.12),
            }
        };
        let mut joints: Vec<Joint> = Vec::new();
        let mut index: HashMap<HumanBone, usize> = HashMap::new();
        for &(name, h) in names {
            let mut parent = h.parent();
            while let Some(p) = parent.filter(|p| !index.contains_key(p)) {
                parent = p.parent();
            }
            index.insert(h, joints.len());
            joints.push(Joint { name: name.into(), parent: parent.map(|p| index[&p]), position: place(h) });
        }
        Skeleton { joints, declared_humanoid: None }
    }

    fn convention_rig(convention: &str, rename: impl Fn(&str) -> String) -> Skeleton {
        let c = CONVENTIONS.iter().find(|c| c.name == convention).unwrap();
        let mut names: Vec<(String, HumanBone)> = c.joint_names().map(|(h, n)| (rename(&n), h)).collect();
        names.sort_by_key(|(_, h)| *h);
        rig(&names.iter().map(|(n, h)| (n.as_str(), *h)).collect::<Vec<_>>())
    }

    #[test]
    fn every_convention_names_every_canonical_bone() {
        for c in CONVENTIONS {
            let found = HumanoidJoints::of(&convention_rig(c.name, str::to_owned), &HumanoidMap::default());
            assert_eq!(found.convention, c.name);
            assert_eq!(found.joints.len(), HumanBone::ALL.len(), "{}", c.name);
        }
    }

    #[test]
    fn mixamo_namespaces_and_three_js_sanitised_names_are_recognised() {
        for rename in [|n: &str| format!("mixamorig:{n}"), |n: &str| format!("mixamorig{n}"), |n: &str| format!("mixamorig1:{n}")] {
            let found = HumanoidJoints::of(&convention_rig("mixamo", rename), &HumanoidMap::default());
            assert_eq!((found.convention, found.joints.len()), ("mixamo", HumanBone::ALL.len()));
        }
        // three.js strips '.' too: MPFB default's `upperarm01.L` arrives as `upperarm01L`.
        let found = HumanoidJoints::of(&convention_rig("mpfb_default", |n| n.replace('.', "")), &HumanoidMap::default());
        assert_eq!((found.convention, found.joints.len()), ("mpfb_default", HumanBone::ALL.len()));
    }

    #[test]
    fn mixamo_and_mannequin_bones_correspond_canonically() {
        let ue = convention_rig("ue_mannequin", str::to_owned);
        let mixamo = convention_rig("mixamo", |n| format!("mixamorig:{n}"));
        let m = matched_bones(&ue, &mixamo, &BoneOptions::default(), 1.0).unwrap();
        assert_eq!(m.matching, BoneMatching::Humanoid { source_convention: "ue_mannequin", target_convention: "mixamo" });
        assert_eq!(m.source.len(), HumanBone::ALL.len() - 1);
        let thigh = m.source.find("leftUpperLeg>leftLowerLeg").unwrap();
        assert_eq!((ue.joints[m.source.bones[thigh].parent].name.as_str(), ue.joints[m.source.bones[thigh].child].name.as_str()), ("thigh_l", "calf_l"));
        assert_eq!(
            (mixamo.joints[m.target[thigh].parent].name.as_str(), mixamo.joints[m.target[thigh].child].name.as_str()),
            ("mixamorig:LeftUpLeg", "mixamorig:LeftLeg")
        );
        for (s, t) in m.source.bones.iter().zip(&m.target) {
            assert_eq!(s.name, t.name);
            assert!((s.head - t.head).length() < 1e-9 && (s.tail - t.tail).length() < 1e-9, "{}", s.name);
        }
    }

    #[test]
    fn optional_bones_missing_on_one_side_are_bridged() {
        let full = convention_rig("mixamo", str::to_owned);
        // A rig without chest, upper chest, shoulders or toes: its spine runs to the neck.
        let mut names: Vec<(String, HumanBone)> = CONVENTIONS[0]
            .joint_names()
            .filter(|(h, _)| !matches!(h, H::Chest | H::UpperChest | H::LeftShoulder | H::RightShoulder | H::LeftToes | H::RightToes))
            .map(|(h, n)| (n, h))
            .collect();
        names.sort_by_key(|(_, h)| *h);
        let sparse = rig(&names.iter().map(|(n, h)| (n.as_str(), *h)).collect::<Vec<_>>());
        let m = matched_bones(&full, &sparse, &BoneOptions::default(), 1.0).unwrap();
        for name in ["spine>neck", "spine>leftUpperArm", "leftUpperArm>leftLowerArm", "hips>rightUpperLeg"] {
            assert!(m.source.find(name).is_some(), "{name} in {:?}", m.source.bones.iter().map(|b| &b.name).collect::<Vec<_>>());
        }
        assert!(m.source.find("spine>chest").is_none());
    }

    /// A rig without chest, upper chest, shoulders or neck whose head joint stands at the base of
    /// the neck (where the full rig's neck is): its spine → head bone is matched to the full
    /// rig's bone ending at the neck, both ways round. With its head joint where the full rig's
    /// head is, it is matched to the head.
    #[test]
    fn a_neckless_rigs_head_at_the_base_of_the_neck_matches_the_other_rigs_neck() {
        let full = convention_rig("mixamo", str::to_owned);
        let names: Vec<(String, HumanBone)> = CONVENTIONS[0]
            .joint_names()
            .filter(|(h, _)| !matches!(h, H::Chest | H::UpperChest | H::Neck | H::LeftShoulder | H::RightShoulder | H::LeftToes | H::RightToes))
            .map(|(h, n)| (n, h))
            .collect();
        let mut neckless = rig(&names.iter().map(|(n, h)| (n.as_str(), *h)).collect::<Vec<_>>());
        let head_index = neckless.joints.iter().position(|j| names.iter().any(|(n, h)| *h == H::Head && *n == j.name)).expect("a head joint");
        let full_joint = |h: HumanBone| {
            let (_, name) = CONVENTIONS[0].joint_names().find(|(b, _)| *b == h).expect("named");
            full.joints.iter().find(|j| j.name == name).expect("in the rig").position.as_dvec3()
        };
        let bone_end = |m: &MatchedBones, on_target: bool| {
            let i = m.source.bones.iter().position(|b| b.name == "spine>head").expect("a spine > head bone");
            if on_target { m.target[i].tail } else { m.source.bones[i].tail }
        };
        // The head joint 2 cm above the full rig's neck: the full rig's bone ends at its neck.
        neckless.joints[head_index].position = (full_joint(H::Neck) + DVec3::new(0.0, 0.02, 0.0)).as_vec3();
        let m = matched_bones(&neckless, &full, &BoneOptions::default(), 1.0).unwrap();
        assert!((bone_end(&m, true) - full_joint(H::Neck)).length() < 1e-6, "the target's bone ends at {:?}", bone_end(&m, true));
        let m = matched_bones(&full, &neckless, &BoneOptions::default(), 1.0).unwrap();
        assert!((bone_end(&m, false) - full_joint(H::Neck)).length() < 1e-6, "the source's bone ends at {:?}", bone_end(&m, false));
        // The head joint where the full rig's head is: matched to the head.
        neckless.joints[head_index].position = full_joint(H::Head).as_vec3();
        let m = matched_bones(&neckless, &full, &BoneOptions::default(), 1.0).unwrap();
        assert!((bone_end(&m, true) - full_joint(H::Head)).length() < 1e-6);
    }

    #[test]
    fn same_rig_keeps_every_bone_by_name() {
        let a = convention_rig("ue_mannequin", str::to_owned);
        let m = matched_bones(&a, &a, &BoneOptions::default(), 1.0).unwrap();
        assert_eq!(m.matching, BoneMatching::ByName);
        assert_eq!(m.source, Bones::new(&a, &BoneOptions::default(), 1.0));
    }

    #[test]
    fn missing_essential_bones_are_named() {
        let ue = convention_rig("ue_mannequin", str::to_owned);
        let mut odd = convention_rig("mixamo", str::to_owned);
        for j in &mut odd.joints {
            j.name = j.name.replace("LeftForeArm", "L_Elbow").replace("RightUpLeg", "R_Thigh");
        }
        let e = matched_bones(&ue, &odd, &BoneOptions::default(), 1.0).unwrap_err();
        assert_eq!((e.which, e.missing.clone()), ("target", vec![H::RightUpperLeg, H::LeftLowerArm]));
        let message = e.to_string();
        assert!(message.contains("leftLowerArm") && message.contains("rightUpperLeg") && message.contains("bone_map"), "{message}");
        // The user's map fixes it.
        let options = BoneOptions {
            humanoid: HumanoidMap { joints: vec![("L_Elbow".into(), H::LeftLowerArm), ("R_Thigh".into(), H::RightUpperLeg)] },
            ..BoneOptions::default()
        };
        let m = matched_bones(&ue, &odd, &options, 1.0).unwrap();
        assert_eq!(m.source.len(), HumanBone::ALL.len() - 1);
    }

    #[test]
    fn a_declared_vrm_humanoid_wins_over_names() {
        let mut s = convention_rig("mixamo", |n| format!("J_{n}"));
        assert_eq!(HumanoidJoints::of(&s, &HumanoidMap::default()).convention, "none");
        // The joints are in canonical order (see `convention_rig`).
        s.declared_humanoid = Some((0..s.joints.len()).map(|j| (HumanBone::ALL[j], j)).collect());
        let found = HumanoidJoints::of(&s, &HumanoidMap::default());
        assert_eq!((found.convention, found.joints.len()), ("vrm", HumanBone::ALL.len()));
    }
}
