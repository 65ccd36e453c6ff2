//! Electromagnetic materials: conductivity σ and relative permeability μ_r per region.
//!
//! The porous-asphalt mix's σ and μ_r are not given by the paper (Zhou et al. 2018 used
//! COMSOL without stating them). The defaults of [`Material::asphalt_mix`] follow the
//! research note of the project: graphite conductive asphalt concrete measures
//! 10–10³ Ω·m, σ = 10⁻³–10⁻¹ S/m (Wu et al. 2002); steel-slag and steel-wool mixes are
//! more conductive, and the note's magnetic-Reynolds estimate takes σ = 1 S/m, the
//! default here; μ_r ≈ 1 at a few per cent of inductive particles (no sourced value).
//! At 70 kHz and σ ≤ 100 S/m the skin depth (≥ 0.19 m) exceeds an 8 cm lift, so the heat
//! density is in the thin regime q ∝ σω²|A|² with |A| set by the coil: its *shape* does
//! not depend on σ and its *magnitude* is fixed by calibrating the coil current to a
//! measured temperature rise ([`crate::calibrate_current`]). The result of a calibrated
//! run is therefore insensitive to the guess of σ (and of μ_r near 1).

use crate::error::{EmError, Result};

/// Vacuum permeability μ₀ = 4π·10⁻⁷ H/m (the pre-2019 SI value; the 2019 value differs
/// by 5·10⁻¹⁰ relative).
pub const MU0: f64 = 4.0e-7 * std::f64::consts::PI;

/// σ (S/m) and μ_r (1) of one region.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    sigma: f64,
    mu_r: f64,
}

impl Material {
    /// A material of conductivity `sigma` ≥ 0 (S/m) and relative permeability `mu_r` > 0.
    pub fn new(sigma: f64, mu_r: f64) -> Result<Material> {
        if !(sigma.is_finite() && sigma >= 0.0) {
            return Err(EmError::InvalidMaterial {
                region: 0,
                field: "sigma",
                value: sigma,
                reason: "must be finite and >= 0",
            });
        }
        if !(mu_r.is_finite() && mu_r > 0.0) {
            return Err(EmError::InvalidMaterial {
                region: 0,
                field: "mu_r",
                value: mu_r,
                reason: "must be finite and > 0",
            });
        }
        Ok(Material { sigma, mu_r })
    }
    /// Air (and any insulator, and stranded coils): σ = 0, μ_r = 1.
    pub fn air() -> Material {
        Material {
            sigma: 0.0,
            mu_r: 1.0,
        }
    }
    /// The default homogenised inductive porous-asphalt mix: σ = 1 S/m, μ_r = 1 (see the
    /// module docs for the sources and why calibration makes results insensitive to it).
    pub fn asphalt_mix() -> Material {
        Material {
            sigma: 1.0,
            mu_r: 1.0,
        }
    }
    /// Conductivity, S/m.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }
    /// Relative permeability, 1.
    pub fn mu_r(&self) -> f64 {
        self.mu_r
    }
    /// Reluctivity ν = 1/(μ₀μ_r), m/H.
    pub fn nu(&self) -> f64 {
        1.0 / (MU0 * self.mu_r)
    }
    /// Skin depth δ = √(2/(ωμ₀μ_rσ)) at frequency `f` (Hz), m; infinite for σ = 0.
    pub fn skin_depth(&self, f: f64) -> f64 {
        let w = 2.0 * std::f64::consts::PI * f;
        (2.0 / (w * MU0 * self.mu_r * self.sigma)).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skin_depth_of_aluminium_at_50_hz_is_12_mm() {
        // δ = 1/√(π f μ0 σ) = 11.99 mm for σ = 3.526e7 S/m (research note §1a)
        let al = Material::new(3.526e7, 1.0).unwrap();
        assert!((al.skin_depth(50.0) - 11.99e-3).abs() < 0.01e-3);
        assert!(Material::air().skin_depth(50.0).is_infinite());
        let e = Material::new(-1.0, 1.0).unwrap_err();
        assert!(e.to_string().contains("sigma"), "{e}");
        assert!(Material::new(1.0, 0.0).is_err());
        assert!(Material::new(f64::NAN, 1.0).is_err());
    }
}
