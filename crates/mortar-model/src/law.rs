//! The seam to the rest of the workspace: one small trait for a mortar law and the
//! state it returns.
//!
//! `coupling` samples temperature at a bond, asks a [`MortarLaw`] for the
//! [`MortarState`] at that temperature and coordination number, and writes stiffness,
//! strength, friction and radius into the DEM bond. The law knows nothing of DEM.

use crate::error::{Result, input};
use crate::friction::{TemperatureRange, shear_strength};
use crate::strength::StrengthLimit;
use serde::{Deserialize, Serialize};

/// A law for asphalt mortar: temperature (°C) and coordination number in, mortar state
/// out. Implementations must be pure (same inputs, same bits) and refuse inputs outside
/// their validity with an error, never returning a non-finite state.
pub trait MortarLaw: Send + Sync {
    /// The mortar state at `temperature_c` (°C) and coordination number `coordination`
    /// (≥ 0; real-valued so a bond may pass the mean of its two particles).
    fn state(&self, temperature_c: f64, coordination: f64) -> Result<MortarState>;

    /// The temperatures at which [`MortarLaw::state`] answers, °C.
    fn valid_temperatures(&self) -> TemperatureRange;
}

/// What a [`MortarLaw`] returns: the properties of a mortar bond at one temperature and
/// coordination number, in SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MortarState {
    /// Temperature the state is for, °C.
    pub temperature_c: f64,
    /// Coordination number the state is for (dimensionless).
    pub coordination: f64,
    /// Dynamic modulus `E*`, eq. (2), Pa.
    pub modulus: f64,
    /// Tensile strength `σ_c`, eq. (4), Pa.
    pub tensile_strength: f64,
    /// Critical strain `ε̄_r`, eq. (6), dimensionless.
    pub critical_strain: f64,
    /// Effective tensile strength `σ̄_c = min(σ_c, ε̄_r·E*)`, eq. (5), Pa.
    pub effective_strength: f64,
    /// Which limit of eq. (5) governs.
    pub strength_limit: StrengthLimit,
    /// Temperature-only friction angle `φ_t`, eq. (7), rad.
    pub friction_angle_t: f64,
    /// Bond friction angle `φ = γ_nc·φ_t`, eq. (8), rad.
    pub friction_angle: f64,
    /// Mohr–Coulomb cohesion `c`, Pa.
    pub cohesion: f64,
    /// Bond radius ratio `ζ = ε·ζ0`, eq. (12), dimensionless (`r_c = ζ·R̄`).
    pub radius_ratio: f64,
}

impl MortarState {
    /// Eq. (3): bond stiffness per area `K = E*/L` (Pa/m), normal and shear alike, for
    /// centroid distance `bond_length` (m, > 0).
    pub fn stiffness_per_area(&self, bond_length: f64) -> Result<f64> {
        crate::modulus::stiffness_per_area(self.modulus, bond_length)
    }

    /// Mohr–Coulomb shear strength `τ_c = c + σ·tan φ` (Pa) at normal stress
    /// `compressive_stress` (Pa, positive in compression).
    pub fn shear_strength(&self, compressive_stress: f64) -> Result<f64> {
        shear_strength(self.cohesion, compressive_stress, self.friction_angle)
    }

    /// Bond radius `r_c = ζ·R̄` (m) for reference radius `reference_radius` (m, > 0).
    pub fn bond_radius(&self, reference_radius: f64) -> Result<f64> {
        Ok(self.radius_ratio * input("reference_radius", reference_radius, true)?)
    }

    /// The friction angle `φ` in degrees.
    pub fn friction_angle_deg(&self) -> f64 {
        self.friction_angle.to_degrees()
    }
}
