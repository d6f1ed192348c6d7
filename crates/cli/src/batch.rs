//! `regrade batch MANIFEST.json --out DIR`: every garment of a manifest onto every target, on
//! every core, resumable.
//!
//! ```json
//! { "source": "woman", "garments": ["dress", "my/jacket.glb"], "targets": ["man", "girl", "scan.glb"],
//!   "options": { "baselines": false } }
//! ```
//! Entries are shipped ids (`public/characters/ID.glb`, `public/garments/index.json`) or
//! files (relative to the manifest), or `{ "name": …, "file": … }`. Each pair writes into
//! `DIR/GARMENT--TARGET/`: `graded.glb`, `patterns.svg` (when the garment has patterns),
//! `report.json`, and last `pair.json` (its status, error code and the key of its inputs).
//! A pair whose `pair.json` has the same key (the bytes of its three files, the options and
//! Regrade's version) is finished and is not redone; a failed pair is redone only with
//! `--retry-failed`. A failing pair fails alone: its error goes to the summary and the
//! others go on. At the end, `summary.json` and `summary.csv` (every pair of the manifest,
//! the ones of earlier runs included) and `contact-sheet.png` (rows targets, columns
//! garments, each result's headline figures under it).
//!
//! For a distributed runner (`scripts/ray_batch.py`): `--list` prints the pairs as JSON
//! (index, names, folder), `--pair K` runs pair K alone (exit 0 done, 3 failed with its
//! error code in its `pair.json`), `--summary-only` writes the summary and the contact sheet
//! of what is in DIR (pairs not run yet are rows of status `missing`).

use std::collections::BTreeSet;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use regrade_job::{run_job, JobInput, JobOptions, Report};
use serde_json::{json, Value};

use crate::picture::{front_view, Image, Shape};
use crate::{fail, read, usage, write, Failure};

/// A garment or a target of the manifest.
#[derive(Clone, Debug)]
pub struct Item {
    pub name: String,
    pub path: PathBuf,
}

/// What the manifest asks for, its paths resolved.
#[derive(Clone, Debug)]
pub struct Manifest {
    pub source: PathBuf,
    pub garments: Vec<Item>,
    pub targets: Vec<Item>,
    pub options: serde_json::Map<String, Value>,
}

/// Where shipped ids are looked up: `public/` beside or above the manifest, the working
/// directory or the `regrade` executable (a checkout's `target/release/regrade`).
pub(crate) fn find_shipped(start: &Path) -> Option<PathBuf> {
    let cwd = std::env::current_dir().ok();
    let exe = std::env::current_exe().ok();
    let starts = [Some(start.to_path_buf()), cwd, exe];
    starts.into_iter().flatten().flat_map(|s| s.ancestors().map(Path::to_path_buf).collect::<Vec<_>>()).map(|d| d.join("public")).find(|p| p.join("garments/index.json").is_file())
}

fn looks_like_file(entry: &str) -> bool {
    entry.contains('/') || entry.contains('\\') || [".glb", ".gltf", ".vrm"].iter().any(|e| entry.to_ascii_lowercase().ends_with(e))
}

pub(crate) fn stem(path: &Path) -> String {
    path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "item".into())
}

/// A name safe in a folder name: letters, digits, `-`, `_` and `.`.
pub(crate) fn safe(name: &str) -> String {
    let s: String = name.chars().map(|c| if c.is_ascii_alphanumeric() || "-_.".contains(c) { c } else { '_' }).collect();
    if s.is_empty() { "item".into() } else { s }
}

impl Manifest {
    pub fn read(path: &Path, shipped: Option<&Path>) -> Result<Manifest, Failure> {
        let text = read(&path.to_path_buf(), "manifest")?;
        let json: Value = serde_json::from_slice(&text).map_err(|e| usage(format!("the manifest '{}' is not valid JSON: {e}", path.display())))?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let shipped = shipped.map(Path::to_path_buf).or_else(|| json.get("shipped").and_then(Value::as_str).map(|s| base.join(s))).or_else(|| find_shipped(&base));
        let garment_index: Option<Value> = shipped.as_ref().and_then(|s| std::fs::read(s.join("garments/index.json")).ok()).and_then(|b| serde_json::from_slice(&b).ok());
        let resolve = |entry: &Value, kind: &str| -> Result<Item, Failure> {
            let (name, text) = match entry {
                Value::String(s) => (None, s.clone()),
                Value::Object(o) => {
                    let file = o.get("file").and_then(Value::as_str).ok_or_else(|| usage(format!("a {kind} entry needs a \"file\"")))?;
                    (o.get("name").and_then(Value::as_str).map(str::to_owned), file.to_owned())
                }
                _ => return Err(usage(format!("a {kind} entry must be a shipped id, a file name or {{\"name\", \"file\"}}"))),
            };
            let path = if looks_like_file(&text) {
                base.join(&text)
            } else {
                let shipped = shipped.as_ref().ok_or_else(|| usage(format!("'{text}' is not a file and no shipped public/ folder was found (pass --shipped DIR)")))?;
                let file = match kind {
                    "garment" => garment_index
                        .as_ref()
                        .and_then(|i| i["garments"].as_array())
                        .and_then(|g| g.iter().find(|g| g["id"] == text.as_str()))
                        .and_then(|g| g["file"].as_str())
                        .map(|f| shipped.join(f)),
                    _ => Some(shipped.join("characters").join(format!("{text}.glb"))).filter(|p| p.is_file()),
                };
                file.ok_or_else(|| usage(format!("'{text}' is not a shipped {kind} id")))?
            };
            Ok(Item { name: name.unwrap_or_else(|| if looks_like_file(&text) { stem(&path) } else { text.clone() }), path })
        };
        let list = |key: &str, kind: &str| -> Result<Vec<Item>, Failure> {
            let entries = json.get(key).and_then(Value::as_array).ok_or_else(|| usage(format!("the manifest needs \"{key}\": a list")))?;
            let mut items: Vec<Item> = entries.iter().map(|e| resolve(e, kind)).collect::<Result<_, _>>()?;
            // Names are folder names: make them safe and unique.
            let mut seen = BTreeSet::new();
            for item in &mut items {
                let mut name = safe(&item.name);
                let mut k = 2;
                while !seen.insert(name.clone()) {
                    name = format!("{}-{k}", safe(&item.name));
                    k += 1;
                }
                item.name = name;
            }
            Ok(items)
        };
        let source = resolve(json.get("source").ok_or_else(|| usage("the manifest needs \"source\": the dressed source character"))?, "character")?.path;
        let options = match json.get("options") {
            None => serde_json::Map::new(),
            Some(Value::Object(o)) => o.clone(),
            Some(_) => return Err(usage("the manifest's \"options\" must be a JSON object")),
        };
        Ok(Manifest { source, garments: list("garments", "garment")?, targets: list("targets", "character")?, options })
    }
}

/// FNV-1a, 64 bits: a stable key of a pair's inputs.
fn fnv(hash: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(hash, |h, &b| (h ^ b as u64).wrapping_mul(0x100000001b3))
}

/// The job options of a batch: the manifest's, patterns on and baselines off unless it says.
pub fn batch_options(manifest_options: &serde_json::Map<String, Value>) -> Result<(JobOptions, String), Failure> {
    let mut object = manifest_options.clone();
    object.entry("baselines").or_insert(false.into());
    let options = JobOptions::from_json(&Value::Object(object)).map_err(|e| usage(e.to_string()))?;
    let canonical = options.to_json().to_string();
    Ok((options, canonical))
}

/// `f` over every item on `jobs` scoped threads pulling from one counter; the results in
/// item order.
pub(crate) fn parallel_map<T: Sync, R: Send>(items: &[T], jobs: usize, f: impl Fn(usize, &T) -> R + Sync) -> Vec<R> {
    let results: Mutex<Vec<Option<R>>> = Mutex::new((0..items.len()).map(|_| None).collect());
    let next = AtomicUsize::new(0);
    std::thread::scope(|scope| {
        for _ in 0..jobs.min(items.len()) {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(item) = items.get(k) else { break };
                let r = f(k, item);
                results.lock().unwrap()[k] = Some(r);
            });
        }
    });
    results.into_inner().unwrap().into_iter().map(|r| r.expect("every item ran")).collect()
}

/// A job's files in `dir`: `graded.glb`, `patterns.svg` (when there are patterns) and
/// `report.json`.
pub(crate) fn write_outputs(dir: &Path, output: &regrade_job::JobOutput) -> Result<(), Failure> {
    std::fs::create_dir_all(dir).map_err(|e| fail(format!("cannot create '{}': {e}", dir.display())))?;
    write(&dir.join("graded.glb"), &output.glb, "output")?;
    if let Some(svg) = &output.svg {
        write(&dir.join("patterns.svg"), svg.as_bytes(), "SVG")?;
    }
    let report = serde_json::to_string_pretty(&output.report).map_err(|e| fail(e.to_string()))?;
    write(&dir.join("report.json"), report.as_bytes(), "report")
}

/// A pair's record, written last (`pair.json`).
fn write_record(dir: &Path, record: &Value) {
    let _ = std::fs::create_dir_all(dir);
    let _ = std::fs::write(dir.join("pair.json"), serde_json::to_string_pretty(record).unwrap_or_default());
}

/// Every pair of the manifest in order (garments outer, targets inner): its garment, its
/// target and its folder's name.
fn pair_list(manifest: &Manifest) -> Vec<(usize, usize, String)> {
    (0..manifest.garments.len())
        .flat_map(|g| (0..manifest.targets.len()).map(move |t| (g, t)))
        .map(|(g, t)| (g, t, format!("{}--{}", manifest.garments[g].name, manifest.targets[t].name)))
        .collect()
}

/// One pair's outcome, as `pair.json` holds it.
#[derive(Clone, Debug)]
pub struct PairRecord {
    pub garment: String,
    pub target: String,
    pub dir: PathBuf,
    pub status: Value,
}

/// Runs one pair into `dir` (graded.glb, patterns.svg, report.json, then pair.json).
fn run_pair(source: &[u8], garment: &[u8], target: &[u8], options: &JobOptions, key: &str, dir: &Path, names: (&str, &str)) -> Value {
    // A pair being redone starts clean: no earlier record (so an interrupted run is not
    // taken for a finished one) and no file of an earlier result.
    for file in ["pair.json", "graded.glb", "patterns.svg", "report.json"] {
        let _ = std::fs::remove_file(dir.join(file));
    }
    let started = Instant::now();
    let input = JobInput { source, target, garments: &[garment] };
    let outcome = std::panic::catch_unwind(|| run_job(&input, options, &mut |_| ControlFlow::Continue(())));
    let seconds = started.elapsed().as_secs_f64();
    let mut record = json!({ "garment": names.0, "target": names.1, "key": key, "seconds": (seconds * 1000.0).round() / 1000.0 });
    let result: Result<(), (String, String)> = match outcome {
        Err(_) => Err(("internal".into(), "internal error (a bug: please report it)".into())),
        Ok(Err(e)) => Err((e.code().into(), e.to_string())),
        Ok(Ok(output)) => write_outputs(dir, &output).map_err(|Failure(message, _)| ("write".to_owned(), message)),
    };
    match result {
        Ok(()) => record["status"] = "done".into(),
        Err((code, message)) => {
            record["status"] = "failed".into();
            record["code"] = code.into();
            record["error"] = message.into();
        }
    }
    write_record(dir, &record);
    record
}

/// The headline figures of a finished pair's report: over its layers, the vertices inside
/// and the crossing edges summed, the normal deviation weighted by triangles, the worst
/// stretch and pattern figures.
fn headline(report: &Report) -> Value {
    let g = &report.garments;
    let triangles: usize = g.iter().map(|g| g.triangles).sum();
    let deviation = g.iter().map(|g| g.metrics.normal_deviation_deg.mean * g.triangles as f64).sum::<f64>() / triangles.max(1) as f64;
    let patterns: Vec<_> = g.iter().filter_map(|g| g.patterns.as_ref()).collect();
    let l2 = patterns.iter().flat_map(|p| p.panels.iter().map(|p| p.l2_stretch)).fold(f64::NAN, f64::max);
    let seams = patterns.iter().map(|p| p.seam_length_mismatch_mm_max).fold(f64::NAN, f64::max);
    let round = |x: f64, d: i32| if x.is_finite() { json!((x * 10f64.powi(d)).round() / 10f64.powi(d)) } else { Value::Null };
    json!({
        "layers": g.len(),
        "triangles": triangles,
        "vertices_inside": g.iter().map(|g| g.metrics.penetrating_vertices + g.metrics.behind_inner_layer_vertices).sum::<usize>(),
        "intersecting_edges": g.iter().map(|g| g.metrics.intersecting_edges).sum::<usize>(),
        "body_edges_through": g.iter().map(|g| g.metrics.body_edges_through).sum::<usize>(),
        "collisions_left": g.iter().map(|g| g.collisions_left).sum::<usize>(),
        "normal_deviation_deg": round(deviation, 3),
        "folded_edges": g.iter().map(|g| g.metrics.folded_edges).sum::<usize>(),
        "stretch_max": round(g.iter().map(|g| g.metrics.stretch_max).fold(0.0, f64::max), 3),
        "hem_spread_mm": round(g.iter().map(|g| g.metrics.hem_spread_mm).fold(0.0, f64::max), 1),
        "iterations": g.iter().map(|g| g.iterations).sum::<usize>(),
        "pattern_panels": patterns.iter().map(|p| p.panels.len()).sum::<usize>(),
        "pattern_l2_max": round(l2, 5),
        "seam_mismatch_mm_max": round(seams, 3),
        "warnings": report.warnings.len(),
        "transfer_ms": round(report.timings_ms.transfer, 0),
    })
}

const CSV_COLUMNS: [&str; 20] = [
    "garment",
    "target",
    "status",
    "code",
    "layers",
    "triangles",
    "vertices_inside",
    "intersecting_edges",
    "body_edges_through",
    "collisions_left",
    "normal_deviation_deg",
    "folded_edges",
    "stretch_max",
    "hem_spread_mm",
    "iterations",
    "pattern_panels",
    "pattern_l2_max",
    "seam_mismatch_mm_max",
    "warnings",
    "seconds",
];

/// A CSV field: quoted when it holds a comma, a quote or a line break.
pub(crate) fn csv_text(text: &str) -> String {
    if text.contains([',', '"', '\n']) { format!("\"{}\"", text.replace('"', "\"\"")) } else { text.to_owned() }
}

fn csv_field(value: &Value) -> String {
    match value {
        Value::Null => String::new(),
        Value::String(s) => csv_text(s),
        other => csv_text(&other.to_string()),
    }
}

/// Options of `regrade batch`.
pub struct BatchArgs {
    pub manifest: PathBuf,
    pub out: PathBuf,
    pub jobs: usize,
    pub retry_failed: bool,
    pub shipped: Option<PathBuf>,
    pub quiet: bool,
    /// For a distributed runner: print the pairs, run one pair only, or only gather the
    /// summary of the pairs already run.
    pub list: bool,
    pub pair: Option<usize>,
    pub summary_only: bool,
}

/// The default number of worker threads: every core.
pub(crate) fn default_jobs() -> usize {
    std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
}

/// `--jobs N`: a positive whole number of worker threads.
pub(crate) fn parse_jobs(value: &str) -> Result<usize, Failure> {
    value.parse::<usize>().ok().filter(|&n| n > 0).ok_or_else(|| usage("--jobs needs a positive whole number"))
}

pub fn parse(args: &[String]) -> Result<BatchArgs, Failure> {
    let mut manifest = None;
    let mut out = None;
    let mut jobs = default_jobs();
    let (mut retry_failed, mut quiet, mut shipped) = (false, false, None);
    let (mut list, mut pair, mut summary_only) = (false, None, false);
    let mut i = 0;
    while i < args.len() {
        let value = || args.get(i + 1).cloned().ok_or_else(|| usage(format!("{} needs a value", args[i])));
        match args[i].as_str() {
            "--out" => out = Some(PathBuf::from(value()?)),
            "--jobs" => jobs = parse_jobs(&value()?)?,
            "--shipped" => shipped = Some(PathBuf::from(value()?)),
            "--pair" => pair = Some(value()?.parse::<usize>().map_err(|_| usage("--pair needs a pair's index (from --list)"))?),
            "--list" | "--summary-only" => {
                if args[i] == "--list" { list = true } else { summary_only = true }
                i += 1;
                continue;
            }
            "--retry-failed" => {
                retry_failed = true;
                i += 1;
                continue;
            }
            "--quiet" => {
                quiet = true;
                i += 1;
                continue;
            }
            flag if flag.starts_with("--") => return Err(usage(format!("unknown argument '{flag}'"))),
            path if manifest.is_none() => {
                manifest = Some(PathBuf::from(path));
                i += 1;
                continue;
            }
            other => return Err(usage(format!("unexpected argument '{other}'"))),
        }
        i += 2;
    }
    Ok(BatchArgs {
        manifest: manifest.ok_or_else(|| usage("batch needs a MANIFEST.json"))?,
        out: out.ok_or_else(|| usage("--out DIR is required"))?,
        jobs,
        retry_failed,
        shipped,
        quiet,
        list,
        pair,
        summary_only,
    })
}

/// Runs every pair not finished yet on `jobs` threads; returns every pair's record, in
/// manifest order (garments outer, targets inner).
/// `only`: run just these pairs (the others are read as they are); `run: false` runs none.
pub fn run_pairs(manifest: &Manifest, out: &Path, jobs: usize, retry_failed: bool, quiet: bool, only: Option<usize>, run: bool) -> Result<Vec<PairRecord>, Failure> {
    let (options, canonical) = batch_options(&manifest.options)?;
    let source = read(&manifest.source, "source")?;
    let source_hash = fnv(fnv(0xcbf29ce484222325, env!("CARGO_PKG_VERSION").as_bytes()), &source);
    let source_hash = fnv(source_hash, canonical.as_bytes());
    std::fs::create_dir_all(out).map_err(|e| fail(format!("cannot create '{}': {e}", out.display())))?;
    // Files are read once each; an unreadable one fails its pairs alone.
    let load = |items: &[Item]| -> Vec<Result<(Vec<u8>, u64), String>> {
        items.iter().map(|i| std::fs::read(&i.path).map(|b| { let h = fnv(0xcbf29ce484222325, &b); (b, h) }).map_err(|e| format!("cannot read '{}': {e}", i.path.display()))).collect()
    };
    let garments = load(&manifest.garments);
    let targets = load(&manifest.targets);
    let pairs = pair_list(manifest);
    let total = pairs.len();
    let mut records: Vec<Option<PairRecord>> = vec![None; total];
    let record_of = |g: usize, t: usize, dir: PathBuf, status: Value| PairRecord { garment: manifest.garments[g].name.clone(), target: manifest.targets[t].name.clone(), dir, status };
    // Pairs finished by an earlier run.
    let (mut todo, mut skipped) = (Vec::new(), 0);
    for (index, (g, t, name)) in pairs.iter().enumerate() {
        let (g, t, dir) = (*g, *t, out.join(name));
        let key = match (&garments[g], &targets[t]) {
            (Ok((_, gh)), Ok((_, th))) => format!("{:016x}", fnv(fnv(source_hash, &gh.to_le_bytes()), &th.to_le_bytes())),
            _ => String::new(),
        };
        let earlier: Option<Value> = std::fs::read(dir.join("pair.json")).ok().and_then(|b| serde_json::from_slice(&b).ok());
        let done = earlier.filter(|r| !key.is_empty() && r["key"] == key.as_str() && (r["status"] == "done" || (r["status"] == "failed" && !retry_failed)));
        let wanted = run && only.is_none_or(|k| k == index);
        match done {
            Some(record) => {
                skipped += 1;
                records[index] = Some(record_of(g, t, dir, record));
            }
            None if wanted => todo.push((index, g, t, dir, key)),
            None => {
                let status = json!({ "garment": manifest.garments[g].name, "target": manifest.targets[t].name, "status": "missing", "code": "not_run", "error": "not run yet (or its result is stale)" });
                records[index] = Some(record_of(g, t, dir, status));
            }
        }
    }
    if !quiet && run {
        eprintln!("regrade: batch of {total} pairs ({} garments × {} targets): {skipped} already finished, {} to run on {jobs} threads", manifest.garments.len(), manifest.targets.len(), todo.len());
    }
    let finished = AtomicUsize::new(0);
    let ran = parallel_map(&todo, jobs, |_, (_, g, t, dir, key)| {
        let names = (manifest.garments[*g].name.as_str(), manifest.targets[*t].name.as_str());
        let record = match (&garments[*g], &targets[*t]) {
            (Ok((gb, _)), Ok((tb, _))) => run_pair(&source, gb, tb, &options, key, dir, names),
            (Err(e), _) | (_, Err(e)) => {
                let record = json!({ "garment": names.0, "target": names.1, "key": "", "status": "failed", "code": "unreadable", "error": e });
                write_record(dir, &record);
                record
            }
        };
        let n = finished.fetch_add(1, Ordering::Relaxed) + 1;
        if !quiet {
            let what = if record["status"] == "done" { format!("done in {:.1} s", record["seconds"].as_f64().unwrap_or(0.0)) } else { format!("failed [{}]: {}", record["code"].as_str().unwrap_or(""), record["error"].as_str().unwrap_or("")) };
            eprintln!("regrade: [{}/{}] {} → {}: {what}", n + skipped, total, names.0, names.1);
        }
        record
    });
    for ((index, g, t, dir, _), record) in todo.into_iter().zip(ran) {
        records[index] = Some(record_of(g, t, dir, record));
    }
    Ok(records.into_iter().map(|r| r.expect("every pair has a record")).collect())
}

/// One summary row: the pair's record and, when it finished, its report's headline figures.
fn summary_row(record: &PairRecord) -> Value {
    let mut row = json!({
        "garment": record.garment,
        "target": record.target,
        "status": record.status["status"],
        "code": record.status.get("code").cloned().unwrap_or(Value::Null),
        "error": record.status.get("error").cloned().unwrap_or(Value::Null),
        "seconds": record.status["seconds"],
        "dir": record.dir.file_name().map(|d| d.to_string_lossy().into_owned()),
    });
    if record.status["status"] == "done" {
        let report: Option<Report> = std::fs::read(record.dir.join("report.json")).ok().and_then(|b| serde_json::from_slice(&b).ok());
        match report {
            Some(report) => {
                for (k, v) in headline(&report).as_object().into_iter().flatten() {
                    row[k] = v.clone();
                }
            }
            None => {
                row["status"] = "failed".into();
                row["code"] = "missing_report".into();
                row["error"] = "report.json is missing or unreadable".into();
            }
        }
    }
    row
}

pub fn write_summary(out: &Path, rows: &[Value]) -> Result<(), Failure> {
    let done = rows.iter().filter(|r| r["status"] == "done").count();
    let summary = json!({ "regrade_version": env!("CARGO_PKG_VERSION"), "pairs": rows.len(), "done": done, "failed": rows.len() - done, "rows": rows });
    write(&out.join("summary.json"), serde_json::to_string_pretty(&summary).map_err(|e| fail(e.to_string()))?.as_bytes(), "summary")?;
    let mut csv = CSV_COLUMNS.join(",") + "\n";
    for row in rows {
        csv += &CSV_COLUMNS.iter().map(|c| csv_field(&row[*c])).collect::<Vec<_>>().join(",");
        csv.push('\n');
    }
    write(&out.join("summary.csv"), csv.as_bytes(), "summary")
}

/// The contact sheet: one cell per pair (rows targets, columns garments), the result on its
/// body in a front view and the pair's figures under it (vertices IN the body, garment edges
/// crossing it X, body edges Poking through the garment; normal deviation; seconds); failed
/// pairs say so.
pub fn contact_sheet(manifest: &Manifest, records: &[PairRecord], rows: &[Value]) -> Image {
    const CELL: (usize, usize) = (200, 300);
    const CAPTION: usize = 40;
    const LABEL: usize = 230;
    const HEADER: usize = 30;
    let (columns, lines) = (manifest.garments.len(), manifest.targets.len());
    let mut sheet = Image::new(LABEL + columns * CELL.0, HEADER + lines * (CELL.1 + CAPTION), [255, 255, 255]);
    for (g, garment) in manifest.garments.iter().enumerate() {
        sheet.text(LABEL + g * CELL.0 + 6, 8, &garment.name, 2, [20, 20, 20]);
    }
    let limits = Default::default();
    for (t, target) in manifest.targets.iter().enumerate() {
        let top = HEADER + t * (CELL.1 + CAPTION);
        sheet.text(6, top + CELL.1 / 2, &target.name, 2, [20, 20, 20]);
        let body = std::fs::read(&target.path).ok().and_then(|b| regrade_formats::validate::read_character_checked(&b, &limits).ok());
        for g in 0..columns {
            let left = LABEL + g * CELL.0;
            // Records and rows are in pair order: garments outer, targets inner.
            let (record, row) = (&records[g * lines + t], &rows[g * lines + t]);
            if row["status"] == "done" {
                let scene = std::fs::read(record.dir.join("graded.glb")).ok().and_then(|b| regrade_formats::validate::read_gltf_checked(&b, &limits).ok());
                if let (Some(body), Some(scene)) = (&body, &scene) {
                    let palette = [[0.3, 0.45, 0.8], [0.8, 0.4, 0.3], [0.35, 0.65, 0.4], [0.7, 0.6, 0.25]];
                    let mut shapes = vec![Shape { positions: &body.character.body.positions, triangles: &body.character.body.triangles, colour: [0.85, 0.7, 0.6] }];
                    shapes.extend(scene.meshes.iter().enumerate().map(|(i, m)| Shape { positions: &m.mesh.positions, triangles: &m.mesh.triangles, colour: palette[i % palette.len()] }));
                    sheet.blit(&front_view(&shapes, CELL.0, CELL.1, [245, 245, 245]), left, top);
                }
                let line1 = format!("{} IN {} X {} P", row["vertices_inside"], row["intersecting_edges"], row["body_edges_through"]);
                let line2 = format!("{:.2}° {:.1} S", row["normal_deviation_deg"].as_f64().unwrap_or(f64::NAN), row["seconds"].as_f64().unwrap_or(0.0));
                sheet.text(left + 6, top + CELL.1 + 4, &line1, 2, [20, 20, 20]);
                sheet.text(left + 6, top + CELL.1 + 22, &line2, 2, [20, 20, 20]);
            } else {
                sheet.text(left + 6, top + CELL.1 / 2, "FAILED", 3, [190, 30, 30]);
                sheet.text(left + 6, top + CELL.1 + 4, row["code"].as_str().unwrap_or(""), 2, [190, 30, 30]);
            }
            sheet.frame(left, top, CELL.0, CELL.1, [200, 200, 200]);
        }
    }
    sheet
}

/// Runs the batch; returns how many pairs failed.
pub fn batch(args: &[String]) -> Result<usize, Failure> {
    let args = parse(args)?;
    let manifest = Manifest::read(&args.manifest, args.shipped.as_deref())?;
    let started = Instant::now();
    if args.list {
        let pairs: Vec<Value> = pair_list(&manifest)
            .into_iter()
            .enumerate()
            .map(|(index, (g, t, dir))| json!({ "index": index, "garment": manifest.garments[g].name, "target": manifest.targets[t].name, "dir": dir }))
            .collect();
        println!("{}", Value::Array(pairs));
        return Ok(0);
    }
    let total = manifest.garments.len() * manifest.targets.len();
    if let Some(k) = args.pair.filter(|&k| k >= total) {
        return Err(usage(format!("--pair {k}: the manifest has {total} pairs (0 to {})", total.saturating_sub(1))));
    }
    let records = run_pairs(&manifest, &args.out, args.jobs, args.retry_failed, args.quiet, args.pair, !args.summary_only)?;
    if let Some(k) = args.pair {
        return Ok(usize::from(records[k].status["status"] != "done"));
    }
    let rows: Vec<Value> = records.iter().map(summary_row).collect();
    write_summary(&args.out, &rows)?;
    write(&args.out.join("contact-sheet.png"), &contact_sheet(&manifest, &records, &rows).png(), "contact sheet")?;
    let failed = rows.iter().filter(|r| r["status"] != "done").count();
    if !args.quiet && !args.summary_only {
        eprintln!(
            "regrade: batch finished in {:.1} s: {} done, {failed} failed; wrote {}",
            started.elapsed().as_secs_f64(),
            rows.len() - failed,
            args.out.join("summary.json").display()
        );
    }
    Ok(failed)
}
