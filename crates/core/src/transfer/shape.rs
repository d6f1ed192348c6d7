//! As-2D-as-possible shape term (paper §5.1, Eq. 1), in edge form, and its local step.
//!
//! E_shape = Σ_t ‖P̃_t P_t⁻¹ − T_t‖²_F over the loose triangles. The virtual vertex p₄ enters
//! only its own triangle's term, so at the optimum it cancels the normal column and the
//! energy equals the edge form Σ_t ‖G_t − T_t Π_t‖²_F over the real vertices (ALGORITHM.md):
//!   G_t = Σ_j p̃_j g_jᵀ,  g_j = ∇φ_j the gradient of vertex j's hat function on the source
//!   triangle (so G_t is the deformation gradient restricted to the source plane, G_t n_t = 0),
//!   Π_t = I − n_t n_tᵀ.
//! The printed energy is unweighted by area; it is dimensionless and decouples per
//! coordinate: its matrix is K ⊗ I₃ with K_ij = Σ_t g_i·g_j.
//!
//! Area weights (beyond the paper, default; `TransferOptions::shape_area_weights`):
//! E_shape = Σ_t w_t ‖G_t − T_t Π_t‖²_F with w_t = A_t / mean A, the discretisation of the
//! continuous ∫ ‖∇p̃ − T‖² dA, on the same scale as the unweighted sum. It is carried by the
//! gradients (g_j → √w_t g_j): G_t scales by √w_t, the local step is positively homogeneous
//! (so T_t scales alike) and the energy by w_t
//! (docs/decisions/0008-area-weighted-shape-term.md).
//!
//! Local step (T update): T_t Π_t = Π_t G_t Π_t restricted to the source plane, i.e. the 2×2
//! block A = Bᵀ G B in an orthonormal basis B = (u, v) of the plane; out-of-plane rotation is
//! dropped, in-plane rotation, stretch and shear kept. A reflection (det A < 0) would make a
//! flipped triangle free, so A is projected to the nearest map with det ≥ 0: writing
//! A = C + D (conformal part C of norm-scale Q, anticonformal part D of scale R), the nearest
//! such map when R > Q is ((Q+R)/2)(C/Q + D/R). Both choices minimise E over the admissible
//! T for fixed positions, so the local step never raises the energy.
//!
//! Stretch floor (beyond the paper, default; `TransferOptions::shape_min_stretch` κ = 0.5):
//! the admissible T_t also may not compress the fabric below κ·s in any direction, s the
//! proportional scaling's overall linear scale (`grading_scale`: √ of its area over the
//! source's); A is moved to the nearest map whose singular values are both ≥ κ·s
//! (`nearest_with_min_singular_value`), again the exact minimiser over the admissible set, so
//! the local step still never raises the energy. Why: the printed term leaves in-plane
//! stretch free, so a triangle may shrink to a sliver at no cost, and a sliver flips its
//! normal cheaply (docs/decisions/0009-stretch-floor-in-the-shape-term.md).
//!
//! Notation: `gradients[t] = [g₁, g₂, g₃]`; `basis[t] = (u, v)`; `normal[t] = n_t`;
//! `targets[t] = T_t Π_t` (3×3).

use glam::{DMat2, DMat3, DVec2, DVec3};

/// Per-triangle constants of the source garment.
#[derive(Clone, Debug)]
pub struct ShapeTerm {
    pub gradients: Vec<[DVec3; 3]>,
    pub basis: Vec<[DVec3; 2]>,
    pub normal: Vec<DVec3>,
    /// Triangles that are degenerate on the source (zero area): left out of the energy.
    pub degenerate: Vec<bool>,
    /// Each triangle's gradient scale √w_t (1 without area weights).
    pub weight_sqrt: Vec<f64>,
    /// The smallest singular value an admissible T_t may have: a stretch ratio against the
    /// source, before the area weights (0: none; see [`ShapeTerm::set_min_stretch`]).
    pub min_stretch: f64,
}

/// The outer product a bᵀ.
#[inline]
pub fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

impl ShapeTerm {
    /// The unweighted term of the printed E_shape, without a stretch floor.
    pub fn new(source: &[DVec3], triangles: &[[u32; 3]]) -> ShapeTerm {
        let mut gradients = Vec::with_capacity(triangles.len());
        let mut basis = Vec::with_capacity(triangles.len());
        let mut normal = Vec::with_capacity(triangles.len());
        let mut degenerate = Vec::with_capacity(triangles.len());
        for t in triangles {
            let [p1, p2, p3] = t.map(|i| source[i as usize]);
            let e1 = p2 - p1;
            let e2 = p3 - p1;
            let cross = e1.cross(e2);
            let area2 = cross.length();
            let scale = e1.length_squared().max(e2.length_squared());
            if area2 <= 1e-12 * scale || scale == 0.0 {
                gradients.push([DVec3::ZERO; 3]);
                basis.push([DVec3::X, DVec3::Y]);
                normal.push(DVec3::Z);
                degenerate.push(true);
                continue;
            }
            let n = cross / area2;
            // E⁺ = (EᵀE)⁻¹ Eᵀ, E = [e1 e2]: rows a1, a2 are ∇φ₂, ∇φ₃.
            let g11 = e1.dot(e1);
            let g12 = e1.dot(e2);
            let g22 = e2.dot(e2);
            let det = g11 * g22 - g12 * g12;
            let a1 = (g22 * e1 - g12 * e2) / det;
            let a2 = (g11 * e2 - g12 * e1) / det;
            gradients.push([-a1 - a2, a1, a2]);
            let u = e1 / e1.length();
            basis.push([u, n.cross(u)]);
            normal.push(n);
            degenerate.push(false);
        }
        let weight_sqrt = vec![1.0; triangles.len()];
        ShapeTerm { gradients, basis, normal, degenerate, weight_sqrt, min_stretch: 0.0 }
    }

    /// The shape term of a layer with its options: area weights, and the stretch floor
    /// against the proportional scaling `p_hat`'s overall scale.
    pub fn for_layer(source: &[DVec3], triangles: &[[u32; 3]], p_hat: &[DVec3], area_weights: bool, min_stretch: f64) -> ShapeTerm {
        let mut shape = ShapeTerm::new(source, triangles);
        if area_weights {
            shape.weight_by_area(source, triangles);
        }
        if min_stretch > 0.0 {
            shape.set_min_stretch(min_stretch * grading_scale(source, p_hat, triangles));
        }
        shape
    }

    /// Weights every triangle's term by its source area over the mean area (see the module
    /// header): scales its gradients by √(A_t / mean A).
    pub fn weight_by_area(&mut self, source: &[DVec3], triangles: &[[u32; 3]]) {
        let (_, areas) = crate::mesh::triangle_normals_and_areas(source, triangles);
        let mean = areas.iter().sum::<f64>() / areas.len().max(1) as f64;
        if !(mean > 0.0) {
            return;
        }
        for ((g, s), a) in self.gradients.iter_mut().zip(&mut self.weight_sqrt).zip(&areas) {
            *s = (a / mean).sqrt();
            g.iter_mut().for_each(|gj| *gj *= *s);
        }
    }

    /// Beyond the paper: the admissible T_t may not compress the fabric below `min` in any
    /// direction (its singular values ≥ `min`, a stretch ratio against the source). See the
    /// module header.
    pub fn set_min_stretch(&mut self, min: f64) {
        self.min_stretch = if min > 0.0 { min } else { 0.0 };
    }

    /// G_t for the current positions.
    #[inline]
    pub fn gradient(&self, t: usize, tri: [u32; 3], x: &[DVec3]) -> DMat3 {
        let g = &self.gradients[t];
        outer(x[tri[0] as usize], g[0]) + outer(x[tri[1] as usize], g[1]) + outer(x[tri[2] as usize], g[2])
    }

    /// Local step: the best admissible T_t Π_t for the current positions.
    pub fn local_step(&self, t: usize, tri: [u32; 3], x: &[DVec3]) -> DMat3 {
        if self.degenerate[t] {
            return DMat3::ZERO;
        }
        let g = self.gradient(t, tri, x);
        let [u, v] = self.basis[t];
        let (gu, gv) = (g * u, g * v);
        // Column-major 2×2: A = [[u·Gu, u·Gv], [v·Gu, v·Gv]].
        let a = DMat2::from_cols(DVec2::new(u.dot(gu), v.dot(gu)), DVec2::new(u.dot(gv), v.dot(gv)));
        let a = nearest_orientation_preserving(a);
        let a = if self.min_stretch > 0.0 { nearest_with_min_singular_value(a, self.min_stretch * self.weight_sqrt[t]) } else { a };
        // B A Bᵀ = Σ_ab A_ab e_a e_bᵀ.
        outer(u, u) * a.x_axis.x + outer(v, u) * a.x_axis.y + outer(u, v) * a.y_axis.x + outer(v, v) * a.y_axis.y
    }

    /// ‖G_t − M_t‖²_F.
    pub fn triangle_energy(&self, t: usize, tri: [u32; 3], x: &[DVec3], target: &DMat3) -> f64 {
        if self.degenerate[t] {
            return 0.0;
        }
        let d = self.gradient(t, tri, x) - *target;
        d.x_axis.length_squared() + d.y_axis.length_squared() + d.z_axis.length_squared()
    }
}

/// Nearest 2×2 matrix with a non-negative determinant (Frobenius norm).
pub fn nearest_orientation_preserving(a: DMat2) -> DMat2 {
    if a.determinant() >= 0.0 {
        return a;
    }
    // a = [[p, q], [r, s]] (rows); conformal part [[e, −h], [h, e]], anticonformal [[f, g], [g, −f]].
    let (p, r) = (a.x_axis.x, a.x_axis.y);
    let (q, s) = (a.y_axis.x, a.y_axis.y);
    let e = 0.5 * (p + s);
    let f = 0.5 * (p - s);
    let g = 0.5 * (q + r);
    let h = 0.5 * (r - q);
    let cq = (e * e + h * h).sqrt();
    let cr = (f * f + g * g).sqrt();
    let m = 0.5 * (cq + cr);
    let (ce, ch) = if cq > 1e-300 { (e / cq, h / cq) } else { (1.0, 0.0) };
    let (df, dg) = (f / cr, g / cr); // cr > cq ≥ 0 here
    // m·(C/Q + D/R), rows [[ce + df, −ch + dg], [ch + dg, ce − df]].
    DMat2::from_cols(DVec2::new(m * (ce + df), m * (ch + dg)), DVec2::new(m * (-ch + dg), m * (ce - df)))
}

/// The overall linear scale of `graded` against `source` (same triangles): √(Σ area / Σ
/// source area); 1 when the source has no area.
pub fn grading_scale(source: &[DVec3], graded: &[DVec3], triangles: &[[u32; 3]]) -> f64 {
    let area = |p: &[DVec3]| crate::mesh::triangle_normals_and_areas(p, triangles).1.iter().sum::<f64>();
    let (s, g) = (area(source), area(graded));
    if s > 0.0 && g.is_finite() { (g / s).sqrt() } else { 1.0 }
}

/// Nearest 2×2 matrix to `a` (det a ≥ 0) whose singular values are both at least `min`
/// (Frobenius norm): with a = C + D (conformal part of scale Q, anticonformal of scale
/// R ≤ Q), the singular values are Q + R and Q − R along fixed directions, so both are
/// raised to `min` and C/Q, D/R kept. The zero matrix becomes `min` times the identity.
pub fn nearest_with_min_singular_value(a: DMat2, min: f64) -> DMat2 {
    let (p, r) = (a.x_axis.x, a.x_axis.y);
    let (q, s) = (a.y_axis.x, a.y_axis.y);
    let (e, f, g, h) = (0.5 * (p + s), 0.5 * (p - s), 0.5 * (q + r), 0.5 * (r - q));
    let cq = (e * e + h * h).sqrt();
    let cr = (f * f + g * g).sqrt();
    let (s1, s2) = (cq + cr, (cq - cr).max(0.0));
    if s2 >= min {
        return a;
    }
    let (t1, t2) = (s1.max(min), min);
    let (nq, nr) = (0.5 * (t1 + t2), 0.5 * (t1 - t2));
    let (ce, ch) = if cq > 1e-300 { (e / cq, h / cq) } else { (1.0, 0.0) };
    let (df, dg) = if cr > 1e-300 { (f / cr, g / cr) } else { (1.0, 0.0) };
    // nq·C/Q + nr·D/R, rows [[nq ce + nr df, −nq ch + nr dg], [nq ch + nr dg, nq ce − nr df]].
    DMat2::from_cols(
        DVec2::new(nq * ce + nr * df, nq * ch + nr * dg),
        DVec2::new(-nq * ch + nr * dg, nq * ce - nr * df),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gradient_of_the_source_is_the_plane_projector() {
        let src = vec![DVec3::new(0., 0., 0.), DVec3::new(2., 0.3, 0.1), DVec3::new(0.4, 1.5, -0.2)];
        let s = ShapeTerm::new(&src, &[[0, 1, 2]]);
        let g = s.gradient(0, [0, 1, 2], &src);
        let n = s.normal[0];
        let pi = DMat3::IDENTITY - outer(n, n);
        assert!((g - pi).abs_diff_eq(DMat3::ZERO, 1e-12));
        let t = s.local_step(0, [0, 1, 2], &src);
        assert!(s.triangle_energy(0, [0, 1, 2], &src, &t) < 1e-20);
        // A rotated copy out of plane costs energy after the local step.
        let rot = DMat3::from_rotation_x(0.3);
        let moved: Vec<DVec3> = src.iter().map(|&p| rot * p).collect();
        let t = s.local_step(0, [0, 1, 2], &moved);
        assert!(s.triangle_energy(0, [0, 1, 2], &moved, &t) > 1e-3);
    }

    #[test]
    fn reflection_is_projected_to_nonnegative_determinant() {
        let a = DMat2::from_cols(DVec2::new(1.0, 0.0), DVec2::new(0.0, -0.5));
        let b = nearest_orientation_preserving(a);
        assert!(b.determinant() >= -1e-12);
        // The nearest such map to diag(1, −½) is diag(1, 0).
        assert!((b.x_axis.x - 1.0).abs() < 1e-12 && b.y_axis.y.abs() < 1e-12);
        assert!(b.x_axis.y.abs() < 1e-12 && b.y_axis.x.abs() < 1e-12);
    }

    #[test]
    fn area_weights_scale_each_triangles_energy_by_its_area_ratio() {
        // Two triangles of areas 1 and 4 (mean 2.5), both tilted out of their plane: after the
        // local step the weighted energies are the unweighted ones times 0.4 and 1.6.
        let src = vec![
            DVec3::new(0., 0., 0.),
            DVec3::new(1., 0., 0.),
            DVec3::new(0., 2., 0.),
            DVec3::new(3., 0., 0.),
            DVec3::new(5., 0., 0.),
            DVec3::new(3., 4., 0.),
        ];
        let tris = [[0, 1, 2], [3, 4, 5]];
        let moved: Vec<DVec3> = src.iter().map(|&p| DMat3::from_rotation_x(0.4) * DMat3::from_rotation_y(0.2) * p * 1.1).collect();
        let plain = ShapeTerm::new(&src, &tris);
        let mut weighted = plain.clone();
        weighted.weight_by_area(&src, &tris);
        for (t, w) in [(0, 0.4), (1, 1.6)] {
            let e = |s: &ShapeTerm| s.triangle_energy(t, tris[t], &moved, &s.local_step(t, tris[t], &moved));
            assert!(e(&plain) > 1e-3, "the tilt must cost energy");
            assert!((e(&weighted) - w * e(&plain)).abs() < 1e-12 * e(&plain), "triangle {t}: {} against {w} × {}", e(&weighted), e(&plain));
            // The source itself still costs nothing.
            assert!(weighted.triangle_energy(t, tris[t], &src, &weighted.local_step(t, tris[t], &src)) < 1e-20);
        }
    }

    #[test]
    fn the_stretch_floor_is_the_nearest_map_with_large_enough_singular_values() {
        let svd = |m: DMat2| {
            let (a, b, c, d) = (m.x_axis.x, m.y_axis.x, m.x_axis.y, m.y_axis.y);
            let s = a * a + b * b + c * c + d * d;
            let det = m.determinant();
            let root = (s * s - 4.0 * det * det).max(0.0).sqrt();
            (((s + root) / 2.0).sqrt(), ((s - root) / 2.0).max(0.0).sqrt())
        };
        let rotation = |angle: f64| DMat2::from_angle(angle);
        let mut rng = crate::test_support::lcg(7);
        for _ in 0..200 {
            let (s1, s2) = (0.05 + 2.0 * rng(), 0.05 + 2.0 * rng());
            let a = rotation(6.0 * rng()) * DMat2::from_diagonal(DVec2::new(s1, s2)) * rotation(6.0 * rng());
            let min = 0.1 + rng();
            let b = nearest_with_min_singular_value(a, min);
            let (b1, b2) = svd(b);
            assert!(b.determinant() >= 0.0 && b2 >= min - 1e-6, "singular values {b1} {b2} below {min}");
            // (The test's closed-form singular values lose digits when the two are close.)
            assert!((b1 - s1.max(s2).max(min)).abs() < 1e-6 && (b2 - s1.min(s2).max(min)).abs() < 1e-6);
            // Nearest: no admissible map found by perturbation is closer.
            let d = (b - a).to_cols_array().iter().map(|x| x * x).sum::<f64>();
            for _ in 0..20 {
                let c = b + DMat2::from_cols_array(&[rng() - 0.5, rng() - 0.5, rng() - 0.5, rng() - 0.5]) * 0.1;
                let (_, c2) = svd(c);
                if c.determinant() > 0.0 && c2 >= min + 1e-6 {
                    assert!((c - a).to_cols_array().iter().map(|x| x * x).sum::<f64>() >= d - 1e-12);
                }
            }
            if s1.min(s2) >= min {
                assert!((b - a).abs_diff_eq(DMat2::ZERO, 1e-12));
            }
        }
        assert!((nearest_with_min_singular_value(DMat2::ZERO, 0.5) - DMat2::from_diagonal(DVec2::splat(0.5))).abs_diff_eq(DMat2::ZERO, 1e-12));
    }
}
