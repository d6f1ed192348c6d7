//! `regrade sizes`: a size run for the pattern room. One garment graded onto a series of
//! bodies ordered by hip girth, the source being the base (sample) size; out come each size's
//! graded glTF, SVG and report, and the graded nest: `nest.svg`, `STYLE.dxf` (DXF-AAMA) with
//! its `STYLE.rul` grade rules (`regrade_formats::nest`), `seams.csv` (every seam's two
//! sides in every size) and `sizes.json` (the sizes in order, their files and girths).
//!
//! ```text
//! regrade sizes --source DRESSED.glb --garment GARMENT.glb --out DIR [--target BODY.glb]...
//!               [--name STYLE] [--jobs N] [--options JSON] [--quiet]
//! ```
//! Without `--target`: the shipped girl, women and men without the pregnant woman.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use glam::DVec2;
use regrade_core::patterns::fairness::is_corner;
use regrade_core::patterns::seams::{notch_positions, Seam, NOTCH_AGREEMENT, NOTCH_SPACING};
use regrade_formats::nest::{aama_dxf, nest_svg, rul, SizeRun, SizedPiece};
use regrade_formats::svg::boundary_loops;
use regrade_job::{run_job, JobInput, OutputPatterns};
use serde_json::{json, Value};

use crate::batch::{batch_options, csv_text, default_jobs, find_shipped, parallel_map, parse_jobs, safe, stem, write_outputs};
use crate::{fail, read, usage, write, Failure};

/// The two sides of a seam must be this close in every size, mm.
const SEAM_TOLERANCE_MM: f64 = 1.0;

/// The shipped bodies of the default series (the source, the woman, is the base).
const DEFAULT_SERIES: [&str; 6] = ["girl", "short-stocky-woman", "tall-thin-woman", "man", "heavy-man", "fat-man"];

struct SizesArgs {
    source: PathBuf,
    garment: PathBuf,
    out: PathBuf,
    targets: Vec<PathBuf>,
    name: Option<String>,
    jobs: usize,
    options: serde_json::Map<String, Value>,
    quiet: bool,
}

fn parse(args: &[String]) -> Result<SizesArgs, Failure> {
    let (mut source, mut garment, mut out, mut name) = (None, None, None, None);
    let mut targets = Vec::new();
    let mut jobs = default_jobs();
    let mut options = serde_json::Map::new();
    let mut quiet = false;
    let mut i = 0;
    while i < args.len() {
        let value = || args.get(i + 1).cloned().ok_or_else(|| usage(format!("{} needs a value", args[i])));
        match args[i].as_str() {
            "--source" => source = Some(PathBuf::from(value()?)),
            "--garment" => garment = Some(PathBuf::from(value()?)),
            "--out" => out = Some(PathBuf::from(value()?)),
            "--target" => targets.push(PathBuf::from(value()?)),
            "--name" => name = Some(value()?),
            "--jobs" => jobs = parse_jobs(&value()?)?,
            "--options" => {
                let v = value()?;
                let json: Value = serde_json::from_str(&v).map_err(|e| usage(format!("--options is not valid JSON: {e}")))?;
                options.extend(json.as_object().ok_or_else(|| usage("--options must be a JSON object"))?.clone());
            }
            "--quiet" => {
                quiet = true;
                i += 1;
                continue;
            }
            other => return Err(usage(format!("unknown argument '{other}'"))),
        }
        i += 2;
    }
    if targets.is_empty() {
        let shipped = find_shipped(Path::new(".")).ok_or_else(|| usage("no --target given and no shipped public/ folder found for the default series"))?;
        targets = DEFAULT_SERIES.iter().map(|id| shipped.join("characters").join(format!("{id}.glb"))).collect();
    }
    Ok(SizesArgs {
        source: source.ok_or_else(|| usage("--source DRESSED.glb is required"))?,
        garment: garment.ok_or_else(|| usage("--garment GARMENT.glb is required"))?,
        out: out.ok_or_else(|| usage("--out DIR is required"))?,
        targets,
        name,
        jobs,
        options,
        quiet,
    })
}

/// Today in UTC as `dd-mm-yyyy` and `hh:mm`.
fn utc_now() -> (String, String) {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs() as i64).unwrap_or(0);
    let (days, rest) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    (format!("{day:02}-{month:02}-{year}"), format!("{:02}:{:02}", rest / 3600, rest % 3600 / 60))
}

/// Cumulative lengths along each side of a seam (its edges in order), in a pattern.
fn side_lengths(seam: &Seam, uv: impl Fn(u32) -> DVec2) -> (Vec<f64>, Vec<f64>) {
    let mut a = vec![0.0];
    let mut b = vec![0.0];
    for (ea, eb) in &seam.edges {
        a.push(a.last().unwrap() + uv(ea[0]).distance(uv(ea[1])));
        b.push(b.last().unwrap() + uv(eb[0]).distance(uv(eb[1])));
    }
    (a, b)
}

/// The split vertex of one side of a seam at notch position k.
fn notch_vertex(seam: &Seam, side: usize, k: usize) -> Option<u32> {
    let edge = |e: &([u32; 2], [u32; 2])| if side == 0 { e.0 } else { e.1 };
    if k < seam.edges.len() { Some(edge(&seam.edges[k])[0]) } else { seam.edges.last().map(|e| edge(e)[1]) }
}

/// One size of one garment: each sewing panel's outline, its notched points and labels, and
/// its seams' side lengths (mm).
struct SizeOfGarment {
    outlines: Vec<Vec<DVec2>>,
    notches: Vec<Vec<usize>>,
    labels: Vec<Vec<(usize, String)>>,
    seams: Vec<(String, usize, usize, f64, f64)>,
}

/// Reads one size off the graded patterns: `uv` of every split vertex (metres) and the
/// notches of each seam (positions along its edges).
fn size_of_garment(patterns: &OutputPatterns, loops: &[Vec<u32>], letter: char, uv: &dyn Fn(u32) -> DVec2, notches: &dyn Fn(&Seam) -> Vec<usize>) -> SizeOfGarment {
    let panels = &patterns.graded.panels;
    let outlines = loops.iter().zip(panels).map(|(l, p)| l.iter().map(|&v| uv(p.vertices[v as usize]) * 1000.0).collect()).collect();
    let mut notched = vec![Vec::new(); panels.len()];
    let mut labels = vec![Vec::new(); panels.len()];
    let mut seams = Vec::new();
    let position = |panel: usize, vertex: u32| -> Option<usize> {
        let local = panels[panel].vertices.binary_search(&vertex).ok()? as u32;
        loops[panel].iter().position(|&v| v == local)
    };
    for seam in &patterns.graded.seams {
        let label = format!("{letter}{}", seam.id + 1);
        let (a, b) = side_lengths(seam, uv);
        seams.push((label.clone(), seam.panels.0, seam.panels.1, a.last().unwrap() * 1000.0, b.last().unwrap() * 1000.0));
        for (side, panel) in [(0, seam.panels.0), (1, seam.panels.1)] {
            for k in notches(seam) {
                if let Some(i) = notch_vertex(seam, side, k).and_then(|v| position(panel, v)) {
                    notched[panel].push(i);
                }
            }
            if let Some(i) = notch_vertex(seam, side, seam.edges.len() / 2).and_then(|v| position(panel, v)) {
                labels[panel].push((i, label.clone()));
            }
        }
    }
    for n in &mut notched {
        n.sort_unstable();
        n.dedup();
    }
    SizeOfGarment { outlines, notches: notched, labels, seams }
}

pub fn sizes(args: &[String]) -> Result<usize, Failure> {
    let args = parse(args)?;
    let mut options = args.options.clone();
    options.insert("patterns".into(), true.into());
    let (mut options, _) = batch_options(&options)?;
    options.transfer.clock = Some(crate::seconds);
    let source = read(&args.source, "source")?;
    let garment = read(&args.garment, "garment")?;
    let limits = Default::default();
    let body = |bytes: &[u8], what: &str| -> Result<f64, Failure> {
        let c = regrade_formats::validate::read_character_checked(bytes, &limits).map_err(|e| fail(format!("{what}: {e} [{}]", e.code())))?;
        Ok(regrade_core::baselines::hip_girth(&c.character.body))
    };
    let base_girth = body(&source, "source")?;
    let style = args.name.clone().unwrap_or_else(|| stem(&args.garment));
    std::fs::create_dir_all(&args.out).map_err(|e| fail(format!("cannot create '{}': {e}", args.out.display())))?;

    // Every size's job, in parallel; a target that fails is left out of the run.
    let targets: Vec<(String, Vec<u8>)> = args.targets.iter().map(|p| Ok((safe(&stem(p)), read(p, "target")?))).collect::<Result<_, Failure>>()?;
    let results: Vec<Result<(f64, regrade_job::JobOutput), String>> = parallel_map(&targets, args.jobs, |_, (name, bytes)| {
        let outcome = body(bytes, name).map_err(|Failure(m, _)| m).and_then(|girth| {
            let input = JobInput { source: &source, target: bytes, garments: &[&garment] };
            run_job(&input, &options, &mut |_| ControlFlow::Continue(())).map(|o| (girth, o)).map_err(|e| format!("{e} [{}]", e.code()))
        });
        if !args.quiet {
            match &outcome {
                Ok((_, o)) => eprintln!("regrade: size {name}: graded ({:.0} ms)", o.report.timings_ms.total.unwrap_or(o.report.timings_ms.transfer)),
                Err(e) => eprintln!("regrade: size {name}: failed, left out of the run: {e}"),
            }
        }
        outcome
    });
    let failed = results.iter().filter(|r| r.is_err()).count();

    // The series by hip girth, the base among them.
    let mut series: Vec<(String, f64, Option<regrade_job::JobOutput>)> = vec![(safe(&stem(&args.source)), base_girth, None)];
    for ((name, _), result) in targets.iter().zip(results) {
        if let Ok((girth, output)) = result {
            series.push((name.clone(), girth, Some(output)));
        }
    }
    series.sort_by(|a, b| a.1.total_cmp(&b.1));
    let base = series.iter().position(|s| s.2.is_none()).expect("the base is in the series");
    let any = series.iter().find_map(|s| s.2.as_ref()).ok_or_else(|| fail("no size could be graded"))?;
    for (name, _, output) in &series {
        if let Some(output) = output {
            write_outputs(&args.out.join(name), output)?;
        }
    }

    // Pieces: every sewing panel of every garment layer with patterns, in every size.
    let mut pieces = Vec::new();
    let (mut seam_rows, mut worst_seam) = (Vec::new(), 0.0f64);
    // Seams whose two sides differ by more than 1 mm: (size, seam, difference mm).
    let mut unequal: Vec<(String, String, f64)> = Vec::new();
    for (layer, first) in any.garments.iter().enumerate() {
        let Some(patterns) = &first.patterns else { continue };
        let letter = (b'A' + (layer % 26) as u8) as char;
        let loops: Vec<Vec<u32>> = patterns.graded.panels.iter().map(|p| boundary_loops(&p.triangles).into_iter().next().unwrap_or_default()).collect();
        let source_uv = |v: u32| patterns.source_uv[v as usize].as_dvec2();
        let source_notches = |seam: &Seam| {
            let (a, b) = side_lengths(seam, source_uv);
            notch_positions(&a, &b, NOTCH_SPACING, NOTCH_AGREEMENT)
        };
        let per_size: Vec<SizeOfGarment> = series
            .iter()
            .map(|(_, _, output)| match output {
                None => size_of_garment(patterns, &loops, letter, &source_uv, &source_notches),
                Some(o) => {
                    let graded = &o.garments[layer].patterns.as_ref().expect("every size grades the same garment").graded;
                    let uv = |v: u32| graded.uv[v as usize].as_dvec2();
                    let by_id = |seam: &Seam| graded.seams.iter().find(|s| s.id == seam.id).map(|s| s.notches.clone()).unwrap_or_default();
                    size_of_garment(patterns, &loops, letter, &uv, &by_id)
                }
            })
            .collect();
        for (s, size) in per_size.iter().enumerate() {
            for (label, a, b, la, lb) in &size.seams {
                worst_seam = worst_seam.max((la - lb).abs());
                if (la - lb).abs() > SEAM_TOLERANCE_MM {
                    unequal.push((series[s].0.clone(), label.clone(), (la - lb).abs()));
                }
                seam_rows.push(format!("{},{label},{},{},{la:.2},{lb:.2},{:.2}", series[s].0, csv_text(&patterns.panel_names[*a]), csv_text(&patterns.panel_names[*b]), (la - lb).abs()));
            }
        }
        for (p, name) in patterns.panel_names.iter().enumerate() {
            if !patterns.sewing[p] || loops[p].len() < 3 {
                continue;
            }
            let source: Vec<DVec2> = loops[p].iter().map(|&v| source_uv(patterns.graded.panels[p].vertices[v as usize])).collect();
            let n = source.len();
            pieces.push(SizedPiece {
                name: name.clone(),
                outlines: per_size.iter().map(|s| s.outlines[p].clone()).collect(),
                corners: (0..n).map(|i| is_corner(source[(i + n - 1) % n], source[i], source[(i + 1) % n])).collect(),
                notches: per_size.iter().map(|s| s.notches[p].clone()).collect(),
                labels: per_size.iter().map(|s| s.labels[p].clone()).collect(),
                quantity: 1,
                material: first.name.clone(),
            });
        }
    }
    if pieces.is_empty() {
        return Err(fail("the garment has no sewing patterns (TEXCOORD_0), so there is no size run to grade"));
    }
    let (date, time) = utc_now();
    let run = SizeRun {
        style: style.clone(),
        sizes: series.iter().map(|s| s.0.clone()).collect(),
        base,
        pieces,
        seam_allowance_mm: options.seam_allowance_mm,
        date,
        time,
    };
    let file = safe(&style);
    write(&args.out.join("nest.svg"), nest_svg(&run).as_bytes(), "nest SVG")?;
    write(&args.out.join(format!("{file}.dxf")), aama_dxf(&run).as_bytes(), "DXF")?;
    write(&args.out.join(format!("{file}.rul")), rul(&run).as_bytes(), "rule table")?;
    let mut seams = "size,seam,piece_a,piece_b,length_a_mm,length_b_mm,difference_mm\n".to_owned();
    for row in &seam_rows {
        seams += row;
        seams.push('\n');
    }
    write(&args.out.join("seams.csv"), seams.as_bytes(), "seam table")?;
    let uv_per_metre = any.garments.iter().find_map(|g| g.patterns.as_ref()).map(|p| p.file_uv_per_metre).unwrap_or(1.0);
    // A pattern whose seams' sides differ (a texture atlas's islands brought to true scale are
    // no sewing pattern) grades into a nest that cannot be sewn: said, never silent.
    let mut warnings = Vec::new();
    if let Some((size, seam, worst)) = unequal.iter().max_by(|a, b| a.2.total_cmp(&b.2)) {
        let base_worst = unequal.iter().filter(|u| u.0 == series[base].0).map(|u| u.2).fold(0.0, f64::max);
        warnings.push(format!(
            "{} seams in {} sizes have sides that differ by more than {SEAM_TOLERANCE_MM} mm (worst {worst:.1} mm, seam {seam} in size {size}; in the base size itself up to {base_worst:.1} mm): the garment's patterns are not a sewing pattern whose seams match (a texture atlas?), so this nest cannot be sewn as it is",
            unequal.len(),
            unequal.iter().map(|u| &u.0).collect::<std::collections::BTreeSet<_>>().len(),
        ));
    }
    for w in &warnings {
        eprintln!("regrade: warning: {w}");
    }
    let sizes = json!({
        "warnings": warnings,
        "style": style,
        "dxf": format!("{file}.dxf"),
        "rul": format!("{file}.rul"),
        "base": series[base].0,
        "seam_allowance_mm": options.seam_allowance_mm,
        "file_uv_per_metre": uv_per_metre,
        "source_garment": args.garment.canonicalize().unwrap_or(args.garment.clone()),
        "sizes": series.iter().map(|(name, girth, output)| json!({
            "name": name,
            "hip_girth_cm": (girth * 1000.0).round() / 10.0,
            "glb": output.as_ref().map(|_| format!("{name}/graded.glb")),
        })).collect::<Vec<_>>(),
    });
    write(&args.out.join("sizes.json"), serde_json::to_string_pretty(&sizes).map_err(|e| fail(e.to_string()))?.as_bytes(), "sizes")?;
    if !args.quiet {
        eprintln!(
            "regrade: size run of {} sizes ({} pieces, base {}): wrote {}; seams' two sides within {worst_seam:.2} mm",
            run.sizes.len(),
            run.pieces.len(),
            run.sizes[base],
            args.out.display()
        );
    }
    Ok(failed)
}
