//! Regrade core: design preserving garment transfer after Brouet, Sheffer, Boissieux and
//! Cani, *Design Preserving Garment Transfer*, ACM TOG 31(4), SIGGRAPH 2012.
//!
//! This crate is pure Rust. It knows nothing about WebAssembly or file formats: the
//! `regrade-formats` crate reads and writes glTF and SVG, `regrade-wasm` binds this crate
//! for JavaScript and `regrade-cli` wraps it in the `regrade` command.
//!
//! Internal length unit: metres at every public boundary (glTF's unit).

pub mod mesh;

pub use mesh::{Aabb, TriMesh};
