//! One layer's optimisation problem (paper §5.1–§5.2, Eq. 4): the state shared by the
//! local/global iteration and the collision loop.
//!
//! E = E_shape (loose triangles) + E_rl + E_fit + ε Σ_p ‖p̃ − p̂‖², minimised by alternating
//! the local step (shape.rs, every T_t) and the global step (solver.rs, all positions). Both
//! steps are exact minimisers of E over their variables, so E never increases within a fixed
//! constraint set (tested). Iteration stops when the relative decrease of E falls below
//! `relative_tolerance` (1e-3) or after `max_iterations` (100).
//!
//! Notation: `p_hat` ≙ p̂ (targets of E_rl/E_fit), `x` ≙ p̃, `frames[v]` ≙ the (d_b, d_q, d_t)
//! of each reference of v, `tight[t]` ≙ t ∈ F, `targets[t]` ≙ T_t Π_t.

use glam::{DMat3, DVec3};

use super::fit::fit_form;
use super::hem::{free_vertical_form, HemTerm};
use super::relative_location::{form_energy, relative_location_form, Frame};
use super::shape::ShapeTerm;
use super::solver::{flatten, unflatten, GlobalSolver, SolveFailure, SolverKind, SystemPattern};

/// Energy terms, internal units (cm², dimensionless shape).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergyTerms {
    pub shape: f64,
    pub relative_location: f64,
    pub fit: f64,
    /// shape + relative_location + fit + the regulariser.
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

pub struct Problem {
    pub triangles: Vec<[u32; 3]>,
    pub shape: ShapeTerm,
    pub p_hat: Vec<DVec3>,
    pub frames: Vec<Vec<Frame>>,
    /// Vertices on a boundary or seam: α strong regardless of tightness.
    pub feature_vertex: Vec<bool>,
    pub tight: Vec<bool>,
    /// Vertices constrained individually by a collision (fit + strong α) without their
    /// triangles leaving the shape term.
    pub pinned: Vec<bool>,
    pub weights: Weights,
    /// The optional level-hem term (hem.rs); empty when disabled.
    pub hem: HemTerm,
    pub x: Vec<DVec3>,
    pub targets: Vec<DMat3>,
    pattern: SystemPattern,
    solver: GlobalSolver,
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
        let mut solver = GlobalSolver::new(&pattern, solver);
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
            pinned: vec![false; n],
            weights,
            hem: HemTerm::default(),
            targets,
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
        let mut tight_v = self.tight_vertices();
        for (t, &p) in tight_v.iter_mut().zip(&self.pinned) {
            *t |= p;
        }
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
            self.pattern.add_diagonal_block(&mut values, v, &(rl + fit + reg));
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
        }
        // The hem profile term (when enabled) is reported with the relative location.
        e.relative_location += self.hem.energy(&self.x);
        e.total = e.shape + e.relative_location + e.fit + reg;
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
