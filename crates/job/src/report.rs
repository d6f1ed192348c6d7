//! The report: per garment the method's metrics, the same metrics for every baseline,
//! iteration and collision counts, timings and the graded patterns' numbers. Typed: these
//! structs are the report's JSON (`serde`) and its TypeScript types (`ts-rs`, written to
//! `web/lib/report.generated.ts`).

use glam::Vec3;
use regrade_core::baselines::{axis_aligned_scaling, skinning_transfer};
use regrade_core::metrics::{layer_metrics, LayerMetrics, WeightedStats};
use regrade_core::patterns::GradedPatterns;
use regrade_core::skeleton::BoneMatching;
use regrade_core::transfer::{LayerResult, TransferResult};
use regrade_core::{Character, Garment, TriMesh};
use regrade_formats::DressedCharacter;
use serde::{Deserialize, Serialize};
use ts_rs::TS;

use crate::JobGarment;
use crate::{JobError, JobOptions};

/// The whole report of a job (`report.json`).
#[derive(Clone, Debug, Serialize, Deserialize, TS)]
pub struct Report {
    pub regrade_version: String,
    /// The method that made the output garment.
    pub method: String,
    pub solver: String,
    /// Every option as used (see `options.generated.ts`).
    #[ts(type = "import('./options.generated.js').JobOptions")]
    pub options: serde_json::Value,
    pub source: CharacterReport,
    pub target: CharacterReport,
    /// One per garment layer, inner to outer.
    pub garments: Vec<GarmentReport>,
    pub bone_matching: BoneMatchingReport,
    pub rest_pose: RestPoseReport,
    pub timings_ms: JobTimings,
    /// What the input checks noticed and repaired.
    pub warnings: Vec<String>,
}

#[derive(Clone, Debug, Serialize, Deserialize, TS)]
pub struct CharacterReport {
    /// The body mesh's name.
    pub body: String,
    /// Why that mesh is the body: the only skinned mesh, or the one enclosing the most joints.
    pub body_choice: String,
    /// The character's `extras.id` or `extras.name`.
    pub id: Option<String>,
    pub triangles: usize,
    pub joints: usize,
}

/// How the source's bones found the target's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, TS)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum BoneMatchingReport {
    /// The same rig: bones match by joint name.
    ByName,
    /// Through the canonical humanoid, with each rig's naming convention.
    Humanoid { source_convention: String, target_convention: String },
}

impl From<&BoneMatching> for BoneMatchingReport {
    fn from(matching: &BoneMatching) -> Self {
        match matching {
            BoneMatching::ByName => BoneMatchingReport::ByName,
            BoneMatching::Humanoid { source_convention, target_convention } => {
                BoneMatchingReport::Humanoid { source_convention: source_convention.to_string(), target_convention: target_convention.to_string() }
            }
        }
    }
}

/// `match_bones`: the matching and the source bones it uses.
#[derive(Clone, Debug, Serialize, Deserialize, TS)]
pub struct BoneMatch {
    #[serde(flatten)]
    #[ts(flatten)]
    pub matching: BoneMatchingReport,
    pub bones: Vec<String>,
    pub source_joints: usize,
    pub target_joints: usize,
}

/// Whether the target was re-posed to the source's rest pose (T- against A-pose).
#[derive(Clone, Debug, Serialize, Deserialize, TS)]
pub struct RestPoseReport {
    pub reposed: bool,
    /// The angle between the source's and the target's upper arms before, left and right.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[ts(optional)]
    pub upper_arm_degrees: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    #[ts(optional)]
    pub note: Option<String>,
}

#[derive(Clone, Debug, Serialize, Deserialize, TS)]
pub struct JobTimings {
    /// The whole job (needs a clock).
    pub total: Option<f64>,
    pub transfer: f64,
    pub patterns: Option<f64>,
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, TS)]
pub struct MeanP95 {
    pub mean: f64,
    pub p95: f64,
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, TS)]
pub struct MeanMax {
    pub mean: f64,
    pub max: f64,
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize, TS)]
pub struct Stats {
    pub mean: f64,
    pub p95: f64,
    pub max: f64,
}

impl From<&WeightedStats> for Stats {
    fn from(s: &WeightedStats) -> Self {
        Stats { mean: s.mean, p95: s.p95, max: s.max }
    }
}

/// The metrics of one garment layer's positions: the result's or a baseline's.
#[derive(Clone, Debug, Serialize, Deserialize, TS)]
pub struct Metrics {
    /// Garment vertices inside the target body (generalized winding number).
    pub penetrating_vertices: usize,
    /// Vertices behind an inner garment layer.
    pub behind_inner_layer_vertices: usize,
    /// Garment edges crossing the target body's surface (skin showing through between vertices).
    pub intersecting_edges: usize,
    /// Body edges crossing the garment's triangles (skin poking through a garment triangle
    /// between its vertices); with `intersecting_edges` the complete test of the two surfaces.
    #[serde(default)]
    pub body_edges_through: usize,
    /// Angle between each triangle's source and result normals, area-weighted, loose triangles.
    pub normal_deviation_deg: MeanP95,
    /// The same over every triangle.
    pub normal_deviation_all_deg: MeanP95,
    /// Along-bone plus around-bone error: an upper bound of the distance.
    pub relative_location_error_mm: MeanMax,
    pub relative_location_along_mm: Stats,
    pub relative_location_around_mm: Stats,
    /// Change of the tight vertices' distance to the body.
    pub fit_error_mm: MeanMax,
    /// Interior edges whose triangles' normals are more than 90° apart where the source's were within 30°.
    pub folded_edges: usize,
    /// The largest triangle stretch (σ₁ of its deformation) over the grading scale √`area_ratio`.
    pub stretch_max: f64,
    /// The garment's area over its source area.
    pub area_ratio: f64,
    /// The height of each hem's highest vertex over its lowest, the largest over the hems (the
    /// garment's lowest boundary loops), in the source's facing; the source's is
    /// `source_hem_spread_mm` of the garment.
    pub hem_spread_mm: f64,
}

impl From<&LayerMetrics> for Metrics {
    fn from(m: &LayerMetrics) -> Self {
        let rl = &m.relative_location;
        Metrics {
            penetrating_vertices: m.inside_body,
            behind_inner_layer_vertices: m.behind_inner_layers,
            intersecting_edges: m.intersecting_edges,
            body_edges_through: m.body_edges_through,
            normal_deviation_deg: MeanP95 { mean: m.normal_deviation.loose.mean, p95: m.normal_deviation.loose.p95 },
            normal_deviation_all_deg: MeanP95 { mean: m.normal_deviation.all.mean, p95: m.normal_deviation.all.p95 },
            relative_location_error_mm: MeanMax { mean: rl.along_mm.mean + rl.around_mm.mean, max: rl.along_mm.max + rl.around_mm.max },
            relative_location_along_mm: (&rl.along_mm).into(),
            relative_location_around_mm: (&rl.around_mm).into(),
            fit_error_mm: MeanMax { mean: m.fit.millimetres.mean, max: m.fit.millimetres.max },
            folded_edges: m.folded_edges,
            stretch_max: m.stretch.max,
            area_ratio: m.stretch.area_ratio,
            hem_spread_mm: m.hem.result_mm,
        }
    }
}

/// Per-phase durations of a layer, ms.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, TS)]
pub struct LayerTimings {
    pub init: f64,
    pub scaling: f64,
    pub optimisation: f64,
    pub collisions: f64,
    pub total: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize, TS)]
pub struct Baselines {
    pub proportional: Metrics,
    pub skinning: Metrics,
    pub axis: Metrics,
}

#[derive(Clone, Debug, Serialize, Deserialize, TS)]
pub struct GarmentReport {
    pub name: String,
    /// The glTF objects the garment was sewn from, when more than one.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[ts(optional)]
    pub parts: Option<Vec<String>>,
    pub triangles: usize,
    pub vertices: usize,
    #[serde(flatten)]
    #[ts(flatten)]
    pub metrics: Metrics,
    pub iterations: usize,
    pub collision_steps: usize,
    pub collisions_resolved: usize,
    pub collisions_left: usize,
    /// Vertices moved straight out of the body as the collision handling's last resort (it
    /// stopped with collisions left), and the longest such move in millimetres.
    pub collisions_projected: usize,
    pub collisions_projected_max_mm: f64,
    pub factorisations: usize,
    pub low_rank_updates: usize,
    pub tight_threshold_mm: f64,
    pub tight_triangles: usize,
    /// The hems' height spread on the source (see `hem_spread_mm`).
    pub source_hem_spread_mm: f64,
    /// (collision step, iteration, energy) of every iteration.
    pub energy: Vec<(usize, usize, f64)>,
    pub timings_ms: LayerTimings,
    #[serde(skip_serializing_if = "Option::is_none")]
    #[ts(optional)]
    pub baselines: Option<Baselines>,
    #[serde(skip_serializing_if = "Option::is_none")]
    #[ts(optional)]
    pub patterns: Option<PatternsReport>,
    /// With `vertex_flags`: the garment's own vertices of tight triangles (§5.2).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[ts(optional)]
    pub tight_vertices: Option<Vec<u32>>,
    /// With `vertex_flags`: the vertices of triangles the collision handling made tight (§5.3).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[ts(optional)]
    pub collision_vertices: Option<Vec<u32>>,
}

#[derive(Clone, Debug, Serialize, Deserialize, TS)]
pub struct PatternsReport {
    pub pieces: usize,
    pub l2_stretch_max: f64,
    pub seam_length_mismatch_mm_max: f64,
    pub seam_drift_mm_max: f64,
    pub panels: Vec<PanelReport>,
    pub seams: Vec<SeamReport>,
}

#[derive(Clone, Debug, Serialize, Deserialize, TS)]
pub struct PanelReport {
    pub index: usize,
    pub vertices: usize,
    pub triangles: usize,
    /// L² stretch of the pattern against the graded garment, normalised for area (1 = isometric).
    pub l2_stretch: f64,
    pub l2_stretch_true_scale: f64,
    pub area_ratio_to_garment: f64,
    pub flipped_triangles: usize,
    pub area_m2: f64,
    pub perimeter_m: f64,
    pub area_change: Option<f64>,
    pub perimeter_change: Option<f64>,
    pub arap_iterations: usize,
    pub least_stretch_iterations: Option<usize>,
    pub least_stretch_held_run_mm: Option<f64>,
    pub relative_to_source: bool,
    /// Intrinsic curvature of the graded 3D panel: no flattening removes it.
    pub angle_defect_max_deg: Option<f64>,
    pub angle_defect_max_vertex: Option<u32>,
}

#[derive(Clone, Debug, Serialize, Deserialize, TS)]
pub struct SeamReport {
    pub id: usize,
    pub panels: [usize; 2],
    pub lengths_mm: [f64; 2],
    pub mismatch_mm: f64,
    pub drift_mm: f64,
}

/// Garment positions (each layer's own vertex order) of every baseline.
pub(crate) struct BaselinePositions {
    pub proportional: Vec<Vec<Vec3>>,
    pub skinning: Vec<Vec<Vec3>>,
    pub axis: Vec<Vec<Vec3>>,
}

/// Per-vertex positions from welded ones.
fn unweld(welded: &[Vec3], welded_from: &[u32]) -> Vec<Vec3> {
    welded_from.iter().map(|&w| welded[w as usize]).collect()
}

/// Welded positions from per-vertex ones (the first vertex of each welded group).
fn weld(positions: &[Vec3], layer: &LayerResult) -> Vec<Vec3> {
    let mut out = vec![Vec3::ZERO; layer.welded_positions.len()];
    for (v, &w) in layer.welded_from.iter().enumerate().rev() {
        out[w as usize] = positions[v];
    }
    out
}

pub(crate) fn baseline_positions(
    source: &Character,
    target: &Character,
    layers: &[Garment],
    result: &TransferResult,
) -> Result<BaselinePositions, JobError> {
    Ok(BaselinePositions {
        // p̂ of §4.2 before any collision update: proportional scaling alone.
        proportional: result.layers.iter().map(|l| unweld(&l.welded_scaled, &l.welded_from)).collect(),
        // Through the correspondence: on bodies of another topology, the source body's image
        // on the target (its triangles) stands for the target body.
        skinning: {
            let registered = result.registered_body.as_ref().map(|positions| TriMesh::new(positions.clone(), source.body.triangles.clone()));
            let onto = registered.as_ref().unwrap_or(&target.body);
            layers.iter().map(|g| skinning_transfer(&source.body, onto, &g.mesh.positions)).collect()
        },
        axis: layers.iter().map(|g| axis_aligned_scaling(&source.body, &target.body, &g.mesh.positions)).collect(),
    })
}

/// The garment's own vertices (ascending) that are corners of a flagged welded triangle.
fn vertices_of_flagged(layer: &LayerResult, flagged: &[bool]) -> Vec<u32> {
    let mut welded = vec![false; layer.welded_positions.len()];
    for (triangle, _) in layer.welded_triangles.iter().zip(flagged).filter(|(_, &f)| f) {
        for &w in triangle {
            welded[w as usize] = true;
        }
    }
    garment_vertices(layer, &welded)
}

/// The garment's vertices whose welded vertex is flagged.
fn garment_vertices(layer: &LayerResult, welded: &[bool]) -> Vec<u32> {
    (0..layer.welded_from.len() as u32).filter(|&v| welded[layer.welded_from[v as usize] as usize]).collect()
}

fn patterns_report(graded: &GradedPatterns) -> PatternsReport {
    let panels = graded
        .panels
        .iter()
        .enumerate()
        .map(|(index, p)| PanelReport {
            index,
            vertices: p.vertices.len(),
            triangles: p.triangles.len(),
            l2_stretch: p.stretch.l2_normalised,
            l2_stretch_true_scale: p.stretch.l2,
            area_ratio_to_garment: p.stretch.area_ratio,
            flipped_triangles: p.stretch.flipped,
            area_m2: p.area,
            perimeter_m: p.perimeter,
            area_change: p.source_area.map(|a| p.area / a - 1.0),
            perimeter_change: p.source_perimeter.map(|s| p.perimeter / s - 1.0),
            arap_iterations: p.arap_iterations,
            least_stretch_iterations: p.least_stretch_iterations,
            least_stretch_held_run_mm: p.held_run.map(|r| r * 1000.0),
            relative_to_source: p.relative_to_source,
            angle_defect_max_deg: p.angle_defect_max.map(|(d, _)| d.to_degrees()),
            angle_defect_max_vertex: p.angle_defect_max.map(|(_, v)| v),
        })
        .collect();
    let seams = graded
        .seams
        .iter()
        .map(|s| SeamReport {
            id: s.id,
            panels: [s.panels.0, s.panels.1],
            lengths_mm: [s.lengths.0 * 1000.0, s.lengths.1 * 1000.0],
            mismatch_mm: s.mismatch * 1000.0,
            drift_mm: s.drift * 1000.0,
        })
        .collect();
    PatternsReport {
        pieces: graded.panels.len(),
        l2_stretch_max: graded.panels.iter().map(|p| p.stretch.l2_normalised).fold(1.0, f64::max),
        seam_length_mismatch_mm_max: graded.seams.iter().map(|s| s.mismatch * 1000.0).fold(0.0, f64::max),
        seam_drift_mm_max: graded.seams.iter().map(|s| s.drift * 1000.0).fold(0.0, f64::max),
        panels,
        seams,
    }
}

pub(crate) struct ReportInputs<'a> {
    pub source: &'a DressedCharacter,
    pub target: &'a DressedCharacter,
    pub garments: &'a [JobGarment],
    pub result: &'a TransferResult,
    pub chosen: &'a [Vec<Vec3>],
    pub baselines: Option<&'a BaselinePositions>,
    pub patterns: &'a [Option<GradedPatterns>],
    pub options: &'a JobOptions,
    pub total_ms: Option<f64>,
    pub patterns_ms: Option<f64>,
}

fn garment_report(r: &ReportInputs<'_>, index: usize, layer: &LayerResult) -> GarmentReport {
    let (source, target) = (&r.source.character, &r.target.character);
    let inner: Vec<&LayerResult> = r.result.layers[..index].iter().collect();
    let measure_all = |positions: &[Vec3]| layer_metrics(source, target, layer, Some(&weld(positions, layer)), &inner, &r.options.transfer, r.result.rigid.rotation);
    let measure = |positions: &[Vec3]| Metrics::from(&measure_all(positions));
    let chosen = measure_all(&r.chosen[index]);
    let t = &layer.timings;
    let collision_added: Vec<bool> = layer.tight_final.iter().zip(&layer.tight_initial).map(|(&f, &i)| f && !i).collect();
    let flags = r.options.vertex_flags;
    let parts = &r.garments[index].parts;
    GarmentReport {
        name: layer.name.clone(),
        parts: (parts.len() > 1).then(|| parts.iter().map(|p| p.name.clone()).collect()),
        triangles: r.garments[index].garment.mesh.triangle_count(),
        vertices: r.garments[index].garment.mesh.vertex_count(),
        metrics: Metrics::from(&chosen),
        iterations: layer.iterations,
        collision_steps: layer.collision_steps,
        collisions_resolved: layer.collisions_resolved,
        collisions_left: layer.collisions_left,
        collisions_projected: layer.collisions_projected,
        collisions_projected_max_mm: layer.collisions_projected_max as f64 * 1000.0,
        factorisations: layer.factorisations,
        low_rank_updates: layer.low_rank_updates,
        tight_threshold_mm: layer.tight_threshold as f64 * 1000.0,
        source_hem_spread_mm: chosen.hem.source_mm,
        tight_triangles: layer.tight_initial.iter().filter(|&&t| t).count(),
        energy: layer.energy_history.iter().map(|e| (e.collision_step, e.iteration, e.energy.total)).collect(),
        timings_ms: LayerTimings {
            init: (t.prepare + t.reference_points) * 1000.0,
            scaling: t.proportional_scaling * 1000.0,
            optimisation: t.optimisation * 1000.0,
            collisions: t.collisions * 1000.0,
            total: t.total * 1000.0,
        },
        baselines: r.baselines.map(|b| Baselines {
            proportional: measure(&b.proportional[index]),
            skinning: measure(&b.skinning[index]),
            axis: measure(&b.axis[index]),
        }),
        patterns: r.patterns[index].as_ref().map(patterns_report),
        tight_vertices: flags.then(|| vertices_of_flagged(layer, &layer.tight_initial)),
        collision_vertices: flags.then(|| {
            let mut v = vertices_of_flagged(layer, &collision_added);
            v.extend(garment_vertices(layer, &layer.contact_vertices));
            v.sort_unstable();
            v.dedup();
            v
        }),
    }
}

fn character_report(d: &DressedCharacter) -> CharacterReport {
    let id = d.body_extras.as_ref().and_then(|e| e.get("id").or(e.get("name"))).and_then(|v| v.as_str()).map(str::to_owned);
    CharacterReport { body: d.body_name.clone(), body_choice: d.body_choice.clone(), id, triangles: d.character.body.triangle_count(), joints: d.character.skeleton.joints.len() }
}

pub(crate) fn build(r: &ReportInputs<'_>) -> Report {
    let options = r.options.to_json();
    Report {
        regrade_version: env!("CARGO_PKG_VERSION").to_owned(),
        method: r.options.method.name().to_owned(),
        solver: options["solver"].as_str().unwrap_or_default().to_owned(),
        options,
        source: character_report(r.source),
        target: character_report(r.target),
        garments: r.result.layers.iter().enumerate().map(|(index, layer)| garment_report(r, index, layer)).collect(),
        bone_matching: (&r.result.bone_matching).into(),
        rest_pose: match &r.result.rest_pose {
            Some(c) => RestPoseReport {
                reposed: true,
                upper_arm_degrees: Some([c.upper_arm_degrees.0, c.upper_arm_degrees.1]),
                note: Some(if r.result.layers.iter().any(|l| l.settled_after_posing.is_some()) {
                    "the target was re-posed to the source's arm pose by linear blend skinning for the transfer; the garments were posed back, and as that brought the body into them, settled on the target in its own pose".into()
                } else {
                    "the target was re-posed to the source's arm pose by linear blend skinning for the transfer; the garments were posed back".into()
                }),
            },
            None => RestPoseReport { reposed: false, upper_arm_degrees: None, note: None },
        },
        timings_ms: JobTimings { total: r.total_ms, transfer: r.result.timings.total * 1000.0, patterns: r.patterns_ms },
        warnings: Vec::new(),
    }
}
