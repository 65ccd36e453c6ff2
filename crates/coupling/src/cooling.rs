//! The column heat model: the coil's heat and the lift's cooling through its surface,
//! tabulated against depth and the time since the coil passed.
//!
//! **Equation.** Lateral conduction is negligible at the coil's Péclet number
//! `v ℓ/α ≈ 10⁵` (module [`crate::induction`]), so every material point of the lift
//! sees a 1D column below it (heat-fem's [`Column`]):
//!
//! `ρc ∂T/∂t = ∂/∂d (k ∂T/∂d) + q(d, t)`,  `0 ≤ d ≤ D`,
//! `−k ∂T/∂d = h (T_air − T)` at the surface `d = 0`, insulated at the bottom `d = D`,
//!
//! with `h = h_c + h_r`: convection from the wind (Alford/Barber,
//! [`heat_fem::convection_alford`]) and radiation linearised once,
//! `h_r = εσ(T_K² + T_a²)(T_K + T_a)` at the mid-range surface temperature
//! `T0 + ΔT_∞(0)/2` with the sky at the air temperature (PaveCool's daytime sky;
//! research note `asphalt-ih.md`). Over the range `T0 … T0 + ΔT_∞(0)` of a case the
//! exact `h_r` differs from it by under 6 % (about 0.4 W/(m²·K) of `h ≈ 26`), which is
//! the price of the linearity the tables below need.
//!
//! **The coil's heat is the column's moving source**, not an initial rise added to
//! `T0`: the surface loses heat while the coil is still over it, and the source's
//! no-loss limit is the adiabatic rise itself, so the two models agree where cooling
//! has had no time to act. The source is the calibrated Joule heat of the eddy-current
//! solve as the coil passes, written through the adiabatic rise it produces,
//! `q(d, t) = ρc ∂ΔT(ξ(t), d)/∂t` with `ξ = −v a` (`a` the time since the coil's centre
//! passed) and integrated exactly over each column step
//! (`∫q dt = ρc [ΔT(ξ(a₁)) − ΔT(ξ(a₀))]`), so that with no losses the column's nodal
//! rise telescopes to the adiabatic table's value.
//!
//! **Superposition.** The model is linear, so a point's temperature is
//!
//! `T(d, t) = C(d, t_c) + Σ_passes G(d, a_j)`,
//!
//! `C`: the lift cooling from the uniform `T0` from `t_c = 0` (no coil); `G`: the rise
//! of one coil pass in a column starting at 0 with the air at 0; `a_j` the time since
//! the coil of heated pass `j` passed the point; `t_c` the lift's clock (the DEM time
//! plus the roller's return times, [`crate::scene::CoolingScene::return_time`]). Both
//! are tabulated once per case ([`DepthTimeTable`]): a sample is two bilinear lookups
//! for one heated pass, with no column solve at run time.
//!
//! **Sources.** `k` = 1.0 W/(m·K) (asphalt 0.8–1.2, lowered by air voids: the
//! asphalt wiki figures and Hassn et al. 2016 in the research notes), `ρc` of the
//! scene's induction section, `h_c` at PaveCool's 8 km/h default wind (19.0
//! W/(m²·K)), `ε` = 0.95 and the air at 10 °C (PaveCool defaults); the slab's base is
//! not modelled (insulated bottom: a lab mould on a rigid base).

use crate::error::{CouplingError, Result, positive, state, state_finite};
use crate::induction::RiseTable;
use fem_core::FnField;
use heat_fem::{Boundary, Column, Layer, MassKind, Material, Scheme};
use nalgebra::Point3;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Column substeps per table interval (BDF2): 4 keep the time-discretisation error of
/// the cooling below the interpolation error of the table (measured in the tests).
const SUBSTEPS: usize = 4;

/// Most nodes of a table's coarse (cooling) segment, so a long cooling time keeps the
/// table small (it is part of every checkpoint).
const MAX_COARSE: usize = 2000;

/// Depth below the surface over which the table's depths are four times finer, m:
/// the cooling's boundary layer `√(αt)` is under 1 mm for the first second and 4 mm
/// after 30 s.
const FINE_DEPTH: f64 = 4.0e-3;

/// The column's physical inputs (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CoolingParams {
    /// Thickness of the lift `D`, m.
    pub thickness: f64,
    /// Thermal conductivity `k`, W/(m·K).
    pub conductivity: f64,
    /// Volumetric heat capacity `ρc`, J/(m³·K).
    pub rho_c: f64,
    /// Surface heat-transfer coefficient `h = h_c + h_r`, W/(m²·K) (0: no loss).
    pub h: f64,
    /// Air temperature, °C.
    pub air: f64,
    /// Largest spacing of the table's depth nodes, m (the column has two elements per
    /// table interval).
    pub depth_step: f64,
}

impl CoolingParams {
    /// Checks every value; the error names the field.
    pub fn validate(&self) -> Result<()> {
        positive("cooling.thickness", self.thickness)?;
        positive("cooling.thermal_conductivity", self.conductivity)?;
        positive("cooling.rho_c", self.rho_c)?;
        crate::error::non_negative("cooling.h", self.h)?;
        crate::error::in_range(
            "cooling.air_temperature",
            self.air,
            -50.0,
            300.0,
            "must be in [-50, 300] °C",
        )?;
        positive("cooling.depth_step", self.depth_step)?;
        Ok(())
    }
}

/// A time-like axis: `n1` nodes `h1` apart from `a0`, then nodes `h2` apart up to
/// node `n − 1` (a fine segment where the coil heats, a coarse one where the lift
/// only cools).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// First node, s.
    pub a0: f64,
    /// Spacing of the fine segment, s.
    pub h1: f64,
    /// Nodes of the fine segment (≥ 1).
    pub n1: usize,
    /// Spacing of the coarse segment, s.
    pub h2: f64,
    /// Total nodes (≥ 2, ≥ `n1`).
    pub n: usize,
}

impl Axis {
    /// Checks an axis that was not made by the column model (read from a run state):
    /// a finite first node, spacings finite and > 0, `1 ≤ n1 ≤ n` and `n ≥ 2`, and a
    /// last node that is finite. The error names the field (`name` is the axis's).
    pub fn validate(&self, name: AxisNames) -> Result<()> {
        state_finite(name.a0, self.a0)?;
        let positive = |v: f64| v.is_finite() && v > 0.0;
        state(
            name.h1,
            self.h1,
            positive(self.h1),
            "must be finite and > 0",
        )?;
        state(
            name.h2,
            self.h2,
            positive(self.h2),
            "must be finite and > 0",
        )?;
        state(name.n, self.n as f64, self.n >= 2, "must be at least 2")?;
        state(
            name.n1,
            self.n1 as f64,
            self.n1 >= 1 && self.n1 <= self.n,
            "must be in [1, n]",
        )?;
        state_finite(name.n, self.end())
    }

    /// Node `i`, s.
    pub fn node(&self, i: usize) -> f64 {
        if i < self.n1 {
            self.a0 + i as f64 * self.h1
        } else {
            self.a0 + (self.n1 - 1) as f64 * self.h1 + (i + 1 - self.n1) as f64 * self.h2
        }
    }

    /// The last node, s.
    pub fn end(&self) -> f64 {
        self.node(self.n - 1)
    }

    /// The interval `i` (`0 ≤ i ≤ n − 2`) holding `a` and the fraction into it, in
    /// [0, 1] (clamped at both ends).
    fn locate(&self, a: f64) -> (usize, f64) {
        let a1 = self.a0 + (self.n1 - 1) as f64 * self.h1;
        let (base, u) = if a <= a1 || self.n1 == self.n {
            (0, ((a - self.a0) / self.h1).max(0.0))
        } else {
            (self.n1 - 1, (a - a1) / self.h2)
        };
        let i = (base + crate::lookup::floor_index(u)).min(self.n - 2);
        let f = (u - (i - base) as f64).clamp(0.0, 1.0);
        (i, f)
    }
}

/// The dotted names of an axis's fields in a run state, for [`Axis::validate`]'s
/// errors.
#[derive(Debug, Clone, Copy)]
pub struct AxisNames {
    /// Name of `a0`.
    pub a0: &'static str,
    /// Name of `h1`.
    pub h1: &'static str,
    /// Name of `n1`.
    pub n1: &'static str,
    /// Name of `h2`.
    pub h2: &'static str,
    /// Name of `n`.
    pub n: &'static str,
}

/// Field names of the four axes of a [`CoolingTable`].
macro_rules! axis_names {
    ($p:literal) => {
        AxisNames {
            a0: concat!($p, ".a0"),
            h1: concat!($p, ".h1"),
            n1: concat!($p, ".n1"),
            h2: concat!($p, ".h2"),
            n: concat!($p, ".n"),
        }
    };
}

/// A field tabulated against depth and a time-like argument, bilinear between
/// nodes: `values[i·nd + j]` at `(axis.node(i), depth.node(j))`, `nd = depth.n`;
/// `before` ahead of the axis, the last node's row after it, the deepest node below
/// the lift.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DepthTimeTable {
    /// The time-like nodes, s.
    pub axis: Axis,
    /// The depth nodes, m (first node at the surface; finer near it, where the
    /// cooling's boundary layer is thin).
    pub depth: Axis,
    /// Values, K or °C, row-major by time.
    pub values: Vec<f64>,
    /// The value before the first time node (every depth).
    pub before: f64,
}

impl DepthTimeTable {
    /// Checks a table read from a run state: both axes ([`Axis::validate`], with the
    /// names given), exactly `axis.n · depth.n` finite values, a finite `before`.
    pub fn validate(
        &self,
        axis: AxisNames,
        depth: AxisNames,
        values: &'static str,
        before: &'static str,
    ) -> Result<()> {
        self.axis.validate(axis)?;
        self.depth.validate(depth)?;
        state(
            values,
            self.values.len() as f64,
            self.axis.n.checked_mul(self.depth.n) == Some(self.values.len()),
            "must hold axis.n·depth.n values",
        )?;
        if let Some(&v) = self.values.iter().find(|v| !v.is_finite()) {
            state_finite(values, v)?;
        }
        state_finite(before, self.before)
    }

    /// The value at `depth` (m; above the surface: the surface's) and time `a` (s).
    pub fn at(&self, depth: f64, a: f64) -> f64 {
        if a < self.axis.a0 {
            return self.before;
        }
        let (i, fa) = self.axis.locate(a);
        let (j, fv) = self.depth.locate(depth);
        let nd = self.depth.n;
        let row = |i: usize| {
            let r = &self.values[i * nd + j..i * nd + j + 2];
            r[0] * (1.0 - fv) + r[1] * fv
        };
        row(i) * (1.0 - fa) + row(i + 1) * fa
    }

    /// The smallest and largest tabulated values.
    pub fn bounds(&self) -> (f64, f64) {
        self.values
            .iter()
            .fold((self.before, self.before), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            })
    }
}

/// The tables of the column model of one case (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CoolingTable {
    /// `C(d, t_c)`: the lift cooling from `T0` with no coil, °C, against the lift's
    /// clock `t_c` (s).
    pub base: DepthTimeTable,
    /// `G(d, a)`: the rise of one coil pass, K, against the time since the coil's
    /// centre passed `a` (s); `None` for a case without induction.
    pub deposit: Option<DepthTimeTable>,
}

/// A column of the lift with the surface condition of `p` (air at `air`), at `initial`,
/// with two elements per interval of the `depth` axis (so its nodes are the axis's).
fn lift_column(p: &CoolingParams, depth: &Axis, air: f64, initial: f64) -> Result<Column> {
    // Only ρc enters the column: density 1 and `c = ρc` carry it.
    let material = Material::new(p.conductivity, 1.0, p.rho_c)?;
    let mut layers = vec![Layer {
        thickness: (depth.n1 - 1) as f64 * depth.h1,
        material: material.clone(),
        elements: 2 * (depth.n1 - 1),
    }];
    if depth.n > depth.n1 {
        layers.push(Layer {
            thickness: (depth.n - depth.n1) as f64 * depth.h2,
            material,
            elements: 2 * (depth.n - depth.n1),
        });
    }
    // Consistent mass: its load `∫N_i q` reproduces a deposit that is linear over each
    // element exactly (the lumped mass would shift the surface node's share by a third
    // of the deposit's change over one element).
    Ok(Column::new(
        &layers,
        // h = 0: no surface loss (heat-fem refuses a surface condition that does nothing).
        (p.h > 0.0).then(|| Boundary::convection(0, p.h, air)),
        None,
        MassKind::Consistent,
        // Backward Euler: its deposit `T₁ − T₀ = ΔT(a₁) − ΔT(a₀)` telescopes to the
        // adiabatic rise with no lag (BDF2 lags a steep rise by Δt/2 times its rate).
        Scheme::BackwardEuler,
        initial,
    )?)
}

/// Steps `column` through the nodes of `axis` (column time 0 at node 0), sampling it
/// at the nodes of `depth` after each node.
fn tabulate(mut column: Column, axis: &Axis, depth: &Axis, before: f64) -> Result<DepthTimeTable> {
    let mut values = Vec::with_capacity(axis.n * depth.n);
    let sample = |c: &Column, values: &mut Vec<f64>| {
        values.extend((0..depth.n).map(|j| c.temperature_at(depth.node(j))));
    };
    sample(&column, &mut values);
    for i in 1..axis.n {
        let dt = (axis.node(i) - axis.node(i - 1)) / SUBSTEPS as f64;
        for _ in 0..SUBSTEPS {
            column.step(dt)?;
        }
        sample(&column, &mut values);
    }
    if let Some(k) = values.iter().position(|v| !v.is_finite()) {
        return Err(CouplingError::InvalidParameter {
            field: "cooling",
            value: values[k],
            reason: "the column's temperature is not finite",
        });
    }
    Ok(DepthTimeTable {
        axis: *axis,
        depth: *depth,
        values,
        before,
    })
}

impl CoolingTable {
    /// Solves the two columns of a case (module docs): the lift at `t0` °C cooling
    /// until the clock `clock_end` (s), and, with the coil's adiabatic rise `rise`
    /// (calibrated) moving at `speed` (m/s), one pass's rise up to the age `age_end`
    /// (s).
    pub fn build(
        p: &CoolingParams,
        t0: f64,
        rise: Option<&RiseTable>,
        speed: f64,
        clock_end: f64,
        age_end: f64,
    ) -> Result<CoolingTable> {
        p.validate()?;
        crate::error::in_range("cases.t0", t0, -50.0, 300.0, "must be in [-50, 300] °C")?;
        positive("cooling: coil speed", speed)?;
        crate::error::non_negative("cooling: clock end", clock_end)?;
        // Depth nodes: the rise table's spacing subdivided to at most `depth_step`,
        // four times finer over the top 4 mm (rounded up to whole rise-table
        // intervals, so the rise table's nodes stay nodes).
        let (unit, m) = match rise {
            Some(r) => {
                let m = (r.dd / p.depth_step).ceil().max(1.0) as usize;
                (r.dd, m)
            }
            None => {
                let n = (p.thickness / p.depth_step).ceil().max(1.0) as usize;
                (p.thickness / n as f64, 1)
            }
        };
        let units = ((p.thickness / unit).round() as usize).max(1);
        let fine_units = ((FINE_DEPTH / unit).ceil() as usize).clamp(1, units);
        let depth = Axis {
            a0: 0.0,
            h1: unit / (4 * m) as f64,
            n1: 4 * m * fine_units + 1,
            h2: unit / m as f64,
            n: 4 * m * fine_units + 1 + m * (units - fine_units),
        };
        // C: fine steps over the first pass's worth of time (the surface's early √t
        // fall), then at most MAX_COARSE steps to the clock's end.
        let h1 = rise.map_or(1e-3, |r| r.dxi / speed);
        let n1 = ((clock_end / h1).ceil() as usize).clamp(1, MAX_COARSE) + 1;
        let rest = (clock_end - (n1 - 1) as f64 * h1).max(0.0);
        let h2 = (rest / MAX_COARSE as f64).max(h1);
        let axis = Axis {
            a0: 0.0,
            h1,
            n1,
            h2,
            n: n1 + (rest / h2).ceil() as usize,
        };
        let axis = if axis.n < 2 {
            Axis { n: 2, ..axis }
        } else {
            axis
        };
        let base = tabulate(lift_column(p, &depth, p.air, t0)?, &axis, &depth, t0)?;
        let deposit = match rise {
            None => None,
            Some(r) => {
                let last = r.xi0 + r.dxi * (r.nxi - 1) as f64;
                let a_s = -last / speed;
                let h1 = r.dxi / speed;
                // Fine steps over the coil's passage and, as for C, up to MAX_COARSE
                // more after it (the surface's fast early cooling of the fresh heat),
                // then at most MAX_COARSE coarse ones.
                let a1 = -r.xi0 / speed;
                let extra = (((age_end - a1) / h1).ceil().max(0.0) as usize).min(MAX_COARSE);
                let n1 = r.nxi + extra;
                let rest = (age_end - (a_s + (n1 - 1) as f64 * h1)).max(h1);
                let h2 = (rest / MAX_COARSE as f64).max(h1);
                let axis = Axis {
                    a0: a_s,
                    h1,
                    n1,
                    h2,
                    n: n1 + (rest / h2).ceil() as usize,
                };
                // The step's deposit ρc [ΔT(ξ(a)) − ΔT(ξ(a − δ))]/δ, δ the fine substep;
                // zero in the coarse segment, where ΔT is its value behind the coil.
                let delta = h1 / SUBSTEPS as f64;
                let (table, rho_c) = (r.clone(), p.rho_c);
                let q = move |x: &Point3<f64>, tau: f64| {
                    let (a, d) = (a_s + tau, -x.z);
                    rho_c * (table.rise(-speed * a, d) - table.rise(-speed * (a - delta), d))
                        / delta
                };
                let column = lift_column(p, &depth, 0.0, 0.0)?.with_source(Arc::new(FnField(q)));
                Some(tabulate(column, &axis, &depth, 0.0)?)
            }
        };
        Ok(CoolingTable { base, deposit })
    }

    /// Checks tables read from a run state ([`DepthTimeTable::validate`] of each); the
    /// error names the field, e.g. `table.base.axis.n`.
    pub fn validate(&self) -> Result<()> {
        self.base.validate(
            axis_names!("table.base.axis"),
            axis_names!("table.base.depth"),
            "table.base.values",
            "table.base.before",
        )?;
        if let Some(g) = &self.deposit {
            g.validate(
                axis_names!("table.deposit.axis"),
                axis_names!("table.deposit.depth"),
                "table.deposit.values",
                "table.deposit.before",
            )?;
        }
        Ok(())
    }

    /// The lift's temperature with no coil at `depth` (m) and clock `clock` (s), °C.
    pub fn base(&self, depth: f64, clock: f64) -> f64 {
        self.base.at(depth, clock)
    }

    /// The rise of one coil pass at `depth` (m), `age` s after the coil's centre
    /// passed (negative: ahead of it), K; 0 without induction.
    pub fn deposit(&self, depth: f64, age: f64) -> f64 {
        self.deposit.as_ref().map_or(0.0, |g| g.at(depth, age))
    }

    /// The lowest and highest temperatures with up to `passes` heated passes, °C.
    pub fn range(&self, passes: u32) -> (f64, f64) {
        let (lo, hi) = self.base.bounds();
        let g = self.deposit.as_ref().map_or(0.0, |g| g.bounds().1.max(0.0));
        (lo, hi + f64::from(passes) * g)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;
    use crate::temperature::{PassSchedule, TemperatureField};

    /// A rise of 20 K uniform over the depth behind the coil, ramping over ξ ∈ [0, 0.1].
    fn step_rise() -> RiseTable {
        let (nxi, nd) = (11, 4);
        let values = (0..nxi * nd)
            .map(|k| 20.0 * (1.0 - (k % nxi) as f64 / 10.0))
            .collect();
        RiseTable {
            xi0: 0.0,
            dxi: 0.01,
            nxi,
            dd: 0.02,
            nd,
            values,
        }
    }

    fn params(h: f64) -> CoolingParams {
        CoolingParams {
            thickness: 0.06,
            conductivity: 1.0,
            rho_c: 2.0e6,
            h,
            air: 10.0,
            depth_step: 1e-3,
        }
    }

    #[test]
    fn the_axis_locates_nodes_in_both_segments() {
        let a = Axis {
            a0: -1.0,
            h1: 0.5,
            n1: 5,
            h2: 2.0,
            n: 8,
        };
        assert_eq!(a.node(4), 1.0);
        assert_eq!(a.end(), 7.0);
        assert_eq!(a.locate(-1.0), (0, 0.0));
        assert_eq!(a.locate(0.25), (2, 0.5));
        assert_eq!(a.locate(2.0), (4, 0.5));
        assert_eq!(a.locate(9.0), (6, 1.0));
    }

    #[test]
    fn the_column_field_cools_with_the_time_since_the_coil_passed() {
        let rise = step_rise();
        let schedule = PassSchedule::new(0.0, 1.0, 1.0, 0.0, 1e-3);
        let build = |return_time: f64| {
            let end = 2.0 * (schedule.pass_duration() + return_time) + 2.0;
            let table =
                CoolingTable::build(&params(26.0), 60.0, Some(&rise), 1.0, end, end).unwrap();
            TemperatureField::Column {
                t0: 60.0,
                table,
                schedule,
                lead: 0.0,
                heated_passes: 1,
                surface: 0.06,
                return_time,
            }
        };
        let f = build(0.0);
        // 2 mm below the surface: the coil (ramp 10 cm long) passes x = 0.2 at 0.2 s.
        let at = |f: &TemperatureField, x: f64, t: f64| f.at(&Point3::new(x, 0.0, 0.058), t);
        // Ahead of the coil: the lift has only cooled from T0.
        assert!(at(&f, 0.8, 0.3) < 60.0 && at(&f, 0.8, 0.3) > 59.0);
        // Just behind it the point has nearly the full 20 K; one that the coil passed
        // 0.6 s earlier has lost more of it.
        let (fresh, older) = (at(&f, 0.05, 0.2), at(&f, 0.05, 0.8));
        assert!(fresh > 79.0 && fresh < 80.01, "{fresh}");
        assert!(older < fresh, "{older} vs {fresh}");
        // In the next pass (unheated), a roller return of 20 s cools it further.
        let tp = schedule.pass_duration();
        let g = build(20.0);
        assert!(at(&g, 0.05, tp + 0.1) < at(&f, 0.05, tp + 0.1) - 1.0);
        // The range spans the coolest surface and the fullest rise (the consistent mass
        // overshoots a sudden deposit by about 1 mK, hence the 0.01 K margin).
        let (lo, hi) = g.range();
        assert!(lo < 60.0 && hi > 79.0 && hi <= 80.01, "{lo} {hi}");
    }

    #[test]
    fn the_scene_selects_the_column_and_names_bad_cooling_values() {
        let s = Scene::from_toml("[induction]\nheat_model = \"column\"\n").unwrap();
        assert_eq!(s.induction.heat_model, crate::HeatModel::Column);
        let e = Scene::from_toml("[cooling]\nemissivity = 1.5\n").unwrap_err();
        assert!(e.to_string().contains("cooling.emissivity"), "{e}");
        let e = Scene::from_toml("[cooling]\nreturn_time = -1.0\n").unwrap_err();
        assert!(e.to_string().contains("cooling.return_time"), "{e}");
    }
}
