//! `regrade`: the native command line.
//!
//! ```text
//! regrade transfer --source DRESSED.glb --target BODY.glb --out GRADED.glb
//!                  [--svg PATTERNS.svg] [--report REPORT.json] [--garment FILE.glb]...
//!                  [--method regrade|proportional|skinning|axis] [--solver cholesky|cg]
//!                  [--tight-threshold-cm CM|auto] [--seam-allowance-mm MM] [--with-body]
//!                  [--options JSON] [--quiet]
//! regrade batch MANIFEST.json --out DIR [--jobs N] [--retry-failed] [--shipped DIR] [--list | --pair K | --summary-only] [--quiet]
//! regrade sizes --source DRESSED.glb --garment GARMENT.glb --out DIR [--target BODY.glb]...
//!               [--name STYLE] [--jobs N] [--options JSON] [--quiet]
//! regrade inspect FILE.glb
//! ```
//! Errors print one line (`regrade: …`) and exit with status 1 (2 for a usage error, 3 for a
//! batch that finished with failed pairs); never a panic trace.

mod batch;
mod picture;
mod sizes;

use std::ops::ControlFlow;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::OnceLock;
use std::time::Instant;

use regrade_job::{run_job, JobInput, JobOptions, JobProgress, Method};

const USAGE: &str = "usage: regrade transfer --source DRESSED.glb --target BODY.glb --out GRADED.glb [--svg PATTERNS.svg] [--report REPORT.json] [--garment FILE.glb]... [--method regrade|proportional|skinning|axis] [--solver cholesky|cg] [--tight-threshold-cm CM|auto] [--seam-allowance-mm MM] [--with-body] [--options JSON] [--quiet]\n       regrade batch MANIFEST.json --out DIR [--jobs N] [--retry-failed] [--shipped DIR] [--list | --pair K | --summary-only] [--quiet]\n       regrade sizes --source DRESSED.glb --garment GARMENT.glb --out DIR [--target BODY.glb]... [--name STYLE] [--jobs N] [--options JSON] [--quiet]\n       regrade inspect FILE.glb";

/// A failure: the message, and whether it is a usage error (exit status 2).
pub(crate) struct Failure(pub(crate) String, pub(crate) bool);

pub(crate) fn usage(message: impl Into<String>) -> Failure {
    Failure(message.into(), true)
}

pub(crate) fn fail(message: impl Into<String>) -> Failure {
    Failure(message.into(), false)
}

pub(crate) fn seconds() -> f64 {
    static START: OnceLock<Instant> = OnceLock::new();
    START.get_or_init(Instant::now).elapsed().as_secs_f64()
}

pub(crate) fn read(path: &PathBuf, what: &str) -> Result<Vec<u8>, Failure> {
    std::fs::read(path).map_err(|e| fail(format!("cannot read the {what} file '{}': {e}", path.display())))
}

pub(crate) fn write(path: &std::path::Path, bytes: &[u8], what: &str) -> Result<(), Failure> {
    std::fs::write(path, bytes).map_err(|e| fail(format!("cannot write the {what} file '{}': {e}", path.display())))
}

#[derive(Default)]
struct TransferArgs {
    source: Option<PathBuf>,
    target: Option<PathBuf>,
    out: Option<PathBuf>,
    svg: Option<PathBuf>,
    report: Option<PathBuf>,
    garments: Vec<PathBuf>,
    options: serde_json::Map<String, serde_json::Value>,
    quiet: bool,
}

fn parse_transfer(args: &[String]) -> Result<TransferArgs, Failure> {
    let mut parsed = TransferArgs::default();
    let mut i = 0;
    while i < args.len() {
        let flag = args[i].as_str();
        // Flags take one value unless they are switches.
        let mut step = 2;
        let value = || args.get(i + 1).cloned().ok_or_else(|| usage(format!("{flag} needs a value")));
        let path = || value().map(PathBuf::from);
        match flag {
            "--source" => parsed.source = Some(path()?),
            "--target" => parsed.target = Some(path()?),
            "--out" => parsed.out = Some(path()?),
            "--svg" => parsed.svg = Some(path()?),
            "--report" => parsed.report = Some(path()?),
            "--garment" => parsed.garments.push(path()?),
            "--method" => {
                parsed.options.insert("method".into(), value()?.into());
            }
            "--solver" => {
                parsed.options.insert("solver".into(), value()?.into());
            }
            "--tight-threshold-cm" => {
                let v = value()?;
                let json = if v == "auto" { v.into() } else { v.parse::<f64>().map_err(|_| usage("--tight-threshold-cm needs a number or 'auto'"))?.into() };
                parsed.options.insert("tight_threshold_cm".into(), json);
            }
            "--seam-allowance-mm" => {
                let v = value()?.parse::<f64>().map_err(|_| usage("--seam-allowance-mm needs a number"))?;
                parsed.options.insert("seam_allowance_mm".into(), v.into());
            }
            "--with-body" => {
                parsed.options.insert("include_body".into(), true.into());
                step = 1;
            }
            "--quiet" => {
                parsed.quiet = true;
                step = 1;
            }
            "--options" => {
                let v = value()?;
                let text = if v.trim_start().starts_with('{') { v } else { String::from_utf8_lossy(&read(&PathBuf::from(&v), "options")?).into_owned() };
                let json: serde_json::Value = serde_json::from_str(&text).map_err(|e| usage(format!("--options is not valid JSON: {e}")))?;
                let object = json.as_object().ok_or_else(|| usage("--options must be a JSON object"))?;
                parsed.options.extend(object.clone());
            }
            other => return Err(usage(format!("unknown argument '{other}'"))),
        }
        i += step;
    }
    Ok(parsed)
}

fn transfer(args: &[String]) -> Result<(), Failure> {
    let args = parse_transfer(args)?;
    let source_path = args.source.as_ref().ok_or_else(|| usage("--source DRESSED.glb is required"))?;
    let target_path = args.target.as_ref().ok_or_else(|| usage("--target BODY.glb is required"))?;
    let out_path = args.out.as_ref().ok_or_else(|| usage("--out GRADED.glb is required"))?;
    let mut options = JobOptions::from_json(&serde_json::Value::Object(args.options.clone())).map_err(|e| usage(e.to_string()))?;
    options.transfer.clock = Some(seconds);
    // Patterns and baselines default to what the asked-for files need; an explicit
    // `--options` key wins.
    if !args.options.contains_key("patterns") {
        options.patterns = args.svg.is_some() || args.report.is_some();
    }
    if args.svg.is_none() && args.report.is_none() && options.method == Method::Regrade && !args.options.contains_key("baselines") {
        options.baselines = false;
    }
    let source = read(source_path, "source")?;
    let target = read(target_path, "target")?;
    let garment_bytes: Vec<Vec<u8>> = args.garments.iter().map(|p| read(p, "garment")).collect::<Result<_, _>>()?;
    let garment_refs: Vec<&[u8]> = garment_bytes.iter().map(Vec::as_slice).collect();
    let input = JobInput { source: &source, target: &target, garments: &garment_refs };
    let quiet = args.quiet;
    let mut last_phase = String::new();
    let output = run_job(&input, &options, &mut |p| {
        if !quiet {
            let line = match p {
                // Done comes once, after the last layer (its `layer` is the layer count).
                JobProgress::Transfer { progress: t, .. } if t.layer >= t.layer_count => format!("{} of {} layers: {}", t.layer_count, t.layer_count, t.phase.name()),
                JobProgress::Transfer { progress: t, .. } => format!("layer {}/{}: {}", t.layer + 1, t.layer_count, t.phase.name()),
                JobProgress::Graded { garment, garment_count, name, .. } => format!("graded {}/{}: {name}", garment + 1, garment_count),
                JobProgress::Patterns { garment, garment_count } => format!("patterns {}/{}", garment + 1, garment_count),
            };
            if line != last_phase {
                eprintln!("regrade: {line}");
                last_phase = line;
            }
        }
        ControlFlow::Continue(())
    })
    .map_err(|e| fail(format!("{e} [{}]", e.code())))?;
    // Repairs of the input (dropped triangles, open bodies, units): shown even with --quiet.
    for warning in &output.report.warnings {
        eprintln!("regrade: warning: {warning}");
    }
    write(out_path, &output.glb, "output")?;
    if let Some(path) = &args.svg {
        match &output.svg {
            Some(svg) => write(path, svg.as_bytes(), "SVG")?,
            None => return Err(fail("no garment has source patterns (TEXCOORD_0), so there is no SVG to write")),
        }
    }
    if let Some(path) = &args.report {
        let text = serde_json::to_string_pretty(&output.report).map_err(|e| fail(e.to_string()))?;
        write(path, text.as_bytes(), "report")?;
    }
    if !quiet {
        for g in &output.report.garments {
            eprintln!(
                "regrade: {}: {} triangles, {} iterations, {} collisions resolved, {} inside the body, normal deviation {:.2}° (mean)",
                g.name, g.triangles, g.iterations, g.collisions_resolved, g.metrics.penetrating_vertices, g.metrics.normal_deviation_deg.mean,
            );
        }
        eprintln!("regrade: wrote {} ({:.0} ms)", out_path.display(), output.report.timings_ms.total.unwrap_or(0.0));
    }
    Ok(())
}

fn inspect(args: &[String]) -> Result<(), Failure> {
    let [path] = args else { return Err(usage("inspect needs exactly one FILE.glb")) };
    let bytes = read(&PathBuf::from(path), "input")?;
    let scene = regrade_formats::validate::read_gltf_checked(&bytes, &Default::default()).map_err(|e| fail(format!("{path}: {e} [{}]", e.code())))?;
    for m in &scene.meshes {
        let s = m.mesh.summary();
        let size = s.bounds.size();
        println!(
            "{}: {} vertices, {} triangles, area {:.4} m², size {:.3} × {:.3} × {:.3} m{}{}",
            m.name,
            s.vertices,
            s.triangles,
            s.area,
            size.x,
            size.y,
            size.z,
            if m.skinned() { ", skinned" } else { "" },
            if m.uv.is_some() { ", patterns (TEXCOORD_0)" } else { "" },
        );
    }
    for (i, skin) in scene.skins.iter().enumerate() {
        println!("skin {i}: {} joints", skin.joint_names.len());
    }
    Ok(())
}

fn main() -> ExitCode {
    // Panics are bugs; print them as one line, never as a trace.
    std::panic::set_hook(Box::new(|info| eprintln!("regrade: internal error (please report it): {info}")));
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("transfer") => std::panic::catch_unwind(|| transfer(&args[1..])).unwrap_or_else(|_| Err(fail("internal error"))),
        Some(command @ ("batch" | "sizes")) => {
            let run = || if command == "batch" { batch::batch(&args[1..]) } else { sizes::sizes(&args[1..]) };
            match std::panic::catch_unwind(run).unwrap_or_else(|_| Err(fail("internal error"))) {
                Ok(0) => Ok(()),
                Ok(failed) => {
                    let what = if command == "batch" { "pairs failed (their errors are in the summary)" } else { "sizes failed and were left out of the run" };
                    eprintln!("regrade: {failed} {what}");
                    return ExitCode::from(3);
                }
                Err(e) => Err(e),
            }
        }
        Some("inspect") => std::panic::catch_unwind(|| inspect(&args[1..])).unwrap_or_else(|_| Err(fail("internal error"))),
        Some("--help" | "-h" | "help") => {
            println!("{USAGE}");
            Ok(())
        }
        Some("--version" | "-V") => {
            println!("regrade {}", env!("CARGO_PKG_VERSION"));
            Ok(())
        }
        _ => Err(usage("a command is required")),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure(message, is_usage)) => {
            eprintln!("regrade: {message}");
            if is_usage {
                eprintln!("{USAGE}");
                ExitCode::from(2)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}
