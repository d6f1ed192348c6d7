//! Least squares conformal maps (Lévy, Petitjean, Ray, Maillot 2002): the linear start of
//! the flattening.
//!
//! Minimises Σ_t A_t [(J₀₀ − J₁₁)² + (J₀₁ + J₁₀)²], the deviation of every triangle's
//! Jacobian J (see `triangle_frame`) from a similarity, with two vertices pinned. The two
//! pins are a far-apart pair (double sweep from vertex 0), placed at their 3D distance so
//! the result is near true scale; the stretch-minimising refinement fixes the scale anyway.

use glam::{DVec2, DVec3};

use super::triangle_frame::TriangleFrame;
use super::PatternError;
use crate::linalg::SparseSpd;

/// Flattens one panel (3D positions, local triangles) conformally; returns its 2D points.
pub fn flatten_lscm(positions: &[DVec3], triangles: &[[u32; 3]], panel: usize) -> Result<Vec<DVec2>, PatternError> {
    let n = positions.len();
    let fail = |reason: &str| PatternError::Flattening { panel, reason: reason.to_owned() };
    if n < 3 || triangles.is_empty() {
        return Err(fail("fewer than three vertices"));
    }
    let farthest = |from: usize| {
        (0..n).max_by(|&a, &b| positions[a].distance_squared(positions[from]).total_cmp(&positions[b].distance_squared(positions[from]))).unwrap_or(0)
    };
    let pin_a = farthest(0);
    let pin_b = farthest(pin_a);
    if pin_a == pin_b {
        return Err(fail("all vertices coincide"));
    }
    let pinned = [(pin_a, DVec2::ZERO), (pin_b, DVec2::new(positions[pin_a].distance(positions[pin_b]), 0.0))];
    // Variables: u_i at 2i, v_i at 2i+1; free variables are renumbered without the pins.
    let mut free_index = vec![usize::MAX; 2 * n];
    let mut count = 0;
    for i in 0..n {
        if i != pin_a && i != pin_b {
            free_index[2 * i] = count;
            free_index[2 * i + 1] = count + 1;
            count += 2;
        }
    }
    let pinned_value = |var: usize| -> f64 {
        let vertex = var / 2;
        let p = pinned.iter().find(|(i, _)| *i == vertex).map(|(_, p)| *p).unwrap_or(DVec2::ZERO);
        if var % 2 == 0 { p.x } else { p.y }
    };
    let mut entries: Vec<(usize, usize, f64)> = Vec::with_capacity(triangles.len() * 36);
    let mut rhs = vec![0.0; count];
    for t in triangles {
        let corners = t.map(|v| positions[v as usize]);
        let Some(frame) = TriangleFrame::new(corners) else { continue };
        let w = frame.area.sqrt();
        let g = frame.gradients;
        // Row 1: J₀₀ − J₁₁ = Σ u_j g_j.x − v_j g_j.y; row 2: J₀₁ + J₁₀ = Σ u_j g_j.y + v_j g_j.x.
        let rows: [[(usize, f64); 6]; 2] = [0, 1].map(|row| {
            let mut r = [(0, 0.0); 6];
            for j in 0..3 {
                let v = t[j] as usize;
                let (cu, cv) = if row == 0 { (g[j].x, -g[j].y) } else { (g[j].y, g[j].x) };
                r[2 * j] = (2 * v, w * cu);
                r[2 * j + 1] = (2 * v + 1, w * cv);
            }
            r
        });
        for row in &rows {
            for &(a, ca) in row {
                let fa = free_index[a];
                if fa == usize::MAX {
                    continue;
                }
                for &(b, cb) in row {
                    let fb = free_index[b];
                    if fb == usize::MAX {
                        rhs[fa] -= ca * cb * pinned_value(b);
                    } else if fa >= fb {
                        entries.push((fa, fb, ca * cb));
                    }
                }
            }
        }
    }
    // A vanishing Tikhonov term keeps vertices of degenerate-only fans determined.
    for i in 0..count {
        entries.push((i, i, 1e-12));
    }
    let system = SparseSpd::new(count, &entries).map_err(|e| fail(&e.to_string()))?;
    system.solve_in_place(&mut rhs);
    Ok((0..n)
        .map(|i| match pinned.iter().find(|(p, _)| *p == i) {
            Some((_, p)) => *p,
            None => DVec2::new(rhs[free_index[2 * i]], rhs[free_index[2 * i + 1]]),
        })
        .collect())
}
