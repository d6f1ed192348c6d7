//! One layer's optimisation problem (paper §5.1–§5.2, Eq. 4): the state shared by the
//! local/global iteration and the collision loop.
//!
//! E = E_shape (loose triangles) + E_rl + E_fit + ε Σ_p ‖p̃ − p̂‖², minimised by alternating
//! the local step (`shape`, every T_t) and the global step (`crate::linalg`, all positions). Both
//! steps are exact minimisers of E over their variables, so E never increases within a fixed
//! constraint set (tested). Iteration stops when the relative decrease of E falls below
//! `relative_tolerance` (1e-3) or after `max_iterations` (100).
//!
//! Notation: `p_hat` ≙ p̂ (targets of E_rl/E_fit), `x` ≙ p̃, `frames[v]` ≙ the (d_b, d_q, d_t)
//! of each reference of v, `tight[t]` ≙ t ∈ F, `targets[t]` ≙ T_t Π_t.

use std::ops::ControlFlow;

use glam::{DMat3, DVec3};

use super::fit::fit_form;
use super::hem::{free_vertical_form, HemTerm};
use super::relative_location::{form_energy, relative_location_form, Frame};
use super::shape::ShapeTerm;
use crate::linalg::{flatten, unflatten, SolveFailure, SolverKind, SpdSolver, SystemPattern};
use super::{EnergyRecord, TransferError, TransferOptions};
use crate::mesh::TopologyInfo;

/// Energy terms, internal units (cm², dimensionless shape).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergyTerms {
    pub shape: f64,
    pub relative_location: f64,
    pub fit: f64,
    /// The contact term of the collision handling (`collisions::contacts`).
    pub contact: f64,
    /// shape + relative_location + fit + contact + the regulariser.
    pub total: f64,
}

/// Weights of Eq. 2–3 and the regulariser.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weights {
    pub alpha_loose: f64,
    pub alpha_strong: f64,
    pub beta: f64,
    pub regularisation: f64,
}

/// A vertex held on the outer side of a plane through `point` with unit `normal`, by the
/// quadratic w ⟨p̃ − point, normal⟩² (one-sided through the active set that adds and
/// releases it, `collisions::contacts`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    pub point: DVec3,
    pub normal: DVec3,
    pub weight: f64,
}

impl Contact {
    /// w n nᵀ.
    fn form(&self) -> DMat3 {
        let n = self.normal * self.weight.sqrt();
        DMat3::from_cols(n * n.x, n * n.y, n * n.z)
    }

    /// ⟨p̃ − point, normal⟩: how far `x` is on the outer side of the plane.
    pub fn clearance(&self, x: DVec3) -> f64 {
        (x - self.point).dot(self.normal)
    }
}

/// The optimisation state of one layer: the terms of E, the positions p̃ and the T_t.
pub struct Problem {
    pub triangles: Vec<[u32; 3]>,
    pub shape: ShapeTerm,
    pub p_hat: Vec<DVec3>,
    pub frames: Vec<Vec<Frame>>,
    /// Vertices on a boundary or seam: α strong regardless of tightness.
    pub feature_vertex: Vec<bool>,
    pub tight: Vec<bool>,
    pub weights: Weights,
    /// The optional level-hem term (hem.rs); empty when disabled.
    pub hem: HemTerm,
    pub x: Vec<DVec3>,
    pub targets: Vec<DMat3>,
    /// Contact planes of the collision handling, per vertex: w ⟨p̃ − c, n⟩².
    pub contacts: Vec<Option<Contact>>,
    /// Vertices that have held a contact.
    pub contacted: Vec<bool>,
    pattern: SystemPattern,
    solver: SpdSolver,
    /// Per-vertex quadratic forms Q_v (rl + fit), cached with the matrix.
    forms: Vec<(DMat3, DMat3)>,
    matrix_dirty: bool,
}

impl Problem {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        triangles: Vec<[u32; 3]>,
        shape: ShapeTerm,
        p_hat: Vec<DVec3>,
        frames: Vec<Vec<Frame>>,
        feature_vertex: Vec<bool>,
        tight: Vec<bool>,
        weights: Weights,
        solver: SolverKind,
        low_rank_max_dofs: Option<usize>,
    ) -> Problem {
        let n = p_hat.len();
        let pattern = SystemPattern::new(n, &triangles);
        let mut solver = SpdSolver::new(&pattern, solver);
        if let Some(dofs) = low_rank_max_dofs {
            solver = solver.with_max_update_dofs(dofs);
        }
        let targets = vec![DMat3::ZERO; triangles.len()];
        Problem {
            triangles,
            shape,
            x: p_hat.clone(),
            p_hat,
            frames,
            feature_vertex,
            tight,
            weights,
            hem: HemTerm::default(),
            targets,
            contacts: vec![None; n],
            contacted: vec![false; n],
            pattern,
            solver,
            forms: Vec::new(),
            matrix_dirty: true,
        }
    }

    /// Marks A as changed (tight set, p̂ or frames changed).
    pub fn invalidate(&mut self) {
        self.matrix_dirty = true;
    }

    pub fn factorisations(&self) -> usize {
        self.solver.factorisations
    }

    /// Matrix changes absorbed by a low-rank update instead of a factorisation.
    pub fn low_rank_updates(&self) -> usize {
        self.solver.low_rank_updates
    }

    /// Vertices of tight triangles.
    pub fn tight_vertices(&self) -> Vec<bool> {
        super::fit::tight_vertices(self.p_hat.len(), &self.triangles, &self.tight)
    }

    fn vertex_forms(&self) -> Vec<(DMat3, DMat3)> {
        let tight_v = self.tight_vertices();
        (0..self.p_hat.len())
            .map(|v| {
                let alpha = if self.feature_vertex[v] || tight_v[v] { self.weights.alpha_strong } else { self.weights.alpha_loose };
                let free = self.hem.free_vertical.get(v).copied().unwrap_or(false) && !tight_v[v];
                let rl = if free {
                    free_vertical_form(&self.frames[v], self.hem.up, self.weights.alpha_loose, self.weights.alpha_strong)
                } else {
                    relative_location_form(&self.frames[v], alpha)
                };
                let fit = if tight_v[v] { fit_form(&self.frames[v], self.weights.beta) } else { DMat3::ZERO };
                (rl, fit)
            })
            .collect()
    }

    fn loose(&self, t: usize) -> bool {
        !self.tight[t] && !self.shape.degenerate[t]
    }

    fn assemble(&mut self) -> Result<(), SolveFailure> {
        self.forms = self.vertex_forms();
        let mut values = vec![0.0; self.pattern.nonzeros()];
        for t in 0..self.triangles.len() {
            if !self.loose(t) {
                continue;
            }
            let tri = self.triangles[t];
            let g = self.shape.gradients[t];
            for e in 0..3 {
                let (a, b) = (e, (e + 1) % 3);
                self.pattern.add_off_diagonal(&mut values, t, e, tri[a], tri[b], g[a].dot(g[b]));
            }
            for k in 0..3 {
                self.pattern.add_diagonal_block(&mut values, tri[k] as usize, &(DMat3::IDENTITY * g[k].dot(g[k])));
            }
        }
        let hem_block = self.hem.block();
        for &(i, j, _) in &self.hem.pairs {
            self.pattern.add_diagonal_block(&mut values, i as usize, &hem_block);
            self.pattern.add_diagonal_block(&mut values, j as usize, &hem_block);
            self.pattern.add_off_diagonal_block(&mut values, i, j, &(-hem_block));
        }
        let reg = DMat3::IDENTITY * self.weights.regularisation;
        for v in 0..self.p_hat.len() {
            let (rl, fit) = self.forms[v];
            let contact = self.contacts[v].map(|c| c.form()).unwrap_or(DMat3::ZERO);
            self.pattern.add_diagonal_block(&mut values, v, &(rl + fit + reg + contact));
        }
        self.solver.set_matrix(&self.pattern, values)?;
        self.matrix_dirty = false;
        Ok(())
    }

    /// Local step: every T_t from the current positions.
    pub fn local_step(&mut self) {
        for t in 0..self.triangles.len() {
            self.targets[t] = if self.loose(t) { self.shape.local_step(t, self.triangles[t], &self.x) } else { DMat3::ZERO };
        }
    }

    /// Global step: positions minimising E for the current T_t.
    pub fn global_step(&mut self) -> Result<(), SolveFailure> {
        if self.matrix_dirty {
            self.assemble()?;
        }
        let n = self.p_hat.len();
        let mut b = vec![DVec3::ZERO; n];
        for t in 0..self.triangles.len() {
            if !self.loose(t) {
                continue;
            }
            let tri = self.triangles[t];
            let g = self.shape.gradients[t];
            let m = self.targets[t];
            for k in 0..3 {
                b[tri[k] as usize] += m * g[k];
            }
        }
        for v in 0..n {
            let (rl, fit) = self.forms[v];
            b[v] += (rl + fit) * self.p_hat[v] + self.weights.regularisation * self.p_hat[v];
            if let Some(c) = self.contacts[v] {
                b[v] += c.normal * (c.weight * c.normal.dot(c.point));
            }
        }
        for &(i, j, c) in &self.hem.pairs {
            let g = self.hem.up * (self.hem.weight * c);
            b[i as usize] += g;
            b[j as usize] -= g;
        }
        let b = flatten(&b);
        let mut x = flatten(&self.x);
        self.solver.solve(&self.pattern, &b, &mut x)?;
        unflatten(&x, &mut self.x);
        Ok(())
    }

    /// E at the current positions and T_t.
    pub fn energy(&mut self) -> EnergyTerms {
        if self.forms.len() != self.p_hat.len() || self.matrix_dirty {
            self.forms = self.vertex_forms();
        }
        let mut e = EnergyTerms::default();
        for t in 0..self.triangles.len() {
            if self.loose(t) {
                e.shape += self.shape.triangle_energy(t, self.triangles[t], &self.x, &self.targets[t]);
            }
        }
        let mut reg = 0.0;
        for v in 0..self.p_hat.len() {
            let d = self.x[v] - self.p_hat[v];
            let (rl, fit) = &self.forms[v];
            e.relative_location += form_energy(rl, d);
            e.fit += form_energy(fit, d);
            reg += self.weights.regularisation * d.length_squared();
            if let Some(c) = self.contacts[v] {
                e.contact += c.weight * c.clearance(self.x[v]).powi(2);
            }
        }
        // The hem profile term (when enabled) is reported with the relative location.
        e.relative_location += self.hem.energy(&self.x);
        e.total = e.shape + e.relative_location + e.fit + e.contact + reg;
        e
    }

    /// One local + global iteration; returns the energy after it.
    pub fn iterate(&mut self) -> Result<EnergyTerms, SolveFailure> {
        self.local_step();
        self.global_step()?;
        Ok(self.energy())
    }
}

/// Recomputes the frames of vertex v from its p̂ (after p̂ moved).
pub fn refresh_frames(frames: &mut [Frame], p_hat: DVec3) {
    for f in frames.iter_mut() {
        *f = Frame::new(p_hat, f.bone_point, f.d_b, f.weight);
    }
}

/// Why an optimisation stopped early.
pub(super) enum OptimiseStop {
    Cancelled,
    Solver,
}

impl OptimiseStop {
    pub(super) fn into_error(self, layer: usize) -> TransferError {
        match self {
            OptimiseStop::Cancelled => TransferError::Cancelled,
            OptimiseStop::Solver => TransferError::Solver { layer },
        }
    }
}

/// Local/global iterations until the relative energy decrease is below the tolerance, at
/// most `cap` (and `max_iterations`), numbered from `first`; the iterations done and whether
/// the tolerance was met. `report` gets the iteration's number, the layer's iterations so far
/// (`history`'s length: monotone over all its optimisations), the energy and positions.
pub(super) fn optimise(
    problem: &mut Problem,
    options: &TransferOptions,
    cap: usize,
    collision_step: usize,
    first: usize,
    history: &mut Vec<EnergyRecord>,
    report: &mut dyn FnMut(usize, usize, EnergyTerms, &[DVec3]) -> ControlFlow<()>,
) -> Result<(usize, bool), OptimiseStop> {
    let mut previous = f64::INFINITY;
    let mut done = 0;
    let limit = options.max_iterations.max(1);
    for it in 0..limit.min(cap.max(1)) {
        let e = problem.iterate().map_err(|_| OptimiseStop::Solver)?;
        history.push(EnergyRecord { collision_step, iteration: first + it, energy: e });
        done = it + 1;
        if report(first + it, history.len(), e, &problem.x).is_break() {
            return Err(OptimiseStop::Cancelled);
        }
        let decrease = previous - e.total;
        if e.total <= 1e-18 || (previous.is_finite() && decrease <= options.relative_tolerance * previous.abs()) {
            return Ok((done, true));
        }
        previous = e.total;
    }
    Ok((done, done >= limit))
}

/// What a layer's §5.1–5.2 problem is made of.
pub(super) struct LayerProblem<'a> {
    pub source: &'a [DVec3],
    pub triangles: &'a [[u32; 3]],
    pub shape: ShapeTerm,
    /// p̂ of §4.2 and its frames.
    pub p_hat: &'a [DVec3],
    pub frames: Vec<Vec<Frame>>,
    pub feature_vertex: &'a [bool],
    pub tight: &'a [bool],
    pub distances: &'a [f64],
    pub topology: &'a TopologyInfo,
    /// Seam edges (welded vertices), for the fair feature curves.
    pub seam_edges: &'a [[u32; 2]],
    pub up: DVec3,
}

impl Problem {
    /// The problem of a layer: the relative-location targets are p̂, with the tight regions'
    /// smoothed (beyond the paper, `fit::smooth_tight_targets`; only when optimising) and the
    /// level-hem term when enabled.
    pub(super) fn for_layer(layer: LayerProblem<'_>, options: &TransferOptions) -> Problem {
        let LayerProblem { source, triangles, shape, p_hat, mut frames, feature_vertex, tight, distances, topology, seam_edges, up } = layer;
        let weights = Weights { alpha_loose: options.alpha_loose, alpha_strong: options.alpha_strong, beta: options.beta, regularisation: options.regularisation };
        let mut targets = p_hat.to_vec();
        if options.optimise {
            let tight_v = super::fit::tight_vertices(p_hat.len(), triangles, tight);
            for v in super::fit::smooth_tight_targets(&mut targets, source, &tight_v, feature_vertex, &topology.edges, options.tight_target_smoothing_cm) {
                refresh_frames(&mut frames[v], targets[v]);
            }
            let (factor, radius) = (
                options.loose_target_smoothing,
                options.loose_target_smoothing_max_cm,
            );
            let along: Vec<DVec3> = frames
                .iter()
                .map(|f| {
                    f.iter()
                        .map(|f| f.d_b * f.weight)
                        .sum::<DVec3>()
                        .normalize_or_zero()
                })
                .collect();
            for v in super::fit::smooth_loose_targets(
                &mut targets,
                source,
                &tight_v,
                distances,
                &topology.boundary_loops,
                &along,
                &topology.edges,
                factor,
                radius,
            ) {
                refresh_frames(&mut frames[v], targets[v]);
            }
            let curves: Vec<[u32; 2]> = topology.edges.iter().filter(|(_, count)| *count == 1).map(|(e, _)| *e).chain(seam_edges.iter().copied()).collect();
            let outward: Vec<DVec3> = frames.iter().map(|f| f.iter().map(|f| f.d_q * f.weight).sum::<DVec3>().normalize_or_zero()).collect();
            for v in super::fit::smooth_feature_curves(&mut targets, source, &curves, &topology.edges, &tight_v, &outward, options.feature_curve_smoothing_cm) {
                refresh_frames(&mut frames[v], targets[v]);
            }
        }
        let mut problem =
            Problem::new(triangles.to_vec(), shape, targets, frames, feature_vertex.to_vec(), tight.to_vec(), weights, options.solver, options.low_rank_max_dofs);
        let tight_vertex = problem.tight_vertices();
        problem.hem = HemTerm::new(&topology.boundary_loops, source, distances, &tight_vertex, up, &options.hem);
        problem
    }
}
