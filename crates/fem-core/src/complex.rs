//! Complex sparse systems, as the time-harmonic eddy-current problem gives them:
//! `(K + jωσM) a = f` with real `K`, `M` on one pattern. [`ComplexCscMatrix`] joins a real
//! and an imaginary part; [`ComplexLu`] factorises it with faer's sparse LU (partial
//! pivoting, COLAMD). Complex-symmetric (not Hermitian) matrices rule out Cholesky; for
//! large 3D systems the research notes measure LU as slow (91k unknowns in about 100 s),
//! so a real-equivalent block form or an iterative method belongs in the solver that
//! needs it.

use crate::error::{FemError, Result};
use crate::sparse::CscMatrix;
use faer::MatMut;
pub use faer::c64;
use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};

/// A square complex sparse matrix in compressed sparse column form.
#[derive(Debug, Clone, PartialEq)]
pub struct ComplexCscMatrix {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<c64>,
}

impl ComplexCscMatrix {
    /// `re + j·im`; both must have the same pattern (as two forms assembled on one
    /// [`crate::assembly::pattern`]).
    pub fn from_parts(re: &CscMatrix, im: &CscMatrix) -> Result<ComplexCscMatrix> {
        if !re.same_pattern(im) {
            return Err(FemError::LengthMismatch {
                what: "imaginary part (same pattern as the real part)",
                expected: re.nnz(),
                got: im.nnz(),
            });
        }
        Ok(ComplexCscMatrix {
            n: re.n(),
            col_ptr: re.col_ptr().to_vec(),
            row_idx: re.row_idx().to_vec(),
            values: re
                .values()
                .iter()
                .zip(im.values())
                .map(|(&a, &b)| c64::new(a, b))
                .collect(),
        })
    }
    /// Dimension.
    pub fn n(&self) -> usize {
        self.n
    }
    /// Stored values.
    pub fn values(&self) -> &[c64] {
        &self.values
    }
    /// The diagonal entries (zero where not stored).
    pub fn diagonal(&self) -> Vec<c64> {
        (0..self.n)
            .map(|j| {
                (self.col_ptr[j]..self.col_ptr[j + 1])
                    .find(|&k| self.row_idx[k] == j)
                    .map_or(c64::new(0.0, 0.0), |k| self.values[k])
            })
            .collect()
    }
    /// `y = A x`.
    pub fn mul_vec(&self, x: &[c64], y: &mut [c64]) {
        y.iter_mut().for_each(|v| *v = c64::new(0.0, 0.0));
        for (j, xj) in x.iter().enumerate().take(self.n) {
            for k in self.col_ptr[j]..self.col_ptr[j + 1] {
                y[self.row_idx[k]] += self.values[k] * xj;
            }
        }
    }
    /// `y = A x` for a complex-symmetric `A` (`Aᵀ = A`, so row `i` is column `i`), as
    /// `K + jωM` with symmetric `K`, `M` is: parallel over rows, each a sum in column
    /// order, so identical for any thread count.
    pub fn mul_vec_sym(&self, x: &[c64], y: &mut [c64]) {
        use rayon::prelude::*;
        y.par_iter_mut().enumerate().for_each(|(i, yi)| {
            let mut s = c64::new(0.0, 0.0);
            for k in self.col_ptr[i]..self.col_ptr[i + 1] {
                s += self.values[k] * x[self.row_idx[k]];
            }
            *yi = s;
        });
    }
    /// Symmetric elimination of the DOFs marked in `fixed` (rows and columns of the
    /// identity); returns the removed couplings for lifting `b ← b − C g`, as
    /// [`CscMatrix::eliminate`] does.
    pub fn eliminate(&mut self, fixed: &[bool]) -> ComplexCscMatrix {
        let mut coupling = self.clone();
        coupling
            .values
            .iter_mut()
            .for_each(|v| *v = c64::new(0.0, 0.0));
        for j in 0..self.n {
            for k in self.col_ptr[j]..self.col_ptr[j + 1] {
                let i = self.row_idx[k];
                if fixed[i] || fixed[j] {
                    if fixed[j] && !fixed[i] {
                        coupling.values[k] = self.values[k];
                    }
                    self.values[k] = if i == j {
                        c64::new(1.0, 0.0)
                    } else {
                        c64::new(0.0, 0.0)
                    };
                }
            }
        }
        coupling
    }
    fn as_faer(&self) -> SparseColMatRef<'_, usize, c64> {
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

/// A sparse LU factorisation of a complex matrix.
pub struct ComplexLu {
    lu: faer::sparse::linalg::solvers::Lu<usize, c64>,
    n: usize,
}

impl std::fmt::Debug for ComplexLu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "ComplexLu(n = {})", self.n)
    }
}

impl ComplexLu {
    /// Factorises `a`.
    pub fn new(a: &ComplexCscMatrix) -> Result<ComplexLu> {
        if let Some(i) = a
            .values
            .iter()
            .position(|v| !(v.re.is_finite() && v.im.is_finite()))
        {
            return Err(FemError::NonFinite {
                what: "complex matrix entry",
                index: i,
                value: f64::NAN,
            });
        }
        let lu = a.as_faer().sp_lu().map_err(|e| FemError::Factorization {
            solver: "lu",
            reason: format!("{e:?}"),
        })?;
        Ok(ComplexLu { lu, n: a.n })
    }
    /// Solves `A x = b`.
    pub fn solve(&self, b: &[c64]) -> Result<Vec<c64>> {
        if b.len() != self.n {
            return Err(FemError::LengthMismatch {
                what: "right-hand side",
                expected: self.n,
                got: b.len(),
            });
        }
        let mut x = b.to_vec();
        self.lu
            .solve_in_place(MatMut::from_column_major_slice_mut(&mut x, self.n, 1));
        if let Some(i) = x
            .iter()
            .position(|v| !(v.re.is_finite() && v.im.is_finite()))
        {
            return Err(FemError::NonFinite {
                what: "complex solution (singular matrix?)",
                index: i,
                value: f64::NAN,
            });
        }
        Ok(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assembly::{load, mass, stiffness};
    use crate::element::Order;
    use crate::field::Constant;
    use crate::generate::rectangle;
    use crate::solver::{LinearSolver, SolverOptions};
    use crate::space::FunctionSpace;
    use std::sync::Arc;

    #[test]
    fn complex_lu_solves_k_plus_j_omega_m_and_reduces_to_the_real_solve() {
        let mesh = Arc::new(rectangle([0.0; 2], [1.0; 2], [8, 8], None).unwrap());
        let space = FunctionSpace::new(mesh, Order::P2);
        let k = stiffness(&space, |_, _| 1.0).unwrap();
        let m = mass(&space, |_, _| 1.0).unwrap();
        let b: Vec<f64> = load(&space, &Constant(1.0), 0.0).unwrap();
        // (K + j·50 M) x = b + j·b
        let im = m.lin_comb(50.0, 0.0, &m).unwrap();
        let a = ComplexCscMatrix::from_parts(&m.lin_comb(1.0, 1.0, &k).unwrap(), &im).unwrap();
        let rhs: Vec<c64> = b.iter().map(|&v| c64::new(v, v)).collect();
        let x = ComplexLu::new(&a).unwrap().solve(&rhs).unwrap();
        let mut r = vec![c64::new(0.0, 0.0); x.len()];
        a.mul_vec(&x, &mut r);
        let res: f64 = r
            .iter()
            .zip(&rhs)
            .map(|(p, q)| (p - q).norm_sqr())
            .sum::<f64>()
            .sqrt();
        let bn: f64 = rhs.iter().map(|q| q.norm_sqr()).sum::<f64>().sqrt();
        assert!(res < 1e-12 * bn, "relative residual {}", res / bn);
        // with a zero imaginary part, the complex LU equals the real Cholesky solution
        let real = m.lin_comb(1.0, 1.0, &k).unwrap();
        let a0 = ComplexCscMatrix::from_parts(&real, &real.zeros_like()).unwrap();
        let x0 = ComplexLu::new(&a0)
            .unwrap()
            .solve(&b.iter().map(|&v| c64::new(v, 0.0)).collect::<Vec<_>>())
            .unwrap();
        let xr = LinearSolver::new(&real, SolverOptions::default())
            .unwrap()
            .solve(&b)
            .unwrap();
        for (c, r) in x0.iter().zip(&xr) {
            assert!((c.re - r).abs() < 1e-12 * r.abs().max(1e-6) && c.im.abs() < 1e-14);
        }
        assert!(
            ComplexCscMatrix::from_parts(
                &real,
                &crate::sparse::CscMatrix::zeros(1, vec![0, 1], vec![0])
            )
            .is_err()
        );
    }
}
