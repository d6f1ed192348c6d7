//! Warm-up jobs: the whole job (reference points, the optimisation, the collision handling
//! with contacts, patterns, baselines, report, glTF and SVG output) on a small synthetic pair
//! (`regrade_core::test_support`): an A-line skirt on a slim body graded onto a fuller one with a
//! belly, at the bodies' own resolution (identity correspondence) and onto a body of another
//! resolution (the skeleton-driven registration).
//!
//! JavaScript engines compile WebAssembly in tiers: a function runs first as quickly compiled
//! baseline code, and only once it has run for a while is it compiled again, optimised, in the
//! background. Without a warm-up the first transfer after loading is slower than the next ones:
//! the demo (dress onto the man) about 1.3× in node, its CPU time 1.5–1.8× (the optimising
//! compiler's), and 1.1–1.2× in a Chromium worker. These jobs (about 0.2 s natively, 0.9 s as
//! baseline code) run before the first transfer take most of that off it
//! (docs/decisions/0033-warming-up-the-wasm-core.md).

use std::ops::ControlFlow;

use regrade_core::test_support::{a_line_skirt, BodyParams};
use regrade_core::Character;
use regrade_formats::DressedCharacter;

use crate::{run_job_on_characters, JobError, JobGarment, JobOptions, JobOutput};

fn dressed(character: Character) -> DressedCharacter {
    DressedCharacter { character, body_name: "body".into(), body_choice: "synthetic".into(), garment_meshes: Vec::new(), body_extras: None }
}

/// The number of warm-up jobs: `WARM_UP_JOBS` calls of [`warm_up`], 0 to this minus one.
pub const WARM_UP_JOBS: usize = 2;

/// Runs warm-up job `index` (module header): 0 onto a body of the source's resolution, 1 onto
/// one of another resolution; any other index runs nothing and returns `None`. Separate calls,
/// so a caller can run a transfer between them.
pub fn warm_up(index: usize) -> Result<Option<JobOutput>, JobError> {
    let source = BodyParams::default();
    let target = BodyParams { height: 1.72, hip_scale: 1.12, waist_scale: 1.25, belly: 0.08, belly_height: 0.5, chest_scale: 1.1, ..BodyParams::default() };
    let skirt = a_line_skirt(&source, 16, 32, 0.004, 1.15, 0.33);
    let character = |body: &BodyParams, rings: usize, segments: usize| Character::new(body.body_with(rings, segments), body.skeleton());
    let target = match index {
        0 => character(&target, 40, 32),
        1 => character(&target, 30, 24),
        _ => return Ok(None),
    };
    let source = dressed(character(&source, 40, 32));
    run_job_on_characters(source, vec![JobGarment::new(skirt)], dressed(target), &JobOptions::default(), &mut |_| ControlFlow::Continue(())).map(Some)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both jobs of the warm-up do real work: the skirt ends outside the fuller body after
    /// collision steps, with graded patterns.
    #[test]
    fn the_warm_up_jobs_transfer_the_skirt_without_collisions() {
        assert!(warm_up(WARM_UP_JOBS).expect("no job").is_none());
        for index in 0..WARM_UP_JOBS {
            let output = warm_up(index).expect("the warm-up job").expect("a job");
            let g = &output.report.garments[0];
            assert_eq!(g.metrics.penetrating_vertices, 0, "{g:?}");
            assert_eq!(g.metrics.intersecting_edges, 0);
            assert!(g.collision_steps > 0, "the target's belly collides: {}", g.collision_steps);
            assert!(output.svg.is_some() && g.patterns.as_ref().is_some_and(|p| p.pieces > 0));
        }
    }
}
