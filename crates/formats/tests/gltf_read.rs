//! Reading tiny hand-made glTF files: `.gltf` JSON with data-URI buffers and `.glb`, node
//! transforms, skins, indexed / non-indexed / strip triangles, sparse accessors,
//! KHR_mesh_quantization types, seam welding of the body, VRM humanoids, and clear errors
//! for what is not supported.

use base64::Engine as _;
use glam::{Mat4, Vec3};
use regrade_core::skeleton::HumanBone;
use regrade_formats::{read_character, read_gltf};
use serde_json::{json, Value};

/// Builds one glTF asset: binary data in one buffer, accessors over it.
#[derive(Default)]
struct Asset {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Asset {
    fn view(&mut self, bytes: &[u8]) -> usize {
        while self.bin.len() % 4 != 0 {
            self.bin.push(0);
        }
        self.views.push(json!({ "buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len() }));
        self.bin.extend_from_slice(bytes);
        self.views.len() - 1
    }

    /// An accessor over `bytes` (already encoded as `component_type`).
    fn accessor(&mut self, bytes: &[u8], component_type: u32, kind: &str, count: usize, extra: Value) -> usize {
        let view = self.view(bytes);
        let mut a = json!({ "bufferView": view, "componentType": component_type, "type": kind, "count": count });
        for (k, v) in extra.as_object().cloned().unwrap_or_default() {
            a[k] = v;
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    fn positions(&mut self, points: &[[f32; 3]]) -> usize {
        let min: Vec<f32> = (0..3).map(|k| points.iter().map(|p| p[k]).fold(f32::MAX, f32::min)).collect();
        let max: Vec<f32> = (0..3).map(|k| points.iter().map(|p| p[k]).fold(f32::MIN, f32::max)).collect();
        let bytes: Vec<u8> = points.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
        self.accessor(&bytes, 5126, "VEC3", points.len(), json!({ "min": min, "max": max }))
    }

    fn floats(&mut self, values: &[f32], kind: &str, count: usize) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.accessor(&bytes, 5126, kind, count, json!({}))
    }

    fn indices_u8(&mut self, indices: &[u8]) -> usize {
        self.accessor(indices, 5121, "SCALAR", indices.len(), json!({}))
    }

    fn indices_u32(&mut self, indices: &[u32]) -> usize {
        let bytes: Vec<u8> = indices.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.accessor(&bytes, 5125, "SCALAR", indices.len(), json!({}))
    }

    /// The asset as `.gltf` JSON with a base64 data URI, `rest` merged into the root.
    fn gltf(&self, rest: Value) -> Vec<u8> {
        let mut root = self.root(rest);
        root["buffers"] = json!([{
            "byteLength": self.bin.len(),
            "uri": format!("data:application/octet-stream;base64,{}", base64::engine::general_purpose::STANDARD.encode(&self.bin)),
        }]);
        serde_json::to_vec(&root).unwrap()
    }

    /// The asset as `.glb`.
    fn glb(&self, rest: Value) -> Vec<u8> {
        let mut root = self.root(rest);
        let mut bin = self.bin.clone();
        while bin.len() % 4 != 0 {
            bin.push(0);
        }
        root["buffers"] = json!([{ "byteLength": bin.len() }]);
        let mut text = serde_json::to_vec(&root).unwrap();
        while text.len() % 4 != 0 {
            text.push(b' ');
        }
        let mut out = Vec::new();
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&((12 + 8 + text.len() + 8 + bin.len()) as u32).to_le_bytes());
        out.extend_from_slice(&(text.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&text);
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
        out
    }

    fn root(&self, rest: Value) -> Value {
        let mut root = json!({
            "asset": { "version": "2.0" },
            "scene": 0,
            "bufferViews": self.views,
            "accessors": self.accessors,
        });
        for (k, v) in rest.as_object().cloned().unwrap_or_default() {
            root[k] = v;
        }
        root
    }
}

const TRIANGLE: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

fn close(a: Vec3, b: Vec3) -> bool {
    a.distance(b) < 1e-5
}

#[test]
fn non_indexed_triangles_in_a_data_uri_gltf_move_by_the_node_world_transform() {
    let mut a = Asset::default();
    let p = a.positions(&TRIANGLE);
    let bytes = a.gltf(json!({
        "scenes": [{ "nodes": [0] }],
        "nodes": [
            { "name": "parent", "translation": [0.0, 2.0, 0.0], "children": [1] },
            { "name": "child", "mesh": 0, "scale": [2.0, 2.0, 2.0] },
        ],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": p } }] }],
    }));
    let scene = read_gltf(&bytes).unwrap();
    assert_eq!(scene.meshes.len(), 1);
    let m = &scene.meshes[0];
    assert_eq!(m.name, "child", "an unnamed mesh takes its node's name");
    assert_eq!(m.mesh.triangles, vec![[0, 1, 2]]);
    assert!(close(m.mesh.positions[1], Vec3::new(2.0, 2.0, 0.0)), "{:?}", m.mesh.positions);
    assert!(close(m.mesh.positions[2], Vec3::new(0.0, 4.0, 0.0)));
}

#[test]
fn several_primitives_indexed_and_strips_concatenate_and_a_mirror_flips_winding() {
    let mut a = Asset::default();
    let quad = a.positions(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0]]);
    let list = a.indices_u8(&[0, 1, 2, 2, 1, 3]);
    let strip = a.indices_u32(&[0, 1, 2, 3]);
    let primitives = json!([
        { "attributes": { "POSITION": quad }, "indices": list },
        { "attributes": { "POSITION": quad }, "indices": strip, "mode": 5 },
    ]);
    let bytes = a.glb(json!({
        "scenes": [{ "nodes": [0, 1] }],
        "nodes": [{ "mesh": 0, "name": "plain" }, { "mesh": 1, "name": "mirrored", "scale": [-1.0, 1.0, 1.0] }],
        "meshes": [{ "name": "plain", "primitives": primitives }, { "name": "mirrored", "primitives": primitives }],
    }));
    let scene = read_gltf(&bytes).unwrap();
    let plain = &scene.meshes[0].mesh;
    assert_eq!(plain.vertex_count(), 8);
    // The strip's second triangle is wound (1, 0)… as glTF says, so both lists agree in winding.
    assert_eq!(plain.triangles, vec![[0, 1, 2], [2, 1, 3], [4, 5, 6], [6, 5, 7]]);
    let normal = |m: &regrade_core::TriMesh, t: usize| {
        let [a, b, c] = m.triangles[t].map(|i| m.positions[i as usize]);
        (b - a).cross(c - a).normalize()
    };
    let mirrored = &scene.meshes[1].mesh;
    for t in 0..4 {
        assert!(normal(plain, t).dot(Vec3::Z) > 0.99);
        // Mirrored in x, the surface still faces +Z: the winding was flipped with it.
        assert!(normal(mirrored, t).dot(Vec3::Z) > 0.99, "triangle {t}");
    }
}

#[test]
fn quantized_positions_and_uvs_are_decoded_with_the_node_dequantisation() {
    let mut a = Asset::default();
    // KHR_mesh_quantization: unnormalised i16 positions with the node scale/offset, UVs as
    // normalised u16, each VEC3 element padded to 8 bytes by a byte stride.
    let raw: [[i16; 3]; 3] = [[0, 0, 0], [1000, 0, 0], [0, 1000, 0]];
    let mut bytes = Vec::new();
    for p in raw {
        for v in p {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        bytes.extend_from_slice(&[0, 0]);
    }
    let view = a.view(&bytes);
    a.views[view]["byteStride"] = json!(8);
    a.accessors.push(json!({ "bufferView": view, "componentType": 5122, "type": "VEC3", "count": 3, "min": [0, 0, 0], "max": [1000, 1000, 0] }));
    let p = a.accessors.len() - 1;
    let uv_bytes: Vec<u8> = [0u16, 0, 65535, 0, 0, 32768].iter().flat_map(|v| v.to_le_bytes()).collect();
    let uv = a.accessor(&uv_bytes, 5123, "VEC2", 3, json!({ "normalized": true }));
    let gltf = a.gltf(json!({
        "extensionsUsed": ["KHR_mesh_quantization"],
        "extensionsRequired": ["KHR_mesh_quantization"],
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0, "scale": [0.001, 0.001, 0.001], "translation": [0.5, 0.0, 0.0] }],
        "meshes": [{ "name": "q", "primitives": [{ "attributes": { "POSITION": p, "TEXCOORD_0": uv } }] }],
    }));
    let scene = read_gltf(&gltf).unwrap();
    let m = &scene.meshes[0];
    assert!(close(m.mesh.positions[1], Vec3::new(1.5, 0.0, 0.0)), "{:?}", m.mesh.positions);
    assert!(close(m.mesh.positions[2], Vec3::new(0.5, 1.0, 0.0)));
    let uv = m.uv.as_ref().unwrap();
    assert!((uv[1].x - 1.0).abs() < 1e-6 && (uv[2].y - 32768.0 / 65535.0).abs() < 1e-6, "{uv:?}");
}

#[test]
fn sparse_accessors_substitute_their_values() {
    let mut a = Asset::default();
    let p = a.positions(&TRIANGLE);
    let idx = a.view(&2u16.to_le_bytes());
    let val_bytes: Vec<u8> = [0.0f32, 3.0, 0.0].iter().flat_map(|v| v.to_le_bytes()).collect();
    let val = a.view(&val_bytes);
    a.accessors[p]["sparse"] = json!({
        "count": 1,
        "indices": { "bufferView": idx, "componentType": 5123 },
        "values": { "bufferView": val },
    });
    a.accessors[p]["max"] = json!([1.0, 3.0, 0.0]);
    // A sparse accessor without a base view starts from zeros.
    let zeros = a.accessors.len();
    a.accessors.push(json!({
        "componentType": 5126, "type": "VEC3", "count": 3, "min": [0, 0, 0], "max": [0, 3, 0],
        "sparse": { "count": 1, "indices": { "bufferView": idx, "componentType": 5123 }, "values": { "bufferView": val } },
    }));
    let bytes = a.gltf(json!({
        "scenes": [{ "nodes": [0, 1] }],
        "nodes": [{ "mesh": 0 }, { "mesh": 1 }],
        "meshes": [
            { "name": "sparse", "primitives": [{ "attributes": { "POSITION": p } }] },
            { "name": "from_zeros", "primitives": [{ "attributes": { "POSITION": zeros } }] },
        ],
    }));
    let scene = read_gltf(&bytes).unwrap();
    let m = &scene.meshes[0].mesh;
    assert!(close(m.positions[1], Vec3::X) && close(m.positions[2], Vec3::new(0.0, 3.0, 0.0)), "{:?}", m.positions);
    let z = &scene.meshes[1].mesh;
    assert!(close(z.positions[0], Vec3::ZERO) && close(z.positions[2], Vec3::new(0.0, 3.0, 0.0)));
}

/// A cube body split per face (24 vertices, as glTF splits it at normal seams), skinned
/// to a two-joint skeleton under an armature node scaled by `armature_scale`, with bind
/// matrices made for that scale (the common export of centimetre rigs).
fn skinned_cube(armature_scale: f32, extensions: Value) -> Vec<u8> {
    let corners = |i: usize| [(i & 1) as f32 - 0.5, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32 - 0.5];
    let faces: [[usize; 4]; 6] = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let mut points = Vec::new();
    let mut indices = Vec::new();
    for f in faces {
        let base = points.len() as u32;
        // Corner positions in the armature's unit: the armature scale brings them to metres.
        points.extend(f.iter().map(|&c| corners(c).map(|v| v / armature_scale)));
        indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    let mut a = Asset::default();
    let p = a.positions(&points);
    let i = a.indices_u32(&indices);
    // Joint 0 at the origin, joint 1 one metre up: JOINTS_0 as u8, WEIGHTS_0 normalised u8.
    let joints: Vec<u8> = points.iter().flat_map(|q| if q[1] > 0.0 { [1u8, 0, 0, 0] } else { [0, 0, 0, 0] }).collect();
    let weights: Vec<u8> = points.iter().flat_map(|_| [255u8, 0, 0, 0]).collect();
    let j = a.accessor(&joints, 5121, "VEC4", points.len(), json!({}));
    let w = a.accessor(&weights, 5121, "VEC4", points.len(), json!({ "normalized": true }));
    // IBM_j = inverse(world of joint j) · armature: mesh space is the armature's space.
    let armature = Mat4::from_scale(Vec3::splat(armature_scale));
    let joint_world = [armature, armature * Mat4::from_translation(Vec3::new(0.0, 1.0 / armature_scale, 0.0))];
    let ibm: Vec<f32> = joint_world.iter().flat_map(|m| (m.inverse() * armature).to_cols_array()).collect();
    let ibm = a.floats(&ibm, "MAT4", 2);
    a.glb(json!({
        "extensions": extensions,
        "scenes": [{ "nodes": [0, 3] }],
        "nodes": [
            { "name": "Armature", "scale": [armature_scale, armature_scale, armature_scale], "children": [1] },
            { "name": "mixamorig:Hips", "children": [2] },
            { "name": "mixamorig:Spine", "translation": [0.0, 1.0 / armature_scale, 0.0] },
            { "name": "body", "mesh": 0, "skin": 0 },
        ],
        "skins": [{ "joints": [1, 2], "inverseBindMatrices": ibm }],
        "meshes": [{ "name": "body", "primitives": [{ "attributes": { "POSITION": p, "JOINTS_0": j, "WEIGHTS_0": w }, "indices": i }] }],
    }))
}

#[test]
fn a_skinned_body_is_placed_by_its_bind_matrices_and_welded_at_its_seams() {
    for scale in [1.0, 0.01] {
        let dressed = read_character(&skinned_cube(scale, json!({}))).unwrap();
        let c = &dressed.character;
        assert_eq!((c.body.vertex_count(), c.body.triangle_count()), (8, 12), "24 split corners weld to 8");
        let bounds = c.body.bounds();
        assert!(close(bounds.min, Vec3::new(-0.5, 0.0, -0.5)) && close(bounds.max, Vec3::new(0.5, 1.0, 0.5)), "scale {scale}: {bounds:?}");
        assert!(c.body.signed_volume() > 0.0);
        let names: Vec<&str> = c.skeleton.joints.iter().map(|j| j.name.as_str()).collect();
        assert_eq!(names, ["mixamorig:Hips", "mixamorig:Spine"]);
        assert_eq!(c.skeleton.joints[1].parent, Some(0));
        assert!(close(c.skeleton.joints[1].position, Vec3::Y), "scale {scale}: {:?}", c.skeleton.joints[1].position);
        let w = c.skin_weights.as_ref().unwrap();
        for (v, p) in c.body.positions.iter().enumerate() {
            assert_eq!(w[v][0], (if p.y > 0.5 { 1 } else { 0 }, 1.0));
        }
    }
}

#[test]
fn vrm_humanoid_extensions_name_the_bones() {
    let vrm0 = json!({ "VRM": { "humanoid": { "humanBones": [{ "bone": "hips", "node": 1 }, { "bone": "spine", "node": 2 }, { "bone": "tail", "node": 2 }] } } });
    let vrm1 = json!({ "VRMC_vrm": { "humanoid": { "humanBones": { "hips": { "node": 1 }, "spine": { "node": 2 } } } } });
    for extensions in [vrm0, vrm1] {
        let c = read_character(&skinned_cube(1.0, extensions)).unwrap().character;
        let mut declared = c.skeleton.declared_humanoid.clone().unwrap();
        declared.sort();
        assert_eq!(declared, vec![(HumanBone::Hips, 0), (HumanBone::Spine, 1)]);
    }
    assert_eq!(read_character(&skinned_cube(1.0, json!({}))).unwrap().character.skeleton.declared_humanoid, None);
}

#[test]
fn unsupported_content_is_reported_clearly() {
    let mut a = Asset::default();
    let p = a.positions(&TRIANGLE);
    let only_points = a.gltf(json!({
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0 }],
        "meshes": [{ "name": "cloud", "primitives": [{ "attributes": { "POSITION": p }, "mode": 0 }] }],
    }));
    let e = read_gltf(&only_points).unwrap_err();
    assert_eq!(e.code(), "unsupported_gltf");
    assert!(e.to_string().contains("'cloud' has only Points primitives"), "{e}");

    let lines_beside = a.gltf(json!({
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0 }],
        "meshes": [{ "name": "rig", "primitives": [{ "attributes": { "POSITION": p } }, { "attributes": { "POSITION": p }, "mode": 1 }] }],
    }));
    let scene = read_gltf(&lines_beside).unwrap();
    assert_eq!(scene.meshes[0].mesh.triangle_count(), 1);
    assert_eq!(scene.skipped, vec!["mesh 'rig': Lines primitives".to_string()]);

    let morph = a.gltf(json!({
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0 }],
        "meshes": [{ "name": "shape-keyed", "weights": [0.0], "primitives": [{ "attributes": { "POSITION": p }, "targets": [{ "POSITION": p }] }] }],
    }));
    let e = read_character(&morph).unwrap_err();
    assert!(e.to_string().contains("'shape-keyed' has morph targets but no skin"), "{e}");
    assert_eq!(read_character(&a.gltf(json!({ "scenes": [{ "nodes": [] }] }))).unwrap_err().code(), "no_body");

    let draco = a.gltf(json!({
        "extensionsRequired": ["KHR_draco_mesh_compression"],
        "extensionsUsed": ["KHR_draco_mesh_compression"],
        "scenes": [{ "nodes": [] }],
    }));
    let e = read_gltf(&draco).unwrap_err();
    assert!(e.to_string().contains("KHR_draco_mesh_compression") && e.to_string().contains("without mesh compression"), "{e}");

    // Bad files: errors, never a panic.
    let glb = skinned_cube(1.0, json!({}));
    for cut in [0, 11, 30, glb.len() / 2, glb.len() - 1] {
        assert!(read_gltf(&glb[..cut]).is_err(), "cut at {cut}");
    }
    let mut broken: Value = serde_json::from_slice(&a.gltf(json!({
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0 }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": p } }] }],
    })))
    .unwrap();
    broken["accessors"][0]["count"] = json!(1000);
    let e = read_gltf(&serde_json::to_vec(&broken).unwrap()).unwrap_err();
    assert_eq!(e.code(), "bad_gltf", "{e}");
    broken["accessors"][0]["count"] = json!(3);
    broken["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(7);
    assert_eq!(read_gltf(&serde_json::to_vec(&broken).unwrap()).unwrap_err().code(), "bad_gltf");
}

#[test]
fn default_morph_weights_are_applied() {
    let mut a = Asset::default();
    let p = a.positions(&TRIANGLE);
    let d = a.positions(&[[0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0]]);
    let bytes = a.gltf(json!({
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0 }],
        "meshes": [{ "name": "m", "weights": [0.5], "primitives": [{ "attributes": { "POSITION": p }, "targets": [{ "POSITION": d }] }] }],
    }));
    let scene = read_gltf(&bytes).unwrap();
    assert!(scene.meshes[0].mesh.positions.iter().all(|q| (q.z - 0.5).abs() < 1e-6));
    assert_eq!(scene.morph_target_meshes, vec!["m".to_string()]);
}
