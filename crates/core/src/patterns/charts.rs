//! Panels of a garment split at its seams: the connected components of its triangles
//! (triangles sharing a vertex are in the same panel).

/// One panel: its vertices (indices into the garment's split vertices, sorted) and its
/// triangles with indices local to `vertices`.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    pub vertices: Vec<u32>,
    pub triangles: Vec<[u32; 3]>,
    /// The garment triangle each local triangle came from.
    pub source_triangles: Vec<u32>,
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        parent[x as usize] = parent[parent[x as usize] as usize];
        x = parent[x as usize];
    }
    x
}

/// One vertex per pattern point: for every split vertex, the first vertex with the same welded
/// vertex (`weld`) and the same pattern coordinates, bit for bit. A garment written without
/// indices (three vertices of its own per triangle, as some exporters write it) is one panel
/// per triangle by its vertices alone; through these vertices its panels are the ones its
/// pattern coordinates draw. An indexed garment maps every vertex to itself.
pub fn pattern_vertices(weld: &[u32], uv: &[glam::Vec2]) -> Vec<u32> {
    let mut first: crate::mesh::FastMap<(u32, u32, u32), u32> = crate::mesh::FastMap::default();
    weld.iter()
        .zip(uv)
        .enumerate()
        .map(|(v, (&w, t))| *first.entry((w, t.x.to_bits(), t.y.to_bits())).or_insert(v as u32))
        .collect()
}

/// The panels of a split mesh, ordered by their smallest vertex index (deterministic).
pub fn panels(vertex_count: usize, triangles: &[[u32; 3]]) -> Vec<Panel> {
    let mut parent: Vec<u32> = (0..vertex_count as u32).collect();
    for t in triangles {
        for k in 1..3 {
            let (a, b) = (find(&mut parent, t[0]), find(&mut parent, t[k]));
            if a != b {
                parent[a.max(b) as usize] = a.min(b);
            }
        }
    }
    let mut panel_of_root = vec![u32::MAX; vertex_count];
    let mut result: Vec<Panel> = Vec::new();
    let mut local = vec![u32::MAX; vertex_count];
    let used: Vec<bool> = {
        let mut used = vec![false; vertex_count];
        triangles.iter().flatten().for_each(|&v| used[v as usize] = true);
        used
    };
    for v in 0..vertex_count as u32 {
        if !used[v as usize] {
            continue;
        }
        let root = find(&mut parent, v) as usize;
        if panel_of_root[root] == u32::MAX {
            panel_of_root[root] = result.len() as u32;
            result.push(Panel { vertices: Vec::new(), triangles: Vec::new(), source_triangles: Vec::new() });
        }
        let panel = &mut result[panel_of_root[root] as usize];
        local[v as usize] = panel.vertices.len() as u32;
        panel.vertices.push(v);
    }
    for (index, t) in triangles.iter().enumerate() {
        let root = find(&mut parent, t[0]) as usize;
        let panel = &mut result[panel_of_root[root] as usize];
        panel.triangles.push(t.map(|v| local[v as usize]));
        panel.source_triangles.push(index as u32);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_separate_quads_are_two_panels() {
        let triangles = [[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]];
        let p = panels(8, &triangles);
        assert_eq!(p.len(), 2);
        assert_eq!(p[1].vertices, vec![4, 5, 6, 7]);
        assert_eq!(p[1].triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(p[1].source_triangles, vec![2, 3]);
    }

    /// Corners of one welded vertex with the same pattern point are one vertex; a seam (the
    /// same welded vertex at two pattern points) stays two.
    #[test]
    fn corners_at_one_pattern_point_are_one_vertex() {
        use glam::Vec2;
        let weld = [0, 1, 2, 0, 2, 3, 2, 2];
        let uv = [Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::ZERO, Vec2::ONE, Vec2::Y, Vec2::ONE, Vec2::new(5.0, 5.0)];
        assert_eq!(pattern_vertices(&weld, &uv), vec![0, 1, 2, 0, 2, 5, 2, 7]);
        // Two triangles written without indices are one panel through these vertices.
        let canonical = pattern_vertices(&weld[..6], &uv[..6]);
        let triangles: Vec<[u32; 3]> = [[0, 1, 2], [3, 4, 5]].iter().map(|t: &[u32; 3]| t.map(|v| canonical[v as usize])).collect();
        assert_eq!(panels(6, &[[0, 1, 2], [3, 4, 5]]).len(), 2);
        assert_eq!(panels(6, &triangles).len(), 1);
    }
}
