//! Rigid 2D alignment of a graded panel onto its source panel (the paper's "balance": the
//! grain line and weave direction stay as designed).
//!
//! Weighted Procrustes without scale or reflection: R, t minimising Σ w_i |R q_i + t − s_i|².
//! With centred points, the best angle is atan2(Σ w (q × s), Σ w (q · s)).

use glam::{DMat2, DVec2};

/// A rotation followed by a translation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rigid2 {
    pub rotation: DMat2,
    pub translation: DVec2,
}

impl Rigid2 {
    pub fn apply(&self, p: DVec2) -> DVec2 {
        self.rotation * p + self.translation
    }
}

/// The rigid motion taking `moving` closest to `fixed` (weights `weights`, or uniform).
pub fn align_rigid(moving: &[DVec2], fixed: &[DVec2], weights: Option<&[f64]>) -> Rigid2 {
    let weight = |i: usize| weights.map_or(1.0, |w| w[i]);
    let total: f64 = (0..moving.len()).map(weight).sum();
    if moving.is_empty() || !(total > 0.0) {
        return Rigid2 { rotation: DMat2::IDENTITY, translation: DVec2::ZERO };
    }
    let centre = |points: &[DVec2]| (0..points.len()).map(|i| points[i] * weight(i)).sum::<DVec2>() / total;
    let (cm, cf) = (centre(moving), centre(fixed));
    let (mut dot, mut cross) = (0.0, 0.0);
    for i in 0..moving.len() {
        let (q, s) = (moving[i] - cm, fixed[i] - cf);
        dot += weight(i) * q.dot(s);
        cross += weight(i) * q.perp_dot(s);
    }
    let rotation = DMat2::from_angle(cross.atan2(dot));
    Rigid2 { rotation, translation: cf - rotation * cm }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_rigid_motion() {
        let fixed = [DVec2::new(0.0, 0.0), DVec2::new(1.0, 0.2), DVec2::new(0.4, 1.3), DVec2::new(-0.5, 0.7)];
        let motion = Rigid2 { rotation: DMat2::from_angle(-1.1), translation: DVec2::new(3.0, -2.0) };
        let inverse = Rigid2 { rotation: motion.rotation.transpose(), translation: -(motion.rotation.transpose() * motion.translation) };
        let moving: Vec<DVec2> = fixed.iter().map(|&p| inverse.apply(p)).collect();
        let found = align_rigid(&moving, &fixed, None);
        for (m, f) in moving.iter().zip(&fixed) {
            assert!((found.apply(*m) - *f).length() < 1e-12);
        }
    }
}
