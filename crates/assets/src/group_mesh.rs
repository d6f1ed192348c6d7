//! One OBJ group as a triangle mesh of its own: only the vertices its faces use, re-indexed
//! in ascending original order, polygons split into a fan from their first corner (a quad
//! `a b c d` into `a b c` and `a c d`). The split is the same for every character, so all
//! characters keep one triangle topology (dense correspondence, DATA.md "Files").

use crate::obj_read::ObjMesh;
use crate::AssetError;

#[derive(Clone, Debug, PartialEq)]
pub struct GroupMesh {
    /// Source vertex of each local vertex, ascending.
    pub vertices: Vec<u32>,
    /// Local indices.
    pub triangles: Vec<[u32; 3]>,
    /// How many polygons the group had.
    pub polygons: usize,
}

impl GroupMesh {
    /// This mesh's positions taken from a full (base or morphed) vertex array.
    pub fn positions_from<T: Copy>(&self, all: &[T]) -> Vec<T> {
        self.vertices.iter().map(|&v| all[v as usize]).collect()
    }
}

/// Extracts group `name`; `reverse` flips every triangle's winding.
pub fn extract_group(obj: &ObjMesh, name: &str, reverse: bool) -> Result<GroupMesh, AssetError> {
    let vertices = obj.group_vertices(name);
    if vertices.is_empty() {
        return Err(AssetError::DataMismatch(format!("the base mesh has no group '{name}'")));
    }
    let mut local = vec![u32::MAX; obj.positions.len()];
    for (k, &v) in vertices.iter().enumerate() {
        local[v as usize] = k as u32;
    }
    let mut triangles = Vec::new();
    let mut polygons = 0;
    for face in obj.group_faces(name) {
        polygons += 1;
        let corners: Vec<u32> = face.vertices.iter().map(|&v| local[v as usize]).collect();
        for k in 1..corners.len() - 1 {
            let t = [corners[0], corners[k], corners[k + 1]];
            triangles.push(if reverse { [t[0], t[2], t[1]] } else { t });
        }
    }
    Ok(GroupMesh { vertices, triangles, polygons })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::obj_read::parse_obj;

    #[test]
    fn keeps_only_the_group_and_splits_quads() {
        let obj = parse_obj("v 0 0 0\nv 9 9 9\nv 1 0 0\nv 1 1 0\nv 0 1 0\ng other\nf 2 3 4\ng body\nf 1 3 4 5\n", "t").unwrap();
        let body = extract_group(&obj, "body", false).unwrap();
        assert_eq!(body.vertices, vec![0, 2, 3, 4]);
        assert_eq!(body.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(body.polygons, 1);
        assert_eq!(extract_group(&obj, "body", true).unwrap().triangles, vec![[0, 2, 1], [0, 3, 2]]);
        assert!(extract_group(&obj, "missing", false).is_err());
    }
}
