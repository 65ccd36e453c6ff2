//! The 3D eddy-current formulation: the modified vector potential `A*` on lowest-order
//! Nédélec tetrahedra.
//!
//! With phasors `e^{jωt}` (peak), `B = ∇×A`, and the electric scalar potential absorbed
//! into the potential (`E = −jωA*`: the "A*" or "modified vector potential"
//! formulation; Emson & Simkin 1983, IEEE Trans. Magn. 19:2450; Bíró & Preis 1989,
//! IEEE Trans. Magn. 25:3145), the field solves
//!
//! ```text
//! ∇×(ν ∇×A) + jωσ A = J_s          in Ω,        n × A = 0 on the Dirichlet faces,
//! ```
//!
//! and the Galerkin form on the Nédélec space `V_h` (one DOF per edge, `fem_core::EdgeSpace`)
//! is: find `A_h ∈ V_h`, `n × A_h = 0` on `Γ_D`, with for all `v ∈ V_h`, `n × v = 0` there,
//!
//! ```text
//! ∫ ν ∇×A·∇×v + ε (ν₀/ℓ²) ∫_{Ω_0} A·v + jω ∫ σ A·v = ∫ J_s·v.
//! ```
//!
//! Taking `v = ∇ψ` shows that the equation itself imposes `∇·(σA) = 0` in conductors (the
//! current stays inside them, as in an isolated conductor); the conductors are not
//! connected to any external circuit, the 3D analogue of the 2D case's "connected at
//! infinity". In the non-conducting region `Ω_0` (air, stranded coils; σ = 0) the curl–curl
//! operator has the gradients in its kernel: the *gauge* is the small regularisation
//! `ε (ν₀/ℓ²) ∫_{Ω_0} A·v` (`ν₀ = 1/μ₀`, `ℓ` the bounding-box diagonal, `ε` dimensionless,
//! default [`DEFAULT_REGULARISATION`]). It fixes the gradient part of `A` in `Ω_0` and
//! changes `B = ∇×A` only by `O(ε)`, *provided the source is discretely divergence-free*:
//! `(J_s, ∇ψ) = 0` for every P1 function ψ vanishing on `Γ_D`. Otherwise the system is
//! inconsistent as ε → 0 and its gradient part grows like 1/ε.
//!
//! **Source.** Each stranded coil carries `J⁰ = ±(N I/S) t(x)` with the direction `t`
//! of its [`crate::CoilPath`]; on the mesh this field is divergence-free only up to the
//! cells that approximate the winding. The load vector is therefore projected onto the
//! discretely divergence-free edge fields (an `L²` projection, removing a discrete
//! gradient): with `b⁰_e = ∫ J⁰·w_e`, the incidence matrix `G` (edges × nodes; `∇ψ_n =
//! Σ_e G_en w_e`), the edge mass `M` and the P1 Laplacian `L = GᵀMG`,
//!
//! ```text
//! L φ = Gᵀ b⁰   (φ = 0 on Γ_D),        b = b⁰ − M G φ,   so   Gᵀ b = 0 on the free nodes,
//! ```
//!
//! i.e. `b` is the load of `J⁰ − ∇φ_h`, the divergence-free part of `J⁰` (a Helmholtz
//! projection). For a `J⁰` already divergence-free (straight bars) `φ = 0` and nothing
//! changes. [`crate::EddyProblem::source_divergence`] reports, before and after, the weak
//! divergence `‖Gᵀb‖` relative to the size of the terms that cancel in it, `‖|G|ᵀ|b|‖`.
//!
//! The coil's flux linkage per ampere is `λ = b·a` (as in 2D), its impedance
//! `Z = jωλ + R`, and `½ Re Z |I|² = ½ ∫ σ ω² |A|²` holds exactly for the discrete
//! solution (take `conj(a)` against the system; the regularisation term is real).

use crate::coil::Coil;
use crate::error::{EmError, EmWarning, Result};
use crate::material::MU0;
use crate::problem::{EddyProblem, Formulation};
use fem_core::edge_space::{add_curl_curl, add_edge_mass, edge_load};
use fem_core::{EdgeSpace, FunctionSpace, LinearSolver, Mesh, Order, SolverOptions, assembly, c64};
use std::sync::Arc;

/// The default gauge regularisation `ε` (dimensionless; see the module docs). Varying it
/// by 10² changes `B` by far less than the discretisation error (tested).
pub const DEFAULT_REGULARISATION: f64 = 1e-6;

/// What the common validation of [`crate::EddyProblemBuilder::build`] hands to the 3D
/// assembly.
pub(crate) struct Setup {
    pub frequency: f64,
    pub regularisation: f64,
    pub coils: Vec<Coil>,
    pub dirichlet: Vec<(u32, c64)>,
    pub mesh: Arc<Mesh>,
    pub cell_nu: Vec<f64>,
    pub cell_sigma: Vec<f64>,
    pub cell_coil: Vec<Option<(usize, f64)>>,
    pub warnings: Vec<EmWarning>,
}

/// Assembles the 3D problem (see the module docs).
pub(crate) fn assemble(s: Setup) -> Result<EddyProblem> {
    let eps = s.regularisation;
    if !(eps.is_finite() && eps >= 0.0) {
        return Err(EmError::InvalidParameter {
            field: "regularisation",
            value: eps,
            reason: "must be finite and >= 0",
        });
    }
    let mesh = s.mesh;
    let omega = 2.0 * std::f64::consts::PI * s.frequency;
    let edge = Arc::new(EdgeSpace::new(mesh.clone()));
    let nodal = Arc::new(FunctionSpace::new(mesh.clone(), Order::P1));
    let ne = edge.n_dofs();
    // n × A = 0 on the tagged faces: their edges; their nodes for the source projection
    let mut fixed = vec![false; ne];
    let mut node_fixed = vec![false; mesh.n_nodes()];
    for &(tag, v) in &s.dirichlet {
        if mesh.facets_with_tag(tag).next().is_none() {
            return Err(EmError::UnknownBoundary { tag });
        }
        if v != c64::new(0.0, 0.0) {
            return Err(EmError::InvalidParameter {
                field: "dirichlet value",
                value: v.norm(),
                reason: "the 3D formulation takes n × A = 0 on its Dirichlet faces (give 0)",
            });
        }
        for d in edge.boundary_dofs(tag) {
            fixed[d] = true;
        }
        for f in mesh.facets_with_tag(tag) {
            for &n in mesh.facet(f) {
                node_fixed[n] = true;
            }
        }
    }
    if !fixed.iter().any(|&b| b) {
        return Err(EmError::NoDirichlet {
            reason: "the 3D potential needs n × A = 0 on a far boundary (dirichlet with 0)",
        });
    }
    // the gauge term's scale ν₀/ℓ²
    let diag = {
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for p in mesh.nodes() {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt()
    };
    let reg = eps / (MU0 * diag * diag);
    let (cell_nu, cell_sigma) = (&s.cell_nu, &s.cell_sigma);
    let mut k = assembly::pattern(edge.as_ref());
    let mut m = k.zeros_like();
    // ν and σ are set per region (the kernels see the region tag)
    let region_nu = region_table(&mesh, cell_nu);
    let region_sigma = region_table(&mesh, cell_sigma);
    add_curl_curl(&edge, &mut k, 1.0, |r, _| {
        region_nu.get(&r).copied().unwrap_or(0.0)
    })?;
    if reg > 0.0 {
        add_edge_mass(&edge, &mut k, reg, |r, _| {
            if region_sigma.get(&r).copied().unwrap_or(0.0) == 0.0 {
                1.0
            } else {
                0.0
            }
        })?;
    }
    add_edge_mass(&edge, &mut m, omega, |r, _| {
        region_sigma.get(&r).copied().unwrap_or(0.0)
    })?;
    // the source of each coil at unit current, then its divergence-free projection
    let mut mass = k.zeros_like();
    add_edge_mass(&edge, &mut mass, 1.0, |_, _| 1.0)?;
    let lap = {
        let mut l = assembly::stiffness(&nodal, |_, _| 1.0)?;
        l.eliminate(&node_fixed);
        LinearSolver::new(&l, SolverOptions::default())?
    };
    let region_coil = region_table(&mesh, &s.cell_coil);
    let mut rhs = Vec::with_capacity(s.coils.len());
    let mut divergence = Vec::with_capacity(s.coils.len());
    for (kc, coil) in s.coils.iter().enumerate() {
        let path = coil.path.ok_or_else(|| EmError::InvalidCoil {
            coil: coil.name.clone(),
            reason: "a 3D coil needs a winding path".into(),
        })?;
        // degree 2: exact for a constant direction (bars) against the linear w; the
        // azimuthal t of a circle is smooth within a cell
        let b0 = edge_load(&edge, 2, |r, x| {
            match region_coil.get(&r).copied().flatten() {
                Some((owner, j)) if owner == kc => path.direction(x) * j,
                _ => nalgebra::Vector3::zeros(),
            }
        })?;
        let div0 = edge.gradient_transpose(&b0)?;
        let rhs_phi: Vec<f64> = div0
            .iter()
            .zip(&node_fixed)
            .map(|(d, &f)| if f { 0.0 } else { *d })
            .collect();
        let phi = lap.solve(&rhs_phi)?;
        let gphi = edge.gradient(&phi)?;
        let mut mg = vec![0.0; ne];
        mass.mul_vec(&gphi, &mut mg);
        let b: Vec<f64> = b0.iter().zip(&mg).map(|(x, y)| x - y).collect();
        divergence.push((
            relative_divergence(&edge, &b0, &node_fixed)?,
            relative_divergence(&edge, &b, &node_fixed)?,
        ));
        rhs.push(b);
    }
    Ok(EddyProblem {
        formulation: Formulation::ThreeD,
        frequency: s.frequency,
        space: nodal,
        coils: s.coils,
        cell_sigma: s.cell_sigma,
        cell_coil: s.cell_coil,
        fixed,
        values: vec![c64::new(0.0, 0.0); ne],
        k,
        m,
        rhs,
        warnings: s.warnings,
        edge: Some(edge),
        source_divergence: divergence,
        node_fixed,
        regularisation: eps,
    })
}

/// `‖Gᵀb‖ / ‖|G|ᵀ|b|‖` over the free nodes: the weak divergence of the field of load `b`
/// relative to the size of the terms that cancel in it (0 for a divergence-free field up
/// to round-off, 1 when nothing cancels).
fn relative_divergence(edge: &EdgeSpace, b: &[f64], fixed: &[bool]) -> Result<f64> {
    let div = edge.gradient_transpose(b)?;
    let mut scale = vec![0.0; fixed.len()];
    for (i, bi) in b.iter().enumerate() {
        let (p, q) = edge.edges().nodes(i);
        scale[p] += bi.abs();
        scale[q] += bi.abs();
    }
    let norm = |v: &[f64]| -> f64 {
        v.iter()
            .zip(fixed)
            .filter(|(_, f)| !**f)
            .map(|(x, _)| x * x)
            .sum::<f64>()
            .sqrt()
    };
    let s = norm(&scale);
    Ok(if s > 0.0 { norm(&div) / s } else { 0.0 })
}

/// The per-region value of a per-cell table that is constant within each region.
fn region_table<T: Copy>(mesh: &Mesh, cell: &[T]) -> std::collections::BTreeMap<u32, T> {
    let mut out = std::collections::BTreeMap::new();
    for (c, &r) in mesh.regions().iter().enumerate() {
        out.entry(r).or_insert(cell[c]);
    }
    out
}
