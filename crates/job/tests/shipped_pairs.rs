//! Every shipped garment on every shipped target and on four held-out MakeHuman bodies that
//! Regrade does not ship (`support/held_out.rs`), through `run_job` as `regrade transfer`
//! runs it (default options), each pair transferred ONCE: [`shipped_pairs`] runs them all
//! on two threads the first time a test asks and keeps the outputs (report, GLB, SVG) in a
//! `OnceLock` shared by this file's tests. The identity pairs (the woman onto herself) are
//! part of the set.
//!
//! The pattern tests (issue 5, paper §5.5): L² stretch per panel, seam agreement, SVG
//! layout and units, the transferred glTF's TEXCOORD_0 against the SVG patterns, and the
//! identity transfer giving back the source patterns. The core-quality tests (issue 4,
//! ALGORITHM.md "Properties that tests must check") read the same runs: penetrations,
//! identity, normal deviation against the baselines, fit in tight regions.

use std::collections::BTreeMap;
use std::ops::ControlFlow;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock};
use std::time::Instant;

use glam::{DVec2, Vec2};
use regrade_core::patterns::charts::panels;
use regrade_formats::read_gltf;
use regrade_formats::svg::boundary_loops;
use regrade_job::{run_job, JobInput, JobOptions};
use serde_json::Value;

/// The character the shipped garments are made for (the source of every pair).
const SOURCE_CHARACTER: &str = "woman";

/// One pair's outcome: its names, the job's outputs, or the job's error message.
pub struct Pair {
    pub garment: String,
    pub target: String,
    pub seconds: f64,
    pub outcome: Result<PairOutput, String>,
}

pub struct PairOutput {
    pub report: Value,
    pub glb: Vec<u8>,
    pub svg: String,
}

impl Pair {
    pub fn name(&self) -> String {
        format!("{} → {}", self.garment, self.target)
    }

    pub fn is_identity(&self) -> bool {
        self.target == SOURCE_CHARACTER
    }

    /// The outputs; a failed job fails the calling test with its message.
    pub fn output(&self) -> &PairOutput {
        match &self.outcome {
            Ok(output) => output,
            Err(message) => panic!("{}: the job failed: {message}", self.name()),
        }
    }
}

#[path = "support/shipped_files.rs"]
mod shipped_files;
use shipped_files::{read, stems};
#[path = "support/held_out.rs"]
mod held_out;

/// Every shipped garment onto every shipped character and onto the held-out bodies (MakeHuman
/// bodies Regrade does not ship, `support/held_out.rs`), each run once (two threads), in a
/// stable order.
pub fn shipped_pairs() -> &'static [Pair] {
    static PAIRS: OnceLock<Vec<Pair>> = OnceLock::new();
    PAIRS.get_or_init(|| {
        let mut targets = shipped_targets();
        targets.extend(held_out::held_out_bodies());
        run_pairs(&JobOptions::default(), &targets, |_, _| true)
    })
}

/// The shipped characters, by stem.
fn shipped_targets() -> Vec<(String, Vec<u8>)> {
    stems("characters").into_iter().map(|t| (t.clone(), read("characters", &t))).collect()
}

/// The pairs of the shipped garments and `targets` that `keep(garment, target)` names, each
/// run once with `options` on two threads, in a stable order.
fn run_pairs(options: &JobOptions, targets: &[(String, Vec<u8>)], keep: impl Fn(&str, &str) -> bool) -> Vec<Pair> {
    let source = read("characters", SOURCE_CHARACTER);
    let garments: Vec<(String, Vec<u8>)> = stems("garments").into_iter().map(|g| (g.clone(), read("garments", &g))).collect();
    let work: Vec<(usize, usize)> =
        (0..garments.len()).flat_map(|g| (0..targets.len()).map(move |t| (g, t))).filter(|&(g, t)| keep(&garments[g].0, &targets[t].0)).collect();
    let next = AtomicUsize::new(0);
    let done: Mutex<Vec<(usize, Pair)>> = Mutex::new(Vec::with_capacity(work.len()));
    std::thread::scope(|scope| {
        for _ in 0..2 {
            scope.spawn(|| loop {
                let index = next.fetch_add(1, Ordering::Relaxed);
                let Some(&(g, t)) = work.get(index) else { break };
                let started = Instant::now();
                let input = JobInput { source: &source, target: &targets[t].1, garments: &[&garments[g].1] };
                let outcome = run_job(&input, options, &mut |_| ControlFlow::Continue(()))
                    .map_err(|e| format!("{} ({})", e, e.code()))
                    .and_then(|out| match out.svg {
                        Some(svg) => Ok(PairOutput { report: serde_json::to_value(&out.report).expect("the report as JSON"), glb: out.glb, svg }),
                        None => Err("no SVG patterns".into()),
                    });
                let pair = Pair { garment: garments[g].0.clone(), target: targets[t].0.clone(), seconds: started.elapsed().as_secs_f64(), outcome };
                done.lock().expect("no panics while holding the lock").push((index, pair));
            });
        }
    });
    let mut done = done.into_inner().expect("the workers finished");
    done.sort_by_key(|(index, _)| *index);
    done.into_iter().map(|(_, pair)| pair).collect()
}

/// Each garment's `patterns` entry of a report, with the garment's name.
fn patterns_of(report: &Value) -> Vec<(&str, &Value)> {
    report["garments"]
        .as_array()
        .expect("garments")
        .iter()
        .map(|g| (g["name"].as_str().expect("garment name"), &g["patterns"]))
        .collect()
}

/// Fails with every violation found, one per line.
fn assert_none(what: &str, failures: Vec<String>) {
    assert!(failures.is_empty(), "{what}: {} failures\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn every_shipped_pair_runs_and_grades_its_patterns() {
    let pairs = shipped_pairs();
    let count = |name: fn(&Pair) -> &str| pairs.iter().map(name).collect::<std::collections::BTreeSet<_>>().len();
    assert_eq!(pairs.len(), count(|p| &p.garment) * count(|p| &p.target));
    assert!(pairs.len() >= 8 * 8, "{} pairs", pairs.len());
    let mut failures = Vec::new();
    for pair in pairs {
        match &pair.outcome {
            Err(message) => failures.push(format!("{}: {message}", pair.name())),
            Ok(output) => {
                for (garment, patterns) in patterns_of(&output.report) {
                    if patterns["pieces"].as_u64().unwrap_or(0) == 0 {
                        failures.push(format!("{}: garment {garment} has no graded patterns", pair.name()));
                    }
                }
            }
        }
    }
    let seconds: Vec<String> = pairs.iter().map(|p| format!("{} {:.1}s", p.name(), p.seconds)).collect();
    eprintln!("job times: {}", seconds.join(", "));
    assert_none("jobs", failures);
}

/// The paper's bound (it reports 1.0002–1.003), on every panel of every pair. A panel above it
/// means a crumpled 3D garment (interior vertices with angle defects far above the source
/// panel's: intrinsic curvature no flattening can remove); docs/decisions 0006, 0007, 0018
/// and 0019 say what keeps the shipped panels within it.
#[test]
fn l2_stretch_of_every_graded_panel_is_at_most_1_003() {
    let mut failures = Vec::new();
    for pair in shipped_pairs() {
        for (garment, patterns) in patterns_of(&pair.output().report) {
            for panel in patterns["panels"].as_array().expect("panels") {
                let stretch = panel["l2_stretch"].as_f64().unwrap_or(f64::NAN);
                if !(stretch <= 1.003) {
                    failures.push(format!("{} {garment} panel {}: L2 stretch {stretch:.5}, {} flipped", pair.name(), panel["index"], panel["flipped_triangles"]));
                }
            }
        }
    }
    assert_none("L2 stretch > 1.003", failures);
}

/// Sharp folds (`folded_edges`: adjacent triangles' normals more than 90° apart where the
/// source was flat): none on the identity transfers, and over all layer-pairs at most half of
/// proportional scaling's (docs/decisions/0009: the shape term's stretch floor). The
/// layer-pairs with more than proportional scaling are listed.
#[test]
fn sharp_folds_are_fewer_than_half_of_proportional_scaling_and_none_on_identity() {
    let mut failures = Vec::new();
    let mut folds = Vec::new();
    for pair in shipped_pairs() {
        for g in garments_of(&pair.output().report) {
            let (folded, proportional) = (g["folded_edges"].as_u64(), g["baselines"]["proportional"]["folded_edges"].as_u64());
            let Some(folded) = folded else {
                failures.push(format!("{} / {}: no folded_edges in the report", pair.name(), g["name"]));
                continue;
            };
            if pair.is_identity() && folded > 0 {
                failures.push(format!("{} / {}: {folded} folded edges", pair.name(), g["name"]));
            }
            if folded > proportional.unwrap_or(0) {
                eprintln!("more folds than proportional: {} / {} {folded} against {}", pair.name(), g["name"], proportional.unwrap_or(0));
            }
            folds.push((folded, proportional.unwrap_or(0), format!("{} / {}", pair.name(), g["name"])));
        }
    }
    folds.sort_by(|a, b| b.0.cmp(&a.0));
    let total: u64 = folds.iter().map(|f| f.0).sum();
    let total_proportional: u64 = folds.iter().map(|f| f.1).sum();
    let worst: Vec<String> = folds.iter().take(8).map(|(f, p, name)| format!("{name} {f} (proportional {p})")).collect();
    eprintln!(
        "folded edges: {total} over {} layer-pairs, {} with any (proportional scaling: {total_proportional}); the most: {}",
        folds.len(),
        folds.iter().filter(|f| f.0 > 0).count(),
        worst.join(", ")
    );
    if 2 * total > total_proportional {
        failures.push(format!("{total} folded edges in all, more than half of proportional scaling's {total_proportional}"));
    }
    assert_none("folds", failures);
}

/// The identity transfer keeps the source garment, which is flattenable: its graded
/// patterns must reach the paper's range.
#[test]
fn l2_stretch_of_identity_transfers_is_at_most_1_003() {
    let mut failures = Vec::new();
    for pair in shipped_pairs().iter().filter(|p| p.is_identity()) {
        for (garment, patterns) in patterns_of(&pair.output().report) {
            let stretch = patterns["l2_stretch_max"].as_f64().unwrap_or(f64::NAN);
            if !(stretch <= 1.003) {
                failures.push(format!("{} {garment}: L2 stretch {stretch:.5}", pair.name()));
            }
        }
    }
    assert_none("identity L2 stretch > 1.003", failures);
}

/// Two edges sewn together must have the same length (the issue: within 1 mm).
#[test]
fn seam_length_mismatch_is_at_most_1_mm_on_every_pair() {
    let mut failures = Vec::new();
    let (mut worst_mismatch, mut worst_drift) = ((0.0, String::new()), (0.0, String::new()));
    for pair in shipped_pairs() {
        for (garment, patterns) in patterns_of(&pair.output().report) {
            let mismatch = patterns["seam_length_mismatch_mm_max"].as_f64().unwrap_or(f64::NAN);
            if !(mismatch <= 1.0) {
                failures.push(format!("{} {garment}: seam length mismatch {mismatch:.3} mm", pair.name()));
            }
            let drift = patterns["seam_drift_mm_max"].as_f64().unwrap_or(f64::NAN);
            if mismatch > worst_mismatch.0 {
                worst_mismatch = (mismatch, format!("{} {garment}", pair.name()));
            }
            if drift > worst_drift.0 {
                worst_drift = (drift, format!("{} {garment}", pair.name()));
            }
        }
    }
    // The drift (the sides' difference along the seam, pinned at its start) is reported, not
    // bounded: between the held runs' ends the sides may differ by a few mm (see `GradeOptions::held_run_length`).
    eprintln!("seams: mismatch at most {:.3} mm ({}), drift at most {:.2} mm ({})", worst_mismatch.0, worst_mismatch.1, worst_drift.0, worst_drift.1);
    assert_none("seam length mismatch > 1 mm", failures);
}

// --- A small, strict XML reader: enough to check that the SVG is well-formed XML and to
// read its elements back (elements, attributes, text, comments, declarations, entities).

#[derive(Debug)]
struct Element {
    name: String,
    attributes: BTreeMap<String, String>,
    children: Vec<Element>,
}

impl Element {
    fn descendants(&self) -> Vec<&Element> {
        let mut all = vec![self];
        for child in &self.children {
            all.extend(child.descendants());
        }
        all
    }
}

fn unescape(text: &str) -> Result<String, String> {
    let mut out = String::new();
    let mut rest = text;
    while let Some(at) = rest.find('&') {
        out.push_str(&rest[..at]);
        let end = rest[at..].find(';').ok_or("unterminated entity")? + at;
        out.push(match &rest[at + 1..end] {
            "amp" => '&',
            "lt" => '<',
            "gt" => '>',
            "quot" => '"',
            "apos" => '\'',
            other => return Err(format!("unknown entity &{other};")),
        });
        rest = &rest[end + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

fn parse_xml(text: &str) -> Result<Element, String> {
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    let mut rest = text.trim_start_matches('\u{feff}');
    while !rest.is_empty() {
        let Some(open) = rest.find('<') else {
            if !rest.trim().is_empty() && stack.is_empty() {
                return Err("text outside the root element".into());
            }
            unescape(rest)?;
            break;
        };
        let (text_part, tag_part) = rest.split_at(open);
        if stack.is_empty() && !text_part.trim().is_empty() {
            return Err("text outside the root element".into());
        }
        unescape(text_part)?;
        if let Some(after) = tag_part.strip_prefix("<?") {
            rest = &after[after.find("?>").ok_or("unterminated declaration")? + 2..];
        } else if let Some(after) = tag_part.strip_prefix("<!--") {
            rest = &after[after.find("-->").ok_or("unterminated comment")? + 3..];
        } else if let Some(after) = tag_part.strip_prefix("</") {
            let end = after.find('>').ok_or("unterminated end tag")?;
            let name = after[..end].trim();
            let element = stack.pop().ok_or(format!("</{name}> without a start tag"))?;
            if element.name != name {
                return Err(format!("<{}> closed by </{name}>", element.name));
            }
            match stack.last_mut() {
                Some(parent) => parent.children.push(element),
                None if root.is_none() => root = Some(element),
                None => return Err("two root elements".into()),
            }
            rest = &after[end + 1..];
        } else {
            let body = &tag_part[1..];
            let end = body.find('>').ok_or("unterminated start tag")?;
            let (inner, self_closing) = match body[..end].strip_suffix('/') {
                Some(inner) => (inner, true),
                None => (&body[..end], false),
            };
            let name_end = inner.find(char::is_whitespace).unwrap_or(inner.len());
            let name = &inner[..name_end];
            if name.is_empty() || !name.chars().all(|c| c.is_alphanumeric() || "-_:.".contains(c)) {
                return Err(format!("bad element name {name:?}"));
            }
            let mut attributes = BTreeMap::new();
            let mut attrs = inner[name_end..].trim();
            while !attrs.is_empty() {
                let eq = attrs.find('=').ok_or(format!("attribute without a value in <{name}>"))?;
                let key = attrs[..eq].trim();
                let value_part = attrs[eq + 1..].trim_start();
                let quote = value_part.chars().next().filter(|c| *c == '"' || *c == '\'').ok_or(format!("unquoted attribute {key}"))?;
                let close = value_part[1..].find(quote).ok_or(format!("unterminated attribute {key}"))? + 1;
                let value = &value_part[1..close];
                if value.contains('<') {
                    return Err(format!("'<' in attribute {key}"));
                }
                if attributes.insert(key.to_owned(), unescape(value)?).is_some() {
                    return Err(format!("duplicate attribute {key} in <{name}>"));
                }
                attrs = value_part[close + 1..].trim_start();
            }
            let element = Element { name: name.to_owned(), attributes, children: Vec::new() };
            if self_closing {
                match stack.last_mut() {
                    Some(parent) => parent.children.push(element),
                    None if root.is_none() => root = Some(element),
                    None => return Err("two root elements".into()),
                }
            } else {
                if stack.is_empty() && root.is_some() {
                    return Err("two root elements".into());
                }
                stack.push(element);
            }
            rest = &body[end + 1..];
        }
    }
    if let Some(open) = stack.last() {
        return Err(format!("<{}> is never closed", open.name));
    }
    root.ok_or_else(|| "no root element".into())
}

/// The points of an SVG path of M/L/Z commands (what the pattern writer emits), per subpath.
fn path_points(d: &str) -> Vec<Vec<DVec2>> {
    let mut loops: Vec<Vec<DVec2>> = Vec::new();
    let numbers = |s: &str| -> Vec<f64> { s.split_whitespace().map(|n| n.parse().expect("a number")).collect() };
    let mut current = String::new();
    let flush = |letter: char, body: &str, loops: &mut Vec<Vec<DVec2>>| {
        let v = numbers(body);
        if letter == 'M' {
            loops.push(Vec::new());
        }
        if let (Some(last), [x, y]) = (loops.last_mut(), v.as_slice()) {
            last.push(DVec2::new(*x, *y));
        }
    };
    let mut letter = ' ';
    for c in d.chars() {
        if matches!(c, 'M' | 'L' | 'Z') {
            flush(letter, &current, &mut loops);
            current.clear();
            letter = c;
        } else {
            current.push(c);
        }
    }
    flush(letter, &current, &mut loops);
    loops
}

fn crossings(polygon: &[DVec2]) -> usize {
    let n = polygon.len();
    let cross = |a: DVec2, b: DVec2, c: DVec2, d: DVec2| {
        let (r, s) = (b - a, d - c);
        let den = r.perp_dot(s);
        if den.abs() < 1e-12 {
            return false;
        }
        let (t, u) = ((c - a).perp_dot(s) / den, (c - a).perp_dot(r) / den);
        t > 1e-6 && t < 1.0 - 1e-6 && u > 1e-6 && u < 1.0 - 1e-6
    };
    let mut count = 0;
    for i in 0..n {
        for j in i + 2..n {
            if (j + 1) % n != i && cross(polygon[i], polygon[(i + 1) % n], polygon[j], polygon[(j + 1) % n]) {
                count += 1;
            }
        }
    }
    count
}

/// Panel groups of a pattern SVG: (data-panel name, sewing loops, cutting loops).
fn svg_panels(root: &Element) -> Vec<(String, Vec<Vec<DVec2>>, Vec<Vec<DVec2>>)> {
    root.descendants()
        .into_iter()
        .filter(|e| e.name == "g" && e.attributes.contains_key("data-panel"))
        .map(|g| {
            let paths = |class: &str| -> Vec<Vec<DVec2>> {
                g.children.iter().filter(|c| c.attributes.get("class").map(String::as_str) == Some(class)).flat_map(|c| path_points(&c.attributes["d"])).collect()
            };
            (g.attributes["data-panel"].clone(), paths("sewing-line"), paths("cutting-line"))
        })
        .collect()
}

#[test]
fn svg_is_xml_at_true_scale_with_panels_apart() {
    let mut failures = Vec::new();
    for pair in shipped_pairs() {
        let output = pair.output();
        let root = match parse_xml(&output.svg) {
            Ok(root) => root,
            Err(e) => {
                failures.push(format!("{}: not XML: {e}", pair.name()));
                continue;
            }
        };
        let a = &root.attributes;
        let size = |key: &str| a.get(key).and_then(|v| v.strip_suffix("mm")).and_then(|v| v.parse::<f64>().ok());
        let view: Vec<f64> = a.get("viewBox").map(|v| v.split_whitespace().filter_map(|n| n.parse().ok()).collect()).unwrap_or_default();
        match (size("width"), size("height"), view.as_slice()) {
            (Some(w), Some(h), [0.0, 0.0, vw, vh]) if (w - vw).abs() < 1e-6 && (h - vh).abs() < 1e-6 => {}
            _ => failures.push(format!("{}: width {:?} height {:?} viewBox {:?} are not matching mm", pair.name(), a.get("width"), a.get("height"), a.get("viewBox"))),
        }
        if root.name != "svg" || a.get("xmlns").map(String::as_str) != Some("http://www.w3.org/2000/svg") {
            failures.push(format!("{}: root <{}> is not an SVG element", pair.name(), root.name));
        }
        let panels = svg_panels(&root);
        // Each panel's drawn extent (cutting line, else sewing line): boxes must not overlap.
        let boxes: Vec<(DVec2, DVec2)> = panels
            .iter()
            .map(|(_, sewing, cutting)| {
                let points = if cutting.is_empty() { sewing } else { cutting };
                points.iter().flatten().fold((DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)), |(lo, hi), p| (lo.min(*p), hi.max(*p)))
            })
            .collect();
        for i in 0..boxes.len() {
            for j in i + 1..boxes.len() {
                let (p, q) = (boxes[i], boxes[j]);
                if p.0.x < q.1.x && q.0.x < p.1.x && p.0.y < q.1.y && q.0.y < p.1.y {
                    failures.push(format!("{}: panels {} and {} overlap", pair.name(), panels[i].0, panels[j].0));
                }
            }
        }
        for (name, sewing, cutting) in &panels {
            if sewing.is_empty() || cutting.len() != 1 {
                failures.push(format!("{}: {name} has {} sewing and {} cutting lines", pair.name(), sewing.len(), cutting.len()));
            }
        }
    }
    assert_none("SVG", failures);
}

/// Notches mark where the two sides of a seam meet: each seam has as many on one side as on
/// the other (a seam of a panel to itself: an even number in that panel).
#[test]
fn notches_come_in_pairs_across_each_seam() {
    let mut failures = Vec::new();
    let mut notches = 0;
    for pair in shipped_pairs() {
        let root = parse_xml(&pair.output().svg).expect("XML");
        // (seam label, panel) → notches.
        let mut count: BTreeMap<(String, String), usize> = BTreeMap::new();
        for g in root.descendants().into_iter().filter(|e| e.name == "g" && e.attributes.contains_key("data-panel")) {
            for line in g.children.iter().filter(|c| c.attributes.get("class").map(String::as_str) == Some("notch")) {
                let seam = line.attributes.get("data-seam").cloned().unwrap_or_default();
                *count.entry((seam, g.attributes["data-panel"].clone())).or_default() += 1;
                notches += 1;
            }
        }
        let mut by_seam: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
        for ((seam, _), &n) in &count {
            by_seam.entry(seam.as_str()).or_default().push(n);
        }
        for (seam, sides) in by_seam {
            let paired = match sides.as_slice() {
                [a, b] => a == b,
                [a] => a % 2 == 0,
                _ => false,
            };
            if seam.is_empty() || !paired {
                failures.push(format!("{}: seam {seam:?} has notches {sides:?} on its panels", pair.name()));
            }
        }
    }
    assert!(notches > 0, "no notches drawn");
    assert_none("notches", failures);
}

/// The cutting line (sewing line offset by the seam allowance) must not cross itself (the
/// per-vertex offset did at corners and short edges on 35 panels; its loops are now cut out).
#[test]
fn cutting_lines_do_not_cross_themselves() {
    let mut failures = Vec::new();
    for pair in shipped_pairs() {
        let root = parse_xml(&pair.output().svg).expect("XML");
        for (name, _, cutting) in svg_panels(&root) {
            let count = cutting.first().map_or(0, |c| crossings(c));
            if count > 0 {
                failures.push(format!("{}: the cutting line of {name} crosses itself {count} times", pair.name()));
            }
        }
    }
    assert_none("cutting lines", failures);
}

/// The graded glTF's TEXCOORD_0 are the graded patterns: every panel's outline in the GLB's
/// texture coordinates (metres) is the SVG's sewing line (mm, y down), up to the layout's
/// translation.
#[test]
fn transferred_texture_coordinates_are_the_svg_patterns() {
    let mut failures = Vec::new();
    for pair in shipped_pairs() {
        let output = pair.output();
        let scene = read_gltf(&output.glb).expect("the graded GLB reads back");
        let root = parse_xml(&output.svg).expect("XML");
        let drawn = svg_panels(&root);
        let mut next_group = 0;
        for (garment, patterns) in patterns_of(&output.report) {
            let Some(mesh) = scene.meshes.iter().find(|m| m.name == garment) else {
                failures.push(format!("{}: no mesh {garment} in the GLB", pair.name()));
                continue;
            };
            let Some(uv) = &mesh.uv else {
                failures.push(format!("{}: {garment} has no TEXCOORD_0", pair.name()));
                continue;
            };
            let pieces = panels(mesh.mesh.positions.len(), &mesh.mesh.triangles);
            if pieces.len() as u64 != patterns["pieces"].as_u64().unwrap_or(0) {
                failures.push(format!("{}: {garment} has {} panels in the GLB, {} in the report", pair.name(), pieces.len(), patterns["pieces"]));
                continue;
            }
            for piece in &pieces {
                let Some((name, sewing, _)) = drawn.get(next_group) else { break };
                next_group += 1;
                let loops = boundary_loops(&piece.triangles);
                let expected: Vec<DVec2> = loops[0].iter().map(|&l| {
                    let p: Vec2 = uv[piece.vertices[l as usize] as usize];
                    DVec2::new(p.x as f64 * 1000.0, -(p.y as f64) * 1000.0)
                }).collect();
                let got = &sewing[0];
                if got.len() != expected.len() {
                    failures.push(format!("{}: {name}: {} outline points in the SVG, {} in the GLB", pair.name(), got.len(), expected.len()));
                    continue;
                }
                let shift = got[0] - expected[0];
                let worst = got.iter().zip(&expected).map(|(g, e)| (*g - *e - shift).length()).fold(0.0, f64::max);
                // The SVG writes 0.01 mm: two roundings per coordinate, √2 · 0.01 mm at most.
                if worst > 0.015 {
                    failures.push(format!("{}: {name}: GLB texture coordinates are {worst:.3} mm from the SVG outline", pair.name()));
                }
            }
        }
    }
    assert_none("TEXCOORD_0 against the SVG", failures);
}

/// Transferring onto the source character itself gives back the source patterns: each
/// graded vertex within 0.1 mm of its source pattern position (both in metres, graded
/// panels aligned onto the source). Holds since the patterns are graded relative to the
/// source (`PatternRest::Source`, docs/decisions/0017): a flattening of the 3D garment alone
/// would be off by the source patterns' own distance from an isometry of their garment.
#[test]
fn identity_transfer_gives_back_the_source_patterns() {
    let mut failures = Vec::new();
    let identity: Vec<&Pair> = shipped_pairs().iter().filter(|p| p.is_identity()).collect();
    assert!(identity.len() >= 7, "{} identity pairs", identity.len());
    for pair in identity {
        let scene = read_gltf(&pair.output().glb).expect("the graded GLB reads back");
        let source = read_gltf(&read("garments", &pair.garment)).expect("the shipped garment reads");
        for mesh in &scene.meshes {
            let Some(original) = source.meshes.iter().find(|m| m.name == mesh.name) else { continue };
            let (Some(graded), Some(designed)) = (&mesh.uv, &original.uv) else {
                failures.push(format!("{}: {} lacks texture coordinates", pair.name(), mesh.name));
                continue;
            };
            let worst = graded.iter().zip(designed).map(|(g, d)| (*g - *d).length() as f64 * 1000.0).fold(0.0, f64::max);
            if graded.len() != designed.len() || !(worst <= 0.1) {
                failures.push(format!("{}: {}: graded patterns up to {worst:.3} mm from the source patterns", pair.name(), mesh.name));
            }
        }
    }
    assert_none("identity patterns", failures);
}

/// BENCHMARKS.md, "Patterns: flattening methods": every panel of every non-identity pair's
/// transferred garment flattened again with LSCM alone, LSCM + ARAP, either followed by the
/// least-stretch refinement on every panel, and the job's default (the better of source +
/// ARAP and LSCM + ARAP, least stretch above 1.003), with the same alignment and measures.
/// A measurement, not a check: `cargo test -p regrade-job --test shipped_pairs --
/// --ignored --nocapture flattening_methods`.
// Core quality (issue 4, ALGORITHM.md "Properties that tests must check") on the same runs.

/// The garments of a pair's report (several for a layered outfit).
fn garments_of(report: &Value) -> &[Value] {
    report["garments"].as_array().expect("garments")
}

fn mean(value: &Value) -> f64 {
    value["mean"].as_f64().expect("a mean")
}

/// Zero garment vertices inside the target body (generalized winding number) on every pair.
#[test]
fn no_garment_vertex_is_inside_the_body() {
    let mut failures = Vec::new();
    for pair in shipped_pairs() {
        for g in garments_of(&pair.output().report) {
            let inside = g["penetrating_vertices"].as_u64().expect("penetrating_vertices");
            if inside > 0 {
                failures.push(format!("{} / {}: {inside} inside the body", pair.name(), g["name"]));
            }
        }
    }
    assert_none("penetrations", failures);
}

/// No garment edge crosses the target body (skin showing through between garment vertices
/// that are outside), on every pair; the baselines' counts are listed beside for reference.
#[test]
fn no_garment_edge_crosses_the_body() {
    let mut failures = Vec::new();
    let mut listed = Vec::new();
    for pair in shipped_pairs() {
        for g in garments_of(&pair.output().report) {
            let edges = g["intersecting_edges"].as_u64().expect("intersecting_edges");
            let b = &g["baselines"];
            listed.push(format!("{} / {}: {edges} (proportional {}, skinning {}, axis {})", pair.name(), g["name"], b["proportional"]["intersecting_edges"], b["skinning"]["intersecting_edges"], b["axis"]["intersecting_edges"]));
            if edges > 0 {
                failures.push(format!("{} / {}: {edges} garment edges cross the body", pair.name(), g["name"]));
            }
        }
    }
    eprintln!("intersecting edges per layer-pair:\n{}", listed.join("\n"));
    assert_none("intersecting edges", failures);
}

/// No body edge crosses the garment (skin poking through a garment triangle between its
/// vertices), on every pair: with the two tests above, the two surfaces do not intersect.
#[test]
fn the_body_pokes_through_no_garment_triangle() {
    let mut failures = Vec::new();
    for pair in shipped_pairs() {
        for g in garments_of(&pair.output().report) {
            let pokes = g["body_edges_through"].as_u64().expect("body_edges_through");
            if pokes > 0 {
                failures.push(format!("{} / {}: {pokes} body edges through the garment (proportional {})", pair.name(), g["name"], g["baselines"]["proportional"]["body_edges_through"]));
            }
        }
    }
    assert_none("body edges through the garment", failures);
}

/// Level hems stay level: where a garment's hems are within 1 cm of level on the source,
/// the result's spread at most 1 cm more (`hem_spread_mm`), on every pair; the worst listed.
#[test]
fn level_hems_stay_level() {
    let mut failures = Vec::new();
    let mut spreads = Vec::new();
    for pair in shipped_pairs() {
        for g in garments_of(&pair.output().report) {
            let (source, result) = (g["source_hem_spread_mm"].as_f64().expect("source_hem_spread_mm"), g["hem_spread_mm"].as_f64().expect("hem_spread_mm"));
            spreads.push((result - source, format!("{} / {}: {source:.1} → {result:.1} mm", pair.name(), g["name"])));
            if source < 10.0 && result > source + 10.0 {
                failures.push(format!("{} / {}: the hem spreads {result:.1} mm (source {source:.1} mm)", pair.name(), g["name"]));
            }
        }
    }
    spreads.sort_by(|a, b| b.0.total_cmp(&a.0));
    eprintln!("largest hem spreads:\n{}", spreads.iter().take(8).map(|s| s.1.as_str()).collect::<Vec<_>>().join("\n"));
    assert_none("level hems", failures);
}

/// Fair outlines (#24, `patterns::fairness`): each graded panel's outline runs against its
/// source runs: how many wiggle more than 10° above their source run, and how many straight
/// source runs bent more than 1.5 mm; the worst listed. The same runs' curves on the 3D
/// garment are measured too (total turn against the source curve's; printed, not yet held).
/// Not yet met on every pair (#24): the test holds the counts at those measured last (4440
/// runs: 464 wiggly, 23 bent; how they came down is in decisions 0025 and 0026) with a 2 %
/// allowance for other processors' rounding, so no change makes them worse unnoticed; lower
/// the records as the outlines get fairer.
#[test]
fn graded_outlines_are_no_less_fair_than_recorded() {
    use regrade_core::patterns::fairness::{outline_runs, OutlineRun3d};
    const RECORDED_WIGGLY: usize = 448;
    const RECORDED_BENT: usize = 17;
    let (mut runs, mut wiggly, mut bent) = (0, 0, 0);
    // The same runs' curves on the garment in 3D: rippled, and rippled where the outline wiggles.
    let (mut rippled, mut rippled_of_wiggly) = (0, 0);
    let mut worst: Vec<(f64, String)> = Vec::new();
    let mut worst_3d: Vec<(f64, String)> = Vec::new();
    let mut bent_runs: Vec<String> = Vec::new();
    let mut per_target: BTreeMap<String, (usize, usize, usize, usize)> = BTreeMap::new();
    let mut per_garment: BTreeMap<String, (usize, usize, usize, usize)> = BTreeMap::new();
    for pair in shipped_pairs() {
        let source = read_gltf(&read("garments", &pair.garment)).expect("the shipped garment reads");
        let graded = read_gltf(&pair.output().glb).expect("the graded GLB reads back");
        for mesh in &source.meshes {
            let (Some(source_uv), Some(out)) = (&mesh.uv, graded.meshes.iter().find(|m| m.name == mesh.name)) else { continue };
            let Some(graded_uv) = &out.uv else { continue };
            for (index, panel) in panels(mesh.mesh.positions.len(), &mesh.mesh.triangles).iter().enumerate() {
                let local = |uv: &[Vec2]| panel.vertices.iter().map(|&v| uv[v as usize]).collect::<Vec<Vec2>>();
                for run in outline_runs(&panel.triangles, &local(source_uv), &local(graded_uv)) {
                    runs += 1;
                    let entry = per_target.entry(pair.target.clone()).or_default();
                    let by_garment = per_garment.entry(mesh.name.clone()).or_default();
                    entry.0 += 1;
                    by_garment.0 += 1;
                    if run.wiggly() {
                        wiggly += 1;
                        entry.1 += 1;
                        by_garment.1 += 1;
                    }
                    if run.bent() {
                        bent_runs.push(format!(
                            "{} / {} panel {}: a {:.0} mm run {:.2} mm off its chord (source {:.2} mm)",
                            pair.name(), mesh.name, index + 1, run.length * 1000.0, run.straightness * 1000.0, run.source_straightness * 1000.0
                        ));
                        bent += 1;
                        entry.2 += 1;
                        by_garment.2 += 1;
                    }
                    let curve = OutlineRun3d::of(&run, |v| panel.vertices[v as usize] as usize, &mesh.mesh.positions, &out.mesh.positions);
                    if curve.wiggly() {
                        rippled += 1;
                        entry.3 += 1;
                        by_garment.3 += 1;
                        rippled_of_wiggly += usize::from(run.wiggly());
                    }
                    worst_3d.push((
                        curve.turn_deg - curve.source_turn_deg,
                        format!("{} / {} panel {}: a {:.0} mm curve turns {:.0}° in 3D (source {:.0}°)", pair.name(), mesh.name, index + 1, run.length * 1000.0, curve.turn_deg, curve.source_turn_deg),
                    ));
                    worst.push((
                        run.wiggle_deg - run.source_wiggle_deg,
                        format!(
                            "{} / {} panel {}: a {:.0} mm run wiggles {:.0}° (source {:.0}°), {:.1} mm off its chord (source {:.1} mm)",
                            pair.name(), mesh.name, index + 1, run.length * 1000.0, run.wiggle_deg, run.source_wiggle_deg, run.straightness * 1000.0, run.source_straightness * 1000.0
                        ),
                    ));
                }
            }
        }
    }
    worst.sort_by(|a, b| b.0.total_cmp(&a.0));
    worst_3d.sort_by(|a, b| b.0.total_cmp(&a.0));
    let line = |(t, (r, w, b, d)): (&String, &(usize, usize, usize, usize))| format!("{t}: {r} runs, {w} wiggly, {b} straight runs bent, {d} rippled in 3D");
    let table: Vec<String> = per_target.iter().chain(&per_garment).map(line).collect();
    let list = |w: &[(f64, String)]| w.iter().take(8).map(|w| w.1.as_str()).collect::<Vec<_>>().join("\n");
    eprintln!(
        "outline runs: {runs}, wiggly {wiggly}, straight runs bent {bent}; in 3D {rippled} turn more than 10° above their source curve ({rippled_of_wiggly} of the {wiggly} wiggly ones)\n{}\nworst:\n{}\nworst in 3D:\n{}\nstraight runs bent:\n{}",
        table.join("\n"),
        list(&worst),
        list(&worst_3d),
        bent_runs.join("\n")
    );
    assert!(runs > 500, "{runs} runs measured");
    assert!(wiggly <= RECORDED_WIGGLY && bent <= RECORDED_BENT, "wiggly runs {wiggly} (recorded {RECORDED_WIGGLY}), bent {bent} (recorded {RECORDED_BENT})");
}

/// No vertex of an outer layer behind an inner one (§5.4).
#[test]
fn no_garment_vertex_is_behind_an_inner_layer() {
    let mut failures = Vec::new();
    for pair in shipped_pairs() {
        for g in garments_of(&pair.output().report) {
            let behind = g["behind_inner_layer_vertices"].as_u64().unwrap_or(0);
            if behind > 0 {
                failures.push(format!("{} / {}: {behind} behind an inner layer", pair.name(), g["name"]));
            }
        }
    }
    assert_none("layers", failures);
}

/// The identity transfer (the woman onto herself) gives back the source garment's normals.
#[test]
fn identity_transfer_keeps_the_design() {
    let mut failures = Vec::new();
    for pair in shipped_pairs().iter().filter(|p| p.is_identity()) {
        for g in garments_of(&pair.output().report) {
            let deviation = mean(&g["normal_deviation_all_deg"]);
            if deviation > 0.05 {
                failures.push(format!("{} / {}: {deviation:.3}° from the source", pair.name(), g["name"]));
            }
        }
    }
    assert_none("identity", failures);
}

/// The design is kept better than by the skinning baseline and by proportional scaling
/// (§4) on every pair but the pregnant woman. There the garments' tight regions follow the
/// belly by design in every method, and the optimisation spreads that normal change over the
/// loose fabric below it (a lower energy, a higher mean angle): 0.1–0.3° above
/// proportional scaling on six of the eight garments (all three methods within 1–4.2°;
/// the tunic and the t-shirt, looser, are 0.4–0.6° below it at 5.3–6.1°).
#[test]
fn normal_deviation_is_below_the_baselines() {
    let mut failures = Vec::new();
    let mut table = Vec::new();
    for pair in shipped_pairs().iter().filter(|p| !p.is_identity()) {
        for g in garments_of(&pair.output().report) {
            let (method, proportional, skinning) = deviations(g);
            table.push(format!("{:56} {:>6.2} {:>6.2} {:>6.2} {:>5.2}", format!("{} / {}", pair.name(), g["name"].as_str().unwrap_or("?")), method, proportional, skinning, method / proportional));
            if pair.target == "pregnant-woman" {
                continue;
            }
            if method >= skinning || method >= proportional {
                failures.push(format!("{} / {}: {method:.2}° not below proportional {proportional:.2}° and skinning {skinning:.2}°", pair.name(), g["name"]));
            }
        }
    }
    eprintln!("loose normal deviation, mean °: pair, method, proportional, skinning, method/proportional\n{}", table.join("\n"));
    assert_none("normal deviation", failures);
}

/// Loose normal deviation (mean °) of the method, proportional scaling and skinning.
fn deviations(garment: &Value) -> (f64, f64, f64) {
    let baselines = &garment["baselines"];
    (mean(&garment["normal_deviation_deg"]), mean(&baselines["proportional"]["normal_deviation_deg"]), mean(&baselines["skinning"]["normal_deviation_deg"]))
}

/// Tight regions keep their fit: the garment–body distance of the tight vertices of the
/// innermost layer changes by at most 1 mm on average (the fit term's β holds the offset
/// along d_q; measured 0.2–0.7 mm). Outer layers are left out: they are fitted on the layers
/// below them, while `fit_error_mm` measures the distance to the body.
#[test]
fn tight_regions_keep_their_fit() {
    const FIT_ERROR_MEAN_MM: f64 = 1.0;
    let mut failures = Vec::new();
    let mut worst = 0.0f64;
    for pair in shipped_pairs().iter().filter(|p| !p.is_identity()) {
        let g = &garments_of(&pair.output().report)[0];
        let fit = mean(&g["fit_error_mm"]);
        worst = worst.max(fit);
        if fit > FIT_ERROR_MEAN_MM {
            failures.push(format!("{} / {}: mean fit error {fit:.2} mm", pair.name(), g["name"]));
        }
    }
    eprintln!("largest mean fit error of an innermost layer: {worst:.2} mm");
    assert_none("fit", failures);
}

// --- The golden snapshots: every pair's outputs as the defaults produce them, and the paper preset's.
//
// `tests/golden/shipped-pairs.json` (and `shipped-pairs-paper.json`) holds, per pair, FNV-1a hashes of the graded GLB, the SVG
// and the report's figures (the report as canonical JSON without its timings and options),
// with a few headline figures a reader can compare by eye. A change of results must show
// here: regenerate with `REGRADE_UPDATE_GOLDEN=1 cargo test -p regrade-job --test
// shipped_pairs golden` and commit the new file with the change that caused it.
//
// The hashes are of floating-point output, which the sparse solver's SIMD kernels can change
// between processors: they are compared only on a processor with the same vector features as
// the one that wrote the file (`simd`); elsewhere the headline figures are compared within a
// tolerance and the test says so.

fn fnv1a64(bytes: &[u8]) -> String {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{hash:016x}")
}

/// The report's figures: everything but timings and the options echo, as canonical JSON
/// (object keys sorted: serde_json's map is ordered by key).
fn report_figures(report: &Value) -> Value {
    fn strip(value: &Value) -> Value {
        match value {
            Value::Object(map) => Value::Object(
                map.iter().filter(|(k, _)| !matches!(k.as_str(), "timings_ms" | "options" | "solver")).map(|(k, v)| (k.clone(), strip(v))).collect(),
            ),
            Value::Array(items) => Value::Array(items.iter().map(strip).collect()),
            other => other.clone(),
        }
    }
    strip(report)
}

fn simd_features() -> String {
    let mut features = Vec::new();
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx512f") {
            features.push("avx512f");
        }
        if std::is_x86_feature_detected!("avx2") {
            features.push("avx2");
        }
        if std::is_x86_feature_detected!("fma") {
            features.push("fma");
        }
    }
    format!("{}:{}", std::env::consts::ARCH, features.join("+"))
}

fn golden_entry(pair: &Pair) -> Value {
    let output = pair.output();
    let garments = garments_of(&output.report);
    let each = |f: &dyn Fn(&Value) -> Value| Value::Array(garments.iter().map(f).collect());
    serde_json::json!({
        "pair": pair.name(),
        "glb": fnv1a64(&output.glb),
        "svg": fnv1a64(output.svg.as_bytes()),
        "report": fnv1a64(report_figures(&output.report).to_string().as_bytes()),
        "normal_deviation_deg_mean": each(&|g| g["normal_deviation_deg"]["mean"].clone()),
        "penetrating_vertices": each(&|g| g["penetrating_vertices"].clone()),
        "iterations": each(&|g| g["iterations"].clone()),
        "collision_steps": each(&|g| g["collision_steps"].clone()),
        "folded_edges": each(&|g| g["folded_edges"].clone()),
    })
}

#[test]
fn golden_snapshot_of_every_shipped_pair() {
    compare_with_golden("shipped-pairs.json", shipped_pairs());
}

/// The `paper` preset reproduces the procedure of the paper as the defaults ran it before they
/// went beyond it (pinned collisions two at a time, each step to convergence, targets as
/// proportional scaling gives them): on the collision-heavy pairs (the dress onto every
/// target, the t-shirt onto the fat man) the outputs of that procedure, whose snapshot
/// `golden/shipped-pairs-paper.json` was taken from the defaults before they changed; it was
/// re-written when the pattern flattening changed (decision 0032), its headline figures kept.
#[test]
fn golden_snapshot_of_the_paper_preset() {
    let options = JobOptions::from_json(&serde_json::json!({ "preset": "paper" })).expect("the paper preset");
    let pairs = run_pairs(&options, &shipped_targets(), |garment, target| target != SOURCE_CHARACTER && (garment == "dress" || garment == "t-shirt" && target == "fat-man"));
    assert_eq!(pairs.len(), 8);
    compare_with_golden("shipped-pairs-paper.json", &pairs);
}

fn compare_with_golden(file: &str, pairs: &[Pair]) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden").join(file);
    let entries: Vec<Value> = pairs.iter().map(golden_entry).collect();
    let simd = simd_features();
    if std::env::var_os("REGRADE_UPDATE_GOLDEN").is_some() {
        let file = serde_json::json!({ "simd": simd, "pairs": entries });
        std::fs::create_dir_all(path.parent().expect("a folder")).expect("golden folder");
        std::fs::write(&path, serde_json::to_string_pretty(&file).expect("json") + "\n").expect("golden file written");
        eprintln!("golden snapshot written to {}", path.display());
        return;
    }
    let golden: Value = serde_json::from_str(&std::fs::read_to_string(&path).expect("the golden file")).expect("golden JSON");
    let same_processor = golden["simd"].as_str() == Some(simd.as_str());
    if !same_processor {
        eprintln!("golden snapshot: written on {} but this is {simd}; comparing headline figures only", golden["simd"]);
    }
    let expected: BTreeMap<String, &Value> =
        golden["pairs"].as_array().expect("pairs").iter().map(|e| (e["pair"].as_str().expect("pair name").to_owned(), e)).collect();
    let mut failures = Vec::new();
    if expected.len() != entries.len() {
        failures.push(format!("{} pairs in the golden file, {} run", expected.len(), entries.len()));
    }
    for entry in &entries {
        let name = entry["pair"].as_str().expect("pair name");
        let Some(want) = expected.get(name) else {
            failures.push(format!("{name}: not in the golden file"));
            continue;
        };
        for key in ["normal_deviation_deg_mean", "penetrating_vertices", "iterations", "collision_steps", "folded_edges"] {
            let (got, wanted) = (entry[key].as_array().expect("figures"), want[key].as_array().expect("figures"));
            let close = got.len() == wanted.len()
                && got.iter().zip(wanted).all(|(g, w)| match (g.as_f64(), w.as_f64()) {
                    // serde_json reads floats back to within an ulp; the hashes pin the exact values.
                    (Some(g), Some(w)) if same_processor => (g - w).abs() <= 1e-12 * w.abs(),
                    (Some(g), Some(w)) => (g - w).abs() <= 1e-6 * w.abs().max(1.0) || key != "normal_deviation_deg_mean" && (g - w).abs() <= 2.0,
                    _ => g == w,
                });
            if !close {
                failures.push(format!("{name}: {key} {} (golden {})", entry[key], want[key]));
            }
        }
        if same_processor {
            for key in ["glb", "svg", "report"] {
                if entry[key] != want[key] {
                    failures.push(format!("{name}: the {key} differs (hash {} against golden {})", entry[key], want[key]));
                }
            }
        }
    }
    assert_none("golden snapshot (REGRADE_UPDATE_GOLDEN=1 rewrites it)", failures);
}
