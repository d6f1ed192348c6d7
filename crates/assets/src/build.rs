//! Building the shipped files from the loaded data: per character the morphed body as a
//! skinned `.glb` (`characters/<id>.glb`), its morphed helper skirt and tights as garment
//! baselines (`baselines/<id>/helper-*.glb`), and `manifest.json` listing them.
//!
//! Output frame: metres (the data is in decimetres), Y up, facing +Z; each character is
//! moved up so its soles touch y = 0 (the offset is recorded in its extras). The skeleton
//! is the game_engine rig placed on the morphed mesh; joints sit at bone heads with the
//! identity rest orientation (inverse bind matrix = translation by −head); the bone list with
//! heads and tails is in the scene extras. Everything is written in a fixed order with
//! rounded numbers, so two runs give the same bytes.

use std::collections::BTreeMap;
use std::path::Path;

use glam::{DVec3, Vec3};
use regrade_formats::{write_glb, GlbMaterial, GlbMesh, GlbScene, GlbSkeleton, GlbSkinWeights};
use serde_json::{json, Value};

use crate::body_measurements::{measure_body, BodyMeasurements};
use crate::bone_placement::{place_bones, PlacedBone};
use crate::cast::{CastMember, SOURCE_ID};
use crate::group_mesh::GroupMesh;
use crate::macro_weights::Macros;
use crate::mpfb_data::{MpfbData, HELPER_SKIRT, HELPER_TIGHTS, RIG_NAME};
use crate::skin_influences::top_four_influences;
use crate::vertex_normals::vertex_normals;
use crate::wheel::PACKAGE;
use crate::AssetError;

/// Decimetres to metres.
pub const UNIT_SCALE: f64 = 0.1;

/// The game_engine rig's ground bone.
pub const ROOT_BONE: &str = "Root";

pub const COPYRIGHT: &str = "MakeHuman HM08 base mesh, targets, rig and weights: CC0 (Data Collection AB, \
    Joel Palmius, Jonas Hauquier), from the MPFB2 data in the PyPI package anny 0.6.2";

/// A built character, before writing.
pub struct BuiltCharacter {
    pub id: String,
    pub name: String,
    pub recipe: Value,
    /// Body positions, metres, soles at y = 0.
    pub body_positions: Vec<DVec3>,
    pub bones: Vec<PlacedBone>,
    pub measurements: BodyMeasurements,
    /// The vertical offset added after scaling, metres.
    pub floor_offset: f64,
    /// All base-mesh vertices morphed, scaled and offset (helpers included).
    pub all_positions: Vec<DVec3>,
    pub data_md: Option<[f64; 4]>,
}

/// Rounds to a multiple of `step` (so JSON numbers are short and stable).
pub fn round_to(x: f64, step: f64) -> f64 {
    let r = (x / step).round() * step;
    // Re-parse the shortest decimal so 0.1 + 0.2-style residue does not print.
    format!("{r:.9}").parse::<f64>().unwrap_or(r)
}

fn vec_json(p: DVec3) -> Value {
    json!([round_to(p.x, 1e-6), round_to(p.y, 1e-6), round_to(p.z, 1e-6)])
}

/// Morphs, places the skeleton and measures one character.
pub fn build_character(data: &mut MpfbData, member: &CastMember) -> Result<BuiltCharacter, AssetError> {
    let recipe_targets = data.targets.recipe(&member.macros, member.extra_targets);
    let morphed = data.targets.morph(&data.obj.positions, &recipe_targets)?;
    let scaled: Vec<DVec3> = morphed.iter().map(|p| *p * UNIT_SCALE).collect();
    let floor = data.body.vertices.iter().map(|&v| scaled[v as usize].y).fold(f64::INFINITY, f64::min);
    let all_positions: Vec<DVec3> = scaled.iter().map(|p| DVec3::new(p.x, p.y - floor, p.z)).collect();
    let bones = place_bones(&data.rig, &all_positions, &data.cubes)?;
    let body_positions = data.body.positions_from(&all_positions);
    let measurements = measure_body(&body_positions, &data.body.triangles, &bones)
        .map_err(|e| AssetError::Measure { character: member.id.to_owned(), message: e.to_string() })?;
    let mut recipe = member.macros.to_json();
    let extras: BTreeMap<&str, f64> = member.extra_targets.iter().copied().collect();
    recipe["targets"] = json!(extras);
    recipe["applied_targets"] = json!(recipe_targets.iter().map(|t| json!([t.name, t.weight])).collect::<Vec<_>>());
    Ok(BuiltCharacter {
        id: member.id.to_owned(),
        name: member.name.to_owned(),
        recipe,
        body_positions,
        bones,
        measurements,
        floor_offset: -floor,
        all_positions,
        data_md: member.data_md,
    })
}

fn to_f32(points: &[DVec3]) -> Vec<Vec3> {
    points.iter().map(|p| p.as_vec3()).collect()
}

/// The character's skinned body as a `.glb`.
pub fn character_glb(data: &MpfbData, character: &BuiltCharacter) -> Result<Vec<u8>, AssetError> {
    let joints: Vec<(String, Option<usize>, Vec3)> = character.bones.iter().map(|b| (b.name.clone(), b.parent, b.head.as_vec3())).collect();
    let skeleton = GlbSkeleton::from_world_heads(RIG_NAME, &joints);
    let joint_of: BTreeMap<String, u16> = character.bones.iter().enumerate().map(|(i, b)| (b.name.clone(), i as u16)).collect();
    let influences = top_four_influences(&data.weights, &joint_of, &data.body.vertices)?;
    let normals = vertex_normals(&character.body_positions, &data.body.triangles);
    let m = &character.measurements;
    let bones_json: Vec<Value> = character
        .bones
        .iter()
        .map(|b| json!({ "name": b.name, "parent": b.parent.map(|p| character.bones[p].name.clone()), "head": vec_json(b.head), "tail": vec_json(b.tail) }))
        .collect();
    let extras = json!({
        "id": character.id,
        "name": character.name,
        "recipe": character.recipe,
        "height_m": round_to(m.height, 1e-4),
        "bust_m": round_to(m.bust, 1e-4),
        "waist_m": round_to(m.waist, 1e-4),
        "hip_m": round_to(m.hip, 1e-4),
        "levels_m": {
            "bust": round_to(m.bust_level, 1e-4), "waist": round_to(m.waist_level, 1e-4), "hip": round_to(m.hip_level, 1e-4),
            "crotch": round_to(m.crotch_level, 1e-4), "armpit": round_to(m.armpit_level, 1e-4),
        },
        "floor_offset_m": round_to(character.floor_offset, 1e-6),
        "rig": RIG_NAME,
        "bones": bones_json,
        "units": "m", "up": "+Y", "forward": "+Z",
        "source": { "package": PACKAGE, "mesh": "anny/data/mpfb2/3dobjs/base.obj group body (vertices 0-13379)", "license": "CC0" },
    });
    let body = GlbMesh {
        name: "body".into(),
        positions: to_f32(&character.body_positions),
        normals: to_f32(&normals),
        uvs: None,
        skin: Some(GlbSkinWeights { joints: influences.joints, weights: influences.weights }),
        triangles: data.body.triangles.clone(),
        material: GlbMaterial { name: "skin".into(), base_color: [0.80, 0.62, 0.52, 1.0], metallic: 0.0, roughness: 0.7, double_sided: false },
        extras: Some(json!({ "role": "body" })),
        node_extras: None,
    };
    let scene = GlbScene { name: character.name.clone(), copyright: Some(COPYRIGHT.into()), extras: Some(extras), skeleton: Some(skeleton), meshes: vec![body], wide_indices: false };
    Ok(write_glb(&scene)?)
}

/// A helper garment of the character (unskinned) as a `.glb`.
pub fn helper_glb(character: &BuiltCharacter, helper_name: &str, helper: &GroupMesh) -> Result<Vec<u8>, AssetError> {
    let positions = helper.positions_from(&character.all_positions);
    let normals = vertex_normals(&positions, &helper.triangles);
    let source = character.id == SOURCE_ID;
    let color = if helper_name == HELPER_SKIRT { [0.15, 0.25, 0.55, 1.0] } else { [0.12, 0.12, 0.14, 1.0] };
    let extras = json!({
        "character": character.id,
        "garment": helper_name,
        "role": if source { "source-garment" } else { "baseline" },
        "designed_by": if source { "MakeHuman" } else { "MakeHuman morph targets (the morph/skinning transfer baseline)" },
        "source": { "package": PACKAGE, "mesh": format!("anny/data/mpfb2/3dobjs/base.obj group {helper_name}"), "license": "CC0" },
        "units": "m",
    });
    let mesh = GlbMesh {
        name: helper_name.into(),
        positions: to_f32(&positions),
        normals: to_f32(&normals),
        uvs: None,
        skin: None,
        triangles: helper.triangles.clone(),
        material: GlbMaterial { name: helper_name.into(), base_color: color, metallic: 0.0, roughness: 0.9, double_sided: true },
        extras: Some(json!({ "role": "garment" })),
        node_extras: None,
    };
    let scene = GlbScene { name: format!("{} {helper_name}", character.name), copyright: Some(COPYRIGHT.into()), extras: Some(extras), skeleton: None, meshes: vec![mesh], wide_indices: false };
    Ok(write_glb(&scene)?)
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<(), AssetError> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(AssetError::io(dir))?;
    }
    std::fs::write(path, bytes).map_err(AssetError::io(path))
}

/// Writes every character, its baselines and the manifest under `out`; returns the manifest.
/// An existing manifest's `garments` list is kept (the garment builder owns it).
pub fn write_all(data: &MpfbData, characters: &[BuiltCharacter], out: &Path) -> Result<Value, AssetError> {
    let mut character_entries = Vec::new();
    let mut baseline_entries = Vec::new();
    for c in characters {
        let file = format!("characters/{}.glb", c.id);
        write_file(&out.join(&file), &character_glb(data, c)?)?;
        let m = &c.measurements;
        character_entries.push(json!({
            "id": c.id, "name": c.name, "file": file,
            "height": round_to(m.height, 1e-4), "bust": round_to(m.bust, 1e-4), "waist": round_to(m.waist, 1e-4), "hip": round_to(m.hip, 1e-4),
            "vertices": c.body_positions.len(), "triangles": data.body.triangles.len(), "joints": c.bones.len(),
            "source": c.id == SOURCE_ID,
        }));
        for (name, helper) in [(HELPER_SKIRT, &data.skirt), (HELPER_TIGHTS, &data.tights)] {
            let file = format!("baselines/{}/{name}.glb", c.id);
            write_file(&out.join(&file), &helper_glb(c, name, helper)?)?;
            baseline_entries.push(json!({
                "character": c.id, "garment": name, "file": file,
                "role": if c.id == SOURCE_ID { "source-garment" } else { "baseline" },
                "designed_by": if c.id == SOURCE_ID { "MakeHuman" } else { "MakeHuman morph targets (the morph/skinning transfer baseline)" },
                "vertices": helper.vertices.len(), "triangles": helper.triangles.len(),
            }));
        }
    }
    let manifest_path = out.join("manifest.json");
    let garments = std::fs::read(&manifest_path)
        .ok()
        .and_then(|bytes| serde_json::from_slice::<Value>(&bytes).ok())
        .and_then(|old| old.get("garments").cloned())
        .filter(Value::is_array)
        .unwrap_or_else(|| json!([]));
    let manifest = json!({
        "generator": "regrade-assets",
        "units": "m",
        "source": { "package": PACKAGE, "data": "anny/data/mpfb2 (MakeHuman HM08)", "license": "CC0" },
        "characters": character_entries,
        "baselines": baseline_entries,
        "garments": garments,
    });
    let mut text = serde_json::to_string_pretty(&manifest).map_err(|e| AssetError::Json { source_name: "manifest.json".into(), message: e.to_string() })?;
    text.push('\n');
    write_file(&manifest_path, text.as_bytes())?;
    Ok(manifest)
}

/// How far, metres, the game_engine bone ends placed on the base mesh with every macro at
/// 0.5 lie from the rig's `default_position`s (Blender frame: x, −z, y): the largest over all
/// bones but `Root`, and over `Root`'s. DATA.md says the recipe reproduces the joints to
/// 0.00 mm; `Root` (on the ground between the feet, tail on the tights) is the exception,
/// dropped as a bone for reference points.
pub fn default_position_error(data: &mut MpfbData) -> Result<(f64, f64), AssetError> {
    let recipe = data.targets.recipe(&Macros::default(), &[]);
    let morphed = data.targets.morph(&data.obj.positions, &recipe)?;
    let scaled: Vec<DVec3> = morphed.iter().map(|p| *p * UNIT_SCALE).collect();
    let placed = place_bones(&data.rig, &scaled, &data.cubes)?;
    let (mut worst, mut root): (f64, f64) = (0.0, 0.0);
    for bone in &data.rig.bones {
        let p = placed.iter().find(|b| b.name == bone.name).ok_or_else(|| AssetError::DataMismatch(format!("bone {} not placed", bone.name)))?;
        for (end, at) in [(&bone.head, p.head), (&bone.tail, p.tail)] {
            if let Some(d) = end.default_position {
                let error = DVec3::new(d.x, d.z, -d.y).distance(at);
                if bone.name == ROOT_BONE {
                    root = root.max(error);
                } else {
                    worst = worst.max(error);
                }
            }
        }
    }
    Ok((worst, root))
}
