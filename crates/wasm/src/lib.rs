//! wasm-bindgen bindings over `regrade-core` and `regrade-formats`.
//!
//! Thin by design: bytes and flat typed arrays in, owned copies out (never views into wasm
//! memory), errors as a JS `Error` carrying a stable `code`. A Rust panic aborts the wasm
//! instance (wasm32 has no unwinding); the panic hook installed by [`start`] keeps its
//! message so the JS side can report it with code `panic` and start a fresh instance.

mod errors;
mod inspect;
mod meshes;
mod transfer;

pub use errors::{debug_panic, last_panic_message};
pub use inspect::inspect_gltf;
pub use meshes::transfer_meshes;
pub use transfer::{transfer_garment, warm_up};

use wasm_bindgen::prelude::*;

/// Runs once when the module is instantiated.
#[wasm_bindgen(start)]
pub fn start() {
    errors::install_panic_hook();
}

/// The version of the Regrade core in this module.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_owned()
}
