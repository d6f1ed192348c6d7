//! Reading glTF 2.0 (`.glb`, or `.gltf` with embedded / data-URI buffers) into meshes with
//! their skins, texture coordinates, materials and `extras`.
//!
//! Each glTF mesh becomes one [`GltfMesh`]: all its triangle primitives concatenated.
//! Unskinned meshes are moved to the scene frame by their node's world transform; a skinned
//! mesh's vertices are already in its bind pose (glTF ignores the node transform of a
//! skinned mesh), and its joints' bind positions come from the inverse bind matrices.

use glam::{Mat4, Vec2, Vec3};
use regrade_core::TriMesh;

use crate::FormatError;

/// A glTF skin: its joints in skin order, with names, parents and bind positions.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfSkin {
    pub joint_names: Vec<String>,
    /// Parent of each joint as an index into this skin's joints (`None` for roots).
    pub parents: Vec<Option<usize>>,
    /// Bind-pose joint positions (metres, scene frame): the translation of inverse(IBM).
    pub bind_positions: Vec<Vec3>,
    pub inverse_bind_matrices: Vec<Mat4>,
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
    /// JOINTS_0 / WEIGHTS_0 per vertex, joints as indices into the skin's joints.
    pub influences: Option<Vec<[(u16, f32); 4]>>,
    /// Name and base colour (linear RGBA) of the first primitive's material.
    pub material: Option<String>,
    pub material_color: Option<[f32; 4]>,
    /// The mesh's `extras`, else its node's.
    pub extras: Option<serde_json::Value>,
}

/// The meshes and skins of a glTF scene.
#[derive(Clone, Debug, Default)]
pub struct GltfScene {
    pub meshes: Vec<GltfMesh>,
    pub skins: Vec<GltfSkin>,
}

fn extras_of(raw: &gltf::json::extras::Extras) -> Option<serde_json::Value> {
    raw.as_ref().and_then(|r| serde_json::from_str(r.get()).ok())
}

/// Reads a glTF 2.0 asset from its bytes.
pub fn read_gltf(bytes: &[u8]) -> Result<GltfScene, FormatError> {
    let gltf::Gltf { document, blob } = gltf::Gltf::from_slice(bytes).map_err(|e| FormatError::BadGltf(e.to_string()))?;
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
    let skins = document.skins().map(|skin| read_skin(&skin, &buffers, &parent_of_node)).collect::<Result<Vec<_>, _>>()?;
    let mut meshes = Vec::new();
    for node in scene.nodes() {
        collect_meshes(&node, Mat4::IDENTITY, &buffers, &mut meshes)?;
    }
    Ok(GltfScene { meshes, skins })
}

/// The data of every buffer: the GLB binary chunk or a base64 `data:` URI. External files
/// are not reachable from bytes alone and are reported. Images are never decoded.
fn load_buffers(document: &gltf::Document, mut blob: Option<Vec<u8>>) -> Result<Vec<Vec<u8>>, FormatError> {
    use base64::Engine as _;
    let mut buffers = Vec::new();
    for buffer in document.buffers() {
        let mut data = match buffer.source() {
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
        while data.len() % 4 != 0 {
            data.push(0);
        }
        buffers.push(data);
    }
    Ok(buffers)
}

fn read_skin(skin: &gltf::Skin, buffers: &[Vec<u8>], parent_of_node: &[Option<usize>]) -> Result<GltfSkin, FormatError> {
    let joints: Vec<gltf::Node> = skin.joints().collect();
    let reader = skin.reader(|b| buffers.get(b.index()).map(|d| &d[..]));
    let inverse_bind_matrices: Vec<Mat4> = match reader.read_inverse_bind_matrices() {
        Some(matrices) => matrices.map(|m| Mat4::from_cols_array_2d(&m)).collect(),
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
    let mut bind_positions = Vec::with_capacity(joints.len());
    for (joint, ibm) in joints.iter().zip(&inverse_bind_matrices) {
        if ibm.determinant().abs() < 1e-12 || !ibm.is_finite() {
            return Err(FormatError::BadGltf(format!("skin {}: joint '{}' has a singular inverse bind matrix", skin.index(), joint.name().unwrap_or(""))));
        }
        bind_positions.push(ibm.inverse().transform_point3(Vec3::ZERO));
    }
    Ok(GltfSkin {
        joint_names: joints.iter().map(|j| j.name().map(str::to_owned).unwrap_or_else(|| format!("joint{}", j.index()))).collect(),
        parents,
        bind_positions,
        inverse_bind_matrices,
    })
}

fn collect_meshes(node: &gltf::Node, parent: Mat4, buffers: &[Vec<u8>], out: &mut Vec<GltfMesh>) -> Result<(), FormatError> {
    let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
    if let Some(mesh) = node.mesh() {
        let mesh_name = mesh.name().or(node.name()).map(str::to_owned).unwrap_or_else(|| format!("mesh{}", mesh.index()));
        let bad = |what: &str| FormatError::BadGltf(format!("mesh '{mesh_name}': {what}"));
        let skinned = node.skin().is_some();
        let transform = if skinned { Mat4::IDENTITY } else { world };
        let mut positions: Vec<Vec3> = Vec::new();
        let mut triangles: Vec<[u32; 3]> = Vec::new();
        let mut uv: Option<Vec<Vec2>> = Some(Vec::new());
        let mut influences: Option<Vec<[(u16, f32); 4]>> = skinned.then(Vec::new);
        for primitive in mesh.primitives() {
            if primitive.mode() != gltf::mesh::Mode::Triangles {
                return Err(FormatError::Unsupported(format!(
                    "mesh '{mesh_name}' has a {:?} primitive; only triangles are supported",
                    primitive.mode()
                )));
            }
            let reader = primitive.reader(|b| buffers.get(b.index()).map(|d| &d[..]));
            let Some(points) = reader.read_positions() else { continue };
            let base = positions.len() as u32;
            positions.extend(points.map(|p| transform.transform_point3(Vec3::from(p))));
            let count = positions.len() as u32 - base;
            if let Some(all) = &mut uv {
                match reader.read_tex_coords(0) {
                    Some(coords) => all.extend(coords.into_f32().map(Vec2::from)),
                    None => uv = None,
                }
            }
            if let Some(all) = &mut influences {
                match (reader.read_joints(0), reader.read_weights(0)) {
                    (Some(joints), Some(weights)) => {
                        all.extend(joints.into_u16().zip(weights.into_f32()).map(|(j, w)| [0, 1, 2, 3].map(|k| (j[k], w[k]))))
                    }
                    _ => influences = None,
                }
            }
            let indices: Vec<u32> = match reader.read_indices() {
                Some(indices) => indices.into_u32().collect(),
                None => (0..count).collect(),
            };
            if indices.len() % 3 != 0 {
                return Err(bad("index count is not a multiple of 3"));
            }
            for t in indices.chunks_exact(3) {
                if t.iter().any(|&i| i >= count) {
                    return Err(bad("an index is past the vertex count"));
                }
                triangles.push([base + t[0], base + t[1], base + t[2]]);
            }
        }
        if uv.as_ref().is_some_and(|u| u.len() != positions.len()) || influences.as_ref().is_some_and(|w| w.len() != positions.len()) {
            return Err(bad("attribute counts differ from the position count"));
        }
        if positions.iter().any(|p| !p.is_finite()) {
            return Err(bad("a position is NaN or infinite"));
        }
        out.push(GltfMesh {
            name: mesh_name,
            mesh: TriMesh::new(positions, triangles),
            uv: uv.filter(|u| !u.is_empty()),
            skin: node.skin().map(|s| s.index()),
            influences,
            material: mesh.primitives().next().and_then(|p| p.material().name().map(str::to_owned)),
            material_color: mesh.primitives().next().filter(|p| p.material().index().is_some()).map(|p| p.material().pbr_metallic_roughness().base_color_factor()),
            extras: extras_of(mesh.extras()).or_else(|| extras_of(node.extras())),
        });
    }
    for child in node.children() {
        collect_meshes(&child, world, buffers, out)?;
    }
    Ok(())
}

impl GltfMesh {
    /// Whether the node carrying the mesh has a skin.
    pub fn skinned(&self) -> bool {
        self.skin.is_some()
    }
}
