//! Integration: velocity Verlet (kick–drift–kick), gravity, damping, mass scaling.
//!
//! One step of length `Δt` (Swope et al. 1982; PFC and LIGGGHTS `nve/sphere`):
//!
//! 1. `v ← v + (Δt/2)·F/m̃`, `ω ← ω + (Δt/2)·T/Ĩ`;
//! 2. `x ← x + Δt·v`; walls move by their prescribed velocity;
//! 3. forces `F(x, v)`, torques `T` from contacts, gravity `m g`, damping;
//! 4. `v ← v + (Δt/2)·F/m̃`, `ω ← ω + (Δt/2)·T/Ĩ`.
//!
//! The inertial mass is `m̃ = s·m` and `Ĩ = s·I` with the mass-scaling factor `s`
//! ([`crate::World::set_mass_scale`], default 1, reported by
//! [`crate::World::summary`]): scaling by `s` raises every critical step by `√s` and
//! slows the dynamics by the same factor; gravity still acts on the physical mass `m`.
//!
//! Damping ([`Damping`]), both off by default:
//! - local (Cundall 1987; PFC `damp`, LIGGGHTS/Aspherix Cundall damping), per degree of
//!   freedom `F_d,k = −α·|F_k|·sign(v_k)`, `T_d,k = −α·|T_k|·sign(ω_k)`, `0 ≤ α < 1`;
//! - global viscous, `F_d = −c·m̃·v`, `T_d = −c·Ĩ·ω`, `c` in 1/s.
//!
//! The velocities used by damping are the half-step ones of stage 3.

pub mod rotation;
use crate::error::{Result, in_range, non_negative};
use serde::{Deserialize, Serialize};

/// Damping options (both zero by default).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Damping {
    /// Local (Cundall) damping coefficient `α`, in [0, 1).
    pub local: f64,
    /// Global viscous damping rate `c`, 1/s.
    pub global: f64,
}

impl Damping {
    /// No damping.
    pub fn none() -> Damping {
        Damping::default()
    }
    /// Local (Cundall) damping `α` in [0, 1) and global viscous damping `c` ≥ 0 (1/s).
    pub fn new(local: f64, global: f64) -> Result<Damping> {
        Ok(Damping {
            local: in_range(
                "damping.local",
                local,
                0.0,
                1.0 - f64::EPSILON,
                "must lie in [0, 1)",
            )?,
            global: non_negative("damping.global", global)?,
        })
    }
}

/// What to do when the time step exceeds the critical step of a contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum TimeStepPolicy {
    /// Stop with [`crate::DemError::TimeStepAboveCritical`] (default).
    #[default]
    Refuse,
    /// Record a [`crate::Warning`] once and go on.
    Warn,
}

/// `sign(x)`: 1, −1, or 0 at zero (the sign local damping opposes; `f64::signum` gives
/// ±1 at ±0, which would damp a body at rest).
#[inline(always)]
pub(crate) fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}
