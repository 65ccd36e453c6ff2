//! The time-harmonic eddy-current problem: 2D planar `A_z`, axisymmetric `A_φ`, and 3D
//! `A*` on Nédélec tetrahedra (the 3D equations are in [`crate::three_d`]).
//!
//! Phasors with the `e^{jωt}` convention, peak amplitudes. With `B = ∇×A`, `E = −jωA`
//! (no electric scalar potential: 2D conductors are connected at infinity, as in the
//! harmonic 2D solvers of Elmer and GetDP), `ν = 1/(μ₀μ_r)`, and the stranded-coil source
//! `J_s` (uniform over each coil section, see [`crate::coil`]), the potential solves
//!
//! ```text
//! planar (A = A_z(x, y) ẑ):        −∇·(ν ∇A) + jωσ A = J_s
//! axisymmetric (A = A_φ(r, z) φ̂):  −∂_r(ν (1/r) ∂_r(rA)) − ∂_z(ν ∂_z A) + jωσ A = J_s
//! ```
//!
//! and the Galerkin weak forms on P1/P2 triangles are: find `A_h` (equal to the Dirichlet
//! data on `Γ_D`) with, for every test function `v` vanishing on `Γ_D`,
//!
//! ```text
//! planar:  ∫ ν ∇A·∇v dS + jω ∫ σ A v dS = ∫ J_s v dS
//! axi:     ∫ ν [(∂_r A + A/r)(∂_r v + v/r) + ∂_z A ∂_z v] 2πr dr dz
//!            + jω ∫ σ A v 2πr dr dz = ∫ J_s v 2πr dr dz
//! ```
//!
//! (Jin, *The Finite Element Method in Electromagnetics*, 3rd ed. 2014, §6.3 for the
//! planar form; the axisymmetric curl `B_z = ∂_r A + A/r` as in Elmer's
//! `MagnetoDynamics2D` and GetDP's `VolAxiSqu` templates.) The natural boundary condition
//! is zero tangential `H` (`ν ∂A/∂n = 0` planar; `B_z = 0` on `r = const`, `B_r = 0` on
//! `z = const`, axisymmetric): a symmetry plane of the field. On the axis `r = 0` the
//! potential vanishes and is fixed automatically; far boundaries take `A = 0` (or any
//! value) by [`EddyProblemBuilder::dirichlet`]. The mesh coordinates are `x = r`,
//! `y = z` in axisymmetric problems (an r–z drawing in the xz plane is mapped there by
//! [`fem_core::gmsh`]).
//!
//! The complex system `(K + jωM_σ) a = f` is solved for each coil at unit current, then
//! combined with the coil currents (linear superposition): by sparse LU
//! ([`fem_core::ComplexLu`]) factorised once, or in 3D by preconditioned COCG
//! ([`crate::solver`]).

use crate::coil::Coil;
use crate::error::{EmError, EmWarning, Result, positive};
use crate::material::Material;
use crate::solution::EddySolution;
use crate::solver::EmSolver;
use fem_core::{
    ComplexCscMatrix, ComplexLu, ComplexSymmetricLdlt, CscMatrix, Dim, EdgeSpace, FunctionSpace,
    HiptmairXu, Mesh, Order, assembly, c64, cocg,
};
use std::collections::{BTreeMap, BTreeSet};
use std::f64::consts::PI;
use std::sync::Arc;

/// Which eddy-current formulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Formulation {
    /// Cross-section of long conductors: `A = A_z(x, y)`; powers per unit length (W/m),
    /// impedances per unit length (Ω/m).
    Planar,
    /// Rotationally symmetric about the z axis: `A = A_φ(r, z)` on the r–z half-plane
    /// (mesh `x = r ≥ 0`, `y = z`); powers in W, impedances in Ω (2πr weight).
    Axisymmetric,
    /// Three-dimensional: the modified vector potential `A*` (the electric scalar
    /// potential absorbed, `E = −jωA*`) on lowest-order Nédélec tetrahedra, gauged in
    /// non-conducting regions by a small regularisation ([`crate::three_d`]); powers in
    /// W, impedances in Ω. Coils need a [`crate::CoilPath`].
    ThreeD,
}

impl Formulation {
    /// The name used in messages.
    pub fn name(self) -> &'static str {
        match self {
            Formulation::Planar => "planar A_z",
            Formulation::Axisymmetric => "axisymmetric A_phi",
            Formulation::ThreeD => "3D A* (Nedelec)",
        }
    }
    /// The measure weight at mesh point `x`: 1 (planar, 3D) or 2πr (axisymmetric).
    pub fn weight(self, x: &nalgebra::Point3<f64>) -> f64 {
        match self {
            Formulation::Planar | Formulation::ThreeD => 1.0,
            Formulation::Axisymmetric => 2.0 * PI * x.x,
        }
    }
}

/// Builds an [`EddyProblem`]: formulation, order, frequency, materials, coils, Dirichlet
/// conditions; [`EddyProblemBuilder::build`] validates everything against the mesh.
#[derive(Debug, Clone)]
pub struct EddyProblemBuilder {
    formulation: Formulation,
    order: Order,
    frequency: Option<f64>,
    materials: BTreeMap<u32, Material>,
    coils: Vec<Coil>,
    dirichlet: Vec<(u32, c64)>,
    regularisation: f64,
}

impl EddyProblemBuilder {
    /// A builder for `formulation`, P1 elements, no frequency set yet.
    pub fn new(formulation: Formulation) -> EddyProblemBuilder {
        EddyProblemBuilder {
            formulation,
            order: Order::P1,
            frequency: None,
            materials: BTreeMap::new(),
            coils: Vec::new(),
            dirichlet: Vec::new(),
            regularisation: crate::three_d::DEFAULT_REGULARISATION,
        }
    }
    /// The gauge regularisation `ε` of the 3D formulation (dimensionless, ≥ 0, default
    /// [`crate::three_d::DEFAULT_REGULARISATION`]): the term `ε (ν₀/ℓ²) ∫ A·v` in
    /// non-conducting cells, `ℓ` the diagonal of the mesh's bounding box. Ignored in 2D.
    pub fn regularisation(mut self, eps: f64) -> Self {
        self.regularisation = eps;
        self
    }
    /// Element order (P1 default, or P2).
    pub fn order(mut self, order: Order) -> Self {
        self.order = order;
        self
    }
    /// Frequency `f` in Hz (required, > 0; ω = 2πf).
    pub fn frequency(mut self, f: f64) -> Self {
        self.frequency = Some(f);
        self
    }
    /// The material of region `region` (every region of the mesh needs one, except coil
    /// sections, which default to air; a coil section's σ is ignored: stranded).
    pub fn material(mut self, region: u32, m: Material) -> Self {
        self.materials.insert(region, m);
        self
    }
    /// Adds a coil.
    pub fn coil(mut self, c: Coil) -> Self {
        self.coils.push(c);
        self
    }
    /// `A = value` (Wb/m, peak phasor) on the facets tagged `tag`; `0` for a far boundary
    /// (flux cannot cross it).
    pub fn dirichlet(mut self, tag: u32, value: c64) -> Self {
        self.dirichlet.push((tag, value));
        self
    }

    /// Validates against `mesh` and assembles the system.
    pub fn build(self, mesh: Arc<Mesh>) -> Result<EddyProblem> {
        let form = self.formulation;
        let f = self.frequency.ok_or(EmError::InvalidParameter {
            field: "frequency",
            value: f64::NAN,
            reason: "a time-harmonic solve needs a frequency; set one > 0 Hz",
        })?;
        positive("frequency", f)?;
        let omega = 2.0 * PI * f;
        let three_d = form == Formulation::ThreeD;
        if three_d && mesh.dim() != Dim::Three {
            return Err(EmError::Formulation {
                formulation: form.name(),
                reason: "the 3D formulation needs a tetrahedron mesh",
            });
        }
        if !three_d && mesh.dim() != Dim::Two {
            return Err(EmError::Formulation {
                formulation: form.name(),
                reason: "a 2D formulation needs a triangle mesh (use Formulation::ThreeD on tetrahedra)",
            });
        }
        for coil in &self.coils {
            match (three_d, coil.path.is_some()) {
                (true, false) => {
                    return Err(EmError::InvalidCoil {
                        coil: coil.name.clone(),
                        reason: "a 3D coil needs a winding path (Coil::with_path) for the direction of its current".into(),
                    });
                }
                (false, true) => {
                    return Err(EmError::InvalidCoil {
                        coil: coil.name.clone(),
                        reason: "a winding path is for the 3D formulation; 2D sections carry ±N I/S across their region".into(),
                    });
                }
                _ => {}
            }
        }
        let diam = {
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for p in mesh.nodes() {
                for k in 0..2 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            (hi[0] - lo[0]).max(hi[1] - lo[1])
        };
        let axis_tol = 1e-12 * diam;
        if form == Formulation::Axisymmetric
            && let Some((i, p)) = mesh
                .nodes()
                .iter()
                .enumerate()
                .find(|(_, p)| p.x < -axis_tol)
        {
            return Err(EmError::NegativeRadius { node: i, r: p.x });
        }
        let present: BTreeSet<u32> = mesh.regions().iter().copied().collect();
        for (&r, m) in &self.materials {
            if !present.contains(&r) {
                return Err(EmError::UnknownRegion { region: r });
            }
            let _ = m;
        }
        // coil sections: region → (coil, direction·N/S per ampere)
        let mut area: BTreeMap<u32, f64> = BTreeMap::new();
        for c in 0..mesh.n_cells() {
            *area.entry(mesh.regions()[c]).or_insert(0.0) += mesh.cell_measure(c);
        }
        let mut section_of: BTreeMap<u32, (usize, f64)> = BTreeMap::new();
        for (k, coil) in self.coils.iter().enumerate() {
            for &(r, dir) in &coil.sections {
                let Some(&s) = area.get(&r) else {
                    return Err(EmError::MissingCoilRegion {
                        coil: coil.name.clone(),
                        region: r,
                    });
                };
                // 3D: the winding's cross-section, not the region's volume
                let s = coil.path.map_or(s, |p| p.cross_section());
                if let Some((other, _)) = section_of.insert(r, (k, dir * coil.turns / s)) {
                    return Err(EmError::InvalidCoil {
                        coil: coil.name.clone(),
                        reason: format!(
                            "region {r} is also a section of coil `{}`",
                            self.coils[other].name
                        ),
                    });
                }
            }
        }
        for &r in &present {
            if !self.materials.contains_key(&r) && !section_of.contains_key(&r) {
                return Err(EmError::MissingMaterial { region: r });
            }
        }
        let region_material = |r: u32| self.materials.get(&r).copied().unwrap_or(Material::air());
        let nc = mesh.n_cells();
        let mut cell_nu = vec![0.0; nc];
        let mut cell_sigma = vec![0.0; nc];
        let mut cell_coil: Vec<Option<(usize, f64)>> = vec![None; nc];
        for c in 0..nc {
            let r = mesh.regions()[c];
            let m = region_material(r);
            cell_nu[c] = m.nu();
            cell_coil[c] = section_of.get(&r).copied();
            // stranded coils carry no eddy currents
            cell_sigma[c] = if cell_coil[c].is_some() {
                0.0
            } else {
                m.sigma()
            };
        }
        // skin-depth resolution of every conducting region
        let mut warnings = Vec::new();
        for &r in &present {
            let m = region_material(r);
            if section_of.contains_key(&r) || m.sigma() == 0.0 {
                continue;
            }
            let h = (0..nc)
                .filter(|&c| mesh.regions()[c] == r)
                .map(|c| mesh.cell_size(c))
                .fold(f64::INFINITY, f64::min);
            let delta = m.skin_depth(f);
            if h > delta {
                warnings.push(EmWarning::SkinDepthUnresolved {
                    region: r,
                    skin_depth: delta,
                    element_size: h,
                });
            }
        }
        if three_d {
            return crate::three_d::assemble(crate::three_d::Setup {
                frequency: f,
                regularisation: self.regularisation,
                coils: self.coils,
                dirichlet: self.dirichlet,
                mesh,
                cell_nu,
                cell_sigma,
                cell_coil,
                warnings,
            });
        }
        let space = Arc::new(FunctionSpace::new(mesh.clone(), self.order));
        // Dirichlet DOFs: the axis (axisymmetric) and the tagged boundaries
        let nd = space.n_dofs();
        let mut fixed = vec![false; nd];
        let mut values = vec![c64::new(0.0, 0.0); nd];
        if form == Formulation::Axisymmetric {
            for (d, p) in space.dof_points().iter().enumerate() {
                if p.x <= axis_tol {
                    fixed[d] = true;
                }
            }
        }
        for &(tag, v) in &self.dirichlet {
            if mesh.facets_with_tag(tag).next().is_none() {
                return Err(EmError::UnknownBoundary { tag });
            }
            if !(v.re.is_finite() && v.im.is_finite()) {
                return Err(EmError::InvalidParameter {
                    field: "dirichlet value",
                    value: f64::NAN,
                    reason: "must be finite",
                });
            }
            for d in space.boundary_dofs(tag) {
                fixed[d] = true;
                values[d] = v;
            }
        }
        if !fixed.iter().any(|&b| b) {
            return Err(EmError::NoDirichlet {
                reason: match form {
                    Formulation::Planar => {
                        "a planar potential is defined up to a constant: give A on a boundary (dirichlet)"
                    }
                    _ => "the mesh does not touch the axis r = 0: give A on a boundary (dirichlet)",
                },
            });
        }
        let p = self.order.degree();
        // exact for the polynomial planar integrands; the axisymmetric ones carry r and
        // 1/r, integrated by a rule two degrees higher
        let (deg_k, deg_m, deg_f) = match form {
            Formulation::Axisymmetric => (2 * p + 2, 2 * p + 2, p + 2),
            // planar (3D returned above)
            _ => (2 * (p - 1), 2 * p, p),
        };
        let k = assembly::assemble_matrix(&space, deg_k, |cv, a| {
            let n = cv.n;
            let nu = cell_nu[cv.cell];
            for q in 0..cv.weights.len() {
                let x = &cv.points[q];
                let w = nu * cv.weights[q] * form.weight(x);
                let ph = &cv.phi[q * n..(q + 1) * n];
                let g = &cv.grad[q * n..(q + 1) * n];
                for i in 0..n {
                    let gi = curl_terms(form, ph[i], g[i], x.x);
                    for j in 0..n {
                        let gj = curl_terms(form, ph[j], g[j], x.x);
                        a[i * n + j] += w * (gi[0] * gj[0] + gi[1] * gj[1]);
                    }
                }
            }
        })?;
        let m = assembly::assemble_matrix(&space, deg_m, |cv, a| {
            let s = cell_sigma[cv.cell];
            if s == 0.0 {
                return;
            }
            let n = cv.n;
            for q in 0..cv.weights.len() {
                let w = omega * s * cv.weights[q] * form.weight(&cv.points[q]);
                let ph = &cv.phi[q * n..(q + 1) * n];
                for i in 0..n {
                    for j in 0..n {
                        a[i * n + j] += w * ph[i] * ph[j];
                    }
                }
            }
        })?;
        let mut rhs = Vec::with_capacity(self.coils.len());
        for kc in 0..self.coils.len() {
            let b = assembly::assemble_vector(&space, deg_f, |cv, b| {
                if let Some((owner, j)) = cell_coil[cv.cell]
                    && owner == kc
                {
                    let n = cv.n;
                    for q in 0..cv.weights.len() {
                        let w = j * cv.weights[q] * form.weight(&cv.points[q]);
                        for i in 0..n {
                            b[i] += w * cv.phi[q * n + i];
                        }
                    }
                }
            })?;
            rhs.push(b);
        }
        Ok(EddyProblem {
            formulation: form,
            frequency: f,
            space,
            coils: self.coils,
            cell_sigma,
            cell_coil,
            fixed,
            values,
            k,
            m,
            rhs,
            warnings,
            edge: None,
            source_divergence: Vec::new(),
            node_fixed: Vec::new(),
            regularisation: 0.0,
        })
    }
}

/// `(∂_x φ, ∂_y φ)` (planar) or `(∂_r φ + φ/r, ∂_z φ)` (axisymmetric): the components of
/// `∇×(φ ẑ)` or `∇×(φ φ̂)` up to rotation, whose dot products form the stiffness.
pub(crate) fn curl_terms(form: Formulation, phi: f64, g: [f64; 3], r: f64) -> [f64; 2] {
    match form {
        Formulation::Axisymmetric => [g[0] + phi / r, g[1]],
        // planar (the 3D curl is the edge element's own)
        _ => [g[0], g[1]],
    }
}

/// A validated, assembled eddy-current problem. [`EddyProblem::solve`] factorises and
/// solves it.
#[derive(Debug, Clone)]
pub struct EddyProblem {
    pub(crate) formulation: Formulation,
    pub(crate) frequency: f64,
    pub(crate) space: Arc<FunctionSpace>,
    pub(crate) coils: Vec<Coil>,
    pub(crate) cell_sigma: Vec<f64>,
    pub(crate) cell_coil: Vec<Option<(usize, f64)>>,
    pub(crate) fixed: Vec<bool>,
    pub(crate) values: Vec<c64>,
    pub(crate) k: CscMatrix,
    /// ω·M_σ.
    pub(crate) m: CscMatrix,
    /// One load vector per coil at unit current, `∫ J_s v w`.
    pub(crate) rhs: Vec<Vec<f64>>,
    pub(crate) warnings: Vec<EmWarning>,
    /// The Nédélec space of the potential (3D), `None` in 2D.
    pub(crate) edge: Option<Arc<EdgeSpace>>,
    /// Per coil, the relative divergence of the 3D source before and after projection.
    pub(crate) source_divergence: Vec<(f64, f64)>,
    /// The nodes on the Dirichlet faces (3D; empty in 2D): left out of the iterative
    /// solver's auxiliary spaces.
    pub(crate) node_fixed: Vec<bool>,
    /// The gauge regularisation `ε` (3D; 0 in 2D).
    pub(crate) regularisation: f64,
}

impl EddyProblem {
    /// The formulation.
    pub fn formulation(&self) -> Formulation {
        self.formulation
    }
    /// Frequency, Hz.
    pub fn frequency(&self) -> f64 {
        self.frequency
    }
    /// Angular frequency ω = 2πf, rad/s.
    pub fn omega(&self) -> f64 {
        2.0 * PI * self.frequency
    }
    /// The Lagrange space of the potential (2D), or the P1 space of the tetrahedron mesh
    /// (3D, where the potential lives on [`EddyProblem::edge_space`]).
    pub fn space(&self) -> &Arc<FunctionSpace> {
        &self.space
    }
    /// The Nédélec space of the potential (3D only).
    pub fn edge_space(&self) -> Option<&Arc<EdgeSpace>> {
        self.edge.as_ref()
    }
    /// The coils, in the order given.
    pub fn coils(&self) -> &[Coil] {
        &self.coils
    }
    /// Per coil, the relative weak divergence `‖Gᵀb‖/‖|G|ᵀ|b|‖` of its 3D source before
    /// and after the projection ([`crate::three_d`]): the second is round-off; empty in
    /// 2D.
    pub fn source_divergence(&self) -> &[(f64, f64)] {
        &self.source_divergence
    }
    /// Warnings found while building (unresolved skin depth).
    pub fn warnings(&self) -> &[EmWarning] {
        &self.warnings
    }
    /// Number of unknowns (complex DOFs: nodes or edges).
    pub fn n_dofs(&self) -> usize {
        self.edge
            .as_ref()
            .map_or(self.space.n_dofs(), |e| e.n_dofs())
    }

    /// The estimated size of a direct solve's LU factor, bytes
    /// ([`crate::solver::estimated_factor_bytes`]): what [`EmSolver::Direct`] checks
    /// against its budget.
    pub fn estimated_factor_bytes(&self) -> Result<f64> {
        if self.edge.is_some() {
            crate::solver::estimated_factor_bytes(&self.k)
        } else {
            let s = ComplexCscMatrix::from_parts(&self.k, &self.m)?;
            Ok(ComplexSymmetricLdlt::analyse(&s)?.factor_bytes())
        }
    }

    /// Solves with [`EmSolver::Auto`]: see [`EddyProblem::solve_with`].
    pub fn solve(&self) -> Result<EddySolution> {
        self.solve_with(EmSolver::Auto)
    }

    /// Solves for the Dirichlet data at zero current and for each coil at unit current
    /// (homogeneous Dirichlet data), then combines them with the coil drives
    /// ([`crate::Drive`]). The direct solver factorises `K + jωM_σ` once for all
    /// right-hand sides; the iterative one builds its preconditioner once
    /// ([`crate::solver`]).
    ///
    /// Errors, besides those of the solvers: [`EmError::FactorTooLarge`] before a direct
    /// factorisation over its budget; [`EmError::InvalidParameter`] for the iterative
    /// solver in 2D, with a zero regularisation, or with `rtol`, `max_iter` or a budget
    /// out of range.
    pub fn solve_with(&self, solver: EmSolver) -> Result<EddySolution> {
        let solver = match solver {
            EmSolver::Auto if self.edge.is_some() => EmSolver::iterative(),
            EmSolver::Auto => EmSolver::direct(),
            s => s,
        };
        let nd = self.n_dofs();
        let zero = c64::new(0.0, 0.0);
        let loads: Vec<Vec<c64>> = self
            .rhs
            .iter()
            .map(|f| {
                (0..nd)
                    .map(|i| {
                        if self.fixed[i] {
                            zero
                        } else {
                            c64::new(f[i], 0.0)
                        }
                    })
                    .collect()
            })
            .collect();
        let mut s = ComplexCscMatrix::from_parts(&self.k, &self.m)?;
        let coupling = s.eliminate(&self.fixed);
        match solver {
            EmSolver::Direct { memory_budget } | EmSolver::Lu { memory_budget } => {
                if !(memory_budget.is_finite() && memory_budget > 0.0) {
                    return Err(EmError::InvalidParameter {
                        field: "memory_budget",
                        value: memory_budget,
                        reason: "must be finite and > 0 bytes",
                    });
                }
                let factor = if matches!(solver, EmSolver::Lu { .. }) {
                    DirectFactor::lu(&s, &self.k, memory_budget)?
                } else {
                    DirectFactor::new(&s, &self.k, self.edge.is_some(), memory_budget)?
                };
                let mut rhs = Vec::with_capacity(loads.len() + 1);
                let lifted = self.values.iter().any(|v| *v != zero);
                if lifted {
                    let mut cg = vec![zero; nd];
                    coupling.mul_vec(&self.values, &mut cg);
                    rhs.push(
                        (0..nd)
                            .map(|i| {
                                if self.fixed[i] {
                                    self.values[i]
                                } else {
                                    -cg[i]
                                }
                            })
                            .collect(),
                    );
                }
                rhs.extend(loads);
                let mut unit = factor.solve_all(&s, &self.k, memory_budget, &rhs)?;
                let background = lifted.then(|| unit.remove(0));
                EddySolution::new(self, background, unit)
            }
            EmSolver::Iterative {
                rtol,
                max_iter,
                cycle,
            } => {
                let Some(edge) = self.edge.as_ref() else {
                    return Err(EmError::InvalidParameter {
                        field: "solver",
                        value: f64::NAN,
                        reason: "the iterative solver is for the 3D formulation; 2D solves are direct",
                    });
                };
                if self.regularisation <= 0.0 {
                    return Err(EmError::InvalidParameter {
                        field: "regularisation",
                        value: self.regularisation,
                        reason: "the iterative 3D solver needs a gauge regularisation > 0 (its auxiliary gradient space is singular in the air otherwise); use EmSolver::direct()",
                    });
                }
                // the 3D Dirichlet data are zero (checked at build): no background
                let mut abs = self.k.lin_comb(1.0, 1.0, &self.m).ok_or(EmError::Fem(
                    fem_core::FemError::LengthMismatch {
                        what: "ω·M_σ (same pattern as K)",
                        expected: self.k.nnz(),
                        got: self.m.nnz(),
                    },
                ))?;
                abs.eliminate(&self.fixed);
                let hx = HiptmairXu::new(edge, &abs, &self.node_fixed, cycle)?;
                let mut unit = Vec::with_capacity(loads.len());
                let mut iterations = Vec::with_capacity(loads.len());
                for b in &loads {
                    let mut x = vec![zero; nd];
                    let info = cocg(&s, &hx, b, &mut x, rtol, max_iter)?;
                    iterations.push(info.iterations);
                    unit.push(checked(x)?);
                }
                let mut sol = EddySolution::new(self, None, unit)?;
                sol.set_iterations(iterations);
                Ok(sol)
            }
            EmSolver::Auto => unreachable!("Auto is resolved above"),
        }
    }
}

/// The direct factorisation of a solve: in 2D the `LDLᵀ` of the real-equivalent form
/// ([`ComplexSymmetricLdlt`]: the real part `K` is positive definite once the Dirichlet
/// nodes are eliminated), handing the system to the LU when that factorisation reports
/// its assumptions broken (a zero pivot, or a residual that will not come down: no
/// Dirichlet boundary, say); in 3D the LU (the curl–curl part is singular in the
/// conductors, where only `jωσM` holds the gradients).
enum DirectFactor {
    Ldlt(ComplexSymmetricLdlt),
    Lu(ComplexLu),
}

/// [`EmError::FactorTooLarge`] when `estimated > budget` (bytes).
fn within_budget(estimated: f64, unknowns: usize, budget: f64) -> Result<()> {
    if estimated > budget {
        return Err(EmError::FactorTooLarge {
            unknowns,
            estimated_bytes: estimated,
            budget_bytes: budget,
        });
    }
    Ok(())
}

/// Whether `e` is a factorisation's report that its method does not apply.
fn not_applicable(e: &EmError) -> bool {
    matches!(e, EmError::Fem(fem_core::FemError::Factorization { .. }))
}

impl DirectFactor {
    /// Estimates the factor's size against `budget` (bytes), then factorises `s`
    /// (`pattern` is its real part, for the LU's estimate).
    fn new(s: &ComplexCscMatrix, pattern: &CscMatrix, three_d: bool, budget: f64) -> Result<Self> {
        if !three_d {
            let analysis = ComplexSymmetricLdlt::analyse(s)?;
            within_budget(analysis.factor_bytes(), s.n(), budget)?;
            match analysis.factorise(s) {
                Ok(f) => return Ok(DirectFactor::Ldlt(f)),
                Err(e) => {
                    let e = EmError::from(e);
                    if !not_applicable(&e) {
                        return Err(e);
                    }
                }
            }
        }
        Self::lu(s, pattern, budget)
    }

    fn lu(s: &ComplexCscMatrix, pattern: &CscMatrix, budget: f64) -> Result<Self> {
        within_budget(
            crate::solver::estimated_factor_bytes(pattern)?,
            s.n(),
            budget,
        )?;
        Ok(DirectFactor::Lu(ComplexLu::new(s)?))
    }

    /// Solves every right-hand side of `rhs`, each checked finite; an `LDLᵀ` whose
    /// residual will not come down hands all of them to the LU of `s`.
    fn solve_all(
        &self,
        s: &ComplexCscMatrix,
        pattern: &CscMatrix,
        budget: f64,
        rhs: &[Vec<c64>],
    ) -> Result<Vec<Vec<c64>>> {
        let run = |f: &DirectFactor| -> Result<Vec<Vec<c64>>> {
            rhs.iter()
                .map(|b| {
                    checked(match f {
                        DirectFactor::Ldlt(f) => f.solve(b)?,
                        DirectFactor::Lu(f) => f.solve(b)?,
                    })
                })
                .collect()
        };
        match (self, run(self)) {
            (DirectFactor::Ldlt(_), Err(e)) if not_applicable(&e) => {
                run(&Self::lu(s, pattern, budget)?)
            }
            (_, r) => r,
        }
    }
}

fn checked(x: Vec<c64>) -> Result<Vec<c64>> {
    if let Some(i) = x
        .iter()
        .position(|v| !(v.re.is_finite() && v.im.is_finite()))
    {
        return Err(EmError::NonFinite {
            what: "potential (solution)",
            index: i,
        });
    }
    Ok(x)
}

#[cfg(test)]
mod direct_tests {
    use super::*;

    /// A matrix outside the `LDLᵀ`'s assumption (zero diagonal, pairs of unit
    /// couplings: a zero pivot in every symmetric ordering) goes to the LU, which solves
    /// it.
    #[test]
    fn a_zero_pivot_hands_the_system_to_the_lu() {
        // the pattern of two P1 triangles on the unit square: nodes 0–1 and 2–3 coupled
        let mesh =
            Arc::new(fem_core::generate::rectangle([0.0; 2], [1.0; 2], [1, 1], None).unwrap());
        let space = FunctionSpace::new(mesh, Order::P1);
        let mut re = assembly::pattern(&space);
        let im = re.zeros_like();
        for (i, j) in [(0, 1), (1, 0), (2, 3), (3, 2)] {
            let k = re.position(i, j).unwrap();
            re.values_mut()[k] = 1.0;
        }
        let s = ComplexCscMatrix::from_parts(&re, &im).unwrap();
        let f = DirectFactor::new(&s, &re, false, 1e9).unwrap();
        assert!(matches!(f, DirectFactor::Lu(_)));
        let b: Vec<c64> = (1..=4).map(|v| c64::new(v as f64, 0.0)).collect();
        let x = f.solve_all(&s, &re, 1e9, &[b]).unwrap();
        // the swap of 0–1 and of 2–3 is its own inverse
        for (xi, want) in x[0].iter().zip([2.0, 1.0, 4.0, 3.0]) {
            assert!((xi - c64::new(want, 0.0)).norm() < 1e-15, "{xi}");
        }
    }
}
