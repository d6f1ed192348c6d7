//! Four skinning influences per vertex from a rig's weights: the four largest weights of
//! each vertex, renormalised to sum 1 (DATA.md, "Files": for game_engine the top four keep
//! ≥ 96.6 % of every vertex's weight). Ties are broken by joint index, so the result does
//! not depend on the order of the weights file.

use std::collections::BTreeMap;

use crate::rig_read::SkinWeights;
use crate::AssetError;

/// Joint indices and weights (sum 1; unused slots joint 0, weight 0) per vertex.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Influences {
    pub joints: Vec<[u16; 4]>,
    pub weights: Vec<[f32; 4]>,
    /// The smallest share of a vertex's total weight that its four kept influences hold.
    pub min_kept_fraction: f64,
}

/// The influences of the given vertices. `joint_of` maps a bone name to its joint index;
/// `vertices[k]` is the source vertex of output vertex `k`.
pub fn top_four_influences(weights: &SkinWeights, joint_of: &BTreeMap<String, u16>, vertices: &[u32]) -> Result<Influences, AssetError> {
    let slot_of: BTreeMap<u32, usize> = vertices.iter().enumerate().map(|(k, &v)| (v, k)).collect();
    let mut per_vertex: Vec<Vec<(u16, f64)>> = vec![Vec::new(); vertices.len()];
    for (bone, pairs) in weights {
        let joint = *joint_of.get(bone).ok_or_else(|| AssetError::DataMismatch(format!("weights name bone '{bone}' that the rig lacks")))?;
        for &(vertex, weight) in pairs {
            if let Some(&slot) = slot_of.get(&vertex) {
                if weight > 0.0 {
                    per_vertex[slot].push((joint, weight));
                }
            }
        }
    }
    let mut out = Influences { min_kept_fraction: 1.0, ..Influences::default() };
    for (slot, list) in per_vertex.iter_mut().enumerate() {
        // Merge duplicate entries of one joint, then sort by weight (desc), joint (asc).
        list.sort_by(|a, b| a.0.cmp(&b.0));
        let mut merged: Vec<(u16, f64)> = Vec::with_capacity(list.len());
        for &(joint, weight) in list.iter() {
            match merged.last_mut() {
                Some(last) if last.0 == joint => last.1 += weight,
                _ => merged.push((joint, weight)),
            }
        }
        merged.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        let total: f64 = merged.iter().map(|p| p.1).sum();
        let kept: f64 = merged.iter().take(4).map(|p| p.1).sum();
        if kept <= 0.0 {
            return Err(AssetError::DataMismatch(format!("vertex {} has no skin weight", vertices[slot])));
        }
        out.min_kept_fraction = out.min_kept_fraction.min(kept / total);
        let mut joints = [0u16; 4];
        let mut ws = [0f32; 4];
        for (k, &(joint, weight)) in merged.iter().take(4).enumerate() {
            joints[k] = joint;
            ws[k] = (weight / kept) as f32;
        }
        out.joints.push(joints);
        out.weights.push(ws);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_the_four_largest_and_renormalises() {
        let weights = SkinWeights::from([
            ("a".to_owned(), vec![(10, 0.1), (11, 1.0)]),
            ("b".to_owned(), vec![(10, 0.3)]),
            ("c".to_owned(), vec![(10, 0.2)]),
            ("d".to_owned(), vec![(10, 0.2)]),
            ("e".to_owned(), vec![(10, 0.2)]),
        ]);
        let joint_of: BTreeMap<String, u16> = ["a", "b", "c", "d", "e"].iter().enumerate().map(|(i, n)| (n.to_string(), i as u16)).collect();
        let inf = top_four_influences(&weights, &joint_of, &[10, 11]).unwrap();
        // Vertex 10: b 0.3, then c, d, e at 0.2 (ties by joint index); a 0.1 is dropped.
        assert_eq!(inf.joints[0], [1, 2, 3, 4]);
        let sum: f32 = inf.weights[0].iter().sum();
        assert!((sum - 1.0).abs() < 1e-6);
        assert!((inf.weights[0][0] - 0.3 / 0.9).abs() < 1e-6);
        assert!((inf.min_kept_fraction - 0.9).abs() < 1e-12);
        assert_eq!(inf.joints[1], [0, 0, 0, 0]);
        assert_eq!(inf.weights[1], [1.0, 0.0, 0.0, 0.0]);
        assert!(top_four_influences(&weights, &joint_of, &[12]).is_err());
    }
}
