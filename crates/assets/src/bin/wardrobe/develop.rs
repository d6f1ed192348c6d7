//! Makes a lofted grid panel (nearly) developable, as sewn fabric is: alternately flatten
//! it (LSCM + ARAP, free boundary) and move its 3D shape towards an isometric image of that
//! flat pattern (surface ARAP with the flat triangles as rest shapes: local step, the
//! closest 3×2 orthonormal frame of each triangle; global step, one sparse SPD solve for
//! x, y and z), a weak anchor keeping it near the design and its first rows fixed (the
//! seam it is sewn to); of that move only the part along the vertex normals is kept, then
//! the panel is kept off the skin (`keep_clear` of the caller).
//!
//! Why: a lofted sleeve whose rows turn from the armhole loop to planes across the arm has
//! saddles and cones of 10–20° angle defect under the arm, which no flattening removes:
//! its front half's source pattern had L² stretch 1.0063 (normalised), and the identity
//! transfer's graded patterns are held to the paper's 1.003. Eight rounds: 1.0022, smallest
//! angle 8.6° (twelve rounds: 1.0020 but 6.0°, the cap's long quads shear; keeping the
//! tangential part of the move collapsed columns to 1.4 mm, 1.9°).
//!
//! Grid convention: `grid[r][c]`, the last column at the position of the first (a tube cut
//! open along that column); the 3D unknowns merge the two, the flattening keeps them apart.

use glam::{DMat2, DVec2, DVec3};
use regrade_core::linalg::SparseSpd;
use regrade_core::patterns::arap::{refine_arap, ArapOptions};

use crate::error::WardrobeError;
use crate::flatten::lscm_start;

pub struct Relaxation {
    pub rounds: usize,
    /// Local/global iterations of the surface ARAP per round.
    pub iterations: usize,
    /// Weight of a vertex's pull back to its designed position, against one unit of edge
    /// stiffness.
    pub anchor: f64,
    /// Rows held where they are (0..fixed_rows).
    pub fixed_rows: usize,
}

/// The triangles of the open grid (vertex r·C + c), two per quad.
fn grid_triangles(rows: usize, columns: usize) -> Vec<[u32; 3]> {
    let id = |r: usize, c: usize| (r * columns + c) as u32;
    let mut triangles = Vec::with_capacity(2 * (rows - 1) * (columns - 1));
    for r in 0..rows - 1 {
        for c in 0..columns - 1 {
            triangles.push([id(r, c), id(r + 1, c), id(r + 1, c + 1)]);
            triangles.push([id(r, c), id(r + 1, c + 1), id(r, c + 1)]);
        }
    }
    triangles
}

/// The free boundary flattening of the open grid.
fn flatten(points: &[DVec3], triangles: &[[u32; 3]]) -> Result<Vec<DVec2>, WardrobeError> {
    let start = lscm_start(points, triangles, 0)?;
    let options = ArapOptions { max_iterations: 100, relative_tolerance: 1e-9, held_edge_weight: 0.0, bend_weight: 0.0, straight_bend_factor: 1.0, accelerate: false };
    Ok(refine_arap(points, triangles, &start, &[], &options, 0)?.uv)
}

/// The 3×2 matrix with orthonormal columns nearest to S = [s0 s1]: S (SᵀS)^(−1/2).
fn nearest_frame(s0: DVec3, s1: DVec3) -> (DVec3, DVec3) {
    let m = DMat2::from_cols(DVec2::new(s0.dot(s0), s0.dot(s1)), DVec2::new(s0.dot(s1), s1.dot(s1)));
    let det = m.determinant();
    if !(det > 1e-30) {
        let x = s0.normalize_or_zero();
        let y = (s1 - x * x.dot(s1)).normalize_or_zero();
        return (x, y);
    }
    // √M = (M + √det I) / √(tr M + 2√det) for a 2×2 SPD matrix.
    let root_det = det.sqrt();
    let root = (m + DMat2::IDENTITY * root_det) * (1.0 / (m.x_axis.x + m.y_axis.y + 2.0 * root_det).sqrt());
    let inverse = root.inverse();
    (s0 * inverse.x_axis.x + s1 * inverse.x_axis.y, s0 * inverse.y_axis.x + s1 * inverse.y_axis.y)
}

/// Cotangent weight of the corner opposite each edge (k → k+1) of a flat triangle, kept
/// positive (an obtuse corner would make the system indefinite).
fn cotangent_weights(q: [DVec2; 3]) -> [f64; 3] {
    let mut w = [0.0; 3];
    for (k, weight) in w.iter_mut().enumerate() {
        let (a, b, o) = (q[k], q[(k + 1) % 3], q[(k + 2) % 3]);
        let (u, v) = (a - o, b - o);
        *weight = (0.5 * u.dot(v) / u.perp_dot(v).abs().max(1e-18)).max(1e-3);
    }
    w
}

/// Unit normals of the merged vertices (`count` of them, `merged` of an open vertex),
/// area-weighted; only their line matters.
fn vertex_normals(open: &[DVec3], triangles: &[[u32; 3]], count: usize, merged: &dyn Fn(u32) -> usize) -> Vec<DVec3> {
    regrade_core::mesh::normal_sums(open, triangles, count, merged).into_iter().map(|n| n.normalize_or_zero()).collect()
}

/// Relaxes `grid` in place; `keep_clear` runs after every round.
pub fn relax(grid: &mut [Vec<DVec3>], options: &Relaxation, keep_clear: &mut dyn FnMut(&mut [Vec<DVec3>])) -> Result<(), WardrobeError> {
    let rows = grid.len();
    let columns = grid.first().map_or(0, |r| r.len());
    if rows < 2 || columns < 3 || options.fixed_rows == 0 {
        return Ok(());
    }
    let wrap = columns - 1;
    let merged = |r: usize, c: usize| r * wrap + c % wrap;
    let triangles = grid_triangles(rows, columns);
    // The merged vertices' positions (the last column is the first).
    let merged_points = |grid: &[Vec<DVec3>]| -> Vec<DVec3> { (0..rows * wrap).map(|i| grid[i / wrap][i % wrap]).collect() };
    let designed = merged_points(grid);
    let free_from = options.fixed_rows * wrap;
    let n = rows * wrap - free_from;
    for _ in 0..options.rounds {
        let open: Vec<DVec3> = grid.iter().flatten().copied().collect();
        let uv = flatten(&open, &triangles)?;
        let mut p = merged_points(grid);
        // The open vertex r·C + c as a merged unknown.
        let unknown = |v: u32| merged(v as usize / columns, v as usize % columns);
        let weights: Vec<[f64; 3]> = triangles.iter().map(|t| cotangent_weights(t.map(|v| uv[v as usize]))).collect();
        let mut entries = Vec::with_capacity(triangles.len() * 9 + n);
        for (t, w) in triangles.iter().zip(&weights) {
            for k in 0..3 {
                let (i, j) = (unknown(t[k]), unknown(t[(k + 1) % 3]));
                for (a, b) in [(i, j), (j, i)] {
                    if a >= free_from {
                        entries.push((a - free_from, a - free_from, w[k]));
                        if b >= free_from {
                            entries.push((a - free_from, b - free_from, -w[k]));
                        }
                    }
                }
            }
        }
        for i in 0..n {
            entries.push((i, i, options.anchor));
        }
        let matrix = SparseSpd::new(n, &entries).map_err(|e| WardrobeError::Design { garment: "sleeve".into(), reason: format!("relaxation: {e}") })?;
        for _ in 0..options.iterations {
            let mut rhs = vec![0.0; 3 * n];
            for i in 0..n {
                let d = designed[free_from + i] * options.anchor;
                rhs[i] += d.x;
                rhs[n + i] += d.y;
                rhs[2 * n + i] += d.z;
            }
            for (t, w) in triangles.iter().zip(&weights) {
                let q = t.map(|v| uv[v as usize]);
                let ids = t.map(unknown);
                let (mut s0, mut s1) = (DVec3::ZERO, DVec3::ZERO);
                for k in 0..3 {
                    let (a, b) = (k, (k + 1) % 3);
                    let (dp, dq) = (p[ids[a]] - p[ids[b]], q[a] - q[b]);
                    s0 += dp * (w[k] * dq.x);
                    s1 += dp * (w[k] * dq.y);
                }
                let (r0, r1) = nearest_frame(s0, s1);
                for k in 0..3 {
                    let (a, b) = (k, (k + 1) % 3);
                    let dq = q[a] - q[b];
                    let rotated = (r0 * dq.x + r1 * dq.y) * w[k];
                    for (i, j, sign) in [(ids[a], ids[b], 1.0), (ids[b], ids[a], -1.0)] {
                        if i < free_from {
                            continue;
                        }
                        let mut add = rotated * sign;
                        if j < free_from {
                            add += p[j] * w[k];
                        }
                        rhs[i - free_from] += add.x;
                        rhs[n + i - free_from] += add.y;
                        rhs[2 * n + i - free_from] += add.z;
                    }
                }
            }
            matrix.solve_many_in_place(&mut rhs, 3);
            for i in 0..n {
                p[free_from + i] = DVec3::new(rhs[i], rhs[n + i], rhs[2 * n + i]);
            }
        }
        // Only the motion across the surface is kept: sliding along it would shear the grid
        // (the cap's columns, 3 mm apart over rows 25 mm apart, collapsed into slivers).
        let normals = vertex_normals(&open, &triangles, rows * wrap, &unknown);
        for (r, row) in grid.iter_mut().enumerate().skip(options.fixed_rows) {
            for (c, point) in row.iter_mut().enumerate() {
                let (old, normal) = (open[r * columns + c], normals[merged(r, c)]);
                *point = old + normal * normal.dot(p[merged(r, c)] - old);
            }
        }
        keep_clear(grid);
    }
    Ok(())
}
