//! A sparse symmetric positive definite matrix with a reusable Cholesky factorisation.
//!
//! Assemble it from (row, column, value) triplets (duplicates are summed; only the lower
//! triangle `row >= column` is kept, so callers may pass either or both triangles of a
//! symmetric matrix as long as they are consistent: entries above the diagonal are
//! dropped). The symbolic analysis (fill-reducing ordering, elimination tree) is computed
//! once by [`SparseSpd::new`]; [`SparseSpd::refactor`] recomputes only the numeric factor for
//! new values on the same pattern, and [`SparseSpd::solve_in_place`] is a back-substitution.

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{SparseColMat, SymbolicSparseColMat, Triplet};
use faer::{MatMut, Side};
use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum SpdError {
    #[error("the linear system is not positive definite (a vertex is unconstrained, or values are not finite)")]
    NotPositiveDefinite,
    #[error("sparse matrix assembly failed: {0}")]
    Assembly(String),
    #[error("the new values do not have the sparsity pattern of the factorised matrix")]
    PatternChanged,
}

/// A factorised sparse SPD matrix of size `n × n`.
pub struct SparseSpd {
    n: usize,
    pattern: SymbolicSparseColMat<usize>,
    symbolic: SymbolicLlt<usize>,
    factor: Llt<usize, f64>,
}

fn lower_triplets(entries: &[(usize, usize, f64)]) -> Vec<Triplet<usize, usize, f64>> {
    entries.iter().filter(|&&(r, c, _)| r >= c).map(|&(r, c, v)| Triplet::new(r, c, v)).collect()
}

impl SparseSpd {
    /// Assembles, analyses and factorises the matrix.
    pub fn new(n: usize, entries: &[(usize, usize, f64)]) -> Result<Self, SpdError> {
        let matrix = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &lower_triplets(entries))
            .map_err(|e| SpdError::Assembly(format!("{e:?}")))?;
        let pattern = matrix.symbolic().to_owned().map_err(|e| SpdError::Assembly(format!("{e:?}")))?;
        let symbolic = SymbolicLlt::try_new(pattern.as_ref(), Side::Lower).map_err(|e| SpdError::Assembly(format!("{e:?}")))?;
        let factor = Llt::try_new_with_symbolic(symbolic.clone(), matrix.as_ref(), Side::Lower)
            .map_err(|_| SpdError::NotPositiveDefinite)?;
        Ok(Self { n, pattern, symbolic, factor })
    }

    pub fn size(&self) -> usize {
        self.n
    }

    /// Refactorises with new values on the same sparsity pattern, reusing the symbolic
    /// analysis. Entries may be given in any order; their (row, column) set must be a subset
    /// of the original pattern's.
    pub fn refactor(&mut self, entries: &[(usize, usize, f64)]) -> Result<(), SpdError> {
        let matrix = SparseColMat::<usize, f64>::try_new_from_triplets(self.n, self.n, &lower_triplets(entries))
            .map_err(|e| SpdError::Assembly(format!("{e:?}")))?;
        // Place the values on the analysed pattern (missing entries are zero).
        let mut values = vec![0.0; self.pattern.compute_nnz()];
        let col_ptr = self.pattern.col_ptr();
        let row_idx = self.pattern.row_idx();
        for c in 0..self.n {
            let rows = &row_idx[col_ptr[c]..col_ptr[c + 1]];
            for (r, v) in matrix.as_ref().row_idx_of_col(c).zip(matrix.as_ref().val_of_col(c)) {
                let at = rows.binary_search(&r).map_err(|_| SpdError::PatternChanged)?;
                values[col_ptr[c] + at] += *v;
            }
        }
        let on_pattern = SparseColMat::new(self.pattern.clone(), values);
        self.factor = Llt::try_new_with_symbolic(self.symbolic.clone(), on_pattern.as_ref(), Side::Lower)
            .map_err(|_| SpdError::NotPositiveDefinite)?;
        Ok(())
    }

    /// Solves `A x = b` in place (`b` becomes `x`).
    pub fn solve_in_place(&self, b: &mut [f64]) {
        assert_eq!(b.len(), self.n, "right-hand side has the wrong length");
        let rhs = MatMut::from_column_major_slice_mut(b, self.n, 1);
        self.factor.solve_in_place(rhs);
    }

    /// Solves `A X = B` for `k` right-hand sides stored column after column in `b`.
    pub fn solve_many_in_place(&self, b: &mut [f64], k: usize) {
        assert_eq!(b.len(), self.n * k, "right-hand sides have the wrong length");
        let rhs = MatMut::from_column_major_slice_mut(b, self.n, k);
        self.factor.solve_in_place(rhs);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 1D Laplacian with Dirichlet ends, known solution.
    fn laplacian(n: usize, scale: f64) -> Vec<(usize, usize, f64)> {
        let mut e = Vec::new();
        for i in 0..n {
            e.push((i, i, 2.0 * scale));
            if i + 1 < n {
                e.push((i + 1, i, -scale));
                e.push((i, i + 1, -scale));
            }
        }
        e
    }

    #[test]
    fn solves_a_laplacian_and_refactors_on_the_same_pattern() {
        let n = 50;
        let mut a = SparseSpd::new(n, &laplacian(n, 1.0)).unwrap();
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.3).sin()).collect();
        let apply = |scale: f64| -> Vec<f64> {
            (0..n)
                .map(|i| {
                    let left = if i > 0 { x[i - 1] } else { 0.0 };
                    let right = if i + 1 < n { x[i + 1] } else { 0.0 };
                    scale * (2.0 * x[i] - left - right)
                })
                .collect()
        };
        let mut b = apply(1.0);
        a.solve_in_place(&mut b);
        assert!(b.iter().zip(&x).all(|(u, v)| (u - v).abs() < 1e-9));
        a.refactor(&laplacian(n, 3.0)).unwrap();
        let mut b = apply(3.0);
        a.solve_in_place(&mut b);
        assert!(b.iter().zip(&x).all(|(u, v)| (u - v).abs() < 1e-9));
    }

    #[test]
    fn duplicates_are_summed() {
        let a = SparseSpd::new(1, &[(0, 0, 1.0), (0, 0, 3.0)]).unwrap();
        let mut b = vec![8.0];
        a.solve_in_place(&mut b);
        assert!((b[0] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn singular_matrix_is_an_error_not_a_panic() {
        let singular = [(0, 0, 1.0), (1, 0, 1.0), (1, 1, 1.0)];
        assert_eq!(SparseSpd::new(2, &singular).err(), Some(SpdError::NotPositiveDefinite));
    }

    #[test]
    fn refactor_rejects_a_new_pattern() {
        let mut a = SparseSpd::new(2, &[(0, 0, 1.0), (1, 1, 1.0)]).unwrap();
        assert_eq!(a.refactor(&[(0, 0, 1.0), (1, 0, 0.5), (1, 1, 1.0)]), Err(SpdError::PatternChanged));
    }
}
