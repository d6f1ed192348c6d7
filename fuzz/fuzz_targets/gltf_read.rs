//! Fuzz target: reading a glTF file the way a job does (structural checks, then the reader,
//! then the split into character and garments). Any panic, hang or allocation past
//! libFuzzer's limits is a bug; errors are the expected outcome.
#![no_main]

use libfuzzer_sys::fuzz_target;
use regrade_formats::validate::{read_gltf_checked, Limits};

/// Smaller than the job's defaults so that libFuzzer's 2 GB memory limit flags real leaks
/// and unbounded allocations, not inputs the limits would admit anyway.
const LIMITS: Limits = Limits { max_file_bytes: 4 << 20, max_vertices: 200_000, max_triangles: 400_000, max_decoded_bytes: 64 << 20 };

fuzz_target!(|data: &[u8]| {
    if let Ok(scene) = read_gltf_checked(data, &LIMITS) {
        let _ = regrade_formats::character_from_scene(scene);
    }
});
