//! Linear solvers for assembled systems `A x = b`, chosen by [`SolverKind`]:
//!
//! - [`SolverKind::Cholesky`]: faer's sparse `LLᵀ` with AMD ordering, for symmetric
//!   positive definite `A` (heat conduction). Runs on `threads` faer threads; one thread
//!   is the default because faer's multithreaded sparse path can be slower than one
//!   thread on a small machine.
//! - [`SolverKind::Lu`]: faer's sparse LU with partial pivoting (COLAMD), for general `A`.
//! - [`SolverKind::Cg`]: preconditioned conjugate gradients (Hestenes & Stiefel 1952;
//!   Saad 2003, Alg. 9.1) with a Jacobi or an incomplete Cholesky IC(0) preconditioner
//!   (Meijerink & van der Vorst 1977), for large SPD systems where a factor would not fit
//!   in memory. Its products and dot products are deterministic for any thread count.
//!
//! A [`LinearSolver`] is built once per matrix (factorisation or preconditioner set-up)
//! and solves many right-hand sides; [`LinearSolver::refactor`] reuses the symbolic
//! analysis of a matrix with the same pattern.

use crate::error::{FemError, Result};
use crate::sparse::{CscMatrix, dot};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::cholesky::{LltRef, SymbolicCholesky, factorize_symbolic_cholesky};
use faer::{Conj, MatMut, Par, Side};
use serde::{Deserialize, Serialize};

/// Preconditioner of [`SolverKind::Cg`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Preconditioner {
    /// `P = diag(A)`.
    Jacobi,
    /// Incomplete Cholesky without fill, `P = L̃ L̃ᵀ` on the pattern of `A`, with a
    /// diagonal shift retried when a pivot is not positive (Manteuffel 1980).
    Ic0,
}

/// Which linear solver to use.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub enum SolverKind {
    /// Sparse Cholesky `LLᵀ` (SPD only).
    #[default]
    Cholesky,
    /// Sparse LU with partial pivoting.
    Lu,
    /// Preconditioned conjugate gradients (SPD only).
    Cg {
        /// The preconditioner.
        preconditioner: Preconditioner,
        /// Relative residual `‖b − Ax‖/‖b‖` to reach.
        rtol: f64,
        /// Iteration limit.
        max_iter: usize,
    },
}

/// Options of a [`LinearSolver`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SolverOptions {
    /// The method.
    pub kind: SolverKind,
    /// Threads of the direct factorisation (1 = sequential, the default).
    pub threads: usize,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            kind: SolverKind::Cholesky,
            threads: 1,
        }
    }
}

/// What a solve did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SolveInfo {
    /// CG iterations (0 for direct solvers).
    pub iterations: usize,
    /// Relative residual reached (CG), 0 for direct solvers (not computed).
    pub residual: f64,
}

enum Inner {
    Cholesky {
        symbolic: SymbolicCholesky<usize>,
        values: Vec<f64>,
    },
    Lu(faer::sparse::linalg::solvers::Lu<usize, f64>),
    Cg {
        a: CscMatrix,
        pre: Pre,
        rtol: f64,
        max_iter: usize,
    },
}

enum Pre {
    Jacobi(Vec<f64>),
    /// Lower factor by rows: `row_ptr`, `cols` (sorted, diagonal last), `vals`.
    Ic0 {
        row_ptr: Vec<usize>,
        cols: Vec<usize>,
        vals: Vec<f64>,
    },
}

/// A factorised (or preconditioned) matrix that solves `A x = b`.
pub struct LinearSolver {
    inner: Inner,
    par: Par,
    n: usize,
}

impl std::fmt::Debug for LinearSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let k = match &self.inner {
            Inner::Cholesky { .. } => "cholesky",
            Inner::Lu(_) => "lu",
            Inner::Cg { .. } => "cg",
        };
        write!(f, "LinearSolver({k}, n = {})", self.n)
    }
}

fn par_of(threads: usize) -> Par {
    if threads <= 1 {
        Par::Seq
    } else {
        Par::rayon(threads)
    }
}

fn chol_numeric(symbolic: &SymbolicCholesky<usize>, a: &CscMatrix, par: Par) -> Result<Vec<f64>> {
    let mut values = vec![0.0; symbolic.len_val()];
    let req = symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default());
    let mut mem = MemBuffer::try_new(req).map_err(|e| FemError::Factorization {
        solver: "cholesky",
        reason: format!("out of memory for the workspace: {e:?}"),
    })?;
    symbolic
        .factorize_numeric_llt::<f64>(
            &mut values,
            a.as_faer(),
            Side::Lower,
            Default::default(),
            par,
            MemStack::new(&mut mem),
            Default::default(),
        )
        .map_err(|e| FemError::Factorization {
            solver: "cholesky",
            reason: format!("{e:?} (matrix not positive definite?)"),
        })?;
    Ok(values)
}

/// Nonzeros of the sparse Cholesky factor `L` of `a`, from the symbolic analysis alone
/// (the same fill-reducing ordering [`SolverKind::Cholesky`] uses; no numeric work).
///
/// A direct solve stores about 16 bytes per nonzero (an `f64` value and a `usize` row
/// index), so this says beforehand whether a factor fits in memory: at 10⁶ unknowns of
/// a 3D P1 problem it runs to tens of GB.
pub fn cholesky_factor_nonzeros(a: &CscMatrix) -> Result<usize> {
    let symbolic = factorize_symbolic_cholesky(
        a.as_faer().symbolic(),
        Side::Lower,
        Default::default(),
        Default::default(),
    )
    .map_err(|e| FemError::Factorization {
        solver: "cholesky",
        reason: format!("{e:?}"),
    })?;
    Ok(symbolic.len_val())
}

impl LinearSolver {
    /// Factorises (or sets up the preconditioner of) `a`.
    pub fn new(a: &CscMatrix, options: SolverOptions) -> Result<LinearSolver> {
        let par = par_of(options.threads);
        let n = a.n();
        let inner = match options.kind {
            SolverKind::Cholesky => {
                let symbolic = factorize_symbolic_cholesky(
                    a.as_faer().symbolic(),
                    Side::Lower,
                    Default::default(),
                    Default::default(),
                )
                .map_err(|e| FemError::Factorization {
                    solver: "cholesky",
                    reason: format!("{e:?}"),
                })?;
                let values = chol_numeric(&symbolic, a, par)?;
                Inner::Cholesky { symbolic, values }
            }
            SolverKind::Lu => {
                let lu = a.as_faer().sp_lu().map_err(|e| FemError::Factorization {
                    solver: "lu",
                    reason: format!("{e:?}"),
                })?;
                Inner::Lu(lu)
            }
            SolverKind::Cg {
                preconditioner,
                rtol,
                max_iter,
            } => {
                crate::error::positive("cg.rtol", rtol)?;
                let pre = match preconditioner {
                    Preconditioner::Jacobi => Pre::Jacobi(jacobi(a)?),
                    Preconditioner::Ic0 => ic0(a)?,
                };
                Inner::Cg {
                    a: a.clone(),
                    pre,
                    rtol,
                    max_iter,
                }
            }
        };
        Ok(LinearSolver { inner, par, n })
    }

    /// Re-factorises for a new matrix with the same pattern (reusing the symbolic
    /// analysis of the Cholesky factor).
    pub fn refactor(&mut self, a: &CscMatrix) -> Result<()> {
        match &mut self.inner {
            Inner::Cholesky { symbolic, values } => {
                *values = chol_numeric(symbolic, a, self.par)?;
            }
            Inner::Lu(lu) => {
                *lu = a.as_faer().sp_lu().map_err(|e| FemError::Factorization {
                    solver: "lu",
                    reason: format!("{e:?}"),
                })?;
            }
            Inner::Cg { a: stored, pre, .. } => {
                *pre = match pre {
                    Pre::Jacobi(_) => Pre::Jacobi(jacobi(a)?),
                    Pre::Ic0 { .. } => ic0(a)?,
                };
                *stored = a.clone();
            }
        }
        Ok(())
    }

    /// Number of unknowns.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Solves `A x = b`; `x` holds the initial guess of CG on entry (ignored by direct
    /// solvers) and the solution on return.
    pub fn solve_into(&self, b: &[f64], x: &mut [f64]) -> Result<SolveInfo> {
        if b.len() != self.n || x.len() != self.n {
            return Err(FemError::LengthMismatch {
                what: "right-hand side",
                expected: self.n,
                got: b.len().min(x.len()),
            });
        }
        if let Some(i) = b.iter().position(|v| !v.is_finite()) {
            return Err(FemError::NonFinite {
                what: "right-hand side",
                index: i,
                value: b[i],
            });
        }
        let info = match &self.inner {
            Inner::Cholesky { symbolic, values } => {
                x.copy_from_slice(b);
                llt_solve_in_place(symbolic, values, x, self.n, self.par);
                SolveInfo::default()
            }
            Inner::Lu(lu) => {
                x.copy_from_slice(b);
                let rhs = MatMut::from_column_major_slice_mut(x, self.n, 1);
                lu.solve_in_place(rhs);
                SolveInfo::default()
            }
            Inner::Cg {
                a,
                pre,
                rtol,
                max_iter,
            } => pcg(a, pre, b, x, *rtol, *max_iter)?,
        };
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(FemError::NonFinite {
                what: "solution",
                index: i,
                value: x[i],
            });
        }
        Ok(info)
    }

    /// Solves `A X = B` in place for the `k = x.len() / n` columns of the column-major
    /// block `x` (`B` on entry, `X` on return). The direct solvers sweep their factor once
    /// for all columns (the memory traffic of one solve); CG solves the columns one by one
    /// from zero.
    ///
    /// Errors: [`FemError::LengthMismatch`] when `x.len()` is not a multiple of `n`;
    /// [`FemError::NonFinite`] for a non-finite entry of `B` or `X` (with its index in
    /// the block); CG's errors.
    pub fn solve_columns_in_place(&self, x: &mut [f64]) -> Result<()> {
        let n = self.n;
        if n == 0 || !x.len().is_multiple_of(n) {
            return Err(FemError::LengthMismatch {
                what: "right-hand-side block (a multiple of n)",
                expected: n,
                got: x.len(),
            });
        }
        let k = x.len() / n;
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(FemError::NonFinite {
                what: "right-hand side",
                index: i,
                value: x[i],
            });
        }
        match &self.inner {
            Inner::Cholesky { symbolic, values } => {
                llt_solve_in_place(symbolic, values, x, n, self.par);
            }
            Inner::Lu(lu) => {
                lu.solve_in_place(MatMut::from_column_major_slice_mut(x, n, k));
            }
            Inner::Cg { .. } => {
                for col in x.chunks_mut(n) {
                    let b = col.to_vec();
                    col.iter_mut().for_each(|v| *v = 0.0);
                    self.solve_into(&b, col)?;
                }
            }
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(FemError::NonFinite {
                what: "solution",
                index: i,
                value: x[i],
            });
        }
        Ok(())
    }

    /// Solves `A x = b` from a zero initial guess.
    pub fn solve(&self, b: &[f64]) -> Result<Vec<f64>> {
        let mut x = vec![0.0; self.n];
        self.solve_into(b, &mut x)?;
        Ok(x)
    }
}

/// Solves `L Lᵀ X = B` in place for the columns of the column-major block `x` (`n` rows).
fn llt_solve_in_place(
    symbolic: &SymbolicCholesky<usize>,
    values: &[f64],
    x: &mut [f64],
    n: usize,
    par: Par,
) {
    let k = x.len() / n;
    let rhs = MatMut::from_column_major_slice_mut(x, n, k);
    let req = symbolic.solve_in_place_scratch::<f64>(k, par);
    let mut mem = MemBuffer::new(req);
    LltRef::new(symbolic, values).solve_in_place_with_conj(
        Conj::No,
        rhs,
        par,
        MemStack::new(&mut mem),
    );
}

fn jacobi(a: &CscMatrix) -> Result<Vec<f64>> {
    let d = a.diagonal();
    for (i, v) in d.iter().enumerate() {
        if !(v.is_finite() && *v > 0.0) {
            return Err(FemError::Factorization {
                solver: "jacobi",
                reason: format!("diagonal entry {i} is {v}, not positive"),
            });
        }
    }
    Ok(d.iter().map(|v| 1.0 / v).collect())
}

/// IC(0) by rows of the lower triangle: `L_ij = (a_ij − Σ_{k<j} L_ik L_jk) / L_jj`,
/// `L_ii = √(a_ii − Σ_{k<i} L_ik²)`. The lower triangle's row `i` is the upper part of
/// column `i` of the symmetric `A`.
fn ic0(a: &CscMatrix) -> Result<Pre> {
    let n = a.n();
    let mut row_ptr = vec![0usize; n + 1];
    let mut cols = Vec::new();
    let mut orig = Vec::new();
    for i in 0..n {
        for k in a.col_ptr()[i]..a.col_ptr()[i + 1] {
            let j = a.row_idx()[k];
            if j <= i {
                cols.push(j);
                orig.push(a.values()[k]);
            }
        }
        row_ptr[i + 1] = cols.len();
        if cols.last() != Some(&i) {
            return Err(FemError::Factorization {
                solver: "ic0",
                reason: format!("diagonal entry {i} is not stored"),
            });
        }
    }
    let diag_max = a.diagonal().iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut shift = 0.0;
    for _attempt in 0..30 {
        let mut vals = orig.clone();
        let mut ok = true;
        'rows: for i in 0..n {
            let (ri0, ri1) = (row_ptr[i], row_ptr[i + 1]);
            for p in ri0..ri1 {
                let j = cols[p];
                // Σ_{k<j} L_ik L_jk over the common pattern of rows i and j
                let (mut s, mut q, mut r) = (0.0, ri0, row_ptr[j]);
                let rj1 = row_ptr[j + 1];
                while q < p && r < rj1 - 1 {
                    match cols[q].cmp(&cols[r]) {
                        std::cmp::Ordering::Less => q += 1,
                        std::cmp::Ordering::Greater => r += 1,
                        std::cmp::Ordering::Equal => {
                            s += vals[q] * vals[r];
                            q += 1;
                            r += 1;
                        }
                    }
                }
                if j < i {
                    vals[p] = (vals[p] - s) / vals[rj1 - 1];
                } else {
                    let d = vals[p] * (1.0 + shift) - s;
                    if d.is_nan() || d <= 1e-300 * diag_max.max(1e-300) || !d.is_finite() {
                        ok = false;
                        break 'rows;
                    }
                    vals[p] = d.sqrt();
                }
            }
        }
        if ok {
            return Ok(Pre::Ic0 {
                row_ptr,
                cols,
                vals,
            });
        }
        shift = if shift == 0.0 { 1e-3 } else { 2.0 * shift };
    }
    Err(FemError::Factorization {
        solver: "ic0",
        reason: "no positive pivots even with a diagonal shift of 0.5 (matrix not SPD?)".into(),
    })
}

impl Pre {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        match self {
            Pre::Jacobi(d) => {
                for ((zi, ri), di) in z.iter_mut().zip(r).zip(d) {
                    *zi = ri * di;
                }
            }
            Pre::Ic0 {
                row_ptr,
                cols,
                vals,
            } => {
                let n = r.len();
                // L y = r (rows)
                for i in 0..n {
                    let mut s = r[i];
                    let end = row_ptr[i + 1] - 1;
                    for p in row_ptr[i]..end {
                        s -= vals[p] * z[cols[p]];
                    }
                    z[i] = s / vals[end];
                }
                // Lᵀ x = y (columns of Lᵀ are rows of L, swept backwards)
                for i in (0..n).rev() {
                    let end = row_ptr[i + 1] - 1;
                    z[i] /= vals[end];
                    let zi = z[i];
                    for p in row_ptr[i]..end {
                        z[cols[p]] -= vals[p] * zi;
                    }
                }
            }
        }
    }
}

fn pcg(
    a: &CscMatrix,
    pre: &Pre,
    b: &[f64],
    x: &mut [f64],
    rtol: f64,
    max_iter: usize,
) -> Result<SolveInfo> {
    let n = b.len();
    let bnorm = dot(b, b).sqrt();
    if bnorm == 0.0 {
        x.iter_mut().for_each(|v| *v = 0.0);
        return Ok(SolveInfo::default());
    }
    let mut r = vec![0.0; n];
    a.mul_vec_sym(x, &mut r);
    for (ri, bi) in r.iter_mut().zip(b) {
        *ri = bi - *ri;
    }
    let mut z = vec![0.0; n];
    pre.apply(&r, &mut z);
    let mut p = z.clone();
    let mut rz = dot(&r, &z);
    let mut ap = vec![0.0; n];
    let mut res = dot(&r, &r).sqrt() / bnorm;
    for it in 0..max_iter {
        if res <= rtol {
            return Ok(SolveInfo {
                iterations: it,
                residual: res,
            });
        }
        a.mul_vec_sym(&p, &mut ap);
        let pap = dot(&p, &ap);
        if pap.is_nan() || pap <= 0.0 {
            return Err(FemError::Factorization {
                solver: "cg",
                reason: format!("pᵀAp = {pap} ≤ 0 at iteration {it}: matrix not SPD"),
            });
        }
        let alpha = rz / pap;
        for i in 0..n {
            x[i] += alpha * p[i];
            r[i] -= alpha * ap[i];
        }
        pre.apply(&r, &mut z);
        let rz_new = dot(&r, &z);
        let beta = rz_new / rz;
        rz = rz_new;
        for i in 0..n {
            p[i] = z[i] + beta * p[i];
        }
        res = dot(&r, &r).sqrt() / bnorm;
    }
    if res <= rtol {
        return Ok(SolveInfo {
            iterations: max_iter,
            residual: res,
        });
    }
    Err(FemError::NotConverged {
        iterations: max_iter,
        residual: res,
        tolerance: rtol,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assembly::{load, mass, stiffness};
    use crate::element::Order;
    use crate::field::Constant;
    use crate::generate::cuboid;
    use crate::space::FunctionSpace;
    use std::sync::Arc;

    fn system(order: Order) -> (CscMatrix, Vec<f64>) {
        let mesh = Arc::new(cuboid([0.0; 3], [1.0; 3], [4, 4, 4], None).unwrap());
        let space = FunctionSpace::new(mesh, order);
        // one backward-Euler step of unit-coefficient conduction: M + Δt K, Δt = 1e-2
        let k = stiffness(&space, |_, _| 1.0).unwrap();
        let m = mass(&space, |_, _| 1.0).unwrap();
        let a = m.lin_comb(1.0, 1e-2, &k).unwrap();
        let b = load(&space, &Constant(1.0), 0.0).unwrap();
        (a, b)
    }

    #[test]
    fn all_solvers_agree_and_reach_small_residuals() {
        for order in [Order::P1, Order::P2] {
            let (a, b) = system(order);
            let reference = LinearSolver::new(&a, SolverOptions::default())
                .unwrap()
                .solve(&b)
                .unwrap();
            let mut r = vec![0.0; b.len()];
            a.mul_vec_sym(&reference, &mut r);
            let res: f64 = r
                .iter()
                .zip(&b)
                .map(|(x, y)| (x - y).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(res < 1e-12 * dot(&b, &b).sqrt());
            let kinds = [
                SolverKind::Lu,
                SolverKind::Cg {
                    preconditioner: Preconditioner::Jacobi,
                    rtol: 1e-12,
                    max_iter: 1000,
                },
                SolverKind::Cg {
                    preconditioner: Preconditioner::Ic0,
                    rtol: 1e-12,
                    max_iter: 1000,
                },
            ];
            for kind in kinds {
                let x = LinearSolver::new(&a, SolverOptions { kind, threads: 1 })
                    .unwrap()
                    .solve(&b)
                    .unwrap();
                // relative residual 1e-12 on a system of condition ≈ 10 bounds the error
                // well below 1e-10 relative
                for (p, q) in x.iter().zip(&reference) {
                    assert!(
                        (p - q).abs() < 1e-10 * q.abs().max(1e-3),
                        "{kind:?}: {p} vs {q}"
                    );
                }
            }
        }
    }

    #[test]
    fn ic0_needs_fewer_iterations_than_jacobi() {
        // a stiffness-dominated system (large Δt) is where the preconditioner matters
        let mesh = Arc::new(cuboid([0.0; 3], [1.0; 3], [6, 6, 6], None).unwrap());
        let space = FunctionSpace::new(mesh, Order::P1);
        let k = stiffness(&space, |_, _| 1.0).unwrap();
        let m = mass(&space, |_, _| 1.0).unwrap();
        let a = (
            m.lin_comb(1.0, 10.0, &k).unwrap(),
            load(&space, &Constant(1.0), 0.0).unwrap(),
        );
        let its = |p| {
            let kind = SolverKind::Cg {
                preconditioner: p,
                rtol: 1e-10,
                max_iter: 2000,
            };
            let s = LinearSolver::new(&a.0, SolverOptions { kind, threads: 1 }).unwrap();
            let mut x = vec![0.0; a.1.len()];
            s.solve_into(&a.1, &mut x).unwrap().iterations
        };
        let (j, i) = (its(Preconditioner::Jacobi), its(Preconditioner::Ic0));
        assert!(i < j, "IC(0) {i} iterations, Jacobi {j}");
    }

    #[test]
    fn assembly_and_cg_are_bitwise_identical_for_one_and_two_threads() {
        let run = |threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let (a, b) = system(Order::P2);
                let kind = SolverKind::Cg {
                    preconditioner: Preconditioner::Ic0,
                    rtol: 1e-10,
                    max_iter: 500,
                };
                let x = LinearSolver::new(&a, SolverOptions { kind, threads: 1 })
                    .unwrap()
                    .solve(&b)
                    .unwrap();
                (a.values().to_vec(), b, x)
            })
        };
        let (a1, b1, x1) = run(1);
        let (a2, b2, x2) = run(2);
        assert!(a1.iter().zip(&a2).all(|(p, q)| p.to_bits() == q.to_bits()));
        assert!(b1.iter().zip(&b2).all(|(p, q)| p.to_bits() == q.to_bits()));
        assert!(x1.iter().zip(&x2).all(|(p, q)| p.to_bits() == q.to_bits()));
    }

    #[test]
    fn factor_size_uses_the_fill_reducing_ordering() {
        // An arrow ("star") matrix: node 0 couples to every other node. Eliminated in
        // natural order (hub first) the factor fills completely, n(n+1)/2 = 1275 for
        // n = 50; eliminating the leaves first, as minimum degree does, gives no fill:
        // n diagonal entries + (n − 1) couplings = 99.
        let n = 50;
        let mut col_ptr = vec![0];
        let mut row_idx = Vec::new();
        for j in 0..n {
            if j == 0 {
                row_idx.extend(0..n);
            } else {
                row_idx.extend([0, j]);
            }
            col_ptr.push(row_idx.len());
        }
        let mut a = CscMatrix::zeros(n, col_ptr, row_idx);
        for j in 0..n {
            for k in a.col_ptr()[j]..a.col_ptr()[j + 1] {
                let i = a.row_idx()[k];
                a.values_mut()[k] = if i == j { n as f64 } else { -1.0 };
            }
        }
        assert_eq!(cholesky_factor_nonzeros(&a).unwrap(), 2 * n - 1);
        // and the numeric factor it predicts solves the system
        let s = LinearSolver::new(&a, SolverOptions::default()).unwrap();
        let mut x = vec![0.0; n];
        let b: Vec<f64> = (0..n).map(|i| i as f64).collect();
        s.solve_into(&b, &mut x).unwrap();
        let mut r = vec![0.0; n];
        a.mul_vec_sym(&x, &mut r);
        assert!(r.iter().zip(&b).all(|(p, q)| (p - q).abs() < 1e-12 * 50.0));
    }

    #[test]
    fn a_block_of_columns_solves_as_its_columns_do_one_by_one() {
        let (a, b) = system(Order::P1);
        let n = b.len();
        // three different right-hand sides: b, b scaled by the row index, and −b
        let cols: Vec<Vec<f64>> = vec![
            b.clone(),
            b.iter()
                .enumerate()
                .map(|(i, v)| v * (1.0 + i as f64))
                .collect(),
            b.iter().map(|v| -v).collect(),
        ];
        for kind in [
            SolverKind::Cholesky,
            SolverKind::Lu,
            SolverKind::Cg {
                preconditioner: Preconditioner::Ic0,
                rtol: 1e-10,
                max_iter: 500,
            },
        ] {
            let s = LinearSolver::new(&a, SolverOptions { kind, threads: 1 }).unwrap();
            let mut block: Vec<f64> = cols.concat();
            s.solve_columns_in_place(&mut block).unwrap();
            for (c, col) in cols.iter().enumerate() {
                let one = s.solve(col).unwrap();
                // the same factor and the same operations per column: a multi-column
                // sweep may order its floating-point work differently, so 1e-12
                for i in 0..n {
                    let x = block[c * n + i];
                    assert!(
                        (x - one[i]).abs() <= 1e-12 * one[i].abs().max(1e-12),
                        "{kind:?}, column {c}, row {i}: {x} vs {}",
                        one[i]
                    );
                }
            }
            let mut bad = vec![0.0; n + 1];
            assert!(matches!(
                s.solve_columns_in_place(&mut bad),
                Err(FemError::LengthMismatch { .. })
            ));
        }
    }

    #[test]
    fn cholesky_refuses_an_indefinite_matrix() {
        let (a, _) = system(Order::P1);
        let neg = a.lin_comb(-1.0, 0.0, &a).unwrap();
        let e = LinearSolver::new(&neg, SolverOptions::default()).unwrap_err();
        assert!(e.to_string().contains("cholesky"), "{e}");
    }
}
