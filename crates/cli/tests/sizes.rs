//! `regrade sizes`: a garment graded onto a series of bodies ordered by hip girth, the source
//! the base size, a target that cannot be read left out of the run; the nest as SVG, the seam
//! table within 1 mm, and the DXF-AAMA with its .RUL read back by an independent reader
//! (ezdxf, in a virtual environment under .cache/python made here when it is missing) and
//! checked against each size's graded TEXCOORD_0 (tests/dxf/check_size_run.py).

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

/// The Python of the test tools' virtual environment, made (ezdxf pinned) when it is missing.
fn python_with_ezdxf() -> PathBuf {
    let venv = repo().join(".cache/python");
    let python = venv.join("bin/python");
    let has_ezdxf = |p: &Path| Command::new(p).args(["-c", "import ezdxf"]).status().is_ok_and(|s| s.success());
    if !has_ezdxf(&python) {
        let made = Command::new("python3").args(["-m", "venv"]).arg(&venv).status().expect("python3 runs");
        assert!(made.success(), "python3 -m venv {} failed", venv.display());
        let installed = Command::new(venv.join("bin/pip")).args(["install", "-q", "ezdxf==1.4.5"]).status().expect("pip runs");
        assert!(installed.success(), "pip install ezdxf==1.4.5 failed");
    }
    python
}

#[test]
fn a_size_run_reads_back_from_dxf_and_its_rules_reproduce_every_size() {
    let dir = std::env::temp_dir().join(format!("regrade-sizes-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let broken = dir.join("broken.glb");
    std::fs::write(&broken, b"not a glTF file").unwrap();
    let out = dir.join("run");
    let status = Command::new(env!("CARGO_BIN_EXE_regrade"))
        .args(["sizes", "--source", "public/characters/woman.glb", "--garment", "public/garments/a-line-skirt.glb", "--target", "public/characters/man.glb"])
        .args(["--target", broken.to_str().unwrap(), "--target", "public/characters/girl.glb", "--jobs", "2", "--out", out.to_str().unwrap()])
        .current_dir(repo())
        .output()
        .expect("the binary runs");
    let err = String::from_utf8_lossy(&status.stderr);
    assert_eq!(status.status.code(), Some(3), "a size that fails is left out and said: {err}");
    assert!(err.contains("size broken: failed"), "{err}");

    // The series by hip girth, the source the base among them.
    let sizes: Value = serde_json::from_slice(&std::fs::read(out.join("sizes.json")).unwrap()).unwrap();
    let series = sizes["sizes"].as_array().unwrap();
    let mut names: Vec<&str> = series.iter().map(|s| s["name"].as_str().unwrap()).collect();
    let girths: Vec<f64> = series.iter().map(|s| s["hip_girth_cm"].as_f64().unwrap()).collect();
    assert!(girths.windows(2).all(|w| w[0] <= w[1]), "ordered by hip girth: {girths:?}");
    assert_eq!(sizes["base"], "woman");
    assert_eq!(sizes["warnings"], serde_json::json!([]), "a sewing pattern whose seams match grades without a warning");
    assert_eq!(names[0], "girl", "the girl is the smallest: {girths:?}");
    names.sort_unstable();
    assert_eq!(names, ["girl", "man", "woman"]);

    // Every seam in every size: its two sides within 1 mm.
    let seams = String::from_utf8(std::fs::read(out.join("seams.csv")).unwrap()).unwrap();
    let rows: Vec<Vec<&str>> = seams.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert!(!rows.is_empty());
    for size in ["girl", "man", "woman"] {
        assert_eq!(rows.iter().filter(|r| r[0] == size).count(), rows.len() / 3, "{size}: every seam");
    }
    for row in &rows {
        let difference: f64 = row[row.len() - 1].parse().unwrap();
        assert!(difference <= 1.0, "seam {} in size {}: the two sides differ by {difference} mm", row[1], row[0]);
    }

    // The nest: one outline per piece and size.
    let nest = String::from_utf8(std::fs::read(out.join("nest.svg")).unwrap()).unwrap();
    let pieces = nest.matches("class=\"nest-piece\"").count();
    assert!(pieces >= 2);
    assert_eq!(nest.matches("class=\"size\"").count(), 3 * pieces);

    // The DXF and its rule table, read back by ezdxf.
    let checked = Command::new(python_with_ezdxf()).arg(repo().join("tests/dxf/check_size_run.py")).arg(&out).output().expect("python runs");
    let report = String::from_utf8_lossy(&checked.stdout);
    println!("{report}");
    assert!(checked.status.success(), "the DXF read back: {report}{}", String::from_utf8_lossy(&checked.stderr));
    assert!(report.contains(&format!("{pieces} pieces x 3 sizes")), "{report}");
    let _ = std::fs::remove_dir_all(&dir);
}
