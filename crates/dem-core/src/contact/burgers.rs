//! Burgers viscoelastic contact kernel: a Maxwell element in series with a Kelvin
//! element, per direction (normal and shear), with an unconditionally stable
//! Crank–Nicolson update.
//!
//! # Theory (Itasca PFC 7 "Burger's model" contact manual; *Mechanics of Asphalt*
//! eqs 9-11/9-12)
//!
//! In each direction a Maxwell element (spring `K_m` in series with dashpot `C_m`) is in
//! series with a Kelvin element (spring `K_k` parallel to dashpot `C_k`). They carry the
//! same force `f` (N) and their displacements add: `u = u_k + u_mK + u_mC` with
//!
//! `f = K_m·u_mK`,  `u̇_mC = f/C_m`,  `f = K_k·u_k + C_k·u̇_k`.
//!
//! Units: `K_m`, `K_k` in N/m, `C_m`, `C_k` in N·s/m. The force resists the relative
//! displacement `u` (m) it is given: overlap in the normal direction, tangential
//! displacement in shear; sign conventions are the caller's.
//!
//! **Creep under constant force `F`** from rest (the closed form the tests use):
//!
//! `u(t) = F/K_m + F·t/C_m + (F/K_k)·(1 − exp(−K_k t/C_k))`.
//!
//! **Crank–Nicolson update** over a step `Δt` with displacement increment `Δu`
//! (trapezoidal rule on both dashpots; state `u_k`, `f`, primes at the step end):
//!
//! - `A = 1 − K_kΔt/(2C_k)`, `B = 1 + K_kΔt/(2C_k)`;
//! - `C = 1/K_m + Δt/(2C_m) + Δt/(2C_kB)`, `D = Δt/(2C_kB) − 1/K_m + Δt/(2C_m)`;
//! - `f' = [Δu + (1 − A/B)·u_k − D·f]/C`;
//! - `u_k' = [A·u_k + (Δt/(2C_k))·(f' + f)]/B`.
//!
//! The derivation: Kelvin, `C_k(u_k' − u_k)/Δt = (f' + f)/2 − K_k(u_k' + u_k)/2`;
//! Maxwell, `Δu_m = (f' − f)/K_m + Δt(f' + f)/(2C_m)`; and `Δu = Δu_k + Δu_m`. Both
//! dashpots are implicit, so the update is stable for any `Δt`: the Kelvin amplification
//! factor `A/B` lies in `(−1, 1)` for every `Δt > 0` (it oscillates in sign with decaying
//! amplitude when `Δt ≫ C_k/K_k`, the known trait of Crank–Nicolson).
//!
//! **Instantaneous stiffness** for the explicit time-step estimate: `∂f'/∂Δu = 1/C`
//! (N/m), below `K_m` and depending on `Δt`.
//!
//! **Parameters through a hook.** A [`BurgersModel`] gives the constants of a contact
//! from its place and the time (e.g. temperature-dependent mastic constants sampled by
//! the coupling); [`ConstantBurgersModel`] returns fixed ones.

use crate::error::{DemError, Result, finite_vec, positive};
use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

/// The four constants of a Burgers element in one direction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Burgers {
    maxwell_stiffness: f64,
    maxwell_viscosity: f64,
    kelvin_stiffness: f64,
    kelvin_viscosity: f64,
}

/// The changing state of a Burgers element in one direction.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BurgersState {
    /// Kelvin displacement `u_k`, m.
    pub kelvin_displacement: f64,
    /// Force `f`, N (resisting the displacement).
    pub force: f64,
}

/// The state of a Burgers element acting on a vector displacement (shear), each component
/// updated by the same linear law.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BurgersVectorState {
    /// Kelvin displacement `u_k`, m.
    pub kelvin_displacement: Vector3<f64>,
    /// Force `f`, N.
    pub force: Vector3<f64>,
}

/// The coefficients of one Crank–Nicolson step of size `Δt`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Step {
    /// `A/B`.
    a_over_b: f64,
    /// `1/B`.
    inv_b: f64,
    /// `Δt/(2C_k)`.
    half_kelvin: f64,
    /// `C`, m/N.
    c: f64,
    /// `D`, m/N.
    d: f64,
}

impl Step {
    /// `f' = [Δu + (1 − A/B)·u_k − D·f]/C` for a scalar element.
    #[inline(always)]
    pub(crate) fn force(&self, increment: f64, uk: f64, f: f64) -> f64 {
        (increment + (1.0 - self.a_over_b) * uk - self.d * f) / self.c
    }
    /// `u_k' = [A·u_k + (Δt/(2C_k))·(f' + f)]/B` for a scalar element.
    #[inline(always)]
    pub(crate) fn kelvin(&self, uk: f64, f: f64, f_new: f64) -> f64 {
        self.a_over_b * uk + self.half_kelvin * self.inv_b * (f_new + f)
    }
    /// [`Step::force`] component by component.
    #[inline(always)]
    pub(crate) fn force_vec(
        &self,
        increment: &Vector3<f64>,
        uk: &Vector3<f64>,
        f: &Vector3<f64>,
    ) -> Vector3<f64> {
        (increment + uk * (1.0 - self.a_over_b) - f * self.d) / self.c
    }
    /// [`Step::kelvin`] component by component.
    #[inline(always)]
    pub(crate) fn kelvin_vec(
        &self,
        uk: &Vector3<f64>,
        f: &Vector3<f64>,
        f_new: &Vector3<f64>,
    ) -> Vector3<f64> {
        uk * self.a_over_b + (f_new + f) * (self.half_kelvin * self.inv_b)
    }
    /// Instantaneous stiffness `1/C`, N/m.
    #[inline(always)]
    pub(crate) fn stiffness(&self) -> f64 {
        1.0 / self.c
    }
}

impl Burgers {
    /// A Burgers element: Maxwell spring `maxwell_stiffness` `K_m` (N/m) and dashpot
    /// `maxwell_viscosity` `C_m` (N·s/m), Kelvin spring `kelvin_stiffness` `K_k` (N/m)
    /// and dashpot `kelvin_viscosity` `C_k` (N·s/m); all finite and > 0.
    pub fn new(
        maxwell_stiffness: f64,
        maxwell_viscosity: f64,
        kelvin_stiffness: f64,
        kelvin_viscosity: f64,
    ) -> Result<Burgers> {
        Ok(Burgers {
            maxwell_stiffness: positive("burgers.maxwell_stiffness", maxwell_stiffness)?,
            maxwell_viscosity: positive("burgers.maxwell_viscosity", maxwell_viscosity)?,
            kelvin_stiffness: positive("burgers.kelvin_stiffness", kelvin_stiffness)?,
            kelvin_viscosity: positive("burgers.kelvin_viscosity", kelvin_viscosity)?,
        })
    }

    /// `K_m`, N/m.
    pub fn maxwell_stiffness(&self) -> f64 {
        self.maxwell_stiffness
    }

    /// `C_m`, N·s/m.
    pub fn maxwell_viscosity(&self) -> f64 {
        self.maxwell_viscosity
    }

    /// `K_k`, N/m.
    pub fn kelvin_stiffness(&self) -> f64 {
        self.kelvin_stiffness
    }

    /// `C_k`, N·s/m.
    pub fn kelvin_viscosity(&self) -> f64 {
        self.kelvin_viscosity
    }

    /// Retardation time of the Kelvin element `C_k/K_k`, s.
    pub fn kelvin_time(&self) -> f64 {
        self.kelvin_viscosity / self.kelvin_stiffness
    }

    /// Relaxation time of the Maxwell element `C_m/K_m`, s.
    pub fn maxwell_time(&self) -> f64 {
        self.maxwell_viscosity / self.maxwell_stiffness
    }

    pub(crate) fn coefficients(&self, dt: f64) -> Result<Step> {
        let dt = positive("burgers.dt", dt)?;
        let half_kelvin = dt / (2.0 * self.kelvin_viscosity);
        let a = 1.0 - self.kelvin_stiffness * half_kelvin;
        let b = 1.0 + self.kelvin_stiffness * half_kelvin;
        let maxwell = dt / (2.0 * self.maxwell_viscosity);
        let kelvin = half_kelvin / b;
        Ok(Step {
            a_over_b: a / b,
            inv_b: 1.0 / b,
            half_kelvin,
            c: 1.0 / self.maxwell_stiffness + maxwell + kelvin,
            d: kelvin - 1.0 / self.maxwell_stiffness + maxwell,
        })
    }

    /// Instantaneous stiffness `1/C` of a step `dt` (s, > 0), N/m: the slope of the force
    /// against the displacement increment, for the critical time step.
    pub fn instantaneous_stiffness(&self, dt: f64) -> Result<f64> {
        Ok(1.0 / self.coefficients(dt)?.c)
    }

    /// One Crank–Nicolson step of size `dt` (s, > 0) with displacement increment
    /// `increment` (m, finite); returns the new force `f'` (N).
    pub fn step(&self, state: &mut BurgersState, increment: f64, dt: f64) -> Result<f64> {
        if !increment.is_finite() {
            return Err(DemError::InvalidParameter {
                field: "burgers.increment",
                value: increment,
                reason: "must be finite",
            });
        }
        let k = self.coefficients(dt)?;
        let (uk, f) = (state.kelvin_displacement, state.force);
        let f_new = (increment + (1.0 - k.a_over_b) * uk - k.d * f) / k.c;
        state.kelvin_displacement = k.a_over_b * uk + k.half_kelvin * k.inv_b * (f_new + f);
        state.force = f_new;
        Ok(f_new)
    }

    /// [`Burgers::step`] for a vector displacement increment (m), component by
    /// component; returns the new force vector (N).
    pub fn step_vector(
        &self,
        state: &mut BurgersVectorState,
        increment: &Vector3<f64>,
        dt: f64,
    ) -> Result<Vector3<f64>> {
        finite_vec("burgers.increment", increment)?;
        let k = self.coefficients(dt)?;
        let (uk, f) = (state.kelvin_displacement, state.force);
        let f_new = (increment + uk * (1.0 - k.a_over_b) - f * k.d) / k.c;
        state.kelvin_displacement = uk * k.a_over_b + (f_new + f) * (k.half_kelvin * k.inv_b);
        state.force = f_new;
        Ok(f_new)
    }

    /// Elastic energy held in the two springs, J: `f²/(2K_m) + K_k u_k²/2`.
    pub fn stored_energy(&self, state: &BurgersState) -> f64 {
        state.force * state.force / (2.0 * self.maxwell_stiffness)
            + 0.5 * self.kelvin_stiffness * state.kelvin_displacement.powi(2)
    }

    /// Closed-form creep displacement (m) at time `t` (s, ≥ 0) under a constant force
    /// `force` (N) applied at `t = 0` from rest:
    /// `F/K_m + F t/C_m + (F/K_k)(1 − exp(−K_k t/C_k))`.
    pub fn creep(&self, force: f64, t: f64) -> f64 {
        force / self.maxwell_stiffness
            + force * t / self.maxwell_viscosity
            + force / self.kelvin_stiffness * (1.0 - (-t / self.kelvin_time()).exp())
    }
}

/// A Burgers contact: one element for the normal direction, one for shear.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BurgersContact {
    /// Normal element (force resists overlap).
    pub normal: Burgers,
    /// Shear element (force resists tangential displacement).
    pub shear: Burgers,
}

impl BurgersContact {
    /// Critical-step stiffness (N/m) at step `dt` (s): the larger of the two
    /// instantaneous stiffnesses.
    pub fn instantaneous_stiffness(&self, dt: f64) -> Result<f64> {
        Ok(self
            .normal
            .instantaneous_stiffness(dt)?
            .max(self.shear.instantaneous_stiffness(dt)?))
    }
}

/// What the engine tells a [`BurgersModel`] about one contact, every cycle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BurgersQuery {
    /// Global id of the first body of the contact (the one the normal points from).
    #[serde(default)]
    pub body_i: u64,
    /// Global id of the second body; `None` for a wall contact.
    #[serde(default)]
    pub body_j: Option<u64>,
    /// Contact point, m.
    pub contact_point: Point3<f64>,
    /// Distance between the two centroids (centre–wall distance for a wall), m.
    pub distance: f64,
    /// Simulated time, s.
    pub time: f64,
}

/// The per-cycle hook for Burgers constants: cheap and pure, called for every Burgers
/// contact every cycle. The returned [`Burgers`] elements are validated by construction.
pub trait BurgersModel: Send + Sync {
    /// The normal and shear elements of the contact described by `query`.
    fn contact(&self, query: &BurgersQuery) -> Result<BurgersContact>;
}

/// A [`BurgersModel`] returning the same constants for every contact and time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConstantBurgersModel {
    /// The constants it returns.
    pub contact: BurgersContact,
}

impl BurgersModel for ConstantBurgersModel {
    fn contact(&self, _query: &BurgersQuery) -> Result<BurgersContact> {
        Ok(self.contact)
    }
}
