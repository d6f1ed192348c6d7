//! Fit term (paper §5.2, Eq. 3) and the selection of the tight triangles F.
//!
//! E_fit = β Σ_{p ∈ V(F)} Σ_r w_r ⟨p̃ − p̂, d_q⟩², β = 1000 (cm units). The printed sum runs
//! over triangles and then their vertices, which counts a vertex once per tight triangle; we
//! count each vertex of F once (a per-vertex weight, not a different energy). Tight triangles
//! leave E_shape.
//!
//! Tight set (selective relaxation, Fig. 8): triangles whose three vertices are within the
//! distance threshold of the source body *and* whose outward source normal points upward
//! (⟨n_t, up⟩ > `min_up`, 0 by default: "downward or sideways" is relaxed).
//!
//! The threshold is the paper's main stated limitation (it depends on how close the garment
//! was modelled to the body). [`TightThreshold::Auto`] derives it from the garment's own
//! garment–body distance distribution: τ = min(`factor` · d_q + `slack`, `max`), with d_q the
//! `quantile` (5 %) of the per-vertex distances — the garment's own "skin-tight" offset,
//! robust to a few vertices modelled inside the body. Defaults 2 · d₅% + 0.5 cm, at most 3 cm:
//! a garment modelled 5 mm off the body gets τ = 1.5 cm, one modelled 1 cm off gets 2.5 cm.
//! [`TightThreshold::Fixed`] overrides it.
//!
//! Notation: `distances[v]` ≙ |p_v − closest body point|; `outward_normals[t]` ≙ n_t oriented
//! away from the body.

use glam::{DMat3, DVec3};

use super::relative_location::Frame;
use super::shape::outer;

/// How the tight distance threshold is chosen (centimetres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TightThreshold {
    Auto { quantile: f64, factor: f64, slack_cm: f64, max_cm: f64 },
    Fixed { cm: f64 },
}

impl Default for TightThreshold {
    fn default() -> Self {
        TightThreshold::Auto { quantile: 0.05, factor: 2.0, slack_cm: 0.5, max_cm: 3.0 }
    }
}

impl TightThreshold {
    /// The threshold for this garment's distances (cm).
    pub fn resolve(&self, distances: &[f64]) -> f64 {
        match *self {
            TightThreshold::Fixed { cm } => cm,
            TightThreshold::Auto { quantile: q, factor, slack_cm, max_cm } => {
                if distances.is_empty() {
                    return 0.0;
                }
                (factor * quantile(distances, q) + slack_cm).min(max_cm)
            }
        }
    }
}

/// The `q`-quantile of `values` (nearest rank), 0 for none.
pub fn quantile(values: &[f64], q: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let mut d = values.to_vec();
    let k = ((q.clamp(0.0, 1.0) * (d.len() - 1) as f64).round() as usize).min(d.len() - 1);
    let (_, v, _) = d.select_nth_unstable_by(k, |a, b| a.total_cmp(b));
    *v
}

/// Tight triangles: all three vertices within `threshold` and outward normal up.
pub fn tight_triangles(
    triangles: &[[u32; 3]],
    distances: &[f64],
    outward_normals: &[DVec3],
    up: DVec3,
    threshold: f64,
    min_up: f64,
) -> Vec<bool> {
    triangles
        .iter()
        .zip(outward_normals)
        .map(|(t, n)| t.iter().all(|&v| distances[v as usize] <= threshold) && n.dot(up) > min_up)
        .collect()
}

/// β Σ_r w_r d_q d_qᵀ.
pub fn fit_form(frames: &[Frame], beta: f64) -> DMat3 {
    frames.iter().fold(DMat3::ZERO, |acc, f| acc + outer(f.d_q, f.d_q) * (beta * f.weight))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_threshold_follows_the_garment_offset() {
        let mut d: Vec<f64> = (0..100).map(|i| if i < 30 { 0.5 } else { 5.0 + i as f64 * 0.1 }).collect();
        assert!((TightThreshold::default().resolve(&d) - 1.5).abs() < 1e-12);
        for x in &mut d {
            *x += 0.5;
        }
        assert!((TightThreshold::default().resolve(&d) - 2.5).abs() < 1e-12);
        assert_eq!(TightThreshold::Fixed { cm: 0.7 }.resolve(&d), 0.7);
    }
}
