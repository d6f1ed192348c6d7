//! Seams between panels and their lengths on each side.
//!
//! A panel boundary edge whose welded endpoints are also the endpoints of another panel
//! boundary edge is sewn to it; edges with no partner are garment boundaries (hems,
//! necklines). Sewn edge pairs between the same two panels that chain through shared
//! welded vertices form one seam. Two sides of a seam are sewn together, so their pattern
//! lengths must agree: `mismatch` measures by how much they do not.

use std::collections::BTreeMap;

use glam::DVec2;

/// One seam: where panel `panels.0` is sewn to panel `panels.1` (possibly the same panel).
#[derive(Clone, Debug, PartialEq)]
pub struct Seam {
    pub id: usize,
    pub panels: (usize, usize),
    /// The split-vertex edges of each side, in the same order along the seam.
    pub edges: Vec<([u32; 2], [u32; 2])>,
    /// Pattern length of each side, metres.
    pub lengths: (f64, f64),
    /// |lengths.0 − lengths.1|, metres.
    pub mismatch: f64,
}

/// Boundary edges of a split mesh, each as (a, b) in triangle order.
pub fn boundary_edges(triangles: &[[u32; 3]]) -> Vec<[u32; 2]> {
    let mut count: BTreeMap<(u32, u32), (u32, [u32; 2])> = BTreeMap::new();
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let entry = count.entry((a.min(b), a.max(b))).or_insert((0, [a, b]));
            entry.0 += 1;
        }
    }
    count.into_values().filter(|(n, _)| *n == 1).map(|(_, e)| e).collect()
}

/// The seams of a split mesh, given the panel of every split vertex and the weld map.
pub fn seam_lengths(triangles: &[[u32; 3]], panel_of_vertex: &[u32], weld: &[u32], uv: &[DVec2]) -> Vec<Seam> {
    let boundary = boundary_edges(triangles);
    let mut by_welded: BTreeMap<(u32, u32), Vec<[u32; 2]>> = BTreeMap::new();
    for e in &boundary {
        let (a, b) = (weld[e[0] as usize], weld[e[1] as usize]);
        by_welded.entry((a.min(b), a.max(b))).or_default().push(*e);
    }
    // Sewn pairs, the second side oriented like the first (same welded start vertex).
    let mut pairs: Vec<([u32; 2], [u32; 2])> = Vec::new();
    for sides in by_welded.values() {
        if let [first, second] = sides[..] {
            let second = if weld[second[0] as usize] == weld[first[0] as usize] { second } else { [second[1], second[0]] };
            let (p, q) = (panel_of_vertex[first[0] as usize], panel_of_vertex[second[0] as usize]);
            pairs.push(if (p, first) <= (q, second) { (first, second) } else { (second, first) });
        }
    }
    // Chain pairs between the same two panels through shared welded vertices (union-find).
    let mut parent: Vec<usize> = (0..pairs.len()).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    let mut at_vertex: BTreeMap<(u32, u32, u32), usize> = BTreeMap::new();
    for (i, (first, second)) in pairs.iter().enumerate() {
        let key_panels = (panel_of_vertex[first[0] as usize], panel_of_vertex[second[0] as usize]);
        for v in [first[0], first[1]] {
            match at_vertex.get(&(key_panels.0, key_panels.1, weld[v as usize])) {
                Some(&j) => {
                    let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                    parent[a.max(b)] = a.min(b);
                }
                None => {
                    at_vertex.insert((key_panels.0, key_panels.1, weld[v as usize]), i);
                }
            }
        }
    }
    let mut groups: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for i in 0..pairs.len() {
        groups.entry(find(&mut parent, i)).or_default().push(i);
    }
    let length = |e: [u32; 2]| uv[e[0] as usize].distance(uv[e[1] as usize]);
    groups
        .into_values()
        .enumerate()
        .map(|(id, members)| {
            let edges: Vec<_> = members.iter().map(|&i| pairs[i]).collect();
            let lengths = edges.iter().fold((0.0, 0.0), |(a, b), (e, f)| (a + length(*e), b + length(*f)));
            let (first, second) = edges[0];
            Seam {
                id,
                panels: (panel_of_vertex[first[0] as usize] as usize, panel_of_vertex[second[0] as usize] as usize),
                edges,
                lengths,
                mismatch: (lengths.0 - lengths.1).abs(),
            }
        })
        .collect()
}
