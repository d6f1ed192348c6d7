//! A minimal deterministic GLB writer for unskinned garment layers with **u32** indices.
//!
//! Local helper: the shared `regrade_formats::write_glb` picks u16 indices for meshes under
//! 65 536 vertices, but the wardrobe's files promise u32 indices (so appending vertices in a
//! transfer never changes the index type). Layout: one buffer, one buffer view per
//! attribute, POSITION with min/max bounds, NORMAL, TEXCOORD_0, UNSIGNED_INT indices, one
//! metallic-roughness material per layer, extras on the scene and the meshes.

use serde_json::{json, Value};

use crate::error::WardrobeError;

pub struct LayerGlb {
    pub name: String,
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    pub uvs: Vec<[f32; 2]>,
    pub triangles: Vec<[u32; 3]>,
    pub material_name: String,
    pub base_color: [f32; 4],
    pub extras: Value,
}

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;

#[derive(Default)]
struct Binary {
    bytes: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Binary {
    fn push(&mut self, data: Vec<u8>, target: u32, accessor: Value) -> usize {
        while self.bytes.len() % 4 != 0 {
            self.bytes.push(0);
        }
        self.views.push(json!({ "buffer": 0, "byteOffset": self.bytes.len(), "byteLength": data.len(), "target": target }));
        self.bytes.extend(data);
        let mut accessor = accessor;
        accessor["bufferView"] = json!(self.views.len() - 1);
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }
}

fn floats<const N: usize>(values: &[[f32; N]]) -> Vec<u8> {
    values.iter().flatten().flat_map(|f| f.to_le_bytes()).collect()
}

pub fn write(scene_name: &str, copyright: &str, scene_extras: Value, layers: &[LayerGlb]) -> Result<Vec<u8>, WardrobeError> {
    let mut bin = Binary::default();
    let (mut meshes, mut nodes, mut materials) = (Vec::new(), Vec::new(), Vec::new());
    for (k, layer) in layers.iter().enumerate() {
        let n = layer.positions.len();
        if layer.normals.len() != n || layer.uvs.len() != n || layer.triangles.iter().flatten().any(|&v| v as usize >= n) {
            return Err(WardrobeError::Design { garment: layer.name.clone(), reason: "inconsistent attribute counts".into() });
        }
        let mut min = [f32::INFINITY; 3];
        let mut max = [f32::NEG_INFINITY; 3];
        for p in &layer.positions {
            for a in 0..3 {
                min[a] = min[a].min(p[a]);
                max[a] = max[a].max(p[a]);
            }
        }
        let position = bin.push(floats(&layer.positions), ARRAY_BUFFER, json!({ "componentType": FLOAT, "count": n, "type": "VEC3", "min": min, "max": max }));
        let normal = bin.push(floats(&layer.normals), ARRAY_BUFFER, json!({ "componentType": FLOAT, "count": n, "type": "VEC3" }));
        let uv = bin.push(floats(&layer.uvs), ARRAY_BUFFER, json!({ "componentType": FLOAT, "count": n, "type": "VEC2" }));
        let index_bytes: Vec<u8> = layer.triangles.iter().flatten().flat_map(|i| i.to_le_bytes()).collect();
        let indices = bin.push(index_bytes, ELEMENT_ARRAY_BUFFER, json!({ "componentType": UNSIGNED_INT, "count": layer.triangles.len() * 3, "type": "SCALAR" }));
        materials.push(json!({
            "name": layer.material_name,
            "pbrMetallicRoughness": { "baseColorFactor": layer.base_color, "metallicFactor": 0.0, "roughnessFactor": 0.85 },
            "doubleSided": true,
        }));
        meshes.push(json!({
            "name": layer.name,
            "primitives": [{ "attributes": { "POSITION": position, "NORMAL": normal, "TEXCOORD_0": uv }, "indices": indices, "material": k, "mode": 4 }],
            "extras": layer.extras,
        }));
        nodes.push(json!({ "name": layer.name, "mesh": k }));
    }
    while bin.bytes.len() % 4 != 0 {
        bin.bytes.push(0);
    }
    let document = json!({
        "asset": { "version": "2.0", "generator": "regrade-assets wardrobe", "copyright": copyright },
        "scene": 0,
        "scenes": [{ "name": scene_name, "nodes": (0..layers.len()).collect::<Vec<_>>(), "extras": scene_extras }],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
        "accessors": bin.accessors,
        "bufferViews": bin.views,
        "buffers": [{ "byteLength": bin.bytes.len() }],
    });
    let mut text = serde_json::to_vec(&document)?;
    while text.len() % 4 != 0 {
        text.push(b' ');
    }
    let total = 12 + 8 + text.len() + 8 + bin.bytes.len();
    let mut out = Vec::with_capacity(total);
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((text.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(text);
    out.extend((bin.bytes.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(bin.bytes);
    Ok(out)
}
