//! Compressed sparse column matrices with a symmetric pattern, as assembled by
//! [`crate::assembly`], and their views as faer matrices.
//!
//! Row indices within each column are sorted. The products and reductions are
//! deterministic for any number of threads: each output entry is a sum in a fixed
//! order, and reductions add fixed-size chunks in index order.

use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use rayon::prelude::*;

/// Chunk length of the deterministic parallel reductions.
const CHUNK: usize = 4096;

/// A square sparse matrix in compressed sparse column form.
#[derive(Debug, Clone, PartialEq)]
pub struct CscMatrix {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
}

impl CscMatrix {
    /// A matrix of pattern `(col_ptr, row_idx)` with zero values. The caller guarantees
    /// sorted, in-range rows (the assembly builds such patterns).
    pub(crate) fn zeros(n: usize, col_ptr: Vec<usize>, row_idx: Vec<usize>) -> CscMatrix {
        let nnz = row_idx.len();
        CscMatrix {
            n,
            col_ptr,
            row_idx,
            values: vec![0.0; nnz],
        }
    }
    /// A matrix with the same pattern and zero values.
    pub fn zeros_like(&self) -> CscMatrix {
        CscMatrix {
            n: self.n,
            col_ptr: self.col_ptr.clone(),
            row_idx: self.row_idx.clone(),
            values: vec![0.0; self.values.len()],
        }
    }
    /// Dimension.
    pub fn n(&self) -> usize {
        self.n
    }
    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.values.len()
    }
    /// Column pointers (length `n + 1`).
    pub fn col_ptr(&self) -> &[usize] {
        &self.col_ptr
    }
    /// Row indices (sorted within each column).
    pub fn row_idx(&self) -> &[usize] {
        &self.row_idx
    }
    /// Stored values.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
    /// Stored values, mutable.
    pub fn values_mut(&mut self) -> &mut [f64] {
        &mut self.values
    }
    /// Column pointers, row indices and mutable values at once.
    pub(crate) fn parts_mut(&mut self) -> (&[usize], &[usize], &mut [f64]) {
        (&self.col_ptr, &self.row_idx, &mut self.values)
    }
    /// Position of entry `(i, j)` in the value array, if stored.
    pub fn position(&self, i: usize, j: usize) -> Option<usize> {
        let (a, b) = (self.col_ptr[j], self.col_ptr[j + 1]);
        self.row_idx[a..b].binary_search(&i).ok().map(|k| a + k)
    }
    /// Entry `(i, j)` (0 if not stored).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.position(i, j).map_or(0.0, |k| self.values[k])
    }
    /// The diagonal.
    pub fn diagonal(&self) -> Vec<f64> {
        (0..self.n).map(|i| self.get(i, i)).collect()
    }
    /// Whether `other` has the same pattern.
    pub fn same_pattern(&self, other: &CscMatrix) -> bool {
        self.n == other.n && self.col_ptr == other.col_ptr && self.row_idx == other.row_idx
    }
    /// `a·self + b·other` on the same pattern, or `None` if the patterns differ.
    pub fn lin_comb(&self, a: f64, b: f64, other: &CscMatrix) -> Option<CscMatrix> {
        if !self.same_pattern(other) {
            return None;
        }
        let mut out = self.zeros_like();
        for ((o, x), y) in out.values.iter_mut().zip(&self.values).zip(&other.values) {
            *o = a * x + b * y;
        }
        Some(out)
    }
    /// `y = A x` for a symmetric `A` (row `i` of `A` is column `i`): parallel over rows,
    /// each a sum in column order, so identical for any thread count.
    pub fn mul_vec_sym(&self, x: &[f64], y: &mut [f64]) {
        y.par_iter_mut().enumerate().for_each(|(i, yi)| {
            let mut s = 0.0;
            for k in self.col_ptr[i]..self.col_ptr[i + 1] {
                s += self.values[k] * x[self.row_idx[k]];
            }
            *yi = s;
        });
    }
    /// `y = A x` for a general `A` (sequential column sweep).
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for (j, xj) in x.iter().enumerate().take(self.n) {
            for k in self.col_ptr[j]..self.col_ptr[j + 1] {
                y[self.row_idx[k]] += self.values[k] * xj;
            }
        }
    }
    /// Row sums (for a symmetric matrix: column sums), e.g. the lumped mass.
    pub fn row_sums_sym(&self) -> Vec<f64> {
        (0..self.n)
            .map(|j| {
                self.values[self.col_ptr[j]..self.col_ptr[j + 1]]
                    .iter()
                    .sum()
            })
            .collect()
    }
    /// Symmetric elimination of the DOFs marked in `fixed`: their rows and columns become
    /// those of the identity. Returns the removed couplings `A[free, fixed]` as a matrix
    /// with the original pattern (zero elsewhere) so that a right-hand side can be lifted
    /// by `b ← b − C g`.
    pub fn eliminate(&mut self, fixed: &[bool]) -> CscMatrix {
        let mut coupling = self.zeros_like();
        for j in 0..self.n {
            for k in self.col_ptr[j]..self.col_ptr[j + 1] {
                let i = self.row_idx[k];
                if fixed[i] || fixed[j] {
                    if fixed[j] && !fixed[i] {
                        coupling.values[k] = self.values[k];
                    }
                    self.values[k] = if i == j { 1.0 } else { 0.0 };
                }
            }
        }
        coupling
    }
    /// A faer view of the matrix.
    pub fn as_faer(&self) -> SparseColMatRef<'_, usize, f64> {
        let sym = SymbolicSparseColMatRef::new_checked(
            self.n,
            self.n,
            &self.col_ptr,
            None,
            &self.row_idx,
        );
        SparseColMatRef::new(sym, &self.values)
    }
}

/// `Σ a_i b_i`, deterministic for any number of threads (fixed chunks, ordered sum).
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let partial: Vec<f64> = a
        .par_chunks(CHUNK)
        .zip(b.par_chunks(CHUNK))
        .map(|(x, y)| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>())
        .collect();
    partial.iter().sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symmetric_product_matches_general_and_dot_is_exact_on_integers() {
        // [[2, 1, 0], [1, 3, 1], [0, 1, 4]]
        let mut m = CscMatrix::zeros(3, vec![0, 2, 5, 7], vec![0, 1, 0, 1, 2, 1, 2]);
        m.values_mut()
            .copy_from_slice(&[2.0, 1.0, 1.0, 3.0, 1.0, 1.0, 4.0]);
        let x = [1.0, 2.0, 3.0];
        let (mut y1, mut y2) = ([0.0; 3], [0.0; 3]);
        m.mul_vec_sym(&x, &mut y1);
        m.mul_vec(&x, &mut y2);
        assert_eq!(y1, [4.0, 10.0, 14.0]);
        assert_eq!(y1, y2);
        let v: Vec<f64> = (0..10_000).map(|i| i as f64).collect();
        // Σ i² for i < n = (n−1) n (2n−1) / 6
        assert_eq!(dot(&v, &v), 9999.0 * 10000.0 * 19999.0 / 6.0);
        let c = m.eliminate(&[true, false, false]);
        assert_eq!(m.get(0, 0), 1.0);
        assert_eq!(m.get(1, 0), 0.0);
        assert_eq!(c.get(1, 0), 1.0);
        assert_eq!(c.get(0, 1), 0.0);
    }
}
