//! The conjugate orthogonal conjugate gradient method (COCG) for complex-symmetric
//! systems `A x = b`, `Aᵀ = A` (not Hermitian), as the time-harmonic eddy-current problem
//! `(K + jωM_σ) a = f` gives them (van der Vorst & Melissen 1990, IEEE Trans. Magn.
//! 26:706; Saad 2003 §7.3 for the bilinear-form variants of CG).
//!
//! COCG is preconditioned CG with the *bilinear* form `⟨u, v⟩ = uᵀv = Σ u_i v_i` (no
//! conjugation) in place of the inner product. With a complex-symmetric preconditioner
//! `P ≈ A⁻¹` (for example a real symmetric positive definite operator applied to the
//! real and imaginary parts, [`crate::hiptmair_xu::HiptmairXu`]), one iteration is
//!
//! ```text
//! q = A p,   α = ρ/⟨p, q⟩,   x ← x + α p,   r ← r − α q,
//! z = P r,   ρ' = ⟨r, z⟩,     p ← z + (ρ'/ρ) p,   ρ ← ρ'
//! ```
//!
//! with `r₀ = b − A x₀`, `z₀ = P r₀`, `p₀ = z₀`, `ρ₀ = ⟨r₀, z₀⟩`. It needs one product
//! with `A`, one with `P` and short recurrences (no restart, unlike GMRES), and stops when
//! the true relative residual `‖b − A x‖₂ / ‖b‖₂` (Hermitian 2-norms) is below `rtol`.
//! It can break down when `⟨p, q⟩ = 0` for `p ≠ 0` (a quasi-null vector), which is
//! reported, never divided by.
//!
//! Every product and reduction here is a sum in a fixed order over fixed chunks, so the
//! iterates, and the iteration count, are the same bits for any number of threads.

use crate::complex::{ComplexCscMatrix, c64};
use crate::error::{FemError, Result};
use crate::solver::SolveInfo;
use rayon::prelude::*;

/// Chunk length of the deterministic reductions.
const CHUNK: usize = 4096;

/// An approximate inverse `z = P r` of a complex-symmetric matrix, for [`cocg`]. `P` must
/// be complex symmetric (`Pᵀ = P`) for COCG's short recurrences to hold.
pub trait ComplexPreconditioner: Sync {
    /// `z = P r` (`z` is overwritten).
    fn apply(&self, r: &[c64], z: &mut [c64]);
}

/// `P = I` (unpreconditioned COCG).
#[derive(Debug, Clone, Copy, Default)]
pub struct Identity;

impl ComplexPreconditioner for Identity {
    fn apply(&self, r: &[c64], z: &mut [c64]) {
        z.copy_from_slice(r);
    }
}

/// `P = diag(A)⁻¹` (Jacobi), complex.
#[derive(Debug, Clone)]
pub struct ComplexJacobi {
    inv: Vec<c64>,
}

impl ComplexJacobi {
    /// The inverse diagonal of `a`; a zero or non-finite diagonal entry is refused by
    /// index.
    pub fn new(a: &ComplexCscMatrix) -> Result<ComplexJacobi> {
        let d = a.diagonal();
        let mut inv = Vec::with_capacity(d.len());
        for (i, v) in d.iter().enumerate() {
            if !(v.re.is_finite() && v.im.is_finite()) || v.norm() == 0.0 {
                return Err(FemError::Factorization {
                    solver: "jacobi",
                    reason: format!("diagonal entry {i} is {v:?}"),
                });
            }
            inv.push(c64::new(1.0, 0.0) / v);
        }
        Ok(ComplexJacobi { inv })
    }
}

impl ComplexPreconditioner for ComplexJacobi {
    fn apply(&self, r: &[c64], z: &mut [c64]) {
        z.par_iter_mut()
            .zip(r.par_iter().zip(&self.inv))
            .for_each(|(zi, (ri, di))| *zi = ri * di);
    }
}

/// `Σ u_i v_i` (bilinear, no conjugation), deterministic for any thread count.
pub fn dot_bilinear(u: &[c64], v: &[c64]) -> c64 {
    let partial: Vec<c64> = u
        .par_chunks(CHUNK)
        .zip(v.par_chunks(CHUNK))
        .map(|(a, b)| {
            a.iter()
                .zip(b)
                .fold(c64::new(0.0, 0.0), |s, (p, q)| s + p * q)
        })
        .collect();
    partial.iter().fold(c64::new(0.0, 0.0), |s, p| s + p)
}

/// `‖u‖₂ = (Σ |u_i|²)^½`, deterministic for any thread count.
pub fn norm2(u: &[c64]) -> f64 {
    let partial: Vec<f64> = u
        .par_chunks(CHUNK)
        .map(|a| a.iter().map(|p| p.norm_sqr()).sum::<f64>())
        .collect();
    partial.iter().sum::<f64>().sqrt()
}

/// Solves `A x = b` for complex-symmetric `A` by preconditioned COCG (see the module
/// docs) from the initial guess in `x`, to the relative residual `rtol` in at most
/// `max_iter` iterations.
///
/// Errors: [`FemError::LengthMismatch`] for wrong lengths, [`FemError::InvalidParameter`]
/// for `rtol` not in (0, 1) or `max_iter` = 0, [`FemError::NonFinite`] for a non-finite
/// right-hand side or iterate (with the index), [`FemError::NotConverged`] when the limit
/// is reached or the method breaks down (`⟨p, A p⟩ = 0`), with the residual reached.
pub fn cocg<P: ComplexPreconditioner + ?Sized>(
    a: &ComplexCscMatrix,
    pre: &P,
    b: &[c64],
    x: &mut [c64],
    rtol: f64,
    max_iter: usize,
) -> Result<SolveInfo> {
    let n = a.n();
    for (what, len) in [("right-hand side", b.len()), ("initial guess", x.len())] {
        if len != n {
            return Err(FemError::LengthMismatch {
                what,
                expected: n,
                got: len,
            });
        }
    }
    if !(rtol > 0.0 && rtol < 1.0) {
        return Err(FemError::InvalidParameter {
            field: "rtol",
            value: rtol,
            reason: "must be in (0, 1)",
        });
    }
    if max_iter == 0 {
        return Err(FemError::InvalidParameter {
            field: "max_iter",
            value: 0.0,
            reason: "must be at least 1",
        });
    }
    if let Some(i) = b
        .iter()
        .position(|v| !(v.re.is_finite() && v.im.is_finite()))
    {
        return Err(FemError::NonFinite {
            what: "right-hand side",
            index: i,
            value: f64::NAN,
        });
    }
    let bn = norm2(b);
    if bn == 0.0 {
        x.iter_mut().for_each(|v| *v = c64::new(0.0, 0.0));
        return Ok(SolveInfo {
            iterations: 0,
            residual: 0.0,
        });
    }
    let zero = c64::new(0.0, 0.0);
    let mut r = vec![zero; n];
    a.mul_vec_sym(x, &mut r);
    r.par_iter_mut().zip(b).for_each(|(ri, bi)| *ri = bi - *ri);
    let mut res = norm2(&r) / bn;
    if res <= rtol {
        return Ok(SolveInfo {
            iterations: 0,
            residual: res,
        });
    }
    let mut z = vec![zero; n];
    pre.apply(&r, &mut z);
    let mut p = z.clone();
    let mut q = vec![zero; n];
    let mut rho = dot_bilinear(&r, &z);
    for it in 1..=max_iter {
        a.mul_vec_sym(&p, &mut q);
        let pq = dot_bilinear(&p, &q);
        if pq.norm() == 0.0 || rho.norm() == 0.0 {
            return Err(FemError::NotConverged {
                iterations: it - 1,
                residual: res,
                tolerance: rtol,
            });
        }
        let alpha = rho / pq;
        x.par_iter_mut()
            .zip(r.par_iter_mut())
            .zip(p.par_iter().zip(&q))
            .for_each(|((xi, ri), (pi, qi))| {
                *xi += alpha * pi;
                *ri -= alpha * qi;
            });
        res = norm2(&r) / bn;
        if !res.is_finite() {
            let i = x
                .iter()
                .position(|v| !(v.re.is_finite() && v.im.is_finite()))
                .unwrap_or(0);
            return Err(FemError::NonFinite {
                what: "COCG iterate",
                index: i,
                value: f64::NAN,
            });
        }
        if res <= rtol {
            // the recurrence's residual drifts from the true one by round-off: confirm
            a.mul_vec_sym(x, &mut q);
            let true_res = q
                .iter()
                .zip(b)
                .map(|(qi, bi)| (bi - qi).norm_sqr())
                .sum::<f64>()
                .sqrt()
                / bn;
            if true_res <= rtol {
                return Ok(SolveInfo {
                    iterations: it,
                    residual: true_res,
                });
            }
            // restart from the true residual
            r.par_iter_mut()
                .zip(b.par_iter().zip(&q))
                .for_each(|(ri, (bi, qi))| *ri = bi - qi);
            res = true_res;
            pre.apply(&r, &mut z);
            p.copy_from_slice(&z);
            rho = dot_bilinear(&r, &z);
            continue;
        }
        pre.apply(&r, &mut z);
        let rho_new = dot_bilinear(&r, &z);
        let beta = rho_new / rho;
        rho = rho_new;
        p.par_iter_mut()
            .zip(&z)
            .for_each(|(pi, zi)| *pi = zi + beta * *pi);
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
    use crate::complex::ComplexLu;
    use crate::element::Order;
    use crate::field::Constant;
    use crate::generate::rectangle;
    use crate::space::FunctionSpace;
    use std::sync::Arc;

    /// `(K + M) + j·ω M` on P2 triangles, with `b = f + j f`: the LU solution is the
    /// reference.
    fn system(omega: f64) -> (ComplexCscMatrix, Vec<c64>) {
        let mesh = Arc::new(rectangle([0.0; 2], [1.0; 2], [12, 12], None).unwrap());
        let space = FunctionSpace::new(mesh, Order::P2);
        let k = stiffness(&space, |_, _| 1.0).unwrap();
        let m = mass(&space, |_, _| 1.0).unwrap();
        let f = load(&space, &Constant(1.0), 0.0).unwrap();
        let a = ComplexCscMatrix::from_parts(
            &m.lin_comb(1.0, 1.0, &k).unwrap(),
            &m.lin_comb(omega, 0.0, &m).unwrap(),
        )
        .unwrap();
        (a, f.iter().map(|&v| c64::new(v, v)).collect())
    }

    #[test]
    fn cocg_reaches_the_lu_solution_and_its_residual_is_the_true_one() {
        for omega in [0.0, 30.0, 3e3] {
            let (a, b) = system(omega);
            let lu = ComplexLu::new(&a).unwrap().solve(&b).unwrap();
            let mut x = vec![c64::new(0.0, 0.0); b.len()];
            let info = cocg(
                &a,
                &ComplexJacobi::new(&a).unwrap(),
                &b,
                &mut x,
                1e-10,
                2000,
            )
            .unwrap();
            assert!(info.iterations > 0 && info.residual <= 1e-10);
            // the true residual, computed here independently
            let mut ax = vec![c64::new(0.0, 0.0); b.len()];
            a.mul_vec(&x, &mut ax);
            let res = ax
                .iter()
                .zip(&b)
                .map(|(p, q)| (p - q).norm_sqr())
                .sum::<f64>()
                .sqrt()
                / norm2(&b);
            assert!(res <= 1e-10, "ω = {omega}: true residual {res:e}");
            // the error against LU is bounded by cond(A) × residual; this matrix's
            // condition number (P2, h = 1/12) is below 10⁴, so 1e-5 relative is safe
            let err = x
                .iter()
                .zip(&lu)
                .map(|(p, q)| (p - q).norm_sqr())
                .sum::<f64>()
                .sqrt()
                / norm2(&lu);
            assert!(err < 1e-5, "ω = {omega}: error against LU {err:e}");
        }
    }

    #[test]
    fn cocg_reports_its_limit_bad_parameters_and_a_zero_load() {
        let (a, b) = system(30.0);
        let mut x = vec![c64::new(0.0, 0.0); b.len()];
        // three iterations of unpreconditioned COCG reduce this residual by less than
        // 1e-12 (the P2 mass-plus-stiffness matrix has a condition number near 10³)
        match cocg(&a, &Identity, &b, &mut x, 1e-12, 3) {
            Err(FemError::NotConverged {
                iterations: 3,
                residual,
                ..
            }) => {
                assert!(residual > 1e-12 && residual.is_finite(), "{residual}")
            }
            other => panic!("expected NotConverged after 3, got {other:?}"),
        }
        assert!(matches!(
            cocg(&a, &Identity, &b, &mut x, 0.0, 10),
            Err(FemError::InvalidParameter { field: "rtol", .. })
        ));
        assert!(matches!(
            cocg(&a, &Identity, &b[1..], &mut x, 1e-6, 10),
            Err(FemError::LengthMismatch {
                what: "right-hand side",
                ..
            })
        ));
        let mut nan = b.clone();
        nan[7] = c64::new(f64::NAN, 0.0);
        assert!(matches!(
            cocg(&a, &Identity, &nan, &mut x, 1e-6, 10),
            Err(FemError::NonFinite { index: 7, .. })
        ));
        let zero = vec![c64::new(0.0, 0.0); b.len()];
        x.iter_mut().for_each(|v| *v = c64::new(1.0, 1.0));
        let info = cocg(&a, &Identity, &zero, &mut x, 1e-6, 10).unwrap();
        assert_eq!(info.iterations, 0);
        assert!(x.iter().all(|v| *v == c64::new(0.0, 0.0)));
    }

    #[test]
    fn cocg_gives_the_same_bits_on_one_and_two_threads() {
        // large enough that the chunked reductions and the parallel products split
        let mesh = Arc::new(rectangle([0.0; 2], [1.0; 2], [70, 70], None).unwrap());
        let space = FunctionSpace::new(mesh, Order::P2);
        assert!(space.n_dofs() > 4 * CHUNK);
        let k = stiffness(&space, |_, _| 1.0).unwrap();
        let m = mass(&space, |_, _| 1.0).unwrap();
        let f = load(&space, &Constant(1.0), 0.0).unwrap();
        let a = ComplexCscMatrix::from_parts(&k, &m.lin_comb(100.0, 0.0, &m).unwrap()).unwrap();
        let b: Vec<c64> = f.iter().map(|&v| c64::new(v, -v)).collect();
        let pre = ComplexJacobi::new(&a).unwrap();
        let run = |t: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .unwrap()
                .install(|| {
                    let mut x = vec![c64::new(0.0, 0.0); b.len()];
                    let info = cocg(&a, &pre, &b, &mut x, 1e-9, 5000).unwrap();
                    (info.iterations, x)
                })
        };
        let (i1, x1) = run(1);
        let (i2, x2) = run(2);
        assert_eq!(i1, i2);
        assert!(
            x1.iter()
                .zip(&x2)
                .all(|(p, q)| p.re.to_bits() == q.re.to_bits() && p.im.to_bits() == q.im.to_bits())
        );
    }
}
