//! Relative location term (paper §5.2, Eq. 2) and the per-reference frames it uses.
//!
//! For each reference of vertex p (target bone point p̂_b, bone direction d_b):
//! d_q = unit(p̂ − p̂_b), d_t = unit(d_b × d_q). E_rl = Σ_p α_p Σ_r w_r (⟨p̃ − p̂, d_b⟩² +
//! ⟨p̃ − p̂, d_t⟩²): no sliding along or twisting around the bone, the distance to the bone
//! free. With two references the two quadratic forms are summed with the blend weights w_r.
//! α_p = `alpha_loose` (0.5) for loose interior vertices, `alpha_strong` (1000) on boundaries,
//! seams and tight regions (centimetre units, see `transfer`).
//!
//! Two references (`TransferOptions::blend_frames`, default on): summing the two frames'
//! forms, as ALGORITHM.md reads the paper, constrains d_t of *both* bones; between the legs
//! those two tangents span almost the whole horizontal plane, so the vertex loses the free
//! distance direction its single-reference neighbours keep, and the surface creases along
//! the centre front (the V-crease of the prototype). One frame from the blended bone point
//! Σ w_r p̂_b^r and direction unit(Σ w_r d_b^r) keeps d_q free. Measured on MakeHuman's
//! helper-skirt (woman → target, mean normal deviation over all triangles, summed → blended):
//! man 9.36 → 8.04°, fat man 12.42 → 11.30°, girl 5.60 → 3.85°, tall 4.43 → 3.12°, pregnant
//! 1.89 → 1.95°; centre front between the legs on the man 16.8 → 10.5°; 0 vertices inside in
//! all cases.
//!
//! Notation: `Frame { d_b, d_q, d_t, weight ≙ w_r }`.

use glam::{DMat3, DVec3};

use super::shape::outer;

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
}

/// α Σ_r w_r (d_b d_bᵀ + d_t d_tᵀ).
pub fn relative_location_form(frames: &[Frame], alpha: f64) -> DMat3 {
    frames.iter().fold(DMat3::ZERO, |acc, f| acc + (outer(f.d_b, f.d_b) + outer(f.d_t, f.d_t)) * (alpha * f.weight))
}

/// Quadratic form value dᵀ Q d.
#[inline]
pub fn form_energy(q: &DMat3, d: DVec3) -> f64 {
    d.dot(*q * d)
}
