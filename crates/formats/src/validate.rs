//! Structural checks of a glTF 2.0 asset before it is decoded, so that files from anywhere
//! fail with a clear message instead of a panic, a hang or silently dropped geometry.
//!
//! The `gltf` crate checks the JSON's indices and enums, but not that accessors lie inside
//! their buffer views, views inside their buffers and buffers inside the data present (an
//! accessor out of bounds reads as *absent*: a primitive would vanish), nor that the node
//! hierarchy is a forest (a cycle would make the reader loop forever). These checks run on
//! the raw bytes first:
//! 1. the container: GLB header (magic, version 2, declared length against the bytes
//!    present), JSON and BIN chunk headers and lengths; or JSON text;
//! 2. the declared sizes against [`Limits`] *before* anything is allocated for them
//!    (accessor counts in the millions, gigabyte buffers): code `too_large`;
//! 3. bounds: buffers against their data, views against buffers, accessors (and sparse
//!    parts) against views, with checked arithmetic;
//! 4. the node hierarchy: every node has at most one parent, no cycles, bounded depth.
//!
//! Notation: `declared` = what the JSON says, `present` = bytes actually in the file.

use serde_json::Value;

use crate::FormatError;

/// Caps on what one file may declare. The defaults admit characters and garments far above
/// the paper's sizes (≤ 18.5k garment triangles) while keeping a wasm32 instance (4 GiB at
/// most) well clear of its memory limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Bytes of the file itself.
    pub max_file_bytes: usize,
    /// Vertices over all mesh primitives of the file.
    pub max_vertices: u64,
    /// Triangles over all mesh primitives of the file.
    pub max_triangles: u64,
    /// Bytes the decoded accessors and buffers would take.
    pub max_decoded_bytes: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Self { max_file_bytes: 512 << 20, max_vertices: 2_000_000, max_triangles: 4_000_000, max_decoded_bytes: 1 << 30 }
    }
}

const GLB_MAGIC: &[u8; 4] = b"glTF";
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;
/// Deepest node nesting accepted (the reader walks the hierarchy recursively).
const MAX_NODE_DEPTH: usize = 256;

fn bad(message: impl Into<String>) -> FormatError {
    FormatError::BadGltf(message.into())
}

fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    bytes.get(at..at + 4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

/// The JSON text and the BIN chunk (if any) of a GLB or `.gltf` file.
fn split_container(bytes: &[u8]) -> Result<(&[u8], Option<&[u8]>), FormatError> {
    if bytes.is_empty() {
        return Err(bad("the file is empty"));
    }
    if !bytes.starts_with(GLB_MAGIC) {
        let first = bytes.iter().find(|b| !b.is_ascii_whitespace());
        if first == Some(&b'{') || bytes.starts_with(&[0xEF, 0xBB, 0xBF]) {
            return Ok((bytes, None));
        }
        let shown: String = bytes.iter().take(4).map(|&b| if b.is_ascii_graphic() { b as char } else { '.' }).collect();
        return Err(bad(format!("neither a binary glTF (it starts with '{shown}', not 'glTF') nor glTF JSON")));
    }
    let (Some(version), Some(length)) = (u32_at(bytes, 4), u32_at(bytes, 8)) else {
        return Err(bad(format!("truncated GLB: {} bytes, shorter than its 12-byte header", bytes.len())));
    };
    if version != 2 {
        return Err(FormatError::Unsupported(format!("GLB version {version}; only glTF 2.0 is supported (re-export it as glTF 2.0)")));
    }
    let declared = length as usize;
    if declared > bytes.len() {
        return Err(bad(format!("truncated GLB: its header declares {declared} bytes, the file has {}", bytes.len())));
    }
    if declared < 20 {
        return Err(bad(format!("GLB header declares {declared} bytes, too short for a JSON chunk")));
    }
    let glb = &bytes[..declared];
    let (json_length, json_type) = (u32_at(glb, 12).unwrap_or(0) as usize, u32_at(glb, 16).unwrap_or(0));
    if json_type != CHUNK_JSON {
        return Err(bad(format!("the first GLB chunk is of type 0x{json_type:08X}, not JSON")));
    }
    let json_end = 20usize.checked_add(json_length).filter(|&end| end <= glb.len()).ok_or_else(|| {
        bad(format!("the GLB JSON chunk declares {json_length} bytes, past the end of the file ({} bytes left)", glb.len() - 20))
    })?;
    let json = &glb[20..json_end];
    let rest = &glb[json_end..];
    if rest.len() < 8 {
        return Ok((json, None));
    }
    let (bin_length, bin_type) = (u32_at(rest, 0).unwrap_or(0) as usize, u32_at(rest, 4).unwrap_or(0));
    if bin_type != CHUNK_BIN {
        // Chunks of other types are to be ignored (glTF 2.0 §4.4.3.2); only the second may be BIN.
        return Ok((json, None));
    }
    if bin_length > rest.len() - 8 {
        return Err(bad(format!("the GLB BIN chunk declares {bin_length} bytes, past the end of the file ({} bytes left)", rest.len() - 8)));
    }
    Ok((json, Some(&rest[8..8 + bin_length])))
}

fn array<'a>(root: &'a Value, key: &str) -> Result<&'a [Value], FormatError> {
    match root.get(key) {
        None => Ok(&[]),
        Some(Value::Array(items)) => Ok(items),
        Some(_) => Err(bad(format!("'{key}' is not an array"))),
    }
}

/// A non-negative integer property (`default` when absent).
fn integer(object: &Value, key: &str, default: u64, what: &str) -> Result<u64, FormatError> {
    match object.get(key) {
        None => Ok(default),
        Some(v) => v.as_u64().ok_or_else(|| bad(format!("{what}: '{key}' is not a non-negative integer"))),
    }
}

fn reference(object: &Value, key: &str, count: usize, what: &str) -> Result<Option<usize>, FormatError> {
    match object.get(key) {
        None => Ok(None),
        Some(v) => match v.as_u64() {
            Some(i) if (i as usize) < count => Ok(Some(i as usize)),
            _ => Err(bad(format!("{what}: '{key}' = {v} refers to nothing ({count} exist)"))),
        },
    }
}

fn component_size(component_type: u64) -> Option<u64> {
    match component_type {
        5120 | 5121 => Some(1),
        5122 | 5123 => Some(2),
        5125 | 5126 => Some(4),
        _ => None,
    }
}

fn component_count(kind: &str) -> Option<u64> {
    Some(match kind {
        "SCALAR" => 1,
        "VEC2" => 2,
        "VEC3" => 3,
        "VEC4" | "MAT2" => 4,
        "MAT3" => 9,
        "MAT4" => 16,
        _ => return None,
    })
}

/// Byte length of a buffer's data as present: the BIN chunk, or a base64 data URI's
/// decoded size. `None` for an external file (reported later by the reader).
fn present_buffer_bytes(buffer: &Value, bin: Option<&[u8]>) -> Option<u64> {
    match buffer.get("uri").and_then(Value::as_str) {
        None => Some(bin.map_or(0, |b| b.len() as u64)),
        Some(uri) => {
            let (_, encoded) = uri.strip_prefix("data:")?.split_once(";base64,")?;
            let padding = encoded.bytes().rev().take_while(|&b| b == b'=').count() as u64;
            Some((encoded.len() as u64 / 4 * 3).saturating_sub(padding))
        }
    }
}

fn too_large(message: String) -> FormatError {
    FormatError::TooLarge(message)
}

/// The declared sizes against the limits, before anything is read.
fn check_declared_sizes(root: &Value, limits: &Limits) -> Result<(), FormatError> {
    let accessors = array(root, "accessors")?;
    let mut decoded: u64 = 0;
    for buffer in array(root, "buffers")? {
        decoded = decoded.saturating_add(integer(buffer, "byteLength", 0, "buffer")?);
    }
    for (i, accessor) in accessors.iter().enumerate() {
        let what = format!("accessor {i}");
        let count = integer(accessor, "count", 0, &what)?;
        let components = accessor.get("type").and_then(Value::as_str).and_then(component_count).unwrap_or(16);
        // Decoded to 4-byte numbers (f32 / u32), whatever the stored type.
        decoded = decoded.saturating_add(count.saturating_mul(components).saturating_mul(4));
        if let Some(sparse) = accessor.get("sparse") {
            decoded = decoded.saturating_add(integer(sparse, "count", 0, &what)?.saturating_mul(components + 1).saturating_mul(4));
        }
    }
    let (mut vertices, mut triangles) = (0u64, 0u64);
    for mesh in array(root, "meshes")? {
        for primitive in array(mesh, "primitives")? {
            let count_of = |index: Option<&Value>| index.and_then(Value::as_u64).and_then(|i| accessors.get(i as usize)).and_then(|a| a.get("count")).and_then(Value::as_u64);
            let position_count = count_of(primitive.get("attributes").and_then(|a| a.get("POSITION"))).unwrap_or(0);
            vertices = vertices.saturating_add(position_count);
            triangles = triangles.saturating_add(count_of(primitive.get("indices")).unwrap_or(position_count) / 3);
        }
    }
    let mb = |bytes: u64| bytes as f64 / (1u64 << 20) as f64;
    if vertices > limits.max_vertices {
        return Err(too_large(format!("the file declares {vertices} vertices, more than the limit of {}", limits.max_vertices)));
    }
    if triangles > limits.max_triangles {
        return Err(too_large(format!("the file declares {triangles} triangles, more than the limit of {}", limits.max_triangles)));
    }
    if decoded > limits.max_decoded_bytes {
        return Err(too_large(format!(
            "the file declares {:.0} MB of buffers and accessors, more than the limit of {:.0} MB",
            mb(decoded),
            mb(limits.max_decoded_bytes)
        )));
    }
    Ok(())
}

/// Buffers, views and accessors against each other.
fn check_bounds(root: &Value, bin: Option<&[u8]>) -> Result<(), FormatError> {
    let buffers = array(root, "buffers")?;
    let views = array(root, "bufferViews")?;
    let accessors = array(root, "accessors")?;
    let mut buffer_lengths = Vec::with_capacity(buffers.len());
    for (i, buffer) in buffers.iter().enumerate() {
        let declared = integer(buffer, "byteLength", 0, &format!("buffer {i}"))?;
        // A meshopt fallback buffer has no data by design (the reader reports the extension).
        let fallback = buffer.pointer("/extensions/EXT_meshopt_compression/fallback").and_then(Value::as_bool) == Some(true);
        if let Some(present) = present_buffer_bytes(buffer, if i == 0 { bin } else { None }).filter(|_| !fallback) {
            if present < declared {
                return Err(bad(format!("buffer {i} declares {declared} bytes, the file holds {present}")));
            }
        }
        buffer_lengths.push(declared);
    }
    // (byte length, stride) of every view.
    let mut view_shapes = Vec::with_capacity(views.len());
    for (i, view) in views.iter().enumerate() {
        let what = format!("buffer view {i}");
        let buffer = reference(view, "buffer", buffers.len(), &what)?.ok_or_else(|| bad(format!("{what} has no buffer")))?;
        let offset = integer(view, "byteOffset", 0, &what)?;
        let length = integer(view, "byteLength", 0, &what)?;
        if offset.checked_add(length).is_none_or(|end| end > buffer_lengths[buffer]) {
            return Err(bad(format!("{what} (bytes {offset} + {length}) is out of the bounds of buffer {buffer} ({} bytes)", buffer_lengths[buffer])));
        }
        let stride = integer(view, "byteStride", 0, &what)?;
        if stride != 0 && !(4..=252).contains(&stride) {
            return Err(bad(format!("{what}: byteStride {stride} is outside 4..252")));
        }
        view_shapes.push((length, stride));
    }
    // The last byte an element run needs: offset + stride × (count − 1) + element size.
    let run_end = |offset: u64, stride: u64, count: u64, element: u64| offset.checked_add(stride.checked_mul(count - 1)?)?.checked_add(element);
    for (i, accessor) in accessors.iter().enumerate() {
        let what = format!("accessor {i}");
        let count = integer(accessor, "count", 0, &what)?;
        if count == 0 {
            return Err(bad(format!("{what} has count 0 (glTF requires at least 1)")));
        }
        let component = component_size(integer(accessor, "componentType", 0, &what)?).ok_or_else(|| bad(format!("{what}: unknown componentType")))?;
        let kind = accessor.get("type").and_then(Value::as_str).unwrap_or("");
        let element = component * component_count(kind).ok_or_else(|| bad(format!("{what}: unknown type '{kind}'")))?;
        if let Some(view) = reference(accessor, "bufferView", views.len(), &what)? {
            let (length, stride) = view_shapes[view];
            let stride = if stride == 0 { element } else { stride };
            if stride < element {
                return Err(bad(format!("{what}: elements of {element} bytes do not fit buffer view {view}'s stride of {stride}")));
            }
            let offset = integer(accessor, "byteOffset", 0, &what)?;
            if run_end(offset, stride, count, element).is_none_or(|end| end > length) {
                return Err(bad(format!("{what} ({count} elements from byte {offset}) is out of the bounds of buffer view {view} ({length} bytes)")));
            }
        }
        if let Some(sparse) = accessor.get("sparse") {
            let sparse_count = integer(sparse, "count", 0, &what)?;
            if sparse_count == 0 || sparse_count > count {
                return Err(bad(format!("{what}: sparse count {sparse_count} is not within 1..{count}")));
            }
            for (part, size) in [("indices", None), ("values", Some(element))] {
                let part_value = sparse.get(part).ok_or_else(|| bad(format!("{what}: sparse accessor without {part}")))?;
                let part_what = format!("{what} sparse {part}");
                let size = match size {
                    Some(s) => s,
                    None => component_size(integer(part_value, "componentType", 0, &part_what)?).ok_or_else(|| bad(format!("{part_what}: unknown componentType")))?,
                };
                let view = reference(part_value, "bufferView", views.len(), &part_what)?.ok_or_else(|| bad(format!("{part_what} has no buffer view")))?;
                let offset = integer(part_value, "byteOffset", 0, &part_what)?;
                if run_end(offset, size, sparse_count, size).is_none_or(|end| end > view_shapes[view].0) {
                    return Err(bad(format!("{part_what} is out of the bounds of buffer view {view}")));
                }
            }
        }
    }
    // Attributes of one primitive describe the same vertices.
    for (m, mesh) in array(root, "meshes")?.iter().enumerate() {
        for (p, primitive) in array(mesh, "primitives")?.iter().enumerate() {
            let Some(attributes) = primitive.get("attributes").and_then(Value::as_object) else { continue };
            let mut counts = attributes.iter().map(|(name, index)| {
                let count = index.as_u64().and_then(|i| accessors.get(i as usize)).and_then(|a| a.get("count")).and_then(Value::as_u64);
                (name, count)
            });
            if let Some((first_name, first)) = counts.next() {
                if let Some((name, count)) = counts.find(|(_, c)| *c != first) {
                    return Err(bad(format!(
                        "mesh {m} primitive {p}: attribute {name} has {} elements, {first_name} has {}",
                        count.unwrap_or(0),
                        first.unwrap_or(0)
                    )));
                }
            }
        }
    }
    Ok(())
}

/// The node hierarchy is a forest of bounded depth.
fn check_nodes(root: &Value) -> Result<(), FormatError> {
    let nodes = array(root, "nodes")?;
    let mut parent: Vec<Option<usize>> = vec![None; nodes.len()];
    for (i, node) in nodes.iter().enumerate() {
        for child in array(node, "children")? {
            let c = child.as_u64().map(|c| c as usize).filter(|&c| c < nodes.len()).ok_or_else(|| bad(format!("node {i}: child {child} refers to nothing")))?;
            if c == i || parent[c].is_some_and(|p| p != i) {
                return Err(bad(format!("node {c} has more than one parent (the node hierarchy must be a tree)")));
            }
            parent[c] = Some(i);
        }
    }
    for start in 0..nodes.len() {
        let (mut at, mut depth) = (start, 0);
        while let Some(p) = parent[at] {
            depth += 1;
            if depth > MAX_NODE_DEPTH.min(nodes.len()) {
                return Err(bad(if depth > nodes.len() {
                    format!("node {start} is its own ancestor (a cycle in the node hierarchy)")
                } else {
                    format!("the node hierarchy is deeper than {MAX_NODE_DEPTH} levels")
                }));
            }
            at = p;
        }
    }
    Ok(())
}

/// Checks a glTF 2.0 file's container, declared sizes, bounds and node hierarchy.
pub fn check_gltf(bytes: &[u8], limits: &Limits) -> Result<(), FormatError> {
    if bytes.len() > limits.max_file_bytes {
        return Err(too_large(format!("the file has {} bytes, more than the limit of {}", bytes.len(), limits.max_file_bytes)));
    }
    let (json, bin) = split_container(bytes)?;
    let root: Value = serde_json::from_slice(json.strip_prefix(&[0xEF, 0xBB, 0xBF]).unwrap_or(json))
        .map_err(|e| bad(format!("the JSON is broken: {e}")))?;
    if !root.is_object() {
        return Err(bad("the JSON is not an object"));
    }
    let version = root.get("asset").and_then(|a| a.get("version")).and_then(Value::as_str).unwrap_or("");
    if !version.starts_with("2.") {
        return Err(FormatError::Unsupported(format!(
            "asset version '{version}'; only glTF 2.0 is supported (re-export it as glTF 2.0)"
        )));
    }
    check_declared_sizes(&root, limits)?;
    check_bounds(&root, bin)?;
    check_nodes(&root)
}

/// [`check_gltf`], then [`read_gltf`](crate::read_gltf).
pub fn read_gltf_checked(bytes: &[u8], limits: &Limits) -> Result<crate::GltfScene, FormatError> {
    check_gltf(bytes, limits)?;
    crate::read_gltf(bytes)
}

/// [`check_gltf`], then [`read_character`](crate::read_character).
pub fn read_character_checked(bytes: &[u8], limits: &Limits) -> Result<crate::DressedCharacter, FormatError> {
    check_gltf(bytes, limits)?;
    crate::read_character(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gltf(buffers: &str) -> Vec<u8> {
        format!(r#"{{"asset": {{"version": "2.0"}}, "buffers": [{{"byteLength": 4, "uri": "data:application/octet-stream;base64,AAAAAA=="}}, {buffers}]}}"#).into_bytes()
    }

    #[test]
    fn a_meshopt_fallback_buffer_needs_no_data_but_another_buffer_does() {
        let fallback = gltf(r#"{"byteLength": 100, "extensions": {"EXT_meshopt_compression": {"fallback": true}}}"#);
        assert!(check_gltf(&fallback, &Limits::default()).is_ok());
        let missing = gltf(r#"{"byteLength": 100}"#);
        assert_eq!(check_gltf(&missing, &Limits::default()).map_err(|e| e.code()), Err("bad_gltf"));
    }
}
