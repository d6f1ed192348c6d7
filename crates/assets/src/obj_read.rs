//! Reading Wavefront OBJ text: vertex positions and polygon faces with their group (`g`).
//!
//! Enough of OBJ for MakeHuman's `3dobjs/base.obj` (DATA.md, "Files"): `v`, `f` with
//! `v`, `v/vt`, `v/vt/vn` or `v//vn` corners (1-based, negative = relative), `g`. Texture
//! coordinates, normals, `s`, `o`, `usemtl` and `mtllib` are skipped. A group named twice
//! (the base mesh names `helper-tights` twice) is one group.

use glam::DVec3;

use crate::AssetError;

/// One polygon: its vertex indices (0-based) in file order, and its group.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjFace {
    pub vertices: Vec<u32>,
    /// Index into [`ObjMesh::groups`].
    pub group: usize,
}

#[derive(Clone, Debug, Default)]
pub struct ObjMesh {
    pub positions: Vec<DVec3>,
    pub faces: Vec<ObjFace>,
    /// Group names in order of first appearance; faces before any `g` are in `default`.
    pub groups: Vec<String>,
}

impl ObjMesh {
    pub fn group_index(&self, name: &str) -> Option<usize> {
        self.groups.iter().position(|g| g == name)
    }

    /// The faces of a group, in file order.
    pub fn group_faces<'a>(&'a self, name: &str) -> impl Iterator<Item = &'a ObjFace> + 'a {
        let group = self.group_index(name);
        self.faces.iter().filter(move |f| Some(f.group) == group)
    }

    /// The sorted, distinct vertex indices used by a group's faces.
    pub fn group_vertices(&self, name: &str) -> Vec<u32> {
        let mut vertices: Vec<u32> = self.group_faces(name).flat_map(|f| f.vertices.iter().copied()).collect();
        vertices.sort_unstable();
        vertices.dedup();
        vertices
    }
}

/// Parses OBJ text; `source_name` is used in error messages.
pub fn parse_obj(text: &str, source_name: &str) -> Result<ObjMesh, AssetError> {
    let mut mesh = ObjMesh::default();
    let mut current_group: Option<usize> = None;
    for (line_index, line) in text.lines().enumerate() {
        let error = |message: String| AssetError::Parse { source_name: source_name.to_owned(), line: line_index + 1, message };
        let line = line.split('#').next().unwrap_or("").trim();
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let mut xyz = [0.0f64; 3];
                for coordinate in &mut xyz {
                    let word = words.next().ok_or_else(|| error("a vertex needs three coordinates".into()))?;
                    *coordinate = word.parse().map_err(|_| error(format!("'{word}' is not a number")))?;
                }
                mesh.positions.push(DVec3::from_array(xyz));
            }
            Some("f") => {
                let mut vertices = Vec::new();
                for corner in words {
                    let index_word = corner.split('/').next().unwrap_or("");
                    let index: i64 = index_word.parse().map_err(|_| error(format!("'{corner}' is not a face corner")))?;
                    let count = mesh.positions.len() as i64;
                    let zero_based = if index > 0 { index - 1 } else { count + index };
                    if index == 0 || zero_based < 0 || zero_based >= count {
                        return Err(error(format!("vertex {index} does not exist ({count} vertices so far)")));
                    }
                    vertices.push(zero_based as u32);
                }
                if vertices.len() < 3 {
                    return Err(error("a face needs at least three corners".into()));
                }
                let group = match current_group {
                    Some(g) => g,
                    None => {
                        mesh.groups.push("default".into());
                        current_group = Some(mesh.groups.len() - 1);
                        mesh.groups.len() - 1
                    }
                };
                mesh.faces.push(ObjFace { vertices, group });
            }
            Some("g") => {
                let name = words.collect::<Vec<_>>().join(" ");
                let name = if name.is_empty() { "default".to_owned() } else { name };
                current_group = Some(match mesh.group_index(&name) {
                    Some(g) => g,
                    None => {
                        mesh.groups.push(name);
                        mesh.groups.len() - 1
                    }
                });
            }
            _ => {}
        }
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TWO_GROUPS: &str = "# comment\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nvt 0 0\n\
        g body\ns off\nf 1/1 2/1 3/1 4/1\ng cap\nf 1//1 5//1 2//1\ng body\nf -1 -2 -3\n";

    #[test]
    fn reads_positions_faces_and_groups() {
        let mesh = parse_obj(TWO_GROUPS, "test.obj").unwrap();
        assert_eq!(mesh.positions.len(), 5);
        assert_eq!(mesh.positions[2], DVec3::new(1.0, 1.0, 0.0));
        assert_eq!(mesh.groups, vec!["body", "cap"]);
        assert_eq!(mesh.faces[0], ObjFace { vertices: vec![0, 1, 2, 3], group: 0 });
        assert_eq!(mesh.faces[1], ObjFace { vertices: vec![0, 4, 1], group: 1 });
        // Negative indices count back from the last vertex; the repeated `g body` reuses group 0.
        assert_eq!(mesh.faces[2], ObjFace { vertices: vec![4, 3, 2], group: 0 });
        assert_eq!(mesh.group_vertices("body"), vec![0, 1, 2, 3, 4]);
        assert_eq!(mesh.group_faces("cap").count(), 1);
    }

    #[test]
    fn rejects_bad_corners_with_the_line_number() {
        let err = parse_obj("v 0 0 0\nv 1 0 0\nf 1 2 7\n", "bad.obj").unwrap_err();
        assert!(matches!(err, AssetError::Parse { line: 3, .. }), "{err}");
        assert!(parse_obj("v 0 zero 0\n", "bad.obj").is_err());
        assert!(parse_obj("v 0 0 0\nv 1 0 0\nf 1 2\n", "bad.obj").is_err());
    }
}
