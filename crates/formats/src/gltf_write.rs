//! Writing glTF 2.0 binary files (`.glb`): a scene of triangle meshes with an optional
//! skeleton and skin, written deterministically.
//!
//! What is written (glTF 2.0 specification, sections 3.5–3.8 and 5):
//! - nodes `0..J` are the skeleton's joints (name, translation, rotation, children), then
//!   one node per mesh; the scene lists the root joints, then the mesh nodes;
//! - one skin over all joints, with an `inverseBindMatrices` accessor; skinned mesh nodes
//!   carry no transform (the specification ignores it and the validator flags it);
//! - per mesh one triangle primitive: `POSITION` (with the `min`/`max` the specification
//!   requires), `NORMAL`, optional `TEXCOORD_0`, optional `JOINTS_0` (unsigned byte when
//!   every joint index fits, else unsigned short) with `WEIGHTS_0` (float, renormalised to
//!   sum 1), indices (`u16` when every vertex index fits, else `u32`), and a
//!   metallic-roughness material;
//! - `extras` on the scene, the mesh nodes and the meshes, as given.
//!
//! Determinism: the JSON is built with `serde_json` maps (sorted keys), floats are written as
//! the shortest decimal that reads back to the same `f32`, there is no timestamp, and the
//! binary chunk is laid out in input order with every buffer view 4-byte aligned. The same
//! input gives the same bytes.

use glam::{Mat4, Quat, Vec2, Vec3};
use serde_json::{json, Map, Value};
use thiserror::Error;

/// The generator string written into `asset.generator`.
pub const GENERATOR: &str = "regrade-formats gltf_write";

/// Why a scene could not be written. Every variant names the offending mesh or joint.
#[derive(Debug, Error, PartialEq)]
pub enum GltfWriteError {
    /// Arrays of one mesh disagree in length, or a triangle index is past the vertex count.
    #[error("gltf_write: mesh '{mesh}': {message}")]
    InconsistentMesh { mesh: String, message: String },
    /// A value is NaN or infinite; glTF JSON and accessors cannot carry it.
    #[error("gltf_write: {what} is not finite")]
    NotFinite { what: String },
    /// Skin attributes without a skeleton, a joint index past the joint count, or a vertex
    /// whose weights sum to zero.
    #[error("gltf_write: mesh '{mesh}': bad skin: {message}")]
    BadSkin { mesh: String, message: String },
    /// A joint's parent is out of range or the parents form a cycle.
    #[error("gltf_write: joint '{joint}': {message}")]
    BadSkeleton { joint: String, message: String },
}

impl GltfWriteError {
    /// A short, stable, machine-readable code.
    pub fn code(&self) -> &'static str {
        match self {
            GltfWriteError::InconsistentMesh { .. } => "gltf_write_inconsistent_mesh",
            GltfWriteError::NotFinite { .. } => "gltf_write_not_finite",
            GltfWriteError::BadSkin { .. } => "gltf_write_bad_skin",
            GltfWriteError::BadSkeleton { .. } => "gltf_write_bad_skeleton",
        }
    }
}

/// A whole `.glb`: one scene.
#[derive(Clone, Debug, Default)]
pub struct GlbScene {
    pub name: String,
    /// Write every index as u32, even where u16 would do (files that promise u32 indices, so
    /// that appending vertices in a later edit never changes the index type).
    pub wide_indices: bool,
    /// `asset.copyright`, e.g. the data's licence line.
    pub copyright: Option<String>,
    pub extras: Option<Value>,
    pub skeleton: Option<GlbSkeleton>,
    pub meshes: Vec<GlbMesh>,
}

/// A skeleton: its joints become nodes and one glTF skin lists them all, in this order.
#[derive(Clone, Debug, Default)]
pub struct GlbSkeleton {
    /// The skin's name.
    pub name: String,
    pub joints: Vec<GlbJoint>,
}

/// One joint node of a skeleton.
#[derive(Clone, Debug)]
pub struct GlbJoint {
    pub name: String,
    /// Index of the parent joint in [`GlbSkeleton::joints`]; `None` for a root joint.
    pub parent: Option<usize>,
    /// Rest translation relative to the parent joint (to the scene for a root), metres.
    pub translation: Vec3,
    /// Rest rotation relative to the parent joint.
    pub rotation: Quat,
    /// The inverse of the joint's world rest transform.
    pub inverse_bind_matrix: Mat4,
    pub extras: Option<Value>,
}

impl GlbSkeleton {
    /// A skeleton whose joints all have the identity rest orientation: each joint sits at
    /// its world `head`, its local translation is `head − parent head`, and its inverse bind
    /// matrix is the translation by `−head`.
    ///
    /// `joints` holds `(name, parent index, world head)`.
    pub fn from_world_heads(name: &str, joints: &[(String, Option<usize>, Vec3)]) -> GlbSkeleton {
        let joints = joints
            .iter()
            .map(|(joint_name, parent, head)| {
                let parent_head = parent.and_then(|p| joints.get(p)).map_or(Vec3::ZERO, |j| j.2);
                GlbJoint {
                    name: joint_name.clone(),
                    parent: *parent,
                    translation: *head - parent_head,
                    rotation: Quat::IDENTITY,
                    inverse_bind_matrix: Mat4::from_translation(-*head),
                    extras: None,
                }
            })
            .collect();
        GlbSkeleton { name: name.to_owned(), joints }
    }
}

/// Four joint influences per vertex, indices into [`GlbSkeleton::joints`].
#[derive(Clone, Debug, Default)]
pub struct GlbSkinWeights {
    pub joints: Vec<[u16; 4]>,
    /// Non-negative; renormalised to sum 1 when written.
    pub weights: Vec<[f32; 4]>,
}

/// A metallic-roughness material.
#[derive(Clone, Debug)]
pub struct GlbMaterial {
    pub name: String,
    /// Linear RGBA.
    pub base_color: [f32; 4],
    pub metallic: f32,
    pub roughness: f32,
    pub double_sided: bool,
}

impl Default for GlbMaterial {
    fn default() -> Self {
        GlbMaterial { name: "default".into(), base_color: [0.8, 0.8, 0.8, 1.0], metallic: 0.0, roughness: 0.8, double_sided: false }
    }
}

/// One triangle mesh, written as one glTF mesh with one primitive, on its own node.
#[derive(Clone, Debug, Default)]
pub struct GlbMesh {
    /// The mesh's name; its node gets the same name.
    pub name: String,
    pub positions: Vec<Vec3>,
    /// Unit vertex normals, one per position.
    pub normals: Vec<Vec3>,
    pub uvs: Option<Vec<Vec2>>,
    /// Skinning influences; needs [`GlbScene::skeleton`].
    pub skin: Option<GlbSkinWeights>,
    /// Counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    pub material: GlbMaterial,
    /// `extras` of the glTF mesh.
    pub extras: Option<Value>,
    /// `extras` of the mesh's node.
    pub node_extras: Option<Value>,
}

/// Writes `scene` as a binary glTF 2.0 file.
pub fn write_glb(scene: &GlbScene) -> Result<Vec<u8>, GltfWriteError> {
    GlbWriter::default().write(scene)
}

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const UNSIGNED_BYTE: u32 = 5121;
const UNSIGNED_SHORT: u32 = 5123;
const UNSIGNED_INT: u32 = 5125;
const FLOAT: u32 = 5126;

/// Accumulates the binary chunk, buffer views and accessors.
#[derive(Default)]
struct GlbWriter {
    wide_indices: bool,
    bin: Vec<u8>,
    buffer_views: Vec<Value>,
    accessors: Vec<Value>,
}

impl GlbWriter {
    fn write(mut self, scene: &GlbScene) -> Result<Vec<u8>, GltfWriteError> {
        self.wide_indices = scene.wide_indices;
        let joint_count = scene.skeleton.as_ref().map_or(0, |s| s.joints.len());
        if let Some(skeleton) = &scene.skeleton {
            check_skeleton(skeleton)?;
        }
        let mut nodes: Vec<Value> = Vec::new();
        let mut scene_nodes: Vec<Value> = Vec::new();
        let mut skins: Vec<Value> = Vec::new();

        if let Some(skeleton) = &scene.skeleton {
            for (index, joint) in skeleton.joints.iter().enumerate() {
                let children: Vec<Value> = skeleton
                    .joints
                    .iter()
                    .enumerate()
                    .filter(|(_, j)| j.parent == Some(index))
                    .map(|(c, _)| json!(c))
                    .collect();
                let what = format!("joint '{}'", joint.name);
                let mut node = Map::new();
                node.insert("name".into(), json!(joint.name));
                if joint.translation != Vec3::ZERO {
                    node.insert("translation".into(), floats(&joint.translation.to_array(), &what)?);
                }
                if joint.rotation != Quat::IDENTITY {
                    node.insert("rotation".into(), floats(&joint.rotation.normalize().to_array(), &what)?);
                }
                if !children.is_empty() {
                    node.insert("children".into(), Value::Array(children));
                }
                if let Some(extras) = &joint.extras {
                    node.insert("extras".into(), extras.clone());
                }
                nodes.push(Value::Object(node));
                if joint.parent.is_none() {
                    scene_nodes.push(json!(index));
                }
            }
            let matrices: Vec<f32> = skeleton.joints.iter().flat_map(|j| j.inverse_bind_matrix.to_cols_array()).collect();
            check_finite(&matrices, "an inverse bind matrix")?;
            let accessor = self.push_accessor(bytes_f32(&matrices), None, FLOAT, skeleton.joints.len(), "MAT4", None);
            let mut skin = Map::new();
            skin.insert("name".into(), json!(skeleton.name));
            skin.insert("joints".into(), Value::Array((0..skeleton.joints.len()).map(|j| json!(j)).collect()));
            skin.insert("inverseBindMatrices".into(), json!(accessor));
            let roots: Vec<usize> = (0..skeleton.joints.len()).filter(|&j| skeleton.joints[j].parent.is_none()).collect();
            if let [root] = roots[..] {
                skin.insert("skeleton".into(), json!(root));
            }
            skins.push(Value::Object(skin));
        }

        let mut meshes: Vec<Value> = Vec::new();
        let mut materials: Vec<Value> = Vec::new();
        for (mesh_index, mesh) in scene.meshes.iter().enumerate() {
            let primitive = self.push_primitive(mesh, mesh_index, joint_count)?;
            materials.push(material_json(&mesh.material)?);
            let mut gltf_mesh = Map::new();
            gltf_mesh.insert("name".into(), json!(mesh.name));
            gltf_mesh.insert("primitives".into(), json!([primitive]));
            if let Some(extras) = &mesh.extras {
                gltf_mesh.insert("extras".into(), extras.clone());
            }
            meshes.push(Value::Object(gltf_mesh));
            let mut node = Map::new();
            node.insert("name".into(), json!(mesh.name));
            node.insert("mesh".into(), json!(mesh_index));
            if mesh.skin.is_some() {
                node.insert("skin".into(), json!(0));
            }
            if let Some(extras) = &mesh.node_extras {
                node.insert("extras".into(), extras.clone());
            }
            scene_nodes.push(json!(nodes.len()));
            nodes.push(Value::Object(node));
        }

        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        let mut asset = Map::new();
        asset.insert("version".into(), json!("2.0"));
        asset.insert("generator".into(), json!(GENERATOR));
        if let Some(copyright) = &scene.copyright {
            asset.insert("copyright".into(), json!(copyright));
        }
        let mut gltf_scene = Map::new();
        gltf_scene.insert("name".into(), json!(scene.name));
        gltf_scene.insert("nodes".into(), Value::Array(scene_nodes));
        if let Some(extras) = &scene.extras {
            gltf_scene.insert("extras".into(), extras.clone());
        }
        let mut root = Map::new();
        root.insert("asset".into(), Value::Object(asset));
        root.insert("scene".into(), json!(0));
        root.insert("scenes".into(), json!([Value::Object(gltf_scene)]));
        root.insert("nodes".into(), Value::Array(nodes));
        if !meshes.is_empty() {
            root.insert("meshes".into(), Value::Array(meshes));
            root.insert("materials".into(), Value::Array(materials));
        }
        if !skins.is_empty() {
            root.insert("skins".into(), Value::Array(skins));
        }
        if !self.bin.is_empty() {
            root.insert("buffers".into(), json!([{ "byteLength": self.bin.len() }]));
            root.insert("bufferViews".into(), Value::Array(self.buffer_views));
            root.insert("accessors".into(), Value::Array(self.accessors));
        }
        let mut json_bytes = serde_json::to_vec(&Value::Object(root)).map_err(|e| GltfWriteError::NotFinite { what: e.to_string() })?;
        while json_bytes.len() % 4 != 0 {
            json_bytes.push(b' ');
        }
        Ok(assemble_glb(&json_bytes, &self.bin))
    }

    /// Appends the mesh's attribute and index data, returns the primitive's JSON.
    fn push_primitive(&mut self, mesh: &GlbMesh, mesh_index: usize, joint_count: usize) -> Result<Value, GltfWriteError> {
        let bad = |message: String| GltfWriteError::InconsistentMesh { mesh: mesh.name.clone(), message };
        let n = mesh.positions.len();
        if n == 0 || mesh.triangles.is_empty() {
            return Err(bad("no vertices or no triangles".into()));
        }
        if mesh.normals.len() != n {
            return Err(bad(format!("{} normals for {} positions", mesh.normals.len(), n)));
        }
        if let Some(uvs) = &mesh.uvs {
            if uvs.len() != n {
                return Err(bad(format!("{} uvs for {} positions", uvs.len(), n)));
            }
        }
        if let Some(t) = mesh.triangles.iter().find(|t| t.iter().any(|&i| i as usize >= n)) {
            return Err(bad(format!("triangle {t:?} indexes past {n} vertices")));
        }
        let what = format!("a vertex of mesh '{}'", mesh.name);
        let positions: Vec<f32> = mesh.positions.iter().flat_map(|p| p.to_array()).collect();
        check_finite(&positions, &what)?;
        let normals: Vec<f32> = mesh.normals.iter().flat_map(|v| v.normalize_or(Vec3::Y).to_array()).collect();
        check_finite(&normals, &what)?;

        let (min, max) = mesh.positions.iter().fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        let mut attributes = Map::new();
        let bounds = Some((floats(&min.to_array(), &what)?, floats(&max.to_array(), &what)?));
        attributes.insert("POSITION".into(), json!(self.push_accessor(bytes_f32(&positions), Some(ARRAY_BUFFER), FLOAT, n, "VEC3", bounds)));
        attributes.insert("NORMAL".into(), json!(self.push_accessor(bytes_f32(&normals), Some(ARRAY_BUFFER), FLOAT, n, "VEC3", None)));
        if let Some(uvs) = &mesh.uvs {
            let uvs: Vec<f32> = uvs.iter().flat_map(|t| t.to_array()).collect();
            check_finite(&uvs, &what)?;
            attributes.insert("TEXCOORD_0".into(), json!(self.push_accessor(bytes_f32(&uvs), Some(ARRAY_BUFFER), FLOAT, n, "VEC2", None)));
        }
        if let Some(skin) = &mesh.skin {
            let (joints, weights, component) = skin_arrays(mesh, skin, joint_count)?;
            attributes.insert("JOINTS_0".into(), json!(self.push_accessor(joints, Some(ARRAY_BUFFER), component, n, "VEC4", None)));
            attributes.insert("WEIGHTS_0".into(), json!(self.push_accessor(bytes_f32(&weights), Some(ARRAY_BUFFER), FLOAT, n, "VEC4", None)));
        }
        // Indices are u16 when every vertex index fits (a 13k-vertex body saves 160 kB), else u32.
        let (indices, index_type): (Vec<u8>, u32) = if n <= u16::MAX as usize + 1 && !self.wide_indices {
            (mesh.triangles.iter().flatten().flat_map(|&i| (i as u16).to_le_bytes()).collect(), UNSIGNED_SHORT)
        } else {
            (mesh.triangles.iter().flatten().flat_map(|i| i.to_le_bytes()).collect(), UNSIGNED_INT)
        };
        let index_accessor = self.push_accessor(indices, Some(ELEMENT_ARRAY_BUFFER), index_type, 3 * mesh.triangles.len(), "SCALAR", None);
        Ok(json!({ "attributes": attributes, "indices": index_accessor, "material": mesh_index, "mode": 4 }))
    }

    /// Appends `data` as a new 4-byte-aligned buffer view and an accessor over it.
    fn push_accessor(
        &mut self,
        data: Vec<u8>,
        target: Option<u32>,
        component_type: u32,
        count: usize,
        kind: &str,
        bounds: Option<(Value, Value)>,
    ) -> usize {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        let mut view = Map::new();
        view.insert("buffer".into(), json!(0));
        view.insert("byteOffset".into(), json!(self.bin.len()));
        view.insert("byteLength".into(), json!(data.len()));
        if let Some(target) = target {
            view.insert("target".into(), json!(target));
        }
        self.bin.extend_from_slice(&data);
        self.buffer_views.push(Value::Object(view));
        let mut accessor = Map::new();
        accessor.insert("bufferView".into(), json!(self.buffer_views.len() - 1));
        accessor.insert("componentType".into(), json!(component_type));
        accessor.insert("count".into(), json!(count));
        accessor.insert("type".into(), json!(kind));
        if let Some((min, max)) = bounds {
            accessor.insert("min".into(), min);
            accessor.insert("max".into(), max);
        }
        self.accessors.push(Value::Object(accessor));
        self.accessors.len() - 1
    }
}

/// Joint indices (as bytes, u8 or u16 components) and renormalised weights of a mesh.
fn skin_arrays(mesh: &GlbMesh, skin: &GlbSkinWeights, joint_count: usize) -> Result<(Vec<u8>, Vec<f32>, u32), GltfWriteError> {
    let bad = |message: String| GltfWriteError::BadSkin { mesh: mesh.name.clone(), message };
    let n = mesh.positions.len();
    if joint_count == 0 {
        return Err(bad("skin weights but the scene has no skeleton".into()));
    }
    if skin.joints.len() != n || skin.weights.len() != n {
        return Err(bad(format!("{} joint and {} weight entries for {} vertices", skin.joints.len(), skin.weights.len(), n)));
    }
    let mut joints: Vec<[u16; 4]> = Vec::with_capacity(n);
    let mut weights: Vec<f32> = Vec::with_capacity(4 * n);
    for (vertex, (j, w)) in skin.joints.iter().zip(&skin.weights).enumerate() {
        if w.iter().any(|x| !x.is_finite() || *x < 0.0) {
            return Err(bad(format!("vertex {vertex} has a negative or non-finite weight {w:?}")));
        }
        let sum: f64 = w.iter().map(|&x| x as f64).sum();
        if sum <= 0.0 {
            return Err(bad(format!("vertex {vertex} has no weight")));
        }
        let mut slot_joints = [0u16; 4];
        let mut slot_weights = [0f32; 4];
        for k in 0..4 {
            if w[k] > 0.0 {
                if j[k] as usize >= joint_count {
                    return Err(bad(format!("vertex {vertex} names joint {} of {joint_count}", j[k])));
                }
                if (0..k).any(|m| w[m] > 0.0 && j[m] == j[k]) {
                    return Err(bad(format!("vertex {vertex} names joint {} twice", j[k])));
                }
                slot_joints[k] = j[k];
                slot_weights[k] = (w[k] as f64 / sum) as f32;
            }
        }
        // Push the f32 rounding residue onto the largest weight so the sum is 1 in f32.
        let residue = 1.0 - slot_weights.iter().sum::<f32>();
        let largest = (0..4).fold(0, |best, k| if slot_weights[k] > slot_weights[best] { k } else { best });
        slot_weights[largest] += residue;
        joints.push(slot_joints);
        weights.extend_from_slice(&slot_weights);
    }
    if joint_count <= 256 {
        Ok((joints.iter().flatten().map(|&j| j as u8).collect(), weights, UNSIGNED_BYTE))
    } else {
        Ok((joints.iter().flatten().flat_map(|j| j.to_le_bytes()).collect(), weights, UNSIGNED_SHORT))
    }
}

fn check_skeleton(skeleton: &GlbSkeleton) -> Result<(), GltfWriteError> {
    let count = skeleton.joints.len();
    for (index, joint) in skeleton.joints.iter().enumerate() {
        let bad = |message: String| GltfWriteError::BadSkeleton { joint: joint.name.clone(), message };
        if let Some(parent) = joint.parent {
            if parent >= count {
                return Err(bad(format!("parent {parent} is past the {count} joints")));
            }
        }
        // Walking up from a joint must reach a root within `count` steps.
        let mut at = index;
        for _ in 0..=count {
            match skeleton.joints[at].parent {
                Some(p) => at = p,
                None => break,
            }
        }
        if skeleton.joints[at].parent.is_some() {
            return Err(bad("the parents form a cycle".into()));
        }
        let what = format!("joint '{}'", joint.name);
        check_finite(&joint.translation.to_array(), &what)?;
        check_finite(&joint.rotation.to_array(), &what)?;
    }
    Ok(())
}

fn material_json(material: &GlbMaterial) -> Result<Value, GltfWriteError> {
    let what = format!("material '{}'", material.name);
    let mut pbr = Map::new();
    pbr.insert("baseColorFactor".into(), floats(&material.base_color, &what)?);
    pbr.insert("metallicFactor".into(), float(material.metallic, &what)?);
    pbr.insert("roughnessFactor".into(), float(material.roughness, &what)?);
    let mut m = Map::new();
    m.insert("name".into(), json!(material.name));
    m.insert("pbrMetallicRoughness".into(), Value::Object(pbr));
    if material.double_sided {
        m.insert("doubleSided".into(), json!(true));
    }
    Ok(Value::Object(m))
}

/// The 12-byte header, the JSON chunk and the BIN chunk (if any).
fn assemble_glb(json_bytes: &[u8], bin: &[u8]) -> Vec<u8> {
    let bin_chunk = if bin.is_empty() { 0 } else { 8 + bin.len() };
    let total = 12 + 8 + json_bytes.len() + bin_chunk;
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json_bytes.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(json_bytes);
    if !bin.is_empty() {
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(bin);
    }
    out
}

fn bytes_f32(values: &[f32]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

fn check_finite(values: &[f32], what: &str) -> Result<(), GltfWriteError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(GltfWriteError::NotFinite { what: what.to_owned() })
    }
}

/// An `f32` as the JSON number with the shortest decimal that reads back to the same `f32`
/// (so `0.1f32` is written `0.1`, not `0.10000000149011612`).
fn float(value: f32, what: &str) -> Result<Value, GltfWriteError> {
    let not_finite = || GltfWriteError::NotFinite { what: what.to_owned() };
    if !value.is_finite() {
        return Err(not_finite());
    }
    let shortest: f64 = format!("{value}").parse().map_err(|_| not_finite())?;
    serde_json::Number::from_f64(shortest).map(Value::Number).ok_or_else(not_finite)
}

fn floats(values: &[f32], what: &str) -> Result<Value, GltfWriteError> {
    values.iter().map(|&v| float(v, what)).collect::<Result<Vec<_>, _>>().map(Value::Array)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::read_gltf;

    /// A unit cube of 8 vertices and 12 outward triangles, skinned to a two-joint chain:
    /// the bottom four vertices to joint 0, the top four shared between both joints.
    fn skinned_cube() -> GlbScene {
        let positions: Vec<Vec3> = (0..8).map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32)).collect();
        let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        let triangles: Vec<[u32; 3]> = quads.iter().flat_map(|&[a, b, c, d]| [[a, b, c], [a, c, d]]).collect();
        let normals = positions.iter().map(|p| (*p - Vec3::splat(0.5)).normalize()).collect();
        let joints = (0..8).map(|i| if i & 2 == 0 { [0, 0, 0, 0] } else { [0, 1, 0, 0] }).collect();
        let weights = (0..8).map(|i| if i & 2 == 0 { [2.0, 0.0, 0.0, 0.0] } else { [0.3, 0.9, 0.0, 0.0] }).collect();
        let skeleton = GlbSkeleton::from_world_heads(
            "rig",
            &[("hips".to_owned(), None, Vec3::new(0.5, 0.0, 0.5)), ("chest".to_owned(), Some(0), Vec3::new(0.5, 1.0, 0.5))],
        );
        GlbScene {
            name: "test".into(),
            copyright: Some("CC0".into()),
            extras: Some(json!({ "id": "cube" })),
            skeleton: Some(skeleton),
            wide_indices: false,
            meshes: vec![GlbMesh {
                name: "body".into(),
                positions,
                normals,
                uvs: Some((0..8).map(|i| Vec2::new(i as f32 / 8.0, 0.5)).collect()),
                skin: Some(GlbSkinWeights { joints, weights }),
                triangles,
                material: GlbMaterial { name: "skin".into(), double_sided: true, ..GlbMaterial::default() },
                extras: Some(json!({ "kind": "body" })),
                node_extras: None,
            }],
        }
    }

    /// The JSON chunk of a `.glb`.
    fn json_chunk(glb: &[u8]) -> Value {
        let length = u32::from_le_bytes([glb[12], glb[13], glb[14], glb[15]]) as usize;
        serde_json::from_slice(&glb[20..20 + length]).expect("JSON chunk")
    }

    #[test]
    fn skinned_cube_round_trips_through_the_reader() {
        let scene = skinned_cube();
        let glb = write_glb(&scene).expect("write");
        assert_eq!(glb.len() % 4, 0);
        let read = read_gltf(&glb).expect("read back");
        assert_eq!(read.meshes.len(), 1);
        let mesh = &read.meshes[0];
        assert_eq!(mesh.name, "body");
        // (The skin itself is checked on the JSON below: the reader's skin API is evolving.)
        assert_eq!(json_chunk(&glb)["nodes"][2]["skin"], json!(0));
        assert_eq!(mesh.mesh.triangle_count(), 12);
        assert_eq!(mesh.mesh.positions, scene.meshes[0].positions);
        assert_eq!(mesh.mesh.triangles, scene.meshes[0].triangles);
    }

    #[test]
    fn json_has_bounds_normalised_weights_byte_joints_and_extras() {
        let glb = write_glb(&skinned_cube()).expect("write");
        let json = json_chunk(&glb);
        let primitive = &json["meshes"][0]["primitives"][0];
        let position = &json["accessors"][primitive["attributes"]["POSITION"].as_u64().unwrap() as usize];
        assert_eq!(position["min"], json!([0.0, 0.0, 0.0]));
        assert_eq!(position["max"], json!([1.0, 1.0, 1.0]));
        let joints = &json["accessors"][primitive["attributes"]["JOINTS_0"].as_u64().unwrap() as usize];
        assert_eq!(joints["componentType"], json!(UNSIGNED_BYTE));
        assert_eq!(json["accessors"][primitive["indices"].as_u64().unwrap() as usize]["componentType"], json!(UNSIGNED_SHORT));
        assert_eq!(json["scenes"][0]["extras"]["id"], json!("cube"));
        assert_eq!(json["meshes"][0]["extras"]["kind"], json!("body"));
        assert_eq!(json["nodes"][1]["translation"], json!([0.0, 1.0, 0.0]));
        assert_eq!(json["skins"][0]["skeleton"], json!(0));
        assert!(json["nodes"][2].get("translation").is_none(), "a skinned mesh node carries no transform");

        // WEIGHTS_0 sums to 1 per vertex.
        let view = &json["bufferViews"][json["accessors"][primitive["attributes"]["WEIGHTS_0"].as_u64().unwrap() as usize]["bufferView"].as_u64().unwrap() as usize];
        let offset = 28 + (u32::from_le_bytes([glb[12], glb[13], glb[14], glb[15]]) as usize) + view["byteOffset"].as_u64().unwrap() as usize;
        for vertex in 0..8 {
            let sum: f32 = (0..4)
                .map(|k| {
                    let at = offset + 16 * vertex + 4 * k;
                    f32::from_le_bytes([glb[at], glb[at + 1], glb[at + 2], glb[at + 3]])
                })
                .sum();
            assert!((sum - 1.0).abs() < 1e-6, "vertex {vertex} weights sum to {sum}");
        }
    }

    #[test]
    fn meshes_past_65536_vertices_get_u32_indices() {
        let triangles: Vec<[u32; 3]> = (0..22_000u32).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
        let positions: Vec<Vec3> = (0..66_000).map(|i| Vec3::new((i % 3) as f32, (i / 3) as f32, 0.0)).collect();
        let mesh = GlbMesh { name: "strip".into(), normals: vec![Vec3::Z; positions.len()], positions, triangles, ..GlbMesh::default() };
        let glb = write_glb(&GlbScene { name: "big".into(), meshes: vec![mesh], ..GlbScene::default() }).unwrap();
        let json = json_chunk(&glb);
        assert_eq!(json["accessors"][json["meshes"][0]["primitives"][0]["indices"].as_u64().unwrap() as usize]["componentType"], json!(UNSIGNED_INT));
        let read = read_gltf(&glb).unwrap();
        assert_eq!(read.meshes[0].mesh.triangles[21_999], [65_997, 65_998, 65_999]);
    }

    /// A small mesh gets u16 indices, unless the scene asks for u32 throughout.
    #[test]
    fn wide_indices_are_u32_even_for_a_small_mesh() {
        let index_type = |scene: &GlbScene| {
            let json = json_chunk(&write_glb(scene).unwrap());
            json["accessors"][json["meshes"][0]["primitives"][0]["indices"].as_u64().unwrap() as usize]["componentType"].clone()
        };
        let mut scene = skinned_cube();
        assert_eq!(index_type(&scene), json!(UNSIGNED_SHORT));
        scene.wide_indices = true;
        assert_eq!(index_type(&scene), json!(UNSIGNED_INT));
        assert_eq!(read_gltf(&write_glb(&scene).unwrap()).unwrap().meshes[0].mesh.triangle_count(), 12);
    }

    #[test]
    fn output_is_deterministic() {
        assert_eq!(write_glb(&skinned_cube()).unwrap(), write_glb(&skinned_cube()).unwrap());
    }

    #[test]
    fn unskinned_mesh_without_skeleton_is_written() {
        let mut scene = skinned_cube();
        scene.skeleton = None;
        scene.meshes[0].skin = None;
        let glb = write_glb(&scene).unwrap();
        let json = json_chunk(&glb);
        assert!(json.get("skins").is_none() && json["nodes"][0].get("skin").is_none());
        assert_eq!(json["nodes"].as_array().unwrap().len(), 1);
        assert_eq!(read_gltf(&glb).unwrap().meshes[0].mesh.triangle_count(), 12);
    }

    #[test]
    fn bad_input_is_a_typed_error() {
        let mut scene = skinned_cube();
        scene.meshes[0].triangles.push([0, 1, 8]);
        assert_eq!(write_glb(&scene).unwrap_err().code(), "gltf_write_inconsistent_mesh");

        let mut scene = skinned_cube();
        scene.meshes[0].skin.as_mut().unwrap().joints[0] = [5, 0, 0, 0];
        assert_eq!(write_glb(&scene).unwrap_err().code(), "gltf_write_bad_skin");

        let mut scene = skinned_cube();
        scene.skeleton.as_mut().unwrap().joints[0].parent = Some(1);
        assert_eq!(write_glb(&scene).unwrap_err().code(), "gltf_write_bad_skeleton");

        let mut scene = skinned_cube();
        scene.meshes[0].positions[3].x = f32::NAN;
        assert_eq!(write_glb(&scene).unwrap_err().code(), "gltf_write_not_finite");
    }
}
