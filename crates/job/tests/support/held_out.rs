//! Bodies Regrade does not ship (`regrade_assets::cast::held_out_cast`: a teen girl, a short fat
//! woman, a tall muscular man, an old heavy man), built from the MakeHuman data of the `anny`
//! wheel as `regrade-assets` builds the shipped cast. The wheel is fetched with pip into
//! `.cache/anny` at the workspace root on first use (PyPI), as `regrade-assets` does.

use std::path::Path;

use regrade_assets::build::{build_character, character_glb};
use regrade_assets::cast::held_out_cast;
use regrade_assets::{mpfb_data, wheel};

/// The held-out bodies as GLB, by id, in the cast's order.
pub fn held_out_bodies() -> Vec<(String, Vec<u8>)> {
    let cache = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../.cache/anny");
    let mpfb2 = wheel::ensure_mpfb2(&cache).unwrap_or_else(|e| panic!("the MakeHuman data for the held-out bodies (pip download into {}): {e}", cache.display()));
    let mut data = mpfb_data::load(&mpfb2).expect("the MakeHuman data loads");
    held_out_cast()
        .iter()
        .map(|member| {
            let built = build_character(&mut data, member).unwrap_or_else(|e| panic!("held-out body {}: {e}", member.id));
            (member.id.to_owned(), character_glb(&data, &built).expect("the held-out body as GLB"))
        })
        .collect()
}
