//! The opt-in `vertex_flags` option: per garment, the vertices of tight triangles (§5.2)
//! and of the triangles made tight by collision handling (§5.3), in the garment's own
//! vertex order, for the web app's views. Absent unless asked for.

use std::ops::ControlFlow;
use std::path::Path;

use regrade_job::{run_job, JobInput, JobOptions};
use serde_json::{json, Value};

fn public(file: &str) -> Vec<u8> {
    std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../public").join(file)).expect("shipped file")
}

fn report(options: Value) -> Value {
    let (source, target, skirt) = (public("characters/woman.glb"), public("characters/man.glb"), public("baselines/woman/helper-skirt.glb"));
    let garments: [&[u8]; 1] = [&skirt];
    let input = JobInput { source: &source, target: &target, garments: &garments };
    let options = JobOptions::from_json(&options).expect("valid options");
    serde_json::to_value(run_job(&input, &options, &mut |_| ControlFlow::Continue(())).expect("the job runs").report).expect("the report as JSON")
}

fn indices(garment: &Value, key: &str) -> Vec<u64> {
    garment[key].as_array().unwrap_or_else(|| panic!("report lacks {key}")).iter().map(|v| v.as_u64().expect("an index")).collect()
}

#[test]
fn vertex_flags_list_tight_and_collision_vertices_only_when_asked() {
    let plain = report(json!({ "patterns": false, "baselines": false }));
    assert!(plain["garments"][0].get("tight_vertices").is_none());
    assert!(plain["garments"][0].get("collision_vertices").is_none());

    let narrow = report(json!({ "patterns": false, "baselines": false, "vertex_flags": true, "tight_threshold_cm": 0.5 }));
    let wide = report(json!({ "patterns": false, "baselines": false, "vertex_flags": true, "tight_threshold_cm": 3.0 }));
    let (narrow, wide) = (&narrow["garments"][0], &wide["garments"][0]);
    let vertices = wide["vertices"].as_u64().unwrap();
    for garment in [narrow, wide] {
        let tight = indices(garment, "tight_vertices");
        let collisions = indices(garment, "collision_vertices");
        assert!(tight.windows(2).all(|w| w[0] < w[1]) && tight.iter().all(|&v| v < vertices), "ascending garment vertex indices");
        assert!(collisions.iter().all(|&v| v < vertices));
        // Every tight triangle flags its three corners; every resolved collision one triangle.
        assert!(tight.len() >= 3 * garment["tight_triangles"].as_u64().unwrap().min(1) as usize);
        assert_eq!(collisions.is_empty(), garment["collisions_resolved"].as_u64().unwrap() == 0);
    }
    // A wider threshold takes in more of the garment.
    assert!(indices(wide, "tight_vertices").len() > indices(narrow, "tight_vertices").len());
    assert!(wide["tight_triangles"].as_u64() > narrow["tight_triangles"].as_u64());
}
