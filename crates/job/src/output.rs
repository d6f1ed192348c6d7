//! The job's files: the graded garments as glTF (skinned to the target skeleton, names,
//! materials and patterns kept) and the graded patterns as SVG.

use glam::{DVec3, Vec2, Vec3};
use regrade_core::patterns::{GradedPanel, GradedPatterns};
use regrade_core::skeleton::garment_skin_weights;
use regrade_core::transfer::TransferResult;
use regrade_core::Character;
use regrade_formats::svg::{write_patterns_svg, SvgOptions, SvgPanel, SvgSeam};
use regrade_formats::{write_glb, DressedCharacter, MeshPart, GlbMaterial, GlbMesh, GlbScene, GlbSkeleton, GlbSkinWeights};
use serde_json::json;

use crate::JobGarment;
use crate::{JobError, JobOptions};

/// Smooth vertex normals of a split mesh, computed on its welded form so seams do not
/// show as creases.
fn welded_normals(positions: &[Vec3], triangles: &[[u32; 3]], welded_from: &[u32]) -> Vec<Vec3> {
    let welded_count = welded_from.iter().map(|&w| w as usize + 1).max().unwrap_or(0);
    let positions: Vec<DVec3> = positions.iter().map(|p| p.as_dvec3()).collect();
    let sums = regrade_core::mesh::normal_sums(&positions, triangles, welded_count, |v| welded_from[v as usize] as usize);
    welded_from.iter().map(|&w| sums[w as usize].normalize_or(DVec3::Y).as_vec3()).collect()
}

/// Skin influences for garment vertices from the target body (`skeleton::garment_skin_weights`).
fn transferred_skin(target: &Character, positions: &[Vec3]) -> Option<GlbSkinWeights> {
    let weights = garment_skin_weights(&target.body, target.skin_weights.as_ref()?, positions);
    Some(GlbSkinWeights {
        joints: weights.iter().map(|w| w.map(|(j, _)| j)).collect(),
        weights: weights.iter().map(|w| w.map(|(_, w)| w)).collect(),
    })
}

/// `extras` with Regrade's own record under `regrade` (an object is made when there is none).
fn with_regrade(extras: Option<serde_json::Value>, regrade: &serde_json::Value) -> serde_json::Value {
    let mut extras = extras.unwrap_or_else(|| json!({}));
    if let Some(object) = extras.as_object_mut() {
        object.insert("regrade".into(), regrade.clone());
    }
    extras
}

/// One object of a sewn garment, cut out of the garment's mesh: its vertices (normals kept
/// from the whole, so seams stay smooth), its triangles, its name, material and extras.
fn part_of(whole: &GlbMesh, part: &MeshPart, regrade: &serde_json::Value) -> Option<GlbMesh> {
    let range = part.vertices.start as usize..part.vertices.end as usize;
    let triangles: Vec<[u32; 3]> =
        whole.triangles.iter().filter(|t| part.vertices.contains(&t[0])).map(|t| t.map(|v| v - part.vertices.start)).collect();
    if triangles.is_empty() {
        return None;
    }
    Some(GlbMesh {
        name: part.name.clone(),
        positions: whole.positions[range.clone()].to_vec(),
        normals: whole.normals[range.clone()].to_vec(),
        uvs: whole.uvs.as_ref().map(|uv| uv[range.clone()].to_vec()),
        skin: whole.skin.as_ref().map(|s| GlbSkinWeights { joints: s.joints[range.clone()].to_vec(), weights: s.weights[range.clone()].to_vec() }),
        triangles,
        material: GlbMaterial {
            name: part.material.clone().unwrap_or_else(|| whole.material.name.clone()),
            base_color: part.material_color.unwrap_or(whole.material.base_color),
            ..whole.material.clone()
        },
        extras: Some(with_regrade(part.extras.clone(), regrade)),
        node_extras: None,
    })
}

fn target_skeleton(target: &DressedCharacter) -> GlbSkeleton {
    let joints: Vec<(String, Option<usize>, Vec3)> =
        target.character.skeleton.joints.iter().map(|j| (j.name.clone(), j.parent, j.position)).collect();
    GlbSkeleton::from_world_heads("target-skeleton", &joints)
}

pub(crate) fn graded_glb(
    garments: &[JobGarment],
    positions: &[Vec<Vec3>],
    patterns: &[Option<GradedPatterns>],
    target: &DressedCharacter,
    result: &TransferResult,
    options: &JobOptions,
) -> Result<Vec<u8>, JobError> {
    let body = &target.character.body;
    let skinned = target.character.skin_weights.is_some();
    let mut meshes = Vec::new();
    if options.include_body {
        meshes.push(GlbMesh {
            name: target.body_name.clone(),
            positions: body.positions.clone(),
            normals: welded_normals(&body.positions, &body.triangles, &(0..body.positions.len() as u32).collect::<Vec<_>>()),
            uvs: None,
            skin: target.character.skin_weights.as_ref().map(|w| GlbSkinWeights {
                joints: w.iter().map(|i| i.map(|(j, _)| j)).collect(),
                weights: w.iter().map(|i| i.map(|(_, w)| w)).collect(),
            }),
            triangles: body.triangles.clone(),
            material: GlbMaterial { name: "skin".into(), base_color: [0.8, 0.62, 0.5, 1.0], ..Default::default() },
            extras: target.body_extras.clone(),
            node_extras: None,
        });
    }
    for (index, garment) in garments.iter().enumerate() {
        let p = &positions[index];
        // Graded patterns (metres) in the unit of the file's texture coordinates; a texture
        // atlas as it was.
        let uvs: Option<Vec<Vec2>> = match &garment.texture_uv {
            Some(texture) => Some(texture.clone()),
            None => patterns[index].as_ref().map(|g| g.uv.clone()).or_else(|| garment.garment.uv.clone()).map(|uv| uv.iter().map(|&t| t * garment.uv_unit).collect()),
        };
        let regrade = json!({ "method": options.method.name(), "layer": index });
        let whole = GlbMesh {
            name: garment.garment.name.clone(),
            positions: p.clone(),
            normals: welded_normals(p, &garment.garment.mesh.triangles, &result.layers[index].welded_from),
            uvs,
            skin: if skinned { transferred_skin(&target.character, p) } else { None },
            triangles: garment.garment.mesh.triangles.clone(),
            material: GlbMaterial {
                name: garment.material.clone().unwrap_or_else(|| format!("{}-fabric", garment.garment.name)),
                base_color: garment.material_color.unwrap_or([0.55, 0.6, 0.75, 1.0]),
                double_sided: true,
                ..Default::default()
            },
            extras: Some(with_regrade(garment.extras.clone(), &regrade)),
            node_extras: None,
        };
        if garment.parts.len() < 2 {
            meshes.push(whole);
        } else {
            meshes.extend(garment.parts.iter().filter_map(|part| part_of(&whole, part, &regrade)));
        }
    }
    let scene = GlbScene {
        name: "regrade-graded".into(),
        copyright: None,
        extras: Some(json!({ "generator": "regrade", "method": options.method.name() })),
        skeleton: skinned.then(|| target_skeleton(target)),
        meshes,
        wide_indices: false,
    };
    Ok(write_glb(&scene)?)
}

pub(crate) fn panel_name(garment: &JobGarment, index: usize) -> String {
    garment
        .extras
        .as_ref()
        .and_then(|e| e.get("panels"))
        .and_then(|p| p.get(index))
        .and_then(|p| p.get("name").and_then(|n| n.as_str()).or_else(|| p.as_str()))
        .map(|n| format!("{}: {n}", garment.garment.name))
        .unwrap_or_else(|| format!("{} panel {}", garment.garment.name, index + 1))
}

pub(crate) fn patterns_svg(garments: &[JobGarment], patterns: &[Option<GradedPatterns>], options: &JobOptions) -> String {
    let mut panels = Vec::new();
    let mut seams = Vec::new();
    for (g, (garment, graded)) in garments.iter().zip(patterns).enumerate() {
        let Some(graded) = graded else { continue };
        // A texture atlas's islands that are no sewing pattern get none.
        let drawn = |panel: &GradedPanel| garment.texture_uv.is_none() || panel.relative_to_source;
        let mut svg_index = vec![None; graded.panels.len()];
        for (index, panel) in graded.panels.iter().enumerate() {
            if !drawn(panel) {
                continue;
            }
            svg_index[index] = Some(panels.len());
            panels.push(SvgPanel {
                name: panel_name(garment, index),
                vertices: panel.vertices.clone(),
                triangles: panel.triangles.clone(),
                uv: panel.uv.clone(),
                source_uv: garment.garment.uv.as_ref().map(|uv| panel.vertices.iter().map(|&v| uv[v as usize]).collect()),
            });
        }
        for seam in &graded.seams {
            let (Some(a), Some(b)) = (svg_index[seam.panels.0], svg_index[seam.panels.1]) else { continue };
            seams.push(SvgSeam {
                label: format!("{}{}", (b'A' + (g % 26) as u8) as char, seam.id + 1),
                panels: (a, b),
                edges: seam.edges.clone(),
                notches: seam.notches.clone(),
            });
        }
    }
    write_patterns_svg(
        &panels,
        &seams,
        &SvgOptions { seam_allowance_mm: options.seam_allowance_mm, source_overlay: options.svg_source_overlay, ..Default::default() },
    )
}
