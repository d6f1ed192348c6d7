//! Same-topology pairs: the skeleton-driven correspondence (a registration of the source
//! body onto the target, `correspondence::registration`) against the barycentric identity,
//! at the skin points the transfer uses (the reference points of four shipped garments on
//! the shipped woman), on six shipped targets.
//!
//! What was measured (mean / p95 / max mm, woman → man, girl, fat-man, pregnant-woman,
//! heavy-man, tall-thin-woman): rays from the bone frames, as ALGORITHM.md first proposed,
//! 28 / 57 / 305, 13 / 39 / 101, 34 / 86 / 555, 4.6 / 27 / 97, 25 / 54 / 574, 12 / 33 / 159;
//! the registration 25 / 56 / 74, 14 / 36 / 115, 23 / 55 / 85, 4.0 / 28 / 64, 21 / 55 / 70,
//! 13 / 34 / 46. Neither is within 5 mm on pairs whose proportions differ, because the
//! identity itself does not keep the parameter along the bones: MakeHuman's morphs move
//! skin along the bones by 22, 9.5, 21, 2.7, 18 and 10 mm on average (printed below), and
//! any correspondence that maps by bone parameter inherits that. The test holds the
//! registration to what it can do: within 5 mm where the identity keeps bone parameters
//! (the pregnant woman), within that along-bone shift plus 8 mm elsewhere, and no point on
//! the wrong limb (every point within 12 cm).

use std::path::Path;

use glam::DVec3;
use regrade_core::correspondence::{Correspondence, SameTopology, SkeletonDriven};
use regrade_core::skeleton::{matched_bones, BoneOptions};
use regrade_core::spatial::Bvh;
use regrade_core::transfer::reference_points::{reference_points, ReferenceOptions, ReferenceSurface};
use regrade_core::transfer::INTERNAL_PER_METRE;
use regrade_formats::{read_character, read_gltf};

fn public(file: &str) -> Vec<u8> {
    std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../public").join(file)).expect("shipped file")
}

#[test]
fn skeleton_driven_agrees_with_the_identity_at_the_skin() {
    let scale = INTERNAL_PER_METRE;
    let woman = read_character(&public("characters/woman.glb")).unwrap().character;
    let source_positions: Vec<DVec3> = woman.body.positions.iter().map(|p| p.as_dvec3() * scale).collect();
    let source_bvh = Bvh::new(source_positions.clone(), woman.body.triangles.clone());
    let garments: Vec<Vec<DVec3>> = ["a-line-skirt", "trousers", "dress", "tunic"]
        .iter()
        .map(|g| read_gltf(&public(&format!("garments/{g}.glb"))).unwrap().meshes[0].mesh.positions.iter().map(|p| p.as_dvec3() * scale).collect())
        .collect();
    for target_file in ["man", "girl", "fat-man", "pregnant-woman", "heavy-man", "tall-thin-woman"] {
        let target = read_character(&public(&format!("characters/{target_file}.glb"))).unwrap().character;
        let bones = matched_bones(&woman.skeleton, &target.skeleton, &BoneOptions::default(), scale).unwrap();
        let target_positions: Vec<DVec3> = target.body.positions.iter().map(|p| p.as_dvec3() * scale).collect();
        let identity = SameTopology { target_positions: target_positions.clone(), triangles: target.body.triangles.clone(), target_bones: bones.target.clone() };
        let driven = SkeletonDriven::new(&source_positions, &woman.body.triangles, &bones.source.bones, &bones.target, Bvh::new(target_positions, target.body.triangles.clone()));
        let mut distances = Vec::new();
        let mut along_shift = 0.0;
        for points in &garments {
            let surface = ReferenceSurface { bvh: &source_bvh, body_triangles: woman.body.triangle_count() };
            for r in reference_points(points, &surface, &bones.source, &ReferenceOptions::default()).unwrap().iter().flat_map(|v| &v.refs) {
                let truth = identity.skin_point(&r.skin);
                distances.push(driven.skin_point(&r.skin).distance(truth) / scale * 1000.0);
                let (source_bone, target_bone) = (&bones.source.bones[r.bone], &bones.target[r.bone]);
                let tau_source = (r.skin.position - source_bone.head).dot(source_bone.direction()) / source_bone.length();
                let tau_identity = (truth - target_bone.head).dot(target_bone.direction()) / target_bone.length();
                along_shift += (tau_identity - tau_source).abs() * target_bone.length() / scale * 1000.0;
            }
        }
        distances.sort_by(f64::total_cmp);
        let count = distances.len() as f64;
        let mean = distances.iter().sum::<f64>() / count;
        let along_shift = along_shift / count;
        let at = |q: f64| distances[((distances.len() - 1) as f64 * q) as usize];
        eprintln!(
            "woman → {target_file}: |identity − skeleton-driven| at the skin: mean {mean:.2} mm, median {:.2}, p95 {:.2}, max {:.2} ({} points); the identity's own along-bone shift {along_shift:.2} mm",
            at(0.5),
            at(0.95),
            at(1.0),
            distances.len()
        );
        if along_shift < 5.0 {
            assert!(mean < 5.0, "{target_file}: mean {mean} mm");
        }
        assert!(mean < along_shift + 8.0, "{target_file}: mean {mean} mm, along-bone shift {along_shift} mm");
        assert!(at(1.0) < 120.0, "{target_file}: max {} mm", at(1.0));
    }
}
