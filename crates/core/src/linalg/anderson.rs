//! Anderson acceleration of a fixed-point iteration x ← G(x) (Anderson 1965; for the
//! local-global solvers of geometry processing: Peng, Deng, Zhang, Liu 2018).
//!
//! From the last m + 1 iterates' G(x_j) and residuals f_j = G(x_j) − x_j, the next iterate is
//! G(x_k) − Σ_j θ_j ΔG_j with θ = argmin ‖f_k − Σ_j θ_j Δf_j‖, Δ the differences of
//! consecutive entries of the history. The caller keeps it safe: it evaluates its energy at the
//! accelerated point and, where that is not lower than at x_k, takes the plain step G(x_k)
//! instead and calls [`Anderson::reset`]; the plain step of a local-global solver never raises
//! the energy, so the accelerated iteration is monotone too.
//!
//! Notation: `dg`, `df` = the columns ΔG_j, Δf_j (oldest first); m = `memory`.

use std::collections::VecDeque;

/// The history of an Anderson-accelerated iteration.
#[derive(Clone, Debug)]
pub struct Anderson {
    memory: usize,
    dg: VecDeque<Vec<f64>>,
    df: VecDeque<Vec<f64>>,
    last: Option<(Vec<f64>, Vec<f64>)>,
}

impl Anderson {
    /// An accelerator keeping `memory` differences (5 or 6 serve local-global solvers well).
    pub fn new(memory: usize) -> Anderson {
        Anderson { memory, dg: VecDeque::new(), df: VecDeque::new(), last: None }
    }

    /// Forgets the history: the next step is the plain G(x).
    pub fn reset(&mut self) {
        self.dg.clear();
        self.df.clear();
        self.last = None;
    }

    /// The differences in the history (0: the last step returned G(x_k) itself).
    pub fn differences(&self) -> usize {
        self.df.len()
    }

    /// The next iterate from x_k and G(x_k).
    pub fn next(&mut self, x: &[f64], g: &[f64]) -> Vec<f64> {
        let f: Vec<f64> = g.iter().zip(x).map(|(g, x)| g - x).collect();
        if let Some((last_g, last_f)) = self.last.take() {
            if self.df.len() == self.memory {
                self.dg.pop_front();
                self.df.pop_front();
            }
            self.dg.push_back(g.iter().zip(&last_g).map(|(a, b)| a - b).collect());
            self.df.push_back(f.iter().zip(&last_f).map(|(a, b)| a - b).collect());
        }
        let mut next = g.to_vec();
        if let Some(theta) = least_squares(&self.df, &f) {
            for (t, column) in theta.iter().zip(&self.dg) {
                for (n, d) in next.iter_mut().zip(column) {
                    *n -= t * d;
                }
            }
        }
        self.last = Some((g.to_vec(), f));
        next
    }
}

/// θ minimising ‖f − Σ_j θ_j c_j‖ through the normal equations (the columns scaled to unit
/// length first, a relative ridge of 1e-10 against near-dependent columns); `None` when there
/// are no columns or the system is singular.
fn least_squares(columns: &VecDeque<Vec<f64>>, f: &[f64]) -> Option<Vec<f64>> {
    let m = columns.len();
    if m == 0 {
        return None;
    }
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(a, b)| a * b).sum::<f64>();
    let norms: Vec<f64> = columns.iter().map(|c| dot(c, c).sqrt()).collect();
    if norms.iter().any(|&n| !(n > 0.0) || !n.is_finite()) {
        return None;
    }
    let mut a = vec![0.0; m * m];
    let mut b = vec![0.0; m];
    for i in 0..m {
        for j in 0..=i {
            let v = dot(&columns[i], &columns[j]) / (norms[i] * norms[j]);
            a[i * m + j] = v;
            a[j * m + i] = v;
        }
        a[i * m + i] += 1e-10;
        b[i] = dot(&columns[i], f) / norms[i];
    }
    let y = solve_dense(&mut a, &mut b, m)?;
    Some(y.iter().zip(&norms).map(|(y, n)| y / n).collect())
}

/// Gaussian elimination with partial pivoting of the m × m row-major system a y = b.
fn solve_dense(a: &mut [f64], b: &mut [f64], m: usize) -> Option<Vec<f64>> {
    for k in 0..m {
        let pivot = (k..m).max_by(|&i, &j| a[i * m + k].abs().total_cmp(&a[j * m + k].abs()))?;
        if !(a[pivot * m + k].abs() > 1e-14) {
            return None;
        }
        if pivot != k {
            for c in 0..m {
                a.swap(k * m + c, pivot * m + c);
            }
            b.swap(k, pivot);
        }
        for i in k + 1..m {
            let factor = a[i * m + k] / a[k * m + k];
            for c in k..m {
                a[i * m + c] -= factor * a[k * m + c];
            }
            b[i] -= factor * b[k];
        }
    }
    let mut y = vec![0.0; m];
    for k in (0..m).rev() {
        let rest: f64 = (k + 1..m).map(|c| a[k * m + c] * y[c]).sum();
        y[k] = (b[k] - rest) / a[k * m + k];
    }
    y.iter().all(|v| v.is_finite()).then_some(y)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A linear contraction x ← M x + c converges in far fewer accelerated steps than plain
    /// ones, to the same fixed point.
    #[test]
    fn a_linear_contraction_converges_faster_to_the_same_point() {
        let n = 8;
        // M: a slow, symmetric contraction (eigenvalues within 0.8 … 0.97); c: some offset.
        let m = |x: &[f64]| -> Vec<f64> {
            (0..n).map(|i| (0.8 + 0.15 * i as f64 / (n - 1) as f64) * x[i] + 0.01 * x[(i + 1) % n] + 0.01 * x[(i + n - 1) % n] + (i as f64 * 0.37).sin()).collect()
        };
        let run = |accelerate: bool| -> (usize, Vec<f64>) {
            let mut aa = Anderson::new(6);
            let mut x = vec![0.0; n];
            for k in 1..=5000 {
                let g = m(&x);
                let residual: f64 = g.iter().zip(&x).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
                if residual < 1e-10 {
                    return (k, x);
                }
                x = if accelerate { aa.next(&x, &g) } else { g };
            }
            (5000, x)
        };
        let (plain_steps, plain) = run(false);
        let (fast_steps, fast) = run(true);
        assert!(fast_steps * 10 < plain_steps, "accelerated {fast_steps} steps, plain {plain_steps}");
        let gap: f64 = plain.iter().zip(&fast).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(gap < 1e-7, "fixed points {gap} apart");
    }

    #[test]
    fn without_history_or_after_a_reset_the_step_is_plain() {
        let mut aa = Anderson::new(5);
        assert_eq!(aa.next(&[1.0, 2.0], &[3.0, 5.0]), vec![3.0, 5.0]);
        let _ = aa.next(&[3.0, 5.0], &[4.0, 6.0]);
        aa.reset();
        assert_eq!(aa.next(&[4.0, 6.0], &[4.5, 6.5]), vec![4.5, 6.5]);
    }
}
