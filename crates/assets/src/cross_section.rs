//! Horizontal cross-sections of a triangle mesh: the closed polylines where the plane
//! `y = level` cuts it, as loops of (x, z) points.
//!
//! A vertex counts as above the plane when `y ≥ level`, so every cut triangle has exactly
//! one segment between two crossed edges. Crossings are keyed by their edge, so on a closed
//! manifold every crossing joins exactly two segments and the segments chain into loops.
//! Chains that cannot close (open or non-manifold meshes) are returned open.

use std::collections::BTreeMap;

use glam::{DVec2, DVec3};

/// One loop of a cross-section, points in (x, z), in chaining order.
#[derive(Clone, Debug, PartialEq)]
pub struct SectionLoop {
    pub points: Vec<DVec2>,
    pub closed: bool,
}

impl SectionLoop {
    /// Winding number of the loop (as a closed polygon) around `p`.
    pub fn winding_number(&self, p: DVec2) -> i32 {
        let n = self.points.len();
        let mut winding = 0;
        for i in 0..n {
            let a = self.points[i];
            let b = self.points[(i + 1) % n];
            let side = (b - a).perp_dot(p - a);
            if a.y <= p.y {
                if b.y > p.y && side > 0.0 {
                    winding += 1;
                }
            } else if b.y <= p.y && side < 0.0 {
                winding -= 1;
            }
        }
        winding
    }

    pub fn min_x(&self) -> f64 {
        self.points.iter().map(|p| p.x).fold(f64::INFINITY, f64::min)
    }

    pub fn max_x(&self) -> f64 {
        self.points.iter().map(|p| p.x).fold(f64::NEG_INFINITY, f64::max)
    }
}

/// The loops where the plane `y = level` cuts the mesh, in order of their first triangle.
pub fn cross_section(positions: &[DVec3], triangles: &[[u32; 3]], level: f64) -> Vec<SectionLoop> {
    let above = |i: u32| positions[i as usize].y >= level;
    let crossing = |a: u32, b: u32| -> DVec2 {
        let (p, q) = (positions[a as usize], positions[b as usize]);
        let t = (level - p.y) / (q.y - p.y);
        let x = p + (q - p) * t;
        DVec2::new(x.x, x.z)
    };
    let edge_key = |a: u32, b: u32| if a < b { (a, b) } else { (b, a) };
    // Each segment joins two crossed edges.
    let mut segments: Vec<[(u32, u32); 2]> = Vec::new();
    let mut point_of: BTreeMap<(u32, u32), DVec2> = BTreeMap::new();
    for t in triangles {
        let crossed: Vec<(u32, u32)> =
            (0..3).map(|k| (t[k], t[(k + 1) % 3])).filter(|&(a, b)| above(a) != above(b)).map(|(a, b)| edge_key(a, b)).collect();
        if let [e0, e1] = crossed[..] {
            for e in [e0, e1] {
                point_of.entry(e).or_insert_with(|| crossing(e.0, e.1));
            }
            segments.push([e0, e1]);
        }
    }
    let mut segments_at: BTreeMap<(u32, u32), Vec<usize>> = BTreeMap::new();
    for (s, ends) in segments.iter().enumerate() {
        for e in ends {
            segments_at.entry(*e).or_default().push(s);
        }
    }
    let mut used = vec![false; segments.len()];
    let mut loops = Vec::new();
    for start in 0..segments.len() {
        if used[start] {
            continue;
        }
        used[start] = true;
        let first = segments[start][0];
        let mut chain = vec![first];
        let mut at = segments[start][1];
        let mut closed = false;
        loop {
            if at == first {
                closed = true;
                break;
            }
            chain.push(at);
            let next = segments_at[&at].iter().copied().find(|&s| !used[s]);
            let Some(next) = next else { break };
            used[next] = true;
            at = if segments[next][0] == at { segments[next][1] } else { segments[next][0] };
        }
        loops.push(SectionLoop { points: chain.iter().map(|e| point_of[e]).collect(), closed });
    }
    loops
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An axis-aligned box [0,1]×[0,1]×[0,2] as 12 outward triangles, moved by `offset`.
    fn cuboid(offset: DVec3) -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let positions = (0..8).map(|i| DVec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, 2.0 * ((i >> 2) & 1) as f64) + offset).collect();
        let quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
        (positions, quads.iter().flat_map(|&[a, b, c, d]| [[a, b, c], [a, c, d]]).collect())
    }

    #[test]
    fn a_box_cuts_into_one_closed_rectangle() {
        let (positions, triangles) = cuboid(DVec3::ZERO);
        let loops = cross_section(&positions, &triangles, 0.25);
        assert_eq!(loops.len(), 1);
        assert!(loops[0].closed);
        let perimeter: f64 = (0..loops[0].points.len()).map(|i| (loops[0].points[(i + 1) % loops[0].points.len()] - loops[0].points[i]).length()).sum();
        assert!((perimeter - 6.0).abs() < 1e-12, "{perimeter}");
        assert_eq!(loops[0].winding_number(DVec2::new(0.5, 1.0)).abs(), 1);
        assert_eq!(loops[0].winding_number(DVec2::new(1.5, 1.0)), 0);
    }

    #[test]
    fn two_boxes_give_two_loops_and_a_miss_gives_none() {
        let (mut positions, mut triangles) = cuboid(DVec3::ZERO);
        let (p2, t2) = cuboid(DVec3::new(3.0, 0.0, 0.0));
        triangles.extend(t2.iter().map(|t| t.map(|i| i + 8)));
        positions.extend(p2);
        let loops = cross_section(&positions, &triangles, 0.5);
        assert_eq!(loops.len(), 2);
        assert!(loops[1].min_x() > 2.9 && loops[1].max_x() < 4.1);
        assert!(cross_section(&positions, &triangles, 5.0).is_empty());
    }
}
