//! Verification cases of the 3D (Nédélec, `H(curl)`) eddy-current path:
//!
//! - `em-mms-nedelec`: a manufactured solution of `∇×(ν∇×E) + κE = f` on the unit cube
//!   with the lowest-order Nédélec element of `fem-core`: observed orders of the L2 and
//!   curl errors, fitted by least squares over at least three meshes (first order
//!   expected: Monk 2003, Thm. 5.41; Roache 2002 for the method of manufactured
//!   solutions).

use crate::case::{Case, CaseError, Context, Kind};
use crate::record::Row;
use fem_core::edge_space::{add_curl_curl, add_edge_mass, edge_load, integrate_edge};
use fem_core::{EdgeSpace, LinearSolver, SolverOptions, assembly, generate};
use nalgebra::{Point3, Vector3};
use std::f64::consts::PI;
use std::sync::Arc;

/// The cases of the 3D eddy-current path.
pub fn cases() -> Vec<Case> {
    let v = |krate, name, summary, run| Case {
        name,
        krate,
        kind: Kind::Verify,
        summary,
        run,
    };
    vec![v(
        "fem-core",
        "em-mms-nedelec",
        "Manufactured solution E = (sin πy, sin πz, sin πx) of curl ν curl E + κE = f on the unit cube, lowest-order Nédélec tetrahedra, n×E prescribed: observed orders of ‖E − E_h‖ and ‖curl(E − E_h)‖ fitted over ≥ 3 meshes, first order expected.",
        mms_nedelec,
    )]
}

fn ferr(doing: &str) -> impl Fn(fem_core::FemError) -> CaseError + '_ {
    move |e| CaseError::from_err(doing, e)
}

/// Least-squares slope of `y` against `x`.
fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

// ---- em-mms-nedelec ----------------------------------------------------------------

/// The manufactured field: `∇×E = −π(cos πz, cos πx, cos πy)` and `∇×∇×E = π²E`, so
/// `f = (νπ² + κ)E` for constant ν, κ.
fn mms_e(x: &Point3<f64>) -> Vector3<f64> {
    Vector3::new((PI * x.y).sin(), (PI * x.z).sin(), (PI * x.x).sin())
}

fn mms_curl(x: &Point3<f64>) -> Vector3<f64> {
    -PI * Vector3::new((PI * x.z).cos(), (PI * x.x).cos(), (PI * x.y).cos())
}

/// The errors `(h, ‖E − E_h‖, ‖∇×(E − E_h)‖)` on the `n³`-cube Kuhn mesh of the unit
/// cube, with the discrete operator `curl_scale·∇×ν∇× + mass_scale·κ` against the
/// right-hand side of the true operator (scales ≠ 1 make a wrong operator, which the
/// case must reject).
pub fn mms_errors(
    n: usize,
    curl_scale: f64,
    mass_scale: f64,
) -> Result<(f64, f64, f64), CaseError> {
    let (nu, kappa) = (1.0, 1.0);
    let mesh = Arc::new(generate::cuboid([0.0; 3], [1.0; 3], [n; 3], None).map_err(ferr("mesh"))?);
    let space = EdgeSpace::new(mesh);
    let mut a = assembly::pattern(&space);
    add_curl_curl(&space, &mut a, curl_scale, |_, _| nu).map_err(ferr("curl-curl"))?;
    add_edge_mass(&space, &mut a, mass_scale, |_, _| kappa).map_err(ferr("mass"))?;
    // f is smooth: a degree-4 rule makes its quadrature error (h⁴) invisible at h¹
    let mut b =
        edge_load(&space, 4, |_, x| mms_e(x) * (nu * PI * PI + kappa)).map_err(ferr("load"))?;
    // n×E = n×E_exact on the boundary: the interpolated edge moments, eliminated
    let exact = space.interpolate(mms_e);
    let nd = space.n_dofs();
    let mut fixed = vec![false; nd];
    let mut g = vec![0.0; nd];
    for tag in 1..=6 {
        for d in space.boundary_dofs(tag) {
            fixed[d] = true;
            g[d] = exact[d];
        }
    }
    let coupling = a.eliminate(&fixed);
    let mut cg = vec![0.0; nd];
    coupling.mul_vec(&g, &mut cg);
    for i in 0..nd {
        b[i] = if fixed[i] { g[i] } else { b[i] - cg[i] };
    }
    let e = LinearSolver::new(&a, SolverOptions::default())
        .map_err(ferr("factorisation"))?
        .solve(&b)
        .map_err(ferr("solve"))?;
    // the errors by a degree-4 rule per cell (the integrands are smooth on each cell)
    let l2 = integrate_edge(&space, 4, |cv, q| {
        (cv.value_at(&e, q) - mms_e(&cv.points[q])).norm_squared()
    })
    .map_err(ferr("L2 error"))?
    .sqrt();
    let curl = integrate_edge(&space, 4, |cv, q| {
        (cv.curl_at(&e, q) - mms_curl(&cv.points[q])).norm_squared()
    })
    .map_err(ferr("curl error"))?
    .sqrt();
    Ok((1.0 / n as f64, l2, curl))
}

/// The rows of the MMS case for the meshes `ns` and the operator scales.
pub fn mms_rows(ns: &[usize], curl_scale: f64, mass_scale: f64) -> Result<Vec<Row>, CaseError> {
    let (mut lh, mut le, mut lc) = (Vec::new(), Vec::new(), Vec::new());
    let mut rows = Vec::new();
    for &n in ns {
        let (h, l2, curl) = mms_errors(n, curl_scale, mass_scale)?;
        rows.push(Row::measured(&format!("l2_error_n{n}"), l2, "1"));
        rows.push(Row::measured(&format!("curl_error_n{n}"), curl, "1/m"));
        lh.push(h.ln());
        le.push(l2.ln());
        lc.push(curl.ln());
    }
    // first order for the lowest-order Nédélec element of the first kind, in both the L2
    // norm and the curl seminorm (Monk 2003, Thm. 5.41). The band 0.9–1.2 admits the
    // pre-asymptotic curvature of a fit over a few coarse meshes and rejects both a
    // stalled error (order ≈ 0, a wrong operator) and a spurious higher order.
    rows.push(Row::range(
        "l2_order",
        slope(&lh, &le),
        Some(0.9),
        Some(1.2),
        "1",
    ));
    rows.push(Row::range(
        "curl_order",
        slope(&lh, &lc),
        Some(0.9),
        Some(1.2),
        "1",
    ));
    Ok(rows)
}

fn mms_nedelec(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let ns: &[usize] = if ctx.full() {
        &[4, 8, 12, 16, 24]
    } else {
        &[2, 4, 8]
    };
    mms_rows(ns, 1.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wrong_operator_fails_the_order_rows() {
        // the mass term halved: the discrete field converges to (π²+1)/(π²+½)·E, the
        // error stalls near 4.6 % and both fitted orders drop towards zero
        for (c, m) in [(1.0, 0.5), (2.0, 1.0)] {
            let rows = mms_rows(&[2, 4, 8], c, m).unwrap();
            for q in ["l2_order", "curl_order"] {
                let r = rows.iter().find(|r| r.quantity == q).unwrap();
                assert!(!r.ok(), "scales ({c}, {m}): {q} = {} passed", r.value);
            }
        }
    }
}
