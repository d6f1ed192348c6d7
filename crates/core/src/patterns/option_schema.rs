//! The pattern grading's options (§5.5) in the schema of [`crate::options`].

use crate::options::{OptionKind, OptionSpec, OptionValue, Stage, Unit};

use super::{GradeOptions, PatternRest, PatternStart};

type Spec = OptionSpec<GradeOptions>;

impl GradeOptions {
    /// The pattern keys of the job options.
    pub const SCHEMA: &'static [Spec] = &[
        OptionSpec {
            key: "pattern_start",
            label: "Pattern start",
            stage: Stage::Patterns,
            unit: Unit::None,
            kind: OptionKind::Choice(&["best", "source", "lscm"]),
            doc: "Where each panel's flattening starts: the source panel, a conformal map of the graded panel, or both keeping the better (`best`).",
            get: |o| OptionValue::Text(match o.start { PatternStart::Best => "best", PatternStart::Source => "source", PatternStart::Lscm => "lscm" }.into()),
            set: |o, v| {
                o.start = match v.text() { "source" => PatternStart::Source, "lscm" => PatternStart::Lscm, _ => PatternStart::Best };
                Ok(())
            },
        },
        OptionSpec {
            key: "pattern_rest",
            label: "Pattern rest shape",
            stage: Stage::Patterns,
            unit: Unit::None,
            kind: OptionKind::Choice(&["source", "garment"]),
            doc: "What each pattern triangle tends to: its source pattern triangle under the garment's in-plane strain (`source`: keeps the ease), or an isometry of the graded garment (`garment`, the paper).",
            get: |o| OptionValue::Text(match o.rest { PatternRest::Source => "source", PatternRest::Garment => "garment" }.into()),
            set: |o, v| {
                o.rest = if v.text() == "garment" { PatternRest::Garment } else { PatternRest::Source };
                Ok(())
            },
        },
        OptionSpec {
            key: "pattern_stretch_limit",
            label: "Pattern stretch limit",
            stage: Stage::Patterns,
            unit: Unit::None,
            kind: OptionKind::Number { min: 1.0, max: f64::INFINITY, integer: false, word: None, nullable: true },
            doc: "A panel whose L² stretch exceeds this, or that folds, is refined for the least stretch with its seams and area kept; null = never.",
            get: |o| if o.stretch_limit.is_finite() { OptionValue::Number(o.stretch_limit) } else { OptionValue::Null },
            set: |o, v| {
                o.stretch_limit = if v.is_null() { f64::INFINITY } else { v.number() };
                Ok(())
            },
        },
        OptionSpec {
            key: "pattern_bend_weight",
            label: "Pattern outline fairness",
            stage: Stage::Patterns,
            unit: Unit::None,
            kind: OptionKind::NON_NEGATIVE,
            doc: "How strongly each graded outline keeps its source outline's turning from edge to edge (scaled by the grading), so that ripples of the 3D result do not become bumps in the pattern; 0 = off.",
            get: |o| OptionValue::Number(o.arap.bend_weight),
            set: |o, v| {
                o.arap.bend_weight = v.number();
                Ok(())
            },
        },
        OptionSpec {
            key: "pattern_held_run_mm",
            label: "Held seam runs",
            stage: Stage::Patterns,
            unit: Unit::Millimetres,
            kind: OptionKind::NON_NEGATIVE,
            doc: "Where holding every boundary edge leaves a panel above the limit, hold runs of the boundary of at most a quarter, half and all of this length; 0 = every edge only.",
            get: |o| OptionValue::Number(o.held_run_length * 1000.0),
            set: |o, v| {
                o.held_run_length = v.number() / 1000.0;
                Ok(())
            },
        },
    ];
}
