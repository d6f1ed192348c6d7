//! Sparse linear algebra shared by the solvers: symmetric positive definite systems
//! assembled from triplets and solved by a sparse Cholesky factorisation (faer).

mod sparse_spd;

pub use sparse_spd::{SparseSpd, SpdError};
