//! Eqs. (2)–(3): dynamic modulus of the mortar and the bond stiffness per area.
//!
//! Zhou et al. (2018) after Fernandes et al.:
//!
//! ```text
//! E*(T) = E0 · exp(−α·T)          (2)   T in °C
//! K     = E* / L                  (3)   normal and shear alike
//! ```
//!
//! Table 3: `E0 = 13 664.0 MPa`, `α = 0.135 /°C`, so `E*(60 °C) = 13 664·e^(−8.1) MPa
//! ≈ 4.147 MPa`. `L` is the distance between the centroids of the two bonded particles
//! (m) and `K` a stiffness per unit bond area (Pa/m), PFC's `pb_kn` and `pb_ks`.

use crate::error::{Result, input};
use serde::{Deserialize, Serialize};

/// Eq. (2): `E*(T) = e0·exp(−alpha·T)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModulusLaw {
    /// `E0`: modulus extrapolated to 0 °C, Pa (Table 3: 13 664.0 MPa).
    pub e0: f64,
    /// `α`: decay rate with temperature, 1/°C (Table 3: 0.135).
    pub alpha_per_c: f64,
}

impl Default for ModulusLaw {
    /// Table 3 of the paper.
    fn default() -> Self {
        ModulusLaw {
            e0: 13_664.0e6,
            alpha_per_c: 0.135,
        }
    }
}

impl ModulusLaw {
    /// Validates the coefficients: `e0 > 0`, `alpha_per_c` finite (a negative α, a
    /// modulus rising with temperature, is allowed for other materials).
    pub fn validate(&self) -> Result<()> {
        crate::decay::validate(
            "modulus.e0",
            self.e0,
            "modulus.alpha_per_c",
            self.alpha_per_c,
        )
    }

    /// Eq. (2): dynamic modulus `E*` at `temperature_c` (°C), in Pa.
    pub fn modulus(&self, temperature_c: f64) -> Result<f64> {
        crate::decay::eval(self.e0, self.alpha_per_c, temperature_c)
    }
}

/// Eq. (3): bond stiffness per unit area `K = E*/L` (Pa/m), the same normal and shear.
///
/// `modulus` is `E*` in Pa, `bond_length` the centroid distance `L` in m (> 0).
pub fn stiffness_per_area(modulus: f64, bond_length: f64) -> Result<f64> {
    let e = input("modulus", modulus, false)?;
    let l = input("bond_length", bond_length, true)?;
    Ok(e / l)
}
