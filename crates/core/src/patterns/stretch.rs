//! L² stretch of a pattern against its 3D surface (Sander, Snyder, Gortler, Hoppe 2001).
//!
//! For the map S from the 2D pattern to the 3D surface, per triangle with Jacobian
//! singular values Γ ≥ γ: L²(T) = √((Γ² + γ²)/2). Over a panel,
//! L²(M) = √(Σ L²(T)² A₃(T) / Σ A₃(T)), and the *normalised* value multiplies it by
//! √(Σ A₂ / Σ A₃) so a uniform scale does not count; it is ≥ 1, with 1 for an isometry up
//! to scale. The paper reports the normalised value (1.0002–1.003). True scale is checked
//! separately by `area_ratio` = Σ A₂ / Σ A₃ (1 for a pattern in the garment's own size).

use glam::{DVec2, DVec3};

/// Stretch of a flattened panel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stretch {
    /// Sander's L²(M), not normalised: 1 for a true-scale isometry.
    pub l2: f64,
    /// L²(M) normalised by the area ratio: ≥ 1, scale-invariant (the paper's figure).
    pub l2_normalised: f64,
    /// Largest per-triangle Γ (the worst local stretch of the 2D→3D map).
    pub max_singular_value: f64,
    /// Smallest per-triangle γ (the worst local compression).
    pub min_singular_value: f64,
    /// Σ pattern area / Σ surface area.
    pub area_ratio: f64,
    /// Triangles whose pattern is flipped or degenerate.
    pub flipped: usize,
}

/// Singular values (Γ, γ) of the 2D→3D map of one triangle, or `None` when the 2D
/// triangle is flipped or degenerate.
pub fn singular_values(q: [DVec2; 3], p: [DVec3; 3]) -> Option<(f64, f64)> {
    let double_area = (q[1] - q[0]).perp_dot(q[2] - q[0]);
    if !(double_area > 0.0) {
        return None;
    }
    let (s, t) = (q.map(|v| v.x), q.map(|v| v.y));
    let ss = (p[0] * (t[1] - t[2]) + p[1] * (t[2] - t[0]) + p[2] * (t[0] - t[1])) / double_area;
    let st = (p[0] * (s[2] - s[1]) + p[1] * (s[0] - s[2]) + p[2] * (s[1] - s[0])) / double_area;
    let (a, b, c) = (ss.dot(ss), ss.dot(st), st.dot(st));
    let root = ((a - c) * (a - c) + 4.0 * b * b).sqrt();
    Some((((a + c + root) / 2.0).sqrt(), ((a + c - root).max(0.0) / 2.0).sqrt()))
}

/// The stretch of a panel: 2D points `uv`, 3D points `positions`, shared triangles.
pub fn l2_stretch(uv: &[DVec2], positions: &[DVec3], triangles: &[[u32; 3]]) -> Stretch {
    let (mut sum, mut area3, mut area2) = (0.0, 0.0, 0.0);
    let (mut max_sv, mut min_sv, mut flipped) = (0.0f64, f64::INFINITY, 0);
    for t in triangles {
        let q = t.map(|v| uv[v as usize]);
        let p = t.map(|v| positions[v as usize]);
        let a3 = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length();
        let a2 = 0.5 * (q[1] - q[0]).perp_dot(q[2] - q[0]);
        match singular_values(q, p) {
            Some((big, small)) => {
                sum += (big * big + small * small) / 2.0 * a3;
                max_sv = max_sv.max(big);
                min_sv = min_sv.min(small);
            }
            None => flipped += 1,
        }
        area3 += a3;
        area2 += a2;
    }
    let l2 = if area3 > 0.0 { (sum / area3).sqrt() } else { f64::NAN };
    let area_ratio = if area3 > 0.0 { area2 / area3 } else { f64::NAN };
    Stretch {
        l2,
        l2_normalised: l2 * area_ratio.max(0.0).sqrt(),
        max_singular_value: max_sv,
        min_singular_value: if min_sv.is_finite() { min_sv } else { 0.0 },
        area_ratio,
        flipped,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isometry_has_unit_stretch_and_scaling_is_normalised_away() {
        let q = [DVec2::ZERO, DVec2::new(1.0, 0.0), DVec2::new(0.2, 0.9)];
        let p = q.map(|v| DVec3::new(v.x, 0.3, v.y));
        let s = l2_stretch(&q, &p, &[[0, 1, 2]]);
        assert!((s.l2 - 1.0).abs() < 1e-12 && (s.l2_normalised - 1.0).abs() < 1e-12);
        let half = q.map(|v| v * 0.5);
        let s = l2_stretch(&half, &p, &[[0, 1, 2]]);
        assert!((s.l2 - 2.0).abs() < 1e-12, "{s:?}");
        assert!((s.l2_normalised - 1.0).abs() < 1e-12);
        assert!((s.area_ratio - 0.25).abs() < 1e-12);
    }

    #[test]
    fn anisotropic_stretch_is_above_one_even_normalised() {
        let q = [DVec2::ZERO, DVec2::new(1.0, 0.0), DVec2::new(0.0, 1.0)];
        let p = [DVec3::ZERO, DVec3::new(2.0, 0.0, 0.0), DVec3::new(0.0, 0.5, 0.0)];
        let s = l2_stretch(&q, &p, &[[0, 1, 2]]);
        assert!((s.max_singular_value - 2.0).abs() < 1e-12 && (s.min_singular_value - 0.5).abs() < 1e-12);
        assert!(s.l2_normalised > 1.4);
    }

    #[test]
    fn flipped_pattern_triangle_is_counted() {
        let q = [DVec2::ZERO, DVec2::new(0.0, 1.0), DVec2::new(1.0, 0.0)];
        let p = [DVec3::ZERO, DVec3::X, DVec3::Y];
        assert_eq!(l2_stretch(&q, &p, &[[0, 1, 2]]).flipped, 1);
    }
}
