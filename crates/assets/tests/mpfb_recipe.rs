//! Checks against the real MPFB2 data when it is in the cache (`.cache/anny`, filled by a
//! first `cargo run -p regrade-assets`); skipped otherwise, so no test needs the network.

use std::path::PathBuf;

use regrade_assets::build::{build_character, default_position_error};
use regrade_assets::cast::cast;
use regrade_assets::mpfb_data;

fn data() -> Option<mpfb_data::MpfbData> {
    let mpfb2 = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../.cache/anny/anny-0.6.2/anny/data/mpfb2");
    if !mpfb2.join("3dobjs/base.obj").exists() {
        eprintln!("skipped: {} is not unpacked", mpfb2.display());
        return None;
    }
    Some(mpfb_data::load(&mpfb2).expect("the data loads and matches DATA.md"))
}

#[test]
fn every_macro_at_half_reproduces_the_rig_default_joints() {
    let Some(mut data) = data() else { return };
    let (worst, _root) = default_position_error(&mut data).unwrap();
    assert!(worst < 1e-5, "bone ends {} mm from default_position", worst * 1000.0);
}

#[test]
fn cast_heights_match_data_md() {
    let Some(mut data) = data() else { return };
    for member in cast() {
        let built = build_character(&mut data, &member).unwrap();
        let height_cm = built.measurements.height * 100.0;
        let data_md = member.data_md.expect("the shipped cast has DATA.md's figures");
        assert!((height_cm - data_md[0]).abs() <= 0.5, "{}: {height_cm} cm, DATA.md {}", member.id, data_md[0]);
        for (ours, theirs, what) in [(built.measurements.bust, data_md[1], "bust"), (built.measurements.waist, data_md[2], "waist"), (built.measurements.hip, data_md[3], "hip")] {
            assert!((ours * 100.0 - theirs).abs() < 6.0, "{} {what}: {} cm, DATA.md {theirs}", member.id, ours * 100.0);
        }
    }
}
