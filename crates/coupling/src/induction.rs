//! The induction heat of §3.1 as a temperature rise that moves with the coil.
//!
//! **Eddy currents.** The coils are long across the lane (`y`), so the field is solved
//! in the `x`–`z` plane of the coil frame ([`em_fem::Formulation::Planar`], complex
//! `A_y` on P1 triangles; em-fem's planar coordinates `(x, y)` are our `(ξ, z)` with
//! the lift's surface at 0): `coils` single-turn coils side by side, each a go and a
//! return conductor section `coil_width` apart, `conductor_width × conductor_height`,
//! `lift_off` above an inductive lift of the slab's thickness on a non-conducting base,
//! in series at 1 A, `f` = 70 kHz. Its Joule heat `q₁(ξ, z) = ½σω²|A|²` (W/m³) is
//! that of 1 A; `q ∝ I²`.
//!
//! **Adiabatic rise.** The coil moves along `+x` at `v`; a material point at coil-frame
//! coordinate `ξ = x − x_coil(t)` has been passed by the part of the coil ahead of
//! `ξ`, so it has received (no conduction, no losses)
//!
//! `ΔT(ξ, d) = (1/(ρc v)) ∫_ξ^∞ q(ξ', −d) dξ'`,   `d` = depth below the surface,
//!
//! rising from 0 ahead of the coil to `ΔT_∞(d)` behind it. The shortcut is exact as the
//! coil's Péclet number `v ℓ/α` (1 m/s × 0.2 m / 5·10⁻⁷ m²/s ≈ 4·10⁵) goes to infinity:
//! over one pass heat diffuses `√(α ℓ/v) ≈ 0.3 mm`, below the size of a stone.
//!
//! **Calibration.** The paper reports the surface rises (+30 °C from 60 °C, +22 °C from
//! 120 °C), not the current. The rise scales with `I²`, so one unit-current solve fixes
//! `I` with `ΔT_∞(0) = target` ([`em_fem::calibrate_current`], exact in one step for
//! this linear heat model). σ of the mix and the coil's placement, which the paper does
//! not give, change the current and the depth profile, not the surface rise.
//!
//! The rise is tabulated ([`RiseTable`]) on a regular `(ξ, d)` grid, so sampling it at
//! every bond every cycle is a bilinear lookup with no point location.

use crate::error::{CouplingError, Result, state, state_finite};
use crate::scene::{HeatModel, InductionScene};
use em_fem::{Coil, Drive, EddyProblemBuilder, Formulation, Material, c64};
use fem_core::Embedding;
use fem_core::{ScalarField, generate};
use nalgebra::Point3;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// A temperature rise tabulated in the coil frame: `ΔT(ξ, d)` on a regular grid of
/// coil-frame coordinates `ξ` (m, along the motion) and depths `d` below the surface
/// (m), bilinear between nodes; 0 ahead of the grid, the last column behind it, the
/// deepest row below it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RiseTable {
    /// First `ξ` node, m.
    pub xi0: f64,
    /// `ξ` spacing, m.
    pub dxi: f64,
    /// Number of `ξ` nodes.
    pub nxi: usize,
    /// Depth spacing, m (first node at the surface).
    pub dd: f64,
    /// Number of depth nodes.
    pub nd: usize,
    /// Rises, K, row-major by depth: `values[j·nxi + i]` at `(ξ_i, d_j)`.
    pub values: Vec<f64>,
}

/// A depth located in a [`RiseTable`] ([`RiseTable::row`]): interval `j`, fraction
/// `fv` into it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Row {
    j: usize,
    fv: f64,
}

impl RiseTable {
    /// Checks a table that was not made by the calibration (read from a run state, or
    /// written by hand): a finite `xi0`, spacings finite and > 0, at least two `ξ`
    /// nodes and one depth node, exactly `nxi·nd` finite values. The error names the
    /// field.
    pub fn validate(&self) -> Result<()> {
        state_finite("rise.xi0", self.xi0)?;
        let positive = |v: f64| v.is_finite() && v > 0.0;
        state(
            "rise.dxi",
            self.dxi,
            positive(self.dxi),
            "must be finite and > 0",
        )?;
        state(
            "rise.dd",
            self.dd,
            positive(self.dd),
            "must be finite and > 0",
        )?;
        state(
            "rise.nxi",
            self.nxi as f64,
            self.nxi >= 2,
            "must be at least 2",
        )?;
        state(
            "rise.nd",
            self.nd as f64,
            self.nd >= 1,
            "must be at least 1",
        )?;
        state(
            "rise.values",
            self.values.len() as f64,
            self.nxi.checked_mul(self.nd) == Some(self.values.len()),
            "must hold nxi·nd values",
        )?;
        match self.values.iter().find(|v| !v.is_finite()) {
            Some(&v) => state_finite("rise.values", v),
            None => Ok(()),
        }
    }

    /// The rise at coil-frame coordinate `xi` (m) and depth `depth` (m; negative depths,
    /// above the surface, take the surface's value), K.
    pub fn rise(&self, xi: f64, depth: f64) -> f64 {
        self.rise_in(xi, self.row(depth))
    }

    /// The rise far behind the coil at `depth`, `ΔT_∞(d)`, K: the first column
    /// (`ξ = ξ_0`), interpolated in depth.
    pub fn behind(&self, depth: f64) -> f64 {
        self.behind_in(self.row(depth))
    }

    /// The depth interval `j` holding `depth` (m) and the fraction `f_v` into it, in
    /// [0, 1] (0 with a single depth node): what [`RiseTable::rise`] and
    /// [`RiseTable::behind`] at one depth share, so that a field sampling both at a
    /// point locates the depth once.
    pub(crate) fn row(&self, depth: f64) -> Row {
        let v = (depth.max(0.0) / self.dd).min((self.nd - 1) as f64);
        let j = crate::lookup::floor_index(v).min(self.nd.saturating_sub(2));
        let fv = if self.nd > 1 {
            (v - j as f64).clamp(0.0, 1.0)
        } else {
            0.0
        };
        Row { j, fv }
    }

    /// The value at node `(i, j)`, the depth index clamped to the deepest row.
    fn node(&self, i: usize, j: usize) -> f64 {
        self.values[j.min(self.nd - 1) * self.nxi + i]
    }

    /// [`RiseTable::rise`] at the depth of `row`: bilinear in `(ξ, d)`.
    pub(crate) fn rise_in(&self, xi: f64, row: Row) -> f64 {
        let last = self.xi0 + self.dxi * (self.nxi - 1) as f64;
        if xi >= last {
            return 0.0;
        }
        let u = ((xi - self.xi0) / self.dxi).max(0.0);
        let i = crate::lookup::floor_index(u).min(self.nxi - 2);
        let fu = (u - i as f64).clamp(0.0, 1.0);
        let Row { j, fv } = row;
        let a = self.node(i, j) * (1.0 - fu) + self.node(i + 1, j) * fu;
        let b = self.node(i, j + 1) * (1.0 - fu) + self.node(i + 1, j + 1) * fu;
        a * (1.0 - fv) + b * fv
    }

    /// [`RiseTable::behind`] at the depth of `row`. This is `rise_in(ξ_0, row)` with its
    /// `ξ` weight 0 taken out: the same value (up to the sign of a zero), one column
    /// read instead of two.
    pub(crate) fn behind_in(&self, row: Row) -> f64 {
        let Row { j, fv } = row;
        self.node(0, j) * (1.0 - fv) + self.node(0, j + 1) * fv
    }

    /// The table with every value multiplied by `factor`.
    pub fn scaled(&self, factor: f64) -> RiseTable {
        RiseTable {
            values: self.values.iter().map(|v| v * factor).collect(),
            ..self.clone()
        }
    }

    /// The table with each column replaced by its mean over the depth (the
    /// [`HeatModel::UniformDepth`] shortcut).
    pub fn depth_mean(&self) -> RiseTable {
        let mut values = self.values.clone();
        for i in 0..self.nxi {
            let m = (0..self.nd)
                .map(|j| self.values[j * self.nxi + i])
                .sum::<f64>()
                / self.nd as f64;
            for j in 0..self.nd {
                values[j * self.nxi + i] = m;
            }
        }
        RiseTable {
            values,
            ..self.clone()
        }
    }
}

/// What the eddy-current solve and the calibration found.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct InductionReport {
    /// Joule power per metre of coil length at 1 A, W/m.
    pub power_per_length_1a: f64,
    /// Surface rise behind the coil at 1 A, K.
    pub surface_rise_1a: f64,
    /// The calibrated coil current (peak), A.
    pub current: f64,
    /// The calibrated surface rise, K.
    pub surface_rise: f64,
    /// The calibrated rise at the bottom of the lift, K.
    pub bottom_rise: f64,
    /// Coil resistance (per metre, planar) at 70 kHz, Ω/m.
    pub resistance: f64,
    /// Coil inductance per metre, H/m.
    pub inductance: f64,
    /// Triangles of the eddy-current mesh.
    pub cells: usize,
}

/// The unit-current adiabatic rise of the coil over a lift of `thickness` (m) for a
/// coil speed `speed` (m/s), and the solve's figures (module docs).
pub fn unit_rise(
    scene: &InductionScene,
    thickness: f64,
    speed: f64,
) -> Result<(RiseTable, InductionReport)> {
    let h = scene.mesh_size;
    let (air, lift, base) = (1u32, 2u32, 3u32);
    // Conductor sections, coil frame: coil c centred at x_c, go at x_c − w/2, return at
    // x_c + w/2.
    let n = scene.coils;
    let mut sections = Vec::new();
    for c in 0..n {
        let xc = (c as f64 - 0.5 * (n - 1) as f64) * scene.coil_spacing;
        for (side, sign) in [(-0.5, 1.0), (0.5, -1.0)] {
            let x = xc + side * scene.coil_width;
            sections.push((x, sign));
        }
    }
    let (cw, ch, y0) = (
        scene.conductor_width,
        scene.conductor_height,
        scene.lift_off,
    );
    let span = sections.iter().map(|s| s.0.abs()).fold(0.0, f64::max) + cw;
    let near = span + 0.1;
    let far = near + 0.4;
    let mut xb = vec![-far, -near];
    for &(x, _) in &sections {
        xb.push(x - 0.5 * cw);
        xb.push(x + 0.5 * cw);
    }
    xb.push(near);
    xb.push(far);
    xb.sort_by(f64::total_cmp);
    let xs_sizes: Vec<(f64, f64)> = (0..xb.len() - 1)
        .map(|k| {
            if k == 0 || k == xb.len() - 2 {
                (0.02, 0.02)
            } else {
                (h, h)
            }
        })
        .collect();
    let xs = generate::axis_segments(&xb, &xs_sizes, 1.2)?;
    let yb = [
        -thickness - 0.4,
        -thickness,
        0.0,
        y0,
        y0 + ch,
        y0 + ch + 0.4,
    ];
    let ys_sizes = [
        (0.02, 0.02),
        (h, h),
        (h.min(y0 / 2.0), h.min(y0 / 2.0)),
        (ch / 4.0, ch / 4.0),
        (0.02, 0.02),
    ];
    let ys = generate::axis_segments(&yb, &ys_sizes, 1.2)?;
    let mut mesh = generate::rectangle_from_axes(&xs, &ys)?;
    let tags: Vec<(f64, u32)> = sections
        .iter()
        .enumerate()
        .map(|(k, s)| (s.0, 10 + k as u32))
        .collect();
    mesh.retag_regions(|c, _| {
        if (y0..y0 + ch).contains(&c.y) {
            for &(x, t) in &tags {
                if (c.x - x).abs() < 0.5 * cw {
                    return t;
                }
            }
        }
        match c.y {
            y if (-thickness..0.0).contains(&y) => lift,
            y if y < -thickness => base,
            _ => air,
        }
    });
    let cells = mesh.n_cells();
    let coil_sections: Vec<(u32, f64)> = tags
        .iter()
        .zip(&sections)
        .map(|(&(_, t), &(_, sign))| (t, sign))
        .collect();
    let mut b = EddyProblemBuilder::new(Formulation::Planar)
        .frequency(scene.frequency)
        .material(air, Material::air())
        .material(base, Material::air())
        .material(lift, Material::new(scene.conductivity, 1.0)?)
        .coil(Coil::new(
            "coils",
            &coil_sections,
            1.0,
            Drive::Current(c64::new(1.0, 0.0)),
        )?);
    for &(_, t) in &tags {
        b = b.material(t, Material::air());
    }
    for tag in [
        generate::XMIN,
        generate::XMAX,
        generate::YMIN,
        generate::YMAX,
    ] {
        b = b.dirichlet(tag, c64::new(0.0, 0.0));
    }
    let solution = b.build(Arc::new(mesh))?.solve()?;
    let q = solution.joule_heat(Embedding::Identity)?;
    // The table: ξ over the near region, nodes at h/2; depths at h/2 (a sample just
    // inside the surface for the first row).
    let (xi0, xi1) = (-near, near);
    let dxi = 0.5 * h;
    let nxi = ((xi1 - xi0) / dxi).ceil() as usize + 1;
    let nd = ((thickness / (0.5 * h)).ceil() as usize + 1).max(2);
    let dd = thickness / (nd - 1) as f64;
    let inside = 1e-9;
    let mut values = vec![0.0; nxi * nd];
    let rho_c_v = scene.heat_capacity * speed;
    for j in 0..nd {
        let d = (j as f64 * dd).clamp(inside, thickness - inside);
        // Cumulative trapezoid from the front (ξ large) backwards, at 8 sub-samples per
        // table step so the piecewise-constant heat is integrated to O(h/8).
        let sub = 8;
        let mut acc = 0.0;
        let mut prev = q.value(&Point3::new(xi1, -d, 0.0), 0.0);
        values[j * nxi + nxi - 1] = 0.0;
        for i in (0..nxi - 1).rev() {
            for s in 1..=sub {
                let x = xi0 + (i as f64 + 1.0 - s as f64 / sub as f64) * dxi;
                let v = q.value(&Point3::new(x, -d, 0.0), 0.0);
                acc += 0.5 * (prev + v) * dxi / sub as f64;
                prev = v;
            }
            values[j * nxi + i] = acc / rho_c_v;
        }
    }
    let table = RiseTable {
        xi0,
        dxi,
        nxi,
        dd,
        nd,
        values,
    };
    let z = solution.impedance(0);
    let surface = table.behind(0.0);
    if !(surface.is_finite() && surface > 0.0) {
        return Err(CouplingError::InvalidParameter {
            field: "induction",
            value: surface,
            reason: "the coil heats nothing: its surface rise at 1 A is not positive",
        });
    }
    let report = InductionReport {
        power_per_length_1a: solution.total_power(),
        surface_rise_1a: surface,
        current: 1.0,
        surface_rise: surface,
        bottom_rise: table.behind(thickness),
        resistance: z.resistance,
        inductance: z.inductance,
        cells,
    };
    Ok((table, report))
}

/// The unit-current rise calibrated to `target` K at the surface behind the coil, in
/// the scene's heat model, with the report of the calibration.
pub fn calibrated_rise(
    scene: &InductionScene,
    thickness: f64,
    speed: f64,
    target: f64,
) -> Result<(RiseTable, InductionReport)> {
    let (unit, mut report) = unit_rise(scene, thickness, speed)?;
    let unit = match scene.heat_model {
        // The column model starts from the adiabatic rise (its no-loss limit).
        HeatModel::Adiabatic | HeatModel::Column => unit,
        HeatModel::UniformDepth => unit.depth_mean(),
    };
    let surface_1a = unit.behind(0.0);
    // The rise of a scaled source is the scale times the unit rise (linear heat model):
    // em-fem's secant calibration then lands in its first step.
    let reference: Arc<dyn ScalarField> = Arc::new(fem_core::FnField(|_: &Point3<f64>, _| 1.0));
    let cal = em_fem::calibrate_current(reference, 1.0, target, 1e-12, 4, |source| {
        let s = source.value(&Point3::origin(), 0.0);
        Ok::<f64, CouplingError>(s * surface_1a)
    })?;
    let table = unit.scaled(cal.scale);
    report.current = cal.current;
    report.surface_rise = table.behind(0.0);
    report.bottom_rise = table.behind(thickness);
    Ok((table, report))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> RiseTable {
        // ΔT = 2 − ξ over ξ ∈ [−1, 1] at every depth, 0 at the front: linear in ξ.
        let (nxi, nd) = (5, 3);
        let mut values = vec![0.0; nxi * nd];
        for j in 0..nd {
            for i in 0..nxi {
                let xi = -1.0 + 0.5 * i as f64;
                values[j * nxi + i] = (1.0 - xi) * (1.0 + j as f64);
            }
        }
        RiseTable {
            xi0: -1.0,
            dxi: 0.5,
            nxi,
            dd: 0.1,
            nd,
            values,
        }
    }

    #[test]
    fn bilinear_lookup_reproduces_a_bilinear_field_and_its_limits() {
        let t = table();
        // (1 − ξ)(1 + d/0.1) is bilinear: reproduced exactly inside.
        for &(xi, d) in &[(-0.8, 0.03), (0.2, 0.15), (0.74, 0.2)] {
            let want = (1.0 - xi) * (1.0 + d / 0.1);
            assert!((t.rise(xi, d) - want).abs() < 1e-12, "{xi} {d}");
        }
        // Ahead of the coil: nothing; far behind: the last column; deeper: last row.
        assert_eq!(t.rise(1.0, 0.05), 0.0);
        assert_eq!(t.rise(5.0, 0.05), 0.0);
        assert!((t.rise(-3.0, 0.0) - 2.0).abs() < 1e-12);
        assert!((t.rise(-3.0, 1.0) - 6.0).abs() < 1e-12);
        assert!((t.rise(0.0, -0.5) - 1.0).abs() < 1e-12);
        // The uniform-depth shortcut keeps the depth mean of each column.
        let m = t.depth_mean();
        assert!((m.rise(-1.0, 0.0) - 4.0).abs() < 1e-12);
        assert!((m.rise(-1.0, 0.2) - 4.0).abs() < 1e-12);
    }
}
