//! Wall motion, the same for every wall kind: kinematic, or force-driven along chosen
//! world axes (a roller carrying its weight on the specimen).
//!
//! # Kinematic
//!
//! The wall moves with its own prescribed velocity (and spin, for drums and meshes), as
//! set on the wall ([`crate::PlaneWall::with_velocity`],
//! [`crate::wall::CylinderWall::with_spin`], …): [`WallMotion::Kinematic`].
//!
//! # Force-driven
//!
//! [`WallMotion::Driven`] frees the translation of the wall along the axes `P`
//! (a diagonal projector on the world axes, e.g. `P = ẑẑᵀ` for a roller free to move
//! vertically); the other translation components and the spin stay as prescribed on
//! the wall (e.g. a drum rolling at speed `v` with spin `v/R`). Along the free axes the
//! wall is a rigid body of mass `M` (kg, not mass-scaled) obeying
//!
//! `M ẍ_f = P (F_a + M g + R)`,  `R = −Σ_c F_c`,
//!
//! with `F_a` the applied force (N), `g` gravity (when the wall feels it), and `R` the
//! reaction of every contact `c` of the wall on the wall (the sum of the forces `F_c`
//! its contacts exert on the bodies, negated; summed in the fixed order of the contact
//! lists, so the result does not depend on the thread count). Torques on the wall are
//! not integrated: its spin is prescribed. The free axes use the velocity Verlet of the
//! bodies ([`crate::integrate`]):
//!
//! `v_{n+½} = v_n + (Δt/2M) F_n`,  `x_{n+1} = x_n + Δt v_{n+½}`,
//! `v_{n+1} = v_{n+½} + (Δt/2M) F_{n+1}`,
//!
//! and the contact forces of step `n+1` see the wall surface moving at `v_{n+½}` on the
//! free axes, as the bodies are seen at theirs. For a constant force (no contacts)
//! this is exact: `x_n = x_0 + v_0 t_n + (F/M) t_n²/2`.
//!
//! # Energy
//!
//! The contacts book the work the wall does on the bodies, `W_wall = Σ ∫ F_c·v_wall dt`
//! (trapezoid in the force at the wall's drift velocity, [`crate::Energy::wall_work`]),
//! whether the wall is kinematic or driven. Along the free axes that work comes from
//! the wall itself: `∫ F_c·P v dt = W_a − ΔU_g − ΔK` with the wall's kinetic energy
//! `K = M|P v|²/2`, its gravitational potential `U_g = −M g·P x` and the work of the
//! applied force `W_a = Σ_n F_a·P v_{n+½} Δt` (exact for a constant force, the drift
//! being `P v_{n+½} Δt`). The driven wall books that free part itself with the
//! contacts' own trapezoid, `W_f = Σ_n (Δt/2)(−R_n − R_{n+1})·P v_{n+½}`
//! ([`DrivenMotion::contact_work`]; the drift velocity is uniform over the wall, so it
//! equals the sum of the contacts' bookings to round-off). [`crate::Energy`] then
//! carries the prescribed part only in [`crate::Energy::wall_work`] (`W_wall − W_f`),
//! and `K` ([`crate::Energy::wall_kinetic`]), `U_g`
//! ([`crate::Energy::wall_gravitational`]) and `W_a`
//! ([`crate::Energy::wall_applied_work`]): its total
//! `E_bodies − (W_wall − W_f) + K + U_g − W_a`, the energy of bodies and walls less
//! what the prescribed motions and applied forces put in, stays constant up to the
//! integration error of velocity Verlet, as for the bodies alone.
//!
//! # Free spin
//!
//! A drum ([`crate::wall::CylinderWall`], axis `â`, centre `p`) may roll freely instead
//! of spinning as prescribed ([`DrivenMotion::with_free_spin`]): its spin `Ω` about
//! `â` obeys `I Ω̇ = τ`, with `τ = â·Σ_c [(y_c − p) × (−F_c) − M_{r,c}]` the axial
//! torque of its contacts on it (`y_c` the contact point on the drum surface, `F_c`
//! the contact force on the body, `M_{r,c}` the rolling-resistance torque on the
//! body), summed in contact-list order. The spin takes the same velocity Verlet
//! kicks as the free translation, and the contacts see the drum surface turning at
//! `Ω_{n+½}` over the drift. The energy account adds `IΩ²/2` to
//! [`DrivenMotion::kinetic`] and the contacts' work through the spin,
//! `Σ_n (Δt/2)(−τ_n − τ_{n+1}) Ω_{n+½}`, to [`DrivenMotion::contact_work`].
//! The critical step of the spin, `2/√(Σ_c k_{t,c} R²/I)`, joins the driven walls'.

use crate::error::{DemError, Result, finite_vec, positive};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// How a wall moves.
// A scene has a handful of walls: the size of the driven variant costs nothing, and
// boxing it would make the motion a heap object for no gain.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub enum WallMotion {
    /// With the velocity and spin set on the wall.
    #[default]
    Kinematic,
    /// Free along some axes under forces ([`DrivenMotion`]).
    Driven(DrivenMotion),
}

/// Force-driven translation along chosen world axes (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DrivenMotion {
    mass: f64,
    free: [bool; 3],
    force: Vector3<f64>,
    gravity: bool,
    /// Velocity on the free axes at the last full step (`v_n`), m/s.
    velocity: Vector3<f64>,
    /// Force on the free axes at the last evaluation (`F_n`), N.
    total: Vector3<f64>,
    /// Sum of the contact reactions on the wall at the last evaluation, N.
    reaction: Vector3<f64>,
    /// Work of the applied force so far, J.
    applied_work: f64,
    /// Work done on the bodies by the contacts through the free motion so far, J.
    #[serde(default)]
    contact_work: f64,
    /// Sum of the scripted moves of the wall (m, [`crate::World::move_wall`]): the
    /// gravitational potential is measured along the wall's own path, without them.
    #[serde(default)]
    moved: Vector3<f64>,
    /// Free spin of a drum about its own axis, when on ([`DrivenMotion::with_free_spin`]).
    #[serde(default)]
    spin: Option<FreeSpin>,
    /// Viscous damping `c` of the free translation, N·s/m ([`DrivenMotion::with_damping`]).
    #[serde(default)]
    damping: f64,
    /// The damper's force at the last evaluation, `−c P v_{n+½}`, N.
    #[serde(default)]
    damper: Vector3<f64>,
}

/// The free spin of a drum about its own axis `â` under the axial torque of its
/// contacts (module docs, "Free spin").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FreeSpin {
    /// Moment of inertia about the axis, kg·m².
    inertia: f64,
    /// Spin `Ω` at the last full step, rad/s.
    omega: f64,
    /// Axial torque of the contacts on the drum at the last evaluation, N·m.
    torque: f64,
    /// Work done on the bodies by the contacts through the free spin so far, J.
    contact_work: f64,
}

impl DrivenMotion {
    /// A wall of mass `mass` (kg, finite, > 0) free to translate along the world axes
    /// marked in `free` (`[x, y, z]`, at least one), feeling gravity, with no applied
    /// force. Its initial velocity on the free axes is the wall's own.
    pub fn new(mass: f64, free: [bool; 3]) -> Result<DrivenMotion> {
        let mass = positive("motion.mass", mass)?;
        if !free.iter().any(|&f| f) {
            return Err(DemError::InvalidParameter {
                field: "motion.free_axes",
                value: 0.0,
                reason: "at least one axis must be free",
            });
        }
        Ok(DrivenMotion {
            mass,
            free,
            force: Vector3::zeros(),
            gravity: true,
            velocity: Vector3::zeros(),
            total: Vector3::zeros(),
            reaction: Vector3::zeros(),
            applied_work: 0.0,
            contact_work: 0.0,
            moved: Vector3::zeros(),
            spin: None,
            damping: 0.0,
            damper: Vector3::zeros(),
        })
    }

    /// The same with a viscous damper on the free axes, `F_d = −c P v` (N; `c` in N·s/m,
    /// finite, ≥ 0; 0 by default): a roller's suspension, which keeps a heavy drum from
    /// ringing on contacts whose dashpots are sized by light bodies. The damper's force
    /// enters `F` of the kicks with the drift velocity `v_{n+½}` of the step before (as the
    /// contact dashpots take theirs), and its work is booked with the applied force's in
    /// [`DrivenMotion::applied_work`] (negative: dissipated). Explicit, so stable while
    /// `c Δt / M < 2` (the engine checks nothing: with `c = M/τ` this is `Δt < 2τ`).
    pub fn with_damping(mut self, c: f64) -> Result<DrivenMotion> {
        if !(c.is_finite() && c >= 0.0) {
            return Err(DemError::InvalidParameter {
                field: "motion.damping",
                value: c,
                reason: "must be finite and >= 0 (N s/m)",
            });
        }
        self.damping = c;
        Ok(self)
    }

    /// Viscous damping of the free axes, N·s/m.
    pub fn damping(&self) -> f64 {
        self.damping
    }

    /// Free along `z` only (a roller pressing down under its weight).
    pub fn vertical(mass: f64) -> Result<DrivenMotion> {
        DrivenMotion::new(mass, [false, false, true])
    }

    /// The same with a constant applied force `f` (N, world frame; only its free
    /// components act).
    pub fn with_force(mut self, f: Vector3<f64>) -> Result<DrivenMotion> {
        self.force = finite_vec("motion.force", &f)?;
        Ok(self)
    }

    /// Whether the wall feels gravity `M g` (default: yes).
    pub fn with_gravity(mut self, on: bool) -> DrivenMotion {
        self.gravity = on;
        self
    }

    /// Mass, kg.
    pub fn mass(&self) -> f64 {
        self.mass
    }
    /// Free axes `[x, y, z]`.
    pub fn free_axes(&self) -> [bool; 3] {
        self.free
    }
    /// Applied force, N.
    pub fn force(&self) -> Vector3<f64> {
        self.force
    }
    /// The same with the spin free: a drum ([`crate::wall::CylinderWall`]) of moment of
    /// inertia `inertia` (kg·m², finite, > 0) about its axis rolls under the axial
    /// torque of its contacts, starting from the spin set on the wall, instead of
    /// spinning as prescribed (module docs, "Free spin"; a solid steel drum of mass
    /// `M` and radius `R` has `I = M R²/2`). Other wall kinds refuse it when added.
    pub fn with_free_spin(mut self, inertia: f64) -> Result<DrivenMotion> {
        let inertia = positive("motion.spin_inertia", inertia)?;
        self.spin = Some(FreeSpin {
            inertia,
            omega: 0.0,
            torque: 0.0,
            contact_work: 0.0,
        });
        Ok(self)
    }

    /// Whether the spin is free ([`DrivenMotion::with_free_spin`]).
    pub fn free_spin(&self) -> bool {
        self.spin.is_some()
    }
    /// Moment of inertia of the free spin, kg·m² (`None` when the spin is prescribed).
    pub fn spin_inertia(&self) -> Option<f64> {
        self.spin.map(|s| s.inertia)
    }
    /// Free spin at the last full step, rad/s (`None` when the spin is prescribed).
    pub fn spin(&self) -> Option<f64> {
        self.spin.map(|s| s.omega)
    }
    /// Axial torque of the contacts on the drum at the last evaluation, N·m (`None`
    /// when the spin is prescribed).
    pub fn spin_torque(&self) -> Option<f64> {
        self.spin.map(|s| s.torque)
    }

    /// Takes the wall's current spin (rad/s) as the free spin's start.
    pub(crate) fn start_spin(&mut self, omega: f64) {
        if let Some(s) = &mut self.spin {
            s.omega = omega;
        }
    }

    /// First half kick of the free spin, `Ω_{n+½} = Ω_n + (Δt/2I) τ_n`; returns the
    /// spin the drum turns at over the drift (`None` when prescribed).
    pub(crate) fn kick_drift_spin(&mut self, dt: f64) -> Option<f64> {
        let s = self.spin.as_mut()?;
        s.omega += s.torque * (0.5 * dt / s.inertia);
        Some(s.omega)
    }

    /// Sets the axial torque of this evaluation (N·m); after a drift of `dt` (s; 0 when
    /// priming) books the contacts' work through the free spin (trapezoid).
    pub(crate) fn evaluate_spin(&mut self, torque: f64, dt: f64) {
        if let Some(s) = &mut self.spin {
            s.contact_work -= 0.5 * dt * (s.torque + torque) * s.omega;
            s.torque = torque;
        }
    }

    /// Sets the applied force (N, finite).
    pub(crate) fn set_force(&mut self, f: &Vector3<f64>) -> Result<()> {
        self.force = finite_vec("motion.force", f)?;
        Ok(())
    }

    /// Whether gravity acts on the wall.
    pub fn gravity(&self) -> bool {
        self.gravity
    }
    /// Velocity on the free axes at the last full step, m/s (zero on the others).
    pub fn velocity(&self) -> Vector3<f64> {
        self.velocity
    }
    /// Sum of the contact reactions on the wall at the last evaluation (all three
    /// components), N.
    pub fn reaction(&self) -> Vector3<f64> {
        self.reaction
    }
    /// Work done by the applied force and the damper so far, J.
    pub fn applied_work(&self) -> f64 {
        self.applied_work
    }
    /// Work done on the bodies by the wall's contacts through its free motion so far,
    /// `W_f = Σ_n (Δt/2)(−R_n − R_{n+1})·P v_{n+½}`, J (the free part of the wall work
    /// its contacts book).
    pub fn contact_work(&self) -> f64 {
        self.contact_work + self.spin.map_or(0.0, |s| s.contact_work)
    }
    /// Kinetic energy of the free motion `M|P v|²/2` (plus `IΩ²/2` of a free spin), J.
    pub fn kinetic(&self) -> f64 {
        0.5 * self.mass * self.velocity.norm_squared()
            + self
                .spin
                .map_or(0.0, |s| 0.5 * s.inertia * s.omega * s.omega)
    }
    /// Gravitational potential `−M g·P (x − x_s)` of the wall at reference point `x`
    /// (m), J, with `x_s` the sum of its scripted moves (zero unless
    /// [`crate::World::move_wall`] moved it: a move at once does no work).
    pub fn potential(&self, g: &Vector3<f64>, x: &Vector3<f64>) -> f64 {
        if self.gravity {
            -self.mass * self.project(g).dot(&(x - self.moved))
        } else {
            0.0
        }
    }

    /// Books a scripted move by `d` (m): the potential does not change through it.
    pub(crate) fn record_move(&mut self, d: &Vector3<f64>) {
        self.moved += d;
    }

    /// Measures the potential from `x` (m) from now on (a motion given mid-run).
    pub(crate) fn zero_potential_at(&mut self, x: &Vector3<f64>) {
        self.moved = *x;
    }

    /// `P v`: the free components of `v`.
    pub fn project(&self, v: &Vector3<f64>) -> Vector3<f64> {
        Vector3::from_fn(|k, _| if self.free[k] { v[k] } else { 0.0 })
    }

    /// Takes the wall's current velocity as the initial free velocity.
    pub(crate) fn start(&mut self, wall_velocity: &Vector3<f64>) {
        self.velocity = self.project(wall_velocity);
    }

    /// First half kick `v_{n+½} = v_n + (Δt/2M) F_n`; books the applied work of the
    /// drift and returns the wall's drift velocity: `v_{n+½}` on the free axes,
    /// `prescribed` on the others.
    pub(crate) fn kick_drift(&mut self, dt: f64, prescribed: &Vector3<f64>) -> Vector3<f64> {
        self.velocity += self.total * (0.5 * dt / self.mass);
        self.applied_work += self
            .project(&(self.force + self.damper))
            .dot(&self.velocity)
            * dt;
        Vector3::from_fn(|k, _| {
            if self.free[k] {
                self.velocity[k]
            } else {
                prescribed[k]
            }
        })
    }

    /// Sets the force `F_{n+1}` of this evaluation from the contact reaction `reaction`
    /// (N) and gravity `g` (m/s²); after a drift of `dt` (s; 0 when priming), books the
    /// contacts' work through the free motion (trapezoid, as the contacts book theirs).
    pub(crate) fn evaluate(&mut self, reaction: &Vector3<f64>, g: &Vector3<f64>, dt: f64) {
        self.contact_work -= 0.5 * dt * (self.reaction + reaction).dot(&self.velocity);
        self.reaction = *reaction;
        let weight = if self.gravity {
            g * self.mass
        } else {
            Vector3::zeros()
        };
        // The damper acts on the drift velocity of the step just taken (v_{n+½}); when
        // priming (dt = 0) it keeps its force.
        if dt > 0.0 {
            self.damper = -self.project(&self.velocity) * self.damping;
        }
        self.total = self.project(&(self.force + self.damper + weight + reaction));
    }

    /// Second half kick `v_{n+1} = v_{n+½} + (Δt/2M) F_{n+1}`.
    pub(crate) fn kick(&mut self, dt: f64) {
        self.velocity += self.total * (0.5 * dt / self.mass);
        if let Some(s) = &mut self.spin {
            s.omega += s.torque * (0.5 * dt / s.inertia);
        }
    }

    /// Whether the motion's numbers are finite.
    pub(crate) fn finite(&self) -> bool {
        self.velocity
            .iter()
            .chain(self.total.iter())
            .all(|c| c.is_finite())
            && self
                .spin
                .is_none_or(|s| s.omega.is_finite() && s.torque.is_finite())
    }
}
