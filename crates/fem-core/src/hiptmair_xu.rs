//! The Hiptmair–Xu auxiliary-space preconditioner for `H(curl)` systems on the
//! lowest-order Nédélec space ([`crate::EdgeSpace`]): `A = K_ν + M_β`, the curl–curl
//! matrix `K_ν = (ν ∇×w_j, ∇×w_i)` plus a positive mass term `M_β = (β w_j, w_i)`,
//! `β > 0` (Hiptmair & Xu 2007, SIAM J. Numer. Anal. 45:2483; the algebraic form of
//! Kolev & Vassilevski 2009, J. Comput. Math. 27:604, hypre's AMS).
//!
//! Point smoothers fail on `A` because the gradients `∇ψ` lie (nearly) in the kernel of
//! `K_ν`: error components there are smooth yet barely damped. The preconditioner adds
//! two auxiliary nodal spaces on the same mesh, reached by two transfer matrices with
//! edge rows and nodal columns (only the nodes off the Dirichlet boundary, so that every
//! auxiliary field has zero tangential trace there):
//!
//! - the discrete gradient `G` (edge `e = (a → b)`: `G_{e,b} = 1`, `G_{e,a} = −1`),
//!   `∇ψ_h = G ψ` exactly, with `A_G = Gᵀ A G = (β ∇ψ_j, ∇ψ_i)`, a nodal Laplacian;
//! - the nodal interpolation `Π = [Π_x Π_y Π_z]` of continuous P1 vector fields, the
//!   edge moments `∫_e φ_n e_k · dl = (x_b − x_a)_k / 2` for the two ends `n ∈ {a, b}` of
//!   the edge; `A_k = Π_kᵀ A Π_k` is spectrally a vector Laplacian `(ν ∇u, ∇v) + (β u, v)`
//!   per component (the component-wise variant, Kolev & Vassilevski 2009 §3, which
//!   keeps three scalar nodal problems instead of one vector one).
//!
//! With the `ℓ¹` Jacobi smoother `D = diag(Σ_j |a_ij|)` (Baker, Falgout, Kolev & Yang
//! 2011, SIAM J. Sci. Comput. 33:2864; symmetric and convergent for any SPD `A`), the
//! *additive* preconditioner is
//!
//! ```text
//! B = D⁻¹ + G A_G⁻¹ Gᵀ + Σ_k Π_k A_k⁻¹ Π_kᵀ,
//! ```
//!
//! symmetric positive definite, with a condition number of `B A` bounded independently
//! of the mesh size (Hiptmair & Xu 2007, Thm. 7.1; for `β` varying by region the bound
//! depends on the contrast only mildly in practice). The auxiliary matrices are formed
//! exactly as Galerkin products and factorised once by sparse Cholesky
//! ([`crate::LinearSolver`]): the nodal problems have a seventh of the edge count each,
//! so their factors are small where the edge system's LU would not fit in memory. (An
//! algebraic multigrid in their place would scale further; none is in the crate.)
//!
//! For the complex-symmetric eddy-current matrix `K_ν + M_reg + jωM_σ`, `B` is built from
//! the real SPD `Â = K_ν + M_reg + ωM_σ` and applied to the real and imaginary parts. The
//! eigenvalues of `Â⁻¹A` for `A = K + jM`, `Â = K + M` (`K`, `M` symmetric positive
//! semi-definite) are the generalised Rayleigh quotients `(k + jm)/(k + m) = (1 − t) + jt`,
//! `t ∈ [0, 1]`: the segment from 1 to j, so `|λ| ≥ 1/√2` for any `ω` (Axelsson & Kucherov
//! 2000, Numer. Linear Algebra Appl. 7:197). `B` is spectrally equivalent to `Â⁻¹`, so the
//! spectrum of `BA` stays in a bounded region of the right half-plane away from 0, which
//! [`crate::cocg()`] needs.

use crate::complex::c64;
use crate::edge_space::EdgeSpace;
use crate::error::{FemError, Result};
use crate::solver::{LinearSolver, SolverOptions};
use crate::sparse::CscMatrix;
use rayon::prelude::*;

/// A sparse transfer matrix `P` (edges × auxiliary nodes) by rows and by columns.
#[derive(Debug, Clone)]
struct Transfer {
    /// Row `e`: `(column, value)` for `row_ptr[e]..row_ptr[e + 1]`.
    row_ptr: Vec<usize>,
    row_entries: Vec<(usize, f64)>,
    /// Column `c`: `(edge, value)` for `col_ptr[c]..col_ptr[c + 1]`, edges ascending.
    col_ptr: Vec<usize>,
    col_entries: Vec<(usize, f64)>,
}

impl Transfer {
    fn from_rows(n_cols: usize, rows: Vec<Vec<(usize, f64)>>) -> Transfer {
        let mut row_ptr = Vec::with_capacity(rows.len() + 1);
        row_ptr.push(0);
        let mut row_entries = Vec::new();
        let mut count = vec![0usize; n_cols + 1];
        for r in &rows {
            for &(c, v) in r {
                row_entries.push((c, v));
                count[c + 1] += 1;
            }
            row_ptr.push(row_entries.len());
        }
        for c in 0..n_cols {
            count[c + 1] += count[c];
        }
        let col_ptr = count.clone();
        let mut next = count;
        let mut col_entries = vec![(0usize, 0.0); row_entries.len()];
        for (e, r) in rows.iter().enumerate() {
            for &(c, v) in r {
                col_entries[next[c]] = (e, v);
                next[c] += 1;
            }
        }
        Transfer {
            row_ptr,
            row_entries,
            col_ptr,
            col_entries,
        }
    }
    fn n_cols(&self) -> usize {
        self.col_ptr.len() - 1
    }
    /// `y = Pᵀ r` (parallel over columns, each a sum in edge order).
    fn restrict(&self, r: &[f64], y: &mut [f64]) {
        y.par_iter_mut().enumerate().for_each(|(c, yc)| {
            *yc = self.col_entries[self.col_ptr[c]..self.col_ptr[c + 1]]
                .iter()
                .map(|&(e, v)| v * r[e])
                .sum();
        });
    }
    /// `z += P y` (parallel over rows, each a sum in stored order).
    fn prolong_add(&self, y: &[f64], z: &mut [f64]) {
        z.par_iter_mut().enumerate().for_each(|(e, ze)| {
            for &(c, v) in &self.row_entries[self.row_ptr[e]..self.row_ptr[e + 1]] {
                *ze += v * y[c];
            }
        });
    }
    /// The Galerkin product `Pᵀ A P` (Gustavson's column-by-column product; each
    /// column's entries are summed in a fixed order, so the bits do not depend on the
    /// thread count).
    fn galerkin(&self, a: &CscMatrix) -> CscMatrix {
        let m = self.n_cols();
        let (acp, ari, av) = (a.col_ptr(), a.row_idx(), a.values());
        let columns: Vec<(Vec<usize>, Vec<f64>)> = (0..m)
            .into_par_iter()
            .map_init(
                || (vec![0.0f64; m], vec![false; m], Vec::<usize>::new()),
                |(acc, seen, rows), c| {
                    rows.clear();
                    for &(f, pfc) in &self.col_entries[self.col_ptr[c]..self.col_ptr[c + 1]] {
                        for k in acp[f]..acp[f + 1] {
                            let (e, aef) = (ari[k], av[k]);
                            for &(i, pei) in &self.row_entries[self.row_ptr[e]..self.row_ptr[e + 1]]
                            {
                                if !seen[i] {
                                    seen[i] = true;
                                    rows.push(i);
                                }
                                acc[i] += pei * aef * pfc;
                            }
                        }
                    }
                    rows.sort_unstable();
                    let vals = rows
                        .iter()
                        .map(|&i| {
                            seen[i] = false;
                            std::mem::take(&mut acc[i])
                        })
                        .collect();
                    (rows.clone(), vals)
                },
            )
            .collect();
        let mut col_ptr = Vec::with_capacity(m + 1);
        col_ptr.push(0);
        let mut row_idx = Vec::new();
        let mut values = Vec::new();
        for (r, v) in columns {
            row_idx.extend(r);
            values.extend(v);
            col_ptr.push(row_idx.len());
        }
        let mut out = CscMatrix::zeros(m, col_ptr, row_idx);
        out.values_mut().copy_from_slice(&values);
        out
    }
}

/// How the smoother and the auxiliary corrections are combined (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Cycle {
    /// `B = D⁻¹ + Σ_s P_s A_s⁻¹ P_sᵀ` with the `ℓ¹` Jacobi `D`: one residual, every
    /// correction from it; parallel, but about five times the multiplicative cycle's
    /// iterations on graded meshes with a large coefficient contrast.
    Additive,
    /// The symmetric sequence: a forward Gauss–Seidel sweep, then `G`, `Π_x`, `Π_y`,
    /// `Π_z`, `Π_y`, `Π_x`, `G`, then a backward sweep, each correcting the residual its
    /// predecessors left (Hiptmair & Xu 2007 §7; hypre AMS's multiplicative cycles):
    /// fewer iterations, seven more products with `A` and two serial sweeps per
    /// application. The default.
    #[default]
    Multiplicative,
}

/// One auxiliary space: its transfer and the factorised Galerkin matrix.
struct Auxiliary {
    transfer: Transfer,
    solver: LinearSolver,
}

/// The additive Hiptmair–Xu preconditioner (see the module docs) of a real SPD edge
/// matrix, applied to real vectors or to complex ones part by part.
pub struct HiptmairXu {
    a: CscMatrix,
    cycle: Cycle,
    l1_inv: Vec<f64>,
    aux: Vec<Auxiliary>,
    n_aux_nodes: usize,
}

impl std::fmt::Debug for HiptmairXu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "HiptmairXu(edges = {}, auxiliary nodes = {})",
            self.l1_inv.len(),
            self.n_aux_nodes
        )
    }
}

impl HiptmairXu {
    /// Builds the preconditioner of the SPD matrix `a` on `space`'s edges, with the
    /// Dirichlet edges already eliminated (their rows and columns those of the identity,
    /// [`CscMatrix::eliminate`]) and `fixed_nodes` the nodes on the Dirichlet boundary
    /// (left out of the auxiliary spaces).
    ///
    /// Errors: [`FemError::LengthMismatch`] for `a` or `fixed_nodes` of the wrong size;
    /// [`FemError::Factorization`] when a row of `a` has a non-positive diagonal or a
    /// non-finite `ℓ¹` norm, or an auxiliary matrix is not positive definite (a mass term `β = 0`
    /// somewhere leaves the gradients there in the kernel: give the curl–curl problem a
    /// gauge term).
    pub fn new(
        space: &EdgeSpace,
        a: &CscMatrix,
        fixed_nodes: &[bool],
        cycle: Cycle,
    ) -> Result<HiptmairXu> {
        let mesh = space.mesh();
        let ne = space.n_dofs();
        if a.n() != ne {
            return Err(FemError::LengthMismatch {
                what: "edge matrix of the preconditioner",
                expected: ne,
                got: a.n(),
            });
        }
        if fixed_nodes.len() != mesh.n_nodes() {
            return Err(FemError::LengthMismatch {
                what: "fixed nodes of the preconditioner",
                expected: mesh.n_nodes(),
                got: fixed_nodes.len(),
            });
        }
        let l1_inv = (0..ne)
            .map(|j| {
                let s: f64 = a.values()[a.col_ptr()[j]..a.col_ptr()[j + 1]]
                    .iter()
                    .map(|v| v.abs())
                    .sum();
                let d = a.get(j, j);
                if s.is_finite() && d > 0.0 {
                    Ok(1.0 / s)
                } else {
                    Err(FemError::Factorization {
                        solver: "hiptmair-xu",
                        reason: format!("edge {j}: diagonal {d}, l1 row norm {s} (an SPD matrix has both positive and finite)"),
                    })
                }
            })
            .collect::<Result<Vec<f64>>>()?;
        // auxiliary numbering: the free nodes in node order
        let mut index = vec![usize::MAX; mesh.n_nodes()];
        let mut m = 0;
        for (n, &f) in fixed_nodes.iter().enumerate() {
            if !f {
                index[n] = m;
                m += 1;
            }
        }
        let p = mesh.nodes();
        let rows = |entry: &dyn Fn(usize, usize, usize) -> [f64; 2]| -> Vec<Vec<(usize, f64)>> {
            (0..ne)
                .map(|e| {
                    let (na, nb) = space.edges().nodes(e);
                    let [va, vb] = entry(e, na, nb);
                    [(na, va), (nb, vb)]
                        .into_iter()
                        .filter(|&(n, v)| index[n] != usize::MAX && v != 0.0)
                        .map(|(n, v)| (index[n], v))
                        .collect()
                })
                .collect()
        };
        let mut transfers = vec![Transfer::from_rows(m, rows(&|_, _, _| [-1.0, 1.0]))];
        for k in 0..3 {
            transfers.push(Transfer::from_rows(
                m,
                rows(&|_, na, nb| {
                    let t = 0.5 * (p[nb][k] - p[na][k]);
                    [t, t]
                }),
            ));
        }
        let aux = transfers
            .into_iter()
            .zip(["gradient", "x", "y", "z"])
            .map(|(transfer, _name)| {
                let g = transfer.galerkin(a);
                let solver = LinearSolver::new(&g, SolverOptions::default()).map_err(|e| {
                    FemError::Factorization {
                        solver: "hiptmair-xu",
                        reason: format!(
                            "auxiliary space `{_name}` ({m} nodes): {e} (is the mass term positive everywhere?)"
                        ),
                    }
                })?;
                Ok(Auxiliary { transfer, solver })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(HiptmairXu {
            a: a.clone(),
            cycle,
            l1_inv,
            aux,
            n_aux_nodes: m,
        })
    }

    /// Number of edges (the dimension of the preconditioned system).
    pub fn n(&self) -> usize {
        self.l1_inv.len()
    }

    /// Number of nodes in each auxiliary space (the nodes off the Dirichlet boundary).
    pub fn n_auxiliary_nodes(&self) -> usize {
        self.n_aux_nodes
    }

    /// `z = B r` for a real `r` (see the module docs).
    ///
    /// Errors: [`FemError::LengthMismatch`] for vectors of the wrong length;
    /// [`FemError::NonFinite`] from an auxiliary solve.
    pub fn apply_real(&self, r: &[f64], z: &mut [f64]) -> Result<()> {
        for (what, len) in [("residual", r.len()), ("preconditioned residual", z.len())] {
            if len != self.n() {
                return Err(FemError::LengthMismatch {
                    what,
                    expected: self.n(),
                    got: len,
                });
            }
        }
        self.apply_block(r, z)
    }

    /// `Z = B R` for the columns of the column-major block `r` (edges × k): each column
    /// as [`HiptmairXu::apply_real`], with one sweep over each auxiliary factor for all
    /// columns.
    fn apply_block(&self, r: &[f64], z: &mut [f64]) -> Result<()> {
        let (n, m) = (self.n(), self.n_aux_nodes);
        let k = r.len() / n;
        let mut y = vec![0.0; m * k];
        // one auxiliary correction z += P A_P⁻¹ Pᵀ res, column by column
        let correct = |a: &Auxiliary, res: &[f64], z: &mut [f64], y: &mut [f64]| -> Result<()> {
            for (yc, rc) in y.chunks_mut(m).zip(res.chunks(n)) {
                a.transfer.restrict(rc, yc);
            }
            a.solver.solve_columns_in_place(y)?;
            for (zc, yc) in z.chunks_mut(n).zip(y.chunks(m)) {
                a.transfer.prolong_add(yc, zc);
            }
            Ok(())
        };
        match self.cycle {
            Cycle::Additive => {
                for (zc, rc) in z.chunks_mut(n).zip(r.chunks(n)) {
                    zc.par_iter_mut()
                        .zip(rc.par_iter().zip(&self.l1_inv))
                        .for_each(|(zi, (ri, di))| *zi = ri * di);
                }
                let mut acc = vec![0.0; n * k];
                for a in &self.aux {
                    correct(a, r, &mut acc, &mut y)?;
                }
                z.par_iter_mut().zip(&acc).for_each(|(zi, ai)| *zi += ai);
            }
            Cycle::Multiplicative => {
                // forward Gauss–Seidel from z = 0
                for (zc, rc) in z.chunks_mut(n).zip(r.chunks(n)) {
                    self.gauss_seidel(rc, zc, false);
                }
                let mut res = vec![0.0; n * k];
                for s in [0, 1, 2, 3, 2, 1, 0] {
                    for ((qc, zc), rc) in res.chunks_mut(n).zip(z.chunks(n)).zip(r.chunks(n)) {
                        self.a.mul_vec_sym(zc, qc);
                        qc.par_iter_mut().zip(rc).for_each(|(q, ri)| *q = ri - *q);
                    }
                    correct(&self.aux[s], &res, z, &mut y)?;
                }
                // backward Gauss–Seidel: the adjoint of the first sweep
                for (zc, rc) in z.chunks_mut(n).zip(r.chunks(n)) {
                    self.gauss_seidel(rc, zc, true);
                }
            }
        }
        Ok(())
    }

    /// One Gauss–Seidel sweep on `A z = r` from the current `z` (from zero when
    /// forward), rows ascending or (`backward`) descending; row `i` of the symmetric `A`
    /// is its column `i`.
    fn gauss_seidel(&self, r: &[f64], z: &mut [f64], backward: bool) {
        let (cp, ri, v) = (self.a.col_ptr(), self.a.row_idx(), self.a.values());
        let n = r.len();
        if !backward {
            z.iter_mut().for_each(|x| *x = 0.0);
        }
        for step in 0..n {
            let i = if backward { n - 1 - step } else { step };
            let (mut s, mut d) = (r[i], 0.0);
            for k in cp[i]..cp[i + 1] {
                let j = ri[k];
                if j == i {
                    d = v[k];
                } else {
                    s -= v[k] * z[j];
                }
            }
            z[i] = s / d;
        }
    }
}

impl crate::cocg::ComplexPreconditioner for HiptmairXu {
    /// `z = B Re r + j B Im r`, both parts in one block. The auxiliary solves of a
    /// finite residual are finite (the factors are of SPD matrices); a non-finite
    /// residual gives a non-finite `z`, which [`crate::cocg::cocg`] reports.
    fn apply(&self, r: &[c64], z: &mut [c64]) {
        let n = self.n();
        let mut block = vec![0.0; 2 * n];
        for (i, v) in r.iter().enumerate() {
            block[i] = v.re;
            block[n + i] = v.im;
        }
        let mut out = vec![0.0; 2 * n];
        let ok = r.len() == n && z.len() == n && self.apply_block(&block, &mut out).is_ok();
        for (i, zi) in z.iter_mut().enumerate() {
            *zi = if ok {
                c64::new(out[i], out[n + i])
            } else {
                c64::new(f64::NAN, f64::NAN)
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cocg::{ComplexJacobi, cocg};
    use crate::complex::ComplexCscMatrix;
    use crate::edge_space::{add_curl_curl, add_edge_mass, edge_load};
    use crate::generate::cuboid;
    use crate::{Mesh, assembly};
    use nalgebra::Vector3;
    use std::sync::Arc;

    fn cube(n: usize) -> Arc<Mesh> {
        Arc::new(cuboid([0.0; 3], [1.0; 3], [n; 3], None).unwrap())
    }

    /// The nodes on the cube's boundary (every facet of a generated cuboid is tagged).
    fn boundary_nodes(mesh: &Mesh) -> Vec<bool> {
        mesh.nodes()
            .iter()
            .map(|p| (0..3).any(|k| p[k].abs() < 1e-12 || (p[k] - 1.0).abs() < 1e-12))
            .collect()
    }

    /// Node 0 fixed: the gradient space loses its constant, so `A_G` is definite.
    fn one_fixed(mesh: &Mesh) -> Vec<bool> {
        let mut f = vec![false; mesh.n_nodes()];
        f[0] = true;
        f
    }

    #[test]
    fn the_nodal_interpolant_of_a_constant_field_is_the_gradient_of_a_linear_one() {
        // Π c = G (c·x) edge by edge: the two transfers agree on the fields in both
        // ranges, which a wrong sign, factor or node order in either breaks
        let mesh = cube(3);
        let space = EdgeSpace::new(mesh.clone());
        let free = one_fixed(&mesh);
        let mut a = assembly::pattern(&space);
        add_edge_mass(&space, &mut a, 1.0, |_, _| 1.0).unwrap();
        let hx = HiptmairXu::new(&space, &a, &free, Cycle::Additive).unwrap();
        let c = [0.3, -1.1, 2.0];
        let phi: Vec<f64> = mesh
            .nodes()
            .iter()
            .map(|p| c[0] * p.x + c[1] * p.y + c[2] * p.z)
            .collect();
        let mut via_g = vec![0.0; space.n_dofs()];
        // auxiliary column c is node c + 1 (node 0 is fixed)
        hx.aux[0].transfer.prolong_add(&phi[1..], &mut via_g);
        let mut via_pi = vec![0.0; space.n_dofs()];
        for k in 0..3 {
            hx.aux[k + 1]
                .transfer
                .prolong_add(&vec![c[k]; mesh.n_nodes() - 1], &mut via_pi);
        }
        let exact = space.interpolate(|_| Vector3::new(c[0], c[1], c[2]));
        for e in 0..space.n_dofs() {
            // the edges at node 0 lose its column in both transfers
            let (a, b) = space.edges().nodes(e);
            if a == 0 || b == 0 {
                continue;
            }
            assert!((via_g[e] - exact[e]).abs() < 1e-13, "G, edge {e}");
            assert!((via_pi[e] - exact[e]).abs() < 1e-13, "Π, edge {e}");
        }
    }

    #[test]
    fn the_galerkin_product_matches_the_dense_triple_product() {
        let mesh = cube(2);
        let space = EdgeSpace::new(mesh.clone());
        let mut a = assembly::pattern(&space);
        add_curl_curl(&space, &mut a, 1.0, |_, _| 1.0).unwrap();
        add_edge_mass(&space, &mut a, 0.5, |_, _| 1.0).unwrap();
        let hx = HiptmairXu::new(&space, &a, &one_fixed(&mesh), Cycle::Additive).unwrap();
        let (ne, m) = (space.n_dofs(), hx.n_auxiliary_nodes());
        for aux in &hx.aux {
            let t = &aux.transfer;
            let g = t.galerkin(&a);
            let mut p = vec![vec![0.0; m]; ne];
            for e in 0..ne {
                for &(c, v) in &t.row_entries[t.row_ptr[e]..t.row_ptr[e + 1]] {
                    p[e][c] = v;
                }
            }
            for i in 0..m {
                for j in 0..m {
                    let mut s = 0.0;
                    for e in 0..ne {
                        for f in 0..ne {
                            s += p[e][i] * a.get(e, f) * p[f][j];
                        }
                    }
                    assert!(
                        (g.get(i, j) - s).abs() < 1e-12 * (1.0 + s.abs()),
                        "({i}, {j})"
                    );
                }
            }
        }
    }

    /// `curl curl + β` on the unit cube, `n × E = 0` on its boundary, with a
    /// divergence-free load: the COCG iterations with the auxiliary spaces and with
    /// Jacobi alone, and the solution's difference from LU.
    fn iterations(n: usize, beta: f64, omega: f64, cycle: Cycle) -> (usize, usize, f64) {
        let mesh = cube(n);
        let space = EdgeSpace::new(mesh.clone());
        let mut fixed = vec![false; space.n_dofs()];
        let tags: std::collections::BTreeSet<u32> = mesh.facet_tags().iter().copied().collect();
        for tag in tags {
            for d in space.boundary_dofs(tag) {
                fixed[d] = true;
            }
        }
        let mut k = assembly::pattern(&space);
        add_curl_curl(&space, &mut k, 1.0, |_, _| 1.0).unwrap();
        add_edge_mass(&space, &mut k, beta, |_, _| 1.0).unwrap();
        let mut m = k.zeros_like();
        add_edge_mass(&space, &mut m, omega, |_, _| 1.0).unwrap();
        let f = edge_load(&space, 2, |_, x| {
            // ∇×(sin πx sin πy sin πz, 0, 0)-like divergence-free field
            let s = std::f64::consts::PI;
            Vector3::new(0.0, (s * x.z).sin(), (s * x.y).sin())
        })
        .unwrap();
        let mut abs = k.lin_comb(1.0, 1.0, &m).unwrap();
        abs.eliminate(&fixed);
        let mut a = ComplexCscMatrix::from_parts(&k, &m).unwrap();
        a.eliminate(&fixed);
        let b: Vec<c64> = f
            .iter()
            .zip(&fixed)
            .map(|(v, &x)| c64::new(if x { 0.0 } else { *v }, 0.0))
            .collect();
        let hx = HiptmairXu::new(&space, &abs, &boundary_nodes(&mesh), cycle).unwrap();
        let mut x = vec![c64::new(0.0, 0.0); b.len()];
        let with = cocg(&a, &hx, &b, &mut x, 1e-8, 5000).unwrap().iterations;
        let lu = crate::complex::ComplexLu::new(&a)
            .unwrap()
            .solve(&b)
            .unwrap();
        let err = x
            .iter()
            .zip(&lu)
            .map(|(p, q)| (p - q).norm_sqr())
            .sum::<f64>()
            .sqrt()
            / lu.iter().map(|q| q.norm_sqr()).sum::<f64>().sqrt();
        let mut y = vec![c64::new(0.0, 0.0); b.len()];
        let jac = ComplexJacobi::new(&a).unwrap();
        let without = cocg(&a, &jac, &b, &mut y, 1e-8, 20_000).unwrap().iterations;
        (with, without, err)
    }

    #[test]
    fn the_auxiliary_spaces_keep_the_iterations_bounded_as_the_mesh_is_refined() {
        // a small mass term (β h² ≪ 1: the gradients nearly in the kernel) and an
        // eddy-current-sized imaginary part
        let (m4, j4, e4) = iterations(4, 1e-4, 1.0, Cycle::Multiplicative);
        let (m8, j8, e8) = iterations(8, 1e-4, 1.0, Cycle::Multiplicative);
        let (a8, _, ea8) = iterations(8, 1e-4, 1.0, Cycle::Additive);
        // with the auxiliary spaces, refinement by 2 adds few iterations (mesh
        // independence, Hiptmair & Xu 2007 Thm. 7.1; measured 25 -> 30 multiplicative);
        // Jacobi alone needs 313 at n = 8 and grows like 1/h (95 at n = 4)
        assert!(m8 <= m4 + 8, "multiplicative: {m4} -> {m8} iterations");
        assert!(j8 >= 5 * m8, "Jacobi {j8} against multiplicative {m8}");
        assert!(j8 >= 2 * j4, "Jacobi: {j4} -> {j8}");
        // the additive cycle takes about twice the multiplicative one's (69 at n = 8)
        assert!(
            a8 > m8 && 3 * a8 < j8,
            "additive {a8}, multiplicative {m8}, Jacobi {j8}"
        );
        // COCG stops at a residual of 1e-8 and this matrix's condition number on the
        // divergence-free part the load excites is below 10⁴: 1e-4 relative error
        for e in [e4, e8, ea8] {
            assert!(e < 1e-4, "error against LU {e:e}");
        }
    }

    #[test]
    fn a_zero_mass_term_is_refused_by_name() {
        let mesh = cube(2);
        let space = EdgeSpace::new(mesh.clone());
        let mut a = assembly::pattern(&space);
        add_curl_curl(&space, &mut a, 1.0, |_, _| 1.0).unwrap();
        let e = HiptmairXu::new(&space, &a, &one_fixed(&mesh), Cycle::Additive).unwrap_err();
        assert!(
            matches!(&e, FemError::Factorization { solver: "hiptmair-xu", reason } if reason.contains("gradient")),
            "{e}"
        );
        let e = HiptmairXu::new(&space, &a, &[false], Cycle::Additive).unwrap_err();
        assert!(matches!(e, FemError::LengthMismatch { .. }));
    }
}
