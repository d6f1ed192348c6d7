//! Sparse linear algebra: one API for the symmetric positive definite systems of the
//! solvers.
//! - [`SystemPattern`] (`system_pattern.rs`): the 3×3-block sparsity pattern of a mesh's
//!   system, with its assembly offsets;
//! - [`SpdSolver`] (`cholesky.rs`): a solver object for one pattern that keeps the symbolic
//!   analysis and the numeric factorisation between solves, with a low-rank (Woodbury)
//!   update of the factorisation for small changes of the matrix (`low_rank.rs`), or
//!   Jacobi-preconditioned conjugate gradients (`cg.rs`);
//! - [`SparseSpd`] (`sparse_spd.rs`): a system given as triplets, factorised once and solved
//!   for many right-hand sides (the pattern flattenings);
//! - [`Anderson`] (`anderson.rs`): Anderson acceleration of a local-global iteration.

mod anderson;
mod cg;
mod cholesky;
mod low_rank;
mod sparse_spd;
mod system_pattern;

pub use anderson::Anderson;
pub use cg::conjugate_gradient;
pub use cholesky::SpdSolver;
pub use low_rank::automatic_update_dofs;
pub use sparse_spd::{SparseSpd, SpdError};
pub use system_pattern::{flatten, unflatten, SystemPattern};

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
