//! Eq. (1): air-void content as a linear function of the mean coordination number,
//! and its least-squares calibration.
//!
//! Zhou et al. (2018), eq. (1):
//!
//! ```text
//! n = n0 + A · n̄_c
//! ```
//!
//! with `n` the air-void content and `n̄_c` the mean coordination number of the coarse
//! aggregate. The paper obtains it by compressing one DEM specimen and reading `(n̄_c, n)`
//! at several stages (its Fig. 5); [`AirVoidLaw::fit`] does the same least-squares fit.
//!
//! # Units
//! Air voids are a **fraction** (0.20 is 20 %), not percent: the paper's `−2.8706` % is
//! `−0.028706` here.
//!
//! # Which coefficients are the default
//! Table 3 prints `n = −2.8706 + 28.765·n̄_c` (percent). Read literally, air voids would
//! *rise* with the number of contacts and 20 % voids would mean n̄_c ≈ 0.80, fewer than
//! one contact per stone; both contradict the paper's own procedure (compressing the
//! specimen lowers the voids while it raises the contacts, Fig. 11). With the two
//! coefficients exchanged, `n = 28.765 − 2.8706·n̄_c`, 20 % voids sit at n̄_c = 3.05 and
//! the 17–22 % of Table 2 at n̄_c = 2.35–4.10, a plausible stone-on-stone skeleton for a
//! gap-graded porous asphalt. We take the exchanged reading as the default
//! ([`AirVoidLaw::PAPER_CORRECTED`]) and keep the printed one
//! ([`AirVoidLaw::TABLE3_AS_PRINTED`]); calibrate your own with [`AirVoidLaw::fit`].

use crate::error::{MortarError, Result, finite};
use serde::{Deserialize, Serialize};

/// Eq. (1): `n = n0 + a·n̄_c` (air voids as a fraction).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AirVoidLaw {
    /// Intercept `n0`: air-void fraction at zero mean coordination (dimensionless).
    pub n0: f64,
    /// Slope `A`: change of the air-void fraction per contact (dimensionless).
    pub a: f64,
}

impl Default for AirVoidLaw {
    /// [`AirVoidLaw::PAPER_CORRECTED`].
    fn default() -> Self {
        AirVoidLaw::PAPER_CORRECTED
    }
}

/// The result of [`AirVoidLaw::fit`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AirVoidFit {
    /// The fitted law.
    pub law: AirVoidLaw,
    /// Coefficient of determination `R² = 1 − SS_res/SS_tot` (dimensionless, ≤ 1).
    pub r_squared: f64,
    /// Number of `(n̄_c, n)` pairs used.
    pub points: usize,
}

impl AirVoidLaw {
    /// Table 3 with intercept and slope exchanged: `n = 28.765 % − 2.8706 %·n̄_c` (see
    /// the module docs for why this is the default).
    pub const PAPER_CORRECTED: AirVoidLaw = AirVoidLaw {
        n0: 0.28765,
        a: -0.028706,
    };

    /// Table 3 exactly as printed: `n = −2.8706 % + 28.765 %·n̄_c`.
    pub const TABLE3_AS_PRINTED: AirVoidLaw = AirVoidLaw {
        n0: -0.028706,
        a: 0.28765,
    };

    /// A law with validated (finite) coefficients; `a` must not be zero, since the law
    /// must be invertible to give the coordination number of a target air-void content.
    pub fn new(n0: f64, a: f64) -> Result<AirVoidLaw> {
        finite("air_voids.n0", n0)?;
        finite("air_voids.a", a)?;
        if a == 0.0 {
            return Err(MortarError::InvalidParameter {
                field: "air_voids.a",
                value: a,
                reason: "must be non-zero (the law must be invertible)",
            });
        }
        Ok(AirVoidLaw { n0, a })
    }

    /// Eq. (1): the air-void fraction at mean coordination number `mean_coordination`.
    pub fn air_voids(&self, mean_coordination: f64) -> Result<f64> {
        let nc = crate::error::input("mean_coordination", mean_coordination, false)?;
        Ok(self.n0 + self.a * nc)
    }

    /// Eq. (1) inverted: the mean coordination number at which the air-void fraction is
    /// `air_voids`.
    pub fn coordination_for(&self, air_voids: f64) -> Result<f64> {
        if !air_voids.is_finite() {
            return Err(MortarError::InvalidInput {
                name: "air_voids",
                value: air_voids,
                reason: "must be finite",
            });
        }
        if self.a == 0.0 {
            return Err(MortarError::InvalidParameter {
                field: "air_voids.a",
                value: self.a,
                reason: "must be non-zero (the law must be invertible)",
            });
        }
        Ok((air_voids - self.n0) / self.a)
    }

    /// Ordinary least squares of eq. (1) through `(n̄_c, n)` pairs, with `R²`.
    ///
    /// `a = Σ(x−x̄)(y−ȳ) / Σ(x−x̄)²`, `n0 = ȳ − a·x̄` (centred sums, which keep the
    /// normal equations well conditioned when n̄_c varies little). Needs at least two
    /// pairs with different n̄_c, all finite. When every `n` is equal, `R² = 1` (the
    /// horizontal line fits exactly) and the law is refused as non-invertible.
    pub fn fit(pairs: &[(f64, f64)]) -> Result<AirVoidFit> {
        const WHAT: &str = "eq. (1) air voids vs coordination";
        if pairs.len() < 2 {
            return Err(MortarError::Fit {
                what: WHAT,
                reason: format!("needs at least 2 (n_c, n) pairs, got {}", pairs.len()),
            });
        }
        if let Some((i, p)) = pairs
            .iter()
            .enumerate()
            .find(|(_, p)| !(p.0.is_finite() && p.1.is_finite()))
        {
            return Err(MortarError::Fit {
                what: WHAT,
                reason: format!("pair {i} = ({}, {}) is not finite", p.0, p.1),
            });
        }
        let m = pairs.len() as f64;
        let xm = pairs.iter().map(|p| p.0).sum::<f64>() / m;
        let ym = pairs.iter().map(|p| p.1).sum::<f64>() / m;
        let sxx: f64 = pairs.iter().map(|p| (p.0 - xm).powi(2)).sum();
        let sxy: f64 = pairs.iter().map(|p| (p.0 - xm) * (p.1 - ym)).sum();
        let syy: f64 = pairs.iter().map(|p| (p.1 - ym).powi(2)).sum();
        if sxx <= f64::EPSILON * xm.abs().max(1.0).powi(2) * m {
            return Err(MortarError::Fit {
                what: WHAT,
                reason: "all coordination numbers are equal; the slope is undetermined".into(),
            });
        }
        let a = sxy / sxx;
        let n0 = ym - a * xm;
        let ss_res: f64 = pairs.iter().map(|p| (p.1 - (n0 + a * p.0)).powi(2)).sum();
        let r_squared = if syy > 0.0 { 1.0 - ss_res / syy } else { 1.0 };
        Ok(AirVoidFit {
            law: AirVoidLaw::new(n0, a)?,
            r_squared,
            points: pairs.len(),
        })
    }
}
