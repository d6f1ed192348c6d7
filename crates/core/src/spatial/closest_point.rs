//! Closest point on a triangle mesh: exact point–triangle distance (Ericson, *Real-Time
//! Collision Detection*, §5.1.5) under a BVH branch-and-bound.
//!
//! Notation: `p` query point; the result is triangle `triangle`, barycentrics
//! `barycentric = (u, v, w)` with point = u·a + v·b + w·c, and `distance_squared`.

use glam::DVec3;

use super::Bvh;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosestPoint {
    pub triangle: u32,
    pub barycentric: DVec3,
    pub point: DVec3,
    pub distance_squared: f64,
}

/// Closest point of triangle (a, b, c) to p, as barycentrics.
pub fn closest_point_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> DVec3 {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return DVec3::new(1.0, 0.0, 0.0);
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return DVec3::new(0.0, 1.0, 0.0);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return DVec3::new(1.0 - v, v, 0.0);
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return DVec3::new(0.0, 0.0, 1.0);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return DVec3::new(1.0 - w, 0.0, w);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return DVec3::new(0.0, 1.0 - w, w);
    }
    let denom = va + vb + vc;
    if denom.abs() < 1e-300 {
        // Degenerate triangle: fall back to the nearest corner.
        let da = p.distance_squared(a);
        let db = p.distance_squared(b);
        let dc = p.distance_squared(c);
        return if da <= db && da <= dc {
            DVec3::X
        } else if db <= dc {
            DVec3::Y
        } else {
            DVec3::Z
        };
    }
    let v = vb / denom;
    let w = vc / denom;
    DVec3::new(1.0 - v - w, v, w)
}

impl Bvh {
    /// Closest point on the mesh to `p`, or `None` for an empty mesh.
    pub fn closest_point(&self, p: DVec3) -> Option<ClosestPoint> {
        self.closest_point_within(p, f64::INFINITY)
    }

    /// Closest point within `max_distance`.
    pub fn closest_point_within(&self, p: DVec3, max_distance: f64) -> Option<ClosestPoint> {
        if self.is_empty() {
            return None;
        }
        let mut best: Option<ClosestPoint> = None;
        let mut best_d2 = max_distance * max_distance;
        let mut stack: Vec<(u32, f64)> = Vec::with_capacity(64);
        stack.push((0, Self::box_distance_squared(&self.nodes[0], p)));
        while let Some((ni, d2)) = stack.pop() {
            if d2 > best_d2 {
                continue;
            }
            let node = &self.nodes[ni as usize];
            if node.count > 0 {
                let first = node.first_or_left as usize;
                for &t in &self.order[first..first + node.count as usize] {
                    let [a, b, c] = self.corners(t as usize);
                    let bc = closest_point_on_triangle(p, a, b, c);
                    let q = bc.x * a + bc.y * b + bc.z * c;
                    let dq = q.distance_squared(p);
                    if dq < best_d2 || (best.is_none() && dq <= best_d2) {
                        best_d2 = dq;
                        best = Some(ClosestPoint { triangle: t, barycentric: bc, point: q, distance_squared: dq });
                    }
                }
            } else {
                let l = node.first_or_left;
                let dl = Self::box_distance_squared(&self.nodes[l as usize], p);
                let dr = Self::box_distance_squared(&self.nodes[l as usize + 1], p);
                // Push the farther first so the nearer is visited first.
                if dl <= dr {
                    stack.push((l + 1, dr));
                    stack.push((l, dl));
                } else {
                    stack.push((l, dl));
                    stack.push((l + 1, dr));
                }
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{lcg, uv_sphere};

    #[test]
    fn bvh_closest_point_matches_brute_force() {
        let (positions, triangles) = uv_sphere(1.0, 24, 16);
        let bvh = Bvh::new(positions.clone(), triangles.clone());
        let mut rng = lcg(7);
        for _ in 0..300 {
            let p = DVec3::new(rng() * 4.0 - 2.0, rng() * 4.0 - 2.0, rng() * 4.0 - 2.0);
            let got = bvh.closest_point(p).unwrap();
            let brute = triangles
                .iter()
                .map(|t| {
                    let [a, b, c] = t.map(|i| positions[i as usize]);
                    let bc = closest_point_on_triangle(p, a, b, c);
                    (bc.x * a + bc.y * b + bc.z * c).distance_squared(p)
                })
                .fold(f64::INFINITY, f64::min);
            assert!((got.distance_squared - brute).abs() < 1e-12, "{} vs {}", got.distance_squared, brute);
        }
    }
}
