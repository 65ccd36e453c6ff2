//! A Lagrange function space on a mesh: the degree-of-freedom map and the affine
//! geometry of each cell.
//!
//! DOFs: one per node (P1), plus one per edge (P2), numbered nodes first, then edges in
//! the one edge numbering of the mesh ([`crate::topology::EdgeMap`]: the order first met
//! walking the cells in storage order): deterministic, and the same edge numbers as the
//! Nédélec space. The
//! affine map of cell `c` is `x = x0 + J ξ`, `J = [x1 − x0, x2 − x0(, x3 − x0)]`;
//! physical gradients are `∇φ = J^{−T} ∇_ξ φ`.

use crate::dofmap::DofMap;
use crate::element::{EDGES, Lagrange, Order, ReferenceElement, n_edges};
use crate::error::{FemError, Result};
use crate::mesh::{Dim, Mesh};
use crate::topology::EdgeMap;
use nalgebra::{Matrix2, Matrix3, Point3};
use std::sync::Arc;

/// A P1 or P2 Lagrange space on a mesh.
#[derive(Debug, Clone)]
pub struct FunctionSpace {
    mesh: Arc<Mesh>,
    order: Order,
    element: Lagrange,
    facet_element: Lagrange,
    cell_dofs: Vec<usize>,
    facet_dofs: Vec<usize>,
    n_dofs: usize,
    dof_points: Vec<Point3<f64>>,
}

impl DofMap for FunctionSpace {
    fn n_dofs(&self) -> usize {
        self.n_dofs
    }
    fn n_cells(&self) -> usize {
        self.mesh.n_cells()
    }
    fn dofs_per_cell(&self) -> usize {
        self.element.n_basis()
    }
    fn cell_dofs(&self, c: usize) -> &[usize] {
        FunctionSpace::cell_dofs(self, c)
    }
    fn cell_signs(&self, _c: usize) -> Option<&[f64]> {
        None
    }
}

/// Affine geometry of one cell.
#[derive(Debug, Clone, Copy)]
pub struct CellGeometry {
    /// First vertex `x0`, m.
    pub origin: Point3<f64>,
    /// Jacobian `J` (3×3; in 2D the last row and column are those of the identity).
    pub jacobian: Matrix3<f64>,
    /// `J^{−T}`, the map of reference to physical gradients.
    pub inv_transpose: Matrix3<f64>,
    /// `|det J|` (2·area or 6·volume).
    pub det: f64,
}

impl FunctionSpace {
    /// Builds the space of `order` on `mesh`.
    pub fn new(mesh: Arc<Mesh>, order: Order) -> FunctionSpace {
        let dim = mesh.dim();
        let d = dim.n();
        let element = Lagrange { ref_dim: d, order };
        let facet_element = Lagrange {
            ref_dim: d - 1,
            order,
        };
        let nn = mesh.n_nodes();
        let mut dof_points: Vec<Point3<f64>> = mesh.nodes().to_vec();
        let (cell_dofs, facet_dofs, n_dofs) = match order {
            Order::P1 => {
                let cd: Vec<usize> = (0..mesh.n_cells())
                    .flat_map(|c| mesh.cell(c).to_vec())
                    .collect();
                let fd: Vec<usize> = (0..mesh.n_facets())
                    .flat_map(|f| mesh.facet(f).to_vec())
                    .collect();
                (cd, fd, nn)
            }
            Order::P2 => {
                let edges = EdgeMap::new(&mesh);
                let ne = n_edges(d);
                let p = mesh.nodes();
                for i in 0..edges.n_edges() {
                    let (a, b) = edges.nodes(i);
                    dof_points.push(Point3::from((p[a].coords + p[b].coords) / 2.0));
                }
                let mut cd = Vec::with_capacity(mesh.n_cells() * (d + 1 + ne));
                for c in 0..mesh.n_cells() {
                    cd.extend_from_slice(mesh.cell(c));
                    cd.extend(edges.cell_edges(c).iter().map(|e| nn + e));
                }
                let nfe = n_edges(d - 1);
                let mut fd = Vec::with_capacity(mesh.n_facets() * (d + nfe));
                for f in 0..mesh.n_facets() {
                    let v = mesh.facet(f);
                    fd.extend_from_slice(v);
                    for &(a, b) in &EDGES[..nfe] {
                        // the facet is a face of a cell (mesh invariant), so its edges
                        // exist; `unwrap_or` keeps the map total without panicking
                        fd.push(nn + edges.find(v[a], v[b]).unwrap_or(0));
                    }
                }
                (cd, fd, nn + edges.n_edges())
            }
        };
        FunctionSpace {
            mesh,
            order,
            element,
            facet_element,
            cell_dofs,
            facet_dofs,
            n_dofs,
            dof_points,
        }
    }

    /// The mesh.
    pub fn mesh(&self) -> &Arc<Mesh> {
        &self.mesh
    }
    /// The polynomial order.
    pub fn order(&self) -> Order {
        self.order
    }
    /// The cell element.
    pub fn element(&self) -> &Lagrange {
        &self.element
    }
    /// The facet element (one dimension lower).
    pub fn facet_element(&self) -> &Lagrange {
        &self.facet_element
    }
    /// Number of degrees of freedom.
    pub fn n_dofs(&self) -> usize {
        self.n_dofs
    }
    /// DOFs per cell.
    pub fn dofs_per_cell(&self) -> usize {
        self.element.n_basis()
    }
    /// DOFs per facet.
    pub fn dofs_per_facet(&self) -> usize {
        self.facet_element.n_basis()
    }
    /// Global DOFs of cell `c`, in local order.
    pub fn cell_dofs(&self, c: usize) -> &[usize] {
        let n = self.dofs_per_cell();
        &self.cell_dofs[c * n..(c + 1) * n]
    }
    /// Global DOFs of tagged facet `f`, in local order.
    pub fn facet_dofs(&self, f: usize) -> &[usize] {
        let n = self.dofs_per_facet();
        &self.facet_dofs[f * n..(f + 1) * n]
    }
    /// Coordinates of every DOF (nodes, then edge midpoints), m.
    pub fn dof_points(&self) -> &[Point3<f64>] {
        &self.dof_points
    }
    /// The DOFs on the facets with boundary tag `tag`, sorted, without repeats.
    pub fn boundary_dofs(&self, tag: u32) -> Vec<usize> {
        let mut d: Vec<usize> = self
            .mesh
            .facets_with_tag(tag)
            .flat_map(|f| self.facet_dofs(f).to_vec())
            .collect();
        d.sort_unstable();
        d.dedup();
        d
    }
    /// Nodal interpolation of `f` (values at the DOF points).
    pub fn interpolate(&self, f: impl Fn(&Point3<f64>) -> f64) -> Vec<f64> {
        self.dof_points.iter().map(f).collect()
    }

    /// The affine geometry of cell `c`.
    pub fn geometry(&self, c: usize) -> CellGeometry {
        cell_geometry(&self.mesh, c)
    }
}

/// The affine geometry of cell `c` of `mesh`.
pub fn cell_geometry(mesh: &Mesh, c: usize) -> CellGeometry {
    let v = mesh.cell(c);
    let p = mesh.nodes();
    let x0 = p[v[0]];
    match mesh.dim() {
        Dim::Two => {
            let e1 = p[v[1]] - x0;
            let e2 = p[v[2]] - x0;
            let j2 = Matrix2::new(e1.x, e2.x, e1.y, e2.y);
            let det = j2.determinant();
            // the mesh invariant guarantees det > 0
            let inv = j2.try_inverse().unwrap_or_else(Matrix2::identity);
            let mut jac = Matrix3::identity();
            let mut it = Matrix3::identity();
            for r in 0..2 {
                for s in 0..2 {
                    jac[(r, s)] = j2[(r, s)];
                    it[(r, s)] = inv[(s, r)];
                }
            }
            CellGeometry {
                origin: x0,
                jacobian: jac,
                inv_transpose: it,
                det: det.abs(),
            }
        }
        Dim::Three => {
            let jac = Matrix3::from_columns(&[p[v[1]] - x0, p[v[2]] - x0, p[v[3]] - x0]);
            let det = jac.determinant();
            let inv = jac.try_inverse().unwrap_or_else(Matrix3::identity);
            CellGeometry {
                origin: x0,
                jacobian: jac,
                inv_transpose: inv.transpose(),
                det: det.abs(),
            }
        }
    }
}

impl CellGeometry {
    /// Physical point of reference point `xi`.
    pub fn map(&self, xi: &[f64; 3]) -> Point3<f64> {
        // in 2D the reference points have ξ₃ = 0, so the identity block adds nothing
        self.origin + self.jacobian * nalgebra::Vector3::new(xi[0], xi[1], xi[2])
    }
}

/// Checks that `values` has one entry per DOF of `space`.
pub(crate) fn check_len(space: &FunctionSpace, what: &'static str, n: usize) -> Result<()> {
    if n != space.n_dofs() {
        return Err(FemError::LengthMismatch {
            what,
            expected: space.n_dofs(),
            got: n,
        });
    }
    Ok(())
}
