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
//! - added top to bottom: per step the colliding vertices without a contact within
//!   `batch_band_cm` of the highest of them (at least `batch_size`, escalated on a stall like
//!   the paper's loop), so a bulge high on the body pushes the fabric below it out before that
//!   fabric is held anywhere; vertices that already have a contact do not take up the batch, so
//!   a few held where the skin pinches (an armpit) do not stop the front below them
//!   (docs/decisions/0030-the-contact-front-and-settled-collisions.md);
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

/// One step of the contact set for `found` (highest first; the first `batch` of those without
/// a contact get one): releases the contacts that pull inward, updates those still colliding,
/// adds new ones, lifts their p̂. Returns the contacts added and whether any contact changed.
pub(super) fn apply(problem: &mut Problem, found: &[Collision], batch: usize, margin: f64) -> (usize, bool) {
    let base_weight = problem.weights.alpha_strong.max(1.0);
    let mut changed = release(problem, margin);
    let mut added = 0;
    // Rank among the colliding vertices without a contact.
    let mut rank = 0;
    for c in found {
        let x = problem.x[c.vertex];
        let Some(normal) = (c.resolved - x).try_normalize() else { continue };
        match problem.contacts[c.vertex] {
            Some(old) => {
                let weight = if old.clearance(x) < -margin { (old.weight * 2.0).min(MAX_WEIGHT_FACTOR * base_weight) } else { old.weight };
                problem.contacts[c.vertex] = Some(Contact { point: c.resolved, normal, weight });
                changed = true;
            }
            None => {
                if rank < batch {
                    problem.contacts[c.vertex] = Some(Contact { point: c.resolved, normal, weight: base_weight });
                    problem.contacted[c.vertex] = true;
                    added += 1;
                    changed = true;
                }
                rank += 1;
            }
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

#[cfg(test)]
mod tests {
    use glam::DVec3;

    use super::super::super::problem::{Contact, Problem, Weights};
    use super::super::super::shape::ShapeTerm;
    use super::super::super::SolverKind;
    use super::*;
    use crate::transfer::relative_location::Frame;

    /// A 4 × 4 sheet with no relative-location frames: only the contact set matters here.
    fn sheet() -> Problem {
        let (x, triangles) = crate::test_support::grid(3, 3);
        let shape = ShapeTerm::new(&x, &triangles);
        let frames: Vec<Vec<Frame>> = vec![Vec::new(); x.len()];
        let weights = Weights { alpha_loose: 1.0, alpha_strong: 10.0, beta: 1.0, regularisation: 0.0 };
        let n = x.len();
        Problem::new(triangles.clone(), shape, x, frames, vec![false; n], vec![false; triangles.len()], weights, SolverKind::Cholesky, None)
    }

    fn collision(problem: &Problem, vertex: usize, height: f64) -> Collision {
        Collision { vertex, height, resolved: problem.x[vertex] + DVec3::Z * 0.1 }
    }

    /// The batch goes to the highest colliding vertices that have no contact yet: two held
    /// vertices still colliding at the top (a pinch) do not stop the front below them, and
    /// they keep their contacts, updated.
    #[test]
    fn held_vertices_do_not_take_up_the_batch() {
        let mut problem = sheet();
        for v in [0, 1] {
            problem.contacts[v] = Some(Contact { point: problem.x[v] + DVec3::Z * 0.05, normal: DVec3::Z, weight: 10.0 });
            problem.contacted[v] = true;
        }
        let found: Vec<Collision> = [(0, 4.0), (1, 3.5), (2, 3.0), (3, 2.5), (4, 2.0), (5, 1.5)].iter().map(|&(v, h)| collision(&problem, v, h)).collect();
        let (added, changed) = apply(&mut problem, &found, 2, 0.01);
        assert!(changed);
        assert_eq!(added, 2);
        let with_contact: Vec<usize> = (0..problem.x.len()).filter(|&v| problem.contacts[v].is_some()).collect();
        assert_eq!(with_contact, vec![0, 1, 2, 3]);
        // The held ones were updated to the new resolved points.
        assert_eq!(problem.contacts[0].unwrap().point, found[0].resolved);
    }
}
