//! `regrade batch`: garments × targets on two threads, each pair the same result as
//! `regrade transfer`, a bad target failing alone, a summary of every pair, the contact sheet,
//! and a resumed run that redoes only what is not finished.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

fn regrade(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_regrade")).args(args).current_dir(repo()).output().expect("the binary runs");
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stderr).into_owned())
}

fn csv_rows(text: &str) -> Vec<Vec<String>> {
    text.lines().map(|l| l.split(',').map(str::to_owned).collect()).collect()
}

#[test]
fn a_batch_runs_every_pair_fails_a_bad_target_alone_and_resumes() {
    let dir = std::env::temp_dir().join(format!("regrade-batch-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("broken.glb"), b"not a glTF file at all").unwrap();
    let skirt = repo().join("public/baselines/woman/helper-skirt.glb");
    let manifest = serde_json::json!({
        "source": "woman",
        "garments": [{ "name": "helper skirt", "file": skirt }],
        "targets": ["girl", "broken.glb", "man"],
        "options": { "preset": "default" },
    });
    let manifest_path = dir.join("manifest.json");
    std::fs::write(&manifest_path, manifest.to_string()).unwrap();
    let out = dir.join("out");
    let (code, err) = regrade(&["batch", manifest_path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--jobs", "2"]);
    assert_eq!(code, 3, "a batch with a failed pair exits with 3: {err}");

    // The summary: every pair, in manifest order; the bad target failed with its code, the
    // others are intersection-free.
    let summary: Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!((summary["pairs"].as_u64(), summary["done"].as_u64(), summary["failed"].as_u64()), (Some(3), Some(2), Some(1)));
    let rows = summary["rows"].as_array().unwrap();
    let targets: Vec<&str> = rows.iter().map(|r| r["target"].as_str().unwrap()).collect();
    assert_eq!(targets, ["girl", "broken", "man"]);
    assert_eq!(rows[1]["status"], "failed");
    assert_eq!(rows[1]["code"], "bad_gltf", "{}", rows[1]);
    for row in [&rows[0], &rows[2]] {
        assert_eq!(row["status"], "done");
        assert_eq!(row["garment"], "helper_skirt", "names are made safe for folder names");
        assert_eq!(row["vertices_inside"], 0, "{row}");
        assert_eq!(row["intersecting_edges"], 0, "{row}");
        assert_eq!(row["body_edges_through"], 0, "{row}");
        assert!(row["normal_deviation_deg"].as_f64().is_some_and(|d| d > 0.0 && d < 20.0), "{row}");
    }
    let csv = csv_rows(&String::from_utf8(std::fs::read(out.join("summary.csv")).unwrap()).unwrap());
    assert_eq!(csv.len(), 4, "a header and a line per pair");
    let column = |name: &str| csv[0].iter().position(|c| c == name).unwrap();
    assert_eq!(csv[2][column("code")], "bad_gltf");
    assert_eq!(csv[3][column("vertices_inside")], "0");

    // Each pair is what `regrade transfer` makes of it with the same options.
    let single = dir.join("single.glb");
    let (code, err) = regrade(&[
        "transfer", "--quiet", "--source", "public/characters/woman.glb", "--garment", skirt.to_str().unwrap(), "--target", "public/characters/man.glb",
        "--out", single.to_str().unwrap(), "--options", r#"{"baselines":false,"patterns":true}"#,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read(&single).unwrap() == std::fs::read(out.join("helper_skirt--man/graded.glb")).unwrap(), "the batch's GLB is byte-identical");

    // The contact sheet: a PNG of a row per target and a column per garment.
    let png = std::fs::read(out.join("contact-sheet.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let (width, height) = (u32::from_be_bytes(png[16..20].try_into().unwrap()), u32::from_be_bytes(png[20..24].try_into().unwrap()));
    assert_eq!((width, height), (230 + 200, 30 + 3 * 340));

    // Resumed: nothing finished is redone; a pair whose record is gone (an interrupted run) is.
    let modified = |pair: &str| std::fs::metadata(out.join(pair).join("graded.glb")).unwrap().modified().unwrap();
    let (girl, man) = (modified("helper_skirt--girl"), modified("helper_skirt--man"));
    std::fs::remove_file(out.join("helper_skirt--man/pair.json")).unwrap();
    let (code, err) = regrade(&["batch", manifest_path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(code, 3);
    assert!(err.contains("2 already finished, 1 to run"), "{err}");
    assert_eq!(modified("helper_skirt--girl"), girl, "a finished pair is not redone");
    assert_ne!(modified("helper_skirt--man"), man, "the interrupted pair is redone");
    // Changed options make every pair stale.
    let key = |pair: &str| -> Value { serde_json::from_slice::<Value>(&std::fs::read(out.join(pair).join("pair.json")).unwrap()).unwrap()["key"].clone() };
    let girl_key = key("helper_skirt--girl");
    let mut changed = manifest.clone();
    changed["options"] = serde_json::json!({ "preset": "default", "seam_allowance_mm": 12 });
    std::fs::write(&manifest_path, changed.to_string()).unwrap();
    let (_, err) = regrade(&["batch", manifest_path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(err.contains("0 already finished, 3 to run"), "{err}");
    assert_ne!(key("helper_skirt--girl"), girl_key);
    let summary: Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["done"], 2);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_manifest_with_an_unknown_id_is_a_usage_error() {
    let dir = std::env::temp_dir().join(format!("regrade-batch-usage-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("manifest.json");
    std::fs::write(&path, r#"{ "source": "woman", "garments": ["no-such-garment"], "targets": ["man"] }"#).unwrap();
    let (code, err) = regrade(&["batch", path.to_str().unwrap(), "--out", dir.join("out").to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("'no-such-garment' is not a shipped garment id"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
