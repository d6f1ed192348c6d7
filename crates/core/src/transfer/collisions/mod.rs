//! Collision handling (paper §5.3): the top-to-bottom active set, over the detection of
//! [`detection`]. One loop serves both methods: detect, constrain a batch highest first,
//! optimise, until nothing collides. `CollisionMethod::Contact` (the default) detects by winding
//! number and constrains by contact planes ([`contacts`],
//! docs/decisions/0022-contacts-winding-detection-and-loose-target-smoothing.md); the paper's
//! `CollisionMethod::Pin` (the `paper` preset) is described next.
//!
//! Pinning: after each optimisation the `batch_size` (2, for the symmetric pair) highest colliding
//! vertices get their resolved p̂, and the highest triangle adjacent to each joins F (fit and
//! strong relative location); its other vertices are held where the optimisation put them (or
//! just outside the skin if they collide too), not pulled back to their proportional scaling
//! as the paper's literal reading does
//! (docs/decisions/0015-collision-detection-and-resolution-beyond-the-paper.md). Then the
//! optimisation runs again. Constraints are added, never removed, so within one step the
//! energy never rises. The loop stops when nothing collides, after `max_steps`, or when the
//! number of collisions has not reached a new minimum for `stall_steps` steps; before giving
//! up on a stall the batch is multiplied by 4 (`escalate_on_stall`, while smaller than the
//! collision front). The contact method also multiplies it by 4 when the collisions have not
//! fallen by a tenth over the last `stall_steps` steps (`escalate_on_slow_progress`): a front
//! of a thousand colliding vertices, two or eight taken per step, would otherwise take
//! hundreds of steps, and the fabric crumples along the way (the peer's T-rex jacket: 880
//! steps; docs/decisions/0029-escalating-a-slow-collision-front.md).
//!
//! Settled collisions (contact method, `settle_steps`): a vertex found colliding in that many
//! steps after it got its contact is settled, as where the skin pinches or the body intersects
//! itself (an armpit whose arm runs into the torso) and no place 2ε from the skin exists. The
//! body's pokes through garment triangles are looked at once every vertex and edge collision
//! left is settled, and the loop ends (to the last resort, [`project_out`]) once every
//! collision a detection found was settled when it looked, so that detection saw the pokes
//! too (docs/decisions/0030-the-contact-front-and-settled-collisions.md).
//!
//! Step options (the contact method's defaults are 3 cm and 2; the paper's 0 and 0):
//! `iterations_per_step` runs only that many iterations after each step (once
//! nothing collides the optimisation runs on to the tolerance and detection looks again);
//! `batch_band_cm` takes every colliding vertex within that height below the highest one per
//! step (still top to bottom); `batch_fraction` takes a share of all colliding vertices
//! (docs/decisions/0013-collisions-two-at-a-time-fraction-and-band-as-speed-options.md,
//! docs/decisions/0014-collision-step-iterations-as-a-speed-option.md).
//!
//! Margin ε: 0.4 × the garment's own 5 % garment–body distance (its skin-tight offset), within
//! [0.5, 3] mm, so that the tight regions' fit targets do not count as collisions; or
//! `margin_cm` when `auto_margin` is off.

pub mod contacts;
pub mod detection;

use std::ops::ControlFlow;

use glam::DVec3;

pub use detection::{detect, detect_by_winding, highest_adjacent_triangle, test_vertex, Clearance, Collision, CollisionSurface, Pokes};

use super::problem::{optimise, refresh_frames, EnergyTerms, OptimiseStop, Problem};
use super::sheets::{sheets_too_close, SheetPair};
use super::{EnergyRecord, Phase, TransferOptions};

/// How a collision is resolved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CollisionMethod {
    /// The paper's: the vertex's p̂ goes outside and its highest adjacent triangle joins F, for
    /// good (the `paper` preset).
    Pin,
    /// A contact plane inside the iterations ([`contacts`]): the vertex is held on the outer
    /// side of the skin only along the push, sliding freely along it, the shape term kept;
    /// contacts are released when they pull the vertex inward.
    Contact,
}

/// Options of §5.3.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CollisionOptions {
    pub enabled: bool,
    pub method: CollisionMethod,
    /// Constraints added per step (2 in the paper).
    pub batch_size: usize,
    /// Speed option: add max(`batch_size`, ⌈`batch_fraction` × colliding⌉) per step. 0 = off.
    pub batch_fraction: f64,
    /// Speed option: also add every colliding vertex within this many centimetres below
    /// the highest one. 0 = off.
    pub batch_band_cm: f64,
    /// ε in centimetres when `auto_margin` is off.
    pub margin_cm: f64,
    /// ε from the garment itself: 0.4 × its 5 % garment–body distance, within [0.05, 0.3] cm.
    pub auto_margin: bool,
    pub max_steps: usize,
    pub stall_steps: usize,
    /// On a stall, multiply the batch by 4 (while it is smaller than the collision front)
    /// instead of stopping.
    pub escalate_on_stall: bool,
    /// Also multiply it by 4 when the collisions have not fallen by a tenth over the last
    /// `stall_steps` steps (while it is smaller than the collision front).
    pub escalate_on_slow_progress: bool,
    /// Speed option: local/global iterations after each step before detecting again; the
    /// last step's optimisation then runs to the tolerance. 0 = to the tolerance every step.
    pub iterations_per_step: usize,
    /// Contact method: a vertex found colliding in this many steps after it got a contact is
    /// settled (see the module header). 0 = off.
    pub settle_steps: usize,
}

impl Default for CollisionOptions {
    fn default() -> Self {
        Self {
            enabled: true,
            method: CollisionMethod::Contact,
            batch_size: 2,
            batch_fraction: 0.0,
            batch_band_cm: 3.0,
            margin_cm: 0.3,
            auto_margin: true,
            max_steps: 1000,
            stall_steps: 40,
            escalate_on_stall: true,
            escalate_on_slow_progress: true,
            iterations_per_step: 2,
            settle_steps: 40,
        }
    }
}

impl CollisionOptions {
    /// The paper's procedure (§5.3): two at a time, pinned, each step to convergence.
    pub fn paper() -> CollisionOptions {
        CollisionOptions {
            method: CollisionMethod::Pin,
            batch_band_cm: 0.0,
            iterations_per_step: 0,
            escalate_on_slow_progress: false,
            settle_steps: 0,
            ..CollisionOptions::default()
        }
    }

    /// ε for a garment whose vertices are `distances` (cm) from the source body.
    pub fn margin(&self, distances: &[f64]) -> f64 {
        if self.auto_margin {
            (0.4 * super::fit::quantile(distances, 0.05)).clamp(0.05, 0.3)
        } else {
            self.margin_cm
        }
    }
}

/// A layer's progress: phase, iteration, the layer's iterations so far, collision step,
/// positions (internal units), energy and the collisions left.
pub(super) type LayerProgress<'a> = dyn FnMut(Phase, usize, usize, usize, &[DVec3], EnergyTerms, usize) -> ControlFlow<()> + 'a;

/// What the active set did.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct CollisionOutcome {
    pub steps: usize,
    pub resolved: usize,
    /// Colliding vertices at the last detection.
    pub left: usize,
    pub iterations: usize,
    /// Vertices the last resort moved straight out (see [`project_out`]) and the longest
    /// such move (internal units).
    pub projected: usize,
    pub projected_max: f64,
}

/// Where the active set is now: its constraint batch and the stall check.
struct ActiveSet {
    best: usize,
    since_best: usize,
    escalation: usize,
    /// The collisions found at the last progress check, and the steps since it.
    checkpoint: Option<usize>,
    since_checkpoint: usize,
}

impl ActiveSet {
    fn new() -> ActiveSet {
        ActiveSet { best: usize::MAX, since_best: 0, escalation: 1, checkpoint: None, since_checkpoint: 0 }
    }

    /// Whether to go on with `found` collisions, escalating the batch on a stall (and, with
    /// `escalate_on_slow_progress`, when `stall_steps` steps took less than a tenth off).
    fn keep_going(&mut self, found: usize, options: &CollisionOptions) -> bool {
        if options.escalate_on_slow_progress {
            self.since_checkpoint += 1;
            if self.since_checkpoint > options.stall_steps {
                let slow = self.checkpoint.is_some_and(|before| 10 * found > 9 * before);
                if slow && self.below_front(found, options) {
                    self.escalation *= 4;
                }
                self.checkpoint = Some(found);
                self.since_checkpoint = 0;
            }
        }
        if found < self.best {
            self.best = found;
            self.since_best = 0;
            return true;
        }
        self.since_best += 1;
        if self.since_best <= options.stall_steps {
            return true;
        }
        // Stalled: a wide collision front that two at a time does not shrink.
        if options.escalate_on_stall && self.below_front(found, options) {
            self.escalation *= 4;
            self.since_best = 0;
            self.best = found;
            true
        } else {
            false
        }
    }

    /// Whether the escalated batch is still smaller than a front of `found`.
    fn below_front(&self, found: usize, options: &CollisionOptions) -> bool {
        options.batch_size.max(1) * self.escalation < found
    }

    /// How many of `found` (highest first) to constrain in this step.
    fn batch(&self, found: &[Collision], options: &CollisionOptions) -> usize {
        let band = match options.batch_band_cm {
            band if band > 0.0 => found.iter().take_while(|c| c.height >= found[0].height - band).count(),
            _ => 0,
        };
        (options.batch_size.max(1) * self.escalation).max((options.batch_fraction * found.len() as f64).ceil() as usize).max(band)
    }
}

/// Constrains one collision: its p̂ goes outside, and its highest adjacent triangle joins F
/// with its other vertices held where they are (or just outside, if they collide too).
fn constrain(problem: &mut Problem, c: &Collision, found: &[Collision], vertex_triangles: &[Vec<u32>], up: DVec3) {
    problem.p_hat[c.vertex] = c.resolved;
    refresh_frames(&mut problem.frames[c.vertex], c.resolved);
    let Some(t) = highest_adjacent_triangle(c.vertex, vertex_triangles, &problem.triangles, &problem.x, &problem.tight, up) else {
        return;
    };
    let tight_v = problem.tight_vertices();
    for &v in &problem.triangles[t].clone() {
        let v = v as usize;
        if v != c.vertex && !tight_v[v] {
            let ph = found.iter().find(|o| o.vertex == v).map(|o| o.resolved).unwrap_or(problem.x[v]);
            problem.p_hat[v] = ph;
            refresh_frames(&mut problem.frames[v], ph);
        }
    }
    problem.tight[t] = true;
}

/// Rounds of [`project_out`].
const PROJECTION_ROUNDS: usize = 16;

/// The last resort when the contact loop stops with collisions left (a stall, the step
/// limit, or only settled collisions left): each colliding vertex is moved straight to its
/// resolved point (outside the skin, or the inner layer, by 2ε) and detection runs again, for at most [`PROJECTION_ROUNDS`]
/// rounds; the optimisation does not run again, so nothing pulls the vertices back in. The
/// second half of the rounds uses ε/10, for gaps narrower than 2ε between two body parts,
/// where a push of 2ε off one lands in the other. Every vertex is tested (no clearance
/// skips). Sets `out`'s collisions left (at ε/10), vertices moved and longest move.
fn project_out(problem: &mut Problem, bone_points: &[DVec3], edges: &[[u32; 2]], surface: &CollisionSurface<'_>, margin: f64, up: DVec3, out: &mut CollisionOutcome) {
    let narrow = 0.1 * margin;
    let start = problem.x.clone();
    out.left = 0;
    for round in 0..=PROJECTION_ROUNDS {
        let margin = if round < PROJECTION_ROUNDS / 2 { margin } else { narrow };
        let found = detect_by_winding(&problem.x, bone_points, edges, surface, margin, up, None, None);
        if found.is_empty() || round == PROJECTION_ROUNDS {
            out.left = found.len();
            break;
        }
        for c in &found {
            problem.x[c.vertex] = c.resolved;
        }
    }
    for (a, b) in problem.x.iter().zip(&start) {
        if a != b {
            out.projected += 1;
            out.projected_max = out.projected_max.max(a.distance(*b));
        }
    }
}

/// The §5.3 loop on an optimised `problem`: detect, constrain a batch, optimise, until nothing
/// collides (or a limit). `history` gets every iteration's energy.
#[allow(clippy::too_many_arguments)]
pub(super) fn resolve_collisions(
    problem: &mut Problem,
    surface: &CollisionSurface<'_>,
    vertex_triangles: &[Vec<u32>],
    margin: f64,
    up: DVec3,
    options: &TransferOptions,
    sheets: &[SheetPair],
    history: &mut Vec<EnergyRecord>,
    report: &mut LayerProgress<'_>,
) -> Result<CollisionOutcome, OptimiseStop> {
    let o = &options.collisions;
    let mut out = CollisionOutcome::default();
    let mut active = ActiveSet::new();
    let edges = crate::mesh::unique_edges(&problem.triangles);
    // The body's edges, for the garment triangles it pokes through (contact method).
    let body_edges = surface.body.map(|b| crate::mesh::unique_edges(&b.triangles)).unwrap_or_default();
    let cap = match o.iterations_per_step {
        0 => usize::MAX,
        c => c,
    };
    // Whether the last optimisation ran to its tolerance (see `iterations_per_step`).
    let mut converged = true;
    let mut clearance = Clearance::new(problem.x.len());
    // Per vertex, the steps it was found colliding after it got a contact.
    let mut held_steps = vec![0usize; problem.x.len()];
    // Whether a vertex's collision is settled (`settle_steps`).
    let mut settled = vec![false; problem.x.len()];
    loop {
        let bone_points: Vec<DVec3> = problem
            .frames
            .iter()
            .map(|f| f.iter().max_by(|a, b| a.weight.total_cmp(&b.weight)).map(|f| f.bone_point).unwrap_or(DVec3::ZERO))
            .collect();
        let found = match o.method {
            CollisionMethod::Pin => detect(&problem.x, &bone_points, &edges, surface, margin, up),
            CollisionMethod::Contact => {
                // Contact vertices move with their planes: always tested.
                for (v, contact) in problem.contacts.iter().enumerate() {
                    if contact.is_some() {
                        clearance.forget(v);
                    }
                }
                let pokes = Some(Pokes { triangles: &problem.triangles, body_edges: &body_edges, settled: &settled });
                let mut found = detect_by_winding(&problem.x, &bone_points, &edges, surface, margin, up, Some(&mut clearance), pokes);
                // Nothing found with skips: look at every vertex before trusting it, once the
                // optimisation has converged (an unconverged one runs on first, below, and
                // detection looks again after it).
                let last_look = converged || out.steps >= o.max_steps;
                if found.is_empty() && clearance.skipped > 0 && last_look {
                    clearance.forget_all();
                    found = detect_by_winding(&problem.x, &bone_points, &edges, surface, margin, up, Some(&mut clearance), pokes);
                }
                // An outer ply come too close to the inner one behind it (`sheets`).
                let plies = sheets_too_close(&problem.x, &problem.triangles, sheets);
                if !plies.is_empty() {
                    let mut colliding = vec![false; problem.x.len()];
                    found.iter().for_each(|c| colliding[c.vertex] = true);
                    found.extend(plies.into_iter().filter(|&(v, _)| !colliding[v]).map(|(vertex, resolved)| Collision { vertex, height: problem.x[vertex].dot(up), resolved }));
                    found.sort_by(|a, b| b.height.total_cmp(&a.height).then(a.vertex.cmp(&b.vertex)));
                }
                found
            }
        };
        // Settled as the detection saw them (so the pokes were looked at).
        let all_settled = !found.is_empty() && found.iter().all(|c| settled[c.vertex]);
        if o.method == CollisionMethod::Contact && o.settle_steps > 0 {
            for c in &found {
                if problem.contacted[c.vertex] {
                    held_steps[c.vertex] += 1;
                    settled[c.vertex] = held_steps[c.vertex] >= o.settle_steps;
                }
            }
        }
        out.left = found.len();
        let (steps, left) = (out.steps, out.left);
        let energy = problem.energy();
        if report(Phase::Collisions, 0, history.len(), steps, &problem.x, energy, left).is_break() {
            return Err(OptimiseStop::Cancelled);
        }
        if found.is_empty() && !converged && steps < o.max_steps {
            // The last step's optimisation was cut short: finish it (its iterations numbered on
            // from the step's), then look again.
            let first = history.iter().rev().take_while(|r| r.collision_step == steps).count();
            let mut cb = |it: usize, total: usize, e: EnergyTerms, x: &[DVec3]| report(Phase::Collisions, it, total, steps, x, e, left);
            out.iterations += optimise(problem, options, usize::MAX, steps, first, history, &mut cb)?.0;
            converged = true;
            continue;
        }
        if found.is_empty() || all_settled || steps >= o.max_steps || !active.keep_going(found.len(), o) {
            if !found.is_empty() && o.method == CollisionMethod::Contact {
                project_out(problem, &bone_points, &edges, surface, margin, up, &mut out);
                let energy = problem.energy();
                if report(Phase::Collisions, 0, history.len(), steps, &problem.x, energy, out.left).is_break() {
                    return Err(OptimiseStop::Cancelled);
                }
            }
            break;
        }
        match o.method {
            CollisionMethod::Pin => {
                let batch = active.batch(&found, o);
                for c in found.iter().take(batch) {
                    constrain(problem, c, &found, vertex_triangles, up);
                    out.resolved += 1;
                }
                problem.invalidate();
            }
            CollisionMethod::Contact => {
                // The front is the colliding vertices without a contact yet (see `contacts`).
                let fresh: Vec<Collision> = found.iter().filter(|c| problem.contacts[c.vertex].is_none()).copied().collect();
                let batch = if fresh.is_empty() { 0 } else { active.batch(&fresh, o) };
                let (added, changed) = contacts::apply(problem, &found, batch, margin);
                out.resolved += added;
                if changed {
                    problem.invalidate();
                }
            }
        }
        out.steps += 1;
        let steps = out.steps;
        let mut cb = |it: usize, total: usize, e: EnergyTerms, x: &[DVec3]| report(Phase::Collisions, it, total, steps, x, e, left);
        let (done, finished) = optimise(problem, options, cap, steps, 0, history, &mut cb)?;
        out.iterations += done;
        converged = finished;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The batch of a step for a front of `found` collisions (band off, so it is the
    /// escalated batch size).
    fn batch_for(active: &ActiveSet, found: usize, options: &CollisionOptions) -> usize {
        let front: Vec<Collision> = (0..found).map(|v| Collision { vertex: v, height: -(v as f64), resolved: DVec3::ZERO }).collect();
        active.batch(&front, options)
    }

    /// A front that shrinks by less than a tenth per `stall_steps` steps gets a batch four
    /// times larger at each check (up to the front); one that shrinks faster keeps its batch;
    /// the paper's procedure never escalates on slow progress.
    #[test]
    fn a_slowly_shrinking_collision_front_gets_larger_batches() {
        let options = CollisionOptions { batch_band_cm: 0.0, ..CollisionOptions::default() };
        let run = |options: &CollisionOptions, shrink: f64, steps: usize| {
            let mut active = ActiveSet::new();
            let mut found = 2000.0;
            for _ in 0..steps {
                assert!(active.keep_going(found as usize, options));
                found *= 1.0 - shrink;
            }
            batch_for(&active, found as usize, options)
        };
        // 0.1 % per step: 4 % per 40 steps.
        assert_eq!(run(&options, 0.001, 40), 2);
        assert_eq!(run(&options, 0.001, 83), 8);
        assert_eq!(run(&options, 0.001, 124), 32);
        // 1 % per step: a third per 40 steps.
        assert_eq!(run(&options, 0.01, 124), 2);
        let paper = CollisionOptions { batch_band_cm: 0.0, ..CollisionOptions::paper() };
        assert_eq!(run(&paper, 0.001, 124), 2);
    }
}
