//! Job options: the job's own keys in the option schema ([`regrade_core::options`]) beside
//! the transfer's and the grading's, read from and written to JSON (the wasm API and
//! `regrade --options`).

use regrade_core::options::{describe, OptionKind, OptionSpec, OptionValue, Stage, Unit};
use regrade_core::patterns::GradeOptions;
use regrade_core::transfer::TransferOptions;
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

/// A set of defaults a job starts from; the options it names override them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Preset {
    /// What measures best (quality first, then speed).
    Default,
    /// The paper's procedure (`TransferOptions::paper`): targets as proportional scaling gives
    /// them, collisions two at a time by pinning, each step to convergence.
    Paper,
}

impl Preset {
    pub fn name(&self) -> &'static str {
        match self {
            Preset::Default => "default",
            Preset::Paper => "paper",
        }
    }

    fn transfer(&self) -> TransferOptions {
        match self {
            Preset::Default => TransferOptions::default(),
            Preset::Paper => TransferOptions::paper(),
        }
    }
}

/// Everything a job can be told.
#[derive(Clone, Debug)]
pub struct JobOptions {
    pub preset: Preset,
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
            preset: Preset::Default,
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

use OptionValue::Bool;

const MEBIBYTE: f64 = (1u64 << 20) as f64;

/// One option of any of the job's three schemas.
#[derive(Clone, Copy)]
pub enum AnySpec {
    Job(&'static OptionSpec<JobOptions>),
    Transfer(&'static OptionSpec<TransferOptions>),
    Grade(&'static OptionSpec<GradeOptions>),
}

macro_rules! each_spec {
    ($self:expr, $spec:ident => $body:expr) => {
        match $self {
            AnySpec::Job($spec) => $body,
            AnySpec::Transfer($spec) => $body,
            AnySpec::Grade($spec) => $body,
        }
    };
}

impl AnySpec {
    pub fn key(&self) -> &'static str {
        each_spec!(self, s => s.key)
    }
    pub fn label(&self) -> &'static str {
        each_spec!(self, s => s.label)
    }
    pub fn stage(&self) -> Stage {
        each_spec!(self, s => s.stage)
    }
    pub fn unit(&self) -> Unit {
        each_spec!(self, s => s.unit)
    }
    pub fn kind(&self) -> OptionKind {
        each_spec!(self, s => s.kind)
    }
    pub fn doc(&self) -> &'static str {
        each_spec!(self, s => s.doc)
    }

    /// The value in `options`.
    pub fn get(&self, options: &JobOptions) -> OptionValue {
        match self {
            AnySpec::Job(s) => (s.get)(options),
            AnySpec::Transfer(s) => (s.get)(&options.transfer),
            AnySpec::Grade(s) => (s.get)(&options.grade),
        }
    }

    /// The value in `options` as JSON (an integer option's as an integer).
    pub fn json(&self, options: &JobOptions) -> Value {
        match (self.kind(), self.get(options)) {
            (OptionKind::Number { integer: true, .. }, OptionValue::Number(n)) => json!(n as u64),
            (_, value) => json_value(&value),
        }
    }

    /// Checks `value` against the option's kind and sets it.
    pub fn set(&self, options: &mut JobOptions, value: &OptionValue) -> Result<(), String> {
        match self {
            AnySpec::Job(s) => s.check(value).and_then(|()| (s.set)(options, value)),
            AnySpec::Transfer(s) => s.check(value).and_then(|()| (s.set)(&mut options.transfer, value)),
            AnySpec::Grade(s) => s.check(value).and_then(|()| (s.set)(&mut options.grade, value)),
        }
    }
}

/// A JSON value as an option value; `None` for what no option takes (arrays, nested objects).
pub fn option_value(value: &Value) -> Option<OptionValue> {
    Some(match value {
        Value::Null => OptionValue::Null,
        Value::Bool(b) => OptionValue::Bool(*b),
        Value::Number(n) => OptionValue::Number(n.as_f64()?),
        Value::String(s) => OptionValue::Text(s.clone()),
        Value::Object(map) => OptionValue::Map(map.iter().map(|(k, v)| Some((k.clone(), v.as_str()?.to_owned()))).collect::<Option<_>>()?),
        Value::Array(_) => return None,
    })
}

/// An option value as JSON (whole numbers as integers).
pub fn json_value(value: &OptionValue) -> Value {
    match value {
        OptionValue::Null => Value::Null,
        OptionValue::Bool(b) => json!(b),
        OptionValue::Number(n) => json!(n),
        OptionValue::Text(t) => json!(t),
        OptionValue::Map(pairs) => Value::Object(pairs.iter().map(|(k, v)| (k.clone(), json!(v))).collect()),
    }
}

impl JobOptions {
    /// The keys of the job itself: what it outputs, and its limits.
    pub const SCHEMA: &'static [OptionSpec<JobOptions>] = &[
        OptionSpec::new("preset", "Preset", Stage::Method, Unit::None, OptionKind::Choice(&["default", "paper"]),
            "The defaults the other options start from: what measures best, or the paper's procedure (proportional-scaling targets as they are, collisions pinned two at a time, each step to convergence). Options named beside it override it.",
            |o| OptionValue::Text(o.preset.name().into()),
            |o, v| {
                o.preset = if v.text() == "paper" { Preset::Paper } else { Preset::Default };
                o.transfer = o.preset.transfer();
                Ok(())
            }),
        OptionSpec::new("method", "Method", Stage::Method, Unit::None, OptionKind::Choice(&["regrade", "proportional", "skinning", "axis"]),
            "Which transfer makes the output garment: the paper's method, or one of the baselines (proportional scaling, skinning, axis-aligned scaling).",
            |o| OptionValue::Text(o.method.name().into()),
            |o, v| { o.method = Method::parse(v.text()).map_err(|e| e.to_string())?; Ok(()) }),
        OptionSpec::new("patterns", "Grade patterns", Stage::Output, Unit::None, OptionKind::Bool,
            "Grade the sewing patterns (§5.5) of garments that have source patterns (UVs) and write the SVG.",
            |o| Bool(o.patterns), |o, v| { o.patterns = v.boolean(); Ok(()) }),
        OptionSpec::new("baselines", "Baselines", Stage::Output, Unit::None, OptionKind::Bool,
            "Measure the baselines (proportional scaling, skinning, axis-aligned scaling) beside the result.",
            |o| Bool(o.baselines), |o, v| { o.baselines = v.boolean(); Ok(()) }),
        OptionSpec::new("seam_allowance_mm", "Seam allowance", Stage::Output, Unit::Millimetres, OptionKind::NON_NEGATIVE,
            "Seam allowance drawn around each SVG panel as its cutting line; 0 = none.",
            |o| OptionValue::Number(o.seam_allowance_mm), |o, v| { o.seam_allowance_mm = v.number(); Ok(()) }),
        OptionSpec::new("svg_source_overlay", "Source overlay", Stage::Output, Unit::None, OptionKind::Bool,
            "Draw the source panels (dashed) under the graded ones in the SVG.",
            |o| Bool(o.svg_source_overlay), |o, v| { o.svg_source_overlay = v.boolean(); Ok(()) }),
        OptionSpec::new("include_body", "Include body", Stage::Output, Unit::None, OptionKind::Bool,
            "Write the target body into the output glTF too.",
            |o| Bool(o.include_body), |o, v| { o.include_body = v.boolean(); Ok(()) }),
        OptionSpec::new("vertex_flags", "Vertex flags", Stage::Output, Unit::None, OptionKind::Bool,
            "List per garment, in its own vertex order, the tight vertices and those the collision handling constrained (`tight_vertices`, `collision_vertices`).",
            |o| Bool(o.vertex_flags), |o, v| { o.vertex_flags = v.boolean(); Ok(()) }),
        OptionSpec::new("time_limit_s", "Time limit", Stage::Limits, Unit::Seconds,
            OptionKind::Number { min: f64::MIN_POSITIVE, max: f64::INFINITY, integer: false, word: None, nullable: true },
            "Wall-clock budget of the whole job; null = none.",
            |o| o.limits.time_limit_s.map_or(OptionValue::Null, OptionValue::Number),
            |o, v| { o.limits.time_limit_s = if v.is_null() { None } else { Some(v.number()) }; Ok(()) }),
        OptionSpec::new("max_input_vertices", "Input vertices", Stage::Limits, Unit::None, OptionKind::count(1.0),
            "Vertices a file may declare.",
            |o| OptionValue::Number(o.limits.input.max_vertices as f64), |o, v| { o.limits.input.max_vertices = v.number() as u64; Ok(()) }),
        OptionSpec::new("max_input_triangles", "Input triangles", Stage::Limits, Unit::None, OptionKind::count(1.0),
            "Triangles a file may declare.",
            |o| OptionValue::Number(o.limits.input.max_triangles as f64), |o, v| { o.limits.input.max_triangles = v.number() as u64; Ok(()) }),
        OptionSpec::new("max_input_mb", "Input size", Stage::Limits, Unit::Mebibytes, OptionKind::POSITIVE,
            "Bytes a file may hold and decode to.",
            |o| OptionValue::Number(o.limits.input.max_decoded_bytes as f64 / MEBIBYTE),
            |o, v| {
                let bytes = v.number() * MEBIBYTE;
                o.limits.input.max_decoded_bytes = bytes as u64;
                o.limits.input.max_file_bytes = bytes.min(usize::MAX as f64) as usize;
                Ok(())
            }),
        OptionSpec::new("max_garment_triangles", "Garment triangles", Stage::Limits, Unit::None, OptionKind::count(1.0),
            "Triangles of one garment layer.",
            |o| OptionValue::Number(o.limits.max_garment_triangles as f64), |o, v| { o.limits.max_garment_triangles = v.number() as usize; Ok(()) }),
    ];

    /// Every option a job takes, by stage, in the schema's order within a stage.
    pub fn schema() -> Vec<AnySpec> {
        let mut all: Vec<AnySpec> = JobOptions::SCHEMA.iter().map(AnySpec::Job).collect();
        all.extend(TransferOptions::SCHEMA.iter().map(AnySpec::Transfer));
        all.extend(GradeOptions::SCHEMA.iter().map(AnySpec::Grade));
        all.sort_by_key(|s| s.stage());
        all
    }

    /// Reads options from a JSON object; unknown keys and values outside an option's range
    /// are errors (a typo must not pass silently). The keys: [`JobOptions::schema`].
    pub fn from_json(value: &Value) -> Result<JobOptions, JobError> {
        let Some(object) = value.as_object() else {
            return Err(JobError::BadOption("options must be a JSON object".into()));
        };
        let schema = JobOptions::schema();
        let mut options = JobOptions::default();
        // The preset first: the other keys override it.
        let keys = object.keys().filter(|k| *k == "preset").chain(object.keys().filter(|k| *k != "preset"));
        for key in keys {
            let v = &object[key];
            let spec = schema.iter().find(|s| s.key() == key).ok_or_else(|| JobError::BadOption(format!("unknown option '{key}'")))?;
            let value = option_value(v).ok_or_else(|| JobError::BadOption(format!("'{key}' must be {}", describe(&spec.kind()))))?;
            spec.set(&mut options, &value).map_err(JobError::BadOption)?;
        }
        Ok(options)
    }

    /// The options as they were used, every key, for the report.
    pub fn to_json(&self) -> Value {
        Value::Object(JobOptions::schema().iter().map(|s| (s.key().to_owned(), s.json(self))).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use regrade_core::transfer::{SolverKind, TightThreshold};

    /// Every key of the schema: its default is accepted, and what is set reads back.
    #[test]
    fn every_option_round_trips_through_json() {
        let defaults = JobOptions::default().to_json();
        let schema = JobOptions::schema();
        assert_eq!(defaults.as_object().map(|o| o.len()), Some(schema.len()), "one entry per key");
        let again = JobOptions::from_json(&defaults).expect("the defaults are valid options");
        assert_eq!(again.to_json(), defaults);
        let keys: std::collections::BTreeSet<&str> = schema.iter().map(|s| s.key()).collect();
        assert_eq!(keys.len(), schema.len(), "no key in two schemas");
    }

    #[test]
    fn options_reach_the_stage_they_tune() {
        let o = JobOptions::from_json(&json!({
            "frame_smoothing_cm": 0, "collision_batch_band_cm": 0.5, "collision_step_iterations": 1,
            "pattern_stretch_limit": null, "pattern_held_run_mm": 50, "tight_min_up": 0.2,
            "shape_area_weights": false, "tight_threshold_cm": 1.2, "solver": "cg", "time_limit_s": null,
            "max_input_mb": 2, "bone_map": { "bone_3": "leftUpperLeg" }, "method": "axis",
        }))
        .expect("valid options");
        let t = &o.transfer;
        assert_eq!((t.frame_smoothing_cm, t.collisions.batch_band_cm, t.collisions.iterations_per_step), (0.0, 0.5, 1));
        assert_eq!((o.grade.stretch_limit, o.grade.held_run_length, t.tight_min_up), (f64::INFINITY, 0.05, 0.2));
        assert!(!t.shape_area_weights);
        assert_eq!(t.tight_threshold, TightThreshold::Fixed { cm: 1.2 });
        assert!(matches!(t.solver, SolverKind::ConjugateGradient { .. }));
        assert_eq!((o.limits.time_limit_s, o.limits.input.max_decoded_bytes), (None, 2 << 20));
        assert_eq!(t.bones.humanoid.joints.len(), 1);
        assert_eq!(o.method, Method::Axis);
        let echoed = o.to_json();
        assert_eq!(echoed["pattern_stretch_limit"], Value::Null);
        assert_eq!(echoed["collision_step_iterations"], json!(1));
        assert_eq!(echoed["tight_threshold_cm"], json!(1.2));
        assert_eq!(echoed["bone_map"], json!({ "bone_3": "leftUpperLeg" }));
        assert_eq!(JobOptions::default().to_json()["tight_threshold_cm"], json!("auto"));
    }

    /// Out of range, mistyped and unknown: refused with the key in the message.
    #[test]
    fn bad_values_are_refused_naming_the_key() {
        for (key, value) in [
            ("frame_smoothing_cm", json!(-2)),
            ("collision_batch_band_cm", json!("wide")),
            ("collision_step_iterations", json!(-3)),
            ("pattern_stretch_limit", json!(0.5)),
            ("tight_min_up", json!(3)),
            ("shape_min_stretch", json!(2)),
            ("tight_min_island_cm2", json!(-3)),
            ("method", json!("magic")),
            ("max_input_mb", json!(0)),
            ("bone_map", json!({ "bone_3": 4 })),
            ("patterns", json!([true])),
            ("no_such_option", json!(1)),
        ] {
            let error = JobOptions::from_json(&json!({ key: value })).expect_err(key);
            assert_eq!(error.code(), "bad_option");
            assert!(error.to_string().contains(key), "{key}: {error}");
        }
    }
}
