//! Eqs. (7)–(8) and Table 2: the internal friction angle of the mortar bond, and its
//! Mohr–Coulomb shear strength.
//!
//! Zhou et al. (2018), after Hopkins et al. (temperature) and Tinoco et al. (air voids):
//!
//! ```text
//! φ_t = 20.7 + 6.792/T_F + 494.466/T_F²     (7)  degrees, T_F = 1.8·T + 32 in °F
//! φ   = γ_nc(n_c) · φ_t                      (8)  γ_nc from Table 2, linear between
//! τ_c = c + σ·tan φ                                Mohr–Coulomb, σ > 0 in compression
//! ```
//!
//! # Validity of eq. (7)
//! Eq. (7) has a pole at `T_F = 0`, i.e. `T = −17.78 °C`, and climbs steeply before it
//! (23.7° at −10 °C, 41.8° at −15 °C, ∞ at −17.78 °C). A DEM run must never see that, so
//! [`HopkinsFriction`] carries a validity range, default **−10 °C to 200 °C**, and refuses
//! any temperature outside it with [`MortarError::TemperatureOutOfRange`]. The lower end
//! keeps 7.8 K from the pole where φ_t is still within 14 % of its 20 °C value; the upper
//! end lies above the highest mixing temperatures of asphalt (≈180 °C for modified
//! binders), beyond which the binder oxidises and no law of the paper was measured. The
//! range is a parameter; it must stay above the pole.
//!
//! # Cohesion
//! The paper uses Mohr–Coulomb but gives no cohesion `c`. The default
//! [`CohesionLaw::MohrCoulombTension`] sets `c` so that the Mohr–Coulomb envelope's own
//! uniaxial tensile strength `σ_t = 2c·cos φ/(1 + sin φ)` equals the bond's effective
//! tensile strength σ̄_c of eq. (5):
//!
//! ```text
//! c = σ̄_c · (1 + sin φ) / (2 cos φ)
//! ```
//!
//! so the tension cut-off and the shear envelope meet and no strength is invented: `c`
//! follows the temperature through σ̄_c (at φ = 20.8°, c = 0.73·σ̄_c; at φ = 0, Tresca's
//! c = σ̄_c/2). Potyondy & Cundall (2004) set the bonded-particle cohesion equal to the
//! tensile strength for rock, a comparable order; [`CohesionLaw::RatioOfTensile`] gives
//! that, and [`CohesionLaw::Constant`] a fixed value.

use crate::error::{MortarError, Result, finite, input, temperature};
use serde::{Deserialize, Serialize};

/// `T` at the pole of eq. (7), where `1.8·T + 32 = 0`, in °C.
pub const HOPKINS_POLE_C: f64 = -160.0 / 9.0;

/// A closed temperature interval `[min_c, max_c]` in °C.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TemperatureRange {
    /// Lowest valid temperature, °C.
    pub min_c: f64,
    /// Highest valid temperature, °C.
    pub max_c: f64,
}

impl TemperatureRange {
    /// Whether `temperature_c` lies in the closed interval (false for NaN).
    pub fn contains(&self, temperature_c: f64) -> bool {
        temperature_c >= self.min_c && temperature_c <= self.max_c
    }
}

/// Eq. (7), Hopkins et al.: `φ_t = a + b/T_F + c/T_F²` in degrees, `T_F = 1.8·T + 32`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HopkinsFriction {
    /// Constant term, degrees (paper: 20.7).
    pub a_deg: f64,
    /// Coefficient of `1/T_F`, degree·°F (paper: 6.792).
    pub b_deg_f: f64,
    /// Coefficient of `1/T_F²`, degree·°F² (paper: 494.466).
    pub c_deg_f2: f64,
    /// Temperatures at which the law is evaluated; others are refused (module docs).
    pub valid: TemperatureRange,
}

impl Default for HopkinsFriction {
    /// Eq. (7) of the paper, valid from −10 °C to 200 °C.
    fn default() -> Self {
        HopkinsFriction {
            a_deg: 20.7,
            b_deg_f: 6.792,
            c_deg_f2: 494.466,
            valid: TemperatureRange {
                min_c: -10.0,
                max_c: 200.0,
            },
        }
    }
}

impl HopkinsFriction {
    const LAW: &'static str = "eq. (7), Hopkins friction angle";

    /// Validates the coefficients and that the range is ordered and above the pole.
    pub fn validate(&self) -> Result<()> {
        finite("friction.a_deg", self.a_deg)?;
        finite("friction.b_deg_f", self.b_deg_f)?;
        finite("friction.c_deg_f2", self.c_deg_f2)?;
        finite("friction.valid.min_c", self.valid.min_c)?;
        finite("friction.valid.max_c", self.valid.max_c)?;
        if self.valid.min_c <= HOPKINS_POLE_C {
            return Err(MortarError::InvalidParameter {
                field: "friction.valid.min_c",
                value: self.valid.min_c,
                reason: "must lie above the pole of eq. (7) at -17.78 °C",
            });
        }
        if self.valid.max_c <= self.valid.min_c {
            return Err(MortarError::InvalidParameter {
                field: "friction.valid.max_c",
                value: self.valid.max_c,
                reason: "must be greater than friction.valid.min_c",
            });
        }
        Ok(())
    }

    /// Eq. (7): the temperature-only friction angle `φ_t` at `temperature_c` (°C), in
    /// degrees; refuses temperatures outside [`HopkinsFriction::valid`].
    pub fn angle_deg(&self, temperature_c: f64) -> Result<f64> {
        let t = temperature(temperature_c)?;
        if !self.valid.contains(t) {
            return Err(MortarError::TemperatureOutOfRange {
                temperature_c: t,
                min_c: self.valid.min_c,
                max_c: self.valid.max_c,
                law: Self::LAW,
            });
        }
        // eq. (7): Hopkins et al. fitted in °F
        let tf = 1.8 * t + 32.0;
        Ok(self.a_deg + self.b_deg_f / tf + self.c_deg_f2 / (tf * tf))
    }
}

/// Eq. (8), Table 2: the coordination factor `γ_nc` at `n_c = 0, 1, …, 10`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoordinationFactor {
    /// `γ_nc` at coordination numbers 0 to 10 (dimensionless, each in `[0, 1]`).
    pub table: [f64; 11],
}

/// Table 2 of the paper: `γ_nc` at `n_c = 0 … 10`.
pub const TABLE2_GAMMA_NC: [f64; 11] = [
    0.000, 0.543, 0.826, 0.913, 0.946, 0.961, 0.967, 0.978, 0.989, 0.996, 1.000,
];

/// Table 2 of the paper (Tinoco et al.): air-void contents (fraction) of the measured
/// friction angles [`TABLE2_FRICTION_DEG`], in the paper's (descending) order.
pub const TABLE2_AIR_VOIDS: [f64; 8] = [0.22, 0.215, 0.21, 0.205, 0.20, 0.19, 0.18, 0.17];

/// Table 2 of the paper (Tinoco et al.): internal friction angle (degrees) at the air
/// voids of [`TABLE2_AIR_VOIDS`].
pub const TABLE2_FRICTION_DEG: [f64; 8] = [47.5, 51.0, 52.0, 52.5, 52.7, 53.0, 53.4, 53.5];

impl Default for CoordinationFactor {
    /// Table 2 of the paper.
    fn default() -> Self {
        CoordinationFactor {
            table: TABLE2_GAMMA_NC,
        }
    }
}

impl CoordinationFactor {
    /// Validates that every entry is finite and in `[0, 1]` (a reduction factor).
    pub fn validate(&self) -> Result<()> {
        const FIELDS: [&str; 11] = [
            "coordination_factor.table[0]",
            "coordination_factor.table[1]",
            "coordination_factor.table[2]",
            "coordination_factor.table[3]",
            "coordination_factor.table[4]",
            "coordination_factor.table[5]",
            "coordination_factor.table[6]",
            "coordination_factor.table[7]",
            "coordination_factor.table[8]",
            "coordination_factor.table[9]",
            "coordination_factor.table[10]",
        ];
        for (field, &g) in FIELDS.iter().zip(&self.table) {
            if !(g.is_finite() && (0.0..=1.0).contains(&g)) {
                return Err(MortarError::InvalidParameter {
                    field,
                    value: g,
                    reason: "must be finite and in [0, 1]",
                });
            }
        }
        Ok(())
    }

    /// Eq. (8): `γ_nc` at coordination number `coordination` (≥ 0, real-valued so that a
    /// bond may use the mean of its two particles), linear between the integers of
    /// Table 2 and equal to the last entry (1.000) above 10.
    pub fn factor(&self, coordination: f64) -> Result<f64> {
        let nc = input("coordination", coordination, false)?;
        if nc >= 10.0 {
            return Ok(self.table[10]);
        }
        // 0 <= nc < 10, so the floor indexes 0..=9
        let i = nc.floor() as usize;
        let w = nc - i as f64;
        Ok(self.table[i] + w * (self.table[i + 1] - self.table[i]))
    }
}

/// Table 2 data as a law: the measured friction angle (degrees) at an air-void fraction
/// in `[0.17, 0.22]`, linear between the measured points; refused outside the data.
pub fn table2_friction_deg(air_voids: f64) -> Result<f64> {
    if !(air_voids.is_finite() && (0.17..=0.22).contains(&air_voids)) {
        return Err(MortarError::InvalidInput {
            name: "air_voids",
            value: air_voids,
            reason: "must lie within Table 2's data, 0.17 to 0.22",
        });
    }
    // TABLE2_AIR_VOIDS descends; find the segment [k, k+1] with v[k] >= n >= v[k+1]
    let v = &TABLE2_AIR_VOIDS;
    let k = (0..v.len() - 1)
        .find(|&k| air_voids <= v[k] && air_voids >= v[k + 1])
        .unwrap_or(v.len() - 2);
    let w = (v[k] - air_voids) / (v[k] - v[k + 1]);
    Ok(TABLE2_FRICTION_DEG[k] + w * (TABLE2_FRICTION_DEG[k + 1] - TABLE2_FRICTION_DEG[k]))
}

/// How the Mohr–Coulomb cohesion `c` of a bond is set (module docs give the reasons).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum CohesionLaw {
    /// `c = σ̄_c·(1 + sin φ)/(2 cos φ)`: the envelope's uniaxial tensile strength equals
    /// the effective tensile strength (default).
    MohrCoulombTension,
    /// `c = ratio·σ̄_c` (Potyondy & Cundall 2004 use `ratio = 1` for rock).
    RatioOfTensile {
        /// The ratio `c/σ̄_c` (dimensionless, ≥ 0).
        ratio: f64,
    },
    /// A fixed cohesion, independent of temperature.
    Constant {
        /// Cohesion in Pa (≥ 0).
        cohesion: f64,
    },
}

impl Default for CohesionLaw {
    /// [`CohesionLaw::MohrCoulombTension`].
    fn default() -> Self {
        CohesionLaw::MohrCoulombTension
    }
}

impl CohesionLaw {
    /// Validates the ratio or constant (finite, ≥ 0).
    pub fn validate(&self) -> Result<()> {
        match *self {
            CohesionLaw::MohrCoulombTension => Ok(()),
            CohesionLaw::RatioOfTensile { ratio } => {
                crate::error::non_negative("cohesion.ratio", ratio).map(|_| ())
            }
            CohesionLaw::Constant { cohesion } => {
                crate::error::non_negative("cohesion.cohesion", cohesion).map(|_| ())
            }
        }
    }

    /// The cohesion in Pa for effective tensile strength `effective_strength` (Pa) and
    /// friction angle `friction_angle` (rad, in `[0, π/2)`).
    pub fn cohesion(&self, effective_strength: f64, friction_angle: f64) -> Result<f64> {
        let st = input("effective_strength", effective_strength, false)?;
        let phi = friction_angle_input(friction_angle)?;
        Ok(match *self {
            CohesionLaw::MohrCoulombTension => st * (1.0 + phi.sin()) / (2.0 * phi.cos()),
            CohesionLaw::RatioOfTensile { ratio } => ratio * st,
            CohesionLaw::Constant { cohesion } => cohesion,
        })
    }
}

/// Checks a friction angle argument: finite, in `[0, π/2)` rad.
fn friction_angle_input(friction_angle: f64) -> Result<f64> {
    let phi = input("friction_angle", friction_angle, false)?;
    if phi >= std::f64::consts::FRAC_PI_2 {
        return Err(MortarError::InvalidInput {
            name: "friction_angle",
            value: phi,
            reason: "must be below 90° (π/2 rad)",
        });
    }
    Ok(phi)
}

/// Mohr–Coulomb shear strength `τ_c = c + σ·tan φ` in Pa.
///
/// `cohesion` c in Pa (≥ 0), `compressive_stress` σ in Pa, **positive in compression**
/// (tension lowers the strength), `friction_angle` φ in rad. Where tension exceeds
/// `c/tan φ`, the envelope has no shear strength left and 0 is returned (the bond has
/// then failed in tension first).
pub fn shear_strength(cohesion: f64, compressive_stress: f64, friction_angle: f64) -> Result<f64> {
    let c = input("cohesion", cohesion, false)?;
    if !compressive_stress.is_finite() {
        return Err(MortarError::InvalidInput {
            name: "compressive_stress",
            value: compressive_stress,
            reason: "must be finite",
        });
    }
    let phi = friction_angle_input(friction_angle)?;
    Ok((c + compressive_stress * phi.tan()).max(0.0))
}
