//! Garments as other tools export them, through `run_job`.

use std::ops::ControlFlow;

use glam::Vec2;
use regrade_formats::{read_gltf, write_glb, GlbMaterial, GlbMesh, GlbScene};
use regrade_job::{run_job, JobInput, JobOptions, JobOutput};

#[path = "support/shipped_files.rs"]
mod shipped_files;
use shipped_files::read;

/// A shipped garment rewritten with its texture coordinates times `unit` (CLO3D and
/// Marvelous Designer write their patterns in centimetres).
fn garment_with_uv_unit(stem: &str, unit: f32) -> Vec<u8> {
    let scene = read_gltf(&read("garments", stem)).expect("the shipped garment reads");
    let meshes = scene
        .meshes
        .iter()
        .map(|m| GlbMesh {
            name: m.name.clone(),
            positions: m.mesh.positions.clone(),
            normals: vec![glam::Vec3::Y; m.mesh.positions.len()],
            uvs: m.uv.as_ref().map(|uv| uv.iter().map(|&t| t * unit).collect()),
            skin: None,
            triangles: m.mesh.triangles.clone(),
            material: GlbMaterial { name: m.material.clone().unwrap_or_default(), base_color: [0.5; 4], ..Default::default() },
            extras: m.extras.clone(),
            node_extras: None,
        })
        .collect();
    write_glb(&GlbScene { name: stem.into(), meshes, ..GlbScene::default() }).expect("written")
}

fn job(garment: &[u8]) -> JobOutput {
    let (source, target) = (read("characters", "woman"), read("characters", "girl"));
    let options = JobOptions::from_json(&serde_json::json!({ "baselines": false })).expect("options");
    run_job(&JobInput { source: &source, target: &target, garments: &[garment] }, &options, &mut |_| ControlFlow::Continue(())).expect("the job runs")
}

fn texture_coordinates(glb: &[u8]) -> Vec<Vec2> {
    read_gltf(glb).expect("the output reads").meshes.iter().flat_map(|m| m.uv.clone().expect("graded patterns")).collect()
}

/// Patterns in centimetres grade as the same patterns in metres: every panel relative to its
/// source pattern, the same stretch and seams, the output's texture coordinates back in
/// centimetres, and a warning that says so (read as metres, no panel would grade from its
/// source pattern).
#[test]
fn patterns_in_centimetres_grade_as_the_same_patterns_in_metres() {
    let metres = job(&garment_with_uv_unit("a-line-skirt", 1.0));
    let centimetres = job(&garment_with_uv_unit("a-line-skirt", 100.0));
    let (m, c) = (metres.report.garments[0].patterns.as_ref().expect("patterns"), centimetres.report.garments[0].patterns.as_ref().expect("patterns"));
    assert!(m.panels.iter().all(|p| p.relative_to_source), "the metre patterns grade from their source");
    assert_eq!(c.panels.iter().filter(|p| p.relative_to_source).count(), m.panels.len(), "every centimetre panel grades from its source");
    assert!((c.l2_stretch_max - m.l2_stretch_max).abs() < 1e-4, "{} against {}", c.l2_stretch_max, m.l2_stretch_max);
    assert!((c.seam_length_mismatch_mm_max - m.seam_length_mismatch_mm_max).abs() < 0.05);
    let (tm, tc) = (texture_coordinates(&metres.glb), texture_coordinates(&centimetres.glb));
    let worst = tm.iter().zip(&tc).map(|(a, b)| (*a * 100.0 - *b).length()).fold(0.0f32, f32::max);
    assert!(worst < 0.05, "output texture coordinates in centimetres: {worst} cm off");
    assert!(metres.report.warnings.iter().all(|w| !w.contains("texture coordinates")), "{:?}", metres.report.warnings);
    assert!(centimetres.report.warnings.iter().any(|w| w.contains("in centimetres")), "{:?}", centimetres.report.warnings);
}
