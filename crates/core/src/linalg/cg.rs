//! Jacobi-preconditioned conjugate gradients from a warm start: the paper's solver of the
//! global step. Each iteration lowers the quadratic from its warm start, so the energy of the
//! local/global iteration still never rises.

use super::SystemPattern;

/// Preconditioned CG from the warm start in `x`. Returns the iteration count.
pub fn conjugate_gradient(
    pattern: &SystemPattern,
    values: &[f64],
    inverse_diagonal: &[f64],
    b: &[f64],
    x: &mut [f64],
    relative_tolerance: f64,
    max_iterations: usize,
) -> usize {
    let n = b.len();
    let mut r = vec![0.0; n];
    pattern.multiply(values, x, &mut r);
    for i in 0..n {
        r[i] = b[i] - r[i];
    }
    let b_norm = b.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-300);
    let mut z: Vec<f64> = r.iter().zip(inverse_diagonal).map(|(r, d)| r * d).collect();
    let mut p = z.clone();
    let mut rz: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
    let mut ap = vec![0.0; n];
    for it in 0..max_iterations {
        let r_norm = r.iter().map(|v| v * v).sum::<f64>().sqrt();
        if r_norm <= relative_tolerance * b_norm {
            return it;
        }
        pattern.multiply(values, &p, &mut ap);
        let pap: f64 = p.iter().zip(&ap).map(|(a, b)| a * b).sum();
        if !(pap > 0.0) {
            return it;
        }
        let alpha = rz / pap;
        for i in 0..n {
            x[i] += alpha * p[i];
            r[i] -= alpha * ap[i];
        }
        for i in 0..n {
            z[i] = r[i] * inverse_diagonal[i];
        }
        let rz_new: f64 = r.iter().zip(&z).map(|(a, b)| a * b).sum();
        let beta = rz_new / rz;
        rz = rz_new;
        for i in 0..n {
            p[i] = z[i] + beta * p[i];
        }
    }
    max_iterations
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::{SolverKind, SpdSolver};
    use glam::{DMat3, DVec3};

    /// A small random SPD system on a triangle strip: Cholesky and CG agree with A x = b.
    #[test]
    fn cholesky_and_cg_solve_the_same_system() {
        let n = 30;
        let triangles: Vec<[u32; 3]> = (0..n as u32 - 2).map(|i| [i, i + 1, i + 2]).collect();
        let pattern = SystemPattern::new(n, &triangles);
        let mut values = vec![0.0; pattern.nonzeros()];
        for (t, tri) in triangles.iter().enumerate() {
            for e in 0..3 {
                let (i, j) = (tri[e], tri[(e + 1) % 3]);
                pattern.add_off_diagonal(&mut values, t, e, i, j, -1.0);
                let d = DMat3::IDENTITY;
                pattern.add_diagonal_block(&mut values, i as usize, &d);
                pattern.add_diagonal_block(&mut values, j as usize, &d);
            }
        }
        for j in 0..n {
            let m = DMat3::from_cols(DVec3::new(0.5, 0.1, 0.0), DVec3::new(0.1, 0.3, 0.05), DVec3::new(0.0, 0.05, 0.2));
            pattern.add_diagonal_block(&mut values, j, &m);
        }
        let b: Vec<f64> = (0..3 * n).map(|i| ((i * 37 % 11) as f64) - 5.0).collect();
        let mut chol = SpdSolver::new(&pattern, SolverKind::Cholesky);
        chol.set_matrix(&pattern, values.clone()).unwrap();
        let mut x1 = vec![0.0; 3 * n];
        chol.solve(&pattern, &b, &mut x1).unwrap();
        let mut ax = vec![0.0; 3 * n];
        pattern.multiply(&values, &x1, &mut ax);
        let res: f64 = ax.iter().zip(&b).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
        assert!(res < 1e-9, "residual {res}");
        let mut cg = SpdSolver::new(&pattern, SolverKind::ConjugateGradient { relative_tolerance: 1e-12, max_iterations: 1000 });
        cg.set_matrix(&pattern, values).unwrap();
        let mut x2 = vec![0.0; 3 * n];
        cg.solve(&pattern, &b, &mut x2).unwrap();
        let diff: f64 = x1.iter().zip(&x2).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(diff < 1e-8, "diff {diff}");
    }
}
