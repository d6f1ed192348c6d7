//! The report: per garment the method's metrics, the same metrics for every baseline,
//! iteration and collision counts, timings and the graded patterns' numbers.

use glam::Vec3;
use regrade_core::baselines::{axis_aligned_scaling, skinning_transfer};
use regrade_core::metrics::{layer_metrics, LayerMetrics, WeightedStats};
use regrade_core::patterns::GradedPatterns;
use regrade_core::skeleton::BoneMatching;
use regrade_core::transfer::{LayerResult, TransferResult};
use regrade_core::{Character, Garment};
use regrade_formats::DressedCharacter;
use serde_json::{json, Value};

use crate::layers::SourceGarment;
use crate::{JobError, JobOptions};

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
        skinning: layers.iter().map(|g| skinning_transfer(&source.body, &target.body, &g.mesh.positions)).collect(),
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
    (0..layer.welded_from.len() as u32).filter(|&v| welded[layer.welded_from[v as usize] as usize]).collect()
}

fn stats(s: &WeightedStats) -> Value {
    json!({ "mean": s.mean, "p95": s.p95, "max": s.max })
}

fn metrics_json(m: &LayerMetrics) -> Value {
    let rl = &m.relative_location;
    json!({
        "penetrating_vertices": m.inside_body,
        "behind_inner_layer_vertices": m.behind_inner_layers,
        "normal_deviation_deg": { "mean": m.normal_deviation.loose.mean, "p95": m.normal_deviation.loose.p95 },
        "normal_deviation_all_deg": { "mean": m.normal_deviation.all.mean, "p95": m.normal_deviation.all.p95 },
        // Sum of the along-bone and around-bone errors: an upper bound of the distance.
        "relative_location_error_mm": { "mean": rl.along_mm.mean + rl.around_mm.mean, "max": rl.along_mm.max + rl.around_mm.max },
        "relative_location_along_mm": stats(&rl.along_mm),
        "relative_location_around_mm": stats(&rl.around_mm),
        "fit_error_mm": { "mean": m.fit.millimetres.mean, "max": m.fit.millimetres.max },
        "folded_edges": m.folded_edges,
    })
}

fn patterns_json(graded: &GradedPatterns) -> Value {
    let panels: Vec<Value> = graded
        .panels
        .iter()
        .enumerate()
        .map(|(i, p)| {
            json!({
                "index": i,
                "vertices": p.vertices.len(),
                "triangles": p.triangles.len(),
                "l2_stretch": p.stretch.l2_normalised,
                "l2_stretch_true_scale": p.stretch.l2,
                "area_ratio_to_garment": p.stretch.area_ratio,
                "flipped_triangles": p.stretch.flipped,
                "area_m2": p.area,
                "perimeter_m": p.perimeter,
                "area_change": p.source_area.map(|a| p.area / a - 1.0),
                "perimeter_change": p.source_perimeter.map(|s| p.perimeter / s - 1.0),
                "arap_iterations": p.arap_iterations,
                "least_stretch_iterations": p.least_stretch_iterations,
                "least_stretch_held_run_mm": p.held_run.map(|r| r * 1000.0),
                "relative_to_source": p.relative_to_source,
                // Intrinsic curvature of the graded 3D panel: no flattening removes it.
                "angle_defect_max_deg": p.angle_defect_max.map(|(d, _)| d.to_degrees()),
                "angle_defect_max_vertex": p.angle_defect_max.map(|(_, v)| v),
            })
        })
        .collect();
    let seams: Vec<Value> = graded
        .seams
        .iter()
        .map(|s| json!({ "id": s.id, "panels": [s.panels.0, s.panels.1], "lengths_mm": [s.lengths.0 * 1000.0, s.lengths.1 * 1000.0], "mismatch_mm": s.mismatch * 1000.0, "drift_mm": s.drift * 1000.0 }))
        .collect();
    json!({
        "pieces": graded.panels.len(),
        "l2_stretch_max": graded.panels.iter().map(|p| p.stretch.l2_normalised).fold(1.0, f64::max),
        "seam_length_mismatch_mm_max": graded.seams.iter().map(|s| s.mismatch * 1000.0).fold(0.0, f64::max),
        "seam_drift_mm_max": graded.seams.iter().map(|s| s.drift * 1000.0).fold(0.0, f64::max),
        "panels": panels,
        "seams": seams,
    })
}

pub(crate) struct ReportInputs<'a> {
    pub source: &'a DressedCharacter,
    pub target: &'a DressedCharacter,
    pub garments: &'a [SourceGarment],
    pub result: &'a TransferResult,
    pub chosen: &'a [Vec<Vec3>],
    pub baselines: Option<&'a BaselinePositions>,
    pub patterns: &'a [Option<GradedPatterns>],
    pub options: &'a JobOptions,
    pub total_ms: Option<f64>,
    pub patterns_ms: Option<f64>,
}

pub(crate) fn build(r: &ReportInputs<'_>) -> Value {
    let (source, target) = (&r.source.character, &r.target.character);
    let mut garments = Vec::new();
    for (index, layer) in r.result.layers.iter().enumerate() {
        let inner: Vec<&LayerResult> = r.result.layers[..index].iter().collect();
        let measure = |positions: &[Vec3]| metrics_json(&layer_metrics(source, target, layer, Some(&weld(positions, layer)), &inner, &r.options.transfer));
        let mut entry = measure(&r.chosen[index]);
        let t = &layer.timings;
        let object = entry.as_object_mut().expect("metrics are an object");
        object.insert("name".into(), json!(layer.name));
        object.insert("triangles".into(), json!(r.garments[index].garment.mesh.triangle_count()));
        object.insert("vertices".into(), json!(r.garments[index].garment.mesh.vertex_count()));
        object.insert("iterations".into(), json!(layer.iterations));
        object.insert("collision_steps".into(), json!(layer.collision_steps));
        object.insert("collisions_resolved".into(), json!(layer.collisions_resolved));
        object.insert("collisions_left".into(), json!(layer.collisions_left));
        object.insert("factorisations".into(), json!(layer.factorisations));
        object.insert("low_rank_updates".into(), json!(layer.low_rank_updates));
        object.insert("tight_threshold_mm".into(), json!(layer.tight_threshold as f64 * 1000.0));
        object.insert("tight_triangles".into(), json!(layer.tight_initial.iter().filter(|&&t| t).count()));
        object.insert(
            "energy".into(),
            json!(layer.energy_history.iter().map(|e| json!([e.collision_step, e.iteration, e.energy.total])).collect::<Vec<_>>()),
        );
        object.insert(
            "timings_ms".into(),
            json!({
                "init": (t.prepare + t.reference_points) * 1000.0,
                "scaling": t.proportional_scaling * 1000.0,
                "optimize": t.optimisation * 1000.0,
                "collisions": t.collisions * 1000.0,
                "total": t.total * 1000.0,
            }),
        );
        if let Some(b) = r.baselines {
            object.insert(
                "baselines".into(),
                json!({
                    "proportional": measure(&b.proportional[index]),
                    "skinning": measure(&b.skinning[index]),
                    "axis": measure(&b.axis[index]),
                }),
            );
        }
        if let Some(graded) = &r.patterns[index] {
            object.insert("patterns".into(), patterns_json(graded));
        }
        if r.options.vertex_flags {
            let collision_added: Vec<bool> = layer.tight_final.iter().zip(&layer.tight_initial).map(|(&f, &i)| f && !i).collect();
            object.insert("tight_vertices".into(), json!(vertices_of_flagged(layer, &layer.tight_initial)));
            object.insert("collision_vertices".into(), json!(vertices_of_flagged(layer, &collision_added)));
        }
        garments.push(entry);
    }
    let extras_name = |d: &DressedCharacter| d.body_extras.as_ref().and_then(|e| e.get("id").or(e.get("name"))).cloned().unwrap_or(Value::Null);
    json!({
        "regrade_version": env!("CARGO_PKG_VERSION"),
        "method": r.options.method.name(),
        "solver": r.options.to_json()["solver"],
        "options": r.options.to_json(),
        "source": { "body": r.source.body_name, "id": extras_name(r.source), "triangles": source.body.triangle_count(), "joints": source.skeleton.joints.len() },
        "target": { "body": r.target.body_name, "id": extras_name(r.target), "triangles": target.body.triangle_count(), "joints": target.skeleton.joints.len() },
        "garments": garments,
        "bone_matching": bone_matching_json(&r.result.bone_matching),
        // A target in another rest pose (T- against A-pose) was re-posed for the transfer.
        "rest_pose": r.result.rest_pose.as_ref().map(|c| json!({
            "reposed": true,
            "upper_arm_degrees": [c.upper_arm_degrees.0, c.upper_arm_degrees.1],
            "note": "the target was re-posed to the source's arm pose by linear blend skinning for the transfer; the garments were posed back",
        })).unwrap_or_else(|| json!({ "reposed": false })),
        "timings_ms": {
            "total": r.total_ms,
            "transfer": r.result.timings.total * 1000.0,
            "patterns": r.patterns_ms,
        },
    })
}

/// The report's `bone_matching`: `{ kind: "by_name" }` or `{ kind: "humanoid",
/// source_convention, target_convention }`.
pub(crate) fn bone_matching_json(matching: &BoneMatching) -> Value {
    match matching {
        BoneMatching::ByName => json!({ "kind": "by_name" }),
        BoneMatching::Humanoid { source_convention, target_convention } => {
            json!({ "kind": "humanoid", "source_convention": source_convention, "target_convention": target_convention })
        }
    }
}
