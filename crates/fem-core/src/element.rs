//! Reference finite elements behind the [`ReferenceElement`] trait: P1 and P2 Lagrange on
//! the reference interval, triangle and tetrahedron.
//!
//! With barycentric coordinates `λ0 = 1 − Σξ_k`, `λ_k = ξ_{k−1}`, the Lagrange bases are
//! (Ciarlet 1978, §2.2; Zienkiewicz & Taylor, vol. 1, §8.8):
//!
//! ```text
//! P1:  φ_i = λ_i                                   (vertices)
//! P2:  φ_i = λ_i (2λ_i − 1)                         (vertices)
//!      φ_e = 4 λ_a λ_b,   e = (a, b)                (edge midpoints)
//! ```
//!
//! Local order: vertices, then edges `(0,1), (1,2), (0,2), (0,3), (1,3), (2,3)` (the first
//! one, three or six for the interval, triangle, tetrahedron). A vector-valued element
//! (the lowest-order Nédélec element of the eddy-current solver, [`crate::nedelec`])
//! implements [`VectorElement`]: reference values and reference curls, mapped to the
//! cell by the covariant Piola map in [`crate::edge_space`].

use serde::{Deserialize, Serialize};

/// Polynomial order of a Lagrange space.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Order {
    /// Linear: one degree of freedom per vertex.
    P1,
    /// Quadratic: vertices and edge midpoints.
    P2,
}

impl Order {
    /// Polynomial degree, 1 or 2.
    pub fn degree(self) -> usize {
        match self {
            Order::P1 => 1,
            Order::P2 => 2,
        }
    }
}

/// Local edges of a simplex of dimension 1, 2 or 3 (the first 1, 3 or 6).
pub const EDGES: [(usize, usize); 6] = [(0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3)];

/// Number of edges of a simplex of dimension `s`.
pub fn n_edges(s: usize) -> usize {
    match s {
        1 => 1,
        2 => 3,
        _ => 6,
    }
}

/// A scalar reference element: basis values and reference gradients at a reference point.
pub trait ReferenceElement: Send + Sync {
    /// Dimension of the reference simplex (1, 2 or 3).
    fn ref_dim(&self) -> usize;
    /// Number of basis functions.
    fn n_basis(&self) -> usize;
    /// Polynomial degree of the basis (for choosing quadrature).
    fn degree(&self) -> usize;
    /// Basis values at reference point `xi` into `out[..n_basis]`.
    fn values(&self, xi: &[f64; 3], out: &mut [f64]);
    /// Reference gradients `∂φ/∂ξ` at `xi` into `out[..n_basis]` (unused components 0).
    fn gradients(&self, xi: &[f64; 3], out: &mut [[f64; 3]]);
}

/// A vector-valued reference element for `H(curl)`: basis values `ŵ_i(ξ)` and curls
/// `∇̂×ŵ_i(ξ)` on the reference simplex (in 2D the scalar curl is the z component).
/// Physical values follow by the covariant Piola map `w = J^{−T} ŵ`, `∇×w = J ∇̂×ŵ / det J`
/// (Monk 2003, *Finite Element Methods for Maxwell's Equations*, §3.9).
pub trait VectorElement: Send + Sync {
    /// Dimension of the reference simplex (2 or 3).
    fn ref_dim(&self) -> usize;
    /// Number of basis functions.
    fn n_basis(&self) -> usize;
    /// Polynomial degree of the basis values (for choosing quadrature).
    fn degree(&self) -> usize;
    /// Polynomial degree of the curls.
    fn curl_degree(&self) -> usize;
    /// Reference basis values at `xi` into `out[..n_basis]`.
    fn values(&self, xi: &[f64; 3], out: &mut [nalgebra::Vector3<f64>]);
    /// Reference curls at `xi` into `out[..n_basis]`.
    fn curls(&self, xi: &[f64; 3], out: &mut [nalgebra::Vector3<f64>]);
}

/// Lagrange element of order `order` on the simplex of dimension `ref_dim`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Lagrange {
    /// 1 (interval), 2 (triangle), 3 (tetrahedron).
    pub ref_dim: usize,
    /// P1 or P2.
    pub order: Order,
}

impl Lagrange {
    fn bary(&self, xi: &[f64; 3]) -> [f64; 4] {
        let mut l = [0.0; 4];
        let mut s = 0.0;
        for k in 0..self.ref_dim {
            l[k + 1] = xi[k];
            s += xi[k];
        }
        l[0] = 1.0 - s;
        l
    }
    /// Reference gradient of λ_i.
    fn dbary(&self, i: usize) -> [f64; 3] {
        let mut g = [0.0; 3];
        if i == 0 {
            for gk in g.iter_mut().take(self.ref_dim) {
                *gk = -1.0;
            }
        } else {
            g[i - 1] = 1.0;
        }
        g
    }
}

impl ReferenceElement for Lagrange {
    fn ref_dim(&self) -> usize {
        self.ref_dim
    }
    fn n_basis(&self) -> usize {
        let nv = self.ref_dim + 1;
        match self.order {
            Order::P1 => nv,
            Order::P2 => nv + n_edges(self.ref_dim),
        }
    }
    fn degree(&self) -> usize {
        self.order.degree()
    }
    fn values(&self, xi: &[f64; 3], out: &mut [f64]) {
        let l = self.bary(xi);
        let nv = self.ref_dim + 1;
        match self.order {
            Order::P1 => out[..nv].copy_from_slice(&l[..nv]),
            Order::P2 => {
                for i in 0..nv {
                    out[i] = l[i] * (2.0 * l[i] - 1.0);
                }
                for (e, &(a, b)) in EDGES[..n_edges(self.ref_dim)].iter().enumerate() {
                    out[nv + e] = 4.0 * l[a] * l[b];
                }
            }
        }
    }
    fn gradients(&self, xi: &[f64; 3], out: &mut [[f64; 3]]) {
        let l = self.bary(xi);
        let nv = self.ref_dim + 1;
        match self.order {
            Order::P1 => {
                for (i, o) in out.iter_mut().enumerate().take(nv) {
                    *o = self.dbary(i);
                }
            }
            Order::P2 => {
                for (i, o) in out.iter_mut().enumerate().take(nv) {
                    let g = self.dbary(i);
                    let f = 4.0 * l[i] - 1.0;
                    *o = [f * g[0], f * g[1], f * g[2]];
                }
                for (e, &(a, b)) in EDGES[..n_edges(self.ref_dim)].iter().enumerate() {
                    let (ga, gb) = (self.dbary(a), self.dbary(b));
                    out[nv + e] = [
                        4.0 * (ga[0] * l[b] + l[a] * gb[0]),
                        4.0 * (ga[1] * l[b] + l[a] * gb[1]),
                        4.0 * (ga[2] * l[b] + l[a] * gb[2]),
                    ];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference nodes: vertices then edge midpoints.
    fn nodes(s: usize) -> Vec<[f64; 3]> {
        let mut v = vec![[0.0; 3]];
        for k in 0..s {
            let mut p = [0.0; 3];
            p[k] = 1.0;
            v.push(p);
        }
        let verts = v.clone();
        for &(a, b) in &EDGES[..n_edges(s)] {
            let (pa, pb) = (verts[a], verts[b]);
            v.push([
                (pa[0] + pb[0]) / 2.0,
                (pa[1] + pb[1]) / 2.0,
                (pa[2] + pb[2]) / 2.0,
            ]);
        }
        v
    }

    #[test]
    fn lagrange_bases_are_nodal_partitions_of_unity_with_consistent_gradients() {
        for s in 1..=3 {
            for order in [Order::P1, Order::P2] {
                let el = Lagrange { ref_dim: s, order };
                let n = el.n_basis();
                let pts = nodes(s);
                let mut v = vec![0.0; n];
                for (i, p) in pts.iter().take(n).enumerate() {
                    el.values(p, &mut v);
                    for (j, vj) in v.iter().enumerate() {
                        let want = if i == j { 1.0 } else { 0.0 };
                        assert!(
                            (vj - want).abs() < 1e-14,
                            "s {s} {order:?} node {i} basis {j}"
                        );
                    }
                }
                // gradients against central differences at an interior point
                let xi = [0.21, 0.17, 0.13];
                let mut g = vec![[0.0; 3]; n];
                el.gradients(&xi, &mut g);
                let (mut vp, mut vm) = (vec![0.0; n], vec![0.0; n]);
                for k in 0..s {
                    let (mut a, mut b) = (xi, xi);
                    a[k] += 1e-6;
                    b[k] -= 1e-6;
                    el.values(&a, &mut vp);
                    el.values(&b, &mut vm);
                    for j in 0..n {
                        let fd = (vp[j] - vm[j]) / 2e-6;
                        assert!((fd - g[j][k]).abs() < 1e-8);
                    }
                }
                el.values(&xi, &mut v);
                assert!((v.iter().sum::<f64>() - 1.0).abs() < 1e-14);
            }
        }
    }
}
