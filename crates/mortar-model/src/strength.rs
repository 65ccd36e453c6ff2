//! Eqs. (4)–(6): tensile strength, critical strain and the effective strength of a bond.
//!
//! Zhou et al. (2018):
//!
//! ```text
//! σ_c  = σ0 · exp(−β·T)            (4)  tensile strength of the mortar
//! σ̄_c = min(σ_c, ε̄_r · E*)        (5)  effective strength of the bond
//! ε̄_r = 0.017 · exp(−0.018·T)      (6)  critical strain
//! ```
//!
//! # The defaults of σ0 and β
//! The paper does not print σ0 and β. Its Table 3 gives the effective strength as
//! `232.29·e^(−0.153·T)` MPa, which is exactly `ε̄_r·E*`: `0.017 × 13 664 = 232.288` and
//! `0.018 + 0.135 = 0.153`. So in the paper the strain limit always governed and σ_c
//! never did. We default `σ0 = 232.288 MPa` and `β = 0.153 /°C`, the one choice of an
//! exponential eq. (4) that reproduces Table 3 at every temperature without inventing a
//! strength curve (the stress curve coincides with the strain curve; the minimum is
//! Table 3's). Set your own σ0, β (e.g. from direct-tension tests of your mortar) and
//! eq. (5) picks whichever limit is lower; [`StrengthLimit`] says which.

use crate::error::{Result, input};
use serde::{Deserialize, Serialize};

/// Eq. (4): `σ_c(T) = sigma0·exp(−beta·T)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TensileStrengthLaw {
    /// `σ0`: tensile strength extrapolated to 0 °C, Pa (default 232.288 MPa; see the
    /// module docs).
    pub sigma0: f64,
    /// `β`: decay rate with temperature, 1/°C (default 0.153).
    pub beta_per_c: f64,
}

impl Default for TensileStrengthLaw {
    /// The defaults that reproduce Table 3's effective strength (module docs).
    fn default() -> Self {
        TensileStrengthLaw {
            sigma0: 232.288e6,
            beta_per_c: 0.153,
        }
    }
}

impl TensileStrengthLaw {
    /// Validates: `sigma0 > 0`, `beta_per_c` finite.
    pub fn validate(&self) -> Result<()> {
        crate::decay::validate(
            "tensile_strength.sigma0",
            self.sigma0,
            "tensile_strength.beta_per_c",
            self.beta_per_c,
        )
    }

    /// Eq. (4): tensile strength `σ_c` at `temperature_c` (°C), in Pa.
    pub fn strength(&self, temperature_c: f64) -> Result<f64> {
        crate::decay::eval(self.sigma0, self.beta_per_c, temperature_c)
    }
}

/// Eq. (6): `ε̄_r(T) = eps0·exp(−decay·T)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CriticalStrainLaw {
    /// Critical strain extrapolated to 0 °C (dimensionless; paper: 0.017).
    pub eps0: f64,
    /// Decay rate with temperature, 1/°C (paper: 0.018).
    pub decay_per_c: f64,
}

impl Default for CriticalStrainLaw {
    /// Eq. (6) of the paper.
    fn default() -> Self {
        CriticalStrainLaw {
            eps0: 0.017,
            decay_per_c: 0.018,
        }
    }
}

impl CriticalStrainLaw {
    /// Validates: `eps0 > 0`, `decay_per_c` finite.
    pub fn validate(&self) -> Result<()> {
        crate::decay::validate(
            "critical_strain.eps0",
            self.eps0,
            "critical_strain.decay_per_c",
            self.decay_per_c,
        )
    }

    /// Eq. (6): critical strain `ε̄_r` at `temperature_c` (°C), dimensionless.
    pub fn strain(&self, temperature_c: f64) -> Result<f64> {
        crate::decay::eval(self.eps0, self.decay_per_c, temperature_c)
    }
}

/// Which limit of eq. (5) sets the effective strength.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StrengthLimit {
    /// The tensile strength σ_c of eq. (4) is lower.
    Stress,
    /// The critical strain times the modulus, `ε̄_r·E*`, is lower or equal (ties, as
    /// with the default coefficients, count as strain-governed: Table 3's reading).
    Strain,
}

/// Eq. (5): effective strength `σ̄_c = min(σ_c, ε̄_r·E*)` in Pa, and which limit governs.
///
/// `tensile_strength` σ_c and `modulus` E* in Pa, `critical_strain` ε̄_r dimensionless;
/// all finite and `>= 0`. The stress limit governs only when it is lower by more than a
/// relative 1e-12, so that coincident curves (the defaults) do not flip on round-off.
pub fn effective_strength(
    tensile_strength: f64,
    critical_strain: f64,
    modulus: f64,
) -> Result<(f64, StrengthLimit)> {
    let sc = input("tensile_strength", tensile_strength, false)?;
    let er = input("critical_strain", critical_strain, false)?;
    let e = input("modulus", modulus, false)?;
    let strain_limit = er * e;
    if sc < strain_limit * (1.0 - 1e-12) {
        Ok((sc, StrengthLimit::Stress))
    } else {
        Ok((strain_limit, StrengthLimit::Strain))
    }
}
