//! The `regrade` command end to end: a transfer writes the three files; bad input exits
//! non-zero with one clear line and never a panic trace.

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn regrade(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_regrade")).args(args).current_dir(repo()).output().expect("the binary runs");
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stdout).into_owned(), String::from_utf8_lossy(&out.stderr).into_owned())
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("regrade-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn transfer_writes_the_graded_glb_and_a_report_with_every_field() {
    let (out, report) = (temp("graded.glb"), temp("report.json"));
    let (code, _, err) = regrade(&[
        "transfer", "--quiet", "--source", "public/characters/woman.glb", "--target", "public/characters/man.glb",
        "--garment", "public/baselines/woman/helper-skirt.glb", "--out", out.to_str().unwrap(), "--report", report.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let glb = std::fs::read(&out).unwrap();
    assert_eq!(&glb[0..4], b"glTF");
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    let g = &report["garments"][0];
    for field in ["name", "triangles", "iterations", "collisions_resolved", "penetrating_vertices", "normal_deviation_deg", "relative_location_error_mm", "fit_error_mm", "baselines", "timings_ms"] {
        assert!(!g[field].is_null(), "report lacks garments[0].{field}");
    }
    for baseline in ["proportional", "skinning", "axis"] {
        assert!(g["baselines"][baseline]["normal_deviation_deg"]["mean"].is_number());
    }
    for phase in ["init", "scaling", "optimisation", "collisions", "total"] {
        assert!(g["timings_ms"][phase].as_f64().is_some_and(|t| t >= 0.0), "timings_ms.{phase}");
    }
    assert!(report["timings_ms"]["total"].as_f64().is_some_and(|t| t > 0.0));
    assert_eq!(report["solver"], "cholesky");
    assert_eq!(g["penetrating_vertices"], 0);
}

/// `--options` keys win over the defaults the command derives from the files asked for.
#[test]
fn explicit_options_win_over_the_file_defaults() {
    let (out, report) = (temp("graded-no-patterns.glb"), temp("report-no-patterns.json"));
    let (code, _, err) = regrade(&[
        "transfer", "--quiet", "--source", "public/characters/woman.glb", "--target", "public/characters/man.glb",
        "--garment", "public/garments/a-line-skirt.glb", "--out", out.to_str().unwrap(), "--report", report.to_str().unwrap(),
        "--options", r#"{"patterns":false,"baselines":false}"#,
    ]);
    assert_eq!(code, 0, "{err}");
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    assert_eq!(report["options"]["patterns"], false);
    assert_eq!(report["options"]["baselines"], false);
    assert!(report["garments"][0]["patterns"].is_null(), "patterns were graded: {}", report["garments"][0]["patterns"]);
}

#[test]
fn bad_input_gives_one_clear_line_and_a_non_zero_status() {
    let out = temp("never.glb");
    let out = out.to_str().unwrap();
    let not_gltf = temp("not-gltf.glb");
    std::fs::write(&not_gltf, b"hello, this is not a glTF file").unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["transfer", "--source", "no/such/file.glb", "--target", "public/characters/man.glb", "--out", out], "cannot read the source file"),
        (vec!["transfer", "--source", not_gltf.to_str().unwrap(), "--target", "public/characters/man.glb", "--out", out], "bad_gltf"),
        (vec!["transfer", "--source", "public/baselines/woman/helper-skirt.glb", "--target", "public/characters/man.glb", "--out", out], "no_body"),
        (vec!["transfer", "--source", "public/characters/woman.glb", "--target", "public/characters/man.glb", "--out", out], "no_garment"),
        (vec!["transfer", "--source", "public/characters/woman.glb", "--out", out], "--target"),
        (vec!["transfer", "--bogus"], "unknown argument"),
    ];
    for (args, expected) in cases {
        let (code, _, err) = regrade(&args);
        assert_ne!(code, 0, "{args:?} succeeded");
        assert!(err.contains(expected), "{args:?}: {err}");
        assert!(!err.contains("panicked") && !err.contains("RUST_BACKTRACE"), "{args:?} panicked: {err}");
        assert!(err.lines().next().is_some_and(|l| l.starts_with("regrade: ")), "{err}");
    }
}
