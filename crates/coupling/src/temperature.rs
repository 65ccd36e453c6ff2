//! The temperature a case's bonds see: `T(x, t) = T0 + ΔT(x − x_coil(t), depth)`
//! (°C), a [`fem_core::ScalarField`] chosen by the case.
//!
//! - **Uniform** `T0`: no coil, no eddy-current or heat model is built.
//! - **Induction**: the calibrated rise of [`crate::induction`] moving with the coil,
//!   which runs `lead` ahead of the drum's centre during the first `heated_passes`
//!   passes (the paper adds the field to `T0`, §4: "it was assumed that the generated
//!   heat … was also valid for higher initial temperatures"). A point keeps the heat
//!   of the passes that have gone by (adiabatic: no cooling), so during pass `k`
//!   (0-based) `ΔT = min(k, N)·ΔT_∞(d) + [k < N]·ΔT(ξ, d)`.
//!
//! - **Column** (cooling): the lift cools through its surface during and between
//!   passes, and the coil's heat is that of a 1D column with the Joule heat as its
//!   moving source ([`crate::cooling`]): `T = C(d, t_c) + Σ_j G(d, a_j)` over the
//!   heated passes `j` gone by or running, `a_j` the time since the coil of pass `j`
//!   passed the point. For the running pass `a_k = (x_coil(t) − x)/v` with the coil
//!   where the induction field puts it (it stands during the rest, as the drum does);
//!   for a pass gone by `a_j = (t − j·T_p − t_s) + (x_a + lead − x)/v + (k − j)·t_r`
//!   (the time its coil, rolling from `x_a + lead` at `v` after the rest `t_s`, passed
//!   `x`, plus the roller's return times `t_r`), and the lift's clock is
//!   `t_c = t + k·t_r`. With no losses `G(d, a) = ΔT(−v a, d)` and the field is the
//!   induction field's.
//!
//! The coil's position is a function of time only ([`PassSchedule`]): the drum's
//! forward motion is prescribed, so the field is pure (same point and time, same
//! bits), which keeps the bond hook deterministic and a resumed run identical.

use crate::cooling::CoolingTable;
use crate::error::{Result, state, state_finite};
use crate::induction::RiseTable;
use fem_core::ScalarField;
use nalgebra::Point3;
use serde::{Deserialize, Serialize};

/// The timing of the passes (module docs): pass `k` starts at `k·T_p`; the drum rests
/// at `x_a` for `settle` s, then rolls at `speed` to `x_b`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PassSchedule {
    /// Drum centre at the start of a pass, m.
    pub x_start: f64,
    /// Drum centre at the end of a pass, m.
    pub x_end: f64,
    /// Forward speed of the drum (with the speed-up knob), m/s.
    pub speed: f64,
    /// Rest at the start of each pass, s.
    pub settle: f64,
    /// Steps per pass.
    pub steps_per_pass: u64,
    /// Steps of the rest.
    pub settle_steps: u64,
    /// Time step, s.
    pub dt: f64,
}

impl PassSchedule {
    /// A schedule of passes from `x_start` to `x_end` (m) at `speed` (m/s) after a rest
    /// of `settle` (s), in steps of `dt` (s).
    pub fn new(x_start: f64, x_end: f64, speed: f64, settle: f64, dt: f64) -> PassSchedule {
        let settle_steps = (settle / dt).ceil() as u64;
        let roll_steps = ((x_end - x_start) / (speed * dt)).ceil() as u64;
        PassSchedule {
            x_start,
            x_end,
            speed,
            settle,
            steps_per_pass: settle_steps + roll_steps.max(1),
            settle_steps,
            dt,
        }
    }

    /// Checks a schedule that was not made by [`PassSchedule::new`] (read from a run
    /// state, or written by hand): finite positions with `x_end ≥ x_start`, a speed and a
    /// step that are finite and > 0, a finite rest ≥ 0, at least one step per pass and a
    /// rest shorter than the pass. The error names the field.
    pub fn validate(&self) -> Result<()> {
        state_finite("schedule.x_start", self.x_start)?;
        state(
            "schedule.x_end",
            self.x_end,
            self.x_end.is_finite() && self.x_end >= self.x_start,
            "must be finite and >= schedule.x_start",
        )?;
        let positive = |v: f64| v.is_finite() && v > 0.0;
        state(
            "schedule.speed",
            self.speed,
            positive(self.speed),
            "must be finite and > 0",
        )?;
        state(
            "schedule.dt",
            self.dt,
            positive(self.dt),
            "must be finite and > 0",
        )?;
        state(
            "schedule.settle",
            self.settle,
            self.settle.is_finite() && self.settle >= 0.0,
            "must be finite and >= 0",
        )?;
        state(
            "schedule.steps_per_pass",
            self.steps_per_pass as f64,
            self.steps_per_pass >= 1,
            "must be at least 1",
        )?;
        state(
            "schedule.settle_steps",
            self.settle_steps as f64,
            self.settle_steps < self.steps_per_pass,
            "must be fewer than schedule.steps_per_pass",
        )
    }

    /// Duration of a pass, s.
    pub fn pass_duration(&self) -> f64 {
        self.steps_per_pass as f64 * self.dt
    }

    /// The pass (0-based) and the time into it at time `t` (s).
    pub fn pass_at(&self, t: f64) -> (u64, f64) {
        let tp = self.pass_duration();
        // ⌊t/tp⌋, 0 before the first pass ([`crate::lookup::floor_index`]).
        let k = crate::lookup::floor_index(t / tp) as u64;
        (k, t - k as f64 * tp)
    }

    /// Whether step `n` of a pass (0-based, counted from the pass's start) is rolling.
    pub fn rolling(&self, step_in_pass: u64) -> bool {
        step_in_pass >= self.settle_steps
    }

    /// The drum centre's `x` at time `t`, m.
    pub fn drum_x(&self, t: f64) -> f64 {
        self.drum_x_in_pass(self.pass_at(t).1)
    }

    /// The drum centre's `x` at time `tau` (s) into a pass ([`PassSchedule::pass_at`]'s
    /// second value), m.
    fn drum_x_in_pass(&self, tau: f64) -> f64 {
        let roll = (tau - self.settle_steps as f64 * self.dt).max(0.0);
        (self.x_start + self.speed * roll).min(self.x_end)
    }
}

/// The temperature field of a case (module docs), °C.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum TemperatureField {
    /// `T0` everywhere, °C.
    Uniform {
        /// Mix temperature, °C.
        t0: f64,
    },
    /// `T0` plus the coil's rise.
    Induction {
        /// Mix temperature, °C.
        t0: f64,
        /// The calibrated rise in the coil frame.
        rise: RiseTable,
        /// The passes.
        schedule: PassSchedule,
        /// Coil centre ahead of the drum centre, m.
        lead: f64,
        /// Passes with the coil running.
        heated_passes: u32,
        /// Height of the lift's surface (depth 0), m.
        surface: f64,
    },
    /// The lift cooling from `T0`, with the coil's heat of the column model.
    Column {
        /// Mix temperature, °C.
        t0: f64,
        /// The tabulated columns.
        table: CoolingTable,
        /// The passes.
        schedule: PassSchedule,
        /// Coil centre ahead of the drum centre, m.
        lead: f64,
        /// Passes with the coil running (0 for a case without induction).
        heated_passes: u32,
        /// Height of the lift's surface (depth 0), m.
        surface: f64,
        /// Time the lift cools between passes while the roller returns, s.
        return_time: f64,
    },
}

impl TemperatureField {
    /// Checks a field that was not built by the run's set-up (read from a run state):
    /// finite `t0`, lead and surface, tables whose sizes agree with their values
    /// ([`RiseTable::validate`], [`CoolingTable::validate`]), a valid schedule, at most
    /// `passes` heated passes (the scene's number of passes: the column field sums one
    /// deposit per heated pass at every sample) and a finite return time ≥ 0. The
    /// error names the field.
    pub fn validate(&self, passes: u32) -> Result<()> {
        // What the coil-driven fields share: T0, the schedule, the lead, the heated
        // passes and the surface.
        let moving = |t0: f64, schedule: &PassSchedule, lead: f64, heated: u32, surface: f64| {
            state_finite("field.t0", t0)?;
            schedule.validate()?;
            state_finite("field.lead", lead)?;
            state(
                "field.heated_passes",
                f64::from(heated),
                heated <= passes,
                "must not exceed the scene's roller.passes",
            )?;
            state_finite("field.surface", surface)
        };
        match self {
            TemperatureField::Uniform { t0 } => state_finite("field.t0", *t0),
            TemperatureField::Induction {
                t0,
                rise,
                schedule,
                lead,
                heated_passes,
                surface,
            } => {
                rise.validate()?;
                moving(*t0, schedule, *lead, *heated_passes, *surface)
            }
            TemperatureField::Column {
                t0,
                table,
                schedule,
                lead,
                heated_passes,
                surface,
                return_time,
            } => {
                table.validate()?;
                moving(*t0, schedule, *lead, *heated_passes, *surface)?;
                state(
                    "field.return_time",
                    *return_time,
                    return_time.is_finite() && *return_time >= 0.0,
                    "must be finite and >= 0",
                )
            }
        }
    }

    /// The temperature at `x` and time `t`, °C.
    ///
    /// Inlined into the bond model, so that the uniform field of a case without
    /// induction costs a load; the coil-driven fields are one call further.
    #[inline]
    pub fn at(&self, x: &Point3<f64>, t: f64) -> f64 {
        match self {
            TemperatureField::Uniform { t0 } => *t0,
            _ => self.moving_at(x, t),
        }
    }

    /// [`TemperatureField::at`] for the fields that move with the coil (and `T0` for
    /// the uniform one).
    fn moving_at(&self, x: &Point3<f64>, t: f64) -> f64 {
        self.at_time(t).at(x)
    }

    /// The field at time `t` (s), for sampling many points at that time: the pass and
    /// the drum's position are worked out here, once, and
    /// [`FieldAt::at`] gives at every point the value of [`TemperatureField::at`] at
    /// `t`, to the bit.
    pub fn at_time(&self, t: f64) -> FieldAt<'_> {
        let (pass, drum) = match self {
            TemperatureField::Uniform { .. } => (0, 0.0),
            TemperatureField::Induction { schedule, .. }
            | TemperatureField::Column { schedule, .. } => {
                let (k, tau) = schedule.pass_at(t);
                (k, schedule.drum_x_in_pass(tau))
            }
        };
        FieldAt {
            field: self,
            t,
            pass,
            drum,
        }
    }

    /// The lowest and highest temperatures the field can reach, °C.
    pub fn range(&self) -> (f64, f64) {
        match self {
            TemperatureField::Uniform { t0 } => (*t0, *t0),
            TemperatureField::Induction {
                t0,
                rise,
                heated_passes,
                ..
            } => {
                let max = rise.values.iter().cloned().fold(0.0, f64::max);
                (*t0, t0 + f64::from(*heated_passes) * max)
            }
            TemperatureField::Column {
                table,
                heated_passes,
                ..
            } => table.range(*heated_passes),
        }
    }
}

impl ScalarField for TemperatureField {
    fn value(&self, x: &Point3<f64>, t: f64) -> f64 {
        self.at(x, t)
    }
}

/// A [`TemperatureField`] at one time ([`TemperatureField::at_time`]): the pass and
/// the drum's position found once, for every point sampled at that time (the bonds of
/// one DEM cycle).
#[derive(Debug, Clone, Copy)]
pub struct FieldAt<'a> {
    field: &'a TemperatureField,
    /// The time, s.
    t: f64,
    /// The pass at `t` (0-based).
    pass: u64,
    /// The drum centre's `x` at `t`, m.
    drum: f64,
}

impl FieldAt<'_> {
    /// The time of this field, s.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The temperature at `x`, °C: [`TemperatureField::at`] at this time.
    pub fn at(&self, x: &Point3<f64>) -> f64 {
        let (t, k, drum) = (self.t, self.pass, self.drum);
        match self.field {
            TemperatureField::Uniform { t0 } => *t0,
            TemperatureField::Induction {
                t0,
                rise,
                lead,
                heated_passes,
                surface,
                ..
            } => {
                // The depth row located once for the two lookups (this runs at every
                // bond every cycle).
                let row = rise.row(surface - x.z);
                let n = u64::from(*heated_passes);
                let full = k.min(n) as f64 * rise.behind_in(row);
                let current = if k < n {
                    rise.rise_in(x.x - (drum + lead), row)
                } else {
                    0.0
                };
                t0 + full + current
            }
            TemperatureField::Column {
                table,
                schedule,
                lead,
                heated_passes,
                surface,
                return_time,
                ..
            } => {
                let depth = surface - x.z;
                let v = schedule.speed;
                let mut temp = table.base(depth, t + k as f64 * return_time);
                let n = u64::from(*heated_passes);
                if k < n {
                    temp += table.deposit(depth, (drum + lead - x.x) / v);
                }
                let tp = schedule.pass_duration();
                let head = (schedule.x_start + lead - x.x) / v
                    - schedule.settle_steps as f64 * schedule.dt;
                for j in 0..k.min(n) {
                    let age = t - j as f64 * tp + head + (k - j) as f64 * return_time;
                    temp += table.deposit(depth, age);
                }
                temp
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_schedule_rests_then_rolls_at_the_set_speed_and_repeats() {
        let s = PassSchedule::new(0.1, 0.5, 2.0, 0.01, 1e-3);
        assert_eq!(s.settle_steps, 10);
        assert_eq!(s.steps_per_pass, 10 + 200);
        assert!((s.drum_x(0.005) - 0.1).abs() < 1e-15);
        assert!((s.drum_x(0.01 + 0.05) - 0.2).abs() < 1e-12);
        let tp = s.pass_duration();
        assert!((s.drum_x(tp + 0.01 + 0.1) - 0.3).abs() < 1e-9);
        assert_eq!(s.pass_at(2.5 * tp).0, 2);
    }

    #[test]
    fn induction_adds_the_rise_of_the_passes_gone_by_and_of_the_running_coil() {
        // A step rise: 10 K behind ξ < 0 (linear ramp over one cell), 0 ahead.
        let rise = RiseTable {
            xi0: -0.1,
            dxi: 0.1,
            nxi: 3,
            dd: 0.05,
            nd: 2,
            values: vec![10.0, 10.0, 0.0, 10.0, 10.0, 0.0],
        };
        let schedule = PassSchedule::new(0.0, 1.0, 1.0, 0.0, 1e-3);
        let f = TemperatureField::Induction {
            t0: 60.0,
            rise,
            schedule,
            lead: 0.2,
            heated_passes: 2,
            surface: 0.05,
        };
        // Pass 0 at t = 0.3 s: drum at 0.3, coil at 0.5; behind the coil: +10.
        let behind = Point3::new(0.35, 0.0, 0.04);
        let ahead = Point3::new(0.7, 0.0, 0.04);
        assert!((f.at(&behind, 0.3) - 70.0).abs() < 1e-12);
        assert!((f.at(&ahead, 0.3) - 60.0).abs() < 1e-12);
        // Pass 1: the first pass's 10 K everywhere, plus the running coil's.
        let tp = schedule.pass_duration();
        assert!((f.at(&ahead, tp + 0.3) - 70.0).abs() < 1e-12);
        assert!((f.at(&behind, tp + 0.3) - 80.0).abs() < 1e-12);
        // Pass 2 and later: two heated passes held, no coil.
        assert!((f.at(&ahead, 2.0 * tp + 0.3) - 80.0).abs() < 1e-12);
        assert_eq!(f.range(), (60.0, 80.0));
    }

    /// The induction field of the definition, written out with `floor` and one lookup
    /// per term: `T0 + min(k, n)·ΔT(ξ_0, d) + [k < n]·ΔT(x − x_coil(t), d)`, `k` the
    /// pass at `t`, `ΔT` the bilinear table (0 ahead of it, clamped behind and below).
    fn induction_by_definition(
        rise: &RiseTable,
        s: &PassSchedule,
        (t0, lead, heated, surface): (f64, f64, u64, f64),
        x: &Point3<f64>,
        t: f64,
    ) -> f64 {
        let bilinear = |xi: f64, depth: f64| {
            if xi >= rise.xi0 + rise.dxi * (rise.nxi - 1) as f64 {
                return 0.0;
            }
            let u = ((xi - rise.xi0) / rise.dxi).max(0.0);
            let i = (u.floor() as usize).min(rise.nxi - 2);
            let fu = (u - i as f64).clamp(0.0, 1.0);
            let v = (depth.max(0.0) / rise.dd).min((rise.nd - 1) as f64);
            let j = (v.floor() as usize).min(rise.nd.saturating_sub(2));
            let fv = if rise.nd > 1 {
                (v - j as f64).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let at = |i: usize, j: usize| rise.values[j.min(rise.nd - 1) * rise.nxi + i];
            let a = at(i, j) * (1.0 - fu) + at(i + 1, j) * fu;
            let b = at(i, j + 1) * (1.0 - fu) + at(i + 1, j + 1) * fu;
            a * (1.0 - fv) + b * fv
        };
        let tp = s.steps_per_pass as f64 * s.dt;
        let k = (t / tp).floor().max(0.0);
        let tau = t - k * tp;
        let roll = (tau - s.settle_steps as f64 * s.dt).max(0.0);
        let drum = (s.x_start + s.speed * roll).min(s.x_end);
        let depth = surface - x.z;
        let k = k as u64;
        let full = k.min(heated) as f64 * bilinear(rise.xi0, depth);
        let current = if k < heated {
            bilinear(x.x - (drum + lead), depth)
        } else {
            0.0
        };
        t0 + full + current
    }

    #[test]
    fn the_induction_field_is_its_definition_bit_for_bit() {
        // An uneven table (no symmetry that could hide a swapped index), sampled ahead of,
        // over and behind the coil, above the surface and below the deepest row, in the
        // rest and the roll of every pass, heated and not. The field locates the pass, the
        // drum and the depth once and truncates instead of calling floor; the values must
        // be the definition's to the last bit (the same run, not merely a close one).
        let (nxi, nd) = (7, 4);
        let values = (0..nxi * nd)
            .map(|k| 12.0 + 7.0 * (0.7 * k as f64).sin() + 0.3 * (k % nxi) as f64)
            .collect();
        let rise = RiseTable {
            xi0: -0.13,
            dxi: 0.031,
            nxi,
            dd: 0.017,
            nd,
            values,
        };
        let s = PassSchedule::new(0.05, 0.45, 1.3, 0.004, 7.0e-4);
        let (t0, lead, heated, surface) = (60.0, 0.21, 2, 0.08);
        let f = TemperatureField::Induction {
            t0,
            rise: rise.clone(),
            schedule: s,
            lead,
            heated_passes: heated,
            surface,
        };
        let tp = s.pass_duration();
        for pass in 0..4 {
            for it in 0..23 {
                let t = pass as f64 * tp + tp * it as f64 / 22.0;
                for ix in 0..41 {
                    for iz in 0..9 {
                        let x = Point3::new(
                            -0.2 + 1.1 * ix as f64 / 40.0,
                            0.0,
                            0.1 - 0.012 * iz as f64,
                        );
                        let want = induction_by_definition(
                            &rise,
                            &s,
                            (t0, lead, u64::from(heated), surface),
                            &x,
                            t,
                        );
                        assert_eq!(f.at(&x, t).to_bits(), want.to_bits(), "x = {x:?}, t = {t}");
                        let once = f.at_time(t).at(&x);
                        assert_eq!(once.to_bits(), want.to_bits(), "x = {x:?}, t = {t}");
                    }
                }
            }
        }
    }
}
