//! Animation-ready output: the graded garment and the target body of the output `.glb`
//! (`include_body`), posed together by linear blend skinning of the file's own skins
//! with the same joint rotations (a walking stride, arms raised), stay apart: the share
//! of garment vertices inside the posed body and how deep they are, measured here.

use std::ops::ControlFlow;
use std::path::Path;

use glam::{DQuat, Vec3};
use regrade_core::metrics::penetrating_vertices;
use regrade_core::skeleton::{joint_matrices, skin_points};
use regrade_core::spatial::Bvh;
use regrade_core::{Joint, Skeleton};
use regrade_formats::read_gltf;
use regrade_job::{run_job, JobInput, JobOptions};
use serde_json::json;

fn public(file: &str) -> Vec<u8> {
    std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../public").join(file)).expect("shipped file")
}

/// The job's `.glb` with the body: woman → man.
fn graded(garment: &str) -> Vec<u8> {
    let (source, target, garment) = (public("characters/woman.glb"), public("characters/man.glb"), public(garment));
    let garments: [&[u8]; 1] = [&garment];
    let options = JobOptions::from_json(&json!({ "patterns": false, "baselines": false, "include_body": true })).unwrap();
    run_job(&JobInput { source: &source, target: &target, garments: &garments }, &options, &mut |_| ControlFlow::Continue(())).expect("the job runs").glb
}

/// Rotations (about each joint, in the rest frame) by joint name, degrees about an axis.
fn pose(skeleton: &Skeleton, turns: &[(&str, Vec3, f64)]) -> Vec<DQuat> {
    let mut rotations = vec![DQuat::IDENTITY; skeleton.joints.len()];
    for &(name, axis, degrees) in turns {
        let j = skeleton.joint_index(name).unwrap_or_else(|| panic!("joint {name}"));
        rotations[j] = DQuat::from_axis_angle(axis.as_dvec3(), degrees.to_radians());
    }
    rotations
}

/// (garment vertices inside the body, share, p95 and max depth in mm, largest body vertex
/// displacement in m) of `glb` posed.
fn posed_penetration(glb: &[u8], turns: &[(&str, Vec3, f64)]) -> (usize, f64, f64, f64, f64) {
    let scene = read_gltf(glb).unwrap();
    let skin = &scene.skins[0];
    let skeleton = Skeleton {
        joints: (0..skin.joint_names.len()).map(|j| Joint { name: skin.joint_names[j].clone(), parent: skin.parents[j], position: skin.bind_positions[j] }).collect(),
        declared_humanoid: None,
    };
    let matrices = joint_matrices(&skeleton, &pose(&skeleton, turns));
    let (body, garment) = (&scene.meshes[0], &scene.meshes[1]);
    let posed_body = skin_points(&body.mesh.positions, body.influences.as_ref().unwrap(), &matrices);
    let posed_garment = skin_points(&garment.mesh.positions, garment.influences.as_ref().unwrap(), &matrices);
    let inside = penetrating_vertices(&posed_body, &body.mesh.triangles, &posed_garment);
    let bvh = Bvh::new(posed_body.iter().map(|p| p.as_dvec3()).collect(), body.mesh.triangles.clone());
    let mut depths: Vec<f64> = inside.iter().map(|&v| bvh.closest_point(posed_garment[v].as_dvec3()).map_or(0.0, |c| c.distance_squared.sqrt() * 1000.0)).collect();
    depths.sort_by(f64::total_cmp);
    let at = |q: f64| if depths.is_empty() { 0.0 } else { depths[((depths.len() - 1) as f64 * q) as usize] };
    let moved = posed_body.iter().zip(&body.mesh.positions).map(|(a, b)| a.distance(*b) as f64).fold(0.0, f64::max);
    (inside.len(), inside.len() as f64 / garment.mesh.vertex_count() as f64, at(0.95), at(1.0), moved)
}

#[test]
fn posed_garments_stay_outside_the_posed_body() {
    let walk: &[(&str, Vec3, f64)] = &[
        ("thigh_l", Vec3::X, -25.0),
        ("thigh_r", Vec3::X, 15.0),
        ("calf_r", Vec3::X, 30.0),
        ("upperarm_l", Vec3::X, 15.0),
        ("upperarm_r", Vec3::X, -15.0),
    ];
    let arms_up: &[(&str, Vec3, f64)] = &[("upperarm_l", Vec3::Z, 80.0), ("upperarm_r", Vec3::Z, -80.0)];
    // Measured (woman → man): 0 garment vertices inside the posed body in every pose below.
    // The tolerance held: at most 0.5 % of the vertices inside, none deeper than 5 mm.
    for (garment, poses) in [("garments/a-line-skirt.glb", vec![("rest", &[][..]), ("walk", walk)]), ("garments/tunic.glb", vec![("arms up", arms_up), ("walk", walk)])] {
        let glb = graded(garment);
        for (name, turns) in poses {
            let (inside, share, p95, max, moved) = posed_penetration(&glb, turns);
            eprintln!("{garment} on the man, {name}: body moved up to {:.0} mm; {inside} garment vertices inside ({:.2} %), depth p95 {p95:.1} mm, max {max:.1} mm", moved * 1000.0, share * 100.0);
            if turns.is_empty() {
                assert_eq!(inside, 0, "at rest the output has no garment vertex inside the body");
            } else {
                assert!(moved > 0.1, "{name} moves the body ({moved} m)");
            }
            assert!(share <= 0.005 && max <= 5.0, "{garment}, {name}: {inside} inside, max depth {max} mm");
        }
    }
}
