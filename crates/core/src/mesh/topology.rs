//! Mesh topology: welding coincident vertices, edges, boundary loops, seams, manifoldness,
//! per-triangle normals and areas.
//!
//! Garments arrive split at their UV seams (one vertex per pattern corner, as glTF stores
//! them). The transfer needs the *welded* surface, so [`weld`] merges vertices closer than
//! a tolerance and keeps the map back. A seam is a welded edge whose two sides carried
//! different UVs (ALGORITHM.md, "Inputs"): after welding, an edge used by two triangles
//! whose original corner vertices differ on that edge.
//!
//! Notation: `welded_from[i]` = welded index of original vertex i; `TopologyInfo::boundary`
//! = vertices on an edge used by one triangle; `seam` = vertices on a seam edge.

use glam::{DVec3, Vec2, Vec3};

use super::{FastMap, TriMesh};

/// Result of welding coincident vertices.
#[derive(Clone, Debug)]
pub struct Welded {
    /// The welded mesh (positions of the first original vertex of each cluster).
    pub mesh: TriMesh,
    /// For each original vertex, its welded index.
    pub welded_from: Vec<u32>,
    /// Welded vertices on a seam: an interior edge whose two triangles referenced different
    /// original vertices there (the UV split), or whose UVs differ by more than the tolerance.
    pub seam_vertices: Vec<u32>,
    /// Seam edges, welded indices, `a < b`.
    pub seam_edges: Vec<[u32; 2]>,
}

/// Welds vertices closer than `tolerance` (same unit as the positions). Triangles that
/// collapse (two corners welded together) are dropped. Linear time on a hash grid.
pub fn weld(mesh: &TriMesh, uv: Option<&[Vec2]>, tolerance: f32) -> Welded {
    let tol = tolerance.max(0.0);
    let cell = if tol > 0.0 { tol * 2.0 } else { 1e-12 };
    let key = |p: Vec3| -> (i64, i64, i64) {
        ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64, (p.z / cell).floor() as i64)
    };
    let mut grid: FastMap<(i64, i64, i64), Vec<u32>> = FastMap::default();
    let mut welded_from = vec![0u32; mesh.positions.len()];
    let mut positions: Vec<Vec3> = Vec::new();
    for (i, &p) in mesh.positions.iter().enumerate() {
        let (kx, ky, kz) = key(p);
        let mut found = None;
        'search: for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = grid.get(&(kx.saturating_add(dx), ky.saturating_add(dy), kz.saturating_add(dz))) {
                        for &w in list {
                            if positions[w as usize].distance(p) <= tol {
                                found = Some(w);
                                break 'search;
                            }
                        }
                    }
                }
            }
        }
        let w = match found {
            Some(w) => w,
            None => {
                let w = positions.len() as u32;
                positions.push(p);
                grid.entry((kx, ky, kz)).or_default().push(w);
                w
            }
        };
        welded_from[i] = w;
    }
    let mut triangles = Vec::with_capacity(mesh.triangles.len());
    // Original corners per welded edge side, to find the UV splits.
    let mut edge_sides: FastMap<(u32, u32), Vec<(u32, u32)>> = FastMap::default();
    for t in &mesh.triangles {
        let w = t.map(|i| welded_from[i as usize]);
        if w[0] == w[1] || w[1] == w[2] || w[0] == w[2] {
            continue;
        }
        triangles.push(w);
        for k in 0..3 {
            let (oa, ob) = (t[k], t[(k + 1) % 3]);
            let (a, b) = (w[k], w[(k + 1) % 3]);
            let (key, side) = if a < b { ((a, b), (oa, ob)) } else { ((b, a), (ob, oa)) };
            edge_sides.entry(key).or_default().push(side);
        }
    }
    let uv_close = |a: u32, b: u32| -> bool {
        match uv {
            Some(uv) => match (uv.get(a as usize), uv.get(b as usize)) {
                (Some(x), Some(y)) => x.distance(*y) <= 1e-6,
                _ => true,
            },
            None => a == b,
        }
    };
    let mut seam_edges = Vec::new();
    let mut is_seam = vec![false; positions.len()];
    for (&(a, b), sides) in &edge_sides {
        if sides.len() < 2 {
            continue;
        }
        let (oa, ob) = sides[0];
        let split = sides[1..].iter().any(|&(xa, xb)| !(uv_close(xa, oa) && uv_close(xb, ob)));
        if split {
            seam_edges.push([a, b]);
            is_seam[a as usize] = true;
            is_seam[b as usize] = true;
        }
    }
    seam_edges.sort_unstable();
    let seam_vertices = (0..positions.len() as u32).filter(|&v| is_seam[v as usize]).collect();
    Welded { mesh: TriMesh::new(positions, triangles), welded_from, seam_vertices, seam_edges }
}

/// Edge-based facts about a (welded) mesh.
#[derive(Clone, Debug)]
pub struct TopologyInfo {
    /// Unique undirected edges, `a < b`, with their triangle count.
    pub edges: Vec<([u32; 2], u32)>,
    /// Vertices on a boundary edge (used by exactly one triangle).
    pub boundary: Vec<bool>,
    /// Boundary loops as ordered vertex cycles.
    pub boundary_loops: Vec<Vec<u32>>,
    /// Edges used by more than two triangles.
    pub non_manifold_edges: usize,
    /// Triangles adjacent to each vertex.
    pub vertex_triangles: Vec<Vec<u32>>,
}

impl TopologyInfo {
    pub fn is_edge_manifold(&self) -> bool {
        self.non_manifold_edges == 0
    }
}

/// Computes edges, boundary, boundary loops and the vertex → triangle map.
pub fn topology(mesh: &TriMesh) -> TopologyInfo {
    let n = mesh.vertex_count();
    let mut count: FastMap<(u32, u32), u32> = FastMap::with_capacity_and_hasher(mesh.triangle_count() * 2, Default::default());
    // Directed boundary edges, in triangle winding order, to chain loops.
    let mut directed: FastMap<(u32, u32), u32> = FastMap::default();
    let mut vertex_triangles = vec![Vec::new(); n];
    for (ti, t) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *count.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            if let Some(v) = vertex_triangles.get_mut(t[k] as usize) {
                v.push(ti as u32);
            }
        }
        for k in 0..3 {
            directed.insert((t[k], t[(k + 1) % 3]), ti as u32);
        }
    }
    let mut edges: Vec<([u32; 2], u32)> = count.iter().map(|(&(a, b), &c)| ([a, b], c)).collect();
    edges.sort_unstable();
    let mut boundary = vec![false; n];
    let mut next: FastMap<u32, u32> = FastMap::default();
    let mut non_manifold_edges = 0;
    for &([a, b], c) in &edges {
        if c > 2 {
            non_manifold_edges += 1;
        }
        if c == 1 {
            boundary[a as usize] = true;
            boundary[b as usize] = true;
            if directed.contains_key(&(a, b)) {
                next.insert(a, b);
            } else {
                next.insert(b, a);
            }
        }
    }
    let mut boundary_loops = Vec::new();
    let mut visited: FastMap<u32, bool> = FastMap::default();
    let mut starts: Vec<u32> = next.keys().copied().collect();
    starts.sort_unstable();
    for start in starts {
        if visited.contains_key(&start) {
            continue;
        }
        let mut lp = vec![start];
        visited.insert(start, true);
        let mut cur = start;
        while let Some(&nx) = next.get(&cur) {
            if nx == start || visited.contains_key(&nx) {
                break;
            }
            visited.insert(nx, true);
            lp.push(nx);
            cur = nx;
        }
        boundary_loops.push(lp);
    }
    TopologyInfo { edges, boundary, boundary_loops, non_manifold_edges, vertex_triangles }
}

/// Every undirected edge of the triangles once (`a < b`), sorted.
pub fn unique_edges(triangles: &[[u32; 3]]) -> Vec<[u32; 2]> {
    let mut edges: Vec<[u32; 2]> = triangles.iter().flat_map(|t| [[t[0], t[1]], [t[1], t[2]], [t[2], t[0]]]).map(|[a, b]| [a.min(b), a.max(b)]).collect();
    edges.sort_unstable();
    edges.dedup();
    edges
}

/// The triangles on each undirected edge (`a < b`), in triangle order.
pub fn triangles_by_edge(triangles: &[[u32; 3]]) -> FastMap<[u32; 2], Vec<usize>> {
    let mut by_edge: FastMap<[u32; 2], Vec<usize>> = FastMap::with_capacity_and_hasher(triangles.len() * 2, Default::default());
    for (i, t) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            by_edge.entry([a.min(b), a.max(b)]).or_default().push(i);
        }
    }
    by_edge
}

/// The triangles to turn over so that every connected piece is wound one way: across each
/// edge of exactly two triangles the two traverse it in opposite directions. Each piece keeps
/// the winding of most of its triangles (ties: of its first); edges of one or of more than two
/// triangles do not join. A consistently wound mesh gives none.
pub fn triangles_wound_against_their_piece(triangles: &[[u32; 3]]) -> Vec<bool> {
    let by_edge = triangles_by_edge(triangles);
    let has = |t: &[u32; 3], a: u32, b: u32| (0..3).any(|k| t[k] == a && t[(k + 1) % 3] == b);
    let mut flip = vec![false; triangles.len()];
    let mut seen = vec![false; triangles.len()];
    let mut piece = Vec::new();
    for start in 0..triangles.len() {
        if seen[start] {
            continue;
        }
        seen[start] = true;
        piece.clear();
        piece.push(start);
        let mut next = 0;
        while next < piece.len() {
            let t = piece[next];
            next += 1;
            for k in 0..3 {
                let (a, b) = (triangles[t][k], triangles[t][(k + 1) % 3]);
                let Some(&[p, q]) = by_edge.get(&[a.min(b), a.max(b)]).map(Vec::as_slice) else { continue };
                let n = if p == t { q } else { p };
                if !seen[n] {
                    seen[n] = true;
                    // n runs a → b as t does (unturned) when it is wound against it.
                    flip[n] = has(&triangles[n], a, b) != flip[t];
                    piece.push(n);
                }
            }
        }
        if 2 * piece.iter().filter(|&&t| flip[t]).count() > piece.len() {
            piece.iter().for_each(|&t| flip[t] = !flip[t]);
        }
    }
    flip
}

/// Unit normal (right-handed winding) and area of each triangle, in f64.
pub fn triangle_normals_and_areas(positions: &[DVec3], triangles: &[[u32; 3]]) -> (Vec<DVec3>, Vec<f64>) {
    triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            let cross = (b - a).cross(c - a);
            let len = cross.length();
            (if len > 0.0 { cross / len } else { DVec3::ZERO }, 0.5 * len)
        })
        .unzip()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A strip of four triangles with the second and fourth turned over: those two are found;
    /// the strip wound one way gives none; one turned against three, the one.
    #[test]
    fn triangles_wound_against_their_piece_are_found() {
        let strip = [[0, 1, 2], [2, 1, 3], [2, 3, 4], [4, 3, 5]];
        assert_eq!(triangles_wound_against_their_piece(&strip), vec![false; 4]);
        let mixed = [[0, 1, 2], [2, 3, 1], [2, 3, 4], [4, 5, 3]];
        assert_eq!(triangles_wound_against_their_piece(&mixed), vec![false, true, false, true]);
        let one = [[0, 2, 1], [2, 1, 3], [2, 3, 4], [4, 3, 5]];
        assert_eq!(triangles_wound_against_their_piece(&one), vec![true, false, false, false]);
        // Two pieces each keep their own winding.
        let two = [[0, 1, 2], [2, 1, 3], [10, 12, 11], [12, 13, 11]];
        assert_eq!(triangles_wound_against_their_piece(&two), vec![false; 4]);
    }

    /// Two triangles of a square, split along the diagonal as a UV seam would split them.
    fn split_square() -> (TriMesh, Vec<Vec2>) {
        let p = vec![
            Vec3::new(0., 0., 0.), Vec3::new(1., 0., 0.), Vec3::new(1., 1., 0.),
            Vec3::new(0., 0., 0.), Vec3::new(1., 1., 0.), Vec3::new(0., 1., 0.),
        ];
        let uv = vec![
            Vec2::new(0., 0.), Vec2::new(1., 0.), Vec2::new(1., 1.),
            Vec2::new(5., 0.), Vec2::new(6., 1.), Vec2::new(5., 1.),
        ];
        (TriMesh::new(p, vec![[0, 1, 2], [3, 4, 5]]), uv)
    }

    #[test]
    fn weld_merges_coincident_vertices_and_finds_the_seam() {
        let (m, uv) = split_square();
        let w = weld(&m, Some(&uv), 1e-6);
        assert_eq!(w.mesh.vertex_count(), 4);
        assert_eq!(w.welded_from, vec![0, 1, 2, 0, 2, 3]);
        assert_eq!(w.seam_edges, vec![[0, 2]]);
        assert_eq!(w.seam_vertices, vec![0, 2]);
        let topo = topology(&w.mesh);
        assert!(topo.is_edge_manifold());
        assert_eq!(topo.boundary_loops.len(), 1);
        assert_eq!(topo.boundary_loops[0].len(), 4);
    }

    #[test]
    fn shared_uvs_are_not_a_seam() {
        let p = vec![Vec3::new(0., 0., 0.), Vec3::new(1., 0., 0.), Vec3::new(1., 1., 0.), Vec3::new(0., 1., 0.)];
        let m = TriMesh::new(p, vec![[0, 1, 2], [0, 2, 3]]);
        let w = weld(&m, None, 1e-6);
        assert!(w.seam_edges.is_empty());
    }

    #[test]
    fn non_manifold_edge_is_counted() {
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z, -Vec3::Y];
        let m = TriMesh::new(p, vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]]);
        assert_eq!(topology(&m).non_manifold_edges, 1);
    }
}
