//! Job options, with defaults, readable from JSON (the wasm API and `regrade --options`).

use regrade_core::patterns::{GradeOptions, PatternRest, PatternStart};
use regrade_core::skeleton::{HumanBone, HumanoidMap};
use regrade_core::transfer::{CorrespondenceKind, ReferenceBlend, SolverKind, TightThreshold, TransferOptions};
use serde_json::{json, Value};

use crate::{JobError, JobLimits};

/// Which transfer produces the output garment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// The paper's method (§4 + §5).
    Regrade,
    /// Proportional scaling alone (§4).
    Proportional,
    /// Skinning-like binding to the nearest body triangle.
    Skinning,
    /// Axis-aligned scaling by height and hip girth (Cordier et al. 2003).
    Axis,
}

impl Method {
    pub fn name(&self) -> &'static str {
        match self {
            Method::Regrade => "regrade",
            Method::Proportional => "proportional",
            Method::Skinning => "skinning",
            Method::Axis => "axis",
        }
    }

    pub fn parse(name: &str) -> Result<Method, JobError> {
        Ok(match name {
            "regrade" => Method::Regrade,
            "proportional" => Method::Proportional,
            "skinning" => Method::Skinning,
            "axis" => Method::Axis,
            other => return Err(JobError::BadOption(format!("unknown method '{other}' (regrade, proportional, skinning, axis)"))),
        })
    }
}

/// Everything a job can be told.
#[derive(Clone, Debug)]
pub struct JobOptions {
    pub method: Method,
    pub transfer: TransferOptions,
    /// Grade the sewing patterns (§5.5) of garments that have source patterns (UVs).
    pub patterns: bool,
    pub grade: GradeOptions,
    /// Measure the baselines beside the result.
    pub baselines: bool,
    /// Seam allowance drawn around each SVG panel, mm (0 for none).
    pub seam_allowance_mm: f64,
    /// Overlay the source panel outlines in the SVG.
    pub svg_source_overlay: bool,
    /// Write the target body into the output glTF too.
    pub include_body: bool,
    /// List per garment, in its own vertex order, the vertices of tight triangles and of
    /// the triangles made tight by collision handling (§5.2–5.3), for display.
    pub vertex_flags: bool,
    /// Input sizes and the time budget (`limits`).
    pub limits: JobLimits,
}

impl Default for JobOptions {
    fn default() -> Self {
        Self {
            method: Method::Regrade,
            transfer: TransferOptions::default(),
            patterns: true,
            grade: GradeOptions::default(),
            baselines: true,
            seam_allowance_mm: 10.0,
            svg_source_overlay: true,
            include_body: false,
            vertex_flags: false,
            limits: JobLimits::default(),
        }
    }
}

fn number(value: &Value, key: &str) -> Result<f64, JobError> {
    value.as_f64().filter(|v| v.is_finite()).ok_or_else(|| JobError::BadOption(format!("'{key}' must be a finite number")))
}

/// `bone_map`: `{ "joint name": "canonical bone" }` (VRM's names, e.g. "leftUpperArm").
fn bone_map(value: &Value) -> Result<HumanoidMap, JobError> {
    let object = value.as_object().ok_or_else(|| JobError::BadOption("'bone_map' must be an object { joint name: humanoid bone }".into()))?;
    let mut joints = Vec::with_capacity(object.len());
    for (joint, bone) in object {
        let bone = bone.as_str().and_then(HumanBone::parse).ok_or_else(|| {
            let names: Vec<&str> = HumanBone::ALL.iter().map(|h| h.name()).collect();
            JobError::BadOption(format!("'bone_map': {bone} for joint '{joint}' is not a humanoid bone ({})", names.join(", ")))
        })?;
        joints.push((joint.clone(), bone));
    }
    Ok(HumanoidMap { joints })
}

fn boolean(value: &Value, key: &str) -> Result<bool, JobError> {
    value.as_bool().ok_or_else(|| JobError::BadOption(format!("'{key}' must be true or false")))
}

impl JobOptions {
    /// Reads options from a JSON object; unknown keys are an error (a typo must not pass
    /// silently). Keys: method, solver ("cholesky" | "cg"), tight_threshold_cm (number or
    /// "auto"), tight_min_up, tight_min_island_cm2 (0 = keep every piece), tight_target_smoothing_cm (0 = off), shape_area_weights, shape_min_stretch (0 = off), alpha_loose, alpha_strong, beta, frame_smoothing_cm (0 = off), max_iterations, relative_tolerance,
    /// collision_batch, collision_batch_fraction, collision_batch_band_cm (0 = off), max_collision_steps, collision_step_iterations (0 = to the tolerance), low_rank_max_dofs (0 = refactorise on every change), level_hem, patterns, pattern_start ("best" | "source" | "lscm"),
    /// pattern_rest ("source" | "garment"), pattern_stretch_limit (null = off),
    /// pattern_held_run_mm (0 = hold every boundary edge),
    /// baselines, seam_allowance_mm, svg_source_overlay, include_body, vertex_flags,
    /// bone_map (`{ joint name: humanoid bone }` for rigs no built-in convention names),
    /// correspondence ("auto" | "same_topology" | "skeleton_driven"), match_rest_pose
    /// (default true), and the limits (`JobLimits::KEYS`).
    pub fn from_json(value: &Value) -> Result<JobOptions, JobError> {
        let mut options = JobOptions::default();
        let Some(object) = value.as_object() else {
            return Err(JobError::BadOption("options must be a JSON object".into()));
        };
        for (key, v) in object {
            let t = &mut options.transfer;
            match key.as_str() {
                "method" => options.method = Method::parse(v.as_str().unwrap_or(""))?,
                "solver" => {
                    t.solver = match v.as_str() {
                        Some("cholesky") => SolverKind::Cholesky,
                        Some("cg") => SolverKind::ConjugateGradient { relative_tolerance: 1e-8, max_iterations: 2000 },
                        _ => return Err(JobError::BadOption("'solver' must be \"cholesky\" or \"cg\"".into())),
                    }
                }
                "tight_threshold_cm" => {
                    t.tight_threshold = match v.as_str() {
                        Some("auto") => TightThreshold::default(),
                        _ => TightThreshold::Fixed { cm: number(v, key)? },
                    }
                }
                "tight_min_up" => t.tight_min_up = number(v, key)?.clamp(-1.0, 1.0),
                "shape_area_weights" => t.shape_area_weights = boolean(v, key)?,
                "shape_min_stretch" => t.shape_min_stretch = number(v, key)?.clamp(0.0, 1.0),
                "tight_target_smoothing_cm" => t.tight_target_smoothing_cm = number(v, key)?.max(0.0),
                "tight_min_island_cm2" => t.tight_min_island_cm2 = number(v, key)?.max(0.0),
                "alpha_loose" => t.alpha_loose = number(v, key)?,
                "alpha_strong" => t.alpha_strong = number(v, key)?,
                "beta" => t.beta = number(v, key)?,
                "frame_smoothing_cm" => t.frame_smoothing_cm = number(v, key)?.max(0.0),
                "max_iterations" => t.max_iterations = number(v, key)?.max(0.0) as usize,
                "relative_tolerance" => t.relative_tolerance = number(v, key)?,
                "collision_batch" => t.collisions.batch_size = number(v, key)?.max(1.0) as usize,
                "collision_batch_fraction" => t.collisions.batch_fraction = number(v, key)?.clamp(0.0, 1.0),
                "collision_batch_band_cm" => t.collisions.batch_band_cm = number(v, key)?.max(0.0),
                "max_collision_steps" => t.collisions.max_steps = number(v, key)?.max(0.0) as usize,
                "collision_step_iterations" => t.collisions.iterations_per_step = number(v, key)?.max(0.0) as usize,
                "low_rank_max_dofs" => t.low_rank_max_dofs = Some(number(v, key)?.max(0.0) as usize),
                "level_hem" => t.hem.enabled = boolean(v, key)?,
                "reference_blend" => {
                    t.references.blend = match v.as_str() {
                        Some("scores") => ReferenceBlend::Scores,
                        Some("pair") => ReferenceBlend::Pair,
                        _ => return Err(JobError::BadOption("'reference_blend' must be \"scores\" or \"pair\"".into())),
                    }
                }
                "tie_ratio" => t.references.tie_ratio = number(v, key)?.max(1.0),
                "patterns" => options.patterns = boolean(v, key)?,
                "pattern_start" => {
                    options.grade.start = match v.as_str() {
                        Some("source") => PatternStart::Source,
                        Some("lscm") => PatternStart::Lscm,
                        Some("best") => PatternStart::Best,
                        _ => return Err(JobError::BadOption("'pattern_start' must be \"best\", \"source\" or \"lscm\"".into())),
                    }
                }
                "pattern_rest" => {
                    options.grade.rest = match v.as_str() {
                        Some("source") => PatternRest::Source,
                        Some("garment") => PatternRest::Garment,
                        _ => return Err(JobError::BadOption("'pattern_rest' must be \"source\" or \"garment\"".into())),
                    }
                }
                "pattern_held_run_mm" => options.grade.held_run_length = number(v, key)?.max(0.0) / 1000.0,
                "pattern_stretch_limit" => {
                    // null: never refine for least stretch; a number ≥ 1 (1 = every panel).
                    options.grade.stretch_limit = if v.is_null() { f64::INFINITY } else { number(v, key)?.max(1.0) };
                }
                "baselines" => options.baselines = boolean(v, key)?,
                "seam_allowance_mm" => options.seam_allowance_mm = number(v, key)?.max(0.0),
                "svg_source_overlay" => options.svg_source_overlay = boolean(v, key)?,
                "include_body" => options.include_body = boolean(v, key)?,
                "bone_map" => t.bones.humanoid = bone_map(v)?,
                "match_rest_pose" => t.bones.match_rest_pose = boolean(v, key)?,
                "correspondence" => {
                    t.correspondence = match v.as_str() {
                        Some("auto") => CorrespondenceKind::Auto,
                        Some("same_topology") => CorrespondenceKind::SameTopology,
                        Some("skeleton_driven") => CorrespondenceKind::SkeletonDriven,
                        _ => return Err(JobError::BadOption("'correspondence' must be \"auto\", \"same_topology\" or \"skeleton_driven\"".into())),
                    }
                }
                "vertex_flags" => options.vertex_flags = boolean(v, key)?,
                limit if JobLimits::KEYS.contains(&limit) => options.limits.set(limit, v)?,
                other => return Err(JobError::BadOption(format!("unknown option '{other}'"))),
            }
        }
        Ok(options)
    }

    /// The options as they were used, for the report.
    pub fn to_json(&self) -> Value {
        let t = &self.transfer;
        json!({
            "method": self.method.name(),
            "solver": match t.solver { SolverKind::Cholesky => "cholesky", SolverKind::ConjugateGradient { .. } => "cg" },
            "tight_threshold_cm": match t.tight_threshold { TightThreshold::Fixed { cm } => json!(cm), TightThreshold::Auto { .. } => json!("auto") },
            "tight_min_up": t.tight_min_up,
            "shape_area_weights": t.shape_area_weights,
            "shape_min_stretch": t.shape_min_stretch,
            "tight_target_smoothing_cm": t.tight_target_smoothing_cm,
            "tight_min_island_cm2": t.tight_min_island_cm2,
            "alpha_loose": t.alpha_loose,
            "alpha_strong": t.alpha_strong,
            "beta": t.beta,
            "frame_smoothing_cm": t.frame_smoothing_cm,
            "max_iterations": t.max_iterations,
            "relative_tolerance": t.relative_tolerance,
            "collision_batch": t.collisions.batch_size,
            "collision_batch_fraction": t.collisions.batch_fraction,
            "collision_batch_band_cm": t.collisions.batch_band_cm,
            "max_collision_steps": t.collisions.max_steps,
            "collision_step_iterations": t.collisions.iterations_per_step,
            "low_rank_max_dofs": t.low_rank_max_dofs.map_or(json!("auto"), |d| json!(d)),
            "level_hem": t.hem.enabled,
            "reference_blend": match t.references.blend { ReferenceBlend::Scores => "scores", ReferenceBlend::Pair => "pair" },
            "tie_ratio": t.references.tie_ratio,
            "patterns": self.patterns,
            "pattern_start": match self.grade.start { PatternStart::Source => "source", PatternStart::Lscm => "lscm", PatternStart::Best => "best" },
            "pattern_rest": match self.grade.rest { PatternRest::Source => "source", PatternRest::Garment => "garment" },
            "pattern_held_run_mm": self.grade.held_run_length * 1000.0,
            "pattern_stretch_limit": if self.grade.stretch_limit.is_finite() { json!(self.grade.stretch_limit) } else { Value::Null },
            "baselines": self.baselines,
            "seam_allowance_mm": self.seam_allowance_mm,
            "svg_source_overlay": self.svg_source_overlay,
            "include_body": self.include_body,
            "correspondence": match t.correspondence {
                CorrespondenceKind::Auto => "auto",
                CorrespondenceKind::SameTopology => "same_topology",
                CorrespondenceKind::SkeletonDriven => "skeleton_driven",
            },
            "match_rest_pose": t.bones.match_rest_pose,
            "bone_map": t.bones.humanoid.joints.iter().map(|(joint, bone)| (joint.clone(), json!(bone.name()))).collect::<serde_json::Map<_, _>>(),
            "vertex_flags": self.vertex_flags,
            "limits": self.limits.to_json(),
            "length_unit_internal": "cm",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `frame_smoothing_cm` reaches the transfer options, is echoed in the report's options,
    /// clamps below at 0 (off) and rejects a non-number.
    #[test]
    fn frame_smoothing_is_an_option() {
        assert_eq!(JobOptions::default().transfer.frame_smoothing_cm, 4.0);
        let off = JobOptions::from_json(&json!({ "frame_smoothing_cm": 0 })).unwrap();
        assert_eq!(off.transfer.frame_smoothing_cm, 0.0);
        assert_eq!(off.to_json()["frame_smoothing_cm"], json!(0.0));
        assert_eq!(JobOptions::from_json(&json!({ "frame_smoothing_cm": -2 })).unwrap().transfer.frame_smoothing_cm, 0.0);
        assert!(JobOptions::from_json(&json!({ "frame_smoothing_cm": "wide" })).is_err());
    }

    #[test]
    fn collision_batch_band_is_an_option() {
        assert_eq!(JobOptions::default().transfer.collisions.batch_band_cm, 0.0);
        let half = JobOptions::from_json(&json!({ "collision_batch_band_cm": 0.5 })).unwrap();
        assert_eq!(half.transfer.collisions.batch_band_cm, 0.5);
        assert_eq!(half.to_json()["collision_batch_band_cm"], json!(0.5));
        assert_eq!(JobOptions::from_json(&json!({ "collision_batch_band_cm": -1 })).unwrap().transfer.collisions.batch_band_cm, 0.0);
        assert!(JobOptions::from_json(&json!({ "collision_batch_band_cm": "wide" })).is_err());
    }

    #[test]
    fn collision_step_iterations_is_an_option() {
        assert_eq!(JobOptions::default().transfer.collisions.iterations_per_step, 0);
        let one = JobOptions::from_json(&json!({ "collision_step_iterations": 1 })).unwrap();
        assert_eq!(one.transfer.collisions.iterations_per_step, 1);
        assert_eq!(one.to_json()["collision_step_iterations"], json!(1));
        assert_eq!(JobOptions::from_json(&json!({ "collision_step_iterations": -3 })).unwrap().transfer.collisions.iterations_per_step, 0);
        assert!(JobOptions::from_json(&json!({ "collision_step_iterations": "few" })).is_err());
    }

    #[test]
    fn the_pattern_stretch_limit_is_an_option() {
        assert_eq!(JobOptions::default().grade.stretch_limit, 1.003);
        assert_eq!(JobOptions::default().to_json()["pattern_stretch_limit"], json!(1.003));
        let off = JobOptions::from_json(&json!({ "pattern_stretch_limit": null })).unwrap();
        assert_eq!(off.grade.stretch_limit, f64::INFINITY);
        assert_eq!(off.to_json()["pattern_stretch_limit"], Value::Null);
        assert_eq!(JobOptions::from_json(&json!({ "pattern_stretch_limit": 0.5 })).unwrap().grade.stretch_limit, 1.0);
        assert!(JobOptions::from_json(&json!({ "pattern_stretch_limit": "low" })).is_err());
    }

    #[test]
    fn pattern_held_runs_the_tight_normal_and_area_weights_are_options() {
        assert_eq!(JobOptions::default().grade.held_run_length, 0.2);
        assert_eq!(JobOptions::default().to_json()["pattern_held_run_mm"], json!(200.0));
        let edges = JobOptions::from_json(&json!({ "pattern_held_run_mm": 0 })).unwrap();
        assert_eq!(edges.grade.held_run_length, 0.0);
        assert_eq!(JobOptions::from_json(&json!({ "pattern_held_run_mm": 50 })).unwrap().grade.held_run_length, 0.05);
        assert!(JobOptions::from_json(&json!({ "pattern_held_run_mm": "long" })).is_err());
        assert_eq!(JobOptions::default().transfer.tight_min_up, 0.0);
        let sideways = JobOptions::from_json(&json!({ "tight_min_up": 0.2 })).unwrap();
        assert_eq!(sideways.transfer.tight_min_up, 0.2);
        assert_eq!(sideways.to_json()["tight_min_up"], json!(0.2));
        assert_eq!(JobOptions::from_json(&json!({ "tight_min_up": 3 })).unwrap().transfer.tight_min_up, 1.0);
        assert!(JobOptions::default().transfer.shape_area_weights);
        let printed = JobOptions::from_json(&json!({ "shape_area_weights": false })).unwrap();
        assert!(!printed.transfer.shape_area_weights);
        assert_eq!(printed.to_json()["shape_area_weights"], json!(false));
        assert_eq!(JobOptions::default().transfer.tight_target_smoothing_cm, 1.0);
        let unsmoothed = JobOptions::from_json(&json!({ "tight_target_smoothing_cm": 0 })).unwrap();
        assert_eq!(unsmoothed.transfer.tight_target_smoothing_cm, 0.0);
        assert_eq!(unsmoothed.to_json()["tight_target_smoothing_cm"], json!(0.0));
        assert_eq!(JobOptions::default().transfer.shape_min_stretch, 0.5);
        let paper = JobOptions::from_json(&json!({ "shape_min_stretch": 0 })).unwrap();
        assert_eq!(paper.transfer.shape_min_stretch, 0.0);
        assert_eq!(paper.to_json()["shape_min_stretch"], json!(0.0));
        assert_eq!(JobOptions::from_json(&json!({ "shape_min_stretch": 2 })).unwrap().transfer.shape_min_stretch, 1.0);
        assert_eq!(JobOptions::default().transfer.tight_min_island_cm2, 2.0);
        let every_piece = JobOptions::from_json(&json!({ "tight_min_island_cm2": 0 })).unwrap();
        assert_eq!(every_piece.transfer.tight_min_island_cm2, 0.0);
        assert_eq!(every_piece.to_json()["tight_min_island_cm2"], json!(0.0));
        assert_eq!(JobOptions::from_json(&json!({ "tight_min_island_cm2": -3 })).unwrap().transfer.tight_min_island_cm2, 0.0);
    }
}
