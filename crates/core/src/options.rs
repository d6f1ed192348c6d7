//! The option schema: each tunable a job can set, declared once with its key, stage, unit,
//! kind, default and a doc line. The job reads and writes JSON through these declarations;
//! the README's option table, the TypeScript types of the API and the app's fields are
//! generated from them (`regrade_job::schema`), so nothing else lists the options.
//!
//! Units, one per kind of quantity: lengths on the body in centimetres (the solver's
//! internal unit, `transfer::INTERNAL_PER_METRE`), areas on the body in cm², lengths on the
//! patterns in millimetres, times in seconds. The unit is part of the key's name.

use std::fmt::Write as _;

/// An option's value, independent of any serialisation.
#[derive(Clone, Debug, PartialEq)]
pub enum OptionValue {
    Null,
    Bool(bool),
    Number(f64),
    Text(String),
    /// A map of names to names (`bone_map`), in the order given.
    Map(Vec<(String, String)>),
}

impl OptionValue {
    pub fn number(&self) -> f64 {
        match self {
            OptionValue::Number(n) => *n,
            _ => f64::NAN,
        }
    }

    pub fn boolean(&self) -> bool {
        matches!(self, OptionValue::Bool(true))
    }

    pub fn text(&self) -> &str {
        match self {
            OptionValue::Text(t) => t,
            _ => "",
        }
    }

    pub fn is_null(&self) -> bool {
        matches!(self, OptionValue::Null)
    }
}

/// Which stage of the pipeline an option tunes (the paper's section where there is one).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Stage {
    Method,
    Correspondence,
    ReferencePoints,
    Optimisation,
    Fit,
    Collisions,
    Patterns,
    Output,
    Limits,
}

impl Stage {
    pub fn name(&self) -> &'static str {
        match self {
            Stage::Method => "method",
            Stage::Correspondence => "correspondence",
            Stage::ReferencePoints => "reference points (§4.1)",
            Stage::Optimisation => "optimisation (§5.1–5.2)",
            Stage::Fit => "tight regions (§5.2)",
            Stage::Collisions => "collisions (§5.3)",
            Stage::Patterns => "patterns (§5.5)",
            Stage::Output => "output",
            Stage::Limits => "limits",
        }
    }
}

/// The unit of a number option.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unit {
    None,
    Centimetres,
    SquareCentimetres,
    Millimetres,
    Seconds,
    Mebibytes,
}

impl Unit {
    pub fn symbol(&self) -> &'static str {
        match self {
            Unit::None => "",
            Unit::Centimetres => "cm",
            Unit::SquareCentimetres => "cm²",
            Unit::Millimetres => "mm",
            Unit::Seconds => "s",
            Unit::Mebibytes => "MiB",
        }
    }
}

/// What values an option takes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OptionKind {
    Bool,
    /// A finite number within `[min, max]`, an integer if `integer`; where `word` is given that
    /// word is accepted too (`"auto"`), and `null` where `nullable`.
    Number { min: f64, max: f64, integer: bool, word: Option<&'static str>, nullable: bool },
    /// One of the words.
    Choice(&'static [&'static str]),
    /// An object of names to names.
    Map,
}

impl OptionKind {
    /// A number within `[min, max]`.
    pub const fn range(min: f64, max: f64) -> OptionKind {
        OptionKind::Number { min, max, integer: false, word: None, nullable: false }
    }

    /// An integer of at least `min`.
    pub const fn count(min: f64) -> OptionKind {
        OptionKind::Number { min, max: f64::INFINITY, integer: true, word: None, nullable: false }
    }

    /// A number of at least zero.
    pub const NON_NEGATIVE: OptionKind = OptionKind::range(0.0, f64::INFINITY);

    /// A number above zero (its `min` is the smallest positive number).
    pub const POSITIVE: OptionKind = OptionKind::range(f64::MIN_POSITIVE, f64::INFINITY);
}

/// One option of the options struct `T`.
pub struct OptionSpec<T> {
    pub key: &'static str,
    /// A short name for a form field.
    pub label: &'static str,
    pub stage: Stage,
    pub unit: Unit,
    pub kind: OptionKind,
    /// One line: what it does (and what the special values mean).
    pub doc: &'static str,
    /// The value as set in `T`.
    pub get: fn(&T) -> OptionValue,
    /// Sets a value already checked against `kind`; an error for what `kind` cannot say
    /// (an unknown bone name).
    pub set: fn(&mut T, &OptionValue) -> Result<(), String>,
}

impl<T> OptionSpec<T> {
    /// A spec, in the order of the fields (for the schemas' tables).
    #[allow(clippy::too_many_arguments)]
    pub const fn new(
        key: &'static str,
        label: &'static str,
        stage: Stage,
        unit: Unit,
        kind: OptionKind,
        doc: &'static str,
        get: fn(&T) -> OptionValue,
        set: fn(&mut T, &OptionValue) -> Result<(), String>,
    ) -> OptionSpec<T> {
        OptionSpec { key, label, stage, unit, kind, doc, get, set }
    }

    /// Checks a value against the option's kind, with a message naming the key.
    pub fn check(&self, value: &OptionValue) -> Result<(), String> {
        let key = self.key;
        match (self.kind, value) {
            (OptionKind::Bool, OptionValue::Bool(_)) | (OptionKind::Map, OptionValue::Map(_)) => Ok(()),
            (OptionKind::Bool, _) => Err(format!("'{key}' must be true or false")),
            (OptionKind::Map, _) => Err(format!("'{key}' must be an object of names")),
            (OptionKind::Choice(words), OptionValue::Text(t)) if words.contains(&t.as_str()) => Ok(()),
            (OptionKind::Choice(words), _) => Err(format!("'{key}' must be one of {}", quoted(words))),
            (OptionKind::Number { word: Some(w), .. }, OptionValue::Text(t)) if t == w => Ok(()),
            (OptionKind::Number { nullable: true, .. }, OptionValue::Null) => Ok(()),
            (OptionKind::Number { min, max, integer, .. }, OptionValue::Number(n))
                if n.is_finite() && *n >= min && *n <= max && (!integer || n.fract() == 0.0) =>
            {
                Ok(())
            }
            (kind @ OptionKind::Number { .. }, _) => Err(format!("'{key}' must be {}", describe(&kind))),
        }
    }
}

fn quoted(words: &[&str]) -> String {
    words.iter().map(|w| format!("\"{w}\"")).collect::<Vec<_>>().join(", ")
}

/// What a kind accepts, in words ("a number from 0 to 1, or \"auto\"").
pub fn describe(kind: &OptionKind) -> String {
    match *kind {
        OptionKind::Bool => "true or false".into(),
        OptionKind::Map => "an object of names".into(),
        OptionKind::Choice(words) => format!("one of {}", quoted(words)),
        OptionKind::Number { min, max, integer, word, nullable } => {
            let mut text = String::from(if integer { "an integer" } else { "a number" });
            match (min.is_finite(), max.is_finite()) {
                _ if min == f64::MIN_POSITIVE && max == f64::INFINITY => text = format!("a positive {}", if integer { "integer" } else { "number" }),
                (true, true) => write!(text, " from {min} to {max}").expect("a string"),
                (true, false) => write!(text, " of at least {min}").expect("a string"),
                (false, true) => write!(text, " of at most {max}").expect("a string"),
                (false, false) => {}
            }
            if let Some(word) = word {
                write!(text, ", or \"{word}\"").expect("a string");
            }
            if nullable {
                text.push_str(", or null");
            }
            text
        }
    }
}

/// Reads `value` into the option `key` of `options` through `specs`; `Ok(false)` when no
/// spec has that key.
pub fn set_option<T>(specs: &[OptionSpec<T>], options: &mut T, key: &str, value: &OptionValue) -> Result<bool, String> {
    let Some(spec) = specs.iter().find(|s| s.key == key) else { return Ok(false) };
    spec.check(value)?;
    (spec.set)(options, value)?;
    Ok(true)
}
