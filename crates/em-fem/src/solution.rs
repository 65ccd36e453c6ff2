//! The solved eddy-current field and what is computed from it: Joule heat, power, coil
//! impedance, flux density, current density, VTK.
//!
//! With the potential phasor `A` (peak, Wb/m), `E = −jωA` and the eddy current density
//! `J_e = σE` (zero in stranded coils), the time-averaged Joule heat density is
//!
//! ```text
//! q = ½ σ |E|² = ½ σ ω² |A|²                                  (W/m³)
//! ```
//!
//! (the ½ of the time average of a peak phasor; Elmer's `HarmPowerCoeff` 0.5). The
//! flux density is `B = (∂_y A, −∂_x A)` (planar) or `B = (−∂_z A, ∂_r A + A/r)`
//! (axisymmetric, components `(B_r, B_z)`), and `B = ∇×A` of the edge-element potential in
//! 3D (constant per cell). The flux linkage of coil `k` is
//! `λ_k = Σ_sections ±(N/S) ∫ A w dS` (w = 1 or 2πr), which is the load vector of the coil
//! dotted with the DOF values, and its impedance matrix is `Z_kl = jω λ_k(A_l) + R_k δ_kl`
//! for `A_l` the field of coil `l` at unit current. `½ Re Σ Z_kl I_l I_k*` equals the
//! total Joule power (Poynting's theorem), which the tests check.

use crate::coil::Drive;
use crate::error::{EmError, EmWarning, Result};
use crate::problem::{EddyProblem, Formulation};
use fem_core::quadrature::cell_rule;
use fem_core::vtk::{VtuData, VtuEncoding, write_vtu_data_encoded};
use fem_core::{
    CellField, EdgeSpace, Embedding, FunctionSpace, Locator, Moving, ReferenceElement, Trajectory,
    VectorElement, c64,
};
use nalgebra::{Point3, Vector3};
use rayon::prelude::*;
use std::path::Path;
use std::sync::Arc;

/// The impedance of one coil: `Z = R + jωL`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoilImpedance {
    /// Complex impedance, Ω (Ω/m in 2D planar).
    pub z: c64,
    /// Resistance `Re Z`, Ω (Ω/m).
    pub resistance: f64,
    /// Inductance `Im Z / ω`, H (H/m).
    pub inductance: f64,
}

/// A solved problem. See the module docs for the formulas.
#[derive(Debug, Clone)]
pub struct EddySolution {
    formulation: Formulation,
    omega: f64,
    space: Arc<FunctionSpace>,
    locator: Arc<Locator>,
    cell_sigma: Vec<f64>,
    cell_coil: Vec<Option<(usize, f64)>>,
    a: Vec<c64>,
    unit: Vec<Vec<c64>>,
    currents: Vec<c64>,
    impedance: Vec<c64>,
    joule: Vec<f64>,
    cell_volume: Vec<f64>,
    warnings: Vec<EmWarning>,
    edge: Option<Arc<EdgeSpace>>,
    cell_source: Vec<Option<(usize, Vector3<f64>)>>,
    source_divergence: Vec<(f64, f64)>,
    iterations: Vec<usize>,
}

/// The edge-element potential and its curl at reference point `xi` of cell `c` (3D).
fn eval_edge(edge: &EdgeSpace, a: &[c64], c: usize, xi: &[f64; 3]) -> ([c64; 3], [c64; 3]) {
    let n = edge.element().n_basis();
    let (mut w, mut cw) = ([Vector3::zeros(); 6], [Vector3::zeros(); 6]);
    edge.basis_at(c, xi, &mut w[..n], &mut cw[..n]);
    let dofs = edge.edges().cell_edges(c);
    let (mut v, mut cu) = ([c64::new(0.0, 0.0); 3], [c64::new(0.0, 0.0); 3]);
    for i in 0..n {
        let ai = a[dofs[i]];
        for r in 0..3 {
            v[r] += ai * w[i][r];
            cu[r] += ai * cw[i][r];
        }
    }
    (v, cu)
}

/// The potential and its gradient at one reference point of a cell.
fn eval_at(
    space: &FunctionSpace,
    a: &[c64],
    c: usize,
    xi: &[f64; 3],
) -> (c64, [c64; 2], Point3<f64>) {
    let el = space.element();
    let n = el.n_basis();
    let mut phi = vec![0.0; n];
    let mut dphi = vec![[0.0; 3]; n];
    el.values(xi, &mut phi);
    el.gradients(xi, &mut dphi);
    let geo = space.geometry(c);
    let it = &geo.inv_transpose;
    let dofs = space.cell_dofs(c);
    let mut v = c64::new(0.0, 0.0);
    let mut g = [c64::new(0.0, 0.0); 2];
    for i in 0..n {
        let ai = a[dofs[i]];
        v += ai * phi[i];
        for r in 0..2 {
            let gr = it[(r, 0)] * dphi[i][0] + it[(r, 1)] * dphi[i][1];
            g[r] += ai * gr;
        }
    }
    (v, g, geo.map(xi))
}

impl EddySolution {
    pub(crate) fn new(
        p: &EddyProblem,
        background: Option<Vec<c64>>,
        unit: Vec<Vec<c64>>,
    ) -> Result<EddySolution> {
        let omega = p.omega();
        let nk = unit.len();
        // Z_kl = jω f_k·a_l (+ R_k on the diagonal)
        let mut z = vec![c64::new(0.0, 0.0); nk * nk];
        let mut z_bg = vec![c64::new(0.0, 0.0); nk];
        for k in 0..nk {
            let f = &p.rhs[k];
            let lambda =
                |a: &[c64]| -> c64 { f.iter().zip(a).map(|(fi, ai)| ai * *fi).sum::<c64>() };
            for l in 0..nk {
                z[k * nk + l] = c64::new(0.0, omega) * lambda(&unit[l]);
            }
            z[k * nk + k] += c64::new(p.coils[k].resistance, 0.0);
            if let Some(bg) = &background {
                z_bg[k] = c64::new(0.0, omega) * lambda(bg);
            }
        }
        let currents = drive_currents(p, &z, &z_bg)?;
        let nd = p.n_dofs();
        let mut a = background.unwrap_or_else(|| vec![c64::new(0.0, 0.0); nd]);
        for (l, ul) in unit.iter().enumerate() {
            for (ai, ui) in a.iter_mut().zip(ul) {
                *ai += currents[l] * ui;
            }
        }
        if let Some(i) = a
            .iter()
            .position(|v| !(v.re.is_finite() && v.im.is_finite()))
        {
            return Err(EmError::NonFinite {
                what: "potential (combined)",
                index: i,
            });
        }
        let space = p.space.clone();
        let form = p.formulation;
        let per_cell = match &p.edge {
            None => joule_nodal(&space, form, &p.cell_sigma, omega, &a),
            Some(edge) => joule_edge(edge, &p.cell_sigma, omega, &a),
        };
        let joule: Vec<f64> = per_cell.iter().map(|x| x.0).collect();
        let cell_volume: Vec<f64> = per_cell.iter().map(|x| x.1).collect();
        if let Some(c) = joule.iter().position(|v| !v.is_finite()) {
            return Err(EmError::NonFinite {
                what: "joule heat of cell",
                index: c,
            });
        }
        Ok(EddySolution {
            formulation: form,
            omega,
            locator: Arc::new(Locator::new(space.mesh().clone())),
            space,
            cell_sigma: p.cell_sigma.clone(),
            cell_coil: p.cell_coil.clone(),
            a,
            unit,
            currents,
            impedance: z,
            joule,
            cell_volume,
            warnings: p.warnings.clone(),
            cell_source: source_directions(p),
            edge: p.edge.clone(),
            source_divergence: p.source_divergence.clone(),
            iterations: Vec::new(),
        })
    }

    /// The formulation solved.
    pub fn formulation(&self) -> Formulation {
        self.formulation
    }
    /// Angular frequency ω, rad/s.
    pub fn omega(&self) -> f64 {
        self.omega
    }
    /// The Lagrange space of the potential (2D), or the P1 space of the mesh (3D).
    pub fn space(&self) -> &Arc<FunctionSpace> {
        &self.space
    }
    /// The Nédélec space of the potential (3D only).
    pub fn edge_space(&self) -> Option<&Arc<EdgeSpace>> {
        self.edge.as_ref()
    }
    /// Per coil, the relative divergence of the 3D source before and after the
    /// projection ([`crate::EddyProblem::source_divergence`]); empty in 2D.
    pub fn source_divergence(&self) -> &[(f64, f64)] {
        &self.source_divergence
    }
    /// The iterative solver's COCG iterations, one per coil ([`crate::solver`]); empty
    /// after a direct solve.
    pub fn iterations(&self) -> &[usize] {
        &self.iterations
    }
    pub(crate) fn set_iterations(&mut self, iterations: Vec<usize>) {
        self.iterations = iterations;
    }
    /// DOF values of the potential phasor `A` (peak): Wb/m at the nodes (2D), or the
    /// edge moments `∫_e A·t ds`, Wb (3D).
    pub fn potential(&self) -> &[c64] {
        &self.a
    }
    /// The field of coil `k` at 1 A (homogeneous Dirichlet data), Wb/m per A.
    pub fn unit_potential(&self, k: usize) -> &[c64] {
        &self.unit[k]
    }
    /// Coil currents (peak phasors), A: as driven, or from the voltages.
    pub fn currents(&self) -> &[c64] {
        &self.currents
    }
    /// The impedance matrix entry `Z_kl`, Ω (Ω/m planar): the voltage of coil `k` per
    /// ampere in coil `l`.
    pub fn impedance_matrix(&self, k: usize, l: usize) -> c64 {
        let n = self.currents.len();
        self.impedance[k * n + l]
    }
    /// The self-impedance of coil `k`, with `R` and `L`.
    pub fn impedance(&self, k: usize) -> CoilImpedance {
        let z = self.impedance_matrix(k, k);
        CoilImpedance {
            z,
            resistance: z.re,
            inductance: z.im / self.omega,
        }
    }
    /// Warnings of the problem (unresolved skin depth).
    pub fn warnings(&self) -> &[EmWarning] {
        &self.warnings
    }
    /// Time-averaged Joule heat density of every cell, W/m³ (the cell's power over its
    /// volume; zero outside conductors and in stranded coils).
    pub fn joule_density(&self) -> &[f64] {
        &self.joule
    }
    /// Volume of every cell, m³ (per unit length, m², planar; `∫ 2πr` axisymmetric).
    pub fn cell_volumes(&self) -> &[f64] {
        &self.cell_volume
    }
    /// Total time-averaged Joule power, W (W/m planar). Summed in cell order.
    pub fn total_power(&self) -> f64 {
        self.joule
            .iter()
            .zip(&self.cell_volume)
            .map(|(q, v)| q * v)
            .sum()
    }
    /// Joule power of the cells of region `region`, W (W/m planar).
    pub fn region_power(&self, region: u32) -> f64 {
        let regions = self.space.mesh().regions();
        (0..self.joule.len())
            .filter(|&c| regions[c] == region)
            .map(|c| self.joule[c] * self.cell_volume[c])
            .sum()
    }
    /// The Joule heat density as a [`fem_core::ScalarField`] (W/m³, one value per cell),
    /// in the coil frame, sampled through `embedding` (e.g. [`Embedding::RevolveZ`] for
    /// an axisymmetric solution sampled by a 3D heat problem).
    pub fn joule_heat(&self, embedding: Embedding) -> Result<CellField> {
        Ok(CellField::new(self.locator.clone(), self.joule.clone())?.with_embedding(embedding)?)
    }
    /// The Joule heat carried rigidly along `path` (the coil's motion; valid since the
    /// magnetic Reynolds number μ₀σvL ≈ 10⁻⁸ ≪ 1: motion induces no currents).
    pub fn moving_joule_heat<P: Trajectory>(
        &self,
        embedding: Embedding,
        path: P,
    ) -> Result<Moving<CellField, P>> {
        Ok(Moving::along(self.joule_heat(embedding)?, path))
    }

    /// `B` (T, peak phasor) from `A` and `∇A` at mesh point `x`.
    fn b_from(&self, a: c64, g: [c64; 2], x: &Point3<f64>) -> [c64; 2] {
        match self.formulation {
            // planar (3D never comes here: its B is the curl of the edge potential)
            Formulation::Planar | Formulation::ThreeD => [g[1], -g[0]],
            Formulation::Axisymmetric => {
                // on the axis A/r → ∂_r A (A vanishes there linearly)
                let a_over_r = if x.x > 0.0 { a / x.x } else { g[0] };
                [-g[1], g[0] + a_over_r]
            }
        }
    }
    /// The flux density at mesh point `x` (planar `(B_x, B_y)`, axisymmetric
    /// `(B_r, B_z)`), T, or `None` outside the mesh and in 3D (use
    /// [`EddySolution::b_vector_at`]).
    pub fn b_at(&self, x: &Point3<f64>) -> Option<[c64; 2]> {
        if self.edge.is_some() {
            return None;
        }
        let loc = self.locator.locate(x)?;
        let (a, g, _) = eval_at(&self.space, &self.a, loc.cell, &loc.xi);
        Some(self.b_from(a, g, x))
    }
    /// The flux density vector at mesh point `x`, T, in every formulation (2D: the
    /// in-plane components `(B_x, B_y, 0)` or `(B_r, B_z, 0)`), or `None` outside.
    pub fn b_vector_at(&self, x: &Point3<f64>) -> Option<[c64; 3]> {
        let loc = self.locator.locate(x)?;
        Some(self.b_vector_in(loc.cell, &loc.xi))
    }
    fn b_vector_in(&self, c: usize, xi: &[f64; 3]) -> [c64; 3] {
        match &self.edge {
            Some(edge) => eval_edge(edge, &self.a, c, xi).1,
            None => {
                let (a, g, x) = eval_at(&self.space, &self.a, c, xi);
                let b = self.b_from(a, g, &x);
                [b[0], b[1], c64::new(0.0, 0.0)]
            }
        }
    }
    /// The flux density vector at every cell centroid, T (2D: in-plane components).
    pub fn b_vectors(&self) -> Vec<[c64; 3]> {
        let xi = centroid(self.space.mesh().dim().n());
        (0..self.space.mesh().n_cells())
            .into_par_iter()
            .map(|c| self.b_vector_in(c, &xi))
            .collect()
    }
    /// The potential vector `A` (3D), Wb/m, at every cell centroid; 2D: `(0, 0, A)`.
    pub fn a_vectors(&self) -> Vec<[c64; 3]> {
        let d = self.space.mesh().dim().n();
        let xi = centroid(d);
        (0..self.space.mesh().n_cells())
            .into_par_iter()
            .map(|c| match &self.edge {
                Some(edge) => eval_edge(edge, &self.a, c, &xi).0,
                None => {
                    let z = c64::new(0.0, 0.0);
                    [z, z, eval_at(&self.space, &self.a, c, &xi).0]
                }
            })
            .collect()
    }
    /// The current density vector at every cell centroid, A/m²: the eddy current
    /// `−jωσA` plus the coil's nominal source `±(N I/S) t` (3D; the solve uses its
    /// divergence-free projection, [`crate::three_d`]); 2D: `(0, 0, J)`.
    pub fn current_density_vectors(&self) -> Vec<[c64; 3]> {
        if self.edge.is_none() {
            let z = c64::new(0.0, 0.0);
            return self
                .current_density_cells()
                .into_iter()
                .map(|j| [z, z, j])
                .collect();
        }
        let a = self.a_vectors();
        (0..a.len())
            .map(|c| {
                let mut j = [c64::new(0.0, 0.0); 3];
                for r in 0..3 {
                    j[r] = c64::new(0.0, -self.omega * self.cell_sigma[c]) * a[c][r];
                    if let Some((k, t)) = self.cell_source[c] {
                        j[r] += self.currents[k] * t[r];
                    }
                }
                j
            })
            .collect()
    }
    /// The potential at mesh point `x`, Wb/m, or `None` outside the mesh and in 3D
    /// (where `A` is a vector: [`EddySolution::a_vectors`]).
    pub fn a_at(&self, x: &Point3<f64>) -> Option<c64> {
        if self.edge.is_some() {
            return None;
        }
        let loc = self.locator.locate(x)?;
        Some(eval_at(&self.space, &self.a, loc.cell, &loc.xi).0)
    }
    /// The flux density at every cell centroid, T (2D components; in 3D the x and y
    /// components of [`EddySolution::b_vectors`]).
    pub fn b_cells(&self) -> Vec<[c64; 2]> {
        if self.edge.is_some() {
            return self.b_vectors().into_iter().map(|b| [b[0], b[1]]).collect();
        }
        let xi = [1.0 / 3.0, 1.0 / 3.0, 0.0];
        (0..self.space.mesh().n_cells())
            .into_par_iter()
            .map(|c| {
                let (a, g, x) = eval_at(&self.space, &self.a, c, &xi);
                self.b_from(a, g, &x)
            })
            .collect()
    }
    /// The current density (out of plane / azimuthal) at every cell centroid, A/m²:
    /// the eddy current `−jωσA` in conductors plus the coil's source `±N I/S` (2D; in
    /// 3D the z component of [`EddySolution::current_density_vectors`]).
    pub fn current_density_cells(&self) -> Vec<c64> {
        if self.edge.is_some() {
            return self
                .current_density_vectors()
                .into_iter()
                .map(|j| j[2])
                .collect();
        }
        let xi = [1.0 / 3.0, 1.0 / 3.0, 0.0];
        (0..self.space.mesh().n_cells())
            .into_par_iter()
            .map(|c| {
                let (a, _, _) = eval_at(&self.space, &self.a, c, &xi);
                let eddy = c64::new(0.0, -self.omega * self.cell_sigma[c]) * a;
                let src = self.cell_coil[c]
                    .map(|(k, j)| self.currents[k] * j)
                    .unwrap_or(c64::new(0.0, 0.0));
                eddy + src
            })
            .collect()
    }

    /// Writes a `.vtu` (ASCII) with `|A|`, `Re A`, `Im A` on the nodes and `q`, `|B|`,
    /// `B_re`, `B_im`, `J_re`, `J_im` on the cells (the in-plane components of B in the
    /// first two slots; J out of plane in the third); in 3D the cell data of
    /// [`EddySolution::write_vtk_encoded`].
    pub fn write_vtk(&self, path: &Path) -> Result<()> {
        self.write_vtk_encoded(path, VtuEncoding::Ascii)
    }

    /// [`EddySolution::write_vtk`] in `encoding` ([`VtuEncoding::Base64`]: inline
    /// binary, lossless, about half the ASCII size). In 3D: cell data `q`, `|B|`, and
    /// the vectors `B`, `J`, `A` (real and imaginary parts) at the cell centroids.
    pub fn write_vtk_encoded(&self, path: &Path, encoding: VtuEncoding) -> Result<()> {
        if self.edge.is_some() {
            return self.write_vtk_3d(path, encoding);
        }
        let mesh = self.space.mesh();
        let nn = mesh.n_nodes();
        let abs: Vec<f64> = self.a[..nn].iter().map(|v| v.norm()).collect();
        let re: Vec<f64> = self.a[..nn].iter().map(|v| v.re).collect();
        let im: Vec<f64> = self.a[..nn].iter().map(|v| v.im).collect();
        let b = self.b_cells();
        let babs: Vec<f64> = b
            .iter()
            .map(|v| (v[0].norm_sqr() + v[1].norm_sqr()).sqrt())
            .collect();
        let b_re: Vec<[f64; 3]> = b.iter().map(|v| [v[0].re, v[1].re, 0.0]).collect();
        let b_im: Vec<[f64; 3]> = b.iter().map(|v| [v[0].im, v[1].im, 0.0]).collect();
        let j = self.current_density_cells();
        let j_re: Vec<[f64; 3]> = j.iter().map(|v| [0.0, 0.0, v.re]).collect();
        let j_im: Vec<[f64; 3]> = j.iter().map(|v| [0.0, 0.0, v.im]).collect();
        let point = [("A_abs", &abs[..]), ("A_re", &re[..]), ("A_im", &im[..])];
        let cell = [("q", &self.joule[..]), ("B_abs", &babs[..])];
        let cv = [
            ("B_re", &b_re[..]),
            ("B_im", &b_im[..]),
            ("J_re", &j_re[..]),
            ("J_im", &j_im[..]),
        ];
        write_vtu_data_encoded(
            path,
            mesh,
            &VtuData {
                point: &point,
                cell: &cell,
                point_vectors: &[],
                cell_vectors: &cv,
            },
            encoding,
        )?;
        Ok(())
    }
}

impl EddySolution {
    /// 3D: cell data `q`, `|B|`, and the vectors `B`, `J`, `A` (real and imaginary parts)
    /// at the cell centroids.
    fn write_vtk_3d(&self, path: &Path, encoding: VtuEncoding) -> Result<()> {
        let mesh = self.space.mesh();
        let split = |v: &[[c64; 3]]| -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
            (
                v.iter().map(|x| [x[0].re, x[1].re, x[2].re]).collect(),
                v.iter().map(|x| [x[0].im, x[1].im, x[2].im]).collect(),
            )
        };
        let b = self.b_vectors();
        let babs: Vec<f64> = b
            .iter()
            .map(|v| v.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt())
            .collect();
        let (b_re, b_im) = split(&b);
        let (j_re, j_im) = split(&self.current_density_vectors());
        let (a_re, a_im) = split(&self.a_vectors());
        let cell = [("q", &self.joule[..]), ("B_abs", &babs[..])];
        let cv = [
            ("B_re", &b_re[..]),
            ("B_im", &b_im[..]),
            ("J_re", &j_re[..]),
            ("J_im", &j_im[..]),
            ("A_re", &a_re[..]),
            ("A_im", &a_im[..]),
        ];
        write_vtu_data_encoded(
            path,
            mesh,
            &VtuData {
                point: &[],
                cell: &cell,
                point_vectors: &[],
                cell_vectors: &cv,
            },
            encoding,
        )?;
        Ok(())
    }
}

/// The reference centroid of a triangle (d = 2) or tetrahedron (d = 3).
fn centroid(d: usize) -> [f64; 3] {
    if d == 3 {
        [0.25; 3]
    } else {
        [1.0 / 3.0, 1.0 / 3.0, 0.0]
    }
}

/// Per cell, the coil and its nominal source per ampere `±(N/S) t(centroid)` (3D; for
/// an unmeshed winding, the cells whose centroid it contains).
fn source_directions(p: &EddyProblem) -> Vec<Option<(usize, Vector3<f64>)>> {
    let mesh = p.space.mesh();
    if p.edge.is_none() {
        return vec![None; mesh.n_cells()];
    }
    (0..mesh.n_cells())
        .map(|c| {
            let v = mesh.cell(c);
            let g = Point3::from(
                v.iter()
                    .fold(Vector3::zeros(), |s, &n| s + mesh.nodes()[n].coords)
                    / v.len() as f64,
            );
            if let Some((k, j)) = p.cell_coil[c] {
                let path = p.coils[k].path?;
                return Some((k, path.direction(&g) * j));
            }
            p.coils.iter().enumerate().find_map(|(k, coil)| {
                let path = coil
                    .path
                    .filter(|path| coil.is_unmeshed() && path.contains(&g))?;
                Some((k, path.direction(&g) * (coil.turns / path.cross_section())))
            })
        })
        .collect()
}

/// Per cell, `(q, volume)` of a nodal (2D) potential: `q = ½σω² ∫|A|² w / ∫ w`, a rule
/// two degrees above `|A|²`.
fn joule_nodal(
    space: &FunctionSpace,
    form: Formulation,
    cell_sigma: &[f64],
    omega: f64,
    a: &[c64],
) -> Vec<(f64, f64)> {
    let deg = 2 * space.order().degree() + 2;
    let rule = cell_rule(space.mesh().dim(), deg);
    let el = space.element();
    let n = el.n_basis();
    let mut phi = vec![0.0; rule.weights.len() * n];
    for (q, xi) in rule.points.iter().enumerate() {
        el.values(xi, &mut phi[q * n..(q + 1) * n]);
    }
    let nc = space.mesh().n_cells();
    (0..nc)
        .into_par_iter()
        .map(|c| {
            let geo = space.geometry(c);
            let dofs = space.cell_dofs(c);
            let s = cell_sigma[c];
            let (mut e2, mut vol) = (0.0, 0.0);
            for (q, xi) in rule.points.iter().enumerate() {
                let w = rule.weights[q] * geo.det * form.weight(&geo.map(xi));
                vol += w;
                if s > 0.0 {
                    let mut v = c64::new(0.0, 0.0);
                    for i in 0..n {
                        v += a[dofs[i]] * phi[q * n + i];
                    }
                    e2 += w * v.norm_sqr();
                }
            }
            let q = if s > 0.0 {
                0.5 * s * omega * omega * e2 / vol
            } else {
                0.0
            };
            (q, vol)
        })
        .collect()
}

/// Per cell, `(q, volume)` of an edge-element (3D) potential: `q = ½σω² ∫|A|² / |K|` by
/// the degree-2 rule, exact for the linear `A` of a lowest-order Nédélec cell (so that
/// `Σ q|K|` is exactly `½ω² a*M_σ a`, the Poynting identity of the module docs).
fn joule_edge(edge: &EdgeSpace, cell_sigma: &[f64], omega: f64, a: &[c64]) -> Vec<(f64, f64)> {
    let rule = cell_rule(edge.mesh().dim(), 2);
    (0..edge.mesh().n_cells())
        .into_par_iter()
        .map(|c| {
            let geo = edge.geometry(c);
            let vol: f64 = rule.weights.iter().map(|w| w * geo.det).sum();
            let s = cell_sigma[c];
            if s == 0.0 {
                return (0.0, vol);
            }
            let e2: f64 = rule
                .points
                .iter()
                .zip(&rule.weights)
                .map(|(xi, w)| {
                    let (v, _) = eval_edge(edge, a, c, xi);
                    w * geo.det * v.iter().map(|x| x.norm_sqr()).sum::<f64>()
                })
                .sum();
            (0.5 * s * omega * omega * e2 / vol, vol)
        })
        .collect()
}

/// The coil currents: given for current-driven coils, and from `Σ_l Z_kl I_l = V_k − Z_bg,k`
/// for the voltage-driven ones (dense Gaussian elimination with partial pivoting).
fn drive_currents(p: &EddyProblem, z: &[c64], z_bg: &[c64]) -> Result<Vec<c64>> {
    let nk = p.coils.len();
    let mut currents = vec![c64::new(0.0, 0.0); nk];
    let mut vdriven = Vec::new();
    for (k, c) in p.coils.iter().enumerate() {
        match c.drive {
            Drive::Current(i) => currents[k] = i,
            Drive::Voltage(_) => vdriven.push(k),
        }
    }
    let m = vdriven.len();
    if m == 0 {
        return Ok(currents);
    }
    // the m×m system of the voltage-driven coils, right-hand side moved
    let mut a = vec![c64::new(0.0, 0.0); m * m];
    let mut b = vec![c64::new(0.0, 0.0); m];
    for (r, &k) in vdriven.iter().enumerate() {
        let v = match p.coils[k].drive {
            Drive::Voltage(v) => v,
            Drive::Current(_) => c64::new(0.0, 0.0), // not in `vdriven`
        };
        b[r] = v - z_bg[k];
        for l in 0..nk {
            if let Some(s) = vdriven.iter().position(|&x| x == l) {
                a[r * m + s] = z[k * nk + l];
            } else {
                b[r] -= z[k * nk + l] * currents[l];
            }
        }
    }
    let scale = a.iter().map(|v| v.norm()).fold(0.0f64, f64::max);
    for col in 0..m {
        let piv = (col..m)
            .max_by(|&i, &j| a[i * m + col].norm().total_cmp(&a[j * m + col].norm()))
            .unwrap_or(col);
        if a[piv * m + col].norm() <= 1e-14 * scale || scale == 0.0 {
            return Err(EmError::SingularImpedance {
                pivot: a[piv * m + col].norm(),
            });
        }
        if piv != col {
            for j in 0..m {
                a.swap(piv * m + j, col * m + j);
            }
            b.swap(piv, col);
        }
        for i in col + 1..m {
            let f = a[i * m + col] / a[col * m + col];
            for j in col..m {
                let v = a[col * m + j];
                a[i * m + j] -= f * v;
            }
            let bc = b[col];
            b[i] -= f * bc;
        }
    }
    for col in (0..m).rev() {
        let mut s = b[col];
        for j in col + 1..m {
            s -= a[col * m + j] * b[j];
        }
        b[col] = s / a[col * m + col];
    }
    for (r, &k) in vdriven.iter().enumerate() {
        currents[k] = b[r];
    }
    Ok(currents)
}
