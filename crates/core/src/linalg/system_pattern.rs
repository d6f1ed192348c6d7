//! The sparsity pattern of a mesh's 3n × 3n system (unknowns interleaved x₀ y₀ z₀ x₁ …):
//! A = K ⊗ I₃ + blockdiag(Q_v) + ε I, K coupling the vertices that share a triangle. The
//! off-diagonal 3×3 blocks are stored in full (explicit zeros off their diagonal), so the
//! three unknowns of a vertex have identical columns, which the supernodal factorisation
//! exploits; the diagonal blocks are stored as their upper triangles.
//!
//! Notation: `neighbours_below[j]` = vertices i < j sharing a triangle with j; `values` = the
//! upper triangle of A in compressed sparse columns.

use faer::sparse::SymbolicSparseColMat;
use glam::{DMat3, DVec3};

/// Sparsity pattern of A and its assembly offsets.
pub struct SystemPattern {
    pub vertex_count: usize,
    neighbours_below: Vec<Vec<u32>>,
    pub(super) col_ptr: Vec<usize>,
    pub(super) row_idx: Vec<usize>,
    /// For each triangle edge (0-1, 1-2, 2-0): index of the smaller vertex in the larger
    /// vertex's `neighbours_below`.
    edge_slots: Vec<[u32; 3]>,
}

impl SystemPattern {
    pub fn new(vertex_count: usize, triangles: &[[u32; 3]]) -> SystemPattern {
        let mut neighbours_below: Vec<Vec<u32>> = vec![Vec::new(); vertex_count];
        for t in triangles {
            for e in 0..3 {
                let (a, b) = (t[e], t[(e + 1) % 3]);
                let (i, j) = (a.min(b), a.max(b));
                if i != j {
                    neighbours_below[j as usize].push(i);
                }
            }
        }
        for list in &mut neighbours_below {
            list.sort_unstable();
            list.dedup();
        }
        let mut col_ptr = Vec::with_capacity(3 * vertex_count + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for j in 0..vertex_count {
            for b in 0..3 {
                for &i in &neighbours_below[j] {
                    for a in 0..3 {
                        row_idx.push(3 * i as usize + a);
                    }
                }
                for a in 0..=b {
                    row_idx.push(3 * j + a);
                }
                col_ptr.push(row_idx.len());
            }
        }
        let edge_slots = triangles
            .iter()
            .map(|t| {
                let mut slots = [0u32; 3];
                for e in 0..3 {
                    let (a, b) = (t[e], t[(e + 1) % 3]);
                    let (i, j) = (a.min(b), a.max(b));
                    slots[e] = neighbours_below[j as usize].binary_search(&i).unwrap_or(0) as u32;
                }
                slots
            })
            .collect();
        SystemPattern { vertex_count, neighbours_below, col_ptr, row_idx, edge_slots }
    }

    pub fn dofs(&self) -> usize {
        3 * self.vertex_count
    }

    pub fn nonzeros(&self) -> usize {
        self.row_idx.len()
    }

    #[inline]
    fn diagonal_offset(&self, j: usize, a: usize, b: usize) -> usize {
        self.col_ptr[3 * j + b] + 3 * self.neighbours_below[j].len() + a
    }

    /// Adds (weight · I₃) coupling between vertices i ≠ j (both orders implied).
    #[inline]
    pub fn add_off_diagonal(&self, values: &mut [f64], t: usize, edge: usize, i: u32, j: u32, weight: f64) {
        let (lo, hi) = (i.min(j) as usize, i.max(j) as usize);
        let slot = self.edge_slots[t][edge] as usize;
        for k in 0..3 {
            let offset = self.col_ptr[3 * hi + k] + 3 * slot + k;
            values[offset] += weight;
            debug_assert_eq!(self.row_idx[offset], 3 * lo + k);
        }
    }

    /// Adds a general 3×3 coupling block M between mesh neighbours i ≠ j (energy-wise the
    /// pair (i, j) gets M and (j, i) gets Mᵀ); ignored for non-neighbours.
    pub fn add_off_diagonal_block(&self, values: &mut [f64], i: u32, j: u32, m: &DMat3) {
        if i == j {
            return;
        }
        let (lo, hi, m) = if i < j { (i as usize, j as usize, *m) } else { (j as usize, i as usize, m.transpose()) };
        let Ok(slot) = self.neighbours_below[hi].binary_search(&(lo as u32)) else { return };
        for b in 0..3 {
            for a in 0..3 {
                values[self.col_ptr[3 * hi + b] + 3 * slot + a] += m.col(b)[a];
            }
        }
    }

    /// Adds a symmetric 3×3 block on vertex j's diagonal.
    #[inline]
    pub fn add_diagonal_block(&self, values: &mut [f64], j: usize, m: &DMat3) {
        for b in 0..3 {
            for a in 0..=b {
                values[self.diagonal_offset(j, a, b)] += m.col(b)[a];
            }
        }
    }

    /// y = A x for the symmetric matrix stored as its upper triangle.
    pub fn multiply(&self, values: &[f64], x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for c in 0..self.dofs() {
            let xc = x[c];
            let mut acc = 0.0;
            for k in self.col_ptr[c]..self.col_ptr[c + 1] {
                let r = self.row_idx[k];
                let v = values[k];
                y[r] += v * xc;
                if r != c {
                    acc += v * x[r];
                }
            }
            y[c] += acc;
        }
    }

    /// Diagonal of A.
    pub fn diagonal(&self, values: &[f64]) -> Vec<f64> {
        (0..self.dofs()).map(|c| values[self.col_ptr[c + 1] - 1]).collect()
    }

    pub(super) fn symbolic(&self) -> SymbolicSparseColMat<usize> {
        SymbolicSparseColMat::new_checked(self.dofs(), self.dofs(), self.col_ptr.clone(), None, self.row_idx.clone())
    }
}

/// Flattens positions into the interleaved unknown vector.
pub fn flatten(x: &[DVec3]) -> Vec<f64> {
    x.iter().flat_map(|p| [p.x, p.y, p.z]).collect()
}

/// Inverse of [`flatten`].
pub fn unflatten(v: &[f64], out: &mut [DVec3]) {
    for (i, p) in out.iter_mut().enumerate() {
        *p = DVec3::new(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
    }
}
