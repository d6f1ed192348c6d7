//! Fuzz target: the whole job (`regrade_job::run_job`, what the command and the wasm
//! bindings call) on the tiny valid job of tests/fixtures/tiny, with one of its three
//! files replaced by the fuzz input. The first byte picks which: 0 the source, 1 the
//! target, 2 a garment file (modulo 3). Iterations are capped to keep each run short.
#![no_main]

use std::ops::ControlFlow;

use libfuzzer_sys::fuzz_target;
use regrade_job::{run_job, JobInput, JobOptions};

const SOURCE: &[u8] = include_bytes!("../../tests/fixtures/tiny/source.glb");
const TARGET: &[u8] = include_bytes!("../../tests/fixtures/tiny/target.glb");
const SKIRT: &[u8] = include_bytes!("../../tests/fixtures/tiny/skirt.glb");

fuzz_target!(|data: &[u8]| {
    let Some((&role, file)) = data.split_first() else { return };
    let mut options = JobOptions::default();
    options.transfer.max_iterations = 8;
    options.transfer.collisions.max_steps = 8;
    options.limits.input.max_vertices = 20_000;
    options.limits.input.max_triangles = 40_000;
    options.limits.input.max_decoded_bytes = 16 << 20;
    options.limits.max_garment_triangles = 5_000;
    let own = [file];
    let skirt = [SKIRT];
    let input = match role % 3 {
        0 => JobInput { source: file, target: TARGET, garments: &skirt },
        1 => JobInput { source: SOURCE, target: file, garments: &skirt },
        _ => JobInput { source: SOURCE, target: TARGET, garments: &own },
    };
    let _ = run_job(&input, &options, &mut |_| ControlFlow::Continue(()));
});
