//! Deterministic parallel assembly of matrices and vectors over cells and facets.
//!
//! Cells are processed in blocks of [`BLOCK`]: the element matrices of a block are
//! computed in parallel (rayon) into a buffer indexed by cell, then added to the global
//! matrix sequentially in cell order. Every global entry is therefore the same sum in the
//! same order for any number of threads: results are bitwise identical.
//!
//! The pattern and the scatter see a space only through [`DofMap`]: global DOFs per
//! cell and their orientation signs, so the same machinery assembles Lagrange and
//! Nédélec (edge) spaces ([`crate::edge_space`]).
//!
//! For a bilinear form `a(u, v) = Σ_K ∫_K …` the kernel receives the quadrature points
//! of cell `K` mapped to physical space, the weights `w_q |det J|`, the basis values
//! `φ_i(x_q)` and the physical gradients `∇φ_i(x_q) = J^{−T} ∇_ξ φ_i`, and fills the
//! local matrix `A_K[i·n + j] = a(φ_j, φ_i)|_K` (row = test function `i`).

use crate::dofmap::DofMap;
use crate::element::ReferenceElement;
use crate::error::{FemError, Result};
use crate::field::ScalarField;
use crate::mesh::Dim;
use crate::quadrature::{Rule, cell_rule, facet_rule};
use crate::space::{CellGeometry, FunctionSpace};
use crate::sparse::CscMatrix;
use nalgebra::Point3;
use rayon::prelude::*;

/// Cells per parallel block.
pub const BLOCK: usize = 4096;

/// What a cell kernel sees of one cell.
#[derive(Debug)]
pub struct CellValues<'a> {
    /// Cell index.
    pub cell: usize,
    /// Region (material) tag of the cell.
    pub region: u32,
    /// Affine geometry.
    pub geometry: &'a CellGeometry,
    /// Global DOFs of the cell.
    pub dofs: &'a [usize],
    /// Quadrature points in physical space, m.
    pub points: &'a [Point3<f64>],
    /// Quadrature weights times `|det J|` (sum = cell measure).
    pub weights: &'a [f64],
    /// Basis values, `phi[q·n + i]`.
    pub phi: &'a [f64],
    /// Physical basis gradients, `grad[q·n + i]`, 1/m.
    pub grad: &'a [[f64; 3]],
    /// Basis functions per cell, `n`.
    pub n: usize,
}

impl CellValues<'_> {
    /// `Σ_i u[dofs[i]] φ_i(x_q)`: the value of the FE function `u` at point `q`.
    pub fn value_at(&self, u: &[f64], q: usize) -> f64 {
        (0..self.n)
            .map(|i| u[self.dofs[i]] * self.phi[q * self.n + i])
            .sum()
    }
}

/// What a facet kernel sees of one tagged boundary facet.
#[derive(Debug)]
pub struct FacetValues<'a> {
    /// Facet index (into the mesh's tagged facets).
    pub facet: usize,
    /// Boundary tag.
    pub tag: u32,
    /// Global DOFs of the facet.
    pub dofs: &'a [usize],
    /// Quadrature points, m.
    pub points: &'a [Point3<f64>],
    /// Weights times the facet Jacobian (sum = facet length or area).
    pub weights: &'a [f64],
    /// Facet basis values, `phi[q·n + i]`.
    pub phi: &'a [f64],
    /// Basis functions per facet, `n`.
    pub n: usize,
}

impl FacetValues<'_> {
    /// The value of the FE function `u` at facet point `q`.
    pub fn value_at(&self, u: &[f64], q: usize) -> f64 {
        (0..self.n)
            .map(|i| u[self.dofs[i]] * self.phi[q * self.n + i])
            .sum()
    }
}

struct Tables {
    rule: Rule,
    phi: Vec<f64>,
    dphi: Vec<[f64; 3]>,
}

fn tables(el: &dyn ReferenceElement, rule: Rule) -> Tables {
    let n = el.n_basis();
    let nq = rule.weights.len();
    let mut phi = vec![0.0; nq * n];
    let mut dphi = vec![[0.0; 3]; nq * n];
    for (q, p) in rule.points.iter().enumerate() {
        el.values(p, &mut phi[q * n..(q + 1) * n]);
        el.gradients(p, &mut dphi[q * n..(q + 1) * n]);
    }
    Tables { rule, phi, dphi }
}

/// Scratch buffers of one thread.
#[derive(Default)]
struct Scratch {
    points: Vec<Point3<f64>>,
    weights: Vec<f64>,
    grad: Vec<[f64; 3]>,
}

fn fill_cell<'a>(
    space: &'a FunctionSpace,
    t: &'a Tables,
    c: usize,
    geo: &'a CellGeometry,
    s: &'a mut Scratch,
) -> CellValues<'a> {
    let n = space.dofs_per_cell();
    let nq = t.rule.weights.len();
    s.points.clear();
    s.weights.clear();
    s.grad.resize(nq * n, [0.0; 3]);
    let it = &geo.inv_transpose;
    for q in 0..nq {
        s.points.push(geo.map(&t.rule.points[q]));
        s.weights.push(t.rule.weights[q] * geo.det);
        for i in 0..n {
            let g = t.dphi[q * n + i];
            let mut out = [0.0; 3];
            for (r, o) in out.iter_mut().enumerate() {
                *o = it[(r, 0)] * g[0] + it[(r, 1)] * g[1] + it[(r, 2)] * g[2];
            }
            s.grad[q * n + i] = out;
        }
    }
    CellValues {
        cell: c,
        region: space.mesh().regions()[c],
        geometry: geo,
        dofs: space.cell_dofs(c),
        points: &s.points,
        weights: &s.weights,
        phi: &t.phi,
        grad: &s.grad,
        n,
    }
}

/// The sparsity pattern of `space`: `(i, j)` stored when DOFs `i` and `j` share a cell.
pub fn pattern<D: DofMap + ?Sized>(space: &D) -> CscMatrix {
    let nd = space.n_dofs();
    let nc = space.n_cells();
    // DOF → cells adjacency (CSR)
    let mut count = vec![0usize; nd + 1];
    for c in 0..nc {
        for &d in space.cell_dofs(c) {
            count[d + 1] += 1;
        }
    }
    for i in 0..nd {
        count[i + 1] += count[i];
    }
    let mut fill = count.clone();
    let mut cells = vec![0usize; count[nd]];
    for c in 0..nc {
        for &d in space.cell_dofs(c) {
            cells[fill[d]] = c;
            fill[d] += 1;
        }
    }
    let cols: Vec<Vec<usize>> = (0..nd)
        .into_par_iter()
        .map(|j| {
            let mut rows: Vec<usize> = cells[count[j]..count[j + 1]]
                .iter()
                .flat_map(|&c| space.cell_dofs(c).iter().copied())
                .collect();
            rows.sort_unstable();
            rows.dedup();
            rows
        })
        .collect();
    let mut col_ptr = Vec::with_capacity(nd + 1);
    col_ptr.push(0);
    let mut row_idx = Vec::with_capacity(cols.iter().map(Vec::len).sum());
    for c in &cols {
        row_idx.extend_from_slice(c);
        col_ptr.push(row_idx.len());
    }
    CscMatrix::zeros(nd, col_ptr, row_idx)
}

fn check_finite(what: &'static str, index: usize, v: &[f64]) -> Result<()> {
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(FemError::NonFinite {
            what,
            index,
            value: *x,
        });
    }
    Ok(())
}

/// Assembles `Σ_K A_K` into a new matrix on [`pattern`]`(space)`, with a cell rule exact
/// to `degree`. `kernel(cell, local)` fills the `n×n` row-major local matrix (zeroed).
/// A non-finite local entry is an error naming the cell.
pub fn assemble_matrix<F>(space: &FunctionSpace, degree: usize, kernel: F) -> Result<CscMatrix>
where
    F: Fn(&CellValues, &mut [f64]) + Sync,
{
    let mut a = pattern(space);
    add_cell_matrix(space, degree, &mut a, kernel)?;
    Ok(a)
}

/// Adds `Σ_K A_K` into `a`, which must have the pattern of `space` (see
/// [`assemble_matrix`]).
pub fn add_cell_matrix<F>(
    space: &FunctionSpace,
    degree: usize,
    a: &mut CscMatrix,
    kernel: F,
) -> Result<()>
where
    F: Fn(&CellValues, &mut [f64]) + Sync,
{
    let t = tables(space.element(), cell_rule(space.mesh().dim(), degree));
    add_blocks(space, a, |s: &mut Scratch, c, local| {
        let geo = space.geometry(c);
        let cv = fill_cell(space, &t, c, &geo, s);
        kernel(&cv, local);
    })
}

/// The block engine of every matrix assembly: for each block of [`BLOCK`] cells,
/// `fill(scratch, cell, local)` computes the local matrices in parallel (zeroed
/// `n×n` buffers, row = test function), each is checked finite, and the block is
/// scattered in cell order with the orientation signs of `space`.
pub(crate) fn add_blocks<D, S, F>(space: &D, a: &mut CscMatrix, fill: F) -> Result<()>
where
    D: DofMap + ?Sized,
    S: Default + Send,
    F: Fn(&mut S, usize, &mut [f64]) + Sync,
{
    let n = space.dofs_per_cell();
    let nc = space.n_cells();
    let mut buf = vec![0.0; BLOCK.min(nc) * n * n];
    for start in (0..nc).step_by(BLOCK) {
        let end = (start + BLOCK).min(nc);
        let len = end - start;
        buf[..len * n * n]
            .par_chunks_mut(n * n)
            .enumerate()
            .for_each_init(S::default, |s, (k, local)| {
                local.iter_mut().for_each(|v| *v = 0.0);
                fill(s, start + k, local);
            });
        for k in 0..len {
            check_finite(
                "element matrix of cell",
                start + k,
                &buf[k * n * n..(k + 1) * n * n],
            )?;
        }
        scatter_block(space, a, start, len, &buf)?;
    }
    Ok(())
}

/// The block engine of every vector assembly (see [`add_blocks`]): local vectors in
/// parallel, added in cell order with the orientation signs.
pub(crate) fn vector_blocks<D, S, F>(space: &D, fill: F) -> Result<Vec<f64>>
where
    D: DofMap + ?Sized,
    S: Default + Send,
    F: Fn(&mut S, usize, &mut [f64]) + Sync,
{
    let n = space.dofs_per_cell();
    let nc = space.n_cells();
    let mut b = vec![0.0; space.n_dofs()];
    let mut buf = vec![0.0; BLOCK.min(nc) * n];
    for start in (0..nc).step_by(BLOCK) {
        let end = (start + BLOCK).min(nc);
        let len = end - start;
        buf[..len * n]
            .par_chunks_mut(n)
            .enumerate()
            .for_each_init(S::default, |s, (k, local)| {
                local.iter_mut().for_each(|v| *v = 0.0);
                fill(s, start + k, local);
            });
        for k in 0..len {
            let c = start + k;
            let local = &buf[k * n..(k + 1) * n];
            check_finite("element vector of cell", c, local)?;
            let signs = space.cell_signs(c);
            for (i, &d) in space.cell_dofs(c).iter().enumerate() {
                b[d] += signs.map_or(1.0, |s| s[i]) * local[i];
            }
        }
    }
    Ok(b)
}

/// Adds the element matrices of cells `start..start + len` (in `buf`) into `a`. The
/// columns are split into one contiguous range per rayon thread; each thread walks all
/// cells of the block in order and adds the entries of its own columns, so every entry
/// receives the same additions in the same (cell) order for any number of threads.
fn scatter_block<D: DofMap + ?Sized>(
    space: &D,
    a: &mut CscMatrix,
    start: usize,
    len: usize,
    buf: &[f64],
) -> Result<()> {
    let n = space.dofs_per_cell();
    let parts = rayon::current_num_threads().clamp(1, 64);
    let nd = a.n();
    let (col_ptr, row_idx, values) = a.parts_mut();
    // column bounds with about equal numbers of stored entries
    let nnz = row_idx.len();
    let mut bounds = vec![0usize];
    for p in 1..parts {
        let target = nnz * p / parts;
        let j = col_ptr.partition_point(|&c| c < target).min(nd);
        if j > *bounds.last().unwrap_or(&0) {
            bounds.push(j);
        }
    }
    bounds.push(nd);
    let mut chunks: Vec<(usize, usize, &mut [f64])> = Vec::with_capacity(bounds.len());
    let mut rest = values;
    for w in bounds.windows(2) {
        let (j0, j1) = (w[0], w[1]);
        let (head, tail) = rest.split_at_mut(col_ptr[j1] - col_ptr[j0]);
        chunks.push((j0, j1, head));
        rest = tail;
    }
    chunks
        .par_iter_mut()
        .map(|(j0, j1, vals)| -> Result<()> {
            let base = col_ptr[*j0];
            for k in 0..len {
                let dofs = space.cell_dofs(start + k);
                let signs = space.cell_signs(start + k);
                let local = &buf[k * n * n..(k + 1) * n * n];
                for (jl, &j) in dofs.iter().enumerate() {
                    if j < *j0 || j >= *j1 {
                        continue;
                    }
                    let sj = signs.map_or(1.0, |s| s[jl]);
                    let (c0, c1) = (col_ptr[j], col_ptr[j + 1]);
                    for (il, &i) in dofs.iter().enumerate() {
                        let v = local[il * n + jl] * sj * signs.map_or(1.0, |s| s[il]);
                        if v != 0.0 {
                            let pos = row_idx[c0..c1].binary_search(&i).map_err(|_| {
                                FemError::LengthMismatch {
                                    what: "matrix pattern (entry not stored)",
                                    expected: i,
                                    got: j,
                                }
                            })?;
                            vals[c0 + pos - base] += v;
                        }
                    }
                }
            }
            Ok(())
        })
        .collect::<Result<Vec<()>>>()?;
    Ok(())
}

fn scatter(a: &mut CscMatrix, dofs: &[usize], local: &[f64]) -> Result<()> {
    let n = dofs.len();
    for (jl, &j) in dofs.iter().enumerate() {
        for (il, &i) in dofs.iter().enumerate() {
            let v = local[il * n + jl];
            if v != 0.0 {
                let k = a.position(i, j).ok_or(FemError::LengthMismatch {
                    what: "matrix pattern (entry not stored)",
                    expected: i,
                    got: j,
                })?;
                a.values_mut()[k] += v;
            }
        }
    }
    Ok(())
}

/// Assembles `Σ_K b_K` with a cell rule exact to `degree`; `kernel(cell, local)` fills
/// the local vector (zeroed).
pub fn assemble_vector<F>(space: &FunctionSpace, degree: usize, kernel: F) -> Result<Vec<f64>>
where
    F: Fn(&CellValues, &mut [f64]) + Sync,
{
    let t = tables(space.element(), cell_rule(space.mesh().dim(), degree));
    vector_blocks(space, |s: &mut Scratch, c, local| {
        let geo = space.geometry(c);
        let cv = fill_cell(space, &t, c, &geo, s);
        kernel(&cv, local);
    })
}

/// Evaluates `g(values)` at every cell quadrature point and sums `Σ w_q g`: an integral
/// over the domain, e.g. of the squared error. Deterministic (cell-ordered sum).
pub fn integrate<F>(space: &FunctionSpace, degree: usize, g: F) -> Result<f64>
where
    F: Fn(&CellValues, usize) -> f64 + Sync,
{
    let t = tables(space.element(), cell_rule(space.mesh().dim(), degree));
    let nc = space.mesh().n_cells();
    let per_cell: Vec<f64> = (0..nc)
        .into_par_iter()
        .map_init(Scratch::default, |s, c| {
            let geo = space.geometry(c);
            let cv = fill_cell(space, &t, c, &geo, s);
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

fn facet_tables(space: &FunctionSpace, degree: usize) -> Tables {
    tables(
        space.facet_element(),
        facet_rule(space.mesh().dim(), degree),
    )
}

fn facet_geometry(
    space: &FunctionSpace,
    f: usize,
    t: &Tables,
    pts: &mut Vec<Point3<f64>>,
    w: &mut Vec<f64>,
) {
    let mesh = space.mesh();
    let v = mesh.facet(f);
    let p = mesh.nodes();
    let x0 = p[v[0]];
    let e1 = p[v[1]] - x0;
    let (e2, jac) = match mesh.dim() {
        Dim::Two => (nalgebra::Vector3::zeros(), e1.norm()),
        Dim::Three => {
            let e2 = p[v[2]] - x0;
            (e2, e1.cross(&e2).norm())
        }
    };
    pts.clear();
    w.clear();
    for (q, xi) in t.rule.points.iter().enumerate() {
        pts.push(x0 + e1 * xi[0] + e2 * xi[1]);
        w.push(t.rule.weights[q] * jac);
    }
}

/// Adds the facet matrices of the facets tagged `tag` into `a` (pattern of `space`), with
/// a facet rule exact to `degree`.
pub fn add_facet_matrix<F>(
    space: &FunctionSpace,
    tag: u32,
    degree: usize,
    a: &mut CscMatrix,
    kernel: F,
) -> Result<()>
where
    F: Fn(&FacetValues, &mut [f64]),
{
    let t = facet_tables(space, degree);
    let n = space.dofs_per_facet();
    let (mut pts, mut w) = (Vec::new(), Vec::new());
    let mut local = vec![0.0; n * n];
    for f in space.mesh().facets_with_tag(tag) {
        facet_geometry(space, f, &t, &mut pts, &mut w);
        local.iter_mut().for_each(|v| *v = 0.0);
        let fv = FacetValues {
            facet: f,
            tag,
            dofs: space.facet_dofs(f),
            points: &pts,
            weights: &w,
            phi: &t.phi,
            n,
        };
        kernel(&fv, &mut local);
        check_finite("facet matrix of facet", f, &local)?;
        scatter(a, space.facet_dofs(f), &local)?;
    }
    Ok(())
}

/// Adds the facet vectors of the facets tagged `tag` into `b`.
pub fn add_facet_vector<F>(
    space: &FunctionSpace,
    tag: u32,
    degree: usize,
    b: &mut [f64],
    kernel: F,
) -> Result<()>
where
    F: Fn(&FacetValues, &mut [f64]),
{
    let t = facet_tables(space, degree);
    let n = space.dofs_per_facet();
    let (mut pts, mut w) = (Vec::new(), Vec::new());
    let mut local = vec![0.0; n];
    for f in space.mesh().facets_with_tag(tag) {
        facet_geometry(space, f, &t, &mut pts, &mut w);
        local.iter_mut().for_each(|v| *v = 0.0);
        let fv = FacetValues {
            facet: f,
            tag,
            dofs: space.facet_dofs(f),
            points: &pts,
            weights: &w,
            phi: &t.phi,
            n,
        };
        kernel(&fv, &mut local);
        check_finite("facet vector of facet", f, &local)?;
        for (i, &d) in space.facet_dofs(f).iter().enumerate() {
            b[d] += local[i];
        }
    }
    Ok(())
}

/// The integral of `g(point, u_h)` over the facets tagged `tag`, `u_h` the FE function
/// with DOF values `u` (e.g. the heat lost through a boundary).
pub fn integrate_facets<F>(space: &FunctionSpace, tag: u32, degree: usize, u: &[f64], g: F) -> f64
where
    F: Fn(&Point3<f64>, f64) -> f64,
{
    let t = facet_tables(space, degree);
    let n = space.dofs_per_facet();
    let (mut pts, mut w) = (Vec::new(), Vec::new());
    let mut total = 0.0;
    for f in space.mesh().facets_with_tag(tag) {
        facet_geometry(space, f, &t, &mut pts, &mut w);
        let dofs = space.facet_dofs(f);
        for q in 0..w.len() {
            let uq: f64 = (0..n).map(|i| u[dofs[i]] * t.phi[q * n + i]).sum();
            total += w[q] * g(&pts[q], uq);
        }
    }
    total
}

// ---- common forms -------------------------------------------------------------------

/// Stiffness matrix `K_ij = ∫ κ ∇φ_j·∇φ_i dx` with `κ(region, x)` (e.g. W/(m·K)).
pub fn stiffness<C>(space: &FunctionSpace, kappa: C) -> Result<CscMatrix>
where
    C: Fn(u32, &Point3<f64>) -> f64 + Sync,
{
    let mut a = pattern(space);
    add_stiffness(space, &mut a, 1.0, kappa)?;
    Ok(a)
}

/// Adds `scale·K` (see [`stiffness`]) into `a`, which has the pattern of `space`.
pub fn add_stiffness<C>(
    space: &FunctionSpace,
    a: &mut CscMatrix,
    scale: f64,
    kappa: C,
) -> Result<()>
where
    C: Fn(u32, &Point3<f64>) -> f64 + Sync,
{
    let deg = 2 * (space.order().degree() - 1);
    add_cell_matrix(space, deg, a, |cv, a| {
        let n = cv.n;
        for q in 0..cv.weights.len() {
            let wk = scale * cv.weights[q] * kappa(cv.region, &cv.points[q]);
            let g = &cv.grad[q * n..(q + 1) * n];
            for i in 0..n {
                for j in 0..n {
                    a[i * n + j] +=
                        wk * (g[i][0] * g[j][0] + g[i][1] * g[j][1] + g[i][2] * g[j][2]);
                }
            }
        }
    })
}

/// Mass matrix `M_ij = ∫ ρ φ_j φ_i dx` with `ρ(region, x)` (e.g. ρc in J/(m³·K)).
pub fn mass<C>(space: &FunctionSpace, rho: C) -> Result<CscMatrix>
where
    C: Fn(u32, &Point3<f64>) -> f64 + Sync,
{
    let mut a = pattern(space);
    add_mass(space, &mut a, 1.0, rho)?;
    Ok(a)
}

/// Adds `scale·M` (see [`mass`]) into `a`, which has the pattern of `space`.
pub fn add_mass<C>(space: &FunctionSpace, a: &mut CscMatrix, scale: f64, rho: C) -> Result<()>
where
    C: Fn(u32, &Point3<f64>) -> f64 + Sync,
{
    let deg = 2 * space.order().degree();
    add_cell_matrix(space, deg, a, |cv, a| {
        let n = cv.n;
        for q in 0..cv.weights.len() {
            let wr = scale * cv.weights[q] * rho(cv.region, &cv.points[q]);
            let p = &cv.phi[q * n..(q + 1) * n];
            for i in 0..n {
                for j in 0..n {
                    a[i * n + j] += wr * p[i] * p[j];
                }
            }
        }
    })
}

/// Load vector `b_i = ∫ f(x, t) φ_i dx` of a [`ScalarField`] at time `t`, with a rule
/// exact to degree `2p` (`p` the order): exact for `f ∈ P_p`, and enough for the
/// optimal L2 rate `h^{p+1}` (degree `2p − 1` suffices; Ciarlet 1978, §4.1).
pub fn load(space: &FunctionSpace, f: &dyn ScalarField, t: f64) -> Result<Vec<f64>> {
    let deg = 2 * space.order().degree();
    assemble_vector(space, deg, |cv, b| {
        let n = cv.n;
        for q in 0..cv.weights.len() {
            let wf = cv.weights[q] * f.value(&cv.points[q], t);
            for i in 0..n {
                b[i] += wf * cv.phi[q * n + i];
            }
        }
    })
}
