//! Segment–mesh intersection: every crossing of segment [a, b] with the mesh, sorted by the
//! segment parameter and de-duplicated by it.
//!
//! Möller–Trumbore in f64 with edges included (barycentric tolerance), so a segment through
//! a shared edge or vertex is never missed; such a segment then hits two or more triangles at
//! the same parameter, and those hits are merged into one (segments in the symmetry plane
//! hit shared edges exactly; ALGORITHM.md).
//!
//! Notation: point = a + s (b − a), s ∈ [0, 1]; `exiting` = the segment leaves through the
//! triangle's front (dir · n > 0), the sign a closed outward-wound surface gives an exit.

use glam::DVec3;

use super::Bvh;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentHit {
    /// Segment parameter s ∈ [0, 1].
    pub s: f64,
    pub triangle: u32,
    /// Barycentrics (u, v, w) of the hit in `triangle`.
    pub barycentric: DVec3,
    /// Whether the segment leaves through the triangle's front side.
    pub exiting: bool,
}

/// Intersection of segment a + s·d (s ∈ [0, 1]) with one triangle, edges included.
pub fn segment_triangle(a: DVec3, d: DVec3, p0: DVec3, p1: DVec3, p2: DVec3) -> Option<(f64, DVec3, bool)> {
    const EDGE_EPS: f64 = 1e-10;
    let e1 = p1 - p0;
    let e2 = p2 - p0;
    let h = d.cross(e2);
    let det = e1.dot(h);
    let scale = e1.length() * e2.length() * d.length();
    if det.abs() <= 1e-14 * scale || scale == 0.0 {
        return None; // parallel or degenerate
    }
    let inv = 1.0 / det;
    let s0 = a - p0;
    let u = s0.dot(h) * inv;
    if !(-EDGE_EPS..=1.0 + EDGE_EPS).contains(&u) {
        return None;
    }
    let q = s0.cross(e1);
    let v = d.dot(q) * inv;
    if v < -EDGE_EPS || u + v > 1.0 + EDGE_EPS {
        return None;
    }
    let s = e2.dot(q) * inv;
    if !(-1e-12..=1.0 + 1e-12).contains(&s) {
        return None;
    }
    let exiting = d.dot(e1.cross(e2)) > 0.0;
    Some((s.clamp(0.0, 1.0), DVec3::new(1.0 - u - v, u, v), exiting))
}

impl Bvh {
    /// All crossings of segment [a, b], sorted by s, merging hits closer than `merge_tolerance`
    /// in s that go the same way (through one shared edge or vertex). Hits that go opposite
    /// ways at the same s (a segment grazing a fold) are both dropped: they cancel.
    pub fn segment_hits(&self, a: DVec3, b: DVec3, merge_tolerance: f64) -> Vec<SegmentHit> {
        let mut hits = Vec::new();
        self.segment_hits_into(a, b, merge_tolerance, &mut hits);
        hits
    }

    /// As [`Bvh::segment_hits`], reusing `hits` (cleared first).
    pub fn segment_hits_into(&self, a: DVec3, b: DVec3, merge_tolerance: f64, hits: &mut Vec<SegmentHit>) {
        hits.clear();
        if self.is_empty() {
            return;
        }
        let d = b - a;
        if d.length_squared() == 0.0 {
            return;
        }
        let inv_d = DVec3::ONE / d;
        let pad = 1e-9 * (1.0 + d.length());
        let mut stack: Vec<u32> = Vec::with_capacity(64);
        stack.push(0);
        while let Some(ni) = stack.pop() {
            let node = &self.nodes[ni as usize];
            if !Self::segment_meets_box(node, a, inv_d, pad) {
                continue;
            }
            if node.count > 0 {
                let first = node.first_or_left as usize;
                for &t in &self.order[first..first + node.count as usize] {
                    let [p0, p1, p2] = self.corners(t as usize);
                    if let Some((s, bc, exiting)) = segment_triangle(a, d, p0, p1, p2) {
                        hits.push(SegmentHit { s, triangle: t, barycentric: bc, exiting });
                    }
                }
            } else {
                stack.push(node.first_or_left);
                stack.push(node.first_or_left + 1);
            }
        }
        hits.sort_by(|x, y| x.s.total_cmp(&y.s).then(x.triangle.cmp(&y.triangle)));
        dedup_hits(hits, merge_tolerance);
    }
}

/// Merges runs of hits within `tol` of each other in s: the run becomes one crossing if its
/// signed count (exits − entries) is ±1 or more, and disappears if it sums to 0.
fn dedup_hits(hits: &mut Vec<SegmentHit>, tol: f64) {
    let mut out: Vec<SegmentHit> = Vec::with_capacity(hits.len());
    let mut i = 0;
    while i < hits.len() {
        let mut j = i + 1;
        while j < hits.len() && hits[j].s - hits[j - 1].s <= tol {
            j += 1;
        }
        let run = &hits[i..j];
        let net: i32 = run.iter().map(|h| if h.exiting { 1 } else { -1 }).sum();
        if run.len() == 1 {
            out.push(run[0]);
        } else if net != 0 {
            let want = net > 0;
            if let Some(h) = run.iter().find(|h| h.exiting == want) {
                out.push(*h);
            }
        }
        i = j;
    }
    *hits = out;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A flat square of two triangles sharing the diagonal (0,0,0)–(1,1,0).
    #[test]
    fn segment_through_a_shared_edge_counts_once() {
        let positions = vec![DVec3::new(0., 0., 0.), DVec3::new(1., 0., 0.), DVec3::new(1., 1., 0.), DVec3::new(0., 1., 0.)];
        let bvh = Bvh::new(positions, vec![[0, 1, 2], [0, 2, 3]]);
        let hits = bvh.segment_hits(DVec3::new(0.5, 0.5, -1.0), DVec3::new(0.5, 0.5, 1.0), 1e-9);
        assert_eq!(hits.len(), 1);
        assert!((hits[0].s - 0.5).abs() < 1e-12);
        assert!(hits[0].exiting);
        // Through the shared vertex (0,0,0), used by both triangles.
        let hits = bvh.segment_hits(DVec3::new(0.0, 0.0, 1.0), DVec3::new(0.0, 0.0, -1.0), 1e-9);
        assert_eq!(hits.len(), 1);
        assert!(!hits[0].exiting);
    }

    #[test]
    fn segment_through_a_closed_sphere_enters_and_exits() {
        let (positions, triangles) = crate::test_support::uv_sphere(1.0, 16, 12);
        let bvh = Bvh::new(positions, triangles);
        // Through the poles: exactly along a ring of shared edges/vertices.
        let hits = bvh.segment_hits(DVec3::new(0., -2., 0.), DVec3::new(0., 2., 0.), 1e-9);
        assert_eq!(hits.len(), 2, "{hits:?}");
        assert!(!hits[0].exiting && hits[1].exiting);
        let hits = bvh.segment_hits(DVec3::ZERO, DVec3::new(2., 0., 0.), 1e-9);
        assert_eq!(hits.len(), 1);
        assert!(hits[0].exiting);
    }
}
