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
    let mut warnings = s.warnings;
    let mut rhs = Vec::with_capacity(s.coils.len());
    let mut divergence = Vec::with_capacity(s.coils.len());
    for (kc, coil) in s.coils.iter().enumerate() {
        let path = coil.path.ok_or_else(|| EmError::InvalidCoil {
            coil: coil.name.clone(),
            reason: "a 3D coil needs a winding path".into(),
        })?;
        let b0 = if coil.is_unmeshed() {
            winding_load(&edge, cell_sigma, coil, &path, &mut warnings)?
        } else {
            // degree 2: exact for a constant direction (bars) against the linear w; the
            // azimuthal t of a circle is smooth within a cell
            edge_load(&edge, 2, |r, x| {
                match region_coil.get(&r).copied().flatten() {
                    Some((owner, j)) if owner == kc => path.direction(x) * j,
                    _ => nalgebra::Vector3::zeros(),
                }
            })?
        };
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
        warnings,
        edge: Some(edge),
        source_divergence: divergence,
        node_fixed,
        regularisation: eps,
    })
}

/// The levels of Bey's 8-way refinement (Bey 1995, *Computing* 55:355) that integrate
/// an unmeshed winding ([`Coil::unmeshed`]) on a cell it meets. A sub-tetrahedron is
/// kept whole when the winding's signed distance at its centroid
/// ([`crate::CoilPath::signed_distance`]) shows it wholly inside (4-point degree-2
/// rule) or wholly outside (skipped), and is refined otherwise, down to
/// `WINDING_MAX_LEVEL` levels. There the rule is weighted by the share of the leaf where
/// the linear interpolant of the signed distance is negative, which is exact for a
/// plane wall and second order in the leaf's size for the rims and curved walls: the
/// moment and volume of a winding on 12.5 mm cells are held to 10⁻³ by the unit test
/// `an_unmeshed_winding_has_the_moment_and_volume_of_its_path`. The captured volume is
/// checked
/// ([`crate::EmWarning::WindingOutsideMesh`]).
pub const WINDING_MAX_LEVEL: u32 = 5;

/// The degree-2 rule on a tetrahedron: barycentric `(a, b, b, b)` and permutations,
/// equal weights (Keast 1986).
const TET4_A: f64 = 0.585_410_196_624_968_5;
const TET4_B: f64 = 0.138_196_601_125_010_5;

type Ref = [f64; 3];

fn mid(a: &Ref, b: &Ref) -> Ref {
    [
        (a[0] + b[0]) / 2.0,
        (a[1] + b[1]) / 2.0,
        (a[2] + b[2]) / 2.0,
    ]
}

/// Bey's eight children of the tetrahedron `t` (equal volumes).
fn children(t: &[Ref; 4]) -> [[Ref; 4]; 8] {
    let [x0, x1, x2, x3] = *t;
    let (m01, m02, m03) = (mid(&x0, &x1), mid(&x0, &x2), mid(&x0, &x3));
    let (m12, m13, m23) = (mid(&x1, &x2), mid(&x1, &x3), mid(&x2, &x3));
    [
        [x0, m01, m02, m03],
        [m01, x1, m12, m13],
        [m02, m12, x2, m23],
        [m03, m13, m23, x3],
        [m01, m02, m03, m13],
        [m01, m02, m12, m13],
        [m02, m03, m13, m23],
        [m02, m12, m13, m23],
    ]
}

/// Adds the winding's contribution on the reference sub-tetrahedron `t` (of reference
/// volume `vol`, `level` refinements deep) of the cell mapped by `geo`: its volume to
/// `acc.0`, `∫ J⁰·w_i` (local orientation, per unit `N I/S`) to `acc.1`.
fn winding_on(
    t: &[Ref; 4],
    vol: f64,
    level: u32,
    geo: &fem_core::space::CellGeometry,
    path: &crate::CoilPath,
    el: &fem_core::Nedelec1,
    acc: &mut (f64, [f64; 6]),
) {
    use fem_core::VectorElement;
    let c = [
        (t[0][0] + t[1][0] + t[2][0] + t[3][0]) / 4.0,
        (t[0][1] + t[1][1] + t[2][1] + t[3][1]) / 4.0,
        (t[0][2] + t[1][2] + t[2][2] + t[3][2]) / 4.0,
    ];
    let xc = geo.map(&c);
    let reach = t
        .iter()
        .map(|v| (geo.map(v) - xc).norm())
        .fold(0.0, f64::max);
    let d = path.signed_distance(&xc);
    if d > reach {
        return;
    }
    let all = d < -reach;
    if !all && level < WINDING_MAX_LEVEL {
        for child in children(t) {
            winding_on(&child, vol / 8.0, level + 1, geo, path, el, acc);
        }
        return;
    }
    // the share of the leaf inside: 1, or where the linear interpolant of the signed
    // distance is negative (exact for a plane wall)
    let share = if all {
        1.0
    } else {
        let f = t.map(|v| path.signed_distance(&geo.map(&v)));
        negative_share(f)
    };
    if share == 0.0 {
        return;
    }
    let wq = share * vol / 4.0 * geo.det;
    let mut w = [nalgebra::Vector3::zeros(); 6];
    for k in 0..4 {
        let mut p = [0.0; 3];
        for (v, x) in t.iter().enumerate() {
            let l = if v == k { TET4_A } else { TET4_B };
            for d in 0..3 {
                p[d] += l * x[d];
            }
        }
        let x = geo.map(&p);
        acc.0 += wq;
        el.values(&p, &mut w);
        let j = path.direction(&x) * wq;
        for i in 0..6 {
            acc.1[i] += j.dot(&(geo.inv_transpose * w[i]));
        }
    }
}

/// The share of a tetrahedron where the linear function of vertex values `f` is
/// negative: the third divided difference of the truncated power `max(−x, 0)³`
/// (the volume of a simplex's slice is a B-spline; de Boor 1976), written per case so
/// that it stays accurate when vertex values coincide: one negative vertex `i` cuts off
/// the corner `Π_j f_i/(f_i − f_j)`, three the complement of the positive one's corner,
/// and two (`a`, `b` against `c`, `d`) give `−(h(f_b) − h(f_a))/(f_b − f_a)` with
/// `h(x) = −x³/((f_c − x)(f_d − x))`, or `−h′` when `f_a ≈ f_b`.
fn negative_share(f: [f64; 4]) -> f64 {
    let corner = |i: usize, f: &[f64; 4]| -> f64 {
        (0..4)
            .filter(|&j| j != i)
            .map(|j| f[i] / (f[i] - f[j]))
            .product()
    };
    let neg: Vec<usize> = (0..4).filter(|&i| f[i] < 0.0).collect();
    match neg.len() {
        0 => 0.0,
        4 => 1.0,
        1 => corner(neg[0], &f),
        3 => {
            let i = (0..4).find(|i| !neg.contains(i)).unwrap_or(0);
            // the positive corner of −f, as a share of the positive part
            let g = f.map(|v| -v);
            if g[i] < 0.0 { 1.0 - corner(i, &g) } else { 1.0 }
        }
        _ => {
            let (a, b) = (f[neg[0]], f[neg[1]]);
            let pos: Vec<f64> = (0..4).filter(|i| !neg.contains(i)).map(|i| f[i]).collect();
            let (c, d) = (pos[0], pos[1]);
            let h = |x: f64| -x * x * x / ((c - x) * (d - x));
            let scale = a.abs().max(b.abs()).max(c).max(d);
            let share = if (b - a).abs() > 1e-5 * scale {
                -(h(b) - h(a)) / (b - a)
            } else {
                let x = 0.5 * (a + b);
                let den = (c - x) * (d - x);
                let dh = (-3.0 * x * x * den - x * x * x * ((c - x) + (d - x))) / (den * den);
                -dh
            };
            share.clamp(0.0, 1.0)
        }
    }
}

/// The unit-current load `∫ J⁰·w_e` of an unmeshed winding, by the adaptive rule of
/// [`WINDING_MAX_LEVEL`] levels on the cells whose bounding box meets the
/// winding's. Refuses a winding that reaches a conducting cell, or that no cell holds;
/// warns when the mesh holds less than 99 % of its volume (a winding cut by the mesh's
/// boundary).
fn winding_load(
    edge: &EdgeSpace,
    cell_sigma: &[f64],
    coil: &Coil,
    path: &crate::CoilPath,
    warnings: &mut Vec<EmWarning>,
) -> Result<Vec<f64>> {
    use rayon::prelude::*;
    let mesh = edge.mesh();
    let j = coil.turns / path.cross_section();
    let (lo, hi) = path.bounding_box();
    let el = edge.element();
    let meets = |c: usize| {
        let v = mesh.cell(c);
        (0..3).all(|k| {
            let (a, b) = v
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &i| {
                    let x = mesh.nodes()[i][k];
                    (a.min(x), b.max(x))
                });
            b >= lo[k] && a <= hi[k]
        })
    };
    let reference = [[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    // per cell met: (volume of the winding inside, local load); summed in cell order
    let local: Vec<(usize, (f64, [f64; 6]))> = (0..mesh.n_cells())
        .into_par_iter()
        .filter(|&c| meets(c))
        .map(|c| {
            let geo = edge.geometry(c);
            let mut acc = (0.0, [0.0; 6]);
            winding_on(&reference, 1.0 / 6.0, 0, &geo, path, el, &mut acc);
            (c, acc)
        })
        .filter(|(_, acc)| acc.0 > 0.0)
        .collect();
    if let Some(&(c, _)) = local.iter().find(|(c, _)| cell_sigma[*c] > 0.0) {
        return Err(EmError::InvalidCoil {
            coil: coil.name.clone(),
            reason: format!(
                "the unmeshed winding reaches cell {c} of region {}, which conducts (σ = {} S/m); a winding must lie in non-conducting cells",
                mesh.regions()[c],
                cell_sigma[c]
            ),
        });
    }
    if local.is_empty() {
        return Err(EmError::InvalidCoil {
            coil: coil.name.clone(),
            reason: "the unmeshed winding lies outside the mesh".into(),
        });
    }
    let inside: f64 = local.iter().map(|(_, acc)| acc.0).sum();
    let fraction = inside / path.volume();
    if fraction < 0.99 {
        warnings.push(EmWarning::WindingOutsideMesh {
            coil: coil.name.clone(),
            fraction,
        });
    }
    let mut slot = vec![u32::MAX; mesh.n_cells()];
    for (k, (c, _)) in local.iter().enumerate() {
        slot[*c] = k as u32;
    }
    Ok(fem_core::edge_space::edge_vector(edge, 1, |cv, b| {
        if let Some((_, acc)) = local.get(slot[cv.cell] as usize) {
            for i in 0..cv.n {
                b[i] += j * acc.1[i];
            }
        }
    })?)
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

#[cfg(test)]
mod tests {
    use super::negative_share;

    /// The divided difference `Σ_i max(−f_i, 0)³ / Π_{j≠i} (f_j − f_i)` (distinct values):
    /// the share of a tetrahedron where the linear function is negative, the reference.
    fn divided_difference(f: [f64; 4]) -> f64 {
        (0..4)
            .map(|i| {
                let den: f64 = (0..4).filter(|&j| j != i).map(|j| f[j] - f[i]).product();
                (-f[i]).max(0.0).powi(3) / den
            })
            .sum()
    }

    #[test]
    fn the_negative_share_of_a_tetrahedron_matches_the_divided_difference() {
        // planes through the midpoints of the edges: a corner of 1/8, half, 7/8
        assert!((negative_share([-1.0, 1.0, 1.0, 1.0]) - 0.125).abs() < 1e-15);
        assert!((negative_share([-1.0, -1.0, 1.0, 1.0]) - 0.5).abs() < 1e-12);
        assert!((negative_share([-1.0, -1.0, -1.0, 1.0]) - 0.875).abs() < 1e-15);
        assert_eq!(negative_share([1.0, 2.0, 0.5, 0.0]), 0.0);
        assert_eq!(negative_share([-1.0, -2.0, -0.5, -3.0]), 1.0);
        for f in [
            [-1.0, -2.0, 1.0, 3.0],
            [-0.3, 0.7, 2.0, 1.1],
            [-0.3, -0.9, -2.0, 1.1],
            [0.4, -1.7, 0.2, -0.6],
        ] {
            let (s, r) = (negative_share(f), divided_difference(f));
            assert!((s - r).abs() < 1e-13, "{f:?}: {s} vs {r}");
            // the negative and positive shares fill the tetrahedron
            assert!((s + negative_share(f.map(|v| -v)) - 1.0).abs() < 1e-13);
        }
        // two negative values that nearly coincide: continuous with the exact 1/2
        let s = negative_share([-1.0, -1.0 - 1e-9, 1.0, 1.0]);
        assert!((s - 0.5).abs() < 1e-8, "{s}");
    }
}
