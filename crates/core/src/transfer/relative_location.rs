//! Relative location term (paper §5.2, Eq. 2) and the per-reference frames it uses.
//!
//! For each reference of vertex p (target bone point p̂_b, bone direction d_b):
//! d_q = unit(p̂ − p̂_b), d_t = unit(d_b × d_q). E_rl = Σ_p α_p Σ_r w_r (⟨p̃ − p̂, d_b⟩² +
//! ⟨p̃ − p̂, d_t⟩²): no sliding along or twisting around the bone, the distance to the bone
//! free. α_p = `alpha_loose` (0.5) for loose interior vertices, `alpha_strong` (1000) on
//! boundaries, seams and tight regions (centimetre units, see `transfer`).
//!
//! Two references (beyond the printed form): instead of summing the two frames' forms, a
//! vertex with two references gets one frame from the blended bone point Σ w_r p̂_b^r and
//! direction unit(Σ w_r d_b^r), which keeps its distance direction d_q free where two bones
//! blend.
//!
//! The free direction (beyond the printed form). Eq. 2 presumes d_q ⟂ d_b; it is not at a
//! bone end, nor in a blended frame of bones that point different ways, where
//! α(d_b d_bᵀ + d_t d_tᵀ) would free an ill-defined direction. The form is α(I − f fᵀ) with
//! f = unit(d_q − (1 − c²) c d_b), c = ⟨d_q, d_b⟩: the printed form where d_q ⟂ d_b (c = 0),
//! the distance to the bone point itself where d_q runs along the bone (|c| → 1), continuous
//! in between (|f|² ≥ 0.61 before normalising)
//! (docs/decisions/0003-relative-location-blended-frame-and-free-direction.md).
//!
//! Notation: `Frame { d_b, d_q, d_t, weight ≙ w_r }`; f ≙ [`Frame::free_direction`].

use glam::{DMat3, DVec3};

use super::proportional_scaling::ScaledVertex;
use super::reference_points::VertexReferences;
use super::shape::outer;
use crate::correspondence::Correspondence;

/// One reference frame of a vertex.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub d_b: DVec3,
    pub d_q: DVec3,
    pub d_t: DVec3,
    pub weight: f64,
    /// The target bone point p̂_b the frame hangs from.
    pub bone_point: DVec3,
}

impl Frame {
    /// Frame of p̂ seen from target bone point p̂_b on a bone of direction d_b.
    pub fn new(p_hat: DVec3, bone_point: DVec3, d_b: DVec3, weight: f64) -> Frame {
        let d_q = match (p_hat - bone_point).try_normalize() {
            Some(d) => d,
            None => d_b.any_orthonormal_vector(),
        };
        let d_t = match d_b.cross(d_q).try_normalize() {
            Some(d) => d,
            None => d_q.any_orthonormal_vector(),
        };
        Frame { d_b, d_q, d_t, weight, bone_point }
    }

    /// The direction E_rl leaves free: d_q without its part along d_b where the two are
    /// near-perpendicular, d_q itself where they are near-parallel (see the module header).
    pub fn free_direction(&self) -> DVec3 {
        let c = self.d_q.dot(self.d_b);
        (self.d_q - (1.0 - c * c) * c * self.d_b).normalize_or(self.d_q)
    }
}

/// α Σ_r w_r (I − f_r f_rᵀ), f_r the frame's free direction (= α Σ_r w_r (d_b d_bᵀ + d_t d_tᵀ)
/// when d_q ⟂ d_b).
pub fn relative_location_form(frames: &[Frame], alpha: f64) -> DMat3 {
    frames.iter().fold(DMat3::ZERO, |acc, f| {
        let free = f.free_direction();
        acc + (DMat3::IDENTITY - outer(free, free)) * (alpha * f.weight)
    })
}

/// Quadratic form value dᵀ Q d.
#[inline]
pub fn form_energy(q: &DMat3, d: DVec3) -> f64 {
    d.dot(*q * d)
}

/// The frames of every vertex after the proportional scaling (§4.2): one frame per vertex,
/// from the reference-weighted bone point Σ w_r p̂_b^r and direction unit(Σ w_r d_b^r), so the
/// distance direction d_q stays free where two bones blend.
pub fn scaled_frames(references: &[VertexReferences], scaled: &[ScaledVertex], correspondence: &dyn Correspondence) -> Vec<Vec<Frame>> {
    references
        .iter()
        .zip(scaled)
        .map(|(vr, s)| {
            if vr.refs.len() > 1 {
                let pb: DVec3 = vr.refs.iter().zip(&s.target_bone_points).map(|(r, &pb)| r.weight * pb).sum();
                let db: DVec3 = vr.refs.iter().map(|r| r.weight * correspondence.bone_direction(r.bone)).sum();
                let db = db.normalize_or(correspondence.bone_direction(vr.primary().bone));
                return vec![Frame::new(s.position, pb, db, 1.0)];
            }
            vr.refs
                .iter()
                .zip(&s.target_bone_points)
                .map(|(r, &pb)| Frame::new(s.position, pb, correspondence.bone_direction(r.bone), r.weight))
                .collect()
        })
        .collect()
}

/// Smooths the frame field (beyond the paper): each one-frame vertex's bone point and bone
/// direction become the average over its 1-ring, repeated k = (radius / mean edge length)²
/// times (a diffusion over about `radius`), then the frame is rebuilt from p̂, so that
/// neighbouring vertices do not hang from bone points far apart. Vertices without exactly one
/// frame keep theirs. The directions are lines, averaged as Σ d dᵀ, which is continuous in the
/// inputs (docs/decisions/0004-relative-location-frame-smoothing-4-cm.md).
pub fn smooth_frames(frames: &mut [Vec<Frame>], p_hat: &[DVec3], positions: &[DVec3], edges: &[([u32; 2], u32)], radius: f64) {
    let n = frames.len();
    if edges.is_empty() || n == 0 {
        return;
    }
    let mean_edge = edges.iter().map(|(e, _)| positions[e[0] as usize].distance(positions[e[1] as usize])).sum::<f64>() / edges.len() as f64;
    let iterations = if mean_edge > 0.0 { ((radius / mean_edge).powi(2).round() as usize).clamp(1, 400) } else { 0 };
    let single: Vec<bool> = frames.iter().map(|fs| fs.len() == 1).collect();
    let mut bone_point: Vec<DVec3> = frames.iter().map(|fs| fs.first().map_or(DVec3::ZERO, |f| f.bone_point)).collect();
    let mut direction: Vec<DVec3> = frames.iter().map(|fs| fs.first().map_or(DVec3::ZERO, |f| f.d_b)).collect();
    for _ in 0..iterations {
        let mut point_sum = bone_point.clone();
        let mut direction_sum: Vec<DMat3> = direction.iter().map(|&d| outer(d, d)).collect();
        let mut count = vec![1.0f64; n];
        for (e, _) in edges {
            let (a, b) = (e[0] as usize, e[1] as usize);
            if single[a] && single[b] {
                point_sum[a] += bone_point[b];
                point_sum[b] += bone_point[a];
                direction_sum[a] += outer(direction[b], direction[b]);
                direction_sum[b] += outer(direction[a], direction[a]);
                count[a] += 1.0;
                count[b] += 1.0;
            }
        }
        for v in 0..n {
            bone_point[v] = point_sum[v] / count[v];
            // Bone directions are lines (±d alike): the principal axis of Σ d dᵀ over the
            // ring, by power iteration from the vertex's own direction (continuous in the
            // inputs, unlike a sign test between near-perpendicular neighbours).
            let m = direction_sum[v];
            let mut d = direction[v];
            for _ in 0..4 {
                d = (m * d).normalize_or(d);
            }
            direction[v] = d;
        }
    }
    for v in 0..n {
        if single[v] {
            frames[v] = vec![Frame::new(p_hat[v], bone_point[v], direction[v], frames[v][0].weight)];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(d_q: DVec3) -> Frame {
        let bone_point = DVec3::new(0.0, 90.0, 0.0);
        Frame::new(bone_point + 12.0 * d_q, bone_point, DVec3::NEG_Y, 1.0)
    }

    /// A row of vertices 1 cm apart, 12 cm off a bone along the row: smoothing keeps the
    /// frames away from the row's ends (their bone points stay on the axis at their own place); a jump of the
    /// bone point halfway along the row is spread, so neighbouring free directions turn by
    /// less than before.
    #[test]
    fn smoothing_keeps_a_straight_bone_and_spreads_a_jump() {
        let n = 61;
        let p_hat: Vec<DVec3> = (0..n).map(|i| DVec3::new(i as f64, 12.0, 0.0)).collect();
        let edges: Vec<([u32; 2], u32)> = (0..n as u32 - 1).map(|i| ([i, i + 1], 1)).collect();
        let along = |jump: f64| -> Vec<Vec<Frame>> {
            (0..n).map(|i| vec![Frame::new(p_hat[i], DVec3::new(i as f64, 0.0, if i >= n / 2 { jump } else { 0.0 }), DVec3::X, 1.0)]).collect()
        };
        let mut straight = along(0.0);
        smooth_frames(&mut straight, &p_hat, &p_hat, &edges, 4.0);
        // 16 iterations: the rows' ends pull in the 16 vertices next to them.
        for f in &straight[17..n - 17] {
            assert!(f[0].free_direction().angle_between(DVec3::Y) < 1e-9);
        }
        let largest_turn = |frames: &[Vec<Frame>]| frames.windows(2).map(|w| w[0][0].free_direction().angle_between(w[1][0].free_direction())).fold(0.0, f64::max);
        let jumped = along(8.0);
        let mut smoothed = jumped.clone();
        smooth_frames(&mut smoothed, &p_hat, &p_hat, &edges, 4.0);
        let (before, after) = (largest_turn(&jumped), largest_turn(&smoothed));
        assert!(after < 0.3 * before, "largest turn {before} → {after} rad");
    }

    /// Where d_q ⟂ d_b the form is the printed α(d_b d_bᵀ + d_t d_tᵀ); in every frame it has
    /// exactly one null direction, the free direction, and that direction turns continuously
    /// from d_q's part off the bone to d_q as d_q swings onto the bone.
    #[test]
    fn the_form_frees_one_direction_continuously() {
        let side = frame(DVec3::X);
        let printed = (outer(side.d_b, side.d_b) + outer(side.d_t, side.d_t)) * 1000.0;
        let form = relative_location_form(&[side], 1000.0);
        assert!((form - printed).to_cols_array().iter().all(|v| v.abs() < 1e-9), "{form:?} vs {printed:?}");
        let mut previous = side.free_direction();
        for step in 1..=89 {
            let angle = (step as f64).to_radians();
            let f = frame(DVec3::new(angle.cos(), -angle.sin(), 0.0));
            let free = f.free_direction();
            let form = relative_location_form(&[f], 1000.0);
            assert!((form * free).length() < 1e-9, "f is free at {step}°");
            for other in [f.d_t, free.cross(f.d_t)] {
                assert!(form_energy(&form, other) > 999.0, "only f is free at {step}°");
            }
            assert!(free.angle_between(previous) < 2f64.to_radians(), "f jumps at {step}°");
            previous = free;
        }
        let along = frame(DVec3::new(0.02, -1.0, 0.0).normalize());
        assert!(along.free_direction().angle_between(along.d_q) < 0.01, "d_q along the bone is free");
    }
}
