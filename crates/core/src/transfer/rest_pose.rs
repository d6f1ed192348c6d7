//! The transfer between characters in different rest poses (beyond the paper, which
//! assumes one pose): when the upper arms differ noticeably (a T-pose target for an
//! A-pose source), the target is re-posed to the source's arm pose by linear blend
//! skinning (`skeleton::match_rest_pose`), the layers are transferred onto it, and every
//! result is posed back: each garment point takes the skin weights of its closest point on
//! the re-posed body (`skeleton::garment_skin_weights`) and is unskinned.
//!
//! Notation: S_j the joint matrices that took the target to the source's pose.

use std::ops::ControlFlow;

use super::{layers, Progress, TransferError, TransferOptions, TransferResult};
use crate::character::{Character, Garment};
use crate::skeleton::{garment_skin_weights, match_rest_pose, unskin_points};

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
    Ok(result)
}
