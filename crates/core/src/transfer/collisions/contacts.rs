//! Collisions as contact planes inside the iterations (§5.3, beyond the paper; the paper's
//! pinning is [`super::CollisionMethod::Pin`], the `paper` preset).
//!
//! The paper resolves a colliding vertex by moving its p̂ outside and putting its highest
//! adjacent triangle into F, for good: that triangle leaves the shape term and its vertices are
//! held in place at α strong, so every resolved collision pins a patch of fabric where the
//! optimisation happened to put it, and loose fabric pushed out by a body bulge keeps the
//! creases of each pin. Here a colliding vertex v instead gets a contact: the plane through its
//! resolved point c (the detection's, 2ε outside the skin) with unit normal n along the push
//! (c − p̃), held by w ⟨p̃ − c, n⟩² with w = α strong. The vertex may slide along the skin and
//! every triangle keeps its shape term. The term is quadratic, so E stays a sum of quadratics
//! for fixed T and fixed contacts, and the local/global iteration keeps its guarantee: within
//! one contact set the energy never rises (tested).
//!
//! The contact set is an active set of inequality constraints ⟨p̃ − c, n⟩ ≥ 0:
//! - added top to bottom: per step the colliding vertices within `batch_band_cm` of the
//!   highest (at least `batch_size`, escalated on a stall like the paper's loop), so a bulge
//!   high on the body pushes the fabric below it out before that fabric is held anywhere;
//! - updated: a vertex still colliding with a contact gets the new resolved point and normal,
//!   and its weight doubles (at most 64 w) when it is still inside its own plane by more
//!   than ε, so penetrations the other terms force do not stay;
//! - released: a contact whose vertex lies more than ε/2 beyond its plane pulls it inward
//!   (the multiplier has the wrong sign) and goes.
//!
//! The loop is the active set's (`super::resolve_collisions`, with [`super::detect_by_winding`]):
//! each step runs `iterations_per_step` local/global iterations before detecting again; once
//! nothing collides the optimisation runs on to the tolerance and detection looks again, so
//! the procedure ends with no collision detected (or reports the ones left). Matrix changes
//! between steps touch only the contact vertices' diagonal blocks and are absorbed by the
//! factorisation's low-rank update (`crate::linalg::low_rank`).


use super::super::problem::{refresh_frames, Contact, Problem};
use super::Collision;

/// Largest weight of a contact, as a multiple of α strong.
const MAX_WEIGHT_FACTOR: f64 = 64.0;

/// One step of the contact set for `found` (highest first; the first `batch` may get a new
/// contact): releases the contacts that pull inward, updates those still colliding, adds new
/// ones, lifts their p̂. Returns the contacts added and whether any contact changed.
pub(super) fn apply(problem: &mut Problem, found: &[Collision], batch: usize, margin: f64) -> (usize, bool) {
    let base_weight = problem.weights.alpha_strong.max(1.0);
    let mut changed = release(problem, margin);
    let mut added = 0;
    for (rank, c) in found.iter().enumerate() {
        let x = problem.x[c.vertex];
        let Some(normal) = (c.resolved - x).try_normalize() else { continue };
        match problem.contacts[c.vertex] {
            Some(old) => {
                let weight = if old.clearance(x) < -margin { (old.weight * 2.0).min(MAX_WEIGHT_FACTOR * base_weight) } else { old.weight };
                problem.contacts[c.vertex] = Some(Contact { point: c.resolved, normal, weight });
                changed = true;
            }
            None if rank < batch => {
                problem.contacts[c.vertex] = Some(Contact { point: c.resolved, normal, weight: base_weight });
                problem.contacted[c.vertex] = true;
                added += 1;
                changed = true;
            }
            None => {}
        }
        if let Some(contact) = problem.contacts[c.vertex] {
            lift_target(problem, c.vertex, contact);
        }
    }
    (added, changed)
}

/// Moves v's p̂ out onto the outer side of its contact plane along the normal (when it is
/// behind it), so that the relative-location and fit terms do not pull the vertex back through
/// the skin; p̂ keeps its place along the plane.
fn lift_target(problem: &mut Problem, v: usize, contact: Contact) {
    let behind = -contact.clearance(problem.p_hat[v]);
    if behind > 0.0 {
        problem.p_hat[v] += contact.normal * behind;
        refresh_frames(&mut problem.frames[v], problem.p_hat[v]);
    }
}

/// Releases the contacts that pull their vertex inward (it lies more than ε/2 beyond the
/// plane); whether any went.
fn release(problem: &mut Problem, margin: f64) -> bool {
    let mut any = false;
    for (contact, &x) in problem.contacts.iter_mut().zip(&problem.x) {
        if contact.is_some_and(|c| c.clearance(x) > 0.5 * margin) {
            *contact = None;
            any = true;
        }
    }
    any
}
