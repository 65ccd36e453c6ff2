//! Linear spring–dashpot (Kelvin–Voigt) contact with an incremental tangential spring.
//!
//! Normal force (Cundall & Strack 1979), repulsive positive:
//!
//! `F_n = k_n·δ + γ_n·δ̇`,  `γ_n = 2ζ·√(k_n m*)`,  `ζ = −ln e/√(π² + ln² e)`,
//!
//! the damping ratio of a linear oscillator whose restitution is exactly `e` (the force
//! is not clipped at the end of the contact, as in LIGGGHTS's default `limitForce off`,
//! so the relation is exact). Tangential: `F_s ← R·F_s + k_t·v_t·Δt`, dashpot
//! `γ_t = γ_n`·`√(k_t/k_n)` (equal to `γ_n` for `k_t = k_n`), Coulomb cap
//! `|F_t| ≤ μ·F_n` (shared kernel, [`crate::contact`]).
//!
//! The stiffness is either given ([`LinearStiffness::Fixed`]) or derived from the
//! materials as LIGGGHTS's `model hooke` does ([`LinearStiffness::Hooke`];
//! LIGGGHTS-PUBLIC 3.8 `doc/gran_model_hooke.html`):
//!
//! `k_n = (16/15)·√R*·E*·(15 m* V_c²/(16 √R* E*))^{1/5}`,  `k_t = k_n`,
//!
//! i.e. the secant stiffness of a Hertz impact at the characteristic speed `V_c`.
//!
//! Elastic energy `k_n δ²/2 + |F_s|²/(2k_t)`. Critical step of one contact (central
//! difference with a dashpot; e.g. Belytschko, Liu & Moran 2000, §6.3):
//! `Δt_c = (2/ω)·(√(1 + ζ²) − ζ)`, `ω = √(k_n/m*)`. In an assembly the engine bounds
//! the highest frequency per body (Gershgorin) instead:
//! `ω²_max ≤ max_i Σ_c k_c·(1/m_i + 1/√(m_i m_j))`, over the listed contacts of `i`
//! (a wall contributes `k_c/m_i`); for one pair of equal spheres both agree.

use super::{Coefficients, ContactLaw, PairProperties};
use crate::error::{Result, positive};
use serde::{Deserialize, Serialize};

/// Where the linear stiffness comes from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum LinearStiffness {
    /// Given stiffnesses, N/m.
    Fixed {
        /// Normal stiffness `k_n`, N/m.
        normal: f64,
        /// Tangential stiffness `k_t`, N/m.
        tangential: f64,
    },
    /// LIGGGHTS `model hooke`: from `E*`, `R*`, `m*` and a characteristic speed.
    Hooke {
        /// Characteristic impact speed `V_c`, m/s.
        characteristic_velocity: f64,
    },
}

/// The linear spring–dashpot law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinearSpringDashpot {
    /// The stiffness rule.
    pub stiffness: LinearStiffness,
    /// Whether the tangential dashpot is active (LIGGGHTS default: on).
    pub tangential_damping: bool,
}

impl LinearSpringDashpot {
    /// A law with fixed stiffnesses `kn`, `kt` (N/m, > 0).
    pub fn fixed(kn: f64, kt: f64) -> Result<LinearSpringDashpot> {
        Ok(LinearSpringDashpot {
            stiffness: LinearStiffness::Fixed {
                normal: positive("linear.normal_stiffness", kn)?,
                tangential: positive("linear.tangential_stiffness", kt)?,
            },
            tangential_damping: true,
        })
    }

    /// LIGGGHTS `model hooke` stiffness at characteristic speed `v_c` (m/s, > 0).
    pub fn hooke(v_c: f64) -> Result<LinearSpringDashpot> {
        Ok(LinearSpringDashpot {
            stiffness: LinearStiffness::Hooke {
                characteristic_velocity: positive("linear.characteristic_velocity", v_c)?,
            },
            tangential_damping: true,
        })
    }
}

impl ContactLaw for LinearSpringDashpot {
    fn coefficients(&self, p: &PairProperties) -> Coefficients {
        let (kn, kt) = match self.stiffness {
            LinearStiffness::Fixed { normal, tangential } => (normal, tangential),
            LinearStiffness::Hooke {
                characteristic_velocity: vc,
            } => {
                let sr = p.radius_eff.sqrt();
                let y = p.pair.effective_modulus;
                let kn = 16.0 / 15.0
                    * sr
                    * y
                    * (15.0 * p.mass_eff * vc * vc / (16.0 * sr * y)).powf(0.2);
                (kn, kn)
            }
        };
        let zeta = p.pair.linear_damping_ratio;
        let gn = 2.0 * zeta * (kn * p.mass_eff).sqrt();
        let gt = if self.tangential_damping {
            2.0 * zeta * (kt * p.mass_eff).sqrt()
        } else {
            0.0
        };
        let omega = (kn / p.mass_eff).sqrt();
        Coefficients {
            kn,
            kt,
            gn,
            gt,
            friction: p.pair.friction,
            rolling_friction: p.pair.rolling_friction,
            radius_eff: p.radius_eff,
            critical_dt: 2.0 / omega * ((1.0 + zeta * zeta).sqrt() - zeta),
        }
    }

    #[inline(always)]
    fn normal(&self, c: &Coefficients, overlap: f64, rate: f64) -> (f64, f64) {
        (c.kn * overlap, c.gn * rate)
    }

    #[inline(always)]
    fn tangential(&self, c: &Coefficients, _overlap: f64) -> (f64, f64) {
        (c.kt, c.gt)
    }

    fn normal_energy(&self, c: &Coefficients, overlap: f64) -> f64 {
        0.5 * c.kn * overlap * overlap
    }

    fn name(&self) -> &'static str {
        "linear spring-dashpot"
    }

    fn constant_stiffness(&self) -> bool {
        true
    }
}
