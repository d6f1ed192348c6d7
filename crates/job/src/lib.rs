//! One Regrade job, bytes in and bytes out: read the dressed source and the target (glTF),
//! transfer every garment layer (`regrade-core`), measure the result and the baselines with
//! the same metrics, grade the sewing patterns (§5.5), and write the graded glTF, the SVG
//! patterns and the report. The `regrade` command and the wasm bindings are thin wrappers
//! around [`run_job`], so native and wasm runs do exactly the same work.

mod checks;
mod error;
mod layers;
mod limits;
mod options;
mod output;
mod settle;
mod warm_up;
pub mod report;
pub mod schema;

use std::ops::ControlFlow;

use glam::Vec3;
use regrade_core::metrics::triangle_deviations;
use regrade_core::patterns::{grade_patterns_from_source, GradeOptions, GradedPatterns};
use regrade_core::transfer::{transfer, Progress, TransferResult};
use regrade_core::Garment;
use regrade_formats::validate::{read_character_checked, read_gltf_checked};
use regrade_formats::DressedCharacter;

pub use error::JobError;
pub use layers::{garments_of, JobGarment};
pub use limits::JobLimits;
pub use options::{AnySpec, JobOptions, Method, Preset};
pub use report::{
    Baselines, BoneMatch, BoneMatchingReport, CharacterReport, GarmentReport, JobTimings, LayerTimings, MeanMax, MeanP95, Metrics, PanelReport,
    PatternsReport, Report, RestPoseReport, SeamReport, Stats,
};
pub use regrade_core::transfer::Phase;
pub use warm_up::{warm_up, WARM_UP_JOBS};

/// The inputs of one job, as glTF bytes.
#[derive(Clone, Copy, Debug)]
pub struct JobInput<'a> {
    /// The dressed source character: its skinned body plus the garment meshes it wears.
    pub source: &'a [u8],
    /// The target character (meshes other than its body are ignored).
    pub target: &'a [u8],
    /// Further garments on the source character, one glTF each.
    pub garments: &'a [&'a [u8]],
}

/// What the job hands out.
#[derive(Clone, Debug)]
pub struct JobOutput {
    /// The graded garments on the target, `.glb`.
    pub glb: Vec<u8>,
    /// The graded patterns, SVG at true scale (mm); `None` when patterns were not asked for.
    pub svg: Option<String>,
    /// The report (`regrade transfer --report`).
    pub report: Report,
    /// Each garment's result, inner to outer.
    pub garments: Vec<OutputGarment>,
}

/// One garment of a job's output, positions in metres in the garment's own vertex order (the
/// order of its glTF mesh).
#[derive(Clone, Debug)]
pub struct OutputGarment {
    pub name: String,
    /// The result of the job's method.
    pub positions: Vec<Vec3>,
    /// Each triangle's normal deviation from the source, degrees (the report's measure, per
    /// triangle of the garment's mesh as the job read it), for a heat map.
    pub deviation_deg: Vec<f32>,
    /// The baselines' results, when they were measured (`baselines`).
    pub baselines: Option<BaselineGarment>,
    /// The graded sewing patterns, when they were graded (`patterns` and source UVs).
    pub patterns: Option<OutputPatterns>,
}

/// A garment's graded patterns with what a pattern room needs beside them.
#[derive(Clone, Debug)]
pub struct OutputPatterns {
    /// Panels (metres, aligned onto their source panels) and seams with their notches.
    pub graded: GradedPatterns,
    /// Each panel's name, as the SVG labels it.
    pub panel_names: Vec<String>,
    /// The source pattern of every split vertex, metres (the base size).
    pub source_uv: Vec<glam::Vec2>,
    /// Whether each panel is a sewing pattern (false: a texture atlas's island, not drawn).
    pub sewing: Vec<bool>,
    /// The output glTF's `TEXCOORD_0` units per metre (the garment file's own unit).
    pub file_uv_per_metre: f32,
}

/// One garment dressed by each baseline: positions, and each triangle's normal deviation.
#[derive(Clone, Debug)]
pub struct BaselineGarment {
    pub proportional: (Vec<Vec3>, Vec<f32>),
    pub skinning: (Vec<Vec3>, Vec<f32>),
    pub axis: (Vec<Vec3>, Vec<f32>),
}

/// Progress of a job: the transfer's own progress, then one step per graded garment.
#[derive(Clone, Copy, Debug)]
pub enum JobProgress<'a> {
    /// `garment_positions` are the current layer's positions in the garment's own vertex
    /// order (the order of its glTF mesh), ready to display.
    Transfer { progress: &'a Progress<'a>, garment_name: &'a str, garment_positions: &'a [Vec3] },
    /// The transfer is done: a garment's graded positions (the result's, in the garment's own
    /// vertex order), sent before the baselines and patterns are measured and graded so that
    /// a viewer can show the result first.
    Graded { garment: usize, garment_count: usize, name: &'a str, positions: &'a [Vec3] },
    Patterns { garment: usize, garment_count: usize },
}

/// Runs one job. `progress` sees every phase change and iteration; returning
/// `ControlFlow::Break(())` cancels the job (`JobError` with code `cancelled`).
pub fn run_job(
    input: &JobInput<'_>,
    options: &JobOptions,
    progress: &mut dyn FnMut(&JobProgress<'_>) -> ControlFlow<()>,
) -> Result<JobOutput, JobError> {
    let started = options.transfer.clock.map(|c| c());
    let limits = &options.limits.input;
    let source = read_character_checked(input.source, limits).map_err(|e| JobError::input("source", e))?;
    let target = read_character_checked(input.target, limits).map_err(|e| JobError::input("target", e))?;
    let mut notes = Vec::new();
    let mut garments: Vec<JobGarment> = layers::garments_of(&source, &mut notes);
    for (index, bytes) in input.garments.iter().enumerate() {
        let scene = read_gltf_checked(bytes, limits).map_err(|e| JobError::input(&format!("garment file {}", index + 1), e))?;
        garments.extend(layers::garments_of_scene(scene, &mut notes));
    }
    run_prepared(source, target, garments, notes, started, options, progress)
}

/// Runs one job on characters and garments the caller already holds as meshes (for example
/// from flat arrays); the source's own `garment_meshes` are not read. Same output as
/// [`run_job`].
pub fn run_job_on_characters(
    source: DressedCharacter,
    garments: Vec<JobGarment>,
    target: DressedCharacter,
    options: &JobOptions,
    progress: &mut dyn FnMut(&JobProgress<'_>) -> ControlFlow<()>,
) -> Result<JobOutput, JobError> {
    let started = options.transfer.clock.map(|c| c());
    run_prepared(source, target, garments, Vec::new(), started, options, progress)
}

/// How the bones of a source and a target would be matched by a job with these options,
/// before running it (the page shows it as soon as both characters are open):
/// `{ kind: "by_name" | "humanoid", source_convention?, target_convention?, bones: [names],
/// source_joints, target_joints }`. Fails as the job would: `skeleton_mismatch` naming the
/// essential bones one side lacks, `no_bones` when nothing matches.
pub fn match_bones(source: &[u8], target: &[u8], options: &JobOptions) -> Result<BoneMatch, JobError> {
    use regrade_core::skeleton::matched_bones;
    let limits = &options.limits.input;
    let source = read_character_checked(source, limits).map_err(|e| JobError::input("source", e))?;
    let target = read_character_checked(target, limits).map_err(|e| JobError::input("target", e))?;
    let (s, t) = (&source.character.skeleton, &target.character.skeleton);
    let matched = matched_bones(s, t, &options.transfer.bones, 1.0).map_err(regrade_core::TransferError::from)?;
    if matched.source.is_empty() {
        return Err(regrade_core::TransferError::NoBones.into());
    }
    Ok(BoneMatch {
        matching: (&matched.matching).into(),
        bones: matched.source.bones.iter().map(|b| b.name.clone()).collect(),
        source_joints: s.joints.len(),
        target_joints: t.joints.len(),
    })
}

/// Checks the inputs (`checks`), then runs the job within its time budget (`limits`).
fn run_prepared(
    mut source: DressedCharacter,
    mut target: DressedCharacter,
    mut garments: Vec<JobGarment>,
    mut warnings: Vec<String>,
    started: Option<f64>,
    options: &JobOptions,
    progress: &mut dyn FnMut(&JobProgress<'_>) -> ControlFlow<()>,
) -> Result<JobOutput, JobError> {
    if garments.is_empty() {
        return Err(JobError::NoGarment);
    }
    checks::orient_body("source", &mut source.character.body, &mut warnings);
    checks::orient_body("target", &mut target.character.body, &mut warnings);
    checks::check_characters(&source.character, &target.character, &mut warnings)?;
    let body_bvh = regrade_core::spatial::Bvh::of_mesh(&source.character.body);
    let largest = checks::largest_garment_ratio(&garments, &source.character.body);
    for garment in &mut garments {
        checks::repair_garment(garment, options.transfer.weld_tolerance, &mut warnings);
        checks::normalise_uv_unit(garment, &mut warnings);
        checks::check_garment(garment, &source.character.body, &body_bvh, options.limits.max_garment_triangles, largest)?;
        settle::settle_on_source(garment, &source.character, &body_bvh, &options.transfer, &mut warnings)?;
    }
    layers::order_inner_to_outer(&mut garments, &body_bvh);
    let budget = limits::Budget::start(&options.limits, options.transfer.clock, started);
    let mut output = run_checked(source, target, garments, started, options, &mut |p| {
        if budget.check().is_break() {
            return ControlFlow::Break(());
        }
        progress(p)
    })
    .map_err(|e| budget.explain(e))?;
    warnings.append(&mut output.report.warnings);
    // A result that is not intersection-free says so (the collision handling stopped with
    // collisions left: its step limit, or a body it cannot get the garment out of).
    for g in &output.report.garments {
        if g.collisions_projected > 0 {
            warnings.push(format!(
                "garment '{}': the collision handling stopped with collisions left (a stall, its step limit, or collisions settled where the body pinches or intersects itself); as a last resort {} vertices were moved straight out of the body (at most {:.1} mm), without the design terms",
                g.name, g.collisions_projected, g.collisions_projected_max_mm
            ));
        }
        let m = &g.metrics;
        if m.penetrating_vertices + m.intersecting_edges + m.body_edges_through + m.behind_inner_layer_vertices > 0 {
            warnings.push(format!(
                "garment '{}' is not intersection-free: {} vertices inside the target body, {} edges through it, {} body edges through the garment, {} vertices behind an inner layer ({} collisions left when the collision handling stopped)",
                g.name, m.penetrating_vertices, m.intersecting_edges, m.body_edges_through, m.behind_inner_layer_vertices, g.collisions_left
            ));
        }
    }
    output.report.warnings = warnings;
    Ok(output)
}

fn run_checked(
    source: DressedCharacter,
    target: DressedCharacter,
    garments: Vec<JobGarment>,
    started: Option<f64>,
    options: &JobOptions,
    progress: &mut dyn FnMut(&JobProgress<'_>) -> ControlFlow<()>,
) -> Result<JobOutput, JobError> {
    let clock = options.transfer.clock;
    let layer_inputs: Vec<Garment> = garments.iter().map(|g| g.garment.clone()).collect();
    let mut display: Vec<Vec3> = Vec::new();

    let result: TransferResult = {
        let mut transfer_options = options.transfer.clone();
        transfer_options.optimise = options.method == Method::Regrade;
        transfer(&source.character, &target.character, &layer_inputs, &transfer_options, &mut |p| {
            // The layer's positions in the garment's own vertex order, to display.
            display.clear();
            if p.welded_from.iter().all(|&w| (w as usize) < p.positions.len()) {
                display.extend(p.welded_from.iter().map(|&w| p.positions[w as usize]));
            }
            let garment_name = layer_inputs.get(p.layer).map_or("", |g| g.name.as_str());
            progress(&JobProgress::Transfer { progress: p, garment_name, garment_positions: &display })
        })?
    };
    let mut graded = |chosen: &[&[Vec3]]| -> Result<(), JobError> {
        for (index, positions) in chosen.iter().enumerate() {
            let name = layer_inputs[index].name.as_str();
            if progress(&JobProgress::Graded { garment: index, garment_count: chosen.len(), name, positions }).is_break() {
                return Err(JobError::Cancelled);
            }
        }
        Ok(())
    };
    let own_result = matches!(options.method, Method::Regrade | Method::Proportional);
    if own_result {
        graded(&result.layers.iter().map(|l| l.positions.as_slice()).collect::<Vec<_>>())?;
    }
    // Baselines replace the positions of every layer for their method, and are measured
    // beside the method's own result in the report.
    let baselines = if options.baselines || options.method != Method::Regrade {
        Some(report::baseline_positions(&source.character, &target.character, &layer_inputs, &result)?)
    } else {
        None
    };
    let chosen: Vec<Vec<Vec3>> = match options.method {
        Method::Regrade | Method::Proportional => result.layers.iter().map(|l| l.positions.clone()).collect(),
        Method::Skinning => baselines.as_ref().map(|b| b.skinning.clone()).unwrap_or_default(),
        Method::Axis => baselines.as_ref().map(|b| b.axis.clone()).unwrap_or_default(),
    };
    if !own_result {
        graded(&chosen.iter().map(Vec::as_slice).collect::<Vec<_>>())?;
    }

    let patterns_started = clock.map(|c| c());
    let mut patterns: Vec<Option<GradedPatterns>> = Vec::with_capacity(garments.len());
    for (index, (garment, positions)) in garments.iter().zip(&chosen).enumerate() {
        if progress(&JobProgress::Patterns { garment: index, garment_count: garments.len() }).is_break() {
            return Err(JobError::Cancelled);
        }
        let graded = match (&garment.garment.uv, options.patterns) {
            (Some(source_uv), true) => Some(
                grade_patterns_from_source(
                    positions,
                    &garment.garment.mesh.triangles,
                    &result.layers[index].welded_from,
                    Some(source_uv),
                    Some(&garment.garment.mesh.positions),
                    // A texture atlas's islands are no drafted pattern: their seams are held at
                    // the garment's lengths, so the two sides match.
                    &GradeOptions { seams_at_3d_length: garment.texture_uv.is_some(), ..options.grade },
                )
                    .map_err(|e| JobError::Patterns { garment: garment.garment.name.clone(), message: e.to_string() })?,
            ),
            _ => None,
        };
        patterns.push(graded);
    }
    let patterns_ms = match (patterns_started, clock) {
        (Some(s), Some(c)) => Some((c() - s) * 1000.0),
        _ => None,
    };

    let glb = output::graded_glb(&garments, &chosen, &patterns, &target, &result, options)?;
    let svg = if options.patterns && patterns.iter().any(Option::is_some) {
        Some(output::patterns_svg(&garments, &patterns, options))
    } else {
        None
    };
    let total_ms = match (started, clock) {
        (Some(s), Some(c)) => Some((c() - s) * 1000.0),
        _ => None,
    };
    let mut report = report::build(&report::ReportInputs {
        source: &source,
        target: &target,
        garments: &garments,
        result: &result,
        chosen: &chosen,
        baselines: baselines.as_ref(),
        patterns: &patterns,
        options,
        total_ms,
        patterns_ms,
    });
    for layer in &result.layers {
        if let Some((moved, longest)) = layer.settled_after_posing {
            report.warnings.push(format!(
                "garment '{}': posed back into the target's own pose, the body came into it; it was settled on the target in that pose, {moved} vertices moved (up to {:.1} mm)",
                layer.name,
                longest * 1000.0
            ));
        }
    }
    let garments = garments
        .iter()
        .zip(chosen)
        .zip(patterns)
        .enumerate()
        .map(|(index, ((g, positions), graded))| {
            let mesh = &g.garment.mesh;
            let with_deviation = |p: &[Vec3]| (p.to_vec(), triangle_deviations(&mesh.positions, p, &mesh.triangles));
            OutputGarment {
                name: g.garment.name.clone(),
                deviation_deg: triangle_deviations(&mesh.positions, &positions, &mesh.triangles),
                positions,
                baselines: baselines.as_ref().map(|b| BaselineGarment {
                    proportional: with_deviation(&b.proportional[index]),
                    skinning: with_deviation(&b.skinning[index]),
                    axis: with_deviation(&b.axis[index]),
                }),
                patterns: match (graded, &g.garment.uv) {
                    (Some(graded), Some(source_uv)) => Some(OutputPatterns {
                        panel_names: (0..graded.panels.len()).map(|i| output::panel_name(g, i)).collect(),
                        sewing: graded.panels.iter().map(|p| g.texture_uv.is_none() || p.relative_to_source).collect(),
                        source_uv: source_uv.clone(),
                        file_uv_per_metre: g.uv_unit,
                        graded,
                    }),
                    _ => None,
                },
            }
        })
        .collect();
    Ok(JobOutput { glb, svg, report, garments })
}
