//! Mix design: from the binder content, the gradation and the densities of the
//! constituents to the volumes of stone and of mortar in a unit of mix.
//!
//! Of one kilogram of mix a mass fraction `b` is binder and `1 − b` aggregate, split
//! by the gradation into stones (retained on the cut size `d_c`, mass fraction `p_s` of
//! the aggregate), sand (`d_c` down to 0.063 mm, `p_f`) and filler (below 0.063 mm, the
//! pan, `p_F`). Volumes per kilogram of mix (m³/kg):
//!
//! - stone: `v_s = (1 − b)·p_s/ρ_s`,
//! - mortar (binder, sand and filler, void-free): `v_m = b/ρ_b + (1 − b)·(p_f/ρ_f + p_F/ρ_F)`.
//!
//! The void-free (maximum) density is `ρ_max = 1/(v_s + v_m)` and the stone share of the
//! solids `φ_s = v_s/(v_s + v_m)`. A mix at air voids `n` holds in each m³ the stone
//! volume `(1 − n)·φ_s` and the mortar volume `(1 − n)·(1 − φ_s)`; its bulk density is
//! `(1 − n)·ρ_max`. Only the stones are DEM bodies; the mortar is the bond material and
//! travels with them, so air voids are counted as `n = 1 − V_stone/(φ_s V)` in any
//! region of volume `V`. (Volumetric relations of asphalt mixes, e.g. Asphalt Institute
//! MS-2, ch. 5; EN 12697-8.)
//!
//! # Defaults for a Dutch PA 0/16 ([`MixDesign::pa_0_16`])
//!
//! | parameter | value | source |
//! |---|---|---|
//! | gradation | Table 1 | Zhou et al. (2018), RAW 2005 |
//! | cut size | 2 mm | Zhou et al. (2018), §3.2.2 |
//! | binder content (by mass of mix) | 5.2 % (70/100 bitumen) | Rijkswaterstaat, single-layer PA 16 (van Vilsteren) |
//! | stone and sand density | 2650 kg/m³ | typical of greywacke/granite, 2650–2700 |
//! | filler density | 2700 kg/m³ | typical limestone filler |
//! | binder density | 1030 kg/m³ | typical 70/100 bitumen at 25 °C |
//!
//! They give `ρ_max` ≈ 2451 kg/m³ and `φ_s` ≈ 0.745: at 20 % air voids, 59.6 % stone and
//! 20.4 % mortar by volume, bulk density ≈ 1961 kg/m³.

use crate::error::{PavementError, Result, fraction, positive};
use crate::gradation::Gradation;
use serde::{Deserialize, Serialize};

/// Aperture below which aggregate is filler, mm (EN 933-10).
pub const FILLER_SIZE_MM: f64 = 0.063;

/// A mix design (see the module docs). Fields are validated by [`MixDesign::new`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MixDesign {
    /// Aggregate gradation.
    pub gradation: Gradation,
    /// Cut size between stones (bodies) and mortar, mm; one of the sieves.
    pub cut_size_mm: f64,
    /// Binder content by mass of the mix (fraction, 0–0.3).
    pub binder_content: f64,
    /// Density of the stones, kg/m³.
    pub stone_density: f64,
    /// Density of the sand (cut size to 0.063 mm), kg/m³.
    pub sand_density: f64,
    /// Density of the filler (below 0.063 mm), kg/m³.
    pub filler_density: f64,
    /// Density of the binder, kg/m³.
    pub binder_density: f64,
}

/// Volumes and densities that follow from a [`MixDesign`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Volumetrics {
    /// Mass fraction of the aggregate retained on the cut size, `p_s`.
    pub stone_mass_fraction: f64,
    /// Mass fraction of the aggregate from the cut size to 0.063 mm, `p_f`.
    pub sand_mass_fraction: f64,
    /// Mass fraction of the aggregate below 0.063 mm, `p_F`.
    pub filler_mass_fraction: f64,
    /// Void-free density of the mix `ρ_max`, kg/m³.
    pub max_density: f64,
    /// Void-free density of the mortar (binder, sand, filler), kg/m³.
    pub mortar_density: f64,
    /// Stone share of the solid volume `φ_s` (dimensionless).
    pub stone_share: f64,
}

impl Volumetrics {
    /// Stone volume per unit volume of mix at air voids `n` (fraction).
    pub fn stone_volume_fraction(&self, air_voids: f64) -> f64 {
        (1.0 - air_voids) * self.stone_share
    }
    /// Mortar volume per unit volume of mix at air voids `n` (fraction).
    pub fn mortar_volume_fraction(&self, air_voids: f64) -> f64 {
        (1.0 - air_voids) * (1.0 - self.stone_share)
    }
    /// Bulk density at air voids `n`, kg/m³.
    pub fn bulk_density(&self, air_voids: f64) -> f64 {
        (1.0 - air_voids) * self.max_density
    }
    /// Air voids (fraction) of a region of volume `region` (m³) holding the stone
    /// volume `stone` (m³), its mortar travelling with it: `1 − stone/(φ_s·region)`.
    pub fn air_voids(&self, stone: f64, region: f64) -> f64 {
        1.0 - stone / (self.stone_share * region)
    }
}

impl MixDesign {
    /// The Dutch PA 0/16 defaults of the module docs.
    pub fn pa_0_16() -> MixDesign {
        MixDesign {
            gradation: Gradation::pa_0_16(),
            cut_size_mm: 2.0,
            binder_content: 0.052,
            stone_density: 2650.0,
            sand_density: 2650.0,
            filler_density: 2700.0,
            binder_density: 1030.0,
        }
    }

    /// A mix design, validated: binder content in `[0, 0.3)`, densities finite and > 0,
    /// the cut size one of the gradation's sieves and above 0.063 mm.
    pub fn new(
        gradation: Gradation,
        cut_size_mm: f64,
        binder_content: f64,
        stone_density: f64,
        sand_density: f64,
        filler_density: f64,
        binder_density: f64,
    ) -> Result<MixDesign> {
        let m = MixDesign {
            gradation,
            cut_size_mm,
            binder_content,
            stone_density,
            sand_density,
            filler_density,
            binder_density,
        };
        m.validate()?;
        Ok(m)
    }

    /// Checks every field (for a design built field by field or read from a file).
    pub fn validate(&self) -> Result<()> {
        fraction("mix.binder_content", self.binder_content, 0.0, 0.3)?;
        positive("mix.stone_density", self.stone_density)?;
        positive("mix.sand_density", self.sand_density)?;
        positive("mix.filler_density", self.filler_density)?;
        positive("mix.binder_density", self.binder_density)?;
        if self.cut_size_mm.is_nan() || self.cut_size_mm <= FILLER_SIZE_MM {
            return Err(PavementError::InvalidParameter {
                field: "mix.cut_size_mm",
                value: self.cut_size_mm,
                reason: "must be above the filler size 0.063 mm",
            });
        }
        self.gradation.stone_fraction(self.cut_size_mm)?;
        Ok(())
    }

    /// The volumetrics of the module docs.
    pub fn volumetrics(&self) -> Result<Volumetrics> {
        self.validate()?;
        let p_s = self.gradation.stone_fraction(self.cut_size_mm)?;
        // Filler: what passes 0.063 mm (the classes below it); sand the rest below the cut.
        let filler: f64 = self
            .gradation
            .classes()
            .iter()
            .filter(|c| c.upper_mm <= FILLER_SIZE_MM)
            .map(|c| c.mass_fraction)
            .sum();
        let p_f = (1.0 - p_s - filler).max(0.0);
        let b = self.binder_content;
        let v_s = (1.0 - b) * p_s / self.stone_density;
        let v_m = b / self.binder_density
            + (1.0 - b) * (p_f / self.sand_density + filler / self.filler_density);
        if v_s.is_nan() || v_s <= 0.0 {
            return Err(PavementError::InvalidParameter {
                field: "mix.gradation",
                value: p_s,
                reason: "no stone is retained on the cut size",
            });
        }
        let m_m = b + (1.0 - b) * (p_f + filler);
        Ok(Volumetrics {
            stone_mass_fraction: p_s,
            sand_mass_fraction: p_f,
            filler_mass_fraction: filler,
            max_density: 1.0 / (v_s + v_m),
            mortar_density: if v_m > 0.0 { m_m / v_m } else { 0.0 },
            stone_share: v_s / (v_s + v_m),
        })
    }
}
