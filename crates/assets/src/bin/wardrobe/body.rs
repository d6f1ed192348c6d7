//! The source body as the wardrobe needs it: a BVH for clearance and inside tests, the
//! skeleton's joints (knee, hips, shoulders), the levels the asset builder measured (waist,
//! hip, bust, armpit, crotch; scene `extras.levels_m`) and which triangles belong to the
//! arms (dominant skin joint), so torso sections can leave the arms out.

use std::collections::BTreeMap;

use glam::DVec3;
use regrade_core::spatial::Bvh;

use crate::error::WardrobeError;

/// Heights of the body's landmarks, metres.
#[derive(Clone, Copy, Debug)]
pub struct Levels {
    pub waist: f64,
    pub hip: f64,
    pub crotch: f64,
    pub bust: f64,
    pub armpit: f64,
    pub knee: f64,
}

pub struct Body {
    pub bvh: Bvh,
    pub levels: Levels,
    pub joints: BTreeMap<String, DVec3>,
    /// Per body triangle: its dominant skin joint is an arm, hand or finger joint.
    pub arm_triangle: Vec<bool>,
    /// Per body triangle: its dominant skin joint is the head.
    pub head_triangle: Vec<bool>,
}

/// The JSON chunk of a GLB (the scene extras are not exposed by `regrade_formats`).
fn glb_json(bytes: &[u8]) -> Result<serde_json::Value, WardrobeError> {
    let word = |at: usize| -> Result<usize, WardrobeError> {
        let b = bytes.get(at..at + 4).ok_or_else(|| WardrobeError::Body("a GLB header".into()))?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
    };
    if bytes.get(0..4) != Some(b"glTF") {
        return Err(WardrobeError::Body("the GLB magic".into()));
    }
    let length = word(12)?;
    let chunk = bytes.get(20..20 + length).ok_or_else(|| WardrobeError::Body("a JSON chunk".into()))?;
    Ok(serde_json::from_slice(chunk)?)
}

fn is_arm_joint(name: &str) -> bool {
    ["upperarm", "lowerarm", "hand", "index", "middle", "ring", "pinky", "thumb"].iter().any(|p| name.starts_with(p))
}

impl Body {
    pub fn from_glb(bytes: &[u8]) -> Result<Body, WardrobeError> {
        let dressed = regrade_formats::read_character(bytes)?;
        let json = glb_json(bytes)?;
        let levels_json = json
            .pointer("/scenes/0/extras/levels_m")
            .ok_or_else(|| WardrobeError::Body("scene extras levels_m".into()))?;
        let level = |name: &str| -> Result<f64, WardrobeError> {
            levels_json.get(name).and_then(|v| v.as_f64()).ok_or_else(|| WardrobeError::Body(format!("the {name} level")))
        };
        let character = dressed.character;
        let joints: BTreeMap<String, DVec3> =
            character.skeleton.joints.iter().map(|j| (j.name.clone(), j.position.as_dvec3())).collect();
        let knee_l = joints.get("calf_l").ok_or_else(|| WardrobeError::Body("a calf_l (knee) joint".into()))?;
        let knee_r = joints.get("calf_r").ok_or_else(|| WardrobeError::Body("a calf_r (knee) joint".into()))?;
        let levels = Levels {
            waist: level("waist")?,
            hip: level("hip")?,
            crotch: level("crotch")?,
            bust: level("bust")?,
            armpit: level("armpit")?,
            knee: 0.5 * (knee_l.y + knee_r.y),
        };
        let weights = character.skin_weights.as_ref().ok_or_else(|| WardrobeError::Body("skin weights".into()))?;
        let names: Vec<&str> = character.skeleton.joints.iter().map(|j| j.name.as_str()).collect();
        let dominant: Vec<Option<&str>> = weights
            .iter()
            .map(|w| w.iter().max_by(|a, b| a.1.total_cmp(&b.1)).and_then(|x| names.get(x.0 as usize).copied()))
            .collect();
        let arm_vertex: Vec<bool> = dominant.iter().map(|n| n.is_some_and(is_arm_joint)).collect();
        let head_vertex: Vec<bool> = dominant.iter().map(|n| *n == Some("head")).collect();
        let mesh = &character.body;
        let arm_triangle = mesh
            .triangles
            .iter()
            .map(|t| t.iter().any(|&v| arm_vertex.get(v as usize).copied().unwrap_or(false)))
            .collect();
        let head_triangle = mesh
            .triangles
            .iter()
            .map(|t| t.iter().any(|&v| head_vertex.get(v as usize).copied().unwrap_or(false)))
            .collect();
        let bvh = Bvh::new(mesh.positions.iter().map(|p| p.as_dvec3()).collect(), mesh.triangles.clone());
        Ok(Body { bvh, levels, joints, arm_triangle, head_triangle })
    }

    /// Distance from p to the skin and whether p is inside (generalized winding number).
    pub fn clearance(&self, p: DVec3) -> (f64, bool) {
        let d = self.bvh.closest_point(p).map(|c| c.distance_squared.sqrt()).unwrap_or(f64::INFINITY);
        (d, self.bvh.contains(p))
    }
}
