//! Reading an MPFB2 rig (`rigs/standard/rig.<name>.json`) and its skin weights
//! (`weights.<name>.json`) (DATA.md, "Files").
//!
//! A rig is `{bone: {parent, roll, head, tail, …}}`; head and tail each carry a placement
//! `strategy`: `CUBE` (`cube_name`), `VERTEX` (`vertex_index`) or `MEAN`
//! (`vertex_indices`), plus the `default_position` Blender computed for the base mesh
//! (Blender frame: metres, Z up, facing −Y). Weights are `{"weights": {bone: [[vertex, w], …]}}`.

use std::collections::BTreeMap;

use glam::DVec3;
use serde_json::Value;

use crate::AssetError;

/// How a bone end is placed on the (morphed) mesh.
#[derive(Clone, Debug, PartialEq)]
pub enum Placement {
    /// The mean of the 8 vertices of the joint cube group of that name.
    Cube(String),
    /// One vertex.
    Vertex(u32),
    /// The mean of these vertices.
    Mean(Vec<u32>),
}

/// One end (head or tail) of a bone.
#[derive(Clone, Debug, PartialEq)]
pub struct BoneEnd {
    pub placement: Placement,
    /// Blender's position for the base mesh (metres, Z up, −Y forward), if given.
    pub default_position: Option<DVec3>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct RigBone {
    pub name: String,
    /// `None` for a root bone (`"parent": ""`).
    pub parent: Option<String>,
    pub roll: f64,
    pub head: BoneEnd,
    pub tail: BoneEnd,
}

/// The bones of a rig, sorted by name.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rig {
    pub bones: Vec<RigBone>,
}

/// Per bone, its `(vertex, weight)` list, bones sorted by name.
pub type SkinWeights = BTreeMap<String, Vec<(u32, f64)>>;

/// Parses a rig JSON text; `source_name` is used in error messages.
pub fn parse_rig(text: &str, source_name: &str) -> Result<Rig, AssetError> {
    let error = |message: String| AssetError::Json { source_name: source_name.to_owned(), message };
    let root: Value = serde_json::from_str(text).map_err(|e| error(e.to_string()))?;
    let bones_json = root.as_object().ok_or_else(|| error("the rig is not a JSON object".into()))?;
    let mut bones = Vec::new();
    for (name, bone) in bones_json {
        let field = |key: &str| bone.get(key).ok_or_else(|| error(format!("bone '{name}' has no '{key}'")));
        let parent = field("parent")?.as_str().ok_or_else(|| error(format!("bone '{name}': parent is not a string")))?;
        let roll = field("roll")?.as_f64().ok_or_else(|| error(format!("bone '{name}': roll is not a number")))?;
        let end = |key: &str| -> Result<BoneEnd, AssetError> {
            let end = field(key)?;
            let what = format!("bone '{name}' {key}");
            let strategy = end.get("strategy").and_then(Value::as_str).ok_or_else(|| error(format!("{what} has no strategy")))?;
            let index = |v: &Value| v.as_u64().and_then(|i| u32::try_from(i).ok());
            let placement = match strategy {
                "CUBE" => Placement::Cube(
                    end.get("cube_name").and_then(Value::as_str).ok_or_else(|| error(format!("{what}: CUBE without cube_name")))?.to_owned(),
                ),
                "VERTEX" => Placement::Vertex(end.get("vertex_index").and_then(index).ok_or_else(|| error(format!("{what}: VERTEX without vertex_index")))?),
                "MEAN" => {
                    let list = end.get("vertex_indices").and_then(Value::as_array).ok_or_else(|| error(format!("{what}: MEAN without vertex_indices")))?;
                    let indices = list.iter().map(index).collect::<Option<Vec<u32>>>().ok_or_else(|| error(format!("{what}: bad vertex index")))?;
                    if indices.is_empty() {
                        return Err(error(format!("{what}: MEAN of no vertices")));
                    }
                    Placement::Mean(indices)
                }
                other => return Err(error(format!("{what}: unknown strategy '{other}'"))),
            };
            let default_position = match end.get("default_position").and_then(Value::as_array) {
                Some(p) if p.len() == 3 => {
                    let c = p.iter().map(Value::as_f64).collect::<Option<Vec<f64>>>().ok_or_else(|| error(format!("{what}: bad default_position")))?;
                    Some(DVec3::new(c[0], c[1], c[2]))
                }
                _ => None,
            };
            Ok(BoneEnd { placement, default_position })
        };
        bones.push(RigBone {
            name: name.clone(),
            parent: if parent.is_empty() { None } else { Some(parent.to_owned()) },
            roll,
            head: end("head")?,
            tail: end("tail")?,
        });
    }
    bones.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(Rig { bones })
}

/// Parses a weights JSON text.
pub fn parse_skin_weights(text: &str, source_name: &str) -> Result<SkinWeights, AssetError> {
    let error = |message: String| AssetError::Json { source_name: source_name.to_owned(), message };
    let root: Value = serde_json::from_str(text).map_err(|e| error(e.to_string()))?;
    let weights = root.get("weights").and_then(Value::as_object).ok_or_else(|| error("no 'weights' object".into()))?;
    let mut out = SkinWeights::new();
    for (bone, list) in weights {
        let list = list.as_array().ok_or_else(|| error(format!("weights of '{bone}' are not a list")))?;
        let mut pairs = Vec::with_capacity(list.len());
        for pair in list {
            let (vertex, weight) = match pair.as_array().map(Vec::as_slice) {
                Some([v, w]) => (v.as_u64().and_then(|v| u32::try_from(v).ok()), w.as_f64()),
                _ => (None, None),
            };
            match (vertex, weight) {
                (Some(v), Some(w)) if w.is_finite() && w >= 0.0 => pairs.push((v, w)),
                _ => return Err(error(format!("bad [vertex, weight] pair {pair} for '{bone}'"))),
            }
        }
        out.insert(bone.clone(), pairs);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const RIG: &str = r#"{
        "spine": {"parent": "Root", "roll": 0.5,
            "head": {"strategy": "CUBE", "cube_name": "joint-spine", "default_position": [0, 0.1, 1]},
            "tail": {"strategy": "VERTEX", "vertex_index": 7}},
        "Root": {"parent": "", "roll": 0.0,
            "head": {"strategy": "MEAN", "vertex_indices": [1, 2]},
            "tail": {"strategy": "CUBE", "cube_name": "joint-spine"}}
    }"#;

    #[test]
    fn reads_bones_sorted_with_all_strategies() {
        let rig = parse_rig(RIG, "rig.json").unwrap();
        assert_eq!(rig.bones.iter().map(|b| b.name.as_str()).collect::<Vec<_>>(), ["Root", "spine"]);
        assert_eq!(rig.bones[0].parent, None);
        assert_eq!(rig.bones[0].head.placement, Placement::Mean(vec![1, 2]));
        assert_eq!(rig.bones[1].parent.as_deref(), Some("Root"));
        assert_eq!(rig.bones[1].head.placement, Placement::Cube("joint-spine".into()));
        assert_eq!(rig.bones[1].head.default_position, Some(DVec3::new(0.0, 0.1, 1.0)));
        assert_eq!(rig.bones[1].tail.placement, Placement::Vertex(7));
    }

    #[test]
    fn rejects_unknown_strategies() {
        let bad = r#"{"a": {"parent": "", "roll": 0, "head": {"strategy": "GUESS"}, "tail": {"strategy": "VERTEX", "vertex_index": 1}}}"#;
        assert!(matches!(parse_rig(bad, "rig.json"), Err(AssetError::Json { .. })));
    }

    #[test]
    fn reads_weights() {
        let w = parse_skin_weights(r#"{"name": "x", "weights": {"b": [[3, 0.25], [4, 1.0]], "a": []}}"#, "w.json").unwrap();
        assert_eq!(w.keys().collect::<Vec<_>>(), ["a", "b"]);
        assert_eq!(w["b"], vec![(3, 0.25), (4, 1.0)]);
        assert!(parse_skin_weights(r#"{"weights": {"b": [[3, -1]]}}"#, "w.json").is_err());
    }
}
