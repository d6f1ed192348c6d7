//! The transfer between characters in different rest poses (beyond the paper, which
//! assumes one pose): when the upper arms differ noticeably (a T-pose target for an
//! A-pose source), the target is re-posed to the source's arm pose by linear blend
//! skinning (`skeleton::match_rest_pose`), the layers are transferred onto it, and every
//! result is posed back: each garment point takes the skin weights of its closest point on
//! the re-posed body (`skeleton::garment_skin_weights`) and is unskinned.
//!
//! Posing back can bring the body back into the garment: a goblin's hands, turned out with its
//! arms for the transfer, return into the skirt they rest on, and the skirt's points follow its
//! legs. When any posed-back layer has a vertex inside the target body or an edge through it,
//! the layers are settled on the target in its own pose: transferred from the target onto
//! itself, starting from the posed-back garments (whose own minimum they are), so the collision
//! handling moves only what intersects. Clean layers are left as they are.
//!
//! Notation: S_j the joint matrices that took the target to the source's pose.

use std::ops::ControlFlow;

use super::{layers, Phase, Progress, TransferError, TransferOptions, TransferResult};
use crate::character::{Character, Garment};
use crate::metrics::intersections;
use crate::skeleton::{garment_skin_weights, match_rest_pose, unskin_points};
use crate::spatial::Bvh;

/// [`super::transfer`]: re-poses the target when needed, transfers, and poses the results back.
pub(super) fn transfer_in_source_pose(
    source: &Character,
    target: &Character,
    garments: &[Garment],
    options: &TransferOptions,
    progress: &mut dyn FnMut(&Progress<'_>) -> ControlFlow<()>,
) -> Result<TransferResult, TransferError> {
    let repose = if options.bones.match_rest_pose { match_rest_pose(source, target, &options.bones.humanoid) } else { None };
    let Some((posed, change)) = repose else {
        return layers::transfer_layers(source, target, garments, options, progress);
    };
    let mut result = layers::transfer_layers(source, &posed, garments, options, progress)?;
    let weights = posed.skin_weights.as_deref().unwrap_or_default();
    let layer_points = result.layers.iter_mut().flat_map(|l| [&mut l.positions, &mut l.welded_positions, &mut l.welded_scaled]);
    for points in layer_points.chain(result.registered_body.as_mut()) {
        let point_weights = garment_skin_weights(&posed.body, weights, points);
        *points = unskin_points(points, &point_weights, &change.matrices);
    }
    result.rest_pose = Some(change);
    settle_posed_back(target, garments, options, &mut result, progress)?;
    Ok(result)
}

/// Settles the posed-back layers on the target in its own pose when one of them intersects it
/// (module header). The settled positions replace the posed-back ones; the counts add up.
fn settle_posed_back(
    target: &Character,
    garments: &[Garment],
    options: &TransferOptions,
    result: &mut TransferResult,
    progress: &mut dyn FnMut(&Progress<'_>) -> ControlFlow<()>,
) -> Result<(), TransferError> {
    let body = Bvh::of_mesh(&target.body);
    if !result.layers.iter().zip(garments).any(|(l, g)| intersections(&body, &l.positions, &g.mesh.triangles) != (0, 0)) {
        return Ok(());
    }
    let posed: Vec<Garment> = garments
        .iter()
        .zip(&result.layers)
        .map(|(g, l)| {
            let mut g = g.clone();
            g.mesh.positions.clone_from(&l.positions);
            g
        })
        .collect();
    let mut settle = options.clone();
    settle.optimise = true;
    settle.bones.match_rest_pose = false;
    let done: Vec<usize> = result.layers.iter().map(|l| l.iterations).collect();
    let mut forward = |p: &Progress<'_>| {
        let phase = if p.phase == Phase::Done { Phase::Done } else { Phase::Collisions };
        progress(&Progress { phase, total_iterations: p.total_iterations + done.get(p.layer).copied().unwrap_or(0), ..*p })
    };
    let settled = layers::transfer_layers(target, target, &posed, &settle, &mut forward)?;
    for (layer, s) in result.layers.iter_mut().zip(settled.layers) {
        if s.welded_from != layer.welded_from {
            continue;
        }
        let moves: Vec<f32> = layer.positions.iter().zip(&s.positions).map(|(a, b)| a.distance(*b)).collect();
        layer.settled_after_posing = Some((moves.iter().filter(|&&d| d > 1e-4).count(), moves.iter().fold(0.0f32, |m, &d| m.max(d))));
        layer.positions = s.positions;
        layer.welded_positions = s.welded_positions;
        for (c, &held) in layer.contact_vertices.iter_mut().zip(&s.contact_vertices) {
            *c |= held;
        }
        layer.iterations += s.iterations;
        layer.collision_steps += s.collision_steps;
        layer.collisions_resolved += s.collisions_resolved;
        layer.collisions_left = s.collisions_left;
        layer.collisions_projected += s.collisions_projected;
        layer.collisions_projected_max = layer.collisions_projected_max.max(s.collisions_projected_max);
        layer.factorisations += s.factorisations;
        layer.low_rank_updates += s.low_rank_updates;
        layer.energy_history.extend(s.energy_history);
    }
    Ok(())
}
