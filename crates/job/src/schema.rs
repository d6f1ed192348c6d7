//! What is generated from the option schema ([`JobOptions::schema`]): the README's option
//! table and the TypeScript module `web/lib/options.generated.ts` (the API's option type and
//! the metadata the app builds its fields from). `tests/generated_files.rs` checks that the
//! committed copies are current.

use std::fmt::Write as _;

use regrade_core::options::{describe, OptionKind, Unit};

use crate::options::AnySpec;
use crate::JobOptions;

fn default_text(spec: &AnySpec) -> String {
    spec.json(&JobOptions::default()).to_string()
}

/// The README's option table: key, stage, default, unit, values, meaning.
pub fn options_markdown() -> String {
    let mut out = String::from("| key | stage | default | unit | values | what it does |\n|---|---|---|---|---|---|\n");
    for spec in JobOptions::schema() {
        let unit = match spec.unit() {
            Unit::None => String::new(),
            unit => unit.symbol().to_owned(),
        };
        writeln!(out, "| `{}` | {} | `{}` | {unit} | {} | {} |", spec.key(), spec.stage().name(), default_text(&spec), describe(&spec.kind()).replace('|', "\\|"), spec.doc().replace('|', "\\|"))
            .expect("a string");
    }
    out
}

fn typescript_type(kind: &OptionKind) -> String {
    match *kind {
        OptionKind::Bool => "boolean".into(),
        OptionKind::Map => "Record<string, string>".into(),
        OptionKind::Choice(words) => words.iter().map(|w| format!("'{w}'")).collect::<Vec<_>>().join(" | "),
        OptionKind::Number { word, nullable, .. } => {
            let mut t = String::from("number");
            if let Some(word) = word {
                write!(t, " | '{word}'").expect("a string");
            }
            if nullable {
                t.push_str(" | null");
            }
            t
        }
    }
}

fn js_number(n: f64) -> String {
    if n.is_finite() {
        format!("{n}")
    } else if n > 0.0 {
        "Infinity".into()
    } else {
        "-Infinity".into()
    }
}

/// `web/lib/options.generated.ts`.
pub fn options_typescript() -> String {
    let mut out = String::from(
        "// Generated from the option schema (crates/job/src/schema.rs); do not edit. To refresh:\n\
         // REGRADE_UPDATE_GENERATED=1 cargo test -p regrade-job --test generated_files\n\n\
         /** Every option of a job (`transferGarment({ options })`, `regrade --options`); each is optional. */\n\
         export interface JobOptions {\n",
    );
    let schema = JobOptions::schema();
    for spec in &schema {
        let unit = match spec.unit() {
            Unit::None => String::new(),
            unit => format!(" ({})", unit.symbol()),
        };
        writeln!(out, "  /** {}{unit} Default: `{}`. */\n  {}?: {};", spec.doc(), default_text(spec), spec.key(), typescript_type(&spec.kind())).expect("a string");
    }
    out.push_str(
        "}\n\nexport type OptionKey = keyof JobOptions;\n\n\
         /** What an option takes: a number in a range (an integer if `integer`), optionally a word or null; a choice; true/false; a map of names. */\n\
         export type OptionKind =\n  \
         | { type: 'number'; min: number; max: number; integer: boolean; word: string | null; nullable: boolean }\n  \
         | { type: 'choice'; choices: readonly string[] }\n  \
         | { type: 'bool' }\n  \
         | { type: 'map' };\n\n\
         export interface OptionInfo {\n  key: OptionKey;\n  label: string;\n  stage: string;\n  unit: string;\n  doc: string;\n  kind: OptionKind;\n  defaultValue: JobOptions[OptionKey];\n}\n\n\
         /** The schema, in the README's order. */\n\
         export const OPTIONS: readonly OptionInfo[] = [\n",
    );
    for spec in &schema {
        let kind = match spec.kind() {
            OptionKind::Bool => "{ type: 'bool' }".to_owned(),
            OptionKind::Map => "{ type: 'map' }".to_owned(),
            OptionKind::Choice(words) => format!("{{ type: 'choice', choices: [{}] }}", words.iter().map(|w| format!("'{w}'")).collect::<Vec<_>>().join(", ")),
            OptionKind::Number { min, max, integer, word, nullable } => format!(
                "{{ type: 'number', min: {}, max: {}, integer: {integer}, word: {}, nullable: {nullable} }}",
                js_number(min),
                js_number(max),
                word.map_or("null".to_owned(), |w| format!("'{w}'"))
            ),
        };
        let text = |s: &str| serde_json::to_string(s).expect("a string");
        writeln!(
            out,
            "  {{ key: '{}', label: {}, stage: {}, unit: '{}', doc: {}, kind: {kind}, defaultValue: {} }},",
            spec.key(),
            text(spec.label()),
            text(spec.stage().name()),
            spec.unit().symbol(),
            text(spec.doc()),
            default_text(spec)
        )
        .expect("a string");
    }
    out.push_str("];\n");
    out
}

/// One exported TypeScript declaration of a report type, with its doc comment.
fn declaration<T: ts_rs::TS>(cfg: &ts_rs::Config, out: &mut String) {
    out.push('\n');
    if let Some(doc) = T::docs() {
        out.push_str(&doc);
    }
    writeln!(out, "export {}", T::decl(cfg)).expect("a string");
}

/// `web/lib/report.generated.ts`: the report's types, from the structs of `report`.
pub fn report_typescript() -> String {
    use crate::report::*;
    let cfg = ts_rs::Config::new().with_large_int("number");
    let mut out = String::from(
        "// Generated from the report's types (crates/job/src/report.rs); do not edit. To refresh:\n\
         // REGRADE_UPDATE_GENERATED=1 cargo test -p regrade-job --test generated_files\n",
    );
    declaration::<Report>(&cfg, &mut out);
    declaration::<CharacterReport>(&cfg, &mut out);
    declaration::<BoneMatchingReport>(&cfg, &mut out);
    declaration::<BoneMatch>(&cfg, &mut out);
    declaration::<RestPoseReport>(&cfg, &mut out);
    declaration::<JobTimings>(&cfg, &mut out);
    declaration::<GarmentReport>(&cfg, &mut out);
    declaration::<Metrics>(&cfg, &mut out);
    declaration::<MeanP95>(&cfg, &mut out);
    declaration::<MeanMax>(&cfg, &mut out);
    declaration::<Stats>(&cfg, &mut out);
    declaration::<LayerTimings>(&cfg, &mut out);
    declaration::<Baselines>(&cfg, &mut out);
    declaration::<PatternsReport>(&cfg, &mut out);
    declaration::<PanelReport>(&cfg, &mut out);
    declaration::<SeamReport>(&cfg, &mut out);
    out
}
