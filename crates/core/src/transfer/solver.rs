//! The global step of §5.1: with the T_t fixed, E = E_shape + E_rl + E_fit (+ a tiny
//! regulariser) is quadratic in the positions, minimised by one sparse SPD system A x = b of
//! size 3n (unknowns interleaved x₀ y₀ z₀ x₁ …).
//!
//! A = K ⊗ I₃ + blockdiag(Q_v) + ε I, with K the shape term's per-coordinate matrix over the
//! loose triangles (shape.rs) and Q_v the vertex's relative-location and fit forms. Off the
//! diagonal only the (3i+k, 3j+k) entries are non-zero, so the pattern stores those and the
//! full upper 3×3 diagonal blocks. The pattern depends only on the mesh: the symbolic
//! analysis (AMD ordering, elimination tree) is done once per layer, the numeric
//! factorisation again only when the tight set or a collision constraint changes A, and each
//! iteration is a back-substitution ([`SolverKind::Cholesky`], faer's sparse LLᵀ). The
//! paper's solver, conjugate gradients warm-started from the previous positions with a Jacobi
//! preconditioner, is [`SolverKind::ConjugateGradient`]; each CG iteration lowers the
//! quadratic from its warm start, so the energy still never rises.
//!
//! Low-rank updates (collision phase, §5.3). A collision step changes A only on the few
//! vertices of the new constraints (their relative-location/fit forms, and the triangles that
//! leave the shape term), yet a refactorisation costs 10–15 back-substitutions on the dress.
//! So after the first factorisation P A₀ Pᵀ = L Lᵀ the solver keeps it and treats the
//! accumulated change ΔA = A − A₀, supported on the dof set S (|S| = s), by the Woodbury
//! identity. With V = L⁻¹ P E_S, G = Vᵀ V = E_Sᵀ A₀⁻¹ E_S and C = ΔA_SS, A x = b becomes
//!
//!   w = L⁻¹ P b,   (I + G C) y = Vᵀ w,   x = Pᵀ L⁻ᵀ (w − V C y),
//!
//! exact in exact arithmetic for any symmetric ΔA (up- and downdates alike) while A stays
//! non-singular: one forward and one backward substitution per solve, as without an update.
//! A new column of V is a forward solve of a unit vector, which is non-zero only on the
//! supernodes along the elimination-tree path of its dof (`sparse_forward`); so the factor is
//! forced supernodal. It refactorises when s would exceed the cap, when the s × s capacitance
//! system is badly conditioned, or when the residual of a solve is not small; so results
//! agree with a fresh factorisation to the solve's rounding.
//!
//! Measured (dress → man, 107 collision steps, 10 factorisations, 98 updates; two runs each,
//! alternating): the transfer 8.1 → 5.6 s against W = A₀⁻¹ E_S by multi-column solves (about
//! 1 450 new columns at 1.75 ms each, and an n × s correction per solve), with the same
//! iterations and the same normal deviation to 4 decimals; the mean over the 77 shipped
//! layer-pairs is unchanged (4.896°).
//!
//! ε = `regularisation` (1e-6 in cm⁻² units) only removes the null space of a garment whose
//! relative-location frames happen to leave a common direction free; it is zero on the exact
//! identity transfer.
//!
//! Notation: `neighbours_below[j]` = vertices i < j sharing a triangle with j; `values` = the
//! upper triangle of A in compressed sparse columns.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::cholesky::supernodal::{SupernodalLltRef, SymbolicSupernodalCholesky};
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Accum, MatMut, MatRef, Par, Side};
use glam::{DMat3, DVec3};

/// Which linear solver the global step uses.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum SolverKind {
    /// Sparse Cholesky (LLᵀ): symbolic once, numeric per constraint change, solve per iteration.
    #[default]
    Cholesky,
    /// Jacobi-preconditioned conjugate gradients, warm-started.
    ConjugateGradient { relative_tolerance: f64, max_iterations: usize },
}

impl SolverKind {
    /// CG with the tolerances used in the tests (relative residual 1e-8, 2000 iterations).
    pub fn conjugate_gradient() -> SolverKind {
        SolverKind::ConjugateGradient { relative_tolerance: 1e-8, max_iterations: 2000 }
    }
}


/// Why a solve failed.
#[derive(Clone, Debug, PartialEq)]
pub enum SolveFailure {
    NotPositiveDefinite,
    Factorisation(String),
}

/// Sparsity pattern of A and its assembly offsets.
pub struct SystemPattern {
    pub vertex_count: usize,
    neighbours_below: Vec<Vec<u32>>,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    /// For each triangle edge (0-1, 1-2, 2-0): index of the smaller vertex in the larger
    /// vertex's `neighbours_below`.
    edge_slots: Vec<[u32; 3]>,
    /// Rows stored per off-diagonal neighbour and column: 3 (full blocks) or 1.
    block: usize,
}

impl SystemPattern {
    pub fn new(vertex_count: usize, triangles: &[[u32; 3]]) -> SystemPattern {
        Self::with_blocks(vertex_count, triangles, true)
    }

    /// `full_blocks`: store the off-diagonal 3×3 blocks in full (explicit zeros off their
    /// diagonal). The three unknowns of a vertex then have identical columns, which the
    /// supernodal factorisation exploits (measured faster, see the timing test).
    pub fn with_blocks(vertex_count: usize, triangles: &[[u32; 3]], full_blocks: bool) -> SystemPattern {
        let mut neighbours_below: Vec<Vec<u32>> = vec![Vec::new(); vertex_count];
        for t in triangles {
            for e in 0..3 {
                let (a, b) = (t[e], t[(e + 1) % 3]);
                let (i, j) = (a.min(b), a.max(b));
                if i != j {
                    neighbours_below[j as usize].push(i);
                }
            }
        }
        for list in &mut neighbours_below {
            list.sort_unstable();
            list.dedup();
        }
        let mut col_ptr = Vec::with_capacity(3 * vertex_count + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for j in 0..vertex_count {
            for b in 0..3 {
                for &i in &neighbours_below[j] {
                    if full_blocks {
                        for a in 0..3 {
                            row_idx.push(3 * i as usize + a);
                        }
                    } else {
                        row_idx.push(3 * i as usize + b);
                    }
                }
                for a in 0..=b {
                    row_idx.push(3 * j + a);
                }
                col_ptr.push(row_idx.len());
            }
        }
        let edge_slots = triangles
            .iter()
            .map(|t| {
                let mut slots = [0u32; 3];
                for e in 0..3 {
                    let (a, b) = (t[e], t[(e + 1) % 3]);
                    let (i, j) = (a.min(b), a.max(b));
                    slots[e] = neighbours_below[j as usize].binary_search(&i).unwrap_or(0) as u32;
                }
                slots
            })
            .collect();
        SystemPattern { vertex_count, neighbours_below, col_ptr, row_idx, edge_slots, block: if full_blocks { 3 } else { 1 } }
    }

    pub fn dofs(&self) -> usize {
        3 * self.vertex_count
    }

    pub fn nonzeros(&self) -> usize {
        self.row_idx.len()
    }

    #[inline]
    fn diagonal_offset(&self, j: usize, a: usize, b: usize) -> usize {
        self.col_ptr[3 * j + b] + self.block * self.neighbours_below[j].len() + a
    }

    /// Adds (weight · I₃) coupling between vertices i ≠ j (both orders implied).
    #[inline]
    pub fn add_off_diagonal(&self, values: &mut [f64], t: usize, edge: usize, i: u32, j: u32, weight: f64) {
        let (lo, hi) = (i.min(j) as usize, i.max(j) as usize);
        let slot = self.edge_slots[t][edge] as usize;
        for k in 0..3 {
            let offset = self.col_ptr[3 * hi + k] + self.block * slot + if self.block == 3 { k } else { 0 };
            values[offset] += weight;
            debug_assert_eq!(self.row_idx[offset], 3 * lo + k);
        }
    }

    /// Adds a general 3×3 coupling block M between mesh neighbours i ≠ j (energy-wise the
    /// pair (i, j) gets M and (j, i) gets Mᵀ). Needs full blocks; ignored for non-neighbours.
    pub fn add_off_diagonal_block(&self, values: &mut [f64], i: u32, j: u32, m: &DMat3) {
        if self.block != 3 || i == j {
            return;
        }
        let (lo, hi, m) = if i < j { (i as usize, j as usize, *m) } else { (j as usize, i as usize, m.transpose()) };
        let Ok(slot) = self.neighbours_below[hi].binary_search(&(lo as u32)) else { return };
        for b in 0..3 {
            for a in 0..3 {
                values[self.col_ptr[3 * hi + b] + 3 * slot + a] += m.col(b)[a];
            }
        }
    }

    /// Adds a symmetric 3×3 block on vertex j's diagonal.
    #[inline]
    pub fn add_diagonal_block(&self, values: &mut [f64], j: usize, m: &DMat3) {
        for b in 0..3 {
            for a in 0..=b {
                values[self.diagonal_offset(j, a, b)] += m.col(b)[a];
            }
        }
    }

    /// y = A x for the symmetric matrix stored as its upper triangle.
    pub fn multiply(&self, values: &[f64], x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for c in 0..self.dofs() {
            let xc = x[c];
            let mut acc = 0.0;
            for k in self.col_ptr[c]..self.col_ptr[c + 1] {
                let r = self.row_idx[k];
                let v = values[k];
                y[r] += v * xc;
                if r != c {
                    acc += v * x[r];
                }
            }
            y[c] += acc;
        }
    }

    /// Diagonal of A.
    pub fn diagonal(&self, values: &[f64]) -> Vec<f64> {
        (0..self.dofs()).map(|c| values[self.col_ptr[c + 1] - 1]).collect()
    }

    fn symbolic(&self) -> SymbolicSparseColMat<usize> {
        SymbolicSparseColMat::new_checked(self.dofs(), self.dofs(), self.col_ptr.clone(), None, self.row_idx.clone())
    }
}

/// A reusable solver for one pattern: keeps the symbolic analysis and the current numeric
/// factorisation (or the CG preconditioner), and a low-rank update of that factorisation.
pub struct GlobalSolver {
    pub kind: SolverKind,
    symbolic_matrix: SymbolicSparseColMat<usize>,
    /// The symbolic analysis (AMD ordering, supernodes), once per pattern.
    symbolic_llt: Option<SymbolicCholesky<usize>>,
    /// The numeric factor L of P A₀ Pᵀ = L Lᵀ (supernodal values), once factorised.
    l_values: Option<Vec<f64>>,
    values: Vec<f64>,
    inverse_diagonal: Vec<f64>,
    /// Values of A₀, the factorised matrix (Cholesky only).
    factored_values: Vec<f64>,
    /// Largest s of the low-rank update; 0 = refactorise on every change.
    max_update_dofs: usize,
    update: Option<LowRankUpdate>,
    /// Number of numeric factorisations done (for reports and tests).
    pub factorisations: usize,
    /// Matrix changes absorbed by a low-rank update instead of a factorisation.
    pub low_rank_updates: usize,
    /// CG iterations in the last solve.
    pub last_cg_iterations: usize,
}

/// The Woodbury correction of A₀⁻¹ for ΔA on the dofs `dofs` (see the module header).
struct LowRankUpdate {
    dofs: Vec<usize>,
    /// `slot[d]` = index of dof d in `dofs`, or `u32::MAX`.
    slot: Vec<u32>,
    /// V = L⁻¹ P E_S, column by column (sparse: the supernodes on the path of each dof).
    v: Vec<SparseColumn>,
    /// G = Vᵀ V = E_Sᵀ A₀⁻¹ E_S, s × s column-major.
    g: Vec<f64>,
    /// C = ΔA_SS, s × s column-major (symmetric).
    c: Vec<f64>,
    /// LU of I + G C.
    capacitance: Option<faer::linalg::solvers::PartialPivLu<f64>>,
}

/// Automatic cap of s: 4·10⁶ / n, at most 240 dofs. The s × s capacitance system is
/// factorised again on every update (s³) and costs s² per solve: on the dress onto the man
/// (27 648 dofs, cap 144) caps of 96–240 take 5.5–5.7 s, 480 takes 9.3 s and 960 31 s.
pub fn automatic_update_dofs(dofs: usize) -> usize {
    (4_000_000 / dofs.max(1)).min(240)
}

impl GlobalSolver {
    pub fn new(pattern: &SystemPattern, kind: SolverKind) -> GlobalSolver {
        GlobalSolver {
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
    pub fn with_max_update_dofs(mut self, dofs: usize) -> GlobalSolver {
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

    fn factorise(&mut self) -> Result<(), SolveFailure> {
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
    fn factor(&self) -> Option<(&SymbolicSupernodalCholesky<usize>, &[f64], &[usize], &[usize])> {
        let symbolic = self.symbolic_llt.as_ref()?;
        let values = self.l_values.as_deref()?;
        let SymbolicCholeskyRaw::Supernodal(supernodal) = symbolic.raw() else { return None };
        let (fwd, inv) = symbolic.perm()?.arrays();
        Some((supernodal, values, fwd, inv))
    }

    /// Absorbs `values − factored_values` into the Woodbury update; false when it does not
    /// fit (no factorisation yet, too many dofs, or an ill-conditioned capacitance system).
    fn try_low_rank_update(&mut self, pattern: &SystemPattern) -> bool {
        if self.l_values.is_none() || self.max_update_dofs == 0 || self.factored_values.len() != self.values.len() {
            return false;
        }
        let n = pattern.dofs();
        let mut update = self.update.take().unwrap_or_else(|| LowRankUpdate {
            dofs: Vec::new(),
            slot: vec![u32::MAX; n],
            v: Vec::new(),
            g: Vec::new(),
            c: Vec::new(),
            capacitance: None,
        });
        // The dofs touched by ΔA, in column order (deterministic).
        let old = update.dofs.len();
        for c in 0..n {
            for k in pattern.col_ptr[c]..pattern.col_ptr[c + 1] {
                if self.values[k] != self.factored_values[k] {
                    for d in [c, pattern.row_idx[k]] {
                        if update.slot[d] == u32::MAX {
                            update.slot[d] = update.dofs.len() as u32;
                            update.dofs.push(d);
                        }
                    }
                }
            }
            if update.dofs.len() > self.max_update_dofs {
                return false;
            }
        }
        let s = update.dofs.len();
        let Some((supernodal, values, _, inv)) = self.factor() else { return false };
        // New columns of V (L⁻¹ P e_d, sparse forward solves) and the new rows of G = VᵀV.
        if s > old {
            let mut dense = vec![0.0; n];
            for &d in &update.dofs[old..] {
                update.v.push(sparse_forward(supernodal, values, inv[d], &mut dense));
            }
            let mut g = vec![0.0; s * s];
            for j in 0..old {
                g[j * s..j * s + old].copy_from_slice(&update.g[j * old..(j + 1) * old]);
            }
            for j in old..s {
                update.v[j].scatter(&mut dense);
                for i in 0..=j {
                    let gij = update.v[i].dot(&dense);
                    g[j * s + i] = gij;
                    g[i * s + j] = gij;
                }
                update.v[j].clear(&mut dense);
            }
            update.g = g;
        }
        // C = ΔA_SS (the stored upper triangle, mirrored).
        update.c = vec![0.0; s * s];
        for (j, &c) in update.dofs.iter().enumerate() {
            for k in pattern.col_ptr[c]..pattern.col_ptr[c + 1] {
                let delta = self.values[k] - self.factored_values[k];
                if delta != 0.0 {
                    let i = update.slot[pattern.row_idx[k]] as usize;
                    update.c[j * s + i] = delta;
                    update.c[i * s + j] = delta;
                }
            }
        }
        // M = I + G C.
        let m = faer::Mat::<f64>::from_fn(s, s, |i, j| {
            let gc: f64 = (0..s).map(|l| update.g[l * s + i] * update.c[j * s + l]).sum();
            if i == j { 1.0 + gc } else { gc }
        });
        let lu = m.partial_piv_lu();
        // Reject a nearly singular capacitance matrix (A near singular, or cancellation):
        // compare the smallest and largest pivots of U.
        let u = lu.U();
        let pivots: Vec<f64> = (0..s).map(|i| u[(i, i)].abs()).collect();
        let (lo, hi) = pivots.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        if s > 0 && !(lo > 1e-10 * hi) {
            return false;
        }
        update.capacitance = (s > 0).then_some(lu);
        self.update = Some(update);
        true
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

/// A column of V = L⁻¹ P E_S: nonzero only on the supernodes along the elimination-tree
/// path of its dof, stored as those row ranges and their values.
struct SparseColumn {
    ranges: Vec<(usize, usize)>,
    values: Vec<f64>,
}

impl SparseColumn {
    fn dot(&self, dense: &[f64]) -> f64 {
        let mut k = 0;
        let mut sum = 0.0;
        for &(a, b) in &self.ranges {
            for (v, d) in self.values[k..k + b - a].iter().zip(&dense[a..b]) {
                sum += v * d;
            }
            k += b - a;
        }
        sum
    }

    fn add_to(&self, scale: f64, dense: &mut [f64]) {
        let mut k = 0;
        for &(a, b) in &self.ranges {
            for (d, v) in dense[a..b].iter_mut().zip(&self.values[k..k + b - a]) {
                *d += scale * v;
            }
            k += b - a;
        }
    }

    fn scatter(&self, dense: &mut [f64]) {
        let mut k = 0;
        for &(a, b) in &self.ranges {
            dense[a..b].copy_from_slice(&self.values[k..k + b - a]);
            k += b - a;
        }
    }

    fn clear(&self, dense: &mut [f64]) {
        for &(a, b) in &self.ranges {
            dense[a..b].fill(0.0);
        }
    }
}

/// L⁻¹ e_p by a forward solve that visits only the supernodes on the path from p's
/// supernode to the root: the solution is zero elsewhere (its row structure is that path).
/// `dense` is zero on entry and on exit.
fn sparse_forward(symbolic: &SymbolicSupernodalCholesky<usize>, values: &[f64], p: usize, dense: &mut [f64]) -> SparseColumn {
    let factor = SupernodalLltRef::new(symbolic, values);
    let begin = symbolic.supernode_begin();
    let mut node = begin.partition_point(|&b| b <= p) - 1;
    let mut column = SparseColumn { ranges: Vec::new(), values: Vec::new() };
    let mut tmp = Vec::new();
    dense[p] = 1.0;
    loop {
        let sn = factor.supernode(node);
        let start = sn.start();
        let size = sn.val().ncols();
        let (top, bottom): (MatRef<'_, f64>, MatRef<'_, f64>) = sn.val().split_at_row(size);
        let x = MatMut::from_column_major_slice_mut(&mut dense[start..start + size], size, 1);
        faer::linalg::triangular_solve::solve_lower_triangular_in_place(top, x, Par::Seq);
        let pattern = sn.pattern();
        tmp.clear();
        tmp.resize(pattern.len(), 0.0);
        faer::linalg::matmul::matmul(
            MatMut::from_column_major_slice_mut(&mut tmp, pattern.len(), 1),
            Accum::Replace,
            bottom,
            MatRef::from_column_major_slice(&dense[start..start + size], size, 1),
            1.0,
            Par::Seq,
        );
        for (&i, t) in pattern.iter().zip(&tmp) {
            dense[i] -= t;
        }
        column.ranges.push((start, start + size));
        column.values.extend_from_slice(&dense[start..start + size]);
        dense[start..start + size].fill(0.0);
        let Some(&next) = pattern.first() else { break };
        node = begin.partition_point(|&b| b <= next) - 1;
    }
    column
}

/// Preconditioned CG from the warm start in `x`. Returns the iteration count.
pub fn conjugate_gradient(
    pattern: &SystemPattern,
    values: &[f64],
    inverse_diagonal: &[f64],
    b: &[f64],
    x: &mut [f64],
    relative_tolerance: f64,
    max_iterations: usize,
) -> usize {
    let n = b.len();
    let mut r = vec![0.0; n];
    pattern.multiply(values, x, &mut r);
    for i in 0..n {
        r[i] = b[i] - r[i];
    }
    let b_norm = b.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-300);
    let mut z: Vec<f64> = r.iter().zip(inverse_diagonal).map(|(r, d)| r * d).collect();
    let mut p = z.clone();
    let mut rz: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
    let mut ap = vec![0.0; n];
    for it in 0..max_iterations {
        let r_norm = r.iter().map(|v| v * v).sum::<f64>().sqrt();
        if r_norm <= relative_tolerance * b_norm {
            return it;
        }
        pattern.multiply(values, &p, &mut ap);
        let pap: f64 = p.iter().zip(&ap).map(|(a, b)| a * b).sum();
        if !(pap > 0.0) {
            return it;
        }
        let alpha = rz / pap;
        for i in 0..n {
            x[i] += alpha * p[i];
            r[i] -= alpha * ap[i];
        }
        for i in 0..n {
            z[i] = r[i] * inverse_diagonal[i];
        }
        let rz_new: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
        let beta = rz_new / rz;
        rz = rz_new;
        for i in 0..n {
            p[i] = z[i] + beta * p[i];
        }
    }
    max_iterations
}

/// Flattens positions into the interleaved unknown vector.
pub fn flatten(x: &[DVec3]) -> Vec<f64> {
    x.iter().flat_map(|p| [p.x, p.y, p.z]).collect()
}

/// Inverse of [`flatten`].
pub fn unflatten(v: &[f64], out: &mut [DVec3]) {
    for (i, p) in out.iter_mut().enumerate() {
        *p = DVec3::new(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small random SPD system on a triangle strip: Cholesky and CG agree with A x = b.
    #[test]
    fn cholesky_and_cg_solve_the_same_system() {
        let n = 30;
        let triangles: Vec<[u32; 3]> = (0..n as u32 - 2).map(|i| [i, i + 1, i + 2]).collect();
        let pattern = SystemPattern::new(n, &triangles);
        let mut values = vec![0.0; pattern.nonzeros()];
        for (t, tri) in triangles.iter().enumerate() {
            for e in 0..3 {
                let (i, j) = (tri[e], tri[(e + 1) % 3]);
                pattern.add_off_diagonal(&mut values, t, e, i, j, -1.0);
                let d = DMat3::IDENTITY;
                pattern.add_diagonal_block(&mut values, i as usize, &d);
                pattern.add_diagonal_block(&mut values, j as usize, &d);
            }
        }
        for j in 0..n {
            let m = DMat3::from_cols(DVec3::new(0.5, 0.1, 0.0), DVec3::new(0.1, 0.3, 0.05), DVec3::new(0.0, 0.05, 0.2));
            pattern.add_diagonal_block(&mut values, j, &m);
        }
        let b: Vec<f64> = (0..3 * n).map(|i| ((i * 37 % 11) as f64) - 5.0).collect();
        let mut chol = GlobalSolver::new(&pattern, SolverKind::Cholesky);
        chol.set_matrix(&pattern, values.clone()).unwrap();
        let mut x1 = vec![0.0; 3 * n];
        chol.solve(&pattern, &b, &mut x1).unwrap();
        let mut ax = vec![0.0; 3 * n];
        pattern.multiply(&values, &x1, &mut ax);
        let res: f64 = ax.iter().zip(&b).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
        assert!(res < 1e-9, "residual {res}");
        let mut cg = GlobalSolver::new(&pattern, SolverKind::ConjugateGradient { relative_tolerance: 1e-12, max_iterations: 1000 });
        cg.set_matrix(&pattern, values).unwrap();
        let mut x2 = vec![0.0; 3 * n];
        cg.solve(&pattern, &b, &mut x2).unwrap();
        let diff: f64 = x1.iter().zip(&x2).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(diff < 1e-8, "diff {diff}");
    }
}

#[cfg(test)]
mod low_rank_tests {
    use super::*;

    /// A strip of triangles with shape-like couplings and per-vertex forms; `tight` triangles
    /// leave the coupling and `boost` vertices get a stiffer diagonal block (as a collision
    /// step does).
    fn strip(n: usize, tight: &[usize], boost: &[usize]) -> (SystemPattern, Vec<f64>) {
        let triangles: Vec<[u32; 3]> = (0..n as u32 - 2).map(|i| [i, i + 1, i + 2]).collect();
        system(n, &triangles, tight, boost)
    }

    /// A shape-term-like system on `triangles` (the `tight` ones left out) with anisotropic
    /// diagonal blocks, stiff on the `boost` vertices.
    fn system(n: usize, triangles: &[[u32; 3]], tight: &[usize], boost: &[usize]) -> (SystemPattern, Vec<f64>) {
        let pattern = SystemPattern::new(n, triangles);
        let mut values = vec![0.0; pattern.nonzeros()];
        for (t, tri) in triangles.iter().enumerate() {
            if tight.contains(&t) {
                continue;
            }
            for e in 0..3 {
                let (i, j) = (tri[e], tri[(e + 1) % 3]);
                pattern.add_off_diagonal(&mut values, t, e, i, j, -1.0);
                pattern.add_diagonal_block(&mut values, i as usize, &DMat3::IDENTITY);
                pattern.add_diagonal_block(&mut values, j as usize, &DMat3::IDENTITY);
            }
        }
        for j in 0..n {
            let k = if boost.contains(&j) { 1000.0 } else { 0.5 };
            let m = DMat3::from_cols(DVec3::new(k, 0.1, 0.0), DVec3::new(0.1, 0.3, 0.05), DVec3::new(0.0, 0.05, 0.2 + 0.01 * j as f64));
            pattern.add_diagonal_block(&mut values, j, &m);
        }
        (pattern, values)
    }

    fn fresh_solve(pattern: &SystemPattern, values: &[f64], b: &[f64]) -> Vec<f64> {
        let mut s = GlobalSolver::new(pattern, SolverKind::Cholesky).with_max_update_dofs(0);
        s.set_matrix(pattern, values.to_vec()).unwrap();
        let mut x = vec![0.0; b.len()];
        s.solve(pattern, b, &mut x).unwrap();
        x
    }

    /// A column of V from the path of supernodes equals the full forward substitution of the
    /// unit vector, and is zero off that path (a grid, so that supernodes branch).
    #[test]
    fn sparse_forward_solve_matches_the_full_one() {
        let side = 12u32;
        let id = |i: u32, j: u32| i * side + j;
        let mut triangles = Vec::new();
        for i in 0..side - 1 {
            for j in 0..side - 1 {
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        let n = (side * side) as usize;
        let (pattern, values) = system(n, &triangles, &[], &[]);
        let mut solver = GlobalSolver::new(&pattern, SolverKind::Cholesky);
        solver.set_matrix(&pattern, values).unwrap();
        let (supernodal, l, _, _) = solver.factor().expect("a supernodal factor");
        assert!(supernodal.n_supernodes() > 10, "{} supernodes", supernodal.n_supernodes());
        let dofs = 3 * n;
        let factor = SupernodalLltRef::new(supernodal, l);
        let mut dense = vec![0.0; dofs];
        let mut shortest = dofs;
        for p in (0..dofs).step_by(7) {
            let column = sparse_forward(supernodal, l, p, &mut dense);
            assert!(dense.iter().all(|&v| v == 0.0), "scratch left dirty");
            let mut full = vec![0.0; dofs];
            full[p] = 1.0;
            let mut mem = MemBuffer::new(supernodal.solve_in_place_scratch::<f64>(1, Par::Seq));
            factor.l_solve_with_conj(faer::Conj::No, MatMut::from_column_major_slice_mut(&mut full, dofs, 1), Par::Seq, MemStack::new(&mut mem));
            column.scatter(&mut dense);
            let diff = dense.iter().zip(&full).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(diff < 1e-13, "dof {p}: differs by {diff}");
            shortest = shortest.min(column.values.len());
            column.clear(&mut dense);
        }
        assert!(shortest < dofs / 2, "the paths should be short: {shortest} of {dofs}");
    }

    /// Constraint changes absorbed by the Woodbury update give the solution of a fresh
    /// factorisation (to rounding) without refactorising, up- and downdates alike.
    #[test]
    fn low_rank_update_matches_a_fresh_factorisation() {
        let n = 60;
        let b: Vec<f64> = (0..3 * n).map(|i| ((i * 37 % 11) as f64) - 5.0).collect();
        let (pattern, v0) = strip(n, &[], &[]);
        let mut solver = GlobalSolver::new(&pattern, SolverKind::Cholesky);
        solver.set_matrix(&pattern, v0).unwrap();
        let steps: [(&[usize], &[usize]); 3] = [(&[10], &[11]), (&[10, 30], &[11, 31, 12]), (&[10, 30, 31], &[11, 31, 12, 40])];
        for (tight, boost) in steps {
            let (_, values) = strip(n, tight, boost);
            solver.set_matrix(&pattern, values.clone()).unwrap();
            let mut x = vec![0.0; 3 * n];
            solver.solve(&pattern, &b, &mut x).unwrap();
            let reference = fresh_solve(&pattern, &values, &b);
            let scale = reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let diff = x.iter().zip(&reference).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(diff <= 1e-10 * scale, "low-rank solve differs by {diff} (scale {scale})");
        }
        assert_eq!(solver.factorisations, 1, "every change fitted the update");
        assert_eq!(solver.low_rank_updates, 3);
    }

    /// Past the dof cap the solver refactorises (and the update starts again from there).
    #[test]
    fn refactorises_when_the_change_outgrows_the_cap() {
        let n = 60;
        let (pattern, v0) = strip(n, &[], &[]);
        let mut solver = GlobalSolver::new(&pattern, SolverKind::Cholesky).with_max_update_dofs(12);
        solver.set_matrix(&pattern, v0).unwrap();
        let (_, small) = strip(n, &[], &[5]);
        solver.set_matrix(&pattern, small).unwrap();
        assert_eq!((solver.factorisations, solver.low_rank_updates), (1, 1));
        let (_, large) = strip(n, &[5, 20, 40], &[5, 21, 41]);
        solver.set_matrix(&pattern, large.clone()).unwrap();
        assert_eq!((solver.factorisations, solver.low_rank_updates), (2, 1));
        let b = vec![1.0; 3 * n];
        let mut x = vec![0.0; 3 * n];
        solver.solve(&pattern, &b, &mut x).unwrap();
        let reference = fresh_solve(&pattern, &large, &b);
        assert!(x.iter().zip(&reference).all(|(a, b)| (a - b).abs() < 1e-12 * b.abs().max(1.0)));
    }
}

#[cfg(test)]
mod timing {
    use super::*;
    use crate::test_support::{a_line_skirt, BodyParams};

    #[test]
    #[ignore = "timing: prints factorisation and solve times for an 8k-triangle skirt"]
    fn factorisation_and_solve_times() {
        let g = a_line_skirt(&BodyParams::default(), 96, 96, 0.005, 1.5, 0.30);
        let w = crate::mesh::weld(&g.mesh, None, 1e-6);
        let n = w.mesh.vertex_count();
        for full in [false, true] {
        let pattern = SystemPattern::with_blocks(n, &w.mesh.triangles, full);
        let mut values = vec![0.0; pattern.nonzeros()];
        for (t, tri) in w.mesh.triangles.iter().enumerate() {
            for e in 0..3 {
                pattern.add_off_diagonal(&mut values, t, e, tri[e], tri[(e + 1) % 3], -1.0);
                pattern.add_diagonal_block(&mut values, tri[e] as usize, &(DMat3::IDENTITY * 2.0));
            }
        }
        for j in 0..n {
            pattern.add_diagonal_block(&mut values, j, &(DMat3::IDENTITY * 0.5));
        }
        let b = vec![1.0; 3 * n];
        let now = std::time::Instant::now;
        let t0 = now();
        let mut s = GlobalSolver::new(&pattern, SolverKind::Cholesky);
        s.set_matrix(&pattern, values.clone()).unwrap();
        let t1 = now();
        s.set_matrix(&pattern, values.clone()).unwrap();
        let t2 = now();
        let mut x = vec![0.0; 3 * n];
        for _ in 0..10 {
            s.solve(&pattern, &b, &mut x).unwrap();
        }
        let t3 = now();
        for k in [6usize, 18, 48] {
            let mut cols = vec![0.0; 3 * n * k];
            for j in 0..k {
                cols[j * 3 * n + 7 * j] = 1.0;
            }
            let t = now();
            for j in 0..k {
                let (b, mut x) = (cols[j * 3 * n..(j + 1) * 3 * n].to_vec(), vec![0.0; 3 * n]);
                s.cholesky_solve(&b, &mut x).unwrap();
                cols[j * 3 * n..(j + 1) * 3 * n].copy_from_slice(&x);
            }
            eprintln!("  solve with {k} columns: {:?}", now() - t);
        }
        eprintln!(
            "full blocks {full}: n={n} dofs={} nnz(A upper)={}: symbolic+numeric {:?}, numeric {:?}, solve {:?}",
            3 * n,
            pattern.nonzeros(),
            t1 - t0,
            t2 - t1,
            (t3 - t2) / 10
        );
        // Simplicial against supernodal, same AMD ordering.
        use faer::dyn_stack::{MemBuffer, MemStack};
        use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, CholeskySymbolicParams, SymmetricOrdering};
        use faer::sparse::linalg::SupernodalThreshold;
        let symbolic_matrix = pattern.symbolic();
        for (label, th) in [("auto", SupernodalThreshold::AUTO), ("simplicial", SupernodalThreshold::FORCE_SIMPLICIAL), ("supernodal", SupernodalThreshold::FORCE_SUPERNODAL)] {
            let params = CholeskySymbolicParams { supernodal_flop_ratio_threshold: th, ..Default::default() };
            let sym = factorize_symbolic_cholesky(symbolic_matrix.as_ref(), Side::Upper, SymmetricOrdering::Amd, params).unwrap();
            let mut lv = vec![0.0f64; sym.len_val()];
            let mut mem = MemBuffer::new(sym.factorize_numeric_llt_scratch::<f64>(faer::Par::Seq, Default::default()));
            let mat = SparseColMatRef::new(symbolic_matrix.as_ref(), &values);
            let t0 = now();
            for _ in 0..3 {
                sym.factorize_numeric_llt(&mut lv, mat, Side::Upper, Default::default(), faer::Par::Seq, MemStack::new(&mut mem), Default::default()).unwrap();
            }
            eprintln!("  {label}: L values {}, numeric {:?}", sym.len_val(), (now() - t0) / 3);
        }
        }
    }
}
