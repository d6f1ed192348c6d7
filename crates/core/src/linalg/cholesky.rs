//! The solver object of a [`SystemPattern`]: the symbolic analysis (AMD ordering,
//! supernodes) once per pattern, the numeric factorisation P A Pᵀ = L Lᵀ (faer's supernodal
//! sparse Cholesky) again only when the matrix changes beyond what a low-rank update absorbs
//! (`low_rank.rs`), and each solve one forward and one backward substitution. With
//! [`SolverKind::ConjugateGradient`] it runs Jacobi-preconditioned CG from the warm start
//! instead (the paper's solver, `cg.rs`)
//! (docs/decisions/0010-sparse-cholesky-global-step-cg-as-option.md).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::cholesky::supernodal::{SupernodalLltRef, SymbolicSupernodalCholesky};
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{MatMut, Par, Side};

use super::low_rank::{automatic_update_dofs, LowRankUpdate};
use super::{conjugate_gradient, SolveFailure, SolverKind, SystemPattern};

/// A reusable solver for one pattern: keeps the symbolic analysis and the current numeric
/// factorisation (or the CG preconditioner), and a low-rank update of that factorisation.
pub struct SpdSolver {
    pub kind: SolverKind,
    pub(super) symbolic_matrix: SymbolicSparseColMat<usize>,
    /// The symbolic analysis (AMD ordering, supernodes), once per pattern.
    pub(super) symbolic_llt: Option<SymbolicCholesky<usize>>,
    /// The numeric factor L of P A₀ Pᵀ = L Lᵀ (supernodal values), once factorised.
    pub(super) l_values: Option<Vec<f64>>,
    pub(super) values: Vec<f64>,
    pub(super) inverse_diagonal: Vec<f64>,
    /// Values of A₀, the factorised matrix (Cholesky only).
    pub(super) factored_values: Vec<f64>,
    /// Largest s of the low-rank update; 0 = refactorise on every change.
    pub(super) max_update_dofs: usize,
    pub(super) update: Option<LowRankUpdate>,
    /// Number of numeric factorisations done (for reports and tests).
    pub factorisations: usize,
    /// Matrix changes absorbed by a low-rank update instead of a factorisation.
    pub low_rank_updates: usize,
    /// CG iterations in the last solve.
    pub last_cg_iterations: usize,
}

impl SpdSolver {
    pub fn new(pattern: &SystemPattern, kind: SolverKind) -> SpdSolver {
        SpdSolver {
            kind,
            symbolic_matrix: pattern.symbolic(),
            symbolic_llt: None,
            l_values: None,
            values: Vec::new(),
            inverse_diagonal: Vec::new(),
            factored_values: Vec::new(),
            max_update_dofs: automatic_update_dofs(pattern.dofs()),
            update: None,
            factorisations: 0,
            low_rank_updates: 0,
            last_cg_iterations: 0,
        }
    }

    /// Sets the cap of the low-rank update (0 = refactorise on every change).
    pub fn with_max_update_dofs(mut self, dofs: usize) -> SpdSolver {
        self.max_update_dofs = dofs;
        self
    }

    /// Sets the matrix values (after a constraint change): a low-rank update of the current
    /// factorisation when the change is small enough, else a refactorisation.
    pub fn set_matrix(&mut self, pattern: &SystemPattern, values: Vec<f64>) -> Result<(), SolveFailure> {
        self.inverse_diagonal = pattern
            .diagonal(&values)
            .into_iter()
            .map(|d| if d > 0.0 { 1.0 / d } else { 1.0 })
            .collect();
        if pattern.diagonal(&values).iter().any(|&d| !(d > 0.0) || !d.is_finite()) {
            return Err(SolveFailure::NotPositiveDefinite);
        }
        self.values = values;
        if self.kind == SolverKind::Cholesky {
            if self.try_low_rank_update(pattern) {
                self.low_rank_updates += 1;
                return Ok(());
            }
            self.factorise()?;
        }
        Ok(())
    }

    pub(super) fn factorise(&mut self) -> Result<(), SolveFailure> {
        if self.symbolic_llt.is_none() {
            // Supernodal always: the low-rank update's sparse forward solves walk its supernodes.
            let params = CholeskySymbolicParams { supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL, ..Default::default() };
            let s = factorize_symbolic_cholesky(self.symbolic_matrix.as_ref(), Side::Upper, SymmetricOrdering::Amd, params)
                .map_err(|e| SolveFailure::Factorisation(format!("{e:?}")))?;
            self.symbolic_llt = Some(s);
        }
        let symbolic = self.symbolic_llt.as_ref().expect("set above");
        let mut values = self.l_values.take().unwrap_or_default();
        values.resize(symbolic.len_val(), 0.0);
        let mut mem = MemBuffer::new(symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()));
        let mat = SparseColMatRef::new(self.symbolic_matrix.as_ref(), &self.values);
        symbolic
            .factorize_numeric_llt(&mut values, mat, Side::Upper, Default::default(), Par::Seq, MemStack::new(&mut mem), Default::default())
            .map_err(|_| SolveFailure::NotPositiveDefinite)?;
        self.l_values = Some(values);
        self.factored_values.clone_from(&self.values);
        self.update = None;
        self.factorisations += 1;
        Ok(())
    }

    /// The factor's supernodal structure, its values and the permutation (fwd, inv).
    pub(super) fn factor(&self) -> Option<(&SymbolicSupernodalCholesky<usize>, &[f64], &[usize], &[usize])> {
        let symbolic = self.symbolic_llt.as_ref()?;
        let values = self.l_values.as_deref()?;
        let SymbolicCholeskyRaw::Supernodal(supernodal) = symbolic.raw() else { return None };
        let (fwd, inv) = symbolic.perm()?.arrays();
        Some((supernodal, values, fwd, inv))
    }


    /// Solves A x = b; `x` holds the warm start on entry (used by CG) and the solution on exit.
    pub fn solve(&mut self, pattern: &SystemPattern, b: &[f64], x: &mut [f64]) -> Result<(), SolveFailure> {
        match self.kind {
            SolverKind::Cholesky => {
                self.cholesky_solve(b, x)?;
                if self.update.is_some() && !self.residual_is_small(pattern, b, x) {
                    // The update lost accuracy: start again from a fresh factorisation.
                    self.factorise()?;
                    self.cholesky_solve(b, x)?;
                }
                if x.iter().any(|v| !v.is_finite()) {
                    return Err(SolveFailure::NotPositiveDefinite);
                }
                Ok(())
            }
            SolverKind::ConjugateGradient { relative_tolerance, max_iterations } => {
                self.last_cg_iterations =
                    conjugate_gradient(pattern, &self.values, &self.inverse_diagonal, b, x, relative_tolerance, max_iterations);
                Ok(())
            }
        }
    }

    /// x = (A₀ + ΔA)⁻¹ b through the factorisation and the Woodbury update:
    /// w = L⁻¹ P b, z_S = Vᵀ w, (I + G C) y = z_S, x = Pᵀ L⁻ᵀ (w − V C y).
    fn cholesky_solve(&self, b: &[f64], x: &mut [f64]) -> Result<(), SolveFailure> {
        let (supernodal, values, fwd, inv) = self.factor().ok_or(SolveFailure::NotPositiveDefinite)?;
        let n = x.len();
        let mut w: Vec<f64> = fwd.iter().map(|&d| b[d]).collect();
        let factor = SupernodalLltRef::new(supernodal, values);
        let mut mem = MemBuffer::new(supernodal.solve_in_place_scratch::<f64>(1, Par::Seq));
        factor.l_solve_with_conj(faer::Conj::No, MatMut::from_column_major_slice_mut(&mut w, n, 1), Par::Seq, MemStack::new(&mut mem));
        if let Some(LowRankUpdate { v, c, capacitance: Some(lu), .. }) = &self.update {
            let s = v.len();
            let mut y: Vec<f64> = v.iter().map(|col| col.dot(&w)).collect();
            lu.solve_in_place(MatMut::from_column_major_slice_mut(&mut y, s, 1));
            for (j, col) in v.iter().enumerate() {
                let cy: f64 = (0..s).map(|l| c[j * s + l] * y[l]).sum();
                if cy != 0.0 {
                    col.add_to(-cy, &mut w);
                }
            }
        }
        factor.l_transpose_solve_with_conj(faer::Conj::No, MatMut::from_column_major_slice_mut(&mut w, n, 1), Par::Seq, MemStack::new(&mut mem));
        for (xd, &i) in x.iter_mut().zip(inv) {
            *xd = w[i];
        }
        Ok(())
    }

    /// ‖A x − b‖ ≤ 1e-9 ‖b‖.
    fn residual_is_small(&self, pattern: &SystemPattern, b: &[f64], x: &[f64]) -> bool {
        let mut ax = vec![0.0; b.len()];
        pattern.multiply(&self.values, x, &mut ax);
        let r: f64 = ax.iter().zip(b).map(|(a, b)| (a - b) * (a - b)).sum();
        let bb: f64 = b.iter().map(|v| v * v).sum();
        r <= 1e-18 * bb
    }
}
