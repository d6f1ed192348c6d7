//! Level hems (beyond the paper; ALGORITHM.md "A remedy for drifting hems"), on by default
//! and switchable (`level_hem`; off in the `paper` preset).
//!
//! Proportional scaling on a target whose bones tilt differently moves loose hem vertices
//! up or down by different amounts, and α_strong on the boundary then locks that in: a level
//! hem ends up uneven (the paper's Fig. 3 is about exactly that). Two changes on the hem
//! loop(s) only:
//! 1. A quadratic hem-profile term over neighbouring loop vertices i ~ j:
//!    E_hem = w_h Σ (⟨p̃_i − p̃_j, up⟩ − ⟨s_i − s_j, up⟩)², s the source positions
//!    (w_h = 1000, cm units): the hem keeps its source height profile (a level hem stays
//!    level) while E_rl keeps its mean place.
//! 2. For loose hem vertices farther than `free_beyond_cm` (0: all) from the body, E_rl's tangent
//!    plane span(d_b, d_t) is split into its vertical direction v = unit(up − ⟨up, d_q⟩d_q),
//!    weighted α_loose, and its horizontal one h = d_q × v, weighted α_strong (not d_b, which
//!    is near-horizontal where long hems reference a foot bone).
//!
//! The hem loops are the boundary loops whose mean source height is within `band_cm` of the
//! lowest loop's (so both trouser legs count) and that are not mostly tight
//! (docs/decisions/0016-level-hems-off-by-default.md, 0023-level-hems-on-by-default.md).
//!
//! Notation: `pairs` = (i, j, ⟨s_i − s_j, up⟩); `free_vertical[v]` = rule 2 applies to v.

use glam::{DMat3, DVec3};

use super::relative_location::Frame;
use super::shape::outer;

/// Options of the hem remedy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HemOptions {
    pub enabled: bool,
    /// w_h.
    pub weight: f64,
    /// Rule 2 applies to hem vertices farther than this from the body (cm).
    pub free_beyond_cm: f64,
    /// Loops within this height of the lowest loop are hems (cm).
    pub band_cm: f64,
}

impl Default for HemOptions {
    fn default() -> Self {
        Self { enabled: false, weight: 1000.0, free_beyond_cm: 0.0, band_cm: 5.0 }
    }
}

/// The hem constraints of one layer.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HemTerm {
    pub pairs: Vec<(u32, u32, f64)>,
    pub free_vertical: Vec<bool>,
    pub weight: f64,
    pub up: DVec3,
}

impl HemTerm {
    /// Finds the hem loops and builds the term. `distances[v]` = source garment–body distance.
    pub fn new(
        loops: &[Vec<u32>],
        source: &[DVec3],
        distances: &[f64],
        tight_vertex: &[bool],
        up: DVec3,
        options: &HemOptions,
    ) -> HemTerm {
        let n = source.len();
        let mut term = HemTerm { pairs: Vec::new(), free_vertical: vec![false; n], weight: options.weight, up };
        if !options.enabled || loops.is_empty() {
            return term;
        }
        let mean_height = |l: &Vec<u32>| l.iter().map(|&v| source[v as usize].dot(up)).sum::<f64>() / l.len().max(1) as f64;
        let lowest = loops.iter().map(mean_height).fold(f64::INFINITY, f64::min);
        for l in loops {
            if l.len() < 3 || mean_height(l) > lowest + options.band_cm {
                continue;
            }
            let tight = l.iter().filter(|&&v| tight_vertex[v as usize]).count();
            if 2 * tight > l.len() {
                continue;
            }
            for k in 0..l.len() {
                let (i, j) = (l[k], l[(k + 1) % l.len()]);
                term.pairs.push((i, j, (source[i as usize] - source[j as usize]).dot(up)));
            }
            for &v in l {
                if distances[v as usize] > options.free_beyond_cm {
                    term.free_vertical[v as usize] = true;
                }
            }
        }
        term
    }

    /// w_h u uᵀ, the block of each pair.
    pub fn block(&self) -> DMat3 {
        outer(self.up, self.up) * self.weight
    }

    /// E_hem at positions `x`.
    pub fn energy(&self, x: &[DVec3]) -> f64 {
        self.pairs
            .iter()
            .map(|&(i, j, c)| self.weight * ((x[i as usize] - x[j as usize]).dot(self.up) - c).powi(2))
            .sum()
    }
}

/// Rule 2's relative-location form: α_loose on the vertical tangent direction, α_strong on
/// the horizontal one.
pub fn free_vertical_form(frames: &[Frame], up: DVec3, alpha_loose: f64, alpha_strong: f64) -> DMat3 {
    frames.iter().fold(DMat3::ZERO, |acc, f| {
        let v = (up - up.dot(f.d_q) * f.d_q).normalize_or(f.d_b);
        let h = f.d_q.cross(v).normalize_or(f.d_t);
        acc + (outer(v, v) * alpha_loose + outer(h, h) * alpha_strong) * f.weight
    })
}
