//! Quadrature on the reference triangle `{ξ, η ≥ 0, ξ + η ≤ 1}` (area 1/2) and the
//! reference tetrahedron `{ξ, η, ζ ≥ 0, ξ + η + ζ ≤ 1}` (volume 1/6), and on the
//! reference interval `[0, 1]` for boundary edges.
//!
//! Degrees 1 and 2 use the classical symmetric rules (centroid; the 3-point rule at
//! `(1/6, 1/6)`, the 4-point rule at `a = (5 + 3√5)/20`, `b = (5 − √5)/20`, Stroud 1971).
//! Higher degrees use the collapsed (Duffy / conical-product) Gauss–Legendre rule
//! (Stroud 1971, §2.7; Karniadakis & Sherwin 2005, §4.1): with `x = u`, `y = v(1 − u)`
//! (triangle, Jacobian `1 − u`) and `z = w(1 − u)(1 − v)` (tetrahedron, Jacobian
//! `(1 − u)²(1 − v)`), an `n`-point Gauss–Legendre rule per direction integrates
//! polynomials of total degree `d` exactly when `2n − 1 ≥ d + 1` (triangle) or
//! `2n − 1 ≥ d + 2` (tetrahedron). All weights are positive.

use crate::mesh::Dim;

/// A quadrature rule on a reference simplex: points (reference coordinates, only the
/// first `dim` entries used) and weights summing to the reference measure.
#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    /// Points in reference coordinates `(ξ, η, ζ)`.
    pub points: Vec<[f64; 3]>,
    /// Weights; `Σ w = 1/2` (triangle), `1/6` (tetrahedron), `1` (interval).
    pub weights: Vec<f64>,
}

/// Gauss–Legendre points and weights on `[0, 1]` (`n` points, exact to degree `2n − 1`),
/// by Newton's method on the Legendre polynomial `P_n` (Golub–Welsch-free, to 1e-15).
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let n = n.max(1);
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n {
        // Tricomi's initial guess for the i-th root of P_n on [-1, 1]
        let mut t = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, t);
            for k in 2..=n {
                let k = k as f64;
                let p2 = ((2.0 * k - 1.0) * t * p1 - (k - 1.0) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            let pn = if n == 1 { t } else { p1 };
            let pm = if n == 1 { 1.0 } else { p0 };
            dp = n as f64 * (t * pn - pm) / (t * t - 1.0);
            let dt = pn / dp;
            t -= dt;
            if dt.abs() < 1e-16 {
                break;
            }
        }
        x[i] = 0.5 * (1.0 - t);
        w[i] = 1.0 / ((1.0 - t * t) * dp * dp);
    }
    (x, w)
}

/// A rule on the reference interval `[0, 1]` exact to `degree`.
pub fn interval(degree: usize) -> Rule {
    let (x, w) = gauss_legendre(degree / 2 + 1);
    Rule {
        points: x.iter().map(|&x| [x, 0.0, 0.0]).collect(),
        weights: w,
    }
}

/// A rule on the reference triangle exact for polynomials of total degree `degree`.
pub fn triangle(degree: usize) -> Rule {
    match degree {
        0 | 1 => Rule {
            points: vec![[1.0 / 3.0, 1.0 / 3.0, 0.0]],
            weights: vec![0.5],
        },
        2 => Rule {
            points: vec![
                [1.0 / 6.0, 1.0 / 6.0, 0.0],
                [2.0 / 3.0, 1.0 / 6.0, 0.0],
                [1.0 / 6.0, 2.0 / 3.0, 0.0],
            ],
            weights: vec![1.0 / 6.0; 3],
        },
        d => {
            let (x, w) = gauss_legendre((d + 2).div_ceil(2));
            let mut r = Rule {
                points: vec![],
                weights: vec![],
            };
            for (u, wu) in x.iter().zip(&w) {
                for (v, wv) in x.iter().zip(&w) {
                    r.points.push([*u, v * (1.0 - u), 0.0]);
                    r.weights.push(wu * wv * (1.0 - u));
                }
            }
            r
        }
    }
}

/// A rule on the reference tetrahedron exact for polynomials of total degree `degree`.
pub fn tetrahedron(degree: usize) -> Rule {
    match degree {
        0 | 1 => Rule {
            points: vec![[0.25; 3]],
            weights: vec![1.0 / 6.0],
        },
        2 => {
            let a = (5.0 + 3.0 * 5f64.sqrt()) / 20.0;
            let b = (5.0 - 5f64.sqrt()) / 20.0;
            Rule {
                points: vec![[b, b, b], [a, b, b], [b, a, b], [b, b, a]],
                weights: vec![1.0 / 24.0; 4],
            }
        }
        d => {
            let (x, w) = gauss_legendre((d + 3).div_ceil(2));
            let mut r = Rule {
                points: vec![],
                weights: vec![],
            };
            for (u, wu) in x.iter().zip(&w) {
                for (v, wv) in x.iter().zip(&w) {
                    for (s, ws) in x.iter().zip(&w) {
                        let y = v * (1.0 - u);
                        let z = s * (1.0 - u) * (1.0 - v);
                        r.points.push([*u, y, z]);
                        r.weights
                            .push(wu * wv * ws * (1.0 - u) * (1.0 - u) * (1.0 - v));
                    }
                }
            }
            r
        }
    }
}

/// A cell rule for `dim` exact to `degree`.
pub fn cell_rule(dim: Dim, degree: usize) -> Rule {
    match dim {
        Dim::Two => triangle(degree),
        Dim::Three => tetrahedron(degree),
    }
}

/// A facet rule (interval in 2D, triangle in 3D) exact to `degree`.
pub fn facet_rule(dim: Dim, degree: usize) -> Rule {
    match dim {
        Dim::Two => interval(degree),
        Dim::Three => triangle(degree),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fact(n: u32) -> f64 {
        (1..=n).map(f64::from).product()
    }

    #[test]
    fn exact_on_monomials_up_to_the_degree() {
        // ∫_T ξ^a η^b = a! b! / (a + b + 2)!;  ∫_K ξ^a η^b ζ^c = a! b! c! / (a + b + c + 3)!
        for deg in 0..=8u32 {
            let r = triangle(deg as usize);
            for a in 0..=deg {
                for b in 0..=deg - a {
                    let q: f64 = r
                        .points
                        .iter()
                        .zip(&r.weights)
                        .map(|(p, w)| w * p[0].powi(a as i32) * p[1].powi(b as i32))
                        .sum();
                    let exact = fact(a) * fact(b) / fact(a + b + 2);
                    assert!((q - exact).abs() < 1e-14, "tri deg {deg} a {a} b {b}");
                }
            }
            let r = tetrahedron(deg as usize);
            for a in 0..=deg {
                for b in 0..=deg - a {
                    for c in 0..=deg - a - b {
                        let q: f64 = r
                            .points
                            .iter()
                            .zip(&r.weights)
                            .map(|(p, w)| {
                                w * p[0].powi(a as i32) * p[1].powi(b as i32) * p[2].powi(c as i32)
                            })
                            .sum();
                        let exact = fact(a) * fact(b) * fact(c) / fact(a + b + c + 3);
                        assert!((q - exact).abs() < 1e-14, "tet deg {deg} {a} {b} {c}");
                    }
                }
            }
            let r = interval(deg as usize);
            let q: f64 = r
                .points
                .iter()
                .zip(&r.weights)
                .map(|(p, w)| w * p[0].powi(deg as i32))
                .sum();
            assert!((q - 1.0 / (deg as f64 + 1.0)).abs() < 1e-14);
        }
    }
}
