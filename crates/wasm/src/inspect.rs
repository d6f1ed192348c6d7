//! `inspectGltf`: what a glTF file holds, with each mesh's measures and its triangles.

use js_sys::{Array, Float32Array, Object, Reflect, Uint32Array};
use wasm_bindgen::prelude::*;

use crate::errors::CodedError;

fn set(object: &Object, key: &str, value: impl Into<JsValue>) {
    // Setting a property on a plain fresh object cannot fail.
    let _ = Reflect::set(object, &JsValue::from_str(key), &value.into());
}

fn vec3(v: regrade_core::mesh::Aabb, max: bool) -> Array {
    let p = if max { v.max } else { v.min };
    [p.x, p.y, p.z].iter().map(|&c| JsValue::from_f64(c as f64)).collect()
}

/// Reads a `.glb`/`.gltf` and returns `{ meshes: [{ name, skinned, body, vertices, triangles,
/// area, signedVolume, min, max, positions: Float32Array, indices: Uint32Array, parts? }] }`;
/// garment objects whose edges meet are one entry, `parts` naming the objects.
/// Areas in m², volumes in m³, positions in metres. Throws an `Error` with `code`
/// (`bad_gltf`, `unsupported_gltf`) when the bytes cannot be read.
#[wasm_bindgen(js_name = inspectGltf)]
pub fn inspect_gltf(bytes: &[u8]) -> Result<Object, JsValue> {
    let scene = regrade_formats::validate::read_gltf_checked(bytes, &Default::default()).map_err(|e| JsValue::from(CodedError::from(&e)))?;
    let meshes = Array::new();
    let body = regrade_formats::body_mesh_index(&scene).map(|(index, _)| index);
    // The garments as a job reads them: objects whose edges meet are one sewn garment.
    let mut all = scene.meshes;
    let body = body.map(|index| (index, all.remove(index)));
    let mut listed: Vec<(bool, regrade_formats::GltfMesh)> = regrade_formats::sew_garment_meshes(all).meshes.into_iter().map(|m| (false, m)).collect();
    if let Some((index, mesh)) = body {
        listed.insert(index.min(listed.len()), (true, mesh));
    }
    for (is_body, m) in &listed {
        let summary = m.mesh.summary();
        let entry = Object::new();
        set(&entry, "name", m.name.as_str());
        set(&entry, "skinned", m.skinned());
        set(&entry, "body", *is_body);
        if m.parts.len() > 1 {
            set(&entry, "parts", m.parts.iter().map(|p| JsValue::from_str(&p.name)).collect::<Array>());
        }
        set(&entry, "vertices", summary.vertices as u32);
        set(&entry, "triangles", summary.triangles as u32);
        set(&entry, "area", summary.area);
        set(&entry, "signedVolume", summary.signed_volume);
        set(&entry, "min", vec3(summary.bounds, false));
        set(&entry, "max", vec3(summary.bounds, true));
        let flat: Vec<f32> = m.mesh.positions.iter().flat_map(|p| p.to_array()).collect();
        let indices: Vec<u32> = m.mesh.triangles.iter().flatten().copied().collect();
        // `from(&[T])` copies into a new JS-owned buffer: safe to transfer to another thread.
        set(&entry, "positions", Float32Array::from(&flat[..]));
        set(&entry, "indices", Uint32Array::from(&indices[..]));
        meshes.push(&entry);
    }
    let result = Object::new();
    set(&result, "meshes", meshes);
    Ok(result)
}
