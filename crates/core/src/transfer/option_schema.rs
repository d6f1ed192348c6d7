//! The transfer's options in the schema of [`crate::options`]: every key a job may set on
//! [`TransferOptions`], with its stage, unit, kind and doc line. Options not listed here
//! (internal constants such as the regulariser ε) are not part of the job's interface.

use crate::options::{OptionKind, OptionSpec, OptionValue, Stage, Unit};
use crate::skeleton::HumanBone;

use super::collisions::CollisionMethod;
use super::{CorrespondenceKind, ReferenceBlend, SolverKind, TightThreshold, TransferOptions};

type Spec = OptionSpec<TransferOptions>;


fn number(n: f64) -> OptionValue {
    OptionValue::Number(n)
}

fn text(t: &str) -> OptionValue {
    OptionValue::Text(t.to_owned())
}

use OptionValue::Bool;
use Stage::{Collisions, Correspondence, Fit, Optimisation, ReferencePoints};
use Unit::{Centimetres, SquareCentimetres};

impl TransferOptions {
    /// The transfer's keys of the job options, in the order the README lists them.
    pub const SCHEMA: &'static [Spec] = &[
        Spec::new("correspondence", "Correspondence", Correspondence, Unit::None, OptionKind::Choice(&["auto", "same_topology", "skeleton_driven"]),
            "Source ↔ target body correspondence: identity for bodies of one topology, else a skeleton-driven registration (`auto`); or force either.",
            |o| text(match o.correspondence { CorrespondenceKind::Auto => "auto", CorrespondenceKind::SameTopology => "same_topology", CorrespondenceKind::SkeletonDriven => "skeleton_driven" }),
            |o, v| { o.correspondence = match v.text() { "same_topology" => CorrespondenceKind::SameTopology, "skeleton_driven" => CorrespondenceKind::SkeletonDriven, _ => CorrespondenceKind::Auto }; Ok(()) }),
        Spec::new("match_rest_pose", "Match rest pose", Correspondence, Unit::None, OptionKind::Bool,
            "Re-pose a target whose arms are in another rest pose (T- against A-pose) to the source's for the transfer, and pose the result back.",
            |o| Bool(o.bones.match_rest_pose), |o, v| { o.bones.match_rest_pose = v.boolean(); Ok(()) }),
        Spec::new("bone_map", "Bone map", Correspondence, Unit::None, OptionKind::Map,
            "`{ \"joint name\": \"leftUpperArm\" }`: humanoid bones (VRM's names) of joints no built-in rig convention names.",
            |o| OptionValue::Map(o.bones.humanoid.joints.iter().map(|(joint, bone)| (joint.clone(), bone.name().to_owned())).collect()),
            |o, v| {
                let OptionValue::Map(pairs) = v else { return Err("'bone_map' must be an object".into()) };
                let mut joints = Vec::with_capacity(pairs.len());
                for (joint, bone) in pairs {
                    let bone = HumanBone::parse(bone).ok_or_else(|| {
                        let names: Vec<&str> = HumanBone::ALL.iter().map(|h| h.name()).collect();
                        format!("'bone_map': {bone:?} for joint '{joint}' is not a humanoid bone ({})", names.join(", "))
                    })?;
                    joints.push((joint.clone(), bone));
                }
                o.bones.humanoid.joints = joints;
                Ok(())
            }),
        Spec::new("reference_blend", "Reference blend", ReferencePoints, Unit::None, OptionKind::Choice(&["scores", "pair"]),
            "How a vertex's reference bones are weighted: every bone within `tie_ratio` of the best by its score (`scores`), or the paper's best two (`pair`).",
            |o| text(match o.references.blend { ReferenceBlend::Scores => "scores", ReferenceBlend::Pair => "pair" }),
            |o, v| { o.references.blend = if v.text() == "pair" { ReferenceBlend::Pair } else { ReferenceBlend::Scores }; Ok(()) }),
        Spec::new("tie_ratio", "Tie ratio", ReferencePoints, Unit::None, OptionKind::range(1.0, f64::INFINITY),
            "Further reference bones fade in below this ratio of the best bone's score (1 keeps one).",
            |o| number(o.references.tie_ratio), |o, v| { o.references.tie_ratio = v.number(); Ok(()) }),
        Spec::new("alpha_loose", "Relative location α, loose", Optimisation, Unit::None, OptionKind::NON_NEGATIVE,
            "Weight α of the relative-location term (Eq. 2) on loose interior vertices: how strongly each keeps its place along and around its bone.",
            |o| number(o.alpha_loose), |o, v| { o.alpha_loose = v.number(); Ok(()) }),
        Spec::new("alpha_strong", "Relative location α, strong", Optimisation, Unit::None, OptionKind::NON_NEGATIVE,
            "Weight α of the relative-location term on boundaries, seams and tight regions, which keep their place on the body.",
            |o| number(o.alpha_strong), |o, v| { o.alpha_strong = v.number(); Ok(()) }),
        Spec::new("frame_smoothing_cm", "Frame smoothing", Optimisation, Centimetres, OptionKind::NON_NEGATIVE,
            "Radius over which the relative-location frames (bone point and direction) are averaged with their neighbours'; 0 = off.",
            |o| number(o.frame_smoothing_cm), |o, v| { o.frame_smoothing_cm = v.number(); Ok(()) }),
        Spec::new("shape_area_weights", "Area-weighted shape term", Optimisation, Unit::None, OptionKind::Bool,
            "Weight each triangle's shape term by its source area; `false` is the paper's unweighted sum.",
            |o| Bool(o.shape_area_weights), |o, v| { o.shape_area_weights = v.boolean(); Ok(()) }),
        Spec::new("shape_min_stretch", "Shape stretch floor", Optimisation, Unit::None, OptionKind::range(0.0, 1.0),
            "The shape term's 2D targets may not compress the fabric below this fraction of the proportional scaling's overall scale; 0 = the paper.",
            |o| number(o.shape_min_stretch), |o, v| { o.shape_min_stretch = v.number(); Ok(()) }),
        Spec::new("level_hem", "Level hems", Optimisation, Unit::None, OptionKind::Bool,
            "Keep hems that are level on the source level on the target (beyond the paper).",
            |o| Bool(o.hem.enabled), |o, v| { o.hem.enabled = v.boolean(); Ok(()) }),
        Spec::new("level_hem_weight", "Level hem weight", Optimisation, Unit::None, OptionKind::NON_NEGATIVE,
            "Weight of the level-hem term: how strongly neighbouring hem vertices keep their source height difference (cm units).",
            |o| number(o.hem.weight), |o, v| { o.hem.weight = v.number(); Ok(()) }),
        Spec::new("level_hem_free_beyond_cm", "Level hem: free beyond", Optimisation, Centimetres, OptionKind::NON_NEGATIVE,
            "Hem vertices farther than this from the source body keep their place on the body only horizontally (the level-hem term sets their height).",
            |o| number(o.hem.free_beyond_cm), |o, v| { o.hem.free_beyond_cm = v.number(); Ok(()) }),
        Spec::new("solver", "Linear solver", Optimisation, Unit::None, OptionKind::Choice(&["cholesky", "cg"]),
            "The global step's sparse solver: Cholesky factorisation reused across iterations, or warm-started preconditioned conjugate gradients.",
            |o| text(match o.solver { SolverKind::Cholesky => "cholesky", SolverKind::ConjugateGradient { .. } => "cg" }),
            |o, v| { o.solver = if v.text() == "cg" { SolverKind::conjugate_gradient() } else { SolverKind::Cholesky }; Ok(()) }),
        Spec::new("low_rank_max_dofs", "Low-rank update size", Optimisation, Unit::None,
            OptionKind::Number { min: 0.0, max: f64::INFINITY, integer: true, word: Some("auto"), nullable: false },
            "Cholesky: degrees of freedom a low-rank update of the factorisation absorbs before refactorising; 0 = refactorise on every change.",
            |o| o.low_rank_max_dofs.map_or_else(|| text("auto"), |d| number(d as f64)),
            |o, v| { o.low_rank_max_dofs = if v.is_null() || v.text() == "auto" { None } else { Some(v.number() as usize) }; Ok(()) }),
        Spec::new("max_iterations", "Iterations", Optimisation, Unit::None, OptionKind::count(0.0),
            "Local/global iterations at most per optimisation (before the collisions and after each collision step).",
            |o| number(o.max_iterations as f64), |o, v| { o.max_iterations = v.number() as usize; Ok(()) }),
        Spec::new("relative_tolerance", "Relative tolerance", Optimisation, Unit::None, OptionKind::NON_NEGATIVE,
            "An optimisation stops when one iteration lowers the energy by less than this fraction.",
            |o| number(o.relative_tolerance), |o, v| { o.relative_tolerance = v.number(); Ok(()) }),
        Spec::new("beta", "Fit weight β", Fit, Unit::None, OptionKind::NON_NEGATIVE,
            "Weight β of the fit term (Eq. 3): how strongly tight regions keep their source distance to the skin.",
            |o| number(o.beta), |o, v| { o.beta = v.number(); Ok(()) }),
        Spec::new("tight_threshold_cm", "Tight-region threshold", Fit, Centimetres,
            OptionKind::Number { min: 0.0, max: f64::INFINITY, integer: false, word: Some("auto"), nullable: false },
            "Garment triangles closer than this to the source body are tight (§5.2); `auto`: twice the 5th percentile of the garment–body distances plus 0.5 cm, at most 1.5 cm.",
            |o| match o.tight_threshold { TightThreshold::Fixed { cm } => number(cm), TightThreshold::Auto { .. } => text("auto") },
            |o, v| { o.tight_threshold = if v.text() == "auto" { TightThreshold::default() } else { TightThreshold::Fixed { cm: v.number() } }; Ok(()) }),
        Spec::new("tight_min_up", "Tight upward component", Fit, Unit::None, OptionKind::range(-1.0, 1.0),
            "A tight triangle's outward source normal must have an upward component above this; 0 relaxes only downward-facing regions.",
            |o| number(o.tight_min_up), |o, v| { o.tight_min_up = v.number(); Ok(()) }),
        Spec::new("tight_min_island_cm2", "Smallest tight piece", Fit, SquareCentimetres, OptionKind::NON_NEGATIVE,
            "Pieces of the tight set smaller than this source area (specks where loose fabric touches the body) are loose; 0 keeps every piece.",
            |o| number(o.tight_min_island_cm2), |o, v| { o.tight_min_island_cm2 = v.number(); Ok(()) }),
        Spec::new("tight_target_smoothing_cm", "Tight target smoothing", Fit, Centimetres, OptionKind::NON_NEGATIVE,
            "Radius over which the tight regions' proportional-scaling targets are smoothed before the optimisation; 0 = off.",
            |o| number(o.tight_target_smoothing_cm), |o, v| { o.tight_target_smoothing_cm = v.number(); Ok(()) }),
        Spec::new("feature_curve_smoothing_cm", "Fair seams and hems", Fit, Centimetres, OptionKind::NON_NEGATIVE,
            "Radius over which the seam and boundary curves' targets are smoothed along the curves, so graded outlines stay fair; 0 = off.",
            |o| number(o.feature_curve_smoothing_cm), |o, v| { o.feature_curve_smoothing_cm = v.number(); Ok(()) }),
        Spec::new("collision_method", "Collision method", Collisions, Unit::None, OptionKind::Choice(&["contact", "pin"]),
            "How a colliding vertex is resolved: a contact plane it may slide along, released when it pulls inward (`contact`), or the paper's pin of its p̂ and highest triangle into F, for good (`pin`).",
            |o| text(match o.collisions.method { CollisionMethod::Contact => "contact", CollisionMethod::Pin => "pin" }),
            |o, v| { o.collisions.method = if v.text() == "pin" { CollisionMethod::Pin } else { CollisionMethod::Contact }; Ok(()) }),
        Spec::new("loose_target_smoothing", "Loose target smoothing", Fit, Unit::None, OptionKind::NON_NEGATIVE,
            "The loose regions' proportional-scaling targets are smoothed over this many times their distance to the source body (fabric far from the skin does not copy its bulges); 0 = off (the paper).",
            |o| number(o.loose_target_smoothing), |o, v| { o.loose_target_smoothing = v.number(); Ok(()) }),
        Spec::new("loose_target_smoothing_max_cm", "Loose target smoothing radius", Fit, Centimetres, OptionKind::POSITIVE,
            "The largest radius of the loose target smoothing.",
            |o| number(o.loose_target_smoothing_max_cm), |o, v| { o.loose_target_smoothing_max_cm = v.number(); Ok(()) }),
        Spec::new("collision_batch", "Collision batch", Collisions, Unit::None, OptionKind::count(1.0),
            "Colliding vertices constrained per collision step, highest first (2 in the paper); a stalled front escalates it.",
            |o| number(o.collisions.batch_size as f64), |o, v| { o.collisions.batch_size = v.number() as usize; Ok(()) }),
        Spec::new("collision_batch_fraction", "Collision batch fraction", Collisions, Unit::None, OptionKind::range(0.0, 1.0),
            "Speed option: constrain at least this fraction of the vertices still colliding per step; 0 = off.",
            |o| number(o.collisions.batch_fraction), |o, v| { o.collisions.batch_fraction = v.number(); Ok(()) }),
        Spec::new("collision_batch_band_cm", "Collision band", Collisions, Centimetres, OptionKind::NON_NEGATIVE,
            "Every colliding vertex within this height below the highest is constrained in the same step (still top to bottom); 0 = the batch only (the paper).",
            |o| number(o.collisions.batch_band_cm), |o, v| { o.collisions.batch_band_cm = v.number(); Ok(()) }),
        Spec::new("collision_step_iterations", "Iterations per collision step", Collisions, Unit::None, OptionKind::count(0.0),
            "Iterations after each collision step before detecting again (once nothing collides the optimisation runs to the tolerance and detection looks again); 0 = to the tolerance every step (the paper).",
            |o| number(o.collisions.iterations_per_step as f64), |o, v| { o.collisions.iterations_per_step = v.number() as usize; Ok(()) }),
        Spec::new("max_collision_steps", "Collision steps", Collisions, Unit::None, OptionKind::count(0.0),
            "Collision steps at most per layer.",
            |o| number(o.collisions.max_steps as f64), |o, v| { o.collisions.max_steps = v.number() as usize; Ok(()) }),
    ];
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::options::set_option;

    #[test]
    fn every_key_reads_back_what_was_set_and_its_default_is_accepted() {
        let defaults = TransferOptions::default();
        for spec in TransferOptions::SCHEMA {
            let value = (spec.get)(&defaults);
            spec.check(&value).unwrap_or_else(|e| panic!("{}: the default {value:?} is refused: {e}", spec.key));
            let mut options = TransferOptions::default();
            assert_eq!(set_option(TransferOptions::SCHEMA, &mut options, spec.key, &value), Ok(true));
            assert_eq!((spec.get)(&options), value, "{}", spec.key);
        }
        let keys: std::collections::BTreeSet<&str> = TransferOptions::SCHEMA.iter().map(|s| s.key).collect();
        assert_eq!(keys.len(), TransferOptions::SCHEMA.len(), "keys are unique");
    }

    #[test]
    fn out_of_range_and_mistyped_values_are_refused_with_the_key() {
        let mut options = TransferOptions::default();
        for (key, value) in [
            ("alpha_loose", OptionValue::Number(-1.0)),
            ("shape_min_stretch", OptionValue::Number(1.5)),
            ("collision_batch", OptionValue::Number(0.0)),
            ("max_iterations", OptionValue::Number(2.5)),
            ("solver", OptionValue::Text("lu".into())),
            ("level_hem", OptionValue::Number(1.0)),
            ("tight_threshold_cm", OptionValue::Text("tight".into())),
        ] {
            let error = set_option(TransferOptions::SCHEMA, &mut options, key, &value).expect_err(key);
            assert!(error.contains(key), "{error}");
        }
        let bad_bone = OptionValue::Map(vec![("Arm".into(), "wing".into())]);
        assert!(set_option(TransferOptions::SCHEMA, &mut options, "bone_map", &bad_bone).is_err());
        assert_eq!(set_option(TransferOptions::SCHEMA, &mut options, "no_such_key", &OptionValue::Null), Ok(false));
    }
}
