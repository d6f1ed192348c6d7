//! Determinism: the same inputs and options give byte-identical GLB and SVG, and the same
//! report apart from its timings, from one run of the `regrade` command to the next. Each run
//! is a separate process, so anything that depends on per-process state (hash seeds,
//! addresses, thread timing) shows up here.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The report without its `timings_ms` (wall-clock times differ from run to run).
fn without_timings(mut value: Value) -> Value {
    match &mut value {
        Value::Object(object) => {
            object.remove("timings_ms");
            for (_, v) in object.iter_mut() {
                *v = without_timings(v.take());
            }
        }
        Value::Array(items) => {
            for v in items.iter_mut() {
                *v = without_timings(v.take());
            }
        }
        _ => {}
    }
    value
}

/// One run: (GLB, SVG (empty when the garment has no patterns), report without timings).
fn transfer(run: &str, args: &[&str], with_svg: bool) -> (Vec<u8>, Vec<u8>, Value) {
    let dir = std::env::temp_dir().join(format!("regrade-determinism-{}-{run}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (glb, svg, report) = (dir.join("out.glb"), dir.join("out.svg"), dir.join("report.json"));
    let output = Command::new(env!("CARGO_BIN_EXE_regrade"))
        .current_dir(repo())
        .args(["transfer", "--quiet"])
        .args(args)
        .arg("--out")
        .arg(&glb)
        .args(if with_svg { vec!["--svg".as_ref(), svg.as_os_str()] } else { vec![] })
        .arg("--report")
        .arg(&report)
        .output()
        .expect("the binary runs");
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let report: Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    let svg = if with_svg { std::fs::read(&svg).unwrap() } else { Vec::new() };
    (std::fs::read(&glb).unwrap(), svg, without_timings(report))
}

fn assert_two_runs_agree(name: &str, args: &[&str], with_svg: bool) -> Value {
    let (glb_a, svg_a, report_a) = transfer(&format!("{name}-a"), args, with_svg);
    let (glb_b, svg_b, report_b) = transfer(&format!("{name}-b"), args, with_svg);
    assert!(glb_a.len() > 1000 && (!with_svg || svg_a.len() > 1000), "{name}: empty output");
    assert!(glb_a == glb_b, "{name}: the GLBs differ");
    assert!(svg_a == svg_b, "{name}: the SVGs differ");
    assert_eq!(report_a, report_b, "{name}: the reports differ beyond their timings");
    assert!(report_a["garments"][0]["iterations"].as_u64().is_some_and(|i| i > 0), "{name}: no iterations");
    report_a
}

#[test]
fn the_tiny_job_is_byte_identical_on_two_runs() {
    let f = "tests/fixtures/tiny";
    assert_two_runs_agree("tiny", &["--source", &format!("{f}/source.glb"), "--target", &format!("{f}/target.glb"), "--garment", &format!("{f}/skirt.glb")], true);
}

#[test]
fn a_shipped_job_with_collisions_is_byte_identical_on_two_runs() {
    // MakeHuman's helper-skirt has no patterns (no SVG); the pregnant woman makes collisions.
    let report = assert_two_runs_agree(
        "helper-skirt",
        &["--source", "public/characters/woman.glb", "--target", "public/characters/pregnant-woman.glb", "--garment", "public/baselines/woman/helper-skirt.glb"],
        false,
    );
    assert!(report["garments"][0]["collisions_resolved"].as_u64().is_some_and(|c| c > 0), "no collisions: {}", report["garments"][0]);
}
