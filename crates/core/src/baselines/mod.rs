//! Baselines the method is compared with (paper §2, §6 "Comparison"), all returning
//! garment positions (metres, the garment's own vertex order) for the same metrics.
//!
//! - [`proportional_scaling_only`]: §4 alone, no optimisation.
//! - [`skinning_transfer`]: each garment vertex bound to its nearest body triangle
//!   (barycentrics + offset in the triangle's frame), as MakeHuman's proxy fitting and the
//!   skinning-type methods [Wang et al. 2005] do.
//! - [`axis_aligned_scaling`]: Cordier et al. 2003 — scale vertically by the height ratio and
//!   horizontally by the hip-girth ratio.

mod axis_scaling;
mod skinning;

pub use axis_scaling::{axis_aligned_scaling, girth_at, hip_girth, longest_section_loop};
pub use skinning::skinning_transfer;

use std::ops::ControlFlow;

use glam::Vec3;

use crate::character::{Character, Garment};
use crate::transfer::{transfer, TransferError, TransferOptions};

/// The proportionally scaled garment of §4.2 (the method's initial state), one per layer.
pub fn proportional_scaling_only(
    source: &Character,
    target: &Character,
    layers: &[Garment],
    options: &TransferOptions,
) -> Result<Vec<Vec<Vec3>>, TransferError> {
    let mut o = options.clone();
    o.optimise = false;
    let r = transfer(source, target, layers, &o, &mut |_| ControlFlow::Continue(()))?;
    Ok(r.layers.into_iter().map(|l| l.positions).collect())
}
