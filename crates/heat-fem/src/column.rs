//! A layered 1D column: the cheap end of the speed–accuracy range (PaveCool-like).
//!
//! `ρc ∂T/∂t = ∂/∂z (k ∂T/∂z) + q(z, t)` for depth `0 ≤ z ≤ D` (the surface at `z = 0`),
//! continuous P1 elements per layer, the same [`Material`] and [`Boundary`] values and
//! the same [`Scheme`]s as the multi-dimensional solver, a tridiagonal system solved by
//! the Thomas algorithm, Picard iteration for radiation and temperature-dependent k
//! (evaluated at each element's mean temperature). PaveCool (Chadbourn et al. 1998,
//! MN/RC 1998-18) solves the same equation by implicit finite volumes; this column
//! differs in discretisation only.
//!
//! A temperature-dependent capacity ([`crate::Capacity`]) takes the enthalpy form of
//! [`crate::problem`]: per element, `E = M_e H(T)` with the unit-capacity element mass
//! (lumped `h/2` or consistent `h/3, h/6`), modified Picard iteration with
//! `(M_C)_ij = (M_e)_ij √(ρc(T_i) ρc(T_j))`, so that the heat content
//! [`Column::stored_heat`] changes by exactly the heat put in, to the tolerance.
//!
//! With consistent mass, backward Euler is monotone (an M-matrix, no undershoot)
//! exactly when `Δt ≥ h²/(6α)` (off-diagonal `ρch/(6Δt) − k/h ≤ 0`); lumped mass is
//! monotone for every `Δt`.

use crate::boundary::{Boundary, KELVIN, STEFAN_BOLTZMANN, radiation_coefficient};
use crate::error::{HeatError, Result, positive};
use crate::material::Material;
use crate::problem::MassKind;
use crate::transient::Scheme;
use fem_core::ScalarField;
use nalgebra::Point3;
use std::sync::Arc;

/// One layer of the column, from the top down.
#[derive(Debug, Clone, PartialEq)]
pub struct Layer {
    /// Thickness, m.
    pub thickness: f64,
    /// Material.
    pub material: Material,
    /// Number of elements.
    pub elements: usize,
}

/// A layered column with a top and a bottom condition (`None`: insulated). The tags of
/// the [`Boundary`] values are ignored.
#[derive(Clone)]
pub struct Column {
    z: Vec<f64>,
    mats: Vec<Material>,
    /// Layer index of every element.
    layer_of: Vec<usize>,
    top: Option<Boundary>,
    bottom: Option<Boundary>,
    mass: MassKind,
    source: Option<Arc<dyn ScalarField>>,
    scheme: Scheme,
    t: Vec<f64>,
    t_prev: Option<(Vec<f64>, f64)>,
    time: f64,
    steps: usize,
}

impl std::fmt::Debug for Column {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Column")
            .field("nodes", &self.z.len())
            .field("time", &self.time)
            .field("scheme", &self.scheme)
            .finish()
    }
}

fn surface_terms(b: &Option<Boundary>, t: f64) -> (f64, f64, bool) {
    // (coefficient on T, constant load, is Dirichlet) of the flux into the body
    match b {
        None => (0.0, 0.0, false),
        Some(Boundary::Flux { flux, .. }) => (0.0, *flux, false),
        Some(Boundary::Surface {
            h,
            air,
            emissivity,
            sky,
            ..
        }) => {
            let hr = if *emissivity > 0.0 {
                radiation_coefficient(*emissivity, t, *sky)
            } else {
                0.0
            };
            (h + hr, h * air + hr * sky, false)
        }
        Some(Boundary::Dirichlet { temperature, .. }) => (0.0, *temperature, true),
    }
}

impl Column {
    /// A column of `layers` at the uniform initial temperature `initial` °C.
    pub fn new(
        layers: &[Layer],
        top: Option<Boundary>,
        bottom: Option<Boundary>,
        mass: MassKind,
        scheme: Scheme,
        initial: f64,
    ) -> Result<Column> {
        crate::error::finite("initial temperature", initial)?;
        if layers.is_empty() {
            return Err(HeatError::InvalidParameter {
                field: "layers",
                value: 0.0,
                reason: "a column needs at least one layer",
            });
        }
        let mut z = vec![0.0];
        let mut mats = Vec::new();
        let mut layer_of = Vec::new();
        for (li, l) in layers.iter().enumerate() {
            positive("layer.thickness", l.thickness)?;
            l.material.validate()?;
            if l.elements == 0 {
                return Err(HeatError::InvalidParameter {
                    field: "layer.elements",
                    value: 0.0,
                    reason: "must be >= 1",
                });
            }
            let z0 = *z.last().unwrap_or(&0.0);
            for i in 1..=l.elements {
                z.push(z0 + l.thickness * i as f64 / l.elements as f64);
                mats.push(l.material.clone());
                layer_of.push(li);
            }
        }
        for b in [&top, &bottom].into_iter().flatten() {
            b.validate()?;
        }
        let n = z.len();
        let mut c = Column {
            z,
            mats,
            layer_of,
            top,
            bottom,
            mass,
            source: None,
            scheme,
            t: vec![initial; n],
            t_prev: None,
            time: 0.0,
            steps: 0,
        };
        c.apply_dirichlet();
        Ok(c)
    }

    /// The same column with node temperatures `t` (°C, one per node of
    /// [`Column::depths`]) as its state; Dirichlet nodes keep their values.
    pub fn with_initial(mut self, t: &[f64]) -> Result<Column> {
        if t.len() != self.t.len() {
            return Err(HeatError::InvalidParameter {
                field: "column initial temperatures (length)",
                value: t.len() as f64,
                reason: "must have one value per node",
            });
        }
        for &v in t {
            crate::error::finite("column initial temperature", v)?;
        }
        self.t = t.to_vec();
        self.t_prev = None;
        self.apply_dirichlet();
        Ok(self)
    }

    /// The same column with a uniform temperature per layer (°C, one per layer, top
    /// first). A node on an interface takes the heat-capacity-weighted mean of its two
    /// elements, `Σ_e (ρc h)_e T_e / Σ_e (ρc h)_e`, so that the lumped heat content equals
    /// that of the stepped state exactly (a plain mean errs by `O(h)` when the elements
    /// on both sides differ in size or ρc). With a temperature-dependent capacity the
    /// interface node takes the temperature whose lumped enthalpy is that of the stepped
    /// state, `Σ_e h_e H_e(T) = Σ_e h_e H_e(T_e)`.
    pub fn with_layer_temperatures(self, temps: &[f64]) -> Result<Column> {
        let nlayers = self.layer_of.last().map_or(0, |l| l + 1);
        if temps.len() != nlayers {
            return Err(HeatError::InvalidParameter {
                field: "layer temperatures (length)",
                value: temps.len() as f64,
                reason: "must have one value per layer",
            });
        }
        for &v in temps {
            crate::error::finite("layer temperature", v)?;
        }
        let n = self.z.len();
        if self.capacity_varies() {
            return self.with_layer_enthalpies(temps);
        }
        let (mut num, mut den) = (vec![0.0; n], vec![0.0; n]);
        for e in 0..n - 1 {
            let w = self.mats[e].constant_rho_c() * (self.z[e + 1] - self.z[e]);
            let t = temps[self.layer_of[e]];
            for node in [e, e + 1] {
                num[node] += w * t;
                den[node] += w;
            }
        }
        let t: Vec<f64> = num.iter().zip(&den).map(|(a, b)| a / b).collect();
        self.with_initial(&t)
    }

    /// [`Column::with_layer_temperatures`] for a temperature-dependent capacity: a node
    /// on an interface takes the temperature `T` of `Σ_e h_e H_e(T) = Σ_e h_e H_e(T_e)`
    /// (bisection; `H` increases strictly), the lumped heat content of the stepped state.
    fn with_layer_enthalpies(self, temps: &[f64]) -> Result<Column> {
        let n = self.z.len();
        let mut t = vec![0.0; n];
        for (node, v) in t.iter_mut().enumerate() {
            let els: Vec<usize> = [node.wrapping_sub(1), node]
                .into_iter()
                .filter(|&e| e < n - 1)
                .collect();
            let heat = |x: &dyn Fn(usize) -> f64| -> f64 {
                els.iter()
                    .map(|&e| (self.z[e + 1] - self.z[e]) * self.mats[e].enthalpy(x(e)))
                    .sum()
            };
            let target = heat(&|e| temps[self.layer_of[e]]);
            let (mut lo, mut hi) = els
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |a, &e| {
                    let te = temps[self.layer_of[e]];
                    (a.0.min(te), a.1.max(te))
                });
            for _ in 0..200 {
                if hi - lo <= 1e-12 * (1.0 + hi.abs()) {
                    break;
                }
                let mid = 0.5 * (lo + hi);
                if heat(&|_| mid) < target {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            *v = 0.5 * (lo + hi);
        }
        self.with_initial(&t)
    }

    /// The same column with a volumetric source `q`, W/m³, sampled at `(0, 0, −z)`.
    pub fn with_source(mut self, source: Arc<dyn ScalarField>) -> Column {
        self.source = Some(source);
        self
    }

    fn apply_dirichlet(&mut self) {
        let n = self.t.len();
        if let Some(Boundary::Dirichlet { temperature, .. }) = self.top {
            self.t[0] = temperature;
        }
        if let Some(Boundary::Dirichlet { temperature, .. }) = self.bottom {
            self.t[n - 1] = temperature;
        }
    }

    /// Node depths, m (0 at the surface).
    pub fn depths(&self) -> &[f64] {
        &self.z
    }
    /// Node temperatures, °C.
    pub fn temperature(&self) -> &[f64] {
        &self.t
    }
    /// Time, s.
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Temperature at depth `z` (linear between nodes), °C.
    pub fn temperature_at(&self, depth: f64) -> f64 {
        let k = self
            .z
            .partition_point(|&v| v <= depth)
            .clamp(1, self.z.len() - 1);
        let (a, b) = (self.z[k - 1], self.z[k]);
        let w = ((depth - a) / (b - a)).clamp(0.0, 1.0);
        (1.0 - w) * self.t[k - 1] + w * self.t[k]
    }
    /// Mean temperature of the layer between depths `a` and `b` (trapezoid on the
    /// nodes, exact for the P1 field when `a`, `b` are nodes), °C.
    pub fn mean_between(&self, a: f64, b: f64) -> f64 {
        let m = 64;
        let h = (b - a) / m as f64;
        let s: f64 = (0..=m)
            .map(|i| {
                let w = if i == 0 || i == m { 0.5 } else { 1.0 };
                w * self.temperature_at(a + i as f64 * h)
            })
            .sum();
        s * h / (b - a)
    }

    /// Tridiagonal `(lower, diag, upper)` of `M` and of `K(T)`, and the source load.
    fn matrices(&self, t: &[f64], time: f64) -> ([Vec<f64>; 3], [Vec<f64>; 3], Vec<f64>) {
        let n = self.z.len();
        let mut m = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        let mut k = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        let mut f = vec![0.0; n];
        for e in 0..n - 1 {
            let h = self.z[e + 1] - self.z[e];
            let mat = &self.mats[e];
            let rc = mat.constant_rho_c();
            let ke = mat.conductivity.at(0.5 * (t[e] + t[e + 1])) / h;
            match self.mass {
                MassKind::Consistent => {
                    m[1][e] += rc * h / 3.0;
                    m[1][e + 1] += rc * h / 3.0;
                    m[2][e] += rc * h / 6.0;
                    m[0][e + 1] += rc * h / 6.0;
                }
                MassKind::Lumped | MassKind::Auto => {
                    m[1][e] += rc * h / 2.0;
                    m[1][e + 1] += rc * h / 2.0;
                }
            }
            k[1][e] += ke;
            k[1][e + 1] += ke;
            k[2][e] -= ke;
            k[0][e + 1] -= ke;
            if let Some(s) = &self.source {
                // 2-point Gauss on the element
                for g in [-1.0 / 3f64.sqrt(), 1.0 / 3f64.sqrt()] {
                    let xi = 0.5 * (1.0 + g);
                    let zq = self.z[e] + xi * h;
                    let q = s.value(&Point3::new(0.0, 0.0, -zq), time) * h / 2.0;
                    f[e] += q * (1.0 - xi);
                    f[e + 1] += q * xi;
                }
            }
        }
        (m, k, f)
    }

    /// `A(T)T − b(T)` rows (conduction + surface terms − loads).
    fn residual_part(&self, t: &[f64], time: f64) -> Vec<f64> {
        let n = t.len();
        let (_, k, f) = self.matrices(t, time);
        let mut r: Vec<f64> = (0..n)
            .map(|i| {
                let mut s = k[1][i] * t[i];
                if i > 0 {
                    s += k[0][i] * t[i - 1];
                }
                if i + 1 < n {
                    s += k[2][i] * t[i + 1];
                }
                s - f[i]
            })
            .collect();
        let (ct, gt, _) = surface_terms(&self.top, t[0]);
        r[0] += ct * t[0] - gt;
        let (cb, gb, _) = surface_terms(&self.bottom, t[n - 1]);
        r[n - 1] += cb * t[n - 1] - gb;
        r
    }

    /// Advances by `dt` s (Picard iteration to 1e-6 K, at most 50 iterations).
    pub fn step(&mut self, dt: f64) -> Result<()> {
        positive("dt", dt)?;
        let n = self.t.len();
        let t1 = self.time + dt;
        let (cm, theta, hist): (f64, f64, Vec<f64>) = match self.scheme {
            Scheme::BackwardEuler => (1.0, 1.0, self.t.clone()),
            Scheme::CrankNicolson { damped_steps } if self.steps < damped_steps => {
                (1.0, 1.0, self.t.clone())
            }
            Scheme::CrankNicolson { .. } => (1.0, 0.5, self.t.clone()),
            Scheme::Bdf2 => match &self.t_prev {
                None => (1.0, 1.0, self.t.clone()),
                Some((tp, dtp)) => {
                    let w = dt / dtp;
                    let (a0, a1, a2) = ((1.0 + 2.0 * w) / (1.0 + w), 1.0 + w, w * w / (1.0 + w));
                    (
                        a0,
                        1.0,
                        self.t
                            .iter()
                            .zip(tp)
                            .map(|(x, y)| a1 * x - a2 * y)
                            .collect(),
                    )
                }
            },
        };
        let variable = self.capacity_varies();
        let (m, _, _) = self.matrices(&self.t, self.time);
        let mut base: Vec<f64> = if variable {
            // the history in enthalpy: E(T⁰), or a₁E(T⁰) − a₂E(T⁻¹) for BDF2
            let mut e = self.enthalpy_terms(&self.t).0;
            if let (Scheme::Bdf2, Some((tp, dtp))) = (self.scheme, &self.t_prev) {
                let w = dt / dtp;
                let (a1, a2) = (1.0 + w, w * w / (1.0 + w));
                let ep = self.enthalpy_terms(tp).0;
                e.iter_mut()
                    .zip(&ep)
                    .for_each(|(x, y)| *x = a1 * *x - a2 * y);
            }
            e.iter_mut().for_each(|v| *v /= dt);
            e
        } else {
            (0..n)
                .map(|i| {
                    let mut s = m[1][i] * hist[i];
                    if i > 0 {
                        s += m[0][i] * hist[i - 1];
                    }
                    if i + 1 < n {
                        s += m[2][i] * hist[i + 1];
                    }
                    s / dt
                })
                .collect()
        };
        if theta < 1.0 {
            let e = self.residual_part(&self.t, self.time);
            for i in 0..n {
                base[i] -= (1.0 - theta) * e[i];
            }
        }
        let mut guess = self.t.clone();
        let mut change = f64::INFINITY;
        let mut it = 0;
        while it < 50 {
            it += 1;
            let (_, k, f) = self.matrices(&guess, t1);
            // the mass of this iterate: M, or M_C(T*) with r += c_m/Δt (M_C T* − E(T*))
            let mut shift = vec![0.0; n];
            let mc_now;
            let m = if variable {
                let (e, mc) = self.enthalpy_terms(&guess);
                for i in 0..n {
                    let mut s = mc[1][i] * guess[i];
                    if i > 0 {
                        s += mc[0][i] * guess[i - 1];
                    }
                    if i + 1 < n {
                        s += mc[2][i] * guess[i + 1];
                    }
                    shift[i] = cm / dt * (s - e[i]);
                }
                mc_now = mc;
                &mc_now
            } else {
                &m
            };
            let mut lo = vec![0.0; n];
            let mut di = vec![0.0; n];
            let mut up = vec![0.0; n];
            let mut r = vec![0.0; n];
            for i in 0..n {
                lo[i] = cm * m[0][i] / dt + theta * k[0][i];
                di[i] = cm * m[1][i] / dt + theta * k[1][i];
                up[i] = cm * m[2][i] / dt + theta * k[2][i];
                r[i] = base[i] + theta * f[i] + shift[i];
            }
            for (row, b) in [(0usize, &self.top), (n - 1, &self.bottom)] {
                let (c, g, dir) = surface_terms(b, guess[row]);
                if dir {
                    lo[row] = 0.0;
                    up[row] = 0.0;
                    di[row] = 1.0;
                    r[row] = g;
                } else {
                    di[row] += theta * c;
                    r[row] += theta * g;
                }
            }
            let new = thomas(&lo, &di, &up, &r);
            change = crate::transient::picard_change(&new, &guess).map_err(|dof| {
                HeatError::NonFinite {
                    step: self.steps + 1,
                    time: t1,
                    dof,
                    point: [0.0, 0.0, self.z[dof]],
                    cell: None,
                    region: None,
                }
            })?;
            guess = new;
            if change < 1e-6 {
                break;
            }
        }
        if change >= 1e-6 {
            return Err(HeatError::NotConverged {
                step: self.steps + 1,
                time: t1,
                change,
                iterations: it,
            });
        }
        let old = std::mem::replace(&mut self.t, guess);
        self.t_prev = Some((old, dt));
        self.time = t1;
        self.steps += 1;
        Ok(())
    }

    fn capacity_varies(&self) -> bool {
        self.mats.iter().any(Material::capacity_varies)
    }

    /// The heat content per node `E(T) = Σ_e M_e H_e(T)` (J/m²) and the tridiagonal
    /// `M_C(T)` of the enthalpy form.
    fn enthalpy_terms(&self, t: &[f64]) -> (Vec<f64>, [Vec<f64>; 3]) {
        let n = self.z.len();
        let mut e = vec![0.0; n];
        let mut mc = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        for el in 0..n - 1 {
            let h = self.z[el + 1] - self.z[el];
            let mat = &self.mats[el];
            let (ha, hb) = (mat.enthalpy(t[el]), mat.enthalpy(t[el + 1]));
            let (ca, cb) = (mat.rho_c_at(t[el]), mat.rho_c_at(t[el + 1]));
            match self.mass {
                MassKind::Consistent => {
                    e[el] += h / 3.0 * ha + h / 6.0 * hb;
                    e[el + 1] += h / 6.0 * ha + h / 3.0 * hb;
                    mc[1][el] += h / 3.0 * ca;
                    mc[1][el + 1] += h / 3.0 * cb;
                    let off = h / 6.0 * (ca * cb).sqrt();
                    mc[2][el] += off;
                    mc[0][el + 1] += off;
                }
                MassKind::Lumped | MassKind::Auto => {
                    e[el] += h / 2.0 * ha;
                    e[el + 1] += h / 2.0 * hb;
                    mc[1][el] += h / 2.0 * ca;
                    mc[1][el + 1] += h / 2.0 * cb;
                }
            }
        }
        (e, mc)
    }

    /// Heat stored per area relative to 0 °C, J/m²: `Σ (M T)_i = ∫ ρc T dz`, or with a
    /// temperature-dependent capacity the discrete `∫ H(T) dz = Σ_i E_i(T)`.
    pub fn stored_heat(&self) -> f64 {
        let n = self.z.len();
        if self.capacity_varies() {
            return self.enthalpy_terms(&self.t).0.iter().sum();
        }
        let (m, _, _) = self.matrices(&self.t, self.time);
        (0..n)
            .map(|i| {
                let mut s = m[1][i] * self.t[i];
                if i > 0 {
                    s += m[0][i] * self.t[i - 1];
                }
                if i + 1 < n {
                    s += m[2][i] * self.t[i + 1];
                }
                s
            })
            .sum()
    }

    /// Heat lost through the top surface per area at the current state, W/m².
    pub fn surface_loss(&self) -> f64 {
        match &self.top {
            Some(Boundary::Surface {
                h,
                air,
                emissivity,
                sky,
                ..
            }) => {
                let t = self.t[0];
                h * (t - air)
                    + emissivity
                        * STEFAN_BOLTZMANN
                        * ((t + KELVIN).powi(4) - (sky + KELVIN).powi(4))
            }
            Some(Boundary::Flux { flux, .. }) => -flux,
            _ => 0.0,
        }
    }
}

/// Solves a tridiagonal system (Thomas algorithm; the matrices here are diagonally
/// dominant, so no pivoting is needed).
fn thomas(lo: &[f64], di: &[f64], up: &[f64], r: &[f64]) -> Vec<f64> {
    let n = di.len();
    let mut c = vec![0.0; n];
    let mut d = vec![0.0; n];
    c[0] = up[0] / di[0];
    d[0] = r[0] / di[0];
    for i in 1..n {
        let den = di[i] - lo[i] * c[i - 1];
        c[i] = up[i] / den;
        d[i] = (r[i] - lo[i] * d[i - 1]) / den;
    }
    let mut x = vec![0.0; n];
    x[n - 1] = d[n - 1];
    for i in (0..n - 1).rev() {
        x[i] = d[i] - c[i] * x[i + 1];
    }
    x
}
