//! The lowest-order Nédélec (edge) function space on a mesh, `V_h ⊂ H(curl)`, and the
//! assembly of its forms through the common [`crate::dofmap::DofMap`] seam.
//!
//! One DOF per global edge ([`EdgeMap`]), the moment `u_e = ∫_e u·t ds` along the edge
//! from its lower- to its higher-numbered node. On cell `K` (affine, `x = x0 + Jξ`) the
//! local basis function of local edge `k` is the Piola-mapped reference function times
//! the orientation sign `s_k`,
//!
//! ```text
//! w_k(x) = s_k J^{−T} ŵ_k(ξ),      ∇×w_k(x) = s_k J (∇̂×ŵ_k) / det J,
//! ```
//!
//! (covariant Piola map; Monk 2003, §3.9), which keeps the tangential trace continuous
//! across faces. The cell values ([`EdgeCellValues`]) hold the mapped values in the
//! *local* orientation; the assembly applies the signs when scattering
//! ([`crate::assembly`]), and [`EdgeCellValues::value_at`] when evaluating.
//!
//! The gradients of the P1 Lagrange functions lie in this space: `∇ψ_n = Σ_e G_en w_e`
//! with the incidence matrix `G_en = +1` (n the edge's end), `−1` (its start) (the exact
//! sequence of Whitney forms; Bossavit 1988). [`EdgeSpace::gradient`] and
//! [`EdgeSpace::gradient_transpose`] apply `G` and `Gᵀ`.

use crate::assembly::{add_blocks, vector_blocks};
use crate::dofmap::DofMap;
use crate::element::VectorElement;
use crate::error::{FemError, Result};
use crate::mesh::Mesh;
use crate::nedelec::Nedelec1;
use crate::quadrature::{Rule, cell_rule, gauss_legendre};
use crate::space::{CellGeometry, cell_geometry};
use crate::sparse::CscMatrix;
use crate::topology::EdgeMap;
use nalgebra::{Point3, Vector3};
use rayon::prelude::*;
use std::sync::Arc;

/// The lowest-order Nédélec space on a triangle or tetrahedron mesh.
#[derive(Debug, Clone)]
pub struct EdgeSpace {
    mesh: Arc<Mesh>,
    edges: EdgeMap,
    element: Nedelec1,
}

impl DofMap for EdgeSpace {
    fn n_dofs(&self) -> usize {
        self.edges.n_edges()
    }
    fn n_cells(&self) -> usize {
        self.mesh.n_cells()
    }
    fn dofs_per_cell(&self) -> usize {
        self.edges.per_cell()
    }
    fn cell_dofs(&self, c: usize) -> &[usize] {
        self.edges.cell_edges(c)
    }
    fn cell_signs(&self, c: usize) -> Option<&[f64]> {
        Some(self.edges.cell_signs(c))
    }
}

impl EdgeSpace {
    /// The space on `mesh`.
    pub fn new(mesh: Arc<Mesh>) -> EdgeSpace {
        let edges = EdgeMap::new(&mesh);
        let element = Nedelec1 {
            ref_dim: mesh.dim().n(),
        };
        EdgeSpace {
            mesh,
            edges,
            element,
        }
    }
    /// The mesh.
    pub fn mesh(&self) -> &Arc<Mesh> {
        &self.mesh
    }
    /// The oriented edges (the DOF numbering).
    pub fn edges(&self) -> &EdgeMap {
        &self.edges
    }
    /// The reference element.
    pub fn element(&self) -> &Nedelec1 {
        &self.element
    }
    /// Number of DOFs (edges).
    pub fn n_dofs(&self) -> usize {
        self.edges.n_edges()
    }
    /// The affine geometry of cell `c`.
    pub fn geometry(&self, c: usize) -> CellGeometry {
        cell_geometry(&self.mesh, c)
    }
    /// The DOFs (edges) on the facets tagged `tag`, sorted, without repeats: where a
    /// tangential condition `n × u = n × g` is imposed.
    pub fn boundary_dofs(&self, tag: u32) -> Vec<usize> {
        self.edges.facet_edges(&self.mesh, tag)
    }
    /// The canonical interpolant of `u`: the edge moments `∫_e u·t ds` by 4-point
    /// Gauss–Legendre along each edge (exact for `u` of degree 7 along the edge).
    pub fn interpolate(&self, u: impl Fn(&Point3<f64>) -> Vector3<f64> + Sync) -> Vec<f64> {
        let (x, w) = gauss_legendre(4);
        let p = self.mesh.nodes();
        (0..self.n_dofs())
            .into_par_iter()
            .map(|i| {
                let (a, b) = self.edges.nodes(i);
                let t = p[b] - p[a];
                x.iter()
                    .zip(&w)
                    .map(|(s, ws)| ws * u(&(p[a] + t * *s)).dot(&t))
                    .sum()
            })
            .collect()
    }
    /// The physical basis functions of cell `c` at reference point `xi`, in the *global*
    /// orientation (signs applied), into `values[..n]` and `curls[..n]` (1/m and 1/m²
    /// per unit DOF).
    pub fn basis_at(
        &self,
        c: usize,
        xi: &[f64; 3],
        values: &mut [Vector3<f64>],
        curls: &mut [Vector3<f64>],
    ) {
        let geo = self.geometry(c);
        let n = self.element.n_basis();
        self.element.values(xi, values);
        self.element.curls(xi, curls);
        let s = self.edges.cell_signs(c);
        for k in 0..n {
            values[k] = geo.inv_transpose * values[k] * s[k];
            curls[k] = geo.jacobian * curls[k] * (s[k] / geo.det);
        }
    }
    /// `G φ`: the edge DOFs of `∇φ_h` for the P1 nodal values `φ` (one per node).
    pub fn gradient(&self, phi: &[f64]) -> Result<Vec<f64>> {
        if phi.len() != self.mesh.n_nodes() {
            return Err(FemError::LengthMismatch {
                what: "nodal values of the gradient",
                expected: self.mesh.n_nodes(),
                got: phi.len(),
            });
        }
        Ok((0..self.n_dofs())
            .map(|i| {
                let (a, b) = self.edges.nodes(i);
                phi[b] - phi[a]
            })
            .collect())
    }
    /// `Gᵀ b`: for a load vector `b_e = ∫ J·w_e`, entry `n` is `∫ J·∇ψ_n` (the weak
    /// divergence of `J` against the P1 function of node `n`, with the sign of
    /// `−∫ ∇·J ψ_n`). Summed in edge order (deterministic).
    pub fn gradient_transpose(&self, b: &[f64]) -> Result<Vec<f64>> {
        if b.len() != self.n_dofs() {
            return Err(FemError::LengthMismatch {
                what: "edge vector of the divergence",
                expected: self.n_dofs(),
                got: b.len(),
            });
        }
        let mut out = vec![0.0; self.mesh.n_nodes()];
        for (i, bi) in b.iter().enumerate() {
            let (a, c) = self.edges.nodes(i);
            out[c] += bi;
            out[a] -= bi;
        }
        Ok(out)
    }
}

/// What an edge-space kernel sees of one cell: the Piola-mapped basis values and curls
/// in the local orientation (the scatter applies [`EdgeCellValues::signs`]).
#[derive(Debug)]
pub struct EdgeCellValues<'a> {
    /// Cell index.
    pub cell: usize,
    /// Region (material) tag of the cell.
    pub region: u32,
    /// Affine geometry.
    pub geometry: &'a CellGeometry,
    /// Global DOFs (edges) of the cell.
    pub dofs: &'a [usize],
    /// Orientation signs of the local edges.
    pub signs: &'a [f64],
    /// Quadrature points in physical space, m.
    pub points: &'a [Point3<f64>],
    /// Quadrature weights times `|det J|`.
    pub weights: &'a [f64],
    /// Physical basis values `J^{−T} ŵ_i(ξ_q)`, `values[q·n + i]`, 1/m.
    pub values: &'a [Vector3<f64>],
    /// Physical curls `J ∇̂×ŵ_i / det J`, `curls[q·n + i]`, 1/m².
    pub curls: &'a [Vector3<f64>],
    /// Basis functions per cell, `n`.
    pub n: usize,
}

impl EdgeCellValues<'_> {
    /// The FE function with DOFs `u` at quadrature point `q`.
    pub fn value_at(&self, u: &[f64], q: usize) -> Vector3<f64> {
        (0..self.n).fold(Vector3::zeros(), |s, i| {
            s + self.values[q * self.n + i] * (self.signs[i] * u[self.dofs[i]])
        })
    }
    /// Its curl at quadrature point `q`.
    pub fn curl_at(&self, u: &[f64], q: usize) -> Vector3<f64> {
        (0..self.n).fold(Vector3::zeros(), |s, i| {
            s + self.curls[q * self.n + i] * (self.signs[i] * u[self.dofs[i]])
        })
    }
}

struct EdgeTables {
    rule: Rule,
    w: Vec<Vector3<f64>>,
    c: Vec<Vector3<f64>>,
}

fn edge_tables(space: &EdgeSpace, degree: usize) -> EdgeTables {
    let el = space.element();
    let rule = cell_rule(space.mesh().dim(), degree);
    let n = el.n_basis();
    let nq = rule.weights.len();
    let mut w = vec![Vector3::zeros(); nq * n];
    let mut c = vec![Vector3::zeros(); nq * n];
    for (q, p) in rule.points.iter().enumerate() {
        el.values(p, &mut w[q * n..(q + 1) * n]);
        el.curls(p, &mut c[q * n..(q + 1) * n]);
    }
    EdgeTables { rule, w, c }
}

/// Scratch buffers of one thread.
#[derive(Default)]
struct EdgeScratch {
    geo: Option<CellGeometry>,
    points: Vec<Point3<f64>>,
    weights: Vec<f64>,
    values: Vec<Vector3<f64>>,
    curls: Vec<Vector3<f64>>,
}

fn fill_edge_cell<'a>(
    space: &'a EdgeSpace,
    t: &EdgeTables,
    c: usize,
    s: &'a mut EdgeScratch,
) -> EdgeCellValues<'a> {
    let n = space.element().n_basis();
    let nq = t.rule.weights.len();
    let geo = space.geometry(c);
    s.points.clear();
    s.weights.clear();
    s.values.clear();
    s.curls.clear();
    for q in 0..nq {
        s.points.push(geo.map(&t.rule.points[q]));
        s.weights.push(t.rule.weights[q] * geo.det);
        for i in 0..n {
            s.values.push(geo.inv_transpose * t.w[q * n + i]);
            s.curls.push(geo.jacobian * t.c[q * n + i] / geo.det);
        }
    }
    let geometry: &'a CellGeometry = s.geo.insert(geo);
    EdgeCellValues {
        cell: c,
        region: space.mesh().regions()[c],
        geometry,
        dofs: space.edges.cell_edges(c),
        signs: space.edges.cell_signs(c),
        points: &s.points,
        weights: &s.weights,
        values: &s.values,
        curls: &s.curls,
        n,
    }
}

/// Adds `Σ_K A_K` of an edge-space form into `a` (pattern
/// [`crate::assembly::pattern`]`(space)`), with a cell rule exact to `degree`.
/// `kernel(cell, local)` fills the `n×n` row-major local matrix (zeroed) in the local
/// orientation. Deterministic for any thread count (blocks of
/// [`crate::assembly::BLOCK`] cells, scatter in cell order).
pub fn add_edge_matrix<F>(
    space: &EdgeSpace,
    degree: usize,
    a: &mut CscMatrix,
    kernel: F,
) -> Result<()>
where
    F: Fn(&EdgeCellValues, &mut [f64]) + Sync,
{
    let t = edge_tables(space, degree);
    add_blocks(space, a, |s: &mut EdgeScratch, c, local| {
        let cv = fill_edge_cell(space, &t, c, s);
        kernel(&cv, local);
    })
}

/// Assembles an edge-space form into a new matrix (see [`add_edge_matrix`]).
pub fn edge_matrix<F>(space: &EdgeSpace, degree: usize, kernel: F) -> Result<CscMatrix>
where
    F: Fn(&EdgeCellValues, &mut [f64]) + Sync,
{
    let mut a = crate::assembly::pattern(space);
    add_edge_matrix(space, degree, &mut a, kernel)?;
    Ok(a)
}

/// Assembles `Σ_K b_K`, `kernel(cell, local)` filling the local vector (zeroed, local
/// orientation), with a cell rule exact to `degree`.
pub fn edge_vector<F>(space: &EdgeSpace, degree: usize, kernel: F) -> Result<Vec<f64>>
where
    F: Fn(&EdgeCellValues, &mut [f64]) + Sync,
{
    let t = edge_tables(space, degree);
    vector_blocks(space, |s: &mut EdgeScratch, c, local| {
        let cv = fill_edge_cell(space, &t, c, s);
        kernel(&cv, local);
    })
}

/// `Σ_K Σ_q w_q g(cell, q)`: an integral over the domain (e.g. a squared error),
/// summed in cell order.
pub fn integrate_edge<F>(space: &EdgeSpace, degree: usize, g: F) -> Result<f64>
where
    F: Fn(&EdgeCellValues, usize) -> f64 + Sync,
{
    let t = edge_tables(space, degree);
    let per_cell: Vec<f64> = (0..space.mesh().n_cells())
        .into_par_iter()
        .map_init(EdgeScratch::default, |s, c| {
            let cv = fill_edge_cell(space, &t, c, s);
            (0..cv.weights.len())
                .map(|q| cv.weights[q] * g(&cv, q))
                .sum()
        })
        .collect();
    let total: f64 = per_cell.iter().sum();
    if !total.is_finite() {
        return Err(FemError::NonFinite {
            what: "integral",
            index: 0,
            value: total,
        });
    }
    Ok(total)
}

/// Adds `scale·∫ ν (∇×w_j)·(∇×w_i) dx` with `ν(region, x)` into `a` (the curl–curl
/// stiffness; ν in m/H for the magnetic problem). The curls are constant per cell and
/// ν is sampled at the centroid (one-point rule, exact for ν constant per cell).
pub fn add_curl_curl<C>(space: &EdgeSpace, a: &mut CscMatrix, scale: f64, nu: C) -> Result<()>
where
    C: Fn(u32, &Point3<f64>) -> f64 + Sync,
{
    add_edge_matrix(space, 0, a, |cv, a| {
        let n = cv.n;
        for q in 0..cv.weights.len() {
            let w = scale * cv.weights[q] * nu(cv.region, &cv.points[q]);
            let c = &cv.curls[q * n..(q + 1) * n];
            for i in 0..n {
                for j in 0..n {
                    a[i * n + j] += w * c[i].dot(&c[j]);
                }
            }
        }
    })
}

/// Adds `scale·∫ κ w_j·w_i dx` with `κ(region, x)` into `a` (the edge mass matrix),
/// by a rule exact to degree 2 (exact for κ constant per cell).
pub fn add_edge_mass<C>(space: &EdgeSpace, a: &mut CscMatrix, scale: f64, kappa: C) -> Result<()>
where
    C: Fn(u32, &Point3<f64>) -> f64 + Sync,
{
    add_edge_matrix(space, 2, a, |cv, a| {
        let n = cv.n;
        for q in 0..cv.weights.len() {
            let w = scale * cv.weights[q] * kappa(cv.region, &cv.points[q]);
            if w == 0.0 {
                continue;
            }
            let v = &cv.values[q * n..(q + 1) * n];
            for i in 0..n {
                for j in 0..n {
                    a[i * n + j] += w * v[i].dot(&v[j]);
                }
            }
        }
    })
}

/// Load vector `b_i = ∫ f·w_i dx` of a vector field `f(region, x)`, with a rule exact to
/// `degree` (exact for `f` of degree `degree − 1`).
pub fn edge_load<F>(space: &EdgeSpace, degree: usize, f: F) -> Result<Vec<f64>>
where
    F: Fn(u32, &Point3<f64>) -> Vector3<f64> + Sync,
{
    edge_vector(space, degree, |cv, b| {
        let n = cv.n;
        for q in 0..cv.weights.len() {
            let fq = f(cv.region, &cv.points[q]) * cv.weights[q];
            for i in 0..n {
                b[i] += fq.dot(&cv.values[q * n + i]);
            }
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assembly::{pattern, stiffness};
    use crate::element::Order;
    use crate::generate::{cuboid, rectangle};
    use crate::mesh::Dim;
    use crate::space::FunctionSpace;
    use nalgebra::Matrix3;

    fn one_tet(cell: [usize; 4], nodes: [[f64; 3]; 4]) -> Arc<Mesh> {
        Arc::new(
            Mesh::new(
                Dim::Three,
                nodes
                    .iter()
                    .map(|p| Point3::new(p[0], p[1], p[2]))
                    .collect(),
                cell.to_vec(),
                vec![1],
                vec![],
                vec![],
            )
            .unwrap(),
        )
    }

    /// A box whose cells are not axis-aligned (a shear and a stretch of the Kuhn split).
    fn skewed_box(n: usize) -> Arc<Mesh> {
        let m = cuboid([0.0; 3], [1.0, 0.7, 0.4], [n, n, n], None).unwrap();
        let nodes: Vec<Point3<f64>> = m
            .nodes()
            .iter()
            .map(|p| Point3::new(p.x + 0.3 * p.y, p.y + 0.2 * p.z, p.z + 0.1 * p.x))
            .collect();
        let cells: Vec<usize> = (0..m.n_cells()).flat_map(|c| m.cell(c).to_vec()).collect();
        Arc::new(
            Mesh::new(
                Dim::Three,
                nodes,
                cells,
                m.regions().to_vec(),
                vec![],
                vec![],
            )
            .unwrap(),
        )
    }

    #[test]
    fn reference_tet_matrices_match_the_closed_forms_with_signs() {
        // local vertex 0 is global node 1: local edges (0,b) run against the global ones
        let mesh = one_tet(
            [1, 0, 2, 3],
            [
                [1.0, 0.0, 0.0],
                [0.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
            ],
        );
        let space = EdgeSpace::new(mesh);
        let mut k = pattern(&space);
        add_curl_curl(&space, &mut k, 1.0, |_, _| 1.0).unwrap();
        let mut m = pattern(&space);
        add_edge_mass(&space, &mut m, 1.0, |_, _| 1.0).unwrap();
        // closed forms on the reference tet (|T| = 1/6), ∇λ0 = −(1,1,1), ∇λk = e_k:
        // K_ef = 4|T| (∇λa×∇λb)·(∇λc×∇λd),
        // M_ef = ∫(λa∇λb − λb∇λa)·(λc∇λd − λd∇λc), ∫λiλj = |T|(1 + δij)/20
        let g = [
            Vector3::new(-1.0, -1.0, -1.0),
            Vector3::x(),
            Vector3::y(),
            Vector3::z(),
        ];
        let vol = 1.0 / 6.0;
        let ll = |i: usize, j: usize| vol * if i == j { 2.0 } else { 1.0 } / 20.0;
        let e = crate::element::EDGES;
        let dofs = space.edges().cell_edges(0).to_vec();
        let signs = space.edges().cell_signs(0).to_vec();
        assert_eq!(signs[0], -1.0, "local edge (0,1) runs global 1 → 0");
        for i in 0..6 {
            for j in 0..6 {
                let ((a, b), (c, d)) = (e[i], e[j]);
                let kk = 4.0 * vol * g[a].cross(&g[b]).dot(&g[c].cross(&g[d]));
                let mm = ll(a, c) * g[b].dot(&g[d])
                    - ll(a, d) * g[b].dot(&g[c])
                    - ll(b, c) * g[a].dot(&g[d])
                    + ll(b, d) * g[a].dot(&g[c]);
                let s = signs[i] * signs[j];
                let (gk, gm) = (k.get(dofs[i], dofs[j]), m.get(dofs[i], dofs[j]));
                assert!(
                    (gk - s * kk).abs() < 1e-14,
                    "K[{i}][{j}] = {gk}, closed form {}",
                    s * kk
                );
                assert!(
                    (gm - s * mm).abs() < 1e-15,
                    "M[{i}][{j}] = {gm}, closed form {}",
                    s * mm
                );
            }
        }
        // one entry as a number: M_00 = (|∇λ1|² − 2·½∇λ0·∇λ1 + |∇λ0|²)/60
        // = (1 + 1 + 3)/60 = 1/12, and K_00 = 4|T| |∇λ0×∇λ1|² = (4/6)·2 = 4/3
        assert!((m.get(dofs[0], dofs[0]) - 1.0 / 12.0).abs() < 1e-15);
        assert!((k.get(dofs[0], dofs[0]) - 4.0 / 3.0).abs() < 1e-14);
    }

    #[test]
    fn interpolant_of_a_linear_field_has_the_exact_curl_and_continuous_tangents() {
        // u = M x + c: its curl is constant and the Nédélec interpolant reproduces it
        // exactly (commuting diagram: ∇×Πu = Π_RT ∇×u, exact for constants)
        let mm = Matrix3::new(0.3, -1.1, 0.4, 0.9, 0.2, -0.7, 1.5, 0.6, -0.3);
        let c0 = Vector3::new(0.2, -0.4, 1.0);
        let u = move |x: &Point3<f64>| mm * x.coords + c0;
        let curl = Vector3::new(
            mm[(2, 1)] - mm[(1, 2)],
            mm[(0, 2)] - mm[(2, 0)],
            mm[(1, 0)] - mm[(0, 1)],
        );
        let space = EdgeSpace::new(skewed_box(2));
        let dofs = space.interpolate(u);
        let (mut w, mut cw) = (vec![Vector3::zeros(); 6], vec![Vector3::zeros(); 6]);
        let eval = |c: usize, x: &Point3<f64>, w: &mut [Vector3<f64>], cw: &mut [Vector3<f64>]| {
            let geo = space.geometry(c);
            let xi = geo.jacobian.try_inverse().unwrap() * (x - geo.origin);
            space.basis_at(c, &[xi.x, xi.y, xi.z], w, cw);
            let e = space.edges().cell_edges(c);
            let v = (0..6).fold(Vector3::zeros(), |s, k| s + w[k] * dofs[e[k]]);
            let cu = (0..6).fold(Vector3::zeros(), |s, k| s + cw[k] * dofs[e[k]]);
            (v, cu)
        };
        let mesh = space.mesh().clone();
        for c in 0..mesh.n_cells() {
            let x = space.geometry(c).map(&[0.2, 0.3, 0.1]);
            let (_, cu) = eval(c, &x, &mut w, &mut cw);
            assert!(
                (cu - curl).norm() < 1e-12 * curl.norm(),
                "cell {c}: {cu} vs {curl}"
            );
        }
        // tangential continuity across every interior face, at a non-symmetric point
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
                let x = Point3::from(0.5 * p[0].coords + 0.3 * p[1].coords + 0.2 * p[2].coords);
                let n = (p[1] - p[0]).cross(&(p[2] - p[0])).normalize();
                let (a0, _) = eval(c0, &x, &mut w, &mut cw);
                let (a1, _) = eval(c1, &x, &mut w, &mut cw);
                let (t0, t1) = (a0 - n * a0.dot(&n), a1 - n * a1.dot(&n));
                assert!((t0 - t1).norm() < 1e-12, "cells {c0} {c1}: {t0} vs {t1}");
                checked += 1;
            }
        }
        assert!(checked > 50, "{checked} interior faces");
        // the triangle: u = (−y, x)·b + c has scalar curl 2b
        let tri = Arc::new(rectangle([0.0, 0.0], [1.0, 0.5], [3, 2], None).unwrap());
        let space2 = EdgeSpace::new(tri);
        let d2 = space2.interpolate(|x| Vector3::new(-1.5 * x.y + 0.2, 1.5 * x.x - 0.1, 0.0));
        let (mut w3, mut c3) = (vec![Vector3::zeros(); 3], vec![Vector3::zeros(); 3]);
        for c in 0..space2.mesh().n_cells() {
            space2.basis_at(c, &[0.3, 0.3, 0.0], &mut w3, &mut c3);
            let e = space2.edges().cell_edges(c);
            let cu: f64 = (0..3).map(|k| c3[k].z * d2[e[k]]).sum();
            let x = space2.geometry(c).map(&[0.3, 0.3, 0.0]);
            let v = (0..3).fold(Vector3::zeros(), |s, k| s + w3[k] * d2[e[k]]);
            assert!((cu - 3.0).abs() < 1e-12, "triangle {c}: curl {cu}");
            assert!((v - Vector3::new(-1.5 * x.y + 0.2, 1.5 * x.x - 0.1, 0.0)).norm() < 1e-12);
        }
    }

    #[test]
    fn gradients_of_p1_functions_are_in_the_space_and_g_t_m_g_is_the_laplacian() {
        let mesh = skewed_box(2);
        let space = EdgeSpace::new(mesh.clone());
        let phi: Vec<f64> = mesh
            .nodes()
            .iter()
            .map(|p| (1.3 * p.x - 0.4 * p.y + 2.0 * p.z).sin())
            .collect();
        let gphi = space.gradient(&phi).unwrap();
        // the curl of a discrete gradient vanishes in every cell
        let curl2 = integrate_edge(&space, 0, |cv, q| cv.curl_at(&gphi, q).norm_squared()).unwrap();
        assert!(curl2 < 1e-24, "∫|∇×Gφ|² = {curl2}");
        // Gᵀ M G = K (P1 stiffness), entry by entry through its action on φ
        let mut m = pattern(&space);
        add_edge_mass(&space, &mut m, 1.0, |_, _| 1.0).unwrap();
        let mut mg = vec![0.0; space.n_dofs()];
        m.mul_vec(&gphi, &mut mg);
        let lhs = space.gradient_transpose(&mg).unwrap();
        let p1 = FunctionSpace::new(mesh, Order::P1);
        let k = stiffness(&p1, |_, _| 1.0).unwrap();
        let mut rhs = vec![0.0; phi.len()];
        k.mul_vec(&phi, &mut rhs);
        let scale = rhs.iter().map(|v| v.abs()).fold(0.0, f64::max);
        for (a, b) in lhs.iter().zip(&rhs) {
            assert!((a - b).abs() < 1e-13 * scale, "{a} vs {b}");
        }
    }

    #[test]
    fn edge_assembly_is_bitwise_identical_on_one_and_two_threads() {
        let space = EdgeSpace::new(skewed_box(3));
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| {
                    let mut a = pattern(&space);
                    add_curl_curl(&space, &mut a, 1.0, |_, x| 1.0 + x.x).unwrap();
                    add_edge_mass(&space, &mut a, 0.5, |_, x| 2.0 + x.y).unwrap();
                    let b = edge_load(&space, 2, |_, x| Vector3::new(x.y, x.z, x.x)).unwrap();
                    (a, b)
                })
        };
        let (a1, b1) = run(1);
        let (a2, b2) = run(2);
        assert!(
            a1.values()
                .iter()
                .zip(a2.values())
                .all(|(x, y)| x.to_bits() == y.to_bits())
        );
        assert!(b1.iter().zip(&b2).all(|(x, y)| x.to_bits() == y.to_bits()));
    }
}
