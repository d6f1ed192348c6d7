//! Low-rank updates of a factorisation (the collision steps of §5.3). A collision step changes
//! A only on the few vertices of the new constraints (their relative-location and fit forms,
//! and the triangles that leave the shape term), while a refactorisation costs many
//! back-substitutions. So after the first factorisation P A₀ Pᵀ = L Lᵀ the
//! solver keeps it and treats the accumulated change ΔA = A − A₀, supported on the dof set
//! S (|S| = s), by the Woodbury identity. With V = L⁻¹ P E_S, G = Vᵀ V = E_Sᵀ A₀⁻¹ E_S and
//! C = ΔA_SS, A x = b becomes
//!
//!   w = L⁻¹ P b,   (I + G C) y = Vᵀ w,   x = Pᵀ L⁻ᵀ (w − V C y),
//!
//! exact in exact arithmetic for any symmetric ΔA (up- and downdates alike) while A stays
//! non-singular: one forward and one backward substitution per solve, as without an update.
//! A new column of V is a forward solve of a unit vector, which is non-zero only on the
//! supernodes along the elimination-tree path of its dof ([`sparse_forward`]); so the factor
//! is forced supernodal. It refactorises when s would exceed the cap, when the s × s
//! capacitance system is badly conditioned, or when the residual of a solve is not small; so
//! results agree with a fresh factorisation to the solve's rounding
//! (docs/decisions/0011-low-rank-woodbury-updates-with-sparse-columns.md).

use faer::sparse::linalg::cholesky::supernodal::{SupernodalLltRef, SymbolicSupernodalCholesky};
use faer::{Accum, MatMut, MatRef, Par};

use super::{SpdSolver, SystemPattern};

/// The Woodbury correction of A₀⁻¹ for ΔA on the dofs `dofs` (see the module header).
pub(super) struct LowRankUpdate {
    pub(super) dofs: Vec<usize>,
    /// `slot[d]` = index of dof d in `dofs`, or `u32::MAX`.
    pub(super) slot: Vec<u32>,
    /// V = L⁻¹ P E_S, column by column (sparse: the supernodes on the path of each dof).
    pub(super) v: Vec<SparseColumn>,
    /// G = Vᵀ V = E_Sᵀ A₀⁻¹ E_S, s × s column-major.
    pub(super) g: Vec<f64>,
    /// C = ΔA_SS, s × s column-major (symmetric).
    pub(super) c: Vec<f64>,
    /// LU of I + G C.
    pub(super) capacitance: Option<faer::linalg::solvers::PartialPivLu<f64>>,
}

/// Automatic cap of s: 4·10⁶ / n, at most 240 dofs. The s × s capacitance system is
/// factorised again on every update (s³) and costs s² per solve, so s stays small
/// (docs/decisions/0011-low-rank-woodbury-updates-with-sparse-columns.md).
pub fn automatic_update_dofs(dofs: usize) -> usize {
    (4_000_000 / dofs.max(1)).min(240)
}

impl SpdSolver {
    /// Absorbs `values − factored_values` into the Woodbury update; false when it does not
    /// fit (no factorisation yet, too many dofs, or an ill-conditioned capacitance system).
    pub(super) fn try_low_rank_update(&mut self, pattern: &SystemPattern) -> bool {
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
}

/// A column of V = L⁻¹ P E_S: nonzero only on the supernodes along the elimination-tree
/// path of its dof, stored as those row ranges and their values.
pub(super) struct SparseColumn {
    pub(super) ranges: Vec<(usize, usize)>,
    pub(super) values: Vec<f64>,
}

impl SparseColumn {
    pub(super) fn dot(&self, dense: &[f64]) -> f64 {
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

    pub(super) fn add_to(&self, scale: f64, dense: &mut [f64]) {
        let mut k = 0;
        for &(a, b) in &self.ranges {
            for (d, v) in dense[a..b].iter_mut().zip(&self.values[k..k + b - a]) {
                *d += scale * v;
            }
            k += b - a;
        }
    }

    pub(super) fn scatter(&self, dense: &mut [f64]) {
        let mut k = 0;
        for &(a, b) in &self.ranges {
            dense[a..b].copy_from_slice(&self.values[k..k + b - a]);
            k += b - a;
        }
    }

    pub(super) fn clear(&self, dense: &mut [f64]) {
        for &(a, b) in &self.ranges {
            dense[a..b].fill(0.0);
        }
    }
}

/// L⁻¹ e_p by a forward solve that visits only the supernodes on the path from p's
/// supernode to the root: the solution is zero elsewhere (its row structure is that path).
/// `dense` is zero on entry and on exit.
pub(super) fn sparse_forward(symbolic: &SymbolicSupernodalCholesky<usize>, values: &[f64], p: usize, dense: &mut [f64]) -> SparseColumn {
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

#[cfg(test)]
mod low_rank_tests {
    use super::*;
    use crate::linalg::{SolverKind, SpdSolver};
    use faer::dyn_stack::{MemBuffer, MemStack};
    use glam::{DMat3, DVec3};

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
        let mut s = SpdSolver::new(pattern, SolverKind::Cholesky).with_max_update_dofs(0);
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
        let mut solver = SpdSolver::new(&pattern, SolverKind::Cholesky);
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
        let mut solver = SpdSolver::new(&pattern, SolverKind::Cholesky);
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
        let mut solver = SpdSolver::new(&pattern, SolverKind::Cholesky).with_max_update_dofs(12);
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
