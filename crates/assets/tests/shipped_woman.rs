//! Checks the shipped source character, `public/characters/woman.glb`, when it has been built
//! (`cargo run --release -p regrade-assets`): read back through `regrade_formats::read_gltf`,
//! it is a closed, consistently oriented 2-manifold with outward normals, 159.0 cm tall
//! (DATA.md), and skinned to 53 joints with weights summing to 1.

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde_json::Value;

fn woman_glb() -> Option<Vec<u8>> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../public/characters/woman.glb");
    match std::fs::read(&path) {
        Ok(bytes) => Some(bytes),
        Err(_) => {
            eprintln!("skipped: {} is not built", path.display());
            None
        }
    }
}

/// The JSON chunk and the BIN chunk of a `.glb`.
fn chunks(glb: &[u8]) -> (Value, &[u8]) {
    let word = |at: usize| u32::from_le_bytes([glb[at], glb[at + 1], glb[at + 2], glb[at + 3]]) as usize;
    let json_length = word(12);
    let json: Value = serde_json::from_slice(&glb[20..20 + json_length]).expect("JSON chunk");
    let bin_at = 20 + json_length;
    let bin_length = word(bin_at);
    (json, &glb[bin_at + 8..bin_at + 8 + bin_length])
}

fn accessor_f32(json: &Value, bin: &[u8], accessor: usize) -> Vec<f32> {
    let a = &json["accessors"][accessor];
    assert_eq!(a["componentType"], 5126);
    let view = &json["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
    let offset = view["byteOffset"].as_u64().unwrap_or(0) as usize;
    let length = view["byteLength"].as_u64().unwrap() as usize;
    bin[offset..offset + length].chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect()
}

#[test]
fn woman_is_a_closed_outward_manifold_of_the_right_height() {
    let Some(glb) = woman_glb() else { return };
    let scene = regrade_formats::read_gltf(&glb).expect("woman.glb reads");
    let body = scene.meshes.iter().find(|m| m.name == "body").expect("a mesh named body");
    let mesh = &body.mesh;
    assert_eq!(mesh.triangle_count(), 26756, "DATA.md: 13378 quads");

    // Every directed edge once, its reverse once: closed, 2-manifold, consistently oriented.
    let mut directed: BTreeMap<(u32, u32), u32> = BTreeMap::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            *directed.entry((t[k], t[(k + 1) % 3])).or_default() += 1;
        }
    }
    for (&(a, b), &count) in &directed {
        assert_eq!(count, 1, "edge {a}->{b} is used {count} times in one direction");
        assert_eq!(directed.get(&(b, a)), Some(&1), "edge {a}->{b} has no opposite half-edge");
    }

    assert!(mesh.signed_volume() > 0.0, "the triangles wind outward");
    let bounds = mesh.bounds();
    let height_cm = (bounds.max.y - bounds.min.y) as f64 * 100.0;
    assert!((height_cm - 159.0).abs() <= 0.5, "height {height_cm} cm");
    assert!(bounds.min.y.abs() < 1e-6, "soles on the ground");
}

#[test]
fn woman_skin_has_53_joints_and_normalised_weights() {
    let Some(glb) = woman_glb() else { return };
    let (json, bin) = chunks(&glb);
    let skin = &json["skins"][0];
    let body_node = json["nodes"].as_array().unwrap().iter().find(|n| n["name"] == "body").expect("a body node");
    assert_eq!(body_node["skin"], 0);
    assert!(body_node.get("translation").is_none() && body_node.get("matrix").is_none(), "skinned node without transform");
    assert_eq!(skin["joints"].as_array().unwrap().len(), 53);
    let matrices = accessor_f32(&json, bin, skin["inverseBindMatrices"].as_u64().unwrap() as usize);
    assert_eq!(matrices.len(), 53 * 16);

    let primitive = &json["meshes"][0]["primitives"][0];
    let weights = accessor_f32(&json, bin, primitive["attributes"]["WEIGHTS_0"].as_u64().unwrap() as usize);
    assert_eq!(weights.len(), 13380 * 4);
    for (vertex, w) in weights.chunks_exact(4).enumerate() {
        let sum: f32 = w.iter().sum();
        assert!((sum - 1.0).abs() < 1e-5 && w.iter().all(|&x| x >= 0.0), "vertex {vertex}: weights {w:?}");
    }
    let joints = &json["accessors"][primitive["attributes"]["JOINTS_0"].as_u64().unwrap() as usize];
    assert_eq!(joints["componentType"], 5121, "u8 joint indices");

    let extras = &json["scenes"][0]["extras"];
    assert_eq!(extras["id"], "woman");
    assert_eq!(extras["bones"].as_array().unwrap().len(), 53);
    for key in ["height_m", "bust_m", "waist_m", "hip_m"] {
        assert!(extras[key].as_f64().is_some_and(|v| v > 0.5 && v < 2.0), "{key}");
    }
}
