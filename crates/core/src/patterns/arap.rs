//! As-rigid-as-possible parameterisation (Liu, Zhang, Xu, Gotsman, Gortler 2008): the
//! stretch-minimising refinement of a panel's flattening.
//!
//! Minimises E = Σ_t A_t ‖J_t − R_t‖²_F over the 2D points and per-triangle rotations R_t,
//! alternating a local step (R_t = the rotation nearest to J_t, closed form in 2D) and a
//! global step (one sparse SPD solve with a matrix that never changes: factorised once).
//! Notation: J_t = Σ_j u_j g_jᵀ (`triangle_frame`), K_t[j][k] = A_t g_j·g_k.
//! One vertex is held by a weak spring to its start position, which fixes the translation
//! without biasing the shape (E is translation invariant).
//!
//! Held edges (beyond Liu et al.): seam edges whose pattern length must equal their 3D
//! length, so that the two sides of a seam, flattened in different panels, have the same
//! length and can be sewn together. Each adds w_e |u_i − u_j − ℓ_e d_e|² with ℓ_e the 3D
//! length and d_e the current direction (a local step like R_t's), w_e =
//! `held_edge_weight` × the mean triangle stiffness, so the matrix still never changes.
//!
//! Outline bends (beyond Liu et al.; [`Bend`], `bend_weight`): along a panel's outline, away
//! from its corners, w_b |u_a − 2u_b + u_c − R_t d_b|², d_b the source outline's edges at b
//! under the garment's strain and at their held lengths, R_t the rotation of the triangle on
//! edge (a, b) from the local step. A quadratic term with a constant matrix again; the
//! outline keeps the source's turning and the ripples of the 3D result stay out of it
//! (docs/decisions/0026-fair-outlines-by-held-bends.md). The local step does not minimise the
//! bend terms over R_t, so the energy may rise slightly between iterations.
//!
//! The iteration is Anderson-accelerated (`linalg::anderson`; Peng et al. 2018): each step
//! takes the accelerated point where it lowers the energy, the plain local-global step
//! otherwise, and stops when the energy falls by less than `relative_tolerance` in a step.

use glam::{DMat2, DVec2, DVec3};

use super::triangle_frame::{dirichlet_entries, TriangleFrame};
use super::PatternError;
use crate::linalg::{Anderson, SparseSpd};

/// Differences kept by the Anderson acceleration of the iteration.
const ANDERSON_MEMORY: usize = 5;

/// A bend of a panel's outline held to its source's (beyond Liu et al.): three consecutive
/// boundary vertices a, b, c and the second difference u_a − 2u_b + u_c they should have in
/// the rest frame of `triangle` (one touching b); the term is w_b |u_a − 2u_b + u_c − R_t d|²
/// with R_t that triangle's current rotation, so the outline keeps the source's turning,
/// scaled by the grading, instead of taking up ripples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bend {
    pub vertices: [u32; 3],
    pub triangle: u32,
    pub target: DVec2,
    /// This bend's weight relative to `bend_weight`.
    pub weight: f64,
}

/// Options of the refinement.
#[derive(Clone, Copy, Debug)]
pub struct ArapOptions {
    pub max_iterations: usize,
    /// Stop when the energy decreases by less than this fraction in one iteration.
    pub relative_tolerance: f64,
    /// Weight of the held edges' length term, relative to one triangle's stiffness
    /// (docs/decisions/0017-patterns-graded-relative-to-the-source.md).
    pub held_edge_weight: f64,
    /// Weight of the outline bends ([`Bend`]), on the same scale as `held_edge_weight`; 0 = none.
    pub bend_weight: f64,
    /// How much more a bend weighs inside a straight run of the source outline (between its
    /// corners, within `fairness::STRAIGHT` of its chord): straight seams stay straight.
    pub straight_bend_factor: f64,
    /// Anderson acceleration of the iteration (off: the plain local-global iteration).
    pub accelerate: bool,
}

impl Default for ArapOptions {
    fn default() -> Self {
        Self { max_iterations: 200, relative_tolerance: 1e-7, held_edge_weight: 1500.0, bend_weight: 30.0, straight_bend_factor: 10.0, accelerate: true }
    }
}

/// The result of the refinement.
#[derive(Clone, Debug)]
pub struct ArapResult {
    pub uv: Vec<DVec2>,
    pub iterations: usize,
    pub energy: f64,
}

/// The rotation nearest to a 2×2 matrix (polar decomposition; reflections are excluded).
pub(crate) fn nearest_rotation(j: DMat2) -> DMat2 {
    // J = [[a, b], [c, d]] (column-major in glam: x_axis = (a, c), y_axis = (b, d)).
    let (a, c, b, d) = (j.x_axis.x, j.x_axis.y, j.y_axis.x, j.y_axis.y);
    let angle = (c - b).atan2(a + d);
    DMat2::from_angle(angle)
}

/// [`nearest_rotation`] without trigonometry: R = [[cos, −sin], [sin, cos]] with (cos, sin)
/// ∝ (a + d, c − b), the identity for J = 0. Equal to it within rounding; the plain iteration
/// keeps the other, whose results the wardrobe's shipped assets are made from bit for bit.
fn nearest_rotation_normalised(j: DMat2) -> DMat2 {
    let (a, c, b, d) = (j.x_axis.x, j.x_axis.y, j.y_axis.x, j.y_axis.y);
    let (cos, sin) = (a + d, c - b);
    // Jacobian entries are of order 1: no overflow to guard against, as hypot would.
    let length = (cos * cos + sin * sin).sqrt();
    if !(length > 0.0) || !length.is_finite() {
        return DMat2::IDENTITY;
    }
    DMat2::from_cols(DVec2::new(cos, sin) / length, DVec2::new(-sin, cos) / length)
}

fn jacobian(frame: &TriangleFrame, uv: [DVec2; 3]) -> DMat2 {
    // J = Σ_j u_j g_jᵀ: column c of J is Σ_j u_j g_j[c].
    let col = |c: usize| (0..3).map(|j| uv[j] * frame.gradients[j][c]).sum::<DVec2>();
    DMat2::from_cols(col(0), col(1))
}

/// Refines `start` (one 2D point per panel vertex) towards an isometry of the 3D panel.
pub fn refine_arap(
    positions: &[DVec3],
    triangles: &[[u32; 3]],
    start: &[DVec2],
    held_edges: &[[u32; 2]],
    options: &ArapOptions,
    panel: usize,
) -> Result<ArapResult, PatternError> {
    let frames: Vec<Option<TriangleFrame>> = triangles.iter().map(|t| TriangleFrame::new(t.map(|v| positions[v as usize]))).collect();
    let held: Vec<(usize, usize, f64)> = held_edges
        .iter()
        .filter(|e| (e[0] as usize) < positions.len() && (e[1] as usize) < positions.len() && e[0] != e[1])
        .map(|e| (e[0] as usize, e[1] as usize, positions[e[0] as usize].distance(positions[e[1] as usize])))
        .collect();
    refine(positions.len(), &frames, triangles, start, &held, &[], options, panel)
}

/// Refines `start` towards given 2D rest shapes of the triangles (`rest[t]`: the corners of
/// triangle t, in any placement and either orientation) instead of the 3D panel's own: the
/// pattern closest to those shapes. `held_edges` are held at the lengths given with them.
pub fn refine_arap_to_shapes(
    rest: &[[DVec2; 3]],
    triangles: &[[u32; 3]],
    start: &[DVec2],
    held_edges: &[([u32; 2], f64)],
    bends: &[Bend],
    options: &ArapOptions,
    panel: usize,
) -> Result<ArapResult, PatternError> {
    if rest.len() != triangles.len() {
        return Err(PatternError::Flattening { panel, reason: "one rest shape per triangle is needed".into() });
    }
    let frames: Vec<Option<TriangleFrame>> = rest.iter().map(|&r| TriangleFrame::from_rest(r)).collect();
    let held: Vec<(usize, usize, f64)> = held_edges
        .iter()
        .map(|&(e, length)| (e[0] as usize, e[1] as usize, length))
        .filter(|&(i, j, length)| i != j && i < start.len() && j < start.len() && length.is_finite())
        .collect();
    let bends: Vec<Bend> = bends
        .iter()
        .copied()
        .filter(|b| b.vertices.iter().all(|&v| (v as usize) < start.len()) && (b.triangle as usize) < triangles.len() && b.target.is_finite() && b.weight.is_finite() && b.weight >= 0.0)
        .collect();
    refine(start.len(), &frames, triangles, start, &held, &bends, options, panel)
}

fn refine(
    n: usize,
    frames: &[Option<TriangleFrame>],
    triangles: &[[u32; 3]],
    start: &[DVec2],
    held: &[(usize, usize, f64)],
    bends: &[Bend],
    options: &ArapOptions,
    panel: usize,
) -> Result<ArapResult, PatternError> {
    let fail = |reason: String| PatternError::Flattening { panel, reason };
    if start.len() != n {
        return Err(fail("start has the wrong number of points".into()));
    }
    let (mut entries, diagonal_scale) = dirichlet_entries(triangles, frames);
    let anchor_weight = 1e-6 * diagonal_scale / n as f64;
    entries.push((0, 0, anchor_weight));
    // Held edges: 3D length and weight; a triangle's stiffness is about diagonal/(3 · count).
    let edge_weight = options.held_edge_weight * diagonal_scale / (3.0 * triangles.len().max(1) as f64);
    for &(i, j, _) in held {
        entries.extend([(i, i, edge_weight), (j, j, edge_weight), (i, j, -edge_weight), (j, i, -edge_weight)]);
    }
    // Bends: w (u_a − 2u_b + u_c)², the second-difference stencil (1, −2, 1) squared.
    let bend_weight = options.bend_weight * diagonal_scale / (3.0 * triangles.len().max(1) as f64);
    const STENCIL: [f64; 3] = [1.0, -2.0, 1.0];
    for b in bends {
        for (k, &vk) in b.vertices.iter().enumerate() {
            for (l, &vl) in b.vertices.iter().enumerate() {
                entries.push((vk as usize, vl as usize, bend_weight * b.weight * STENCIL[k] * STENCIL[l]));
            }
        }
    }
    // Vertices only in degenerate triangles keep their start through a vanishing spring.
    for i in 0..n {
        entries.push((i, i, 1e-14 * diagonal_scale / n as f64));
    }
    let system = SparseSpd::new(n, &entries).map_err(|e| fail(e.to_string()))?;
    let anchor = start[0];

    let mut uv = start.to_vec();
    let edge_energy = |uv: &[DVec2]| -> f64 {
        held.iter().map(|&(i, j, length)| edge_weight * ((uv[i] - uv[j]).length() - length).powi(2)).sum()
    };
    let second_difference = |uv: &[DVec2], b: &Bend| -> DVec2 { b.vertices.iter().zip(STENCIL).map(|(&v, s)| uv[v as usize] * s).sum() };
    let bend_energy = |uv: &[DVec2], rotations: &[DMat2]| -> f64 {
        bends.iter().map(|b| bend_weight * b.weight * (second_difference(uv, b) - rotations[b.triangle as usize] * b.target).length_squared()).sum()
    };
    // The local step and the energy at uv, each triangle's Jacobian taken once.
    let local_step = |uv: &[DVec2]| -> (Vec<DMat2>, f64) {
        let mut shape_energy = 0.0;
        let rotations = triangles
            .iter()
            .zip(frames)
            .map(|(t, f)| {
                let Some(f) = f else { return DMat2::IDENTITY };
                let j = jacobian(f, t.map(|v| uv[v as usize]));
                let r = if options.accelerate { nearest_rotation_normalised(j) } else { nearest_rotation(j) };
                let d = j - r;
                shape_energy += f.area * (d.x_axis.length_squared() + d.y_axis.length_squared());
                r
            })
            .collect::<Vec<DMat2>>();
        let energy = edge_energy(uv) + bend_energy(uv, &rotations) + shape_energy;
        (rotations, energy)
    };
    let unpack = |x: &[f64]| -> Vec<DVec2> { (0..n).map(|i| DVec2::new(x[i], x[n + i])).collect() };
    let (mut rotations, mut energy) = local_step(&uv);
    let mut iterations = 0;
    let mut x: Vec<f64> = uv.iter().map(|p| p.x).chain(uv.iter().map(|p| p.y)).collect();
    let mut rhs = vec![0.0; 2 * n];
    let mut anderson = Anderson::new(ANDERSON_MEMORY);
    while iterations < options.max_iterations {
        iterations += 1;
        rhs.iter_mut().for_each(|x| *x = 0.0);
        for ((t, frame), r) in triangles.iter().zip(frames).zip(&rotations) {
            let Some(frame) = frame else { continue };
            for k in 0..3 {
                // b_k = A_t R g_k, for the u (first n) and v (last n) right-hand sides.
                let b = *r * frame.gradients[k] * frame.area;
                rhs[t[k] as usize] += b.x;
                rhs[n + t[k] as usize] += b.y;
            }
        }
        for &(i, j, length) in held {
            let d = (uv[i] - uv[j]).normalize_or(DVec2::X) * (edge_weight * length);
            rhs[i] += d.x;
            rhs[n + i] += d.y;
            rhs[j] -= d.x;
            rhs[n + j] -= d.y;
        }
        for b in bends {
            let d = rotations[b.triangle as usize] * b.target * (bend_weight * b.weight);
            for (&v, s) in b.vertices.iter().zip(STENCIL) {
                rhs[v as usize] += s * d.x;
                rhs[n + v as usize] += s * d.y;
            }
        }
        rhs[0] += anchor_weight * anchor.x;
        rhs[n] += anchor_weight * anchor.y;
        for i in 0..n {
            let spring = 1e-14 * diagonal_scale / n as f64;
            rhs[i] += spring * uv[i].x;
            rhs[n + i] += spring * uv[i].y;
        }
        system.solve_many_in_place(&mut rhs, 2);
        // rhs is now G(x), the plain local-global step. The accelerated point (where there is a
        // history to accelerate with) is taken where it lowers the energy, G(x) otherwise; the
        // history starts again after a rejected point or a step that raised the energy
        // (linalg::anderson). G(x) is evaluated once either way.
        let accelerated = options.accelerate.then(|| anderson.next(&x, &rhs)).filter(|_| anderson.differences() > 0);
        let tried = accelerated.is_some();
        let taken = accelerated.and_then(|a| {
            let candidate = unpack(&a);
            let (r, e) = local_step(&candidate);
            (e < energy).then_some((a, candidate, r, e))
        });
        let next = match taken {
            Some((a, candidate, r, e)) => {
                x = a;
                uv = candidate;
                rotations = r;
                e
            }
            None => {
                x.copy_from_slice(&rhs);
                uv = unpack(&x);
                let (r, e) = local_step(&uv);
                if tried || !(e < energy) {
                    anderson.reset();
                }
                rotations = r;
                e
            }
        };
        let converged = (energy - next) <= options.relative_tolerance * energy.max(1e-300);
        energy = next;
        if converged {
            break;
        }
    }
    Ok(ArapResult { uv, iterations, energy })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cap of a sphere (not developable), flattened from its plan view with its outline held
    /// at its 3D lengths as seams are: the refinement stops at the minimum of its energy
    /// before its iteration cap (the plain local-global iteration, `accelerate` off, crawls
    /// towards it through the stiff held edges and is still far from it at the cap).
    #[test]
    fn the_refinement_stops_at_the_minimum_before_its_cap() {
        let cells = 24;
        let (grid, triangles) = crate::test_support::grid(cells, cells);
        let positions: Vec<DVec3> = grid
            .iter()
            .map(|p| {
                let (x, y) = (2.0 * p.x / cells as f64 - 1.0, 2.0 * p.y / cells as f64 - 1.0);
                DVec3::new(x, y, (4.0 - x * x - y * y).sqrt())
            })
            .collect();
        let start: Vec<DVec2> = positions.iter().map(|p| DVec2::new(p.x, p.y)).collect();
        let on_outline = |v: u32| {
            let (x, y) = (v as usize % (cells + 1), v as usize / (cells + 1));
            x == 0 || y == 0 || x == cells || y == cells
        };
        let held: Vec<[u32; 2]> =
            triangles.iter().flat_map(|t| [[t[0], t[1]], [t[1], t[2]], [t[2], t[0]]]).filter(|e| on_outline(e[0]) && on_outline(e[1]) && e[0].abs_diff(e[1]) != (cells + 2) as u32).collect();
        let run = |max_iterations: usize, relative_tolerance: f64| {
            let options = ArapOptions { max_iterations, relative_tolerance, ..ArapOptions::default() };
            refine_arap(&positions, &triangles, &start, &held, &options, 0).expect("the cap flattens")
        };
        let default = run(ArapOptions::default().max_iterations, ArapOptions::default().relative_tolerance);
        let converged = run(20000, 1e-14);
        let gap = default.uv.iter().zip(&converged.uv).map(|(a, b)| a.distance(*b)).fold(0.0, f64::max);
        assert!(default.iterations < ArapOptions::default().max_iterations, "{} iterations", default.iterations);
        assert!(default.energy <= converged.energy * (1.0 + 2e-3), "energy {} against {} at convergence", default.energy, converged.energy);
        assert!(gap < 2e-3, "{gap} from the converged flattening");
    }

    #[test]
    fn nearest_rotation_of_a_scaled_rotation_is_the_rotation() {
        let r = DMat2::from_angle(0.7);
        for got in [nearest_rotation(r * 2.5), nearest_rotation_normalised(r * 2.5)] {
            assert!((got.x_axis - r.x_axis).length() < 1e-12 && (got.y_axis - r.y_axis).length() < 1e-12);
        }
        // A shear and a reflection-free squash: both forms agree.
        let j = DMat2::from_cols(DVec2::new(1.3, -0.2), DVec2::new(0.7, 0.4));
        let (a, b) = (nearest_rotation(j), nearest_rotation_normalised(j));
        assert!((a.x_axis - b.x_axis).length() < 1e-14 && (a.y_axis - b.y_axis).length() < 1e-14);
        assert_eq!(nearest_rotation_normalised(DMat2::ZERO), DMat2::IDENTITY);
    }
}
