//! Regrade core: design preserving garment transfer after Brouet, Sheffer, Boissieux and
//! Cani, *Design Preserving Garment Transfer*, ACM TOG 31(4), SIGGRAPH 2012.
//!
//! This crate is pure Rust. It knows nothing about WebAssembly or file formats: the
//! `regrade-formats` crate reads and writes glTF and SVG, `regrade-wasm` binds this crate
//! for JavaScript and `regrade-cli` wraps it in the `regrade` command.
//!
//! Units: metres at every public boundary (glTF's unit); the transfer works internally in
//! centimetres (see [`transfer`]).
//!
//! Pipeline, one folder per stage:
//! - [`mesh`]: meshes, welding, topology (boundaries, seams, manifoldness).
//! - [`spatial`]: BVH, closest points, segment crossings, generalized winding numbers.
//! - [`skeleton`]: joints, bones (parent → child pairs), bone frames.
//! - [`character`]: the inputs (body + skeleton, garment layers).
//! - [`correspondence`]: source ↔ target points (identity for shared topology).
//! - [`transfer`]: §4.1 reference points → §4.2 proportional scaling → §5.1–5.2 local/global
//!   optimisation → §5.3 collisions → §5.4 layers.
//! - [`linalg`]: the sparse SPD solvers of the global step (Cholesky with low-rank updates,
//!   conjugate gradients).
//! - [`patterns`]: §5.5 graded 2D patterns (flattening, alignment, L² stretch, seams).
//! - [`metrics`]: normal deviation, penetrations, relative location, fit, sharp folds.
//! - [`baselines`]: proportional scaling alone, skinning-like binding, axis-aligned scaling.
//! - [`options`]: the schema of every option a job can set.
//! - [`test_support`]: synthetic characters and garments, for the tests and the warm-up of
//!   the WebAssembly core.

pub mod baselines;
pub mod character;
pub mod correspondence;
pub mod linalg;
pub mod mesh;
pub mod options;
pub mod patterns;
pub mod metrics;
pub mod skeleton;
pub mod spatial;
pub mod transfer;

pub mod test_support;

pub use character::{Character, Garment};
pub use mesh::{Aabb, TriMesh};
pub use skeleton::{Joint, Skeleton};
pub use transfer::{transfer, Progress, TransferError, TransferOptions, TransferResult};
