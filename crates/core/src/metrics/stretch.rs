//! How far a transferred garment stretches its triangles beyond the grading: for each
//! triangle the largest singular value σ₁ of its deformation gradient F (source plane → result,
//! F = R S⁻¹ with S the source edges in an orthonormal basis of the source plane and R the
//! result edges), against the grading scale s = √(result area / source area) of the whole
//! garment. A garment scaled uniformly reads 1 everywhere; a sleeve drawn into a needle reads
//! its length ratio over s.

use glam::{DMat2, DVec2, DVec3, Vec3};

/// The largest stretch and the whole garment's area ratio.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GarmentStretch {
    /// max over triangles of σ₁ / s.
    pub max: f64,
    /// Result area / source area (s²).
    pub area_ratio: f64,
}

/// σ₁ of the map from a source triangle to a result triangle; `None` for a degenerate source.
fn largest_singular_value(s: [DVec3; 3], r: [DVec3; 3]) -> Option<f64> {
    let (e1, e2) = (s[1] - s[0], s[2] - s[0]);
    let u = e1.try_normalize()?;
    let v = (e2 - u * e2.dot(u)).try_normalize()?;
    let source = DMat2::from_cols(DVec2::new(e1.dot(u), e1.dot(v)), DVec2::new(e2.dot(u), e2.dot(v)));
    if source.determinant().abs() < 1e-300 {
        return None;
    }
    let inverse = source.inverse();
    let (f1, f2) = (r[1] - r[0], r[2] - r[0]);
    // Fᵀ F = S⁻ᵀ (Rᵀ R) S⁻¹, and σ₁² its larger eigenvalue.
    let gram = DMat2::from_cols(DVec2::new(f1.dot(f1), f1.dot(f2)), DVec2::new(f1.dot(f2), f2.dot(f2)));
    let metric = inverse.transpose() * gram * inverse;
    let (trace, det) = (metric.x_axis.x + metric.y_axis.y, metric.determinant());
    let largest = 0.5 * trace + (0.25 * trace * trace - det).max(0.0).sqrt();
    Some(largest.max(0.0).sqrt())
}

/// The stretch of `result` against `source` (same triangles, welded).
pub fn garment_stretch(source: &[Vec3], result: &[Vec3], triangles: &[[u32; 3]]) -> GarmentStretch {
    let corners = |p: &[Vec3], t: &[u32; 3]| t.map(|i| p[i as usize].as_dvec3());
    let area = |c: [DVec3; 3]| 0.5 * (c[1] - c[0]).cross(c[2] - c[0]).length();
    let (source_area, result_area): (f64, f64) = triangles.iter().map(|t| (area(corners(source, t)), area(corners(result, t)))).fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
    if !(source_area > 0.0) {
        return GarmentStretch::default();
    }
    let area_ratio = result_area / source_area;
    let scale = area_ratio.sqrt().max(1e-12);
    let max = triangles.iter().filter_map(|t| largest_singular_value(corners(source, t), corners(result, t))).fold(0.0, f64::max) / scale;
    GarmentStretch { max, area_ratio }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strip() -> (Vec<Vec3>, Vec<[u32; 3]>) {
        (vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0)], vec![[0, 1, 2], [1, 3, 2]])
    }

    /// A rigid motion and a uniform scaling read 1; stretching one triangle to twice its length
    /// reads its σ₁ over the garment's scale.
    #[test]
    fn uniform_scaling_reads_one_and_a_needle_reads_its_stretch() {
        let (source, triangles) = strip();
        let rotation = glam::Quat::from_rotation_y(0.7);
        let moved: Vec<Vec3> = source.iter().map(|&p| rotation * (p * 1.8) + Vec3::new(3.0, 1.0, -2.0)).collect();
        let uniform = garment_stretch(&source, &moved, &triangles);
        assert!((uniform.max - 1.0).abs() < 1e-5 && (uniform.area_ratio - 3.24).abs() < 1e-4, "{uniform:?}");
        // Vertex 3 pulled far along x: triangle [1, 3, 2] stretches, [0, 1, 2] does not.
        let mut needle = source.clone();
        needle[3].x = 5.0;
        let stretched = garment_stretch(&source, &needle, &triangles);
        assert!(stretched.area_ratio > 1.0);
        assert!(stretched.max > 3.0, "{stretched:?}");
    }
}
