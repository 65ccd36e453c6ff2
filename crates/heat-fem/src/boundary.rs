//! Boundary conditions and surface heat-transfer coefficients.
//!
//! On a boundary tag, one of (outward normal `n`, temperatures in °C):
//!
//! ```text
//! Dirichlet    T = T_D
//! flux         −k ∂T/∂n = −q          (q > 0 heats the body, W/m²)
//! convection   −k ∂T/∂n = h (T − T_air)
//! radiation    −k ∂T/∂n = εσ (T_K⁴ − T_sky,K⁴),   T_K = T + 273.15
//! ```
//!
//! Radiation is linearised exactly at the latest iterate `T*`:
//! `εσ(T_K⁴ − T_s⁴) = h_r (T − T_sky)` with `h_r = εσ (T*_K² + T_s²)(T*_K + T_s)`,
//! iterated (Picard) to convergence within each step, as PaveCool does.
//!
//! ## Convection from wind
//!
//! [`convection_alford`] is the default: `h = 7.4 + 6.39 v^0.75` W/(m²·K), `v` in m/s,
//! Alford's form of Barber's (1957) relation `h = 1.3 + 0.62 v_mph^0.75` Btu/(h·ft²·°F)
//! converted with 5.678 W/(m²·K) per Btu/(h·ft²·°F) and 2.237 mph per m/s (both give
//! 19.0 W/(m²·K) at 8 km/h). The PaveCool source cites the same relation but converts with
//! 3.152 (a heat-flux factor, Btu/(h·ft²) → W/m²), giving 0.56 times the value:
//! [`convection_pavecool`] reproduces that code for comparison only.

use crate::error::{Result, finite, positive};
use serde::{Deserialize, Serialize};

/// Stefan–Boltzmann constant σ, W/(m²·K⁴) (CODATA 2018, exact).
pub const STEFAN_BOLTZMANN: f64 = 5.670_374_419e-8;
/// 0 °C in K.
pub const KELVIN: f64 = 273.15;

/// Convection coefficient from wind speed (Alford/Barber), W/(m²·K); `wind` in m/s.
pub fn convection_alford(wind: f64) -> f64 {
    7.4 + 6.39 * wind.max(0.0).powf(0.75)
}

/// The convection coefficient PaveCool's code computes, `3.152·(1.3 + 0.62 v_mph^0.75)`
/// W/(m²·K), `v_mph = 2.23·wind` (see the module docs for why it is 0.56× Barber).
pub fn convection_pavecool(wind: f64) -> f64 {
    3.152 * (1.3 + 0.62 * (2.23 * wind.max(0.0)).powf(0.75))
}

/// The linearised radiation coefficient `εσ(T_K² + T_s²)(T_K + T_s)` at `t_c`, W/(m²·K).
pub fn radiation_coefficient(emissivity: f64, t_c: f64, sky_c: f64) -> f64 {
    let (t, s) = (t_c + KELVIN, sky_c + KELVIN);
    emissivity * STEFAN_BOLTZMANN * (t * t + s * s) * (t + s)
}

/// A boundary condition on the facets carrying `tag`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Boundary {
    /// Fixed temperature, °C.
    Dirichlet {
        /// Boundary tag.
        tag: u32,
        /// Temperature, °C.
        temperature: f64,
    },
    /// Prescribed heat flux into the body, W/m².
    Flux {
        /// Boundary tag.
        tag: u32,
        /// Flux into the body, W/m².
        flux: f64,
    },
    /// Convection and (optional) radiation to the surroundings.
    Surface {
        /// Boundary tag.
        tag: u32,
        /// Convection coefficient h, W/(m²·K) (e.g. [`convection_alford`]).
        h: f64,
        /// Air temperature, °C.
        air: f64,
        /// Emissivity ε ∈ [0, 1] (0: no radiation).
        emissivity: f64,
        /// Effective sky temperature, °C.
        sky: f64,
    },
}

impl Boundary {
    /// Convection only.
    pub fn convection(tag: u32, h: f64, air: f64) -> Boundary {
        Boundary::Surface {
            tag,
            h,
            air,
            emissivity: 0.0,
            sky: air,
        }
    }
    /// The boundary tag.
    pub fn tag(&self) -> u32 {
        match self {
            Boundary::Dirichlet { tag, .. }
            | Boundary::Flux { tag, .. }
            | Boundary::Surface { tag, .. } => *tag,
        }
    }
    /// Checks the numbers.
    pub fn validate(&self) -> Result<()> {
        match self {
            Boundary::Dirichlet { temperature, .. } => {
                finite("dirichlet.temperature", *temperature).map(|_| ())
            }
            Boundary::Flux { flux, .. } => finite("flux.flux", *flux).map(|_| ()),
            Boundary::Surface {
                h,
                air,
                emissivity,
                sky,
                ..
            } => {
                finite("surface.air", *air)?;
                finite("surface.sky", *sky)?;
                if !(h.is_finite() && *h >= 0.0) {
                    return Err(crate::HeatError::InvalidParameter {
                        field: "surface.h",
                        value: *h,
                        reason: "must be finite and >= 0",
                    });
                }
                if !(0.0..=1.0).contains(emissivity) {
                    return Err(crate::HeatError::InvalidParameter {
                        field: "surface.emissivity",
                        value: *emissivity,
                        reason: "must be in [0, 1]",
                    });
                }
                if *h == 0.0 && *emissivity == 0.0 {
                    positive("surface.h (or emissivity)", 0.0)?;
                }
                Ok(())
            }
        }
    }
    /// Whether the condition is nonlinear in T (radiation).
    pub fn is_nonlinear(&self) -> bool {
        matches!(self, Boundary::Surface { emissivity, .. } if *emissivity > 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wind_formulas_match_the_research_table() {
        // 8 km/h = 2.222 m/s: Alford 19.0, PaveCool 10.6 W/(m²K) (research note §4 table)
        let v = 8.0 / 3.6;
        assert!((convection_alford(v) - 19.0).abs() < 0.1);
        assert!((convection_pavecool(v) - 10.6).abs() < 0.1);
        assert!((convection_alford(0.0) - 7.4).abs() < 1e-12);
        // linearisation is exact at the linearisation point
        let (e, t, s) = (0.95, 120.0, 10.0);
        let exact = e * STEFAN_BOLTZMANN * ((t + KELVIN).powi(4) - (s + KELVIN).powi(4));
        assert!((radiation_coefficient(e, t, s) * (t - s) - exact).abs() < 1e-9 * exact);
    }
}
