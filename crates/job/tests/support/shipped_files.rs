#![allow(dead_code)] // Each test or bench that includes it uses a part.
//! The shipped characters and garments in `public/`, for the harness and the benches.

use std::path::{Path, PathBuf};

pub fn public_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../public")
}

/// The `.glb` stems of a folder of `public/`, sorted.
pub fn stems(folder: &str) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(public_dir().join(folder))
        .expect("shipped folder")
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter_map(|n| n.strip_suffix(".glb").map(str::to_owned))
        .collect();
    names.sort();
    names
}

pub fn read(folder: &str, stem: &str) -> Vec<u8> {
    std::fs::read(public_dir().join(folder).join(format!("{stem}.glb"))).expect("shipped file")
}
