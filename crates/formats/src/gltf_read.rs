//! Reading glTF 2.0 (`.glb`, or `.gltf` with embedded / data-URI buffers) into meshes with
//! their skins, texture coordinates, materials, `extras` and a VRM humanoid declaration.
//!
//! Each glTF mesh becomes one [`GltfMesh`]: all its triangle primitives (lists, strips and
//! fans) concatenated, indexed or not, with the mesh's default morph-target weights
//! applied. Vertices stay as glTF splits them at UV and normal seams: the body is welded by
//! `character`, garments by the transfer, which keeps the split as its seams.
//!
//! Placement: an unskinned mesh is moved to the scene frame by its node's world transform
//! (a mirroring transform also flips its winding). A skinned mesh ignores its node
//! transform (glTF 2.0 §3.7.3); its scene position is the bind pose carried to the scene by
//! M_j = world(joint j) · IBM_j, which is one matrix M for every joint of a skin whose
//! scene is at rest (the identity for most exports; an armature scale, or the dequantising
//! transform of KHR_mesh_quantization, otherwise). Then vertices and joints (M · IBM_j⁻¹)
//! are both in the scene frame. When the M_j differ (the scene is posed) the bind pose is
//! kept as it is: vertices as stored, joints at IBM_j⁻¹.
//!
//! Accessors are decoded here, not by the `gltf` crate's readers: every component type,
//! normalised or not (KHR_mesh_quantization), byte strides and sparse substitution.
//! Unsupported content (point and line primitives, external or compressed buffers, other
//! required extensions) is an error naming the mesh or extension, or, for point and line
//! primitives beside triangles, a note in [`GltfScene::skipped`].
//!
//! Notation: IBM_j inverse bind matrix of joint j; M_j the bind-to-scene matrix above.

use glam::{Mat4, Vec2, Vec3};
use regrade_core::skeleton::HumanBone;
use regrade_core::TriMesh;

use crate::FormatError;

/// A glTF skin: its joints in skin order, with names, parents and bind positions.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfSkin {
    pub joint_names: Vec<String>,
    /// The glTF node of each joint.
    pub joint_nodes: Vec<usize>,
    /// Parent of each joint as an index into this skin's joints (`None` for roots).
    pub parents: Vec<Option<usize>>,
    /// Bind-pose joint positions (metres, scene frame): the translation of M · IBM⁻¹.
    pub bind_positions: Vec<Vec3>,
    pub inverse_bind_matrices: Vec<Mat4>,
    /// M, the matrix taking the skin's bind space to the scene (identity when posed).
    pub bind_to_scene: Mat4,
}

/// One mesh of a glTF scene.
#[derive(Clone, Debug)]
pub struct GltfMesh {
    /// The mesh's name, else its node's name, else `mesh<index>`.
    pub name: String,
    pub mesh: TriMesh,
    /// TEXCOORD_0 of every vertex, when every primitive has it.
    pub uv: Option<Vec<Vec2>>,
    /// Index into [`GltfScene::skins`] when the node carrying the mesh has a skin.
    pub skin: Option<usize>,
    /// The four largest of JOINTS_n / WEIGHTS_n per vertex (normalised), joints as indices
    /// into the skin's joints.
    pub influences: Option<Vec<[(u16, f32); 4]>>,
    /// Name and base colour (linear RGBA) of the first primitive's material.
    pub material: Option<String>,
    pub material_color: Option<[f32; 4]>,
    /// The mesh's `extras`, else its node's.
    pub extras: Option<serde_json::Value>,
    /// The glTF objects this mesh was sewn from ([`crate::sewing`]); empty for one object.
    pub parts: Vec<crate::sewing::MeshPart>,
}

/// The meshes and skins of a glTF scene.
#[derive(Clone, Debug, Default)]
pub struct GltfScene {
    pub meshes: Vec<GltfMesh>,
    pub skins: Vec<GltfSkin>,
    /// A VRM 0.x (`VRM`) or 1.0 (`VRMC_vrm`) humanoid: (canonical bone, glTF node).
    pub humanoid: Option<Vec<(HumanBone, usize)>>,
    /// Content read past, for the report (point and line primitives beside triangles).
    pub skipped: Vec<String>,
    /// Names of the meshes that have morph targets (their default weights are applied).
    pub morph_target_meshes: Vec<String>,
}

/// Required extensions this reader handles.
const SUPPORTED_REQUIRED_EXTENSIONS: &[&str] = &["KHR_mesh_quantization", "KHR_materials_unlit", "KHR_texture_transform"];

fn extras_of(raw: &gltf::json::extras::Extras) -> Option<serde_json::Value> {
    raw.as_ref().and_then(|r| serde_json::from_str(r.get()).ok())
}

/// Reads a glTF 2.0 asset from its bytes.
pub fn read_gltf(bytes: &[u8]) -> Result<GltfScene, FormatError> {
    let gltf::Gltf { document, blob } =
        gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| FormatError::BadGltf(e.to_string()))?;
    validate(&document)?;
    let buffers = load_buffers(&document, blob)?;
    let scene = document
        .default_scene()
        .or_else(|| document.scenes().next())
        .ok_or_else(|| FormatError::Unsupported("the file has no scene".into()))?;
    let mut parent_of_node = vec![None; document.nodes().len()];
    for node in document.nodes() {
        for child in node.children() {
            parent_of_node[child.index()] = Some(node.index());
        }
    }
    let world = world_matrices(&document, &parent_of_node);
    let skins = document.skins().map(|skin| read_skin(&skin, &buffers, &parent_of_node, &world)).collect::<Result<Vec<_>, _>>()?;
    let mut out = GltfScene { skins, humanoid: vrm_humanoid(bytes, document.nodes().len()), ..GltfScene::default() };
    let mut stack: Vec<gltf::Node> = scene.nodes().collect();
    stack.reverse();
    while let Some(node) = stack.pop() {
        if let Some(mesh) = node.mesh() {
            let placement = match node.skin() {
                Some(skin) => out.skins[skin.index()].bind_to_scene,
                None => world[node.index()],
            };
            if let Some(m) = read_mesh(&node, &mesh, placement, &buffers, &mut out.skipped)? {
                if mesh.primitives().any(|p| p.morph_targets().next().is_some()) {
                    out.morph_target_meshes.push(m.name.clone());
                }
                out.meshes.push(m);
            }
        }
        let mut children: Vec<gltf::Node> = node.children().collect();
        children.reverse();
        stack.extend(children);
    }
    Ok(out)
}

/// The `gltf` crate's validation, except that it refuses every required extension it does
/// not itself implement: those this reader handles pass, others are named.
fn validate(document: &gltf::Document) -> Result<(), FormatError> {
    use gltf::json::validation::Validate;
    let root = document.as_json();
    for ext in &root.extensions_required {
        if !SUPPORTED_REQUIRED_EXTENSIONS.contains(&ext.as_str()) && !gltf::json::extensions::ENABLED_EXTENSIONS.contains(&ext.as_str()) {
            let hint = if ext.contains("draco") || ext.contains("meshopt") { ": export without mesh compression" } else { "" };
            return Err(FormatError::Unsupported(format!("the file requires the extension {ext}{hint}")));
        }
    }
    // gltf-json 1.4's primitive check indexes the POSITION accessor before checking it exists.
    for (m, mesh) in root.meshes.iter().enumerate() {
        for primitive in &mesh.primitives {
            let position = primitive.attributes.get(&gltf::json::validation::Checked::Valid(gltf::Semantic::Positions));
            if position.is_some_and(|a| a.value() >= root.accessors.len()) {
                return Err(FormatError::BadGltf(format!("mesh {m}: the POSITION accessor does not exist")));
            }
        }
    }
    let mut errors = Vec::new();
    root.validate(root, gltf::json::Path::new, &mut |path, error| {
        if error != gltf::json::validation::Error::Unsupported {
            errors.push(format!("{}: {error}", path()));
        }
    });
    match errors.first() {
        None => Ok(()),
        Some(first) => Err(FormatError::BadGltf(format!("{first}{}", if errors.len() > 1 { format!(" (and {} more)", errors.len() - 1) } else { String::new() }))),
    }
}

/// The data of every buffer: the GLB binary chunk or a base64 `data:` URI. External files
/// are not reachable from bytes alone and are reported. Images are never decoded.
fn load_buffers(document: &gltf::Document, mut blob: Option<Vec<u8>>) -> Result<Vec<Vec<u8>>, FormatError> {
    use base64::Engine as _;
    let mut buffers = Vec::new();
    for buffer in document.buffers() {
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => blob
                .take()
                .ok_or_else(|| FormatError::BadGltf(format!("buffer {} refers to a GLB binary chunk that is missing", buffer.index())))?,
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                let (_, encoded) = uri
                    .split_once(";base64,")
                    .ok_or_else(|| FormatError::Unsupported(format!("buffer {}: only base64 data URIs are supported", buffer.index())))?;
                base64::engine::general_purpose::STANDARD
                    .decode(encoded)
                    .map_err(|e| FormatError::BadGltf(format!("buffer {}: bad base64 data: {e}", buffer.index())))?
            }
            gltf::buffer::Source::Uri(uri) => {
                return Err(FormatError::Unsupported(format!(
                    "buffer {} is an external file ('{uri}'): export as .glb or embed the buffers",
                    buffer.index()
                )))
            }
        };
        if data.len() < buffer.length() {
            return Err(FormatError::BadGltf(format!("buffer {} holds {} bytes, {} declared", buffer.index(), data.len(), buffer.length())));
        }
        buffers.push(data);
    }
    Ok(buffers)
}

/// World matrix of every node (its ancestors' local transforms composed).
fn world_matrices(document: &gltf::Document, parent_of_node: &[Option<usize>]) -> Vec<Mat4> {
    let local: Vec<Mat4> = document.nodes().map(|n| Mat4::from_cols_array_2d(&n.transform().matrix())).collect();
    (0..local.len())
        .map(|node| {
            let mut m = local[node];
            let mut at = parent_of_node[node];
            // A cycle is invalid glTF; the step cap keeps a broken file from hanging us.
            let mut steps = 0;
            while let Some(p) = at.filter(|_| steps < local.len()) {
                m = local[p] * m;
                at = parent_of_node[p];
                steps += 1;
            }
            m
        })
        .collect()
}

/// An accessor's elements decoded to f64 (exact for every component type), `count ×
/// components` values: normalised integers mapped to [0, 1] or [−1, 1] as glTF 2.0 §3.11
/// says, byte strides honoured, sparse values substituted.
fn accessor_values(accessor: &gltf::Accessor, buffers: &[Vec<u8>]) -> Result<Vec<f64>, FormatError> {
    use gltf::accessor::DataType;
    let bad = |what: String| FormatError::BadGltf(format!("accessor {}: {what}", accessor.index()));
    let components = accessor.dimensions().multiplicity();
    let data_type = accessor.data_type();
    let size = data_type.size();
    let normalized = accessor.normalized();
    let count = accessor.count();
    let decode = |bytes: &[u8]| -> f64 {
        let v = match data_type {
            DataType::I8 => bytes[0] as i8 as f64,
            DataType::U8 => bytes[0] as f64,
            DataType::I16 => i16::from_le_bytes([bytes[0], bytes[1]]) as f64,
            DataType::U16 => u16::from_le_bytes([bytes[0], bytes[1]]) as f64,
            DataType::U32 => u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]) as f64,
            DataType::F32 => f32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]) as f64,
        };
        match (normalized, data_type) {
            (true, DataType::I8) => (v / 127.0).max(-1.0),
            (true, DataType::U8) => v / 255.0,
            (true, DataType::I16) => (v / 32767.0).max(-1.0),
            (true, DataType::U16) => v / 65535.0,
            _ => v,
        }
    };
    let view_bytes = |view: &gltf::buffer::View| -> Result<&[u8], FormatError> {
        let data = buffers.get(view.buffer().index()).ok_or_else(|| bad("its buffer is missing".into()))?;
        data.get(view.offset()..view.offset() + view.length()).ok_or_else(|| bad("its buffer view runs past the buffer".into()))
    };
    // Matrices of 1- and 2-byte components pad each column to 4 bytes (§3.6.2.4).
    let (columns, rows) = match accessor.dimensions() {
        gltf::accessor::Dimensions::Mat2 => (2, 2),
        gltf::accessor::Dimensions::Mat3 => (3, 3),
        gltf::accessor::Dimensions::Mat4 => (4, 4),
        _ => (1, components),
    };
    let column_bytes = (rows * size).next_multiple_of(if columns > 1 { 4 } else { 1 });
    let element_bytes = columns * column_bytes;
    let read_element = |data: &[u8], at: usize, out: &mut [f64]| -> Result<(), FormatError> {
        let element = data.get(at..at + element_bytes).ok_or_else(|| bad("an element lies past its buffer view".into()))?;
        for c in 0..columns {
            for r in 0..rows {
                let o = c * column_bytes + r * size;
                out[c * rows + r] = decode(&element[o..o + size]);
            }
        }
        Ok(())
    };
    let mut values = vec![0.0; count * components];
    if let Some(view) = accessor.view() {
        let data = view_bytes(&view)?;
        let stride = view.stride().unwrap_or(element_bytes);
        for i in 0..count {
            read_element(data, accessor.offset() + i * stride, &mut values[i * components..(i + 1) * components])?;
        }
    }
    if let Some(sparse) = accessor.sparse() {
        let indices = sparse.indices();
        let index_data = view_bytes(&indices.view())?;
        let index_size = indices.index_type().size();
        let value_data = view_bytes(&sparse.values().view())?;
        for k in 0..sparse.count() {
            let at = indices.offset() + k * index_size;
            let b = index_data.get(at..at + index_size).ok_or_else(|| bad("sparse indices lie past their buffer view".into()))?;
            let index = match index_size {
                1 => b[0] as usize,
                2 => u16::from_le_bytes([b[0], b[1]]) as usize,
                _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize,
            };
            if index >= count {
                return Err(bad(format!("sparse index {index} is past the count {count}")));
            }
            read_element(value_data, sparse.values().offset() + k * element_bytes, &mut values[index * components..(index + 1) * components])?;
        }
    }
    Ok(values)
}

fn read_skin(skin: &gltf::Skin, buffers: &[Vec<u8>], parent_of_node: &[Option<usize>], world: &[Mat4]) -> Result<GltfSkin, FormatError> {
    let joints: Vec<gltf::Node> = skin.joints().collect();
    let inverse_bind_matrices: Vec<Mat4> = match skin.inverse_bind_matrices() {
        Some(accessor) => accessor_values(&accessor, buffers)?
            .chunks_exact(16)
            .map(|m| Mat4::from_cols_array(&std::array::from_fn(|k| m[k] as f32)))
            .collect(),
        None => vec![Mat4::IDENTITY; joints.len()],
    };
    if inverse_bind_matrices.len() != joints.len() {
        return Err(FormatError::BadGltf(format!("skin {}: {} inverse bind matrices for {} joints", skin.index(), inverse_bind_matrices.len(), joints.len())));
    }
    let node_to_joint = |node: usize| joints.iter().position(|j| j.index() == node);
    let parents = joints
        .iter()
        .map(|j| {
            // The nearest ancestor node that is a joint of this skin.
            let mut at = parent_of_node[j.index()];
            while let Some(node) = at {
                if let Some(joint) = node_to_joint(node) {
                    return Some(joint);
                }
                at = parent_of_node[node];
            }
            None
        })
        .collect();
    for (joint, ibm) in joints.iter().zip(&inverse_bind_matrices) {
        if ibm.determinant().abs() < 1e-12 || !ibm.is_finite() {
            return Err(FormatError::BadGltf(format!("skin {}: joint '{}' has a singular inverse bind matrix", skin.index(), joint.name().unwrap_or(""))));
        }
    }
    // M_j = world(joint j) · IBM_j: one matrix for a scene at rest (see the module header).
    let bind: Vec<Mat4> = joints.iter().zip(&inverse_bind_matrices).map(|(j, ibm)| world[j.index()] * *ibm).collect();
    let scale = bind.first().map_or(1.0, |m| m.to_cols_array().iter().fold(0.0f32, |a, v| a.max(v.abs())).max(1e-6));
    let agree = bind.iter().all(|m| m.abs_diff_eq(bind[0], 1e-4 * scale));
    let bind_to_scene = if agree && !bind.is_empty() { bind[0] } else { Mat4::IDENTITY };
    Ok(GltfSkin {
        joint_names: joints.iter().map(|j| j.name().map(str::to_owned).unwrap_or_else(|| format!("joint{}", j.index()))).collect(),
        joint_nodes: joints.iter().map(|j| j.index()).collect(),
        parents,
        bind_positions: inverse_bind_matrices.iter().map(|ibm| bind_to_scene.transform_point3(ibm.inverse().transform_point3(Vec3::ZERO))).collect(),
        inverse_bind_matrices,
        bind_to_scene,
    })
}

/// Triangles of a primitive's index sequence in its mode (lists, strips, fans).
fn primitive_triangles(mode: gltf::mesh::Mode, indices: &[u32]) -> Vec<[u32; 3]> {
    use gltf::mesh::Mode;
    match mode {
        Mode::Triangles => indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
        // Every other strip triangle is wound the other way round (§3.7.2.1).
        Mode::TriangleStrip => (2..indices.len())
            .map(|i| if i % 2 == 0 { [indices[i - 2], indices[i - 1], indices[i]] } else { [indices[i - 1], indices[i - 2], indices[i]] })
            .collect(),
        Mode::TriangleFan => (2..indices.len()).map(|i| [indices[0], indices[i - 1], indices[i]]).collect(),
        _ => Vec::new(),
    }
}

/// The four largest influences of a vertex, normalised; `None` when all weights are zero.
fn strongest_four(all: &mut Vec<(u16, f32)>) -> Option<[(u16, f32); 4]> {
    all.retain(|&(_, w)| w > 0.0);
    all.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    all.truncate(4);
    let total: f32 = all.iter().map(|e| e.1).sum();
    (total > 0.0).then(|| std::array::from_fn(|k| all.get(k).map_or((0, 0.0), |&(j, w)| (j, w / total))))
}

fn read_mesh(
    node: &gltf::Node,
    mesh: &gltf::Mesh,
    placement: Mat4,
    buffers: &[Vec<u8>],
    skipped: &mut Vec<String>,
) -> Result<Option<GltfMesh>, FormatError> {
    use gltf::mesh::Mode;
    use gltf::Semantic;
    let mesh_name = mesh.name().or(node.name()).map(str::to_owned).unwrap_or_else(|| format!("mesh{}", mesh.index()));
    let bad = |what: &str| FormatError::BadGltf(format!("mesh '{mesh_name}': {what}"));
    let skinned = node.skin().is_some();
    let mirrored = placement.determinant() < 0.0;
    let morph_weights: Vec<f32> = node.weights().or(mesh.weights()).map(<[f32]>::to_vec).unwrap_or_default();
    let mut positions: Vec<Vec3> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::new();
    let mut uv: Option<Vec<Vec2>> = Some(Vec::new());
    let mut influences: Option<Vec<[(u16, f32); 4]>> = skinned.then(Vec::new);
    let mut other_modes = Vec::new();
    for primitive in mesh.primitives() {
        if matches!(primitive.mode(), Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip) {
            other_modes.push(format!("{:?}", primitive.mode()));
            continue;
        }
        let Some(position_accessor) = primitive.get(&Semantic::Positions) else { continue };
        let mut points: Vec<f64> = accessor_values(&position_accessor, buffers)?;
        if position_accessor.dimensions().multiplicity() != 3 {
            return Err(bad("POSITION is not a 3-vector"));
        }
        let count = points.len() / 3;
        for (k, target) in primitive.morph_targets().enumerate() {
            let (Some(weight), Some(displacements)) = (morph_weights.get(k).filter(|w| **w != 0.0), target.positions()) else { continue };
            let d = accessor_values(&displacements, buffers)?;
            if d.len() != points.len() {
                return Err(bad("a morph target's POSITION count differs from the mesh's"));
            }
            for (p, d) in points.iter_mut().zip(d) {
                *p += *weight as f64 * d;
            }
        }
        let base = positions.len() as u32;
        positions.extend(points.chunks_exact(3).map(|p| placement.transform_point3(Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32))));
        if let Some(all) = &mut uv {
            match primitive.get(&Semantic::TexCoords(0)) {
                Some(accessor) => all.extend(accessor_values(&accessor, buffers)?.chunks_exact(2).map(|c| Vec2::new(c[0] as f32, c[1] as f32))),
                None => uv = None,
            }
        }
        if let Some(all) = &mut influences {
            let mut sets: Vec<(Vec<f64>, Vec<f64>)> = Vec::new();
            for set in 0.. {
                match (primitive.get(&Semantic::Joints(set)), primitive.get(&Semantic::Weights(set))) {
                    (Some(j), Some(w)) => sets.push((accessor_values(&j, buffers)?, accessor_values(&w, buffers)?)),
                    _ => break,
                }
            }
            if sets.is_empty() || sets.iter().any(|(j, w)| j.len() != 4 * count || w.len() != 4 * count) {
                influences = None;
            } else {
                for v in 0..count {
                    let mut acc: Vec<(u16, f32)> = Vec::with_capacity(4 * sets.len());
                    for (j, w) in &sets {
                        for k in 0..4 {
                            let (joint, weight) = (j[4 * v + k] as u16, w[4 * v + k] as f32);
                            match acc.iter_mut().find(|e| e.0 == joint) {
                                Some(e) => e.1 += weight,
                                None => acc.push((joint, weight)),
                            }
                        }
                    }
                    all.push(strongest_four(&mut acc).unwrap_or([(0, 1.0), (0, 0.0), (0, 0.0), (0, 0.0)]));
                }
            }
        }
        let indices: Vec<u32> = match primitive.indices() {
            Some(accessor) => accessor_values(&accessor, buffers)?.into_iter().map(|i| i as u32).collect(),
            None => (0..count as u32).collect(),
        };
        if primitive.mode() == Mode::Triangles && indices.len() % 3 != 0 {
            return Err(bad("index count is not a multiple of 3"));
        }
        for t in primitive_triangles(primitive.mode(), &indices) {
            if t.iter().any(|&i| i as usize >= count) {
                return Err(bad("an index is past the vertex count"));
            }
            // Strips and fans repeat vertices to restart: those triangles have no area.
            if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
                continue;
            }
            let t = if mirrored { [t[0], t[2], t[1]] } else { t };
            triangles.push(t.map(|i| base + i));
        }
    }
    if triangles.is_empty() && !other_modes.is_empty() {
        return Err(FormatError::Unsupported(format!(
            "mesh '{mesh_name}' has only {} primitives; Regrade needs triangle meshes",
            other_modes.join(", ")
        )));
    }
    if !other_modes.is_empty() {
        skipped.push(format!("mesh '{mesh_name}': {} primitives", other_modes.join(", ")));
    }
    if positions.is_empty() {
        return Ok(None);
    }
    if uv.as_ref().is_some_and(|u| u.len() != positions.len()) || influences.as_ref().is_some_and(|w| w.len() != positions.len()) {
        return Err(bad("attribute counts differ from the position count"));
    }
    if positions.iter().any(|p| !p.is_finite()) {
        return Err(bad("a position is NaN or infinite"));
    }
    let first = mesh.primitives().next();
    Ok(Some(GltfMesh {
        name: mesh_name,
        mesh: TriMesh::new(positions, triangles),
        uv: uv.filter(|u| !u.is_empty()),
        skin: node.skin().map(|s| s.index()),
        influences,
        material: first.as_ref().and_then(|p| p.material().name().map(str::to_owned)),
        material_color: first.as_ref().filter(|p| p.material().index().is_some()).map(|p| p.material().pbr_metallic_roughness().base_color_factor()),
        extras: extras_of(mesh.extras()).or_else(|| extras_of(node.extras())),
        parts: Vec::new(),
    }))
}

/// The humanoid bones a VRM file declares: VRM 0.x `extensions.VRM.humanoid.humanBones`
/// (a list of `{bone, node}`) or VRM 1.0 `extensions.VRMC_vrm.humanoid.humanBones` (an
/// object `{bone: {node}}`). Bones with unknown names or nodes are left out.
fn vrm_humanoid(bytes: &[u8], node_count: usize) -> Option<Vec<(HumanBone, usize)>> {
    let json: serde_json::Value = if bytes.starts_with(b"glTF") {
        let length = u32::from_le_bytes(bytes.get(12..16)?.try_into().ok()?) as usize;
        serde_json::from_slice(bytes.get(20..20 + length)?).ok()?
    } else {
        serde_json::from_slice(bytes).ok()?
    };
    let extensions = json.get("extensions")?;
    let node_of = |v: &serde_json::Value| v.get("node").and_then(serde_json::Value::as_u64).map(|n| n as usize).filter(|&n| n < node_count);
    let bones: Vec<(HumanBone, usize)> = if let Some(list) = extensions.pointer("/VRMC_vrm/humanoid/humanBones").and_then(|v| v.as_object()) {
        list.iter().filter_map(|(name, v)| Some((HumanBone::parse(name)?, node_of(v)?))).collect()
    } else {
        let list = extensions.pointer("/VRM/humanoid/humanBones")?.as_array()?;
        list.iter().filter_map(|v| Some((HumanBone::parse(v.get("bone")?.as_str()?)?, node_of(v)?))).collect()
    };
    (!bones.is_empty()).then_some(bones)
}

impl GltfMesh {
    /// Whether the node carrying the mesh has a skin.
    pub fn skinned(&self) -> bool {
        self.skin.is_some()
    }
}
