//! All metrics of one transferred layer in one call, for reports (CLI `report.json`, the
//! app's quality panel). Baselines are measured by passing their positions as `positions`.

use glam::{DQuat, DVec3, Vec3};

use super::{
    body_edges_through, fit_error, folded_edges, garment_stretch, hem_spread, HemSpread, intersecting_edges, normal_deviation, penetrating_layer_vertices, relative_location_error, FitError,
    GarmentStretch, NormalDeviation, RelativeLocationError,
};
use crate::spatial::Bvh;
use crate::character::Character;
use crate::transfer::{LayerResult, TransferOptions};

/// Quality numbers of one layer (angles in degrees, lengths in millimetres).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LayerMetrics {
    pub normal_deviation: NormalDeviation,
    /// Vertices inside the target body (winding number > ½).
    pub inside_body: usize,
    /// Vertices behind one of the inner layers.
    pub behind_inner_layers: usize,
    /// Garment edges crossing the target body's surface ([`intersecting_edges`]).
    pub intersecting_edges: usize,
    /// Body edges crossing the garment's triangles: skin through the garment between its
    /// vertices ([`body_edges_through`]).
    pub body_edges_through: usize,
    pub relative_location: RelativeLocationError,
    pub fit: FitError,
    /// The largest triangle stretch against the grading scale, and the area ratio.
    pub stretch: GarmentStretch,
    /// Interior edges folded sharply (normals > 90° apart) where the source was flat
    /// ([`folded_edges`]).
    pub folded_edges: usize,
    /// The height spread of the hems, source and result, in the source's facing ([`hem_spread`]).
    pub hem: HemSpread,
}

/// Metrics of `layer` (or of other `positions` for the same welded garment, e.g. a baseline),
/// against the target body and the already transferred `inner` layers. `facing` is the
/// rotation of the target's placement against the source's (`TransferResult::rigid`): the
/// normals and hem heights are compared in the source's facing, so a target turned as a whole (an avatar
/// facing −Z) measures as the same design.
pub fn layer_metrics(
    source: &Character,
    target: &Character,
    layer: &LayerResult,
    positions: Option<&[Vec3]>,
    inner: &[&LayerResult],
    options: &TransferOptions,
    facing: DQuat,
) -> LayerMetrics {
    let result = positions.unwrap_or(&layer.welded_positions);
    let unturned: Option<Vec<Vec3>> = (facing != DQuat::IDENTITY).then(|| result.iter().map(|p| (facing.inverse() * p.as_dvec3()).as_vec3()).collect());
    let in_source_facing = unturned.as_deref().unwrap_or(result);
    let normal_deviation = normal_deviation(&layer.welded_source, in_source_facing, &layer.welded_triangles, &layer.tight_initial);
    let hem = hem_spread(&layer.welded_source, in_source_facing, &layer.welded_triangles);
    let body = Bvh::new(target.body.positions.iter().map(|p| p.as_dvec3()).collect(), target.body.triangles.clone());
    let result_f64: Vec<DVec3> = result.iter().map(|p| p.as_dvec3()).collect();
    let inside_body = result_f64.iter().filter(|&&p| body.contains(p)).count();
    let intersecting_edges = intersecting_edges(&body, &result_f64, &layer.welded_triangles);
    let body_f64: Vec<DVec3> = target.body.positions.iter().map(|p| p.as_dvec3()).collect();
    let body_edges_through = body_edges_through(&body_f64, &target.body.triangles, &result_f64, &layer.welded_triangles);
    let behind_inner_layers = inner
        .iter()
        .map(|l| {
            penetrating_layer_vertices(&l.welded_positions, &l.welded_triangles, &l.outward_winding, result, 0.05, 0.0005).len()
        })
        .sum();
    let relative_location = relative_location_error(
        &source.skeleton,
        &target.skeleton,
        &options.bones,
        &layer.welded_source,
        result,
        &layer.primary_bone,
        &layer.feature_vertices,
    );
    let fit = fit_error(
        (&source.body.positions, &source.body.triangles),
        (&target.body.positions, &target.body.triangles),
        &layer.welded_source,
        result,
        &layer.welded_triangles,
        &layer.tight_initial,
    );
    let folded_edges = folded_edges(&layer.welded_source, result, &layer.welded_triangles);
    let stretch = garment_stretch(&layer.welded_source, result, &layer.welded_triangles);
    LayerMetrics { normal_deviation, inside_body, behind_inner_layers, intersecting_edges, body_edges_through, relative_location, fit, folded_edges, stretch, hem }
}
