//! Each 3D triangle in an isometric 2D frame of its own plane, and the gradient operator of
//! piecewise-linear functions on it.
//!
//! Notation: corners q₁ = 0, q₂ = (|e₁|, 0), q₃ in the triangle's plane; `gradients[j]` is
//! g_j = R₉₀(q_{j+2} − q_{j+1}) / (2A), so ∇f = Σ_j f_j g_j for corner values f_j, and the
//! Jacobian of a map with corner images u_j is J = Σ_j u_j g_jᵀ.

use glam::{DVec2, DVec3};

#[derive(Clone, Copy, Debug)]
pub(crate) struct TriangleFrame {
    pub area: f64,
    pub gradients: [DVec2; 3],
    #[cfg_attr(not(test), allow(dead_code))]
    pub local: [DVec2; 3],
}

impl TriangleFrame {
    /// The frame of a 3D triangle, or `None` when it is degenerate.
    pub fn new([p1, p2, p3]: [DVec3; 3]) -> Option<Self> {
        let e1 = p2 - p1;
        let e2 = p3 - p1;
        let normal = e1.cross(e2);
        let double_area = normal.length();
        let length = e1.length();
        if !(double_area > 1e-18) || !(length > 0.0) {
            return None;
        }
        let x = e1 / length;
        let y = (normal / double_area).cross(x);
        let local = [DVec2::ZERO, DVec2::new(length, 0.0), DVec2::new(e2.dot(x), e2.dot(y))];
        Some(Self { area: 0.5 * double_area, gradients: gradients(local)?, local })
    }

    /// The frame of a 2D rest triangle (either orientation), or `None` when it is degenerate.
    pub fn from_rest(local: [DVec2; 3]) -> Option<Self> {
        let double_area = (local[1] - local[0]).perp_dot(local[2] - local[0]);
        if !(double_area.abs() > 1e-18) {
            return None;
        }
        Some(Self { area: 0.5 * double_area.abs(), gradients: gradients(local)?, local })
    }
}

/// The Dirichlet matrix K_jk = Σ_t A_t g_j·g_k of the non-degenerate triangles as
/// (row, column, value) triplets, and its trace.
pub(crate) fn dirichlet_entries(triangles: &[[u32; 3]], frames: &[Option<TriangleFrame>]) -> (Vec<(usize, usize, f64)>, f64) {
    let mut entries = Vec::with_capacity(triangles.len() * 9);
    let mut trace = 0.0;
    for (t, frame) in triangles.iter().zip(frames) {
        let Some(frame) = frame else { continue };
        for j in 0..3 {
            for k in 0..3 {
                let value = frame.area * frame.gradients[j].dot(frame.gradients[k]);
                if j == k {
                    trace += value;
                }
                entries.push((t[j] as usize, t[k] as usize, value));
            }
        }
    }
    (entries, trace)
}

/// Gradient vectors of the three linear hat functions of a 2D triangle (see module docs).
pub(crate) fn gradients(q: [DVec2; 3]) -> Option<[DVec2; 3]> {
    let double_area = (q[1] - q[0]).perp_dot(q[2] - q[0]);
    if double_area.abs() < 1e-24 {
        return None;
    }
    let g = |j: usize| (q[(j + 2) % 3] - q[(j + 1) % 3]).perp() / double_area;
    Some([g(0), g(1), g(2)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gradients_reproduce_linear_functions() {
        let frame = TriangleFrame::new([DVec3::new(0.1, 0.2, 0.3), DVec3::new(1.0, 0.5, -0.2), DVec3::new(0.3, 1.4, 0.8)]).unwrap();
        for f in [DVec2::new(1.0, 0.0), DVec2::new(0.3, -2.0)] {
            let values = frame.local.map(|q| f.dot(q) + 0.7);
            let grad: DVec2 = (0..3).map(|j| frame.gradients[j] * values[j]).sum();
            assert!((grad - f).length() < 1e-12);
        }
        let e = [DVec3::new(0.1, 0.2, 0.3), DVec3::new(1.0, 0.5, -0.2)];
        assert!((frame.local[1].x - (e[1] - e[0]).length()).abs() < 1e-12);
    }
}
