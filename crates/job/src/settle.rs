//! A garment that starts partly inside its own source body is first made intersection-free
//! on the source, and the design is taken from that. Clothes libraries hide the body under
//! their clothes and proxy fittings leave skin poking through; transferred as they are, the
//! poke-throughs would be copied as design. The remedy is the transfer of the garment from
//! the source onto the source itself: its minimum is the garment as it is, and its §5.3
//! collision handling moves the inside parts out along the skin while the shape terms keep
//! the rest. A garment with no vertex inside and no edge through the body is not touched,
//! so the identity property holds.

use std::ops::ControlFlow;

use regrade_core::spatial::Bvh;
use regrade_core::transfer::{transfer, TransferOptions};
use regrade_core::Character;

use crate::{JobError, JobGarment};

/// Garment vertices inside the body (winding number) and edges through its surface.
fn intersections(bvh: &Bvh, garment: &JobGarment) -> (usize, usize) {
    regrade_core::metrics::intersections(bvh, &garment.garment.mesh.positions, &garment.garment.mesh.triangles)
}

/// Settles `garment` on the source body (module header) when it intersects it, with a
/// warning naming how much moved; a clean garment is left as it is.
pub(crate) fn settle_on_source(
    garment: &mut JobGarment,
    source: &Character,
    bvh: &Bvh,
    options: &TransferOptions,
    warnings: &mut Vec<String>,
) -> Result<(), JobError> {
    let (inside, edges) = intersections(bvh, garment);
    if inside == 0 && edges == 0 {
        return Ok(());
    }
    let mut settle = options.clone();
    settle.optimise = true;
    let result = transfer(source, source, std::slice::from_ref(&garment.garment), &settle, &mut |_| ControlFlow::Continue(()))?;
    let settled = &result.layers[0].positions;
    let moved: Vec<f32> = garment.garment.mesh.positions.iter().zip(settled).map(|(a, b)| a.distance(*b)).collect();
    let (largest, mean) = (moved.iter().fold(0.0f32, |m, &d| m.max(d)), moved.iter().sum::<f32>() / moved.len().max(1) as f32);
    let count = moved.iter().filter(|&&d| d > 1e-4).count();
    garment.garment.mesh.positions.clone_from(settled);
    let (inside_after, edges_after) = intersections(bvh, garment);
    let left = if inside_after + edges_after == 0 {
        String::new()
    } else {
        format!("; {inside_after} vertices and {edges_after} edges are still inside it")
    };
    warnings.push(format!(
        "garment '{}' started inside the source body ({inside} vertices inside, {edges} edges through it): it was first made intersection-free on the source, {count} vertices moved (up to {:.1} mm, {:.2} mm on average), and the design is taken from that{left}",
        garment.garment.name,
        largest * 1000.0,
        mean * 1000.0,
    ));
    Ok(())
}
