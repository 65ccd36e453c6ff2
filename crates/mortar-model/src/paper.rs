//! The paper's mortar law: eqs. (2)–(12) with Table 2 and Table 3 as defaults.
//!
//! [`PaperLawParams`] is plain, serde-configurable data (every coefficient, SI units, the
//! paper's values by default); [`PaperLaw`] is the validated law built from it.
//! Deserialising a [`PaperLaw`] validates, so a configuration file with a bad value is
//! refused with the field named:
//!
//! ```
//! use mortar_model::{MortarLaw, PaperLaw};
//! let law: PaperLaw = serde_json::from_str(r#"{ "modulus": { "e0": 1.0e10, "alpha_per_c": 0.1 } }"#)?;
//! assert_eq!(law.params().modulus.e0, 1.0e10);
//! assert!(serde_json::from_str::<PaperLaw>(r#"{ "modulus": { "e0": -1.0, "alpha_per_c": 0.1 } }"#).is_err());
//! # Ok::<(), serde_json::Error>(())
//! ```

use crate::error::{Result, input};
use crate::friction::{CohesionLaw, CoordinationFactor, HopkinsFriction, TemperatureRange};
use crate::law::{MortarLaw, MortarState};
use crate::modulus::ModulusLaw;
use crate::radius::Enlargement;
use crate::strength::{CriticalStrainLaw, TensileStrengthLaw, effective_strength};
use serde::{Deserialize, Serialize};

/// Every coefficient of the paper's law; missing fields take the paper's values.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PaperLawParams {
    /// Eq. (2), dynamic modulus.
    pub modulus: ModulusLaw,
    /// Eq. (4), tensile strength.
    pub tensile_strength: TensileStrengthLaw,
    /// Eq. (6), critical strain.
    pub critical_strain: CriticalStrainLaw,
    /// Eq. (7), friction angle against temperature, with the law's validity range.
    pub friction: HopkinsFriction,
    /// Eq. (8), Table 2: coordination factor.
    pub coordination_factor: CoordinationFactor,
    /// Mohr–Coulomb cohesion (not in the paper; see [`CohesionLaw`]).
    pub cohesion: CohesionLaw,
    /// Eq. (12): bond radius ratio and its enlargement.
    pub radius: Enlargement,
}

impl PaperLawParams {
    /// Checks every coefficient; the error names the first bad field.
    pub fn validate(&self) -> Result<()> {
        self.modulus.validate()?;
        self.tensile_strength.validate()?;
        self.critical_strain.validate()?;
        self.friction.validate()?;
        self.coordination_factor.validate()?;
        self.cohesion.validate()?;
        self.radius.validate()
    }
}

/// The paper's mortar law (Zhou et al. 2018, eqs. 2–12), validated.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(try_from = "PaperLawParams", into = "PaperLawParams")]
pub struct PaperLaw {
    params: PaperLawParams,
}

impl TryFrom<PaperLawParams> for PaperLaw {
    type Error = crate::MortarError;
    fn try_from(params: PaperLawParams) -> Result<PaperLaw> {
        PaperLaw::new(params)
    }
}

impl From<PaperLaw> for PaperLawParams {
    fn from(law: PaperLaw) -> PaperLawParams {
        law.params
    }
}

impl PaperLaw {
    /// Builds the law, refusing any invalid coefficient (the error names it).
    pub fn new(params: PaperLawParams) -> Result<PaperLaw> {
        params.validate()?;
        Ok(PaperLaw { params })
    }

    /// The law with Table 2 and Table 3 of the paper (the defaults of every field).
    pub fn paper() -> PaperLaw {
        PaperLaw::default()
    }

    /// The coefficients.
    pub fn params(&self) -> &PaperLawParams {
        &self.params
    }
}

impl MortarLaw for PaperLaw {
    fn state(&self, temperature_c: f64, coordination: f64) -> Result<MortarState> {
        let p = &self.params;
        let nc = input("coordination", coordination, false)?;
        // eq. (7) first: it carries the validity range and refuses what lies outside
        let phi_t = p.friction.angle_deg(temperature_c)?.to_radians();
        let modulus = p.modulus.modulus(temperature_c)?; // eq. (2)
        let tensile = p.tensile_strength.strength(temperature_c)?; // eq. (4)
        let eps_r = p.critical_strain.strain(temperature_c)?; // eq. (6)
        let (sigma_eff, limit) = effective_strength(tensile, eps_r, modulus)?; // eq. (5)
        let phi = p.coordination_factor.factor(nc)? * phi_t; // eq. (8)
        let cohesion = p.cohesion.cohesion(sigma_eff, phi)?;
        let zeta = p.radius.radius_ratio(nc)?; // eq. (12)
        Ok(MortarState {
            temperature_c,
            coordination: nc,
            modulus,
            tensile_strength: tensile,
            critical_strain: eps_r,
            effective_strength: sigma_eff,
            strength_limit: limit,
            friction_angle_t: phi_t,
            friction_angle: phi,
            cohesion,
            radius_ratio: zeta,
        })
    }

    fn valid_temperatures(&self) -> TemperatureRange {
        self.params.friction.valid
    }
}
