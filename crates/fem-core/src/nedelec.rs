//! The lowest-order Nédélec element of the first kind (Whitney edge element) on
//! triangles and tetrahedra, with the oriented global edges of a mesh and the covariant
//! Piola map: the building block of an `H(curl)` (3D eddy-current) formulation.
//!
//! For the local edge `e = (a, b)` of a simplex with barycentric coordinates `λ`, the
//! basis function and its curl are (Nédélec 1980; Bossavit 1988, "Whitney forms")
//!
//! ```text
//! w_e = λ_a ∇λ_b − λ_b ∇λ_a,        ∇×w_e = 2 ∇λ_a × ∇λ_b,
//! ```
//!
//! with the degree of freedom `∫_e u·t ds` (`t` the unit tangent from `a` to `b`), for
//! which `∫_{e'} w_e·t ds = δ_{ee'}`. On an affine cell `x = x0 + Jξ` the covariant Piola
//! map `w = J^{−T} ŵ` keeps tangential traces, and `∇×w = J (∇̂×ŵ) / det J` in 3D
//! (`(∇̂×ŵ)/det J` for the scalar curl in 2D) (Monk 2003, *Finite Element Methods for
//! Maxwell's Equations*, §3.9). A global edge runs from its lower to its higher node
//! index; a local edge whose nodes run the other way takes the sign −1, which makes the
//! tangential component continuous across cells.

use crate::element::{EDGES, VectorElement, n_edges};
use crate::space::CellGeometry;
use nalgebra::{Matrix3, Vector3};

/// The lowest-order Nédélec (first kind) reference element on the simplex of dimension
/// `ref_dim` (2: triangle, 3 edges; 3: tetrahedron, 6 edges). Local edges in the order of
/// [`crate::element::EDGES`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Nedelec1 {
    /// 2 or 3.
    pub ref_dim: usize,
}

impl Nedelec1 {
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
    fn dbary(&self, i: usize) -> Vector3<f64> {
        let mut g = Vector3::zeros();
        if i == 0 {
            for k in 0..self.ref_dim {
                g[k] = -1.0;
            }
        } else {
            g[i - 1] = 1.0;
        }
        g
    }
}

impl VectorElement for Nedelec1 {
    fn ref_dim(&self) -> usize {
        self.ref_dim
    }
    /// Number of basis functions (edges: 3 or 6).
    fn n_basis(&self) -> usize {
        n_edges(self.ref_dim)
    }
    fn degree(&self) -> usize {
        1
    }
    fn curl_degree(&self) -> usize {
        0
    }
    /// `ŵ_e = λ_a ∇̂λ_b − λ_b ∇̂λ_a`.
    fn values(&self, xi: &[f64; 3], out: &mut [Vector3<f64>]) {
        let l = self.bary(xi);
        for (e, &(a, b)) in EDGES[..self.n_basis()].iter().enumerate() {
            out[e] = self.dbary(b) * l[a] - self.dbary(a) * l[b];
        }
    }
    /// `∇̂×ŵ_e = 2 ∇̂λ_a × ∇̂λ_b` (constant).
    fn curls(&self, _xi: &[f64; 3], out: &mut [Vector3<f64>]) {
        for (e, &(a, b)) in EDGES[..self.n_basis()].iter().enumerate() {
            out[e] = self.dbary(a).cross(&self.dbary(b)) * 2.0;
        }
    }
}

/// Physical value `J^{−T} ŵ` of a reference edge function on the cell of `geo`.
pub fn piola_value(geo: &CellGeometry, w_ref: &Vector3<f64>) -> Vector3<f64> {
    geo.inv_transpose * w_ref
}

/// Physical curl `J ĉ / det J` of a reference curl `ĉ` (3D; in 2D the z component is
/// `ĉ_z / det J`, which the same formula gives since `J` has the identity in its last
/// row and column). `det J` is the signed determinant, positive on a valid mesh.
pub fn piola_curl(geo: &CellGeometry, c_ref: &Vector3<f64>) -> Vector3<f64> {
    let j: &Matrix3<f64> = &geo.jacobian;
    j * c_ref / geo.det
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generate::cuboid;
    use crate::mesh::Mesh;
    use crate::quadrature::gauss_legendre;
    use crate::space::cell_geometry;
    use crate::topology::EdgeMap;
    use nalgebra::Point3;

    /// `∫_edge u·t ds` of the global edge `(p, q)` for a field `u`, by 4-point Gauss.
    fn edge_moment(
        u: &dyn Fn(&Point3<f64>) -> Vector3<f64>,
        p: Point3<f64>,
        q: Point3<f64>,
    ) -> f64 {
        let (x, w) = gauss_legendre(4);
        let t = q - p;
        x.iter()
            .zip(&w)
            .map(|(s, ws)| ws * u(&(p + t * *s)).dot(&t))
            .sum()
    }

    #[test]
    fn reference_dofs_are_kronecker_and_curls_match_differences() {
        for d in [2, 3] {
            let el = Nedelec1 { ref_dim: d };
            let n = el.n_basis();
            let verts: Vec<Point3<f64>> = (0..=d)
                .map(|k| {
                    let mut p = Point3::origin();
                    if k > 0 {
                        p[k - 1] = 1.0;
                    }
                    p
                })
                .collect();
            for e in 0..n {
                let u = |x: &Point3<f64>| {
                    let mut out = vec![Vector3::zeros(); n];
                    el.values(&[x.x, x.y, x.z], &mut out);
                    out[e]
                };
                for (f, &(a, b)) in EDGES[..n].iter().enumerate() {
                    let m = edge_moment(&u, verts[a], verts[b]);
                    let want = if e == f { 1.0 } else { 0.0 };
                    assert!((m - want).abs() < 1e-14, "dim {d} basis {e} edge {f}: {m}");
                }
            }
            // the curl against central differences of the values
            let xi = [0.2, 0.3, if d == 3 { 0.1 } else { 0.0 }];
            let mut c = vec![Vector3::zeros(); n];
            el.curls(&xi, &mut c);
            let h = 1e-6;
            let mut jac = vec![Matrix3::zeros(); n];
            for k in 0..d {
                let (mut p, mut m) = (xi, xi);
                p[k] += h;
                m[k] -= h;
                let (mut vp, mut vm) = (vec![Vector3::zeros(); n], vec![Vector3::zeros(); n]);
                el.values(&p, &mut vp);
                el.values(&m, &mut vm);
                for e in 0..n {
                    let dv = (vp[e] - vm[e]) / (2.0 * h);
                    for r in 0..3 {
                        jac[e][(r, k)] = dv[r];
                    }
                }
            }
            for e in 0..n {
                let g = &jac[e];
                let curl = Vector3::new(
                    g[(2, 1)] - g[(1, 2)],
                    g[(0, 2)] - g[(2, 0)],
                    g[(1, 0)] - g[(0, 1)],
                );
                assert!((curl - c[e]).norm() < 1e-8, "dim {d} basis {e}");
            }
        }
    }

    #[test]
    fn interpolation_reproduces_the_lowest_order_space_with_continuous_tangents() {
        // u = a + b × x lies in the lowest-order Nédélec space; curl u = 2b
        let a = Vector3::new(0.3, -1.2, 0.7);
        let b = Vector3::new(0.5, 0.25, -2.0);
        let u = move |x: &Point3<f64>| a + b.cross(&x.coords);
        let mesh = cuboid([0.0; 3], [1.0, 0.7, 0.4], [2, 2, 2], None).unwrap();
        // skew the box so that the cells are not axis-aligned
        let mesh = {
            let nodes: Vec<Point3<f64>> = mesh
                .nodes()
                .iter()
                .map(|p| Point3::new(p.x + 0.3 * p.y, p.y + 0.2 * p.z, p.z + 0.1 * p.x))
                .collect();
            let cells: Vec<usize> = (0..mesh.n_cells())
                .flat_map(|c| mesh.cell(c).to_vec())
                .collect();
            Mesh::new(
                crate::mesh::Dim::Three,
                nodes,
                cells,
                mesh.regions().to_vec(),
                vec![],
                vec![],
            )
            .unwrap()
        };
        let edges = EdgeMap::new(&mesh);
        let dofs: Vec<f64> = (0..edges.n_edges())
            .map(|i| {
                let (p, q) = edges.nodes(i);
                edge_moment(&u, mesh.nodes()[p], mesh.nodes()[q])
            })
            .collect();
        let el = Nedelec1 { ref_dim: 3 };
        let mut w = vec![Vector3::zeros(); 6];
        let mut c = vec![Vector3::zeros(); 6];
        el.curls(&[0.0; 3], &mut c);
        let eval = |cell: usize, xi: &[f64; 3], w: &mut Vec<Vector3<f64>>| {
            let geo = cell_geometry(&mesh, cell);
            el.values(xi, w);
            let (mut v, mut cu) = (Vector3::zeros(), Vector3::zeros());
            for (k, (&e, &s)) in edges
                .cell_edges(cell)
                .iter()
                .zip(edges.cell_signs(cell))
                .enumerate()
            {
                v += piola_value(&geo, &w[k]) * (s * dofs[e]);
                cu += piola_curl(&geo, &c[k]) * (s * dofs[e]);
            }
            (v, cu, geo.map(xi))
        };
        for cell in 0..mesh.n_cells() {
            let (v, cu, x) = eval(cell, &[0.1, 0.2, 0.3], &mut w);
            assert!((v - u(&x)).norm() < 1e-12, "cell {cell}");
            assert!((cu - 2.0 * b).norm() < 1e-12, "cell {cell}");
        }
        // a field that is not in the space (random DOFs) still has continuous tangential
        // components across every interior face: check at the centroid of the faces of
        // cell 0 against the neighbour sharing them
        let rnd: Vec<f64> = (0..edges.n_edges())
            .map(|i| ((i * 7919 % 101) as f64) / 50.0 - 1.0)
            .collect();
        let value = |cell: usize, x: &Point3<f64>, w: &mut Vec<Vector3<f64>>| {
            let geo = cell_geometry(&mesh, cell);
            let xi_v = geo.jacobian.try_inverse().unwrap() * (x - geo.origin);
            el.values(&[xi_v.x, xi_v.y, xi_v.z], w);
            let mut v = Vector3::zeros();
            for (k, (&e, &s)) in edges
                .cell_edges(cell)
                .iter()
                .zip(edges.cell_signs(cell))
                .enumerate()
            {
                v += piola_value(&geo, &w[k]) * (s * rnd[e]);
            }
            v
        };
        let mut checked = 0;
        for c0 in 0..mesh.n_cells() {
            let v0 = mesh.cell(c0).to_vec();
            for c1 in c0 + 1..mesh.n_cells() {
                let shared: Vec<usize> = mesh
                    .cell(c1)
                    .iter()
                    .copied()
                    .filter(|v| v0.contains(v))
                    .collect();
                if shared.len() != 3 {
                    continue;
                }
                let p: Vec<Point3<f64>> = shared.iter().map(|&v| mesh.nodes()[v]).collect();
                let x = Point3::from((p[0].coords + p[1].coords + p[2].coords) / 3.0);
                let n = (p[1] - p[0]).cross(&(p[2] - p[0])).normalize();
                let (a0, a1) = (value(c0, &x, &mut w), value(c1, &x, &mut w));
                let t0 = a0 - n * a0.dot(&n);
                let t1 = a1 - n * a1.dot(&n);
                assert!((t0 - t1).norm() < 1e-12, "cells {c0} {c1}");
                checked += 1;
            }
        }
        assert!(checked > 50, "{checked} interior faces checked");
    }
}
