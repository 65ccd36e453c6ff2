//! Complex sparse systems, as the time-harmonic eddy-current problem gives them:
//! `(K + jωσM) a = f` with real `K`, `M` on one pattern. [`ComplexCscMatrix`] joins a real
//! and an imaginary part. Two direct factorisations:
//!
//! - [`ComplexLu`]: faer's sparse LU (partial pivoting, COLAMD column ordering), for any
//!   nonsingular matrix.
//! - [`ComplexSymmetricLdlt`]: for a complex-symmetric `A = K + jC` whose real part `K`
//!   is symmetric positive definite (2D eddy currents with a Dirichlet boundary), the
//!   `LDLᵀ` factorisation without pivoting of its real-equivalent form
//!
//!   ```text
//!   [ K  −C ] [x_r]   [ b_r]
//!   [−C  −K ] [x_i] = [−b_i]        (A x = b, x = x_r + j x_i, b = b_r + j b_i)
//!   ```
//!
//!   a symmetric quasi-definite matrix (`K` positive definite in both diagonal blocks,
//!   up to sign), which has an `LDLᵀ` factorisation for every symmetric ordering, with
//!   `D` of `n` positive and `n` negative entries (Vanderbei 1995, *SIAM J. Optim.* 5,
//!   Thm. 2.1; stability: Gill, Saunders & Shinnerl 1996, *SIAM J. Matrix Anal. Appl.*
//!   17). faer's supernodal `LDLᵀ` then works with the AMD ordering of the symmetric
//!   pattern, where the LU must take COLAMD's column ordering of `AᵀA`: on the 2D
//!   benchmark `em-solve-2d` that is several times less fill and time. The unknowns are
//!   interleaved (`x_r,0, x_i,0, x_r,1, …`) and ordered by the AMD ordering of the
//!   complex pattern, each pair kept together (what AMD finds on the real-equivalent
//!   pattern anyway, where the two of a pair are indistinguishable, from a quarter of
//!   the entries). Every solve checks its residual and refines it (at most
//!   [`LDLT_REFINEMENT_STEPS`] times); a matrix outside the method's assumptions is
//!   reported, never solved inaccurately.
//!
//! For large 3D systems an iterative method belongs in the solver that needs it
//! ([`mod@crate::cocg`]).

use crate::error::{FemError, Result};
use crate::sparse::CscMatrix;
pub use faer::c64;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt::factor::LdltRegularization;
use faer::sparse::linalg::cholesky::{
    LdltRef, SymbolicCholesky, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par, Side};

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
    /// [`FemError::NonFinite`] naming the first stored entry that is not finite.
    fn check_finite(&self) -> Result<()> {
        match self
            .values
            .iter()
            .position(|v| !(v.re.is_finite() && v.im.is_finite()))
        {
            Some(i) => Err(FemError::NonFinite {
                what: "complex matrix entry",
                index: i,
                value: f64::NAN,
            }),
            None => Ok(()),
        }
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

/// A sparse LU factorisation of a complex matrix, on one thread: faer's threaded
/// kernels change the bits of the factors with the thread count (measured: a 58,081-unknown
/// system solved on one and on two threads differed), and a scene must give the same bits
/// on any thread count.
pub struct ComplexLu {
    symbolic: faer::sparse::linalg::lu::SymbolicLu<usize>,
    numeric: faer::sparse::linalg::lu::NumericLu<usize, c64>,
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
        a.check_finite()?;
        let lu_error = |e: String| FemError::Factorization {
            solver: "lu",
            reason: e,
        };
        let symbolic = faer::sparse::linalg::lu::factorize_symbolic_lu(
            a.as_faer().symbolic(),
            Default::default(),
        )
        .map_err(|e| lu_error(format!("{e:?}")))?;
        let mut numeric = faer::sparse::linalg::lu::NumericLu::new();
        let req = symbolic.factorize_numeric_lu_scratch::<c64>(Par::Seq, Default::default());
        let mut mem = MemBuffer::try_new(req)
            .map_err(|e| lu_error(format!("out of memory for the workspace: {e:?}")))?;
        symbolic
            .factorize_numeric_lu(
                &mut numeric,
                a.as_faer(),
                Par::Seq,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|e| lu_error(format!("{e:?}")))?;
        Ok(ComplexLu {
            symbolic,
            numeric,
            n: a.n,
        })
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
        let req = self.symbolic.solve_in_place_scratch::<c64>(1, Par::Seq);
        let mut mem = MemBuffer::new(req);
        faer::sparse::linalg::lu::LuRef::new_unchecked(&self.symbolic, &self.numeric)
            .solve_in_place_with_conj(
                Conj::No,
                MatMut::from_column_major_slice_mut(&mut x, self.n, 1),
                Par::Seq,
                MemStack::new(&mut mem),
            );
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

/// The most refinement steps a [`ComplexSymmetricLdlt`] solve takes.
pub const LDLT_REFINEMENT_STEPS: usize = 3;

/// The relative residual `‖b − A x‖ / ‖b‖` a [`ComplexSymmetricLdlt`] solve must reach:
/// a direct solve of these systems reaches about 1e-15; 1e-10 leaves room for the
/// conditioning of fine meshes and still keeps the power (quadratic in `x`) to 1e-10.
pub const LDLT_RESIDUAL_TOLERANCE: f64 = 1e-10;

/// The symbolic analysis of a [`ComplexSymmetricLdlt`]: the AMD ordering and the
/// supernodal structure of the real-equivalent matrix (see the module docs), before any
/// numeric work, so that its size can be checked first.
pub struct ComplexLdltAnalysis {
    symbolic: SymbolicCholesky<usize>,
    n: usize,
}

impl std::fmt::Debug for ComplexLdltAnalysis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "ComplexLdltAnalysis(n = {}, factor entries = {})",
            self.n,
            self.symbolic.len_val()
        )
    }
}

/// The `LDLᵀ` factorisation of the real-equivalent form of a complex-symmetric matrix
/// with a positive definite real part (module docs).
pub struct ComplexSymmetricLdlt {
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
    a: ComplexCscMatrix,
    par: Par,
}

impl std::fmt::Debug for ComplexSymmetricLdlt {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "ComplexSymmetricLdlt(n = {})", self.a.n)
    }
}

/// The lower triangle of the interleaved real-equivalent matrix of `a` (module docs):
/// entry `a_ij = p + jq` (`i ≥ j`) gives the block `[[p, −q], [−q, −p]]` at rows
/// `2i, 2i+1`, columns `2j, 2j+1`, of which the diagonal block keeps its lower three.
/// Returns `(col_ptr, row_idx, values)`, rows sorted in every column.
fn real_equivalent_lower(a: &ComplexCscMatrix) -> (Vec<usize>, Vec<usize>, Vec<f64>) {
    let n = a.n;
    let mut col_ptr = Vec::with_capacity(2 * n + 1);
    let mut rows = Vec::new();
    let mut vals = Vec::new();
    col_ptr.push(0);
    let mut entries: Vec<(usize, c64)> = Vec::new();
    for j in 0..n {
        entries.clear();
        entries.extend(
            (a.col_ptr[j]..a.col_ptr[j + 1])
                .map(|k| (a.row_idx[k], a.values[k]))
                .filter(|&(i, _)| i >= j),
        );
        entries.sort_unstable_by_key(|&(i, _)| i);
        // column 2j (the real part x_r,j): rows 2i (p) and 2i + 1 (−q), i ≥ j
        for &(i, v) in &entries {
            rows.push(2 * i);
            vals.push(v.re);
            rows.push(2 * i + 1);
            vals.push(-v.im);
        }
        col_ptr.push(rows.len());
        // column 2j + 1 (x_i,j): rows 2i (−q, i > j) and 2i + 1 (−p, i ≥ j)
        for &(i, v) in &entries {
            if i > j {
                rows.push(2 * i);
                vals.push(-v.im);
            }
            rows.push(2 * i + 1);
            vals.push(-v.re);
        }
        col_ptr.push(rows.len());
    }
    (col_ptr, rows, vals)
}

fn ldlt_error(reason: String) -> FemError {
    FemError::Factorization {
        solver: "complex-symmetric ldlt",
        reason,
    }
}

impl ComplexSymmetricLdlt {
    /// The symbolic analysis of `a` (its pattern only; `a` must be structurally
    /// symmetric, as every assembled form is).
    pub fn analyse(a: &ComplexCscMatrix) -> Result<ComplexLdltAnalysis> {
        let n = a.n;
        // AMD on the complex pattern, each unknown's pair kept together: the same
        // ordering AMD finds on the real-equivalent pattern (the pairs are
        // indistinguishable nodes), for a quarter of the entries
        let pattern = SymbolicSparseColMatRef::new_checked(n, n, &a.col_ptr, None, &a.row_idx);
        let (mut fwd, mut inv) = (vec![0usize; n], vec![0usize; n]);
        let req =
            faer::sparse::linalg::amd::order_maybe_unsorted_scratch::<usize>(n, a.row_idx.len());
        let mut mem = MemBuffer::try_new(req)
            .map_err(|e| ldlt_error(format!("out of memory for the ordering: {e:?}")))?;
        faer::sparse::linalg::amd::order_maybe_unsorted(
            &mut fwd,
            &mut inv,
            pattern,
            Default::default(),
            MemStack::new(&mut mem),
        )
        .map_err(|e| ldlt_error(format!("ordering: {e:?}")))?;
        let fwd2: Vec<usize> = fwd.iter().flat_map(|&p| [2 * p, 2 * p + 1]).collect();
        let mut inv2 = vec![0usize; 2 * n];
        for (k, &p) in fwd2.iter().enumerate() {
            inv2[p] = k;
        }
        let (col_ptr, rows, _) = real_equivalent_lower(a);
        let m = 2 * n;
        let sym = SymbolicSparseColMatRef::new_checked(m, m, &col_ptr, None, &rows);
        let symbolic = factorize_symbolic_cholesky(
            sym,
            Side::Lower,
            SymmetricOrdering::Custom(faer::perm::PermRef::new_checked(&fwd2, &inv2, m)),
            Default::default(),
        )
        .map_err(|e| ldlt_error(format!("{e:?}")))?;
        Ok(ComplexLdltAnalysis { symbolic, n })
    }

    /// Analyses and factorises `a` (on one thread: see [`ComplexLu`]).
    pub fn new(a: &ComplexCscMatrix) -> Result<ComplexSymmetricLdlt> {
        Self::analyse(a)?.factorise(a)
    }

    /// Solves `A x = b` by the factorisation, then refines `x` until its relative
    /// residual is under [`LDLT_RESIDUAL_TOLERANCE`] (at most [`LDLT_REFINEMENT_STEPS`]
    /// steps). Errors: a wrong length; a non-finite solution; a residual that will not
    /// come down (the matrix is not of the kind the module docs require: use
    /// [`ComplexLu`]).
    pub fn solve(&self, b: &[c64]) -> Result<Vec<c64>> {
        let n = self.a.n;
        if b.len() != n {
            return Err(FemError::LengthMismatch {
                what: "right-hand side",
                expected: n,
                got: b.len(),
            });
        }
        let norm = |v: &[c64]| v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        let bnorm = norm(b);
        let mut x = vec![c64::new(0.0, 0.0); n];
        if bnorm == 0.0 {
            return Ok(x);
        }
        let mut r = b.to_vec();
        let mut ax = vec![c64::new(0.0, 0.0); n];
        let mut rel = 1.0;
        for _ in 0..=LDLT_REFINEMENT_STEPS {
            let dx = self.solve_once(&r);
            x.iter_mut().zip(&dx).for_each(|(xi, d)| *xi += d);
            self.a.mul_vec_sym(&x, &mut ax);
            r.iter_mut()
                .zip(b.iter().zip(&ax))
                .for_each(|(ri, (bi, axi))| *ri = bi - axi);
            let prev = rel;
            rel = norm(&r) / bnorm;
            if !rel.is_finite() {
                return Err(FemError::NonFinite {
                    what: "complex-symmetric ldlt solution",
                    index: x
                        .iter()
                        .position(|v| !(v.re.is_finite() && v.im.is_finite()))
                        .unwrap_or(0),
                    value: rel,
                });
            }
            if rel <= LDLT_RESIDUAL_TOLERANCE || rel >= prev {
                break;
            }
        }
        if rel > LDLT_RESIDUAL_TOLERANCE {
            return Err(ldlt_error(format!(
                "relative residual {rel:.3e} after {LDLT_REFINEMENT_STEPS} refinement steps, over {LDLT_RESIDUAL_TOLERANCE:e}: the real part is not positive definite (use the LU)"
            )));
        }
        Ok(x)
    }

    /// One solve with the factors, no refinement.
    fn solve_once(&self, b: &[c64]) -> Vec<c64> {
        let n = self.a.n;
        let mut y: Vec<f64> = b.iter().flat_map(|v| [v.re, -v.im]).collect();
        let req = self.symbolic.solve_in_place_scratch::<f64>(1, self.par);
        let mut mem = MemBuffer::new(req);
        LdltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(&mut y, 2 * n, 1),
            self.par,
            MemStack::new(&mut mem),
        );
        y.chunks_exact(2).map(|p| c64::new(p[0], p[1])).collect()
    }
}

impl ComplexLdltAnalysis {
    /// Entries of the factor `L` (its diagonal holding `D`), real.
    pub fn factor_entries(&self) -> usize {
        self.symbolic.len_val()
    }
    /// Bytes the numeric factor will take: one `f64` per entry (the supernodal row
    /// indices, one per row of a supernode, are a small fraction on top).
    pub fn factor_bytes(&self) -> f64 {
        8.0 * self.symbolic.len_val() as f64
    }
    /// The numeric factorisation of `a` (the matrix analysed, or one with its pattern),
    /// on one thread (see [`ComplexLu`]).
    pub fn factorise(self, a: &ComplexCscMatrix) -> Result<ComplexSymmetricLdlt> {
        if a.n != self.n {
            return Err(FemError::LengthMismatch {
                what: "matrix of the analysis",
                expected: self.n,
                got: a.n,
            });
        }
        a.check_finite()?;
        let (col_ptr, rows, vals) = real_equivalent_lower(a);
        let m = 2 * a.n;
        let sym = SymbolicSparseColMatRef::new_checked(m, m, &col_ptr, None, &rows);
        let mat = SparseColMatRef::new(sym, &vals);
        // one thread: faer's threaded kernels change the factor's bits with the thread
        // count (the same-bits test below fails with them), and the 2D fronts are too
        // small for them to gain much (1.2× at 58k unknowns)
        let par = Par::Seq;
        let mut values = vec![0.0; self.symbolic.len_val()];
        let req = self
            .symbolic
            .factorize_numeric_ldlt_scratch::<f64>(par, Default::default());
        let mut mem = MemBuffer::try_new(req)
            .map_err(|e| ldlt_error(format!("out of memory for the workspace: {e:?}")))?;
        self.symbolic
            .factorize_numeric_ldlt::<f64>(
                &mut values,
                mat,
                Side::Lower,
                LdltRegularization::default(),
                par,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|e| ldlt_error(format!("{e:?} (a zero pivot)")))?;
        Ok(ComplexSymmetricLdlt {
            symbolic: self.symbolic,
            values,
            a: a.clone(),
            par,
        })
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
        let res = relative_residual(&a, &x, &rhs);
        assert!(res < 1e-12, "relative residual {res}");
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

    /// `‖b − A x‖ / ‖b‖`, by the plain (unsymmetric) product.
    fn relative_residual(a: &ComplexCscMatrix, x: &[c64], b: &[c64]) -> f64 {
        let mut r = vec![c64::new(0.0, 0.0); a.n()];
        a.mul_vec(x, &mut r);
        let res: f64 = r
            .iter()
            .zip(b)
            .map(|(p, q)| (p - q).norm_sqr())
            .sum::<f64>()
            .sqrt();
        res / b.iter().map(|q| q.norm_sqr()).sum::<f64>().sqrt()
    }

    /// `K + M` (SPD) plus `j·w·M` on P2 triangles of an `m × m` unit square, and the
    /// load `b + j·b`.
    fn shifted_system(m_cells: usize, w: f64) -> (ComplexCscMatrix, Vec<c64>) {
        let mesh = Arc::new(rectangle([0.0; 2], [1.0; 2], [m_cells, m_cells], None).unwrap());
        let space = FunctionSpace::new(mesh, Order::P2);
        let k = stiffness(&space, |_, _| 1.0).unwrap();
        let m = mass(&space, |_, _| 1.0).unwrap();
        let b: Vec<f64> = load(&space, &Constant(1.0), 0.0).unwrap();
        let im = m.lin_comb(w, 0.0, &m).unwrap();
        let a = ComplexCscMatrix::from_parts(&m.lin_comb(1.0, 1.0, &k).unwrap(), &im).unwrap();
        (a, b.iter().map(|&v| c64::new(v, v)).collect())
    }

    #[test]
    fn symmetric_ldlt_of_the_real_equivalent_form_matches_the_lu() {
        // the imaginary part 50 M is as large as the real part's smallest eigenvalues
        // (about π² + 1 here) times five: a real part of its own would not do
        let (a, rhs) = shifted_system(8, 50.0);
        let lu = ComplexLu::new(&a).unwrap().solve(&rhs).unwrap();
        let ldlt = ComplexSymmetricLdlt::new(&a).unwrap().solve(&rhs).unwrap();
        let scale = lu.iter().map(|v| v.norm()).fold(0.0, f64::max);
        for (p, q) in ldlt.iter().zip(&lu) {
            // two backward-stable direct solves of a system with condition ~1e3: 1e-12
            assert!((p - q).norm() < 1e-12 * scale, "{p} vs {q}");
        }
        // the residual the solve promises
        let res = relative_residual(&a, &ldlt, &rhs);
        assert!(res <= LDLT_RESIDUAL_TOLERANCE, "{res}");
        // the analysis alone says the factor's size; the real-equivalent form has
        // 2n columns, so at least the 2n diagonal entries and the 2×2 blocks' n
        let an = ComplexSymmetricLdlt::analyse(&a).unwrap();
        assert!(an.factor_entries() >= 3 * a.n());
        assert_eq!(an.factor_bytes(), 8.0 * an.factor_entries() as f64);
    }

    #[test]
    fn symmetric_ldlt_refuses_a_matrix_with_a_zero_pivot() {
        // [[0, 1], [1, 0]]: no symmetric ordering has a nonzero first pivot
        let a = ComplexCscMatrix {
            n: 2,
            col_ptr: vec![0, 2, 4],
            row_idx: vec![0, 1, 0, 1],
            values: vec![
                c64::new(0.0, 0.0),
                c64::new(1.0, 0.0),
                c64::new(1.0, 0.0),
                c64::new(0.0, 0.0),
            ],
        };
        let e = ComplexSymmetricLdlt::new(&a).unwrap_err();
        assert!(format!("{e}").contains("ldlt"), "{e}");
        // the LU solves it
        let x = ComplexLu::new(&a)
            .unwrap()
            .solve(&[c64::new(1.0, 0.0), c64::new(2.0, 0.0)])
            .unwrap();
        assert!((x[0] - c64::new(2.0, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn symmetric_ldlt_and_lu_give_the_same_bits_on_one_and_two_threads() {
        // 120 × 120 P2 cells: 58,081 unknowns, 116,162 real. At this size the second
        // thread makes the factorisation 1.2× faster (0.72 s against 0.58 s in release,
        // measured when this test was written): faer's dense kernels do split the work
        let (a, rhs) = shifted_system(120, 50.0);
        let run = |t: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .unwrap()
                .install(|| ComplexSymmetricLdlt::new(&a).unwrap().solve(&rhs).unwrap())
        };
        let same = |x: &[c64], y: &[c64]| {
            x.iter()
                .zip(y)
                .all(|(p, q)| p.re.to_bits() == q.re.to_bits() && p.im.to_bits() == q.im.to_bits())
        };
        assert!(same(&run(1), &run(2)));
        // the LU too (with faer's default, threaded kernels both differed at this size)
        let lu = |t: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .unwrap()
                .install(|| ComplexLu::new(&a).unwrap().solve(&rhs).unwrap())
        };
        assert!(same(&lu(1), &lu(2)));
    }
}
