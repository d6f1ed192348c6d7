//! Any rigged character as the target (issue 6): a shipped garment transferred from the
//! shipped woman onto a re-triangulated copy of the shipped man whose joints carry Mixamo
//! names. The copy is generated here, deterministically: a seeded share of the man's quad
//! diagonals flipped, a share of the triangles split at their centroid, vertices shuffled,
//! so it has another vertex count, order and triangulation, and is matched to the woman's
//! game_engine rig through the canonical humanoid only.

use std::collections::HashSet;
use std::ops::ControlFlow;
use std::path::Path;

use glam::{DQuat, DVec3, Vec3};
use regrade_core::character::SkinWeights;
use regrade_core::skeleton::{match_rest_pose, posed_character, HumanoidMap};
use regrade_core::{Skeleton, TriMesh};
use regrade_formats::{read_character, write_glb, GlbMaterial, GlbMesh, GlbScene, GlbSkeleton, GlbSkinWeights};
use regrade_job::{run_job, BoneMatchingReport, JobInput, JobOptions, JobOutput};
use serde_json::{json, Value};

fn public(file: &str) -> Vec<u8> {
    std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../public").join(file)).expect("shipped file")
}

fn lcg(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The Mixamo name of a game_engine (UE mannequin) joint, written out here independently
/// of the core's tables; joints Mixamo has no counterpart for keep their name in the
/// `mixamorig:` namespace.
fn mixamo_name(ue: &str) -> String {
    let side = |s: &str| if s.ends_with("_l") { "Left" } else { "Right" };
    let name = match ue {
        "pelvis" => "Hips".to_string(),
        "spine_01" => "Spine".into(),
        "spine_02" => "Spine1".into(),
        "spine_03" => "Spine2".into(),
        "neck_01" => "Neck".into(),
        "head" => "Head".into(),
        s if s.starts_with("clavicle_") => format!("{}Shoulder", side(s)),
        s if s.starts_with("upperarm_") => format!("{}Arm", side(s)),
        s if s.starts_with("lowerarm_") => format!("{}ForeArm", side(s)),
        s if s.starts_with("hand_") => format!("{}Hand", side(s)),
        s if s.starts_with("thigh_") => format!("{}UpLeg", side(s)),
        s if s.starts_with("calf_") => format!("{}Leg", side(s)),
        s if s.starts_with("foot_") => format!("{}Foot", side(s)),
        s if s.starts_with("ball_") => format!("{}ToeBase", side(s)),
        other => other.to_string(),
    };
    format!("mixamorig:{name}")
}

/// The four largest of a blend of influences, normalised.
fn blend(parts: &[(&SkinWeights, f32)]) -> SkinWeights {
    let mut acc: Vec<(u16, f32)> = Vec::new();
    for (w, f) in parts {
        for &(j, x) in w.iter().filter(|e| e.1 > 0.0) {
            match acc.iter_mut().find(|e| e.0 == j) {
                Some(e) => e.1 += f * x,
                None => acc.push((j, f * x)),
            }
        }
    }
    acc.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    acc.truncate(4);
    let total: f32 = acc.iter().map(|e| e.1).sum();
    std::array::from_fn(|k| acc.get(k).map_or((0, 0.0), |&(j, x)| (j, x / total)))
}

/// Re-triangulates a closed body: flips a share of the diagonals between nearly coplanar
/// triangle pairs (MakeHuman's quads), splits a share of the triangles at their centroid,
/// then shuffles the vertices and triangles. The surface stays closed and 2-manifold.
fn remesh(body: &TriMesh, weights: &[SkinWeights], seed: u64) -> (TriMesh, Vec<SkinWeights>) {
    let mut rng = lcg(seed);
    let mut positions = body.positions.clone();
    let mut weights = weights.to_vec();
    let mut triangles = body.triangles.clone();
    let normal = |p: &[Vec3], t: [u32; 3]| {
        let [a, b, c] = t.map(|i| p[i as usize]);
        (b - a).cross(c - a).normalize_or_zero()
    };
    // Directed edge → triangle.
    let mut edge_of = std::collections::HashMap::new();
    for (i, t) in triangles.iter().enumerate() {
        for k in 0..3 {
            edge_of.insert((t[k], t[(k + 1) % 3]), i);
        }
    }
    let mut edges: HashSet<(u32, u32)> = edge_of.keys().map(|&(a, b)| (a.min(b), a.max(b))).collect();
    let mut touched = vec![false; triangles.len()];
    let mut flips = 0;
    for i in 0..triangles.len() {
        if touched[i] || rng() < 0.5 {
            continue;
        }
        let t1 = triangles[i];
        for k in 0..3 {
            let (a, b, c) = (t1[k], t1[(k + 1) % 3], t1[(k + 2) % 3]);
            let Some(&j) = edge_of.get(&(b, a)) else { continue };
            if touched[j] {
                continue;
            }
            let t2 = triangles[j];
            let d = *t2.iter().find(|&&v| v != a && v != b).expect("a triangle of three vertices");
            if edges.contains(&(c.min(d), c.max(d))) || normal(&positions, t1).dot(normal(&positions, t2)) < 0.985 {
                continue;
            }
            // Quad a, d, b, c counter-clockwise: the new diagonal c–d.
            let (n1, n2) = ([a, d, c], [d, b, c]);
            if normal(&positions, n1).dot(normal(&positions, t1)) < 0.9 || normal(&positions, n2).dot(normal(&positions, t1)) < 0.9 {
                continue;
            }
            triangles[i] = n1;
            triangles[j] = n2;
            edges.remove(&(a.min(b), a.max(b)));
            edges.insert((c.min(d), c.max(d)));
            touched[i] = true;
            touched[j] = true;
            flips += 1;
            break;
        }
    }
    let mut split = Vec::new();
    for t in triangles {
        if rng() < 0.3 {
            let centre = positions.len() as u32;
            let [a, b, c] = t;
            positions.push((positions[a as usize] + positions[b as usize] + positions[c as usize]) / 3.0);
            let third = 1.0 / 3.0;
            weights.push(blend(&[(&weights[a as usize], third), (&weights[b as usize], third), (&weights[c as usize], third)]));
            split.extend([[a, b, centre], [b, c, centre], [c, a, centre]]);
        } else {
            split.push(t);
        }
    }
    // Shuffle: new index of each vertex, and the triangle order.
    let mut order: Vec<u32> = (0..positions.len() as u32).collect();
    for i in (1..order.len()).rev() {
        order.swap(i, (rng() * (i + 1) as f64) as usize % (i + 1));
    }
    let mut new_positions = vec![Vec3::ZERO; positions.len()];
    let mut new_weights = vec![[(0u16, 0.0f32); 4]; positions.len()];
    for (old, &new) in order.iter().enumerate() {
        new_positions[new as usize] = positions[old];
        new_weights[new as usize] = weights[old];
    }
    let mut new_triangles: Vec<[u32; 3]> = split.iter().map(|t| t.map(|v| order[v as usize])).collect();
    for i in (1..new_triangles.len()).rev() {
        new_triangles.swap(i, (rng() * (i + 1) as f64) as usize % (i + 1));
    }
    assert!(flips > 1000, "{flips} diagonals flipped");
    (TriMesh::new(new_positions, new_triangles), new_weights)
}

fn vertex_normals(mesh: &TriMesh) -> Vec<Vec3> {
    let positions: Vec<glam::DVec3> = mesh.positions.iter().map(|p| p.as_dvec3()).collect();
    regrade_core::mesh::vertex_normals(&positions, &mesh.triangles, glam::DVec3::Y).iter().map(|n| n.as_vec3()).collect()
}

/// A character as a `.glb`: its body skinned to its skeleton (joints renamed by `rename`).
fn character_glb(body: &TriMesh, weights: &[SkinWeights], skeleton: &Skeleton, rename: impl Fn(&str) -> String) -> Vec<u8> {
    let joints: Vec<(String, Option<usize>, Vec3)> = skeleton.joints.iter().map(|j| (rename(&j.name), j.parent, j.position)).collect();
    write_glb(&GlbScene {
        name: "generated".into(),
        skeleton: Some(GlbSkeleton::from_world_heads("Armature", &joints)),
        meshes: vec![GlbMesh {
            name: "Body".into(),
            positions: body.positions.clone(),
            normals: vertex_normals(body),
            uvs: None,
            skin: Some(GlbSkinWeights { joints: weights.iter().map(|w| w.map(|e| e.0)).collect(), weights: weights.iter().map(|w| w.map(|e| e.1)).collect() }),
            triangles: body.triangles.clone(),
            material: GlbMaterial::default(),
            extras: None,
            node_extras: None,
        }],
        ..GlbScene::default()
    })
    .expect("the generated character writes")
}

/// VRM's humanoid bone name of a game_engine joint, written out here independently of the
/// core's tables.
fn vrm_bone(ue: &str) -> Option<String> {
    let side = |s: &str| if s.ends_with("_l") { "left" } else { "right" };
    Some(match ue {
        "pelvis" => "hips".to_string(),
        "spine_01" => "spine".into(),
        "spine_02" => "chest".into(),
        "spine_03" => "upperChest".into(),
        "neck_01" => "neck".into(),
        "head" => "head".into(),
        s if s.starts_with("clavicle_") => format!("{}Shoulder", side(s)),
        s if s.starts_with("upperarm_") => format!("{}UpperArm", side(s)),
        s if s.starts_with("lowerarm_") => format!("{}LowerArm", side(s)),
        s if s.starts_with("hand_") => format!("{}Hand", side(s)),
        s if s.starts_with("thigh_") => format!("{}UpperLeg", side(s)),
        s if s.starts_with("calf_") => format!("{}LowerLeg", side(s)),
        s if s.starts_with("foot_") => format!("{}Foot", side(s)),
        s if s.starts_with("ball_") => format!("{}Toes", side(s)),
        _ => return None,
    })
}

/// The man as a VRM 0.x avatar: turned to face −Z as VRM 0.x avatars do, joints renamed
/// `J_Bip_…` (names no built-in convention knows), the `VRM` humanoid extension naming the
/// bones by node.
fn vrm0_man() -> Vec<u8> {
    let man = read_character(&public("characters/man.glb")).unwrap();
    let rename = |n: &str| format!("J_Bip_{n}");
    let turn = |p: Vec3| Vec3::new(-p.x, p.y, -p.z);
    let mut body = man.character.body.clone();
    body.positions.iter_mut().for_each(|p| *p = turn(*p));
    let mut skeleton = man.character.skeleton.clone();
    skeleton.joints.iter_mut().for_each(|j| j.position = turn(j.position));
    let glb = character_glb(&body, man.character.skin_weights.as_ref().unwrap(), &skeleton, rename);
    let word = |at: usize| u32::from_le_bytes(glb[at..at + 4].try_into().unwrap()) as usize;
    let json_length = word(12);
    let mut json: Value = serde_json::from_slice(&glb[20..20 + json_length]).unwrap();
    let nodes: Vec<String> = json["nodes"].as_array().unwrap().iter().map(|n| n["name"].as_str().unwrap_or("").to_string()).collect();
    let mut bones = Vec::new();
    for joint in &man.character.skeleton.joints {
        if let Some(bone) = vrm_bone(&joint.name) {
            let node = nodes.iter().position(|n| *n == rename(&joint.name)).unwrap();
            bones.push(json!({ "bone": bone, "node": node }));
        }
    }
    json["extensionsUsed"] = json!(["VRM"]);
    json["extensions"] = json!({ "VRM": { "specVersion": "0.0", "humanoid": { "humanBones": bones } } });
    let mut text = serde_json::to_vec(&json).unwrap();
    while text.len() % 4 != 0 {
        text.push(b' ');
    }
    let bin = &glb[20 + json_length..];
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&((20 + text.len() + bin.len()) as u32).to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&text);
    out.extend_from_slice(bin);
    out
}

/// The man re-triangulated, with Mixamo joint names, as a `.glb`.
fn remeshed_mixamo_man() -> (Vec<u8>, usize) {
    let man = read_character(&public("characters/man.glb")).unwrap();
    let (body, weights) = remesh(&man.character.body, man.character.skin_weights.as_ref().unwrap(), 6);
    assert_ne!(body.vertex_count(), man.character.body.vertex_count());
    (character_glb(&body, &weights, &man.character.skeleton, mixamo_name), body.vertex_count())
}

fn job_output(target: &[u8], garment: &str, options: Value) -> JobOutput {
    let source = public("characters/woman.glb");
    let garment = public(garment);
    let garments: [&[u8]; 1] = [&garment];
    let input = JobInput { source: &source, target, garments: &garments };
    let options = JobOptions::from_json(&options).expect("valid options");
    run_job(&input, &options, &mut |_| ControlFlow::Continue(())).expect("the job runs")
}

fn job(target: &[u8], garment: &str, options: Value) -> (Value, Vec<u8>) {
    let out = job_output(target, garment, options);
    (serde_json::to_value(&out.report).expect("the report as JSON"), out.glb)
}

#[test]
fn a_line_skirt_onto_a_remeshed_mixamo_man_matches_the_same_topology_transfer() {
    let options = json!({ "patterns": false, "baselines": false });
    let man = public("characters/man.glb");
    let identity_output = job_output(&man, "garments/a-line-skirt.glb", options.clone());
    let identity = serde_json::to_value(&identity_output.report).expect("the report as JSON");
    let (driven, _) = job(&man, "garments/a-line-skirt.glb", json!({ "patterns": false, "baselines": false, "correspondence": "skeleton_driven" }));
    // The same man as a VRM 0.x avatar facing −Z: the file's humanoid extension names the
    // bones, the rigid placement turns him, and the result is the original one turned.
    let vrm_output = job_output(&vrm0_man(), "garments/a-line-skirt.glb", options.clone());
    let vrm = &vrm_output.report;
    let humanoid = BoneMatchingReport::Humanoid { source_convention: "ue_mannequin".into(), target_convention: "vrm".into() };
    assert_eq!(vrm.bone_matching, humanoid);
    assert!(!vrm.rest_pose.reposed, "turned as a whole is the same pose");
    assert_eq!(vrm.garments[0].metrics.penetrating_vertices, 0);
    let turned_back: Vec<Vec3> = vrm_output.garments[0].positions.iter().map(|p| Vec3::new(-p.x, p.y, -p.z)).collect();
    let gap = mean_distance(&turned_back, &identity_output.garments[0].positions) * 1000.0;
    eprintln!("VRM 0.x man facing −Z: the result turned back is {gap:.3} mm from the original man's");
    assert!(gap < 1.0, "{gap} mm");
    // Measured in its own facing, the turned man wears the same design as the original man.
    let (turned, original) = (vrm.garments[0].metrics.normal_deviation_deg.mean, identity_output.report.garments[0].metrics.normal_deviation_deg.mean);
    assert!((turned - original).abs() < 0.2, "{turned}° on the turned man against {original}°");
    let (remeshed_glb, vertices) = remeshed_mixamo_man();
    let (other, glb) = job(&remeshed_glb, "garments/a-line-skirt.glb", options);
    let (identity, driven, remeshed) = (&identity["garments"][0], &driven["garments"][0], &other["garments"][0]);
    let deviation = |g: &Value| g["normal_deviation_deg"]["mean"].as_f64().unwrap();
    eprintln!(
        "a-line skirt, woman → man: identity {:.3}° ({} inside), skeleton-driven {:.3}° ({} inside); remeshed Mixamo man ({vertices} vertices) {:.3}° ({} inside)",
        deviation(identity),
        identity["penetrating_vertices"],
        deviation(driven),
        driven["penetrating_vertices"],
        deviation(remeshed),
        remeshed["penetrating_vertices"]
    );
    assert_eq!(other["bone_matching"]["target_convention"], "mixamo");
    assert!(other["target"]["triangles"].as_u64().unwrap() > 26756, "the remeshed body was read");
    assert_eq!(remeshed["penetrating_vertices"], 0);
    // Within 10 % of the same-topology transfer, with the identity and with the same
    // (skeleton-driven) correspondence on the original mesh.
    assert!(deviation(remeshed) <= 1.10 * deviation(identity), "{} vs {}", deviation(remeshed), deviation(identity));
    assert!((deviation(remeshed) - deviation(driven)).abs() <= 0.10 * deviation(driven), "{} vs {}", deviation(remeshed), deviation(driven));
    // The output is skinned to the Mixamo-named skeleton of the remeshed man.
    let graded = regrade_formats::read_gltf(&glb).unwrap();
    assert!(graded.skins[0].joint_names.iter().any(|n| n == "mixamorig:LeftUpLeg"));
    assert!(graded.meshes[0].influences.is_some());
}

/// The man with his arms raised to the horizontal (a T-pose), by linear blend skinning.
fn t_posed_man() -> (Vec<u8>, f64) {
    let man = read_character(&public("characters/man.glb")).unwrap().character;
    let joint = |name: &str| man.skeleton.joint_index(name).unwrap();
    let mut rotations = vec![DQuat::IDENTITY; man.skeleton.joints.len()];
    let mut raised = 0.0f64;
    for (upper, lower, side) in [("upperarm_l", "lowerarm_l", 1.0), ("upperarm_r", "lowerarm_r", -1.0)] {
        let arm = (man.skeleton.joints[joint(lower)].position - man.skeleton.joints[joint(upper)].position).as_dvec3().normalize();
        let horizontal = DVec3::new(side * arm.x.abs().max(1e-3), 0.0, arm.z).normalize();
        rotations[joint(upper)] = DQuat::from_rotation_arc(arm, horizontal);
        raised = raised.max(arm.angle_between(horizontal).to_degrees());
    }
    let (posed, _) = posed_character(&man, &rotations).unwrap();
    (character_glb(&posed.body, posed.skin_weights.as_ref().unwrap(), &posed.skeleton, str::to_owned), raised)
}

fn mean_distance(a: &[Vec3], b: &[Vec3]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x.distance(*y) as f64).sum::<f64>() / a.len() as f64
}

#[test]
fn a_t_posed_target_is_reposed_for_the_transfer_and_the_result_posed_back() {
    // The shipped characters share one rest pose: none is re-posed against the woman.
    let woman = read_character(&public("characters/woman.glb")).unwrap().character;
    for name in ["man", "girl", "fat-man", "heavy-man", "pregnant-woman", "short-stocky-woman", "tall-thin-woman"] {
        let other = read_character(&public(&format!("characters/{name}.glb"))).unwrap().character;
        let change = match_rest_pose(&woman, &other, &HumanoidMap::default()).map(|(_, c)| c.upper_arm_degrees);
        assert!(change.is_none(), "{name} is in the woman's rest pose: {change:?}");
    }
    let options = json!({ "patterns": false, "baselines": false });
    let (t_man, raised) = t_posed_man();
    let a_pose = job_output(&public("characters/man.glb"), "garments/tunic.glb", options.clone());
    let reposed = job_output(&t_man, "garments/tunic.glb", options);
    let as_is = job_output(&t_man, "garments/tunic.glb", json!({ "patterns": false, "baselines": false, "match_rest_pose": false }));
    let rest_pose = &reposed.report.rest_pose;
    assert!(rest_pose.reposed, "{rest_pose:?}");
    assert!(!a_pose.report.rest_pose.reposed);
    assert!(!as_is.report.rest_pose.reposed);
    let degrees = rest_pose.upper_arm_degrees.expect("the arm angles")[0];
    assert!((degrees - raised).abs() < 10.0, "{degrees}° measured, arms raised by {raised}°");
    let with = mean_distance(&reposed.garments[0].positions, &a_pose.garments[0].positions) * 1000.0;
    let without = mean_distance(&as_is.garments[0].positions, &a_pose.garments[0].positions) * 1000.0;
    let deviation = |o: &JobOutput| o.report.garments[0].metrics.normal_deviation_deg.mean;
    eprintln!(
        "tunic onto the man T-posed (arms up {raised:.1}°): re-posed {with:.2} mm from the A-pose result ({:.3}° vs {:.3}°, {} inside); not re-posed {without:.2} mm ({:.3}°, {} inside)",
        deviation(&reposed),
        deviation(&a_pose),
        reposed.report.garments[0].metrics.penetrating_vertices,
        deviation(&as_is),
        as_is.report.garments[0].metrics.penetrating_vertices
    );
    assert_eq!(reposed.report.garments[0].metrics.penetrating_vertices, 0);
    assert!(with < 3.0 && with < without, "re-posing brings the result back to the A-pose one: {with} vs {without} mm");
}

/// The man with his arms lowered by `degrees` towards his sides (hands at the thighs).
fn arms_lowered_man(degrees: f64) -> Vec<u8> {
    let man = read_character(&public("characters/man.glb")).unwrap().character;
    let joint = |name: &str| man.skeleton.joint_index(name).unwrap();
    let mut rotations = vec![DQuat::IDENTITY; man.skeleton.joints.len()];
    for (upper, side) in [("upperarm_l", 1.0), ("upperarm_r", -1.0)] {
        rotations[joint(upper)] = DQuat::from_rotation_z(-side * degrees.to_radians());
    }
    let (posed, _) = posed_character(&man, &rotations).unwrap();
    character_glb(&posed.body, posed.skin_weights.as_ref().unwrap(), &posed.skeleton, str::to_owned)
}

/// A target whose arms hang closer to its sides than the source's (the man's lowered by 34°):
/// re-posed for the transfer, the arms are turned out, and posed back, the hands come back
/// into the dress's skirt (4 vertices inside, 14 edges through the body, 14 body edges through
/// the dress without the settling). The posed-back result is settled on the target in its own
/// pose: nothing inside, no edge through, no body edge through, the normal deviation kept.
#[test]
fn a_result_posed_back_into_the_body_is_settled_on_it() {
    let target = arms_lowered_man(34.0);
    let options = json!({ "patterns": false, "baselines": false });
    let out = job_output(&target, "garments/dress.glb", options);
    assert!(out.report.rest_pose.reposed, "{:?}", out.report.rest_pose);
    assert!(out.report.rest_pose.note.as_deref().is_some_and(|n| n.contains("settled")), "{:?}", out.report.rest_pose);
    assert!(out.report.warnings.iter().any(|w| w.contains("settled on the target")), "{:?}", out.report.warnings);
    let m = &out.report.garments[0].metrics;
    eprintln!(
        "dress onto the man with lowered arms: {} inside, {} edges through, {} body edges through, ND {:.2}°",
        m.penetrating_vertices, m.intersecting_edges, m.body_edges_through, m.normal_deviation_deg.mean
    );
    assert_eq!((m.penetrating_vertices, m.intersecting_edges, m.body_edges_through), (0, 0, 0));
    assert!(m.normal_deviation_deg.mean < 5.5, "{}", m.normal_deviation_deg.mean);
}

#[test]
fn a_rig_no_convention_names_is_a_clear_skeleton_mismatch() {
    let man = read_character(&public("characters/man.glb")).unwrap().character;
    let names: Vec<String> = man.skeleton.joints.iter().map(|j| j.name.clone()).collect();
    let anonymous = character_glb(&man.body, man.skin_weights.as_ref().unwrap(), &man.skeleton, |name| {
        format!("bone_{}", names.iter().position(|n| n == name).unwrap())
    });
    let source = public("characters/woman.glb");
    let garment = public("garments/a-line-skirt.glb");
    let garments: [&[u8]; 1] = [&garment];
    let input = JobInput { source: &source, target: &anonymous, garments: &garments };
    let e = run_job(&input, &JobOptions::default(), &mut |_| ControlFlow::Continue(())).unwrap_err();
    let message = e.to_string();
    assert_eq!(e.code(), "skeleton_mismatch", "{message}");
    for bone in ["hips", "spine", "leftUpperLeg", "rightLowerArm", "bone_map"] {
        assert!(message.contains(bone), "{message}");
    }
    assert!(message.contains("target"), "{message}");
    let bad = JobOptions::from_json(&json!({ "bone_map": { "bone_3": "leftKnee" } })).unwrap_err();
    assert_eq!(bad.code(), "bad_option");
    assert!(bad.to_string().contains("leftKnee"), "{bad}");
}

/// The man's body as characters in the wild come (#20): `holes` cuts five 3 cm holes where
/// the dress covers him; `shells` splits him at the waist into two open pieces that overlap
/// by 4 cm (the lower one's copies there 1.5 mm inside the upper one's); `fins` adds 40
/// triangles that hang into the body from torso edges, making those edges non-manifold.
fn man_in_the_wild(kind: &str) -> Vec<u8> {
    let man = read_character(&public("characters/man.glb")).unwrap();
    let (mut body, mut weights) = (man.character.body.clone(), man.character.skin_weights.clone().unwrap());
    let normals = vertex_normals(&body);
    let height = |v: u32| body.positions[v as usize].y;
    let (low, high) = body.positions.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(l, h), p| (l.min(p.y), h.max(p.y)));
    let waist = low + 0.6 * (high - low);
    let mut next = lcg(11);
    // Torso vertices at dress height, front and back.
    let torso: Vec<u32> = (0..body.vertex_count() as u32).filter(|&v| (height(v) - waist).abs() < 0.15 && body.positions[v as usize].x.abs() < 0.12).collect();
    match kind {
        "holes" => {
            let centres: Vec<Vec3> = (0..5).map(|_| body.positions[torso[(next() * torso.len() as f64) as usize] as usize]).collect();
            body.triangles.retain(|t| {
                let c = t.iter().map(|&v| body.positions[v as usize]).sum::<Vec3>() / 3.0;
                centres.iter().all(|h| h.distance(c) > 0.015)
            });
        }
        "shells" => {
            let upper: Vec<[u32; 3]> = body.triangles.iter().copied().filter(|t| t.iter().any(|&v| height(v) > waist - 0.02)).collect();
            let lower: Vec<[u32; 3]> = body.triangles.iter().copied().filter(|t| t.iter().any(|&v| height(v) < waist + 0.02)).collect();
            let in_upper: HashSet<u32> = upper.iter().flatten().copied().collect();
            let mut copy_of = std::collections::HashMap::new();
            let lower: Vec<[u32; 3]> = lower
                .iter()
                .map(|t| {
                    t.map(|v| {
                        if !in_upper.contains(&v) {
                            return v;
                        }
                        *copy_of.entry(v).or_insert_with(|| {
                            body.positions.push(body.positions[v as usize] - normals[v as usize] * 0.0015);
                            weights.push(weights[v as usize]);
                            body.positions.len() as u32 - 1
                        })
                    })
                })
                .collect();
            body.triangles = upper.into_iter().chain(lower).collect();
        }
        "fins" => {
            let on_torso: HashSet<u32> = torso.iter().copied().collect();
            let edges: Vec<[u32; 2]> = body.triangles.iter().filter(|t| t.iter().all(|v| on_torso.contains(v))).map(|t| [t[0], t[1]]).collect();
            for k in 0..40 {
                let [a, b] = edges[k * edges.len() / 40];
                let tip = 0.5 * (body.positions[a as usize] + body.positions[b as usize]) - normals[a as usize] * 0.01;
                body.positions.push(tip);
                weights.push(weights[a as usize]);
                body.triangles.push([b, a, body.positions.len() as u32 - 1]);
            }
        }
        _ => unreachable!("{kind}"),
    }
    character_glb(&body, &weights, &man.character.skeleton, |n| n.to_string())
}

/// The dress onto the man with holes, as overlapping shells and with non-manifold fins:
/// every job runs, ends with no dress vertex inside him and no dress edge through his skin
/// (both counted by winding number and on the body as given), and keeps the design as well
/// as on the shipped man (normal deviation within 1° of it).
#[test]
fn the_dress_onto_open_overlapping_and_non_manifold_bodies_is_intersection_free() {
    let options = json!({ "patterns": false, "baselines": false });
    let (plain, _) = job(&public("characters/man.glb"), "garments/dress.glb", options.clone());
    let plain_deviation = plain["garments"][0]["normal_deviation_deg"]["mean"].as_f64().unwrap();
    for kind in ["holes", "shells", "fins"] {
        let (report, _) = job(&man_in_the_wild(kind), "garments/dress.glb", options.clone());
        let g = &report["garments"][0];
        let deviation = g["normal_deviation_deg"]["mean"].as_f64().unwrap();
        if kind == "fins" {
            assert!(report["warnings"].to_string().contains("40 edges shared by more than two triangles"), "{}", report["warnings"]);
        }
        eprintln!("{kind}: inside {}, edges {}, {deviation:.2}° (shipped man {plain_deviation:.2}°), warnings {}", g["penetrating_vertices"], g["intersecting_edges"], report["warnings"]);
        assert_eq!((g["penetrating_vertices"].as_u64(), g["intersecting_edges"].as_u64()), (Some(0), Some(0)), "{kind}");
        assert!(deviation < plain_deviation + 1.0, "{kind}: {deviation}° against {plain_deviation}°");
    }
}

/// The man wound inward as a whole, or with a third of his faces reversed (as a modelling
/// tool can leave them): the same transfer as onto him wound outward, and a warning that says
/// what was turned.
#[test]
fn a_body_wound_inward_or_in_part_is_read_turned_outward() {
    let options = json!({ "patterns": false, "baselines": false });
    let man = read_character(&public("characters/man.glb")).unwrap();
    let weights = man.character.skin_weights.clone().unwrap();
    let wound = |every: usize| {
        let mut body = man.character.body.clone();
        for (_, t) in body.triangles.iter_mut().enumerate().filter(|(i, _)| i % every == 0) {
            t.swap(1, 2);
        }
        character_glb(&body, &weights, &man.character.skeleton, |n| n.to_string())
    };
    let outward = job_output(&character_glb(&man.character.body, &weights, &man.character.skeleton, |n| n.to_string()), "garments/dress.glb", options.clone());
    for (what, every, says) in [("inward", 1, "wound inward"), ("in part", 3, "wound against their neighbours")] {
        let out = job_output(&wound(every), "garments/dress.glb", options.clone());
        let (a, b) = (&outward.garments[0].positions, &out.garments[0].positions);
        let worst = a.iter().zip(b).map(|(p, q)| p.distance(*q)).fold(0.0f32, f32::max);
        assert!(worst < 1e-4, "{what}: {:.3} mm from the result onto him wound outward", worst * 1000.0);
        let m = &out.report.garments[0].metrics;
        assert_eq!((m.penetrating_vertices, m.intersecting_edges, m.body_edges_through), (0, 0, 0), "{what}");
        assert!(out.report.warnings.iter().any(|w| w.contains("the target body") && w.contains(says)), "{what}: {:?}", out.report.warnings);
    }
}
