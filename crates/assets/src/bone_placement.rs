//! Placing a rig's bones on a morphed mesh and ordering them as a joint hierarchy
//! (DATA.md, "Files": strategies `CUBE`, `VERTEX`, `MEAN` evaluated on the *morphed*
//! vertices, helpers and joint cubes included, so the skeleton follows the body).
//!
//! Joint order: depth first from the roots, roots and children by name, so parents come
//! before their children and the order does not depend on the file's key order.

use std::collections::BTreeMap;

use glam::DVec3;

use crate::rig_read::{Placement, Rig};
use crate::AssetError;

/// A bone placed on a mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct PlacedBone {
    pub name: String,
    /// Index of the parent in the placed list; parents come first.
    pub parent: Option<usize>,
    pub head: DVec3,
    pub tail: DVec3,
}

/// Evaluates one placement. `cubes` maps a joint cube group name to its vertices.
pub fn place(placement: &Placement, positions: &[DVec3], cubes: &BTreeMap<String, Vec<u32>>) -> Result<DVec3, AssetError> {
    let mean = |indices: &[u32]| -> Result<DVec3, AssetError> {
        let mut sum = DVec3::ZERO;
        for &i in indices {
            sum += *positions
                .get(i as usize)
                .ok_or_else(|| AssetError::DataMismatch(format!("bone placement uses vertex {i} of {}", positions.len())))?;
        }
        Ok(sum / indices.len().max(1) as f64)
    };
    match placement {
        Placement::Vertex(i) => mean(&[*i]),
        Placement::Mean(indices) => mean(indices),
        Placement::Cube(name) => {
            let vertices = cubes.get(name).ok_or_else(|| AssetError::DataMismatch(format!("no joint cube group '{name}'")))?;
            if vertices.len() != 8 {
                return Err(AssetError::DataMismatch(format!("joint cube '{name}' has {} vertices, not 8", vertices.len())));
            }
            mean(vertices)
        }
    }
}

/// The rig's bones in hierarchy order (see the module header), placed on `positions`.
pub fn place_bones(rig: &Rig, positions: &[DVec3], cubes: &BTreeMap<String, Vec<u32>>) -> Result<Vec<PlacedBone>, AssetError> {
    let by_name: BTreeMap<&str, usize> = rig.bones.iter().enumerate().map(|(i, b)| (b.name.as_str(), i)).collect();
    let mut children: BTreeMap<Option<usize>, Vec<usize>> = BTreeMap::new();
    for (index, bone) in rig.bones.iter().enumerate() {
        let parent = match &bone.parent {
            None => None,
            Some(p) => Some(*by_name.get(p.as_str()).ok_or_else(|| AssetError::DataMismatch(format!("bone '{}' has unknown parent '{p}'", bone.name)))?),
        };
        children.entry(parent).or_default().push(index);
    }
    // Bones are sorted by name in `rig`, so each children list is too.
    let mut order: Vec<(usize, Option<usize>)> = Vec::with_capacity(rig.bones.len());
    let mut stack: Vec<(usize, Option<usize>)> = children.get(&None).map(|r| r.iter().rev().map(|&b| (b, None)).collect()).unwrap_or_default();
    while let Some((bone, parent_slot)) = stack.pop() {
        let slot = order.len();
        order.push((bone, parent_slot));
        if let Some(kids) = children.get(&Some(bone)) {
            stack.extend(kids.iter().rev().map(|&k| (k, Some(slot))));
        }
    }
    if order.len() != rig.bones.len() {
        return Err(AssetError::DataMismatch("the rig's parents form a cycle".into()));
    }
    order
        .into_iter()
        .map(|(bone, parent)| {
            let b = &rig.bones[bone];
            Ok(PlacedBone { name: b.name.clone(), parent, head: place(&b.head.placement, positions, cubes)?, tail: place(&b.tail.placement, positions, cubes)? })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rig_read::parse_rig;

    #[test]
    fn strategies_and_order() {
        let rig = parse_rig(
            r#"{
            "b_child": {"parent": "a_root", "roll": 0, "head": {"strategy": "VERTEX", "vertex_index": 8}, "tail": {"strategy": "MEAN", "vertex_indices": [8, 9]}},
            "a_root": {"parent": "", "roll": 0, "head": {"strategy": "CUBE", "cube_name": "joint-x"}, "tail": {"strategy": "VERTEX", "vertex_index": 8}},
            "a_child": {"parent": "a_root", "roll": 0, "head": {"strategy": "VERTEX", "vertex_index": 9}, "tail": {"strategy": "VERTEX", "vertex_index": 9}},
            "c_grandchild": {"parent": "a_child", "roll": 0, "head": {"strategy": "VERTEX", "vertex_index": 9}, "tail": {"strategy": "VERTEX", "vertex_index": 8}}
        }"#,
            "rig",
        )
        .unwrap();
        let mut positions: Vec<DVec3> = (0..8).map(|i| DVec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64)).collect();
        positions.push(DVec3::new(4.0, 0.0, 0.0));
        positions.push(DVec3::new(0.0, 2.0, 0.0));
        let cubes = BTreeMap::from([("joint-x".to_owned(), (0..8).collect())]);
        let placed = place_bones(&rig, &positions, &cubes).unwrap();
        let names: Vec<&str> = placed.iter().map(|b| b.name.as_str()).collect();
        assert_eq!(names, ["a_root", "a_child", "c_grandchild", "b_child"]);
        assert_eq!(placed.iter().map(|b| b.parent).collect::<Vec<_>>(), [None, Some(0), Some(1), Some(0)]);
        assert_eq!(placed[0].head, DVec3::splat(0.5));
        assert_eq!(placed[3].tail, DVec3::new(2.0, 1.0, 0.0));
        assert!(place(&Placement::Vertex(99), &positions, &cubes).is_err());
        assert!(place(&Placement::Cube("joint-y".into()), &positions, &cubes).is_err());
    }
}
