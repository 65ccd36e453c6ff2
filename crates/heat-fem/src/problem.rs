//! The heat-conduction problem and its finite-element operators.
//!
//! Strong form, on `Ω` with per-region ρ, c, k (Carslaw & Jaeger 1959, §1.6):
//!
//! ```text
//! ρc ∂T/∂t = ∇·(k(T) ∇T) + q(x, t)        in Ω
//! ```
//!
//! with the boundary conditions of [`crate::boundary`]. Weak form: find `T_h ∈ V_h`
//! (`T_h = T_D` on Dirichlet facets) such that for all `v ∈ V_h` vanishing there,
//!
//! ```text
//! ∫ ρc ∂T/∂t v + ∫ k ∇T·∇v + ∫_Γs (h + h_r) T v = ∫ q v + ∫_Γs (h T_air + h_r T_sky) v + ∫_Γq q_s v
//! ```
//!
//! i.e. `M T' + A(T) T = b(T, t)` with the mass `M_ij = ∫ρc φ_j φ_i`, the operator
//! `A = K(T) + R(T)` (conduction plus surface exchange) and the load `b`.
//! The lumped mass (the default for P1) is the HRZ diagonal (Hinton, Rock & Zienkiewicz 1976):
//! `m_i = M_ii · Σ_jk M_jk / Σ_j M_jj`, positive for P1 and P2.
//!
//! **Temperature-dependent capacity** ([`crate::Capacity`]): the mass term is written in
//! the enthalpy form `∂H(T)/∂t`, `H(T) = ∫₀ᵀ ρc ds`, the standard conservative form of
//! nonlinear heat capacity (Voller & Prakash 1987, *Int. J. Heat Mass Transfer* 30:1709;
//! the same mixed form as Celia, Bouloutas & Zarba 1990, *Water Resour. Res.* 26:1483).
//! `H` is interpolated per region, `H_h = Σ_j H_r(T_j) φ_j` on the cells of region `r`
//! (the group or product approximation), so the discrete heat content is
//! `E(T) = Σ_r M_r H_r(T)` with `M_r` the unit-capacity mass of region `r` (consistent,
//! or HRZ-lumped per region), and `Σ_i E_i(T) = ∫ H_h dV`. Each scheme replaces
//! `M T` by `E(T)`, e.g. backward Euler `(E(T¹) − E(T⁰))/Δt + A¹T¹ = b¹`; within the step
//! it is solved by the modified Picard iteration of Celia et al.:
//! `(c_m/Δt · M_C(T*) + θA(T*)) T = c_m/Δt · (M_C(T*) T* − E(T*)) + rhs`, with
//! `(M_C)_ij = Σ_r (M_r)_ij √(ρc_r(T*_i) ρc_r(T*_j))` (symmetric positive definite; the exact
//! Jacobian `∂E/∂T` for the lumped mass). At convergence the enthalpy equation holds
//! exactly whatever `M_C` is, so the heat content `∫ H_h dV` changes by exactly the heat
//! put in, to the iteration tolerance. A constant capacity (no table, or a table of equal
//! values) takes the linear `M T` path unchanged. The iteration is not damped: a sharp
//! capacity peak (latent-heat-like) crossed with steps far above the diffusive time may
//! cycle, and the step then returns [`HeatError::NotConverged`]; shorter steps converge.

use crate::boundary::{Boundary, radiation_coefficient};
use crate::error::{HeatError, Result, positive};
use crate::material::Material;
use fem_core::assembly::{self, add_facet_matrix, add_facet_vector};
use fem_core::{CscMatrix, FunctionSpace, LinearSolver, ScalarField, SolverOptions};
use std::collections::BTreeMap;
use std::sync::Arc;

/// Consistent or lumped heat-capacity matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum MassKind {
    /// Lumped for P1, consistent for P2 (the default): HRZ lumping of P2 tetrahedra
    /// loses accuracy (measured in the `heat-speed-accuracy` benchmark: no convergence
    /// in h at 2 minutes of cooling, against 0.03 K with the consistent mass).
    #[default]
    Auto,
    /// `M_ij = ∫ ρc φ_j φ_i`: more accurate, but undershoots (a discrete maximum principle
    /// violation) when `Δt` is below about `h²/(6α)` (backward Euler, 1D P1; research
    /// note §3, Fujii 1973).
    Consistent,
    /// HRZ diagonal lumping: no lower bound on `Δt`.
    Lumped,
}

/// Which terms of the surface conditions a surface matrix holds.
#[derive(Debug, Clone, Copy)]
enum SurfaceTerms {
    /// `h` only: constant, assembled once.
    Convection,
    /// `h_r(T)` only: assembled per Picard iteration.
    Radiation,
    /// Both (full reassembly, or a temperature-dependent conductivity).
    Both,
}

/// A transient heat-conduction problem on a function space.
#[derive(Clone)]
pub struct HeatProblem {
    pub(crate) space: Arc<FunctionSpace>,
    pub(crate) materials: BTreeMap<u32, Material>,
    pub(crate) boundaries: Vec<Boundary>,
    pub(crate) source: Option<Arc<dyn ScalarField>>,
    pub(crate) source_speed: f64,
    pub(crate) mass_kind: MassKind,
    pub(crate) solver: SolverOptions,
    pub(crate) picard_tol: f64,
    pub(crate) picard_max: usize,
    pub(crate) fixed: Vec<bool>,
    pub(crate) dirichlet: Vec<f64>,
    pub(crate) mass: CscMatrix,
    pub(crate) linear: bool,
    /// `K + R_conv` when linear.
    pub(crate) constant_operator: Option<CscMatrix>,
    /// `K + R_conv`, the part of the operator that does not depend on `T`, when every
    /// conductivity is constant (with radiation the operator is this plus `R_rad(T)`).
    pub(crate) fixed_operator: Option<CscMatrix>,
    /// Whether a nonlinear step reassembles the whole operator and factorises afresh at
    /// every Picard iteration ([`HeatProblem::with_full_reassembly`]).
    pub(crate) full_reassembly: bool,
    /// `∫ h T_air v + ∫ q_s v` (constant part of the boundary load).
    pub(crate) boundary_load: Vec<f64>,
    pub(crate) min_cell_size: f64,
    /// Whether some region's ρc depends on temperature (enthalpy form).
    pub(crate) capacity_varies: bool,
    /// Unit-capacity mass of each region (consistent or lumped), when `capacity_varies`.
    pub(crate) region_mass: Vec<(u32, CscMatrix)>,
    /// The sparsity pattern (zeros), shared by every operator assembled.
    pub(crate) pattern: CscMatrix,
}

impl std::fmt::Debug for HeatProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HeatProblem")
            .field("dofs", &self.space.n_dofs())
            .field("materials", &self.materials)
            .field("boundaries", &self.boundaries)
            .field("mass_kind", &self.mass_kind)
            .field("linear", &self.linear)
            .finish()
    }
}

impl HeatProblem {
    /// A problem on `space` with a material for every region tag of the mesh and the
    /// given boundary conditions (facets without a condition are insulated). Validated.
    pub fn new(
        space: Arc<FunctionSpace>,
        materials: BTreeMap<u32, Material>,
        boundaries: Vec<Boundary>,
    ) -> Result<HeatProblem> {
        for m in materials.values() {
            m.validate()?;
        }
        let mesh = space.mesh().clone();
        for &r in mesh.regions() {
            if !materials.contains_key(&r) {
                return Err(HeatError::MissingMaterial { region: r });
            }
        }
        for b in &boundaries {
            b.validate()?;
            if !mesh.facet_tags().contains(&b.tag()) {
                return Err(HeatError::UnknownBoundary { tag: b.tag() });
            }
        }
        let n = space.n_dofs();
        let mut fixed = vec![false; n];
        let mut dirichlet = vec![0.0; n];
        for b in &boundaries {
            if let Boundary::Dirichlet { tag, temperature } = b {
                for d in space.boundary_dofs(*tag) {
                    fixed[d] = true;
                    dirichlet[d] = *temperature;
                }
            }
        }
        let linear = materials.values().all(|m| !m.conductivity.is_nonlinear())
            && boundaries.iter().all(|b| !b.is_nonlinear());
        let capacity_varies = materials.values().any(Material::capacity_varies);
        let min_cell_size = (0..mesh.n_cells())
            .map(|c| mesh.cell_size(c))
            .fold(f64::INFINITY, f64::min);
        let mass0 = assembly::pattern(&space);
        let mut p = HeatProblem {
            space,
            materials,
            boundaries,
            source: None,
            source_speed: 0.0,
            mass_kind: MassKind::default(),
            solver: SolverOptions::default(),
            picard_tol: 1e-6,
            picard_max: 50,
            fixed,
            dirichlet,
            mass: mass0.clone(),
            pattern: mass0,
            linear,
            constant_operator: None,
            fixed_operator: None,
            full_reassembly: false,
            boundary_load: vec![],
            min_cell_size,
            capacity_varies,
            region_mass: vec![],
        };
        p.rebuild()?;
        Ok(p)
    }

    fn rebuild(&mut self) -> Result<()> {
        let mats = &self.materials;
        let mut consistent = self.pattern.zeros_like();
        assembly::add_mass(&self.space, &mut consistent, 1.0, |r, _| {
            mats[&r].constant_rho_c()
        })?;
        let kind = match (self.mass_kind, self.space.order()) {
            (MassKind::Auto, fem_core::Order::P1) => MassKind::Lumped,
            (MassKind::Auto, fem_core::Order::P2) => MassKind::Consistent,
            (k, _) => k,
        };
        self.mass = lumped_if(kind, consistent);
        self.region_mass.clear();
        if self.capacity_varies {
            // the tags present (one per cell in the mesh), each once, in order
            let regions: std::collections::BTreeSet<u32> =
                self.space.mesh().regions().iter().copied().collect();
            for r in regions {
                let mut m = self.pattern.zeros_like();
                assembly::add_mass(&self.space, &mut m, 1.0, |c, _| f64::from(u8::from(c == r)))?;
                self.region_mass.push((r, lumped_if(kind, m)));
            }
        }
        let n = self.space.n_dofs();
        let mut g = vec![0.0; n];
        for b in &self.boundaries {
            match *b {
                Boundary::Flux { tag, flux } => add_facet_vector(
                    &self.space,
                    tag,
                    2 * self.space.order().degree(),
                    &mut g,
                    |fv, out| {
                        for q in 0..fv.weights.len() {
                            for i in 0..fv.n {
                                out[i] += fv.weights[q] * flux * fv.phi[q * fv.n + i];
                            }
                        }
                    },
                )?,
                Boundary::Surface { tag, h, air, .. } => add_facet_vector(
                    &self.space,
                    tag,
                    2 * self.space.order().degree(),
                    &mut g,
                    |fv, out| {
                        for q in 0..fv.weights.len() {
                            for i in 0..fv.n {
                                out[i] += fv.weights[q] * h * air * fv.phi[q * fv.n + i];
                            }
                        }
                    },
                )?,
                Boundary::Dirichlet { .. } => {}
            }
        }
        self.boundary_load = g;
        let constant_k = self
            .materials
            .values()
            .all(|m| !m.conductivity.is_nonlinear());
        self.fixed_operator = if constant_k {
            let zeros = vec![0.0; n];
            let mut a = self.pattern.zeros_like();
            self.add_conduction_matrix(&zeros, &mut a)?;
            self.add_surface_matrix(&zeros, &mut a, SurfaceTerms::Convection)?;
            Some(a)
        } else {
            None
        };
        self.constant_operator = if self.linear {
            self.fixed_operator.clone()
        } else {
            None
        };
        Ok(())
    }

    /// The same problem with every Picard iteration of a nonlinear step reassembling the
    /// whole operator `A(T) = K(T) + R(T)` and factorising it afresh (`true`), instead of
    /// the default (`false`): with constant conductivities only the radiation matrix
    /// `R_rad(T)` is assembled per iteration, added to the fixed `K + R_conv` assembled
    /// once; with a constant capacity too, the step iterates by the chord iteration on a
    /// kept factor ([`crate::transient`] module docs), else each new factor reuses the
    /// symbolic analysis. Both reach the same fixed point within the Picard tolerance
    /// (`with_picard`); the switch exists to measure the saving (bench
    /// `heat-radiation-reassembly`) and as a fallback.
    pub fn with_full_reassembly(mut self, full: bool) -> HeatProblem {
        self.full_reassembly = full;
        self
    }

    /// The same problem with a volumetric heat source `q(x, t)`, W/m³, moving at
    /// `speed` m/s (0 for a fixed source; used to warn when a step moves the source by
    /// more than the smallest element).
    pub fn with_source(mut self, source: Arc<dyn ScalarField>, speed: f64) -> Result<HeatProblem> {
        if !(speed.is_finite() && speed >= 0.0) {
            return Err(HeatError::InvalidParameter {
                field: "source speed",
                value: speed,
                reason: "must be finite and >= 0",
            });
        }
        self.source = Some(source);
        self.source_speed = speed;
        Ok(self)
    }

    /// The same problem with a consistent or lumped heat-capacity matrix.
    pub fn with_mass(mut self, kind: MassKind) -> Result<HeatProblem> {
        self.mass_kind = kind;
        self.rebuild()?;
        Ok(self)
    }

    /// The same problem solved with `solver`.
    pub fn with_solver(mut self, solver: SolverOptions) -> HeatProblem {
        self.solver = solver;
        self
    }

    /// The same problem with the Picard tolerance `tol` (K, maximum change) and
    /// iteration limit of nonlinear steps.
    pub fn with_picard(mut self, tol: f64, max_iter: usize) -> Result<HeatProblem> {
        self.picard_tol = positive("picard tolerance", tol)?;
        self.picard_max = max_iter.max(1);
        Ok(self)
    }

    /// The function space.
    pub fn space(&self) -> &Arc<FunctionSpace> {
        &self.space
    }
    /// The heat-capacity matrix (consistent or lumped), J/K; with a temperature-dependent
    /// capacity, that of ρc at 0 °C (the solvers then use the enthalpy form instead).
    pub fn mass_matrix(&self) -> &CscMatrix {
        &self.mass
    }
    /// Whether the problem is linear (constant k and ρc, no radiation).
    pub fn is_linear(&self) -> bool {
        self.linear && !self.capacity_varies
    }

    /// The discrete heat content per DOF, `E(T) = Σ_r M_r H_r(T)` (J; see the module docs).
    pub(crate) fn enthalpy_vector(&self, t: &[f64]) -> Vec<f64> {
        let mut e = vec![0.0; t.len()];
        let mut me = vec![0.0; t.len()];
        for (r, m) in &self.region_mass {
            let mat = &self.materials[r];
            let h: Vec<f64> = t.iter().map(|&v| mat.enthalpy(v)).collect();
            m.mul_vec_sym(&h, &mut me);
            e.iter_mut().zip(&me).for_each(|(a, b)| *a += b);
        }
        e
    }

    /// `(M_C)_ij = Σ_r (M_r)_ij √(ρc_r(T_i) ρc_r(T_j))`, the iteration matrix of the
    /// enthalpy form.
    pub(crate) fn capacity_matrix(&self, t: &[f64]) -> CscMatrix {
        let mut out = self.pattern.zeros_like();
        for (r, m) in &self.region_mass {
            let mat = &self.materials[r];
            let sc: Vec<f64> = t.iter().map(|&v| mat.rho_c_at(v).sqrt()).collect();
            let (cp, ri, mv) = (m.col_ptr(), m.row_idx(), m.values());
            let ov = out.values_mut();
            for j in 0..t.len() {
                for k in cp[j]..cp[j + 1] {
                    ov[k] += mv[k] * sc[ri[k]] * sc[j];
                }
            }
        }
        out
    }
    /// Smallest element size (longest edge of the smallest cell), m.
    pub fn min_cell_size(&self) -> f64 {
        self.min_cell_size
    }

    /// `A(T) = K(T) + R(T)`: with constant conductivities the fixed `K + R_conv` plus
    /// the radiation matrix at `t` (unless [`HeatProblem::with_full_reassembly`]), else
    /// every part assembled at `t`.
    pub(crate) fn operator_matrix(&self, t: &[f64]) -> Result<CscMatrix> {
        if let (Some(fixed), false) = (&self.fixed_operator, self.full_reassembly) {
            let mut a = fixed.clone();
            self.add_surface_matrix(t, &mut a, SurfaceTerms::Radiation)?;
            return Ok(a);
        }
        let mut a = self.pattern.zeros_like();
        self.add_conduction_matrix(t, &mut a)?;
        self.add_surface_matrix(t, &mut a, SurfaceTerms::Both)?;
        Ok(a)
    }

    /// Adds the conduction matrix `K(T)_ij = ∫ k(T) ∇φ_i·∇φ_j` at `t` to `a` (exact
    /// quadrature for a constant `k`, two degrees more for a `k(T)`).
    fn add_conduction_matrix(&self, t: &[f64], a: &mut CscMatrix) -> Result<()> {
        let mats = &self.materials;
        let varies = mats.values().any(|m| m.conductivity.is_nonlinear());
        let deg = 2 * (self.space.order().degree() - 1) + if varies { 2 } else { 0 };
        assembly::add_cell_matrix(&self.space, deg, a, |cv, a| {
            let n = cv.n;
            let k = &mats[&cv.region].conductivity;
            for q in 0..cv.weights.len() {
                let kq = if k.is_nonlinear() {
                    k.at(cv.value_at(t, q))
                } else {
                    k.at(0.0)
                };
                let wk = cv.weights[q] * kq;
                let g = &cv.grad[q * n..(q + 1) * n];
                for i in 0..n {
                    for j in 0..n {
                        a[i * n + j] +=
                            wk * (g[i][0] * g[j][0] + g[i][1] * g[j][1] + g[i][2] * g[j][2]);
                    }
                }
            }
        })?;
        Ok(())
    }

    /// Adds the surface matrix `∫ (h + h_r(T)) φ_i φ_j dS` of the surface conditions to
    /// `a`, its convection part, its radiation part, or both (`terms`): `h` is exact at
    /// degree `2p`, `h_r(T) = εσ(T_K² + T_sky²)(T_K + T_sky)` (eq. of
    /// [`crate::boundary::radiation_coefficient`]) takes two degrees more.
    fn add_surface_matrix(&self, t: &[f64], a: &mut CscMatrix, terms: SurfaceTerms) -> Result<()> {
        let radiation = !matches!(terms, SurfaceTerms::Convection);
        let convection = !matches!(terms, SurfaceTerms::Radiation);
        let fdeg = 2 * self.space.order().degree() + if radiation { 2 } else { 0 };
        for b in &self.boundaries {
            if let Boundary::Surface {
                tag,
                h,
                emissivity,
                sky,
                ..
            } = *b
            {
                let h = if convection { h } else { 0.0 };
                let rad = radiation && emissivity > 0.0;
                if h == 0.0 && !rad {
                    continue;
                }
                add_facet_matrix(&self.space, tag, fdeg, a, |fv, out| {
                    for q in 0..fv.weights.len() {
                        let hr = if rad {
                            radiation_coefficient(emissivity, fv.value_at(t, q), sky)
                        } else {
                            0.0
                        };
                        let w = fv.weights[q] * (h + hr);
                        let p = &fv.phi[q * fv.n..(q + 1) * fv.n];
                        for i in 0..fv.n {
                            for j in 0..fv.n {
                                out[i * fv.n + j] += w * p[i] * p[j];
                            }
                        }
                    }
                })?;
            }
        }
        Ok(())
    }

    /// [`HeatError::NonFinite`] for DOF `dof` at `step` and `time`, naming its position
    /// and the first cell (mesh order) that holds it, with that cell's region.
    pub(crate) fn non_finite(&self, step: usize, time: f64, dof: usize) -> HeatError {
        let p = self
            .space
            .dof_points()
            .get(dof)
            .map_or([f64::NAN; 3], |p| [p.x, p.y, p.z]);
        let cell =
            (0..self.space.mesh().n_cells()).find(|&c| self.space.cell_dofs(c).contains(&dof));
        HeatError::NonFinite {
            step,
            time,
            dof,
            point: p,
            cell,
            region: cell.map(|c| self.space.mesh().regions()[c]),
        }
    }

    /// The boundary load `b_Γ(T)`: constant part plus `∫ h_r(T) T_sky v`.
    pub(crate) fn boundary_rhs(&self, t: &[f64]) -> Result<Vec<f64>> {
        let mut g = self.boundary_load.clone();
        let fdeg = 2 * self.space.order().degree() + 2;
        for b in &self.boundaries {
            if let Boundary::Surface {
                tag,
                emissivity,
                sky,
                ..
            } = *b
                && emissivity > 0.0
            {
                add_facet_vector(&self.space, tag, fdeg, &mut g, |fv, out| {
                    for q in 0..fv.weights.len() {
                        let hr = radiation_coefficient(emissivity, fv.value_at(t, q), sky);
                        for i in 0..fv.n {
                            out[i] += fv.weights[q] * hr * sky * fv.phi[q * fv.n + i];
                        }
                    }
                })?;
            }
        }
        Ok(g)
    }

    /// The source load `∫ q(x, t) v`, or zeros.
    /// The source's load vector `∫ q φ_i dV` at `time`; a NaN or infinite source value
    /// is refused naming the first cell it appears in ([`HeatError::NonFiniteSource`],
    /// step 0: the transient solver puts in its step).
    pub(crate) fn source_rhs(&self, time: f64) -> Result<Vec<f64>> {
        let Some(s) = &self.source else {
            return Ok(vec![0.0; self.space.n_dofs()]);
        };
        // fem-core refuses a non-finite element vector naming the cell; the source's
        // own value, region and the step are named here
        let refused = match assembly::load(&self.space, s.as_ref(), time) {
            Ok(f) if f.iter().all(|v| v.is_finite()) => return Ok(f),
            Ok(f) => {
                let dof = f.iter().position(|v| !v.is_finite()).unwrap_or(0);
                self.non_finite(0, time, dof)
            }
            Err(e @ fem_core::FemError::NonFinite { .. }) => HeatError::Fem(e),
            Err(e) => return Err(e.into()),
        };
        // Only on failure: find the first cell whose quadrature points see a
        // non-finite source (cells are visited in parallel, the smallest index wins).
        let first = std::sync::Mutex::new(None::<(usize, u32, f64)>);
        let deg = 2 * self.space.order().degree();
        assembly::assemble_vector(&self.space, deg, |cv, _| {
            for q in &cv.points[..cv.weights.len()] {
                let v = s.value(q, time);
                if !v.is_finite() {
                    let mut g = first.lock().unwrap_or_else(|e| e.into_inner());
                    if g.is_none_or(|(c, _, _)| cv.cell < c) {
                        *g = Some((cv.cell, cv.region, v));
                    }
                    break;
                }
            }
        })?;
        let found = first.into_inner().unwrap_or_else(|e| e.into_inner());
        Err(match found {
            Some((cell, region, value)) => HeatError::NonFiniteSource {
                step: 0,
                time,
                cell,
                region,
                value,
            },
            // finite values whose integral overflowed: what fem-core named
            None => refused,
        })
    }

    /// Solves `S x = r` with the Dirichlet values imposed by symmetric elimination; a
    /// right-hand side or solution that is not finite is refused as
    /// [`HeatError::NonFinite`] at `step` and `time`, naming the DOF (the eliminated
    /// system keeps every DOF's row, so the solver's index is the DOF).
    pub(crate) fn solve_with_dirichlet(
        &self,
        mut s: CscMatrix,
        mut r: Vec<f64>,
        step: usize,
        time: f64,
    ) -> Result<Vec<f64>> {
        let coupling = s.eliminate(&self.fixed);
        lift(&coupling, &self.fixed, &self.dirichlet, &mut r);
        let solver = LinearSolver::new(&s, self.solver)?;
        solver
            .solve(&r)
            .map_err(|e| self.solver_error(e, step, time))
    }

    /// A linear solver's error as the heat problem's: a non-finite right-hand side or
    /// solution names its DOF ([`HeatProblem::non_finite`]); anything else is passed on.
    pub(crate) fn solver_error(&self, e: fem_core::FemError, step: usize, time: f64) -> HeatError {
        match e {
            fem_core::FemError::NonFinite { index, .. } => self.non_finite(step, time, index),
            e => e.into(),
        }
    }

    /// Total power of the volumetric source at time `t`, `∫ q dV` (W; W/m in 2D).
    pub fn source_power(&self, time: f64) -> Result<f64> {
        Ok(self.source_rhs(time)?.iter().sum())
    }

    /// Heat flowing out through the non-Dirichlet boundaries for the field `t` (DOF
    /// values, °C): `∫ h(T − T_air) + εσ(T_K⁴ − T_sky⁴) dS − ∫ q_s dS`, W (W/m in 2D).
    pub fn boundary_loss(&self, t: &[f64]) -> f64 {
        let deg = 2 * self.space.order().degree() + 4;
        let mut total = 0.0;
        for b in &self.boundaries {
            match *b {
                Boundary::Surface {
                    tag,
                    h,
                    air,
                    emissivity,
                    sky,
                } => {
                    total += assembly::integrate_facets(&self.space, tag, deg, t, |_, u| {
                        let rad = emissivity
                            * crate::boundary::STEFAN_BOLTZMANN
                            * ((u + crate::boundary::KELVIN).powi(4)
                                - (sky + crate::boundary::KELVIN).powi(4));
                        h * (u - air) + rad
                    });
                }
                Boundary::Flux { tag, flux } => {
                    total -= assembly::integrate_facets(&self.space, tag, 0, t, |_, _| flux);
                }
                Boundary::Dirichlet { .. } => {}
            }
        }
        total
    }

    /// Heat stored relative to 0 °C, `Σ (M T)_i = ∫ ρc T dV` (J; J/m in 2D); with a
    /// temperature-dependent capacity, the discrete `∫ H(T) dV = Σ_i E_i(T)` of the
    /// enthalpy form.
    pub fn stored_heat(&self, t: &[f64]) -> f64 {
        if self.capacity_varies {
            return self.enthalpy_vector(t).iter().sum();
        }
        let mut mt = vec![0.0; t.len()];
        self.mass.mul_vec_sym(t, &mut mt);
        mt.iter().sum()
    }

    /// The steady state `A(T) T = b(T) + F(t)` (sources taken at time `time`), solved by
    /// Picard iteration from the uniform guess `guess` °C.
    pub fn solve_steady(&self, time: f64, guess: f64) -> Result<Vec<f64>> {
        let n = self.space.n_dofs();
        let mut t = vec![guess; n];
        for (i, v) in t.iter_mut().enumerate() {
            if self.fixed[i] {
                *v = self.dirichlet[i];
            }
        }
        let f = self.source_rhs(time)?;
        for it in 0..self.picard_max {
            let a = match &self.constant_operator {
                Some(a) => a.clone(),
                None => self.operator_matrix(&t)?,
            };
            let mut r = self.boundary_rhs(&t)?;
            r.iter_mut().zip(&f).for_each(|(x, y)| *x += y);
            let new = self.solve_with_dirichlet(a, r, 0, time)?;
            let change = new
                .iter()
                .zip(&t)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            t = new;
            if self.linear || change < self.picard_tol {
                return Ok(t);
            }
            if it + 1 == self.picard_max {
                return Err(HeatError::NotConverged {
                    step: 0,
                    time,
                    change,
                    iterations: it + 1,
                });
            }
        }
        Ok(t)
    }
}

/// `m` itself (consistent) or its HRZ diagonal (lumped).
fn lumped_if(kind: MassKind, consistent: CscMatrix) -> CscMatrix {
    match kind {
        MassKind::Consistent | MassKind::Auto => consistent,
        MassKind::Lumped => {
            let diag = consistent.diagonal();
            let total: f64 = consistent.values().iter().sum();
            let trace: f64 = diag.iter().sum();
            let mut m = consistent.zeros_like();
            for (i, d) in diag.iter().enumerate() {
                if let Some(k) = m.position(i, i) {
                    m.values_mut()[k] = d * total / trace;
                }
            }
            m
        }
    }
}

/// `r ← r − C g` on free rows, `r_D = g` on fixed rows.
pub(crate) fn lift(coupling: &CscMatrix, fixed: &[bool], g: &[f64], r: &mut [f64]) {
    let mut cg = vec![0.0; r.len()];
    let gd: Vec<f64> = g
        .iter()
        .zip(fixed)
        .map(|(v, f)| if *f { *v } else { 0.0 })
        .collect();
    coupling.mul_vec(&gd, &mut cg);
    for i in 0..r.len() {
        r[i] = if fixed[i] { g[i] } else { r[i] - cg[i] };
    }
}
