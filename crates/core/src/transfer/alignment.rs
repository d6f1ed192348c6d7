//! Rigid placement of the target relative to the source.
//!
//! E_shape compares triangle normals in world coordinates, so a target that is the source
//! rotated would get an unrotated garment squeezed onto it. The characters are assumed in the
//! same pose (§3.2); what remains is a global rigid placement, estimated here from the matched
//! bone joints by Horn's closed-form absolute orientation (unit quaternion, the eigenvector of
//! the largest eigenvalue of his 4×4 matrix, by Jacobi rotations). When the rotation is below
//! `snap_degrees` (default 5°) it is taken as exactly the identity, so proportion changes
//! (which tilt the joint cloud slightly) do not rotate the garment.
//!
//! Notation: source joints s_i, target joints t_i; t ≈ R (s − s̄) + t̄.

use glam::{DMat3, DQuat, DVec3};

/// x_target = rotation · (x_source − source_centroid) + target_centroid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidMap {
    pub rotation: DQuat,
    pub source_centroid: DVec3,
    pub target_centroid: DVec3,
}

impl RigidMap {
    pub const IDENTITY: RigidMap =
        RigidMap { rotation: DQuat::IDENTITY, source_centroid: DVec3::ZERO, target_centroid: DVec3::ZERO };

    pub fn is_identity(&self) -> bool {
        *self == Self::IDENTITY
    }

    /// Source frame → target frame.
    pub fn apply(&self, p: DVec3) -> DVec3 {
        self.rotation * (p - self.source_centroid) + self.target_centroid
    }

    /// Target frame → source frame.
    pub fn invert(&self, p: DVec3) -> DVec3 {
        self.rotation.inverse() * (p - self.target_centroid) + self.source_centroid
    }
}

/// Best rotation + translation taking `source` onto `target` (paired points).
pub fn rigid_alignment(source: &[DVec3], target: &[DVec3], snap_degrees: f64) -> RigidMap {
    if source.len() != target.len() || source.len() < 3 {
        return RigidMap::IDENTITY;
    }
    let n = source.len() as f64;
    let cs = source.iter().copied().sum::<DVec3>() / n;
    let ct = target.iter().copied().sum::<DVec3>() / n;
    let mut m = DMat3::ZERO; // Σ (s − cs)(t − ct)ᵀ
    for (s, t) in source.iter().zip(target) {
        let (a, b) = (*s - cs, *t - ct);
        m += DMat3::from_cols(a * b.x, a * b.y, a * b.z);
    }
    // m.col(j)[i] = S_ij = Σ a_i b_j.
    let s = |i: usize, j: usize| m.col(j)[i];
    let (sxx, sxy, sxz) = (s(0, 0), s(0, 1), s(0, 2));
    let (syx, syy, syz) = (s(1, 0), s(1, 1), s(1, 2));
    let (szx, szy, szz) = (s(2, 0), s(2, 1), s(2, 2));
    let mut k = [
        [sxx + syy + szz, syz - szy, szx - sxz, sxy - syx],
        [syz - szy, sxx - syy - szz, sxy + syx, szx + sxz],
        [szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy],
        [sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz],
    ];
    let (values, vectors) = jacobi_eigen(&mut k);
    let mut order = [0usize, 1, 2, 3];
    order.sort_by(|&a, &b| values[b].total_cmp(&values[a]));
    let (best, second) = (order[0], order[1]);
    let scale = values.iter().map(|v| v.abs()).fold(0.0, f64::max).max(1e-300);
    if (values[best] - values[second]) / scale < 1e-9 {
        return RigidMap::IDENTITY; // degenerate (collinear joints): rotation undetermined
    }
    let v = vectors[best];
    let q = DQuat::from_xyzw(v[1], v[2], v[3], v[0]).normalize();
    let angle = q.angle_between(DQuat::IDENTITY).to_degrees();
    if angle < snap_degrees {
        // Translation alone is harmless (everything is translation-equivariant): keep identity.
        return RigidMap::IDENTITY;
    }
    RigidMap { rotation: q, source_centroid: cs, target_centroid: ct }
}

/// Eigen-decomposition of a symmetric 4×4 matrix by cyclic Jacobi rotations. Returns the
/// eigenvalues and the eigenvectors (as rows).
fn jacobi_eigen(a: &mut [[f64; 4]; 4]) -> ([f64; 4], [[f64; 4]; 4]) {
    let mut v = [[0.0; 4]; 4];
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for _sweep in 0..50 {
        let off: f64 = (0..4).flat_map(|i| (0..4).filter(move |&j| j != i).map(move |j| (i, j))).map(|(i, j)| a[i][j] * a[i][j]).sum();
        if off < 1e-30 {
            break;
        }
        for p in 0..4 {
            for q in p + 1..4 {
                if a[p][q].abs() < 1e-300 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..4 {
                    let (akp, akq) = (a[k][p], a[k][q]);
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..4 {
                    let (apk, aqk) = (a[p][k], a[q][k]);
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for row in v.iter_mut() {
                    let (vkp, vkq) = (row[p], row[q]);
                    row[p] = c * vkp - s * vkq;
                    row[q] = s * vkp + c * vkq;
                }
            }
        }
    }
    let values = [a[0][0], a[1][1], a[2][2], a[3][3]];
    // Column j of v is eigenvector j.
    let mut vectors = [[0.0; 4]; 4];
    for j in 0..4 {
        for i in 0..4 {
            vectors[j][i] = v[i][j];
        }
    }
    (values, vectors)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_rotation_and_translation() {
        let src = vec![DVec3::new(0., 0., 0.), DVec3::new(1., 0., 0.), DVec3::new(0., 2., 0.), DVec3::new(0., 0., 3.), DVec3::new(1., 1., 1.)];
        let q = DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 0.5).normalize(), 0.7);
        let tr = DVec3::new(3.0, -1.0, 2.0);
        let tgt: Vec<DVec3> = src.iter().map(|&p| q * p + tr).collect();
        let m = rigid_alignment(&src, &tgt, 1.0);
        for (s, t) in src.iter().zip(&tgt) {
            assert!((m.apply(*s) - *t).length() < 1e-9);
            assert!((m.invert(*t) - *s).length() < 1e-9);
        }
        assert!(rigid_alignment(&src, &src, 1.0).is_identity());
    }
}
