//! Least-L²-stretch flattening: Sander, Snyder, Gortler, Hoppe (2001) minimise the stretch
//! metric they define; the paper (§5.5) reports it for its patterns (1.0002–1.003). ARAP
//! (arap.rs) minimises a neighbouring energy and stops short of the metric's own minimum
//! (docs/decisions/0018-least-stretch-refinement-above-l2-1-003.md).
//!
//! Minimises, over the 2D points u of a panel (a folded start is [`untangle`]d first),
//!
//!   F(u) = L²_n(u)² + (w / |H|) Σ_{R ∈ H} ((Σ_{(i,j) ∈ R} |u_i − u_j| − ℓ_R) / ℓ_R)² + κ (A₂/A₃ − r₀)²,
//!
//! with L²_n the normalised L² stretch of `stretch.rs`, w = `held_edge_weight` and κ =
//! `area_weight`; each held run R is a chain of boundary edges (a single edge, or a piece of
//! the rim: `seams::boundary_runs`) held at length ℓ_R. L²_n is scale-invariant, so the held
//! runs H and their lengths set the scale and keep the seams sewable; and, left alone, it
//! trades stretch for area, so the last term keeps the pattern's area ratio r₀ of the start
//! (the source's ease, carried by the ARAP pattern).
//!
//! Per triangle, with D = 2A₂ the signed double pattern area and
//! a = Σ_k t_k (p_{k+2} − p_{k+1}), c = Σ_k s_k (p_{k+1} − p_{k+2}) (so S_s = a/D, S_t = c/D),
//! the stretch sum is Σ_T A₃ (|a|² + |c|²) / (2 D²), which grows without bound as D → 0:
//! a line search that rejects D ≤ 0 keeps every triangle unflipped.
//!
//! Optimiser: L-BFGS (Nocedal & Wright, Alg. 7.4) whose initial inverse Hessian is the
//! panel's Dirichlet matrix K (K_jk = Σ_T A₃ g_j·g_k, the ARAP matrix) factorised once and
//! scaled by sᵀy / yᵀK⁻¹y: the metric is close to the Dirichlet energy near an isometry, so
//! the preconditioned iteration needs far fewer steps than the plain one. Armijo
//! backtracking line search, so F never rises.

use glam::{DVec2, DVec3};

use super::triangle_frame::{dirichlet_entries, TriangleFrame};
use super::PatternError;
use crate::linalg::SparseSpd;

/// Options of the least-stretch refinement.
#[derive(Clone, Copy, Debug)]
pub struct LeastStretchOptions {
    pub max_iterations: usize,
    /// Stop when F decreases by less than this fraction over one iteration.
    pub relative_tolerance: f64,
    /// w of the held edges' relative length term.
    pub held_edge_weight: f64,
    /// κ of the area term.
    pub area_weight: f64,
    /// L-BFGS memory (pairs kept).
    pub memory: usize,
    /// Stop as soon as the normalised L² stretch is at most this (0: run to the tolerance).
    /// With freer held runs the refinement then moves the rim only as far as it must.
    pub stop_at_stretch: f64,
}

impl Default for LeastStretchOptions {
    fn default() -> Self {
        Self { max_iterations: 2000, relative_tolerance: 1e-10, held_edge_weight: 1000.0, area_weight: 1000.0, memory: 8, stop_at_stretch: 0.0 }
    }
}

#[derive(Clone, Debug)]
pub struct LeastStretchResult {
    pub uv: Vec<DVec2>,
    pub iterations: usize,
    /// F at every accepted iterate, the start first (never rising).
    pub energy_history: Vec<f64>,
}

/// The objective and its gradient on one panel.
struct Objective<'a> {
    positions: &'a [DVec3],
    triangles: &'a [[u32; 3]],
    area3: Vec<f64>,
    area3_sum: f64,
    /// Boundary runs (chains of edges) and the length each is held at.
    held: Vec<(Vec<(usize, usize)>, f64)>,
    held_weight: f64,
    area_ratio: f64,
    area_weight: f64,
}

impl Objective<'_> {
    /// F(u) and ∇F (u, then v, per vertex), or `None` when a triangle is flipped or degenerate.
    fn evaluate(&self, uv: &[DVec2], gradient: &mut [DVec2]) -> Option<f64> {
        gradient.iter_mut().for_each(|g| *g = DVec2::ZERO);
        // Pass 1: the sums F is a product of.
        let (mut stretch_sum, mut double_area_sum) = (0.0, 0.0);
        let mut per_triangle = Vec::with_capacity(self.triangles.len());
        for (t, &a3) in self.triangles.iter().zip(&self.area3) {
            let q = t.map(|v| uv[v as usize]);
            let p = t.map(|v| self.positions[v as usize]);
            let d = (q[1] - q[0]).perp_dot(q[2] - q[0]);
            if !(d > 0.0) {
                return None;
            }
            let a = (p[2] - p[1]) * q[0].y + (p[0] - p[2]) * q[1].y + (p[1] - p[0]) * q[2].y;
            let c = (p[1] - p[2]) * q[0].x + (p[2] - p[0]) * q[1].x + (p[0] - p[1]) * q[2].x;
            let n = a.length_squared() + c.length_squared();
            stretch_sum += a3 * n / (2.0 * d * d);
            double_area_sum += d;
            per_triangle.push((a, c, n, d));
        }
        let scale = 1.0 / (self.area3_sum * self.area3_sum);
        let area2_sum = 0.5 * double_area_sum;
        let ratio_error = area2_sum / self.area3_sum - self.area_ratio;
        let mut f = stretch_sum * area2_sum * scale + self.area_weight * ratio_error * ratio_error;
        let area_slope = self.area_weight * ratio_error / self.area3_sum;
        // Pass 2: ∂F = (∂E · A₂ + E · ∂A₂) / A₃², per corner.
        for ((t, &a3), &(a, c, n, d)) in self.triangles.iter().zip(&self.area3).zip(&per_triangle) {
            let q = t.map(|v| uv[v as usize]);
            let p = t.map(|v| self.positions[v as usize]);
            for k in 0..3 {
                let (k1, k2) = ((k + 1) % 3, (k + 2) % 3);
                // ∂a/∂t_k = p_{k+2} − p_{k+1}; ∂c/∂s_k = p_{k+1} − p_{k+2};
                // ∂D/∂s_k = t_{k+1} − t_{k+2}; ∂D/∂t_k = s_{k+2} − s_{k+1}.
                let dn_dt = 2.0 * a.dot(p[k2] - p[k1]);
                let dn_ds = 2.0 * c.dot(p[k1] - p[k2]);
                let dd_ds = q[k1].y - q[k2].y;
                let dd_dt = q[k2].x - q[k1].x;
                let de = |dn: f64, dd: f64| a3 / 2.0 * (dn / (d * d) - 2.0 * n * dd / (d * d * d));
                let gs = (de(dn_ds, dd_ds) * area2_sum + stretch_sum * 0.5 * dd_ds) * scale + area_slope * dd_ds;
                let gt = (de(dn_dt, dd_dt) * area2_sum + stretch_sum * 0.5 * dd_dt) * scale + area_slope * dd_dt;
                gradient[t[k] as usize] += DVec2::new(gs, gt);
            }
        }
        for (edges, length) in &self.held {
            let mut l = 0.0;
            for &(i, j) in edges {
                let e = uv[i].distance(uv[j]);
                if !(e > 0.0) {
                    return None;
                }
                l += e;
            }
            let r = (l - length) / length;
            f += self.held_weight * r * r;
            let slope = 2.0 * self.held_weight * r / length;
            for &(i, j) in edges {
                let d = uv[i] - uv[j];
                let g = d * (slope / d.length());
                gradient[i] += g;
                gradient[j] -= g;
            }
        }
        Some(f)
    }
}

fn dot(a: &[DVec2], b: &[DVec2]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x.dot(*y)).sum()
}

/// Minimises the normalised L² stretch of `start` against the 3D panel `positions`, with
/// `held` boundary edges kept near their lengths. A start with flipped triangles is first
/// [`untangle`]d; `Ok(None)` when that fails or a 3D triangle is degenerate (the barrier
/// needs an unflipped start).
pub fn refine_least_stretch(
    positions: &[DVec3],
    triangles: &[[u32; 3]],
    start: &[DVec2],
    held: &[(Vec<[u32; 2]>, f64)],
    options: &LeastStretchOptions,
    panel: usize,
) -> Result<Option<LeastStretchResult>, PatternError> {
    let n = positions.len();
    let fail = |reason: String| PatternError::Flattening { panel, reason };
    if start.len() != n {
        return Err(fail("start has the wrong number of points".into()));
    }
    if triangles.iter().flatten().any(|&v| v as usize >= n) {
        return Err(fail("triangle index past the vertex count".into()));
    }
    let frames: Vec<Option<TriangleFrame>> = triangles.iter().map(|t| TriangleFrame::new(t.map(|v| positions[v as usize]))).collect();
    if frames.iter().any(Option::is_none) {
        return Ok(None);
    }
    let Some(start) = untangle(positions, start, triangles) else { return Ok(None) };
    let area3: Vec<f64> = frames.iter().flatten().map(|f| f.area).collect();
    let held: Vec<(Vec<(usize, usize)>, f64)> = held
        .iter()
        .map(|(run, length)| (run.iter().map(|e| (e[0] as usize, e[1] as usize)).collect::<Vec<_>>(), *length))
        .filter(|(run, length)| !run.is_empty() && run.iter().all(|&(i, j)| i != j && i < n && j < n) && *length > 0.0 && length.is_finite())
        .collect();
    let area3_sum: f64 = area3.iter().sum();
    let start_area: f64 = triangles.iter().map(|t| 0.5 * (start[t[1] as usize] - start[t[0] as usize]).perp_dot(start[t[2] as usize] - start[t[0] as usize])).sum();
    let objective = Objective {
        positions,
        triangles,
        area3_sum,
        area3,
        held_weight: options.held_edge_weight / held.len().max(1) as f64,
        held,
        area_ratio: start_area / area3_sum,
        area_weight: options.area_weight,
    };

    // K (the preconditioner), the ARAP matrix, with a vanishing diagonal for definiteness.
    let (mut entries, trace) = dirichlet_entries(triangles, &frames);
    entries.extend((0..n).map(|i| (i, i, 1e-8 * trace / n as f64)));
    let system = SparseSpd::new(n, &entries).map_err(|e| fail(e.to_string()))?;
    let precondition = |g: &[DVec2]| -> Vec<DVec2> {
        let mut rhs: Vec<f64> = g.iter().map(|v| v.x).chain(g.iter().map(|v| v.y)).collect();
        system.solve_many_in_place(&mut rhs, 2);
        (0..n).map(|i| DVec2::new(rhs[i], rhs[n + i])).collect()
    };

    let mut uv = start;
    let mut gradient = vec![DVec2::ZERO; n];
    let Some(mut f) = objective.evaluate(&uv, &mut gradient) else { return Ok(None) };
    let mut history = vec![f];
    let mut pairs: Vec<(Vec<DVec2>, Vec<DVec2>, f64)> = Vec::new(); // (s, y, 1 / yᵀs)
    let mut trial_gradient = vec![DVec2::ZERO; n];
    let mut iterations = 0;
    while iterations < options.max_iterations {
        iterations += 1;
        // Two-loop recursion: direction = −H ∇F.
        let mut q = gradient.clone();
        let mut alphas = Vec::with_capacity(pairs.len());
        for (s, y, rho) in pairs.iter().rev() {
            let alpha = rho * dot(s, &q);
            q.iter_mut().zip(y).for_each(|(qi, yi)| *qi -= *yi * alpha);
            alphas.push(alpha);
        }
        let mut r = precondition(&q);
        if let Some((s, y, _)) = pairs.last() {
            let gamma = dot(s, y) / dot(y, &precondition(y));
            r.iter_mut().for_each(|v| *v *= gamma);
        }
        for ((s, y, rho), alpha) in pairs.iter().zip(alphas.iter().rev()) {
            let beta = rho * dot(y, &r);
            r.iter_mut().zip(s).for_each(|(ri, si)| *ri += *si * (alpha - beta));
        }
        let mut direction: Vec<DVec2> = r.iter().map(|v| -*v).collect();
        let mut slope = dot(&gradient, &direction);
        if !(slope < 0.0) {
            // Not a descent direction (curvature lost): restart from the preconditioned gradient.
            pairs.clear();
            direction = precondition(&gradient).iter().map(|v| -*v).collect();
            slope = dot(&gradient, &direction);
            if !(slope < 0.0) {
                break;
            }
        }
        if pairs.is_empty() {
            // First step: at most 1 % of the panel's size.
            let size = (objective.area3_sum).sqrt();
            let longest = direction.iter().map(|d| d.length()).fold(0.0, f64::max);
            if longest > 0.01 * size {
                let shrink = 0.01 * size / longest;
                direction.iter_mut().for_each(|d| *d *= shrink);
                slope *= shrink;
            }
        }
        let mut step = 1.0;
        let accepted = loop {
            let trial: Vec<DVec2> = uv.iter().zip(&direction).map(|(u, d)| *u + *d * step).collect();
            match objective.evaluate(&trial, &mut trial_gradient) {
                Some(value) if value <= f + 1e-4 * step * slope => break Some((trial, value)),
                _ if step < 1e-12 => break None,
                _ => step *= 0.5,
            }
        };
        let Some((next, value)) = accepted else { break };
        let s: Vec<DVec2> = next.iter().zip(&uv).map(|(a, b)| *a - *b).collect();
        let y: Vec<DVec2> = trial_gradient.iter().zip(&gradient).map(|(a, b)| *a - *b).collect();
        let sy = dot(&s, &y);
        if sy > 1e-300 {
            pairs.push((s, y, 1.0 / sy));
            if pairs.len() > options.memory {
                pairs.remove(0);
            }
        }
        let converged = f - value <= options.relative_tolerance * f;
        uv = next;
        f = value;
        std::mem::swap(&mut gradient, &mut trial_gradient);
        history.push(f);
        if converged || (options.stop_at_stretch > 0.0 && super::stretch::l2_stretch(&uv, positions, triangles).l2_normalised <= options.stop_at_stretch) {
            break;
        }
    }
    Ok(Some(LeastStretchResult { uv, iterations, energy_history: history }))
}

fn double_area(uv: &[DVec2], t: &[u32; 3]) -> f64 {
    (uv[t[1] as usize] - uv[t[0] as usize]).perp_dot(uv[t[2] as usize] - uv[t[0] as usize])
}

/// A pattern with its flipped (or degenerate) triangles repaired, or `None`: the vertices
/// within k rings of them are placed at the average of their neighbours (Tutte's barycentric
/// embedding, which folds nothing inside a convex ring; a boundary vertex at the average of
/// its two boundary neighbours) with everything else held, for k = 0, 1, … 7 until no
/// triangle is flipped. The folds ARAP leaves are a few triangles where the 3D panel
/// crumples, so the repair stays local.
pub fn untangle(positions: &[DVec3], uv: &[DVec2], triangles: &[[u32; 3]]) -> Option<Vec<DVec2>> {
    let flipped = |uv: &[DVec2]| -> Vec<usize> { (0..triangles.len()).filter(|&t| !(double_area(uv, &triangles[t]) > 0.0)).collect() };
    let bad = flipped(uv);
    if bad.is_empty() {
        return Some(uv.to_vec());
    }
    let n = uv.len();
    let mut neighbours: Vec<Vec<u32>> = vec![Vec::new(); n];
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k] as usize, t[(k + 1) % 3]);
            if !neighbours[a].contains(&b) {
                neighbours[a].push(b);
                neighbours[b as usize].push(a as u32);
            }
        }
    }
    // A boundary vertex where the outline runs straight in 3D (its corner angles sum to
    // more than 135°) moves along the outline only: to the mean of its two boundary
    // neighbours, which straightens a fold of the outline itself. Corners stay held.
    let mut boundary_neighbours: Vec<Vec<u32>> = vec![Vec::new(); n];
    for [a, b] in super::seams::boundary_edges(triangles) {
        boundary_neighbours[a as usize].push(b);
        boundary_neighbours[b as usize].push(a);
    }
    let angle_sum = super::curvature::corner_angle_sums(positions, triangles);
    let movable = |v: usize| match boundary_neighbours[v].len() {
        0 => true,
        2 => angle_sum[v] > 135f64.to_radians(),
        _ => false,
    };
    let mut region = vec![false; n];
    bad.iter().flat_map(|&t| triangles[t]).for_each(|v| region[v as usize] = true);
    for _rings in 0..8 {
        // The free vertices: the region grown by one ring; the ring around it stays held.
        let inner = region.clone();
        let grown: Vec<usize> = (0..n).filter(|&v| region[v]).flat_map(|v| neighbours[v].iter().map(|&u| u as usize)).collect();
        grown.into_iter().for_each(|v| region[v] = true);
        let free: Vec<usize> = (0..n).filter(|&v| inner[v] && movable(v)).collect();
        let mut moved = uv.to_vec();
        // Gauss–Seidel on the uniform Laplacian; the regions are tens of vertices.
        for _sweep in 0..500 {
            let mut change: f64 = 0.0;
            for &v in &free {
                let around = if boundary_neighbours[v].is_empty() { &neighbours[v] } else { &boundary_neighbours[v] };
                let mean = around.iter().map(|&u| moved[u as usize]).sum::<DVec2>() / around.len() as f64;
                change = change.max((mean - moved[v]).length_squared());
                moved[v] = mean;
            }
            if change == 0.0 {
                break;
            }
        }
        if flipped(&moved).is_empty() {
            return Some(moved);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2 × 2-quad square in the plane z = 0, its points and triangles.
    fn square() -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let mut p = Vec::new();
        for i in 0..3 {
            for j in 0..3 {
                p.push(DVec3::new(j as f64 * 0.1, i as f64 * 0.1, 0.0));
            }
        }
        let mut t = Vec::new();
        for i in 0..2u32 {
            for j in 0..2u32 {
                let a = i * 3 + j;
                t.push([a, a + 1, a + 4]);
                t.push([a, a + 4, a + 3]);
            }
        }
        (p, t)
    }

    /// The square's own flattening (its points in the plane).
    fn flat(p: &[DVec3]) -> Vec<DVec2> {
        p.iter().map(|q| q.truncate()).collect()
    }

    #[test]
    fn the_gradient_is_the_derivative_of_the_objective() {
        let (p, t) = square();
        let held = [([0u32, 1u32], 0.1), ([1, 2], 0.1)];
        let uv: Vec<DVec2> = p.iter().enumerate().map(|(i, q)| DVec2::new(q.x * 1.1 + 0.003 * (i as f64).sin(), q.y * 0.95 + 0.002 * (i as f64).cos())).collect();
        let area3: Vec<f64> = t.iter().map(|_| 0.005).collect();
        let objective = Objective { positions: &p, triangles: &t, area3_sum: area3.iter().sum(), area3, held: held.iter().map(|&(e, l)| (vec![(e[0] as usize, e[1] as usize)], l)).collect(), held_weight: 5.0, area_ratio: 0.97, area_weight: 30.0 };
        let mut g = vec![DVec2::ZERO; p.len()];
        let f = objective.evaluate(&uv, &mut g).unwrap();
        let mut scratch = g.clone();
        let h = 1e-7;
        for i in 0..p.len() {
            for axis in 0..2 {
                let mut moved = uv.clone();
                moved[i][axis] += h;
                let numeric = (objective.evaluate(&moved, &mut scratch).unwrap() - f) / h;
                assert!((numeric - g[i][axis]).abs() < 1e-4 * (1.0 + numeric.abs()), "vertex {i} axis {axis}: {numeric} vs {}", g[i][axis]);
            }
        }
    }

    #[test]
    fn a_folded_start_is_untangled_and_then_refined() {
        // The centre vertex of the square thrown outside it folds its four triangles over.
        let (p, t) = square();
        let mut uv = flat(&p);
        uv[4] = DVec2::new(0.3, 0.3);
        assert!(t.iter().any(|t| !(double_area(&uv, t) > 0.0)));
        let repaired = untangle(&p, &uv, &t).expect("one interior vertex is always repairable");
        assert!((repaired[4] - DVec2::new(0.1, 0.1)).length() < 1e-9, "{:?}", repaired[4]);
        let result = refine_least_stretch(&p, &t, &uv, &[], &LeastStretchOptions::default(), 0).unwrap().expect("repaired");
        assert!(t.iter().all(|t| double_area(&result.uv, t) > 0.0));
    }

    #[test]
    fn a_fold_of_the_outline_is_straightened_but_a_folded_corner_is_declined() {
        // An edge midpoint of the outline pulled across the square: back onto its edge.
        let (p, t) = square();
        let mut uv = flat(&p);
        uv[1] = DVec2::new(0.1, 0.25);
        assert!(t.iter().any(|t| !(double_area(&uv, t) > 0.0)));
        let repaired = untangle(&p, &uv, &t).expect("an outline fold between two held corners");
        assert!(t.iter().all(|t| double_area(&repaired, t) > 0.0));
        assert!(repaired[1].y.abs() < 1e-9, "{:?}", repaired[1]);
        // A corner (90° in 3D) stays held.
        let mut uv = flat(&p);
        uv[0] = DVec2::new(0.25, 0.25);
        assert!(untangle(&p, &uv, &t).is_none());
        assert!(refine_least_stretch(&p, &t, &uv, &[], &LeastStretchOptions::default(), 0).unwrap().is_none());
    }
}
