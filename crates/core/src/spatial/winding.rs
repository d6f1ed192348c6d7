//! Generalized winding number (Jacobson, Kavan, Sorkine-Hornung 2013), evaluated
//! hierarchically with the first-order far-field expansion of Barill et al. 2018.
//!
//! w(q) = Σ_t Ω_t(q) / 4π, Ω_t the signed solid angle of triangle t seen from q (Van
//! Oosterom & Strackee 1983). It is 1 inside and 0 outside a closed outward-wound surface
//! and degrades gracefully (smoothly, by the solid angle of the defect) with a few flipped
//! or self-intersecting triangles, where ray parity would flip a whole region. A BVH node,
//! inner or leaf, farther than `accuracy × radius` from q contributes its dipole term
//! (c − q) · N / (4π |c − q|³), with N the node's summed area vector; only the leaves nearer
//! than that sum their triangles' solid angles.
//!
//! Notation: `q` query point; Ω solid angle; N = `area_vector`; c = `center`.

use glam::DVec3;

use super::Bvh;

/// Signed solid angle of triangle (a, b, c) seen from q.
pub fn triangle_solid_angle(q: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let (a, b, c) = (a - q, b - q, c - q);
    let (la, lb, lc) = (a.length(), b.length(), c.length());
    let det = a.dot(b.cross(c));
    let div = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    2.0 * det.atan2(div)
}

impl Bvh {
    /// Generalized winding number at q, exact sum (O(n)).
    pub fn winding_number_exact(&self, q: DVec3) -> f64 {
        let total: f64 = self
            .order
            .iter()
            .map(|&t| {
                let [a, b, c] = self.corners(t as usize);
                triangle_solid_angle(q, a, b, c)
            })
            .sum();
        total / (4.0 * std::f64::consts::PI)
    }

    /// Generalized winding number at q, hierarchical: nodes farther than `accuracy` times
    /// their radius use the dipole expansion (2.0 is within ~1e-3 of exact on closed meshes).
    pub fn winding_number(&self, q: DVec3, accuracy: f64) -> f64 {
        if self.is_empty() {
            return 0.0;
        }
        let mut total = 0.0;
        let mut stack: Vec<u32> = Vec::with_capacity(64);
        stack.push(0);
        while let Some(ni) = stack.pop() {
            let node = &self.nodes[ni as usize];
            let r = node.center - q;
            let dist = r.length();
            if dist > accuracy * node.radius {
                total += r.dot(node.area_vector) / (dist * dist * dist);
                continue;
            }
            if node.count > 0 {
                let first = node.first_or_left as usize;
                for &t in &self.order[first..first + node.count as usize] {
                    let [a, b, c] = self.corners(t as usize);
                    total += triangle_solid_angle(q, a, b, c);
                }
            } else {
                stack.push(node.first_or_left);
                stack.push(node.first_or_left + 1);
            }
        }
        total / (4.0 * std::f64::consts::PI)
    }

    /// Whether q is inside (winding number above ½).
    pub fn contains(&self, q: DVec3) -> bool {
        self.winding_number(q, 2.0) > 0.5
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{lcg, uv_sphere};

    #[test]
    fn winding_number_inside_outside_on_a_sphere_with_a_flipped_triangle() {
        let (positions, mut triangles) = uv_sphere(1.0, 24, 16);
        triangles[40].swap(1, 2); // one flipped triangle
        let bvh = Bvh::new(positions, triangles);
        let mut rng = lcg(3);
        for _ in 0..200 {
            let dir = DVec3::new(rng() - 0.5, rng() - 0.5, rng() - 0.5).normalize_or(DVec3::X);
            let inside = dir * (0.1 + 0.8 * rng());
            let outside = dir * (1.1 + 2.0 * rng());
            let (wi, wo) = (bvh.winding_number(inside, 2.0), bvh.winding_number(outside, 2.0));
            assert!(wi > 0.5 && wi < 1.5, "inside {wi}");
            assert!(wo.abs() < 0.5, "outside {wo}");
            assert!((wi - bvh.winding_number_exact(inside)).abs() < 0.02);
            assert!((wo - bvh.winding_number_exact(outside)).abs() < 0.02);
        }
        assert!((bvh.winding_number_exact(DVec3::ZERO) - 1.0).abs() < 0.05);
    }
}
