//! The bad-input corpus (tests/fixtures/bad, made by tests/fixtures/generate.mjs) through
//! the `regrade` command and through the Rust API (`regrade_job::run_job`): every case fails
//! with its expected code, as one line on stderr and never a panic, or is repaired with its
//! warning. Also the job's limits: input sizes, garment size, the iteration cap and the time
//! budget.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use std::time::Instant;

use regrade_job::{run_job, JobError, JobInput, JobOptions, JobOutput};
use serde_json::Value;

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures")
}

fn manifest() -> Value {
    serde_json::from_slice(&std::fs::read(fixtures().join("bad/expected.json")).expect("the manifest")).expect("manifest JSON")
}

fn read(path: &Value) -> Vec<u8> {
    std::fs::read(fixtures().join(path.as_str().expect("a path"))).expect("a fixture")
}

/// The job of a case: (source, target, garments) bytes.
fn job_files(job: &Value) -> (Vec<u8>, Vec<u8>, Vec<Vec<u8>>) {
    (read(&job["source"]), read(&job["target"]), job["garments"].as_array().expect("garments").iter().map(read).collect())
}

fn run(job: &Value, options: &JobOptions) -> Result<JobOutput, JobError> {
    let (source, target, garments) = job_files(job);
    let garments: Vec<&[u8]> = garments.iter().map(Vec::as_slice).collect();
    run_job(&JobInput { source: &source, target: &target, garments: &garments }, options, &mut |_| ControlFlow::Continue(()))
}

/// The variant behind each code, so the test checks the type and not only the string.
fn variant_matches(error: &JobError, code: &str) -> bool {
    match error {
        JobError::Input { error, .. } => ["bad_gltf", "unsupported_gltf", "no_body", "too_large"].contains(&code) && error.code() == code,
        JobError::Transfer(e) => ["non_manifold", "skeleton_mismatch", "topology_mismatch", "no_bones", "bad_input"].contains(&code) && e.code() == code,
        JobError::NoGarment => code == "no_garment",
        JobError::ScaleMismatch(_) => code == "scale_mismatch",
        JobError::OpenBody(_) => code == "open_body",
        JobError::GarmentInsideBody(_) => code == "garment_inside_body",
        JobError::GarmentFarFromBody(_) => code == "garment_far_from_body",
        JobError::TooLarge(_) => code == "too_large",
        JobError::TimeLimit { .. } => code == "time_limit",
        _ => false,
    }
}

#[test]
fn every_file_of_the_corpus_is_a_case() {
    let manifest = manifest();
    let listed: Vec<String> = manifest["cases"].as_array().unwrap().iter().map(|c| c["file"].as_str().unwrap().to_owned()).collect();
    for entry in std::fs::read_dir(fixtures().join("bad")).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        if name != "expected.json" {
            assert!(listed.contains(&format!("bad/{name}")), "bad/{name} has no case in expected.json");
        }
    }
    assert!(listed.len() >= 40, "{} cases", listed.len());
}

#[test]
fn the_rust_api_gives_each_case_its_error_variant_or_its_repair() {
    for case in manifest()["cases"].as_array().unwrap() {
        let file = case["file"].as_str().unwrap();
        let result = run(&case["job"], &JobOptions::default());
        match case["code"].as_str() {
            Some(code) => {
                let error = result.err().unwrap_or_else(|| panic!("{file}: succeeded, expected {code}"));
                assert_eq!(error.code(), code, "{file}: {error}");
                assert!(variant_matches(&error, code), "{file}: {error:?} is not the variant of {code}");
                assert!(!error.to_string().is_empty() && !error.to_string().contains('\n'), "{file}: {error}");
            }
            None => {
                let output = result.unwrap_or_else(|e| panic!("{file}: {e} [{}]", e.code()));
                let garment = &output.report.garments[0];
                assert_eq!(Some(garment.triangles as u64), case["triangles"].as_u64(), "{file}");
                assert_eq!(garment.metrics.penetrating_vertices, 0, "{file}");
                let warnings: Vec<&str> = output.report.warnings.iter().map(String::as_str).collect();
                if let Some(expected) = case["warning"].as_str() {
                    assert!(warnings.iter().any(|w| w.contains(expected)), "{file}: warnings {warnings:?}");
                }
            }
        }
    }
}

#[test]
fn the_command_fails_with_one_line_and_no_panic() {
    let out = std::env::temp_dir().join(format!("regrade-bad-inputs-{}", std::process::id()));
    std::fs::create_dir_all(&out).unwrap();
    let (glb, report) = (out.join("out.glb"), out.join("report.json"));
    for case in manifest()["cases"].as_array().unwrap() {
        let file = case["file"].as_str().unwrap();
        let job = &case["job"];
        let mut command = Command::new(env!("CARGO_BIN_EXE_regrade"));
        command.current_dir(fixtures()).args(["transfer", "--quiet", "--source", job["source"].as_str().unwrap(), "--target", job["target"].as_str().unwrap()]);
        for garment in job["garments"].as_array().unwrap() {
            command.args(["--garment", garment.as_str().unwrap()]);
        }
        command.arg("--out").arg(&glb).arg("--report").arg(&report);
        let output = command.output().expect("the binary runs");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(!stderr.contains("panicked") && !stderr.contains("internal error") && !stderr.contains("RUST_BACKTRACE"), "{file}: {stderr}");
        match case["code"].as_str() {
            Some(code) => {
                assert_eq!(output.status.code(), Some(1), "{file}: {stderr}");
                let lines: Vec<&str> = stderr.lines().collect();
                assert_eq!(lines.len(), 1, "{file}: {stderr}");
                assert!(lines[0].starts_with("regrade: ") && lines[0].ends_with(&format!("[{code}]")), "{file}: {stderr}");
                assert!(lines[0].len() < 400, "{file}: an unclear, long message: {stderr}");
            }
            None => {
                assert_eq!(output.status.code(), Some(0), "{file}: {stderr}");
                if let Some(expected) = case["warning"].as_str() {
                    assert!(stderr.lines().any(|l| l.starts_with("regrade: warning: ") && l.contains(expected)), "{file}: {stderr}");
                }
            }
        }
    }
}

fn seconds() -> f64 {
    static START: OnceLock<Instant> = OnceLock::new();
    START.get_or_init(Instant::now).elapsed().as_secs_f64()
}

fn valid_job() -> Value {
    manifest()["valid"].clone()
}

fn options(json: Value) -> JobOptions {
    JobOptions::from_json(&json).expect("valid options")
}

#[test]
fn the_time_budget_stops_the_job_with_time_limit() {
    let mut limited = options(serde_json::json!({ "time_limit_s": 1e-6 }));
    limited.transfer.clock = Some(seconds);
    let error = run(&valid_job(), &limited).err().expect("over budget");
    assert!(matches!(error, JobError::TimeLimit { .. }), "{error:?}");
    assert_eq!(error.code(), "time_limit");
    // Within budget (the default, ten minutes) the same job runs.
    let mut default = JobOptions::default();
    default.transfer.clock = Some(seconds);
    assert!(run(&valid_job(), &default).is_ok());
}

#[test]
fn the_iteration_cap_bounds_the_optimisation() {
    let output = run(&valid_job(), &options(serde_json::json!({ "max_iterations": 2, "max_collision_steps": 0 }))).expect("runs");
    let iterations = output.report.garments[0].iterations;
    assert!((1..=2).contains(&iterations), "{iterations} iterations");
}

#[test]
fn size_limits_are_options_and_reject_before_the_transfer() {
    for (limit, value) in [("max_input_vertices", 100.0), ("max_input_triangles", 100.0), ("max_input_mb", 0.01), ("max_garment_triangles", 100.0)] {
        let error = run(&valid_job(), &options(serde_json::json!({ limit: value }))).err().unwrap_or_else(|| panic!("{limit} = {value} passed"));
        assert_eq!(error.code(), "too_large", "{limit}: {error}");
    }
    for bad in [serde_json::json!({ "time_limit_s": -1 }), serde_json::json!({ "max_input_mb": "a lot" })] {
        assert_eq!(JobOptions::from_json(&bad).err().map(|e| e.code()), Some("bad_option"), "{bad}");
    }
    let report = run(&valid_job(), &JobOptions::default()).unwrap().report;
    assert_eq!(report.options["time_limit_s"], 600.0);
    assert!(report.warnings.is_empty());
}

/// Characters from flat arrays (the wasm `transferMeshes` path) skip the glTF reader, so
/// the job checks their skeletons itself: a parent cycle would make bone walks loop forever.
#[test]
fn characters_with_a_parent_cycle_or_unknown_skin_joints_are_bad_input() {
    let read = |name: &str| regrade_formats::read_character(&std::fs::read(fixtures().join(name)).unwrap()).unwrap();
    let mut cyclic = read("tiny/dressed.glb");
    let joints = &mut cyclic.character.skeleton.joints;
    let (hips, spine) = (joints.iter().position(|j| j.name == "Hips").unwrap(), joints.iter().position(|j| j.name == "Spine").unwrap());
    joints[hips].parent = Some(spine);
    let mut unknown = read("tiny/dressed.glb");
    unknown.character.skin_weights.as_mut().unwrap()[5][0] = (99, 1.0);
    for (what, source) in [("a parent cycle", cyclic), ("skin joint 99", unknown)] {
        let garments = regrade_job::garments_of(&source, &mut Vec::new());
        let error = regrade_job::run_job_on_characters(source, garments, read("tiny/target.glb"), &JobOptions::default(), &mut |_| ControlFlow::Continue(()))
            .err()
            .unwrap_or_else(|| panic!("{what} passed"));
        assert_eq!(error.code(), "bad_input", "{what}: {error}");
    }
}

/// Inputs that crashed a fuzz target (tests/fixtures/fuzz, named `TARGET-what`; see
/// fuzz/README.md): reading each and running each as source, target and garment file of the
/// tiny job ends in a result or an error, never a panic.
#[test]
fn inputs_that_crashed_the_fuzzers_are_errors_not_panics() {
    let tiny = |name: &str| std::fs::read(fixtures().join("tiny").join(name)).unwrap();
    let (source, target, skirt) = (tiny("source.glb"), tiny("target.glb"), tiny("skirt.glb"));
    let mut count = 0;
    for entry in std::fs::read_dir(fixtures().join("fuzz")).unwrap() {
        let path = entry.unwrap().path();
        let bytes = std::fs::read(&path).unwrap();
        if let Ok(scene) = regrade_formats::validate::read_gltf_checked(&bytes, &Default::default()) {
            let _ = regrade_formats::character_from_scene(scene);
        }
        for input in [
            JobInput { source: &bytes, target: &target, garments: &[&skirt] },
            JobInput { source: &source, target: &bytes, garments: &[&skirt] },
            JobInput { source: &source, target: &target, garments: &[&bytes] },
        ] {
            if let Err(error) = run_job(&input, &JobOptions::default(), &mut |_| ControlFlow::Continue(())) {
                assert!(!error.to_string().is_empty(), "{}", path.display());
            }
        }
        count += 1;
    }
    assert!(count > 0);
}
