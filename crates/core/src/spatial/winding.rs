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
//! The solid angle's arctangent is [`atan2`] here, a polynomial within 1e-15 rad of the
//! library's: the library's saves and restores the rounding mode natively and is software
//! in wasm, and with it the near triangles' arctangents are about a fifth of the winding
//! numbers' time.
//!
//! Notation: `q` query point; Ω solid angle; N = `area_vector`; c = `center`.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use glam::DVec3;

use super::Bvh;

/// tan(π/8): above it the argument is reduced by π/4.
const TAN_PI_8: f64 = 0.414_213_562_373_095_03;
/// atan(u) / u as a polynomial in u², |u| ≤ tan(π/8) (least squares on Chebyshev nodes; the
/// error of u·p(u²) is below 1e-15 there).
const ATAN_POLY: [f64; 10] = [
    0.9999999999999973,
    -0.3333333333322513,
    0.1999999997903184,
    -0.14285712700176592,
    0.11111050023480999,
    -0.09089549947999624,
    0.07673736354442279,
    -0.06507160590295216,
    0.05028484925136283,
    -0.025365528484262538,
];

/// atan2(y, x) within about 1e-15 rad of `f64::atan2` for finite arguments, with its signs and
/// zeros: the ratio of the smaller to the larger magnitude, reduced by π/4 above tan(π/8),
/// then the polynomial, then the octant. Infinite or NaN arguments go to `f64::atan2`.
pub fn atan2(y: f64, x: f64) -> f64 {
    let (ax, ay) = (x.abs(), y.abs());
    let swap = ay > ax;
    let (num, den) = if swap { (ax, ay) } else { (ay, ax) };
    if den == 0.0 {
        return if x.is_sign_negative() { PI.copysign(y) } else { 0.0_f64.copysign(y) };
    }
    let t = num / den;
    if !t.is_finite() || !den.is_finite() {
        return y.atan2(x);
    }
    let (base, u) = if t > TAN_PI_8 { (FRAC_PI_4, (t - 1.0) / (t + 1.0)) } else { (0.0, t) };
    let s = u * u;
    let p = ATAN_POLY.iter().rev().fold(0.0, |acc, &c| acc * s + c);
    let mut a = base + u * p;
    if swap {
        a = FRAC_PI_2 - a;
    }
    if x < 0.0 {
        a = PI - a;
    }
    a.copysign(y)
}

/// Signed solid angle of triangle (a, b, c) seen from q.
pub fn triangle_solid_angle(q: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let (a, b, c) = (a - q, b - q, c - q);
    let (la, lb, lc) = (a.length(), b.length(), c.length());
    let det = a.dot(b.cross(c));
    let div = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    2.0 * atan2(det, div)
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

    /// Random arguments of every sign and of magnitudes from 1e-8 to 1e8, the axes and the
    /// signed zeros: within 4e-15 rad of the library's atan2, and the same at the zeros.
    #[test]
    fn the_polynomial_arctangent_agrees_with_the_library() {
        let mut rng = lcg(5);
        let mut worst: f64 = 0.0;
        for _ in 0..200_000 {
            let magnitude = |r: f64| 10f64.powf(16.0 * r - 8.0);
            let y = (rng() - 0.5).signum() * magnitude(rng()) * rng();
            let x = (rng() - 0.5).signum() * magnitude(rng()) * rng();
            worst = worst.max((atan2(y, x) - y.atan2(x)).abs());
        }
        assert!(worst < 4e-15, "largest difference {worst:e}");
        for (y, x) in [(0.0, 1.0), (-0.0, 1.0), (0.0, -1.0), (-0.0, -1.0), (0.0, 0.0), (-0.0, 0.0), (0.0, -0.0), (-0.0, -0.0), (1.0, 0.0), (-1.0, 0.0), (1.0, 1.0), (-2.0, -2.0)] {
            let (a, b) = (atan2(y, x), f64::atan2(y, x));
            assert!((a - b).abs() < 4e-16 && a.is_sign_negative() == b.is_sign_negative(), "atan2({y}, {x}) = {a}, library {b}");
        }
        assert!(atan2(f64::NAN, 1.0).is_nan());
        assert_eq!(atan2(1.0, f64::INFINITY), 0.0);
    }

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
