//! Eqs. (9)–(12): bond (mortar "pie") radius from the mortar volume and compaction.
//!
//! Zhou et al. (2018):
//!
//! ```text
//! V_m = Σ_i π (ζ R̄_i)² L_i = ζ² π Σ_i R̄_i² L_i          (9)
//! ζ   = √( V_m / (π Σ_i R̄_i² L_i) )                       (10)
//! L   = L0 + b·n_c                                          (11)
//! ε²  = 1 + s·n_c                                           (12)
//! r_c = ε · ζ0 · R̄                                         (bond radius)
//! ```
//!
//! `R̄` is the smaller of the two bonded particles' equivalent-sphere radii (a sphere of
//! the particle's volume), `L` the centroid distance, `ζ` the radius ratio `r_c/R̄`,
//! `V_m` the total mortar volume and `N_b` the number of bonds. Table 3: `ζ0 = 0.06`,
//! `s = 0.06`.
//!
//! # How eq. (12) follows from eqs. (10)–(11)
//! The paper substitutes eq. (11) into eq. (10) without showing the step. With the
//! mortar volume fixed, ζ² ∝ 1/L = 1/(L0 + b·n_c) = (1/L0)/(1 + (b/L0)·n_c), and to first
//! order in `b·n_c/L0` this is `ζ0²·(1 + s·n_c)` with **`s = −b/L0`** (b < 0: particles
//! come closer as contacts multiply, the same mortar spreads over a wider pie).
//! [`BondLengthLaw::enlargement_slope`] returns that `s`. The paper gives no `L0`, `b`;
//! eq. (12) with `s = 0.06` is what its model uses, and what [`Enlargement`] implements.

use crate::error::{MortarError, Result, input, non_negative, positive};
use serde::{Deserialize, Serialize};

/// One bond's geometry in eqs. (9)–(10): reference radius `R̄` (m) and length `L` (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BondGeometry {
    /// `R̄`: the smaller equivalent-sphere radius of the two bonded particles, m.
    pub reference_radius: f64,
    /// `L`: distance between the particles' centroids, m.
    pub length: f64,
}

/// Radius of the sphere of volume `volume` (m³): `R = (3V/4π)^(1/3)`, m.
pub fn equivalent_radius(volume: f64) -> Result<f64> {
    let v = input("volume", volume, true)?;
    Ok((3.0 * v / (4.0 * std::f64::consts::PI)).cbrt())
}

/// `R̄` of a bond: the smaller equivalent-sphere radius of two particles of volumes
/// `volume_a`, `volume_b` (m³), in m.
pub fn reference_radius(volume_a: f64, volume_b: f64) -> Result<f64> {
    Ok(equivalent_radius(volume_a)?.min(equivalent_radius(volume_b)?))
}

fn check_bonds(bonds: &[BondGeometry]) -> Result<f64> {
    if bonds.is_empty() {
        return Err(MortarError::InvalidInput {
            name: "bonds",
            value: 0.0,
            reason: "needs at least one bond",
        });
    }
    let mut sum = 0.0;
    for b in bonds {
        let r = input("bonds[i].reference_radius", b.reference_radius, true)?;
        let l = input("bonds[i].length", b.length, true)?;
        sum += r * r * l;
    }
    Ok(sum)
}

/// Eq. (9): total mortar volume `V_m` (m³) held by `bonds` at radius ratio `zeta`.
pub fn mortar_volume(zeta: f64, bonds: &[BondGeometry]) -> Result<f64> {
    let z = input("zeta", zeta, false)?;
    Ok(z * z * std::f64::consts::PI * check_bonds(bonds)?)
}

/// Eq. (10): the radius ratio `ζ` at which `bonds` hold the mortar volume
/// `mortar_volume` (m³); dimensionless.
pub fn radius_ratio_from_volume(mortar_volume: f64, bonds: &[BondGeometry]) -> Result<f64> {
    let v = input("mortar_volume", mortar_volume, false)?;
    Ok((v / (std::f64::consts::PI * check_bonds(bonds)?)).sqrt())
}

/// Eq. (11): bond length `L = l0 + b·n_c` (m). The paper gives no values, so this law
/// has no default; build it from your packing (e.g. a fit of mean bond length against
/// coordination).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BondLengthLaw {
    /// `L0`: bond length at zero coordination, m (> 0).
    pub l0: f64,
    /// `b`: change of bond length per contact, m (negative when compaction brings the
    /// particles closer).
    pub b: f64,
}

impl BondLengthLaw {
    /// A validated law: `l0 > 0`, `b` finite.
    pub fn new(l0: f64, b: f64) -> Result<BondLengthLaw> {
        positive("bond_length.l0", l0)?;
        crate::error::finite("bond_length.b", b)?;
        Ok(BondLengthLaw { l0, b })
    }

    /// Eq. (11): `L` at coordination `coordination` (≥ 0), m; refused where it would not
    /// be positive.
    pub fn length(&self, coordination: f64) -> Result<f64> {
        let nc = input("coordination", coordination, false)?;
        let l = self.l0 + self.b * nc;
        if l > 0.0 {
            Ok(l)
        } else {
            Err(MortarError::InvalidInput {
                name: "coordination",
                value: nc,
                reason: "gives a bond length L0 + b·n_c <= 0",
            })
        }
    }

    /// The slope `s = −b/L0` of eq. (12) that eqs. (10)–(11) imply to first order
    /// (module docs), dimensionless.
    pub fn enlargement_slope(&self) -> f64 {
        -self.b / self.l0
    }
}

/// Eq. (12) and the bond radius: `ε = √(1 + s·n_c)`, `r_c = ε·ζ0·R̄`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Enlargement {
    /// `ζ0`: initial bond radius ratio (Table 3: 0.06), dimensionless.
    pub zeta0: f64,
    /// `s`: slope of `ε²` in the coordination number (Table 3: 0.06), dimensionless.
    pub s: f64,
}

impl Default for Enlargement {
    /// Table 3 of the paper.
    fn default() -> Self {
        Enlargement {
            zeta0: 0.06,
            s: 0.06,
        }
    }
}

impl Enlargement {
    /// Validates: `zeta0 > 0`, `s >= 0` (a radius that shrinks with compaction is refused:
    /// `1 + s·n_c` would turn negative at large coordination).
    pub fn validate(&self) -> Result<()> {
        positive("radius.zeta0", self.zeta0)?;
        non_negative("radius.s", self.s)?;
        Ok(())
    }

    /// Eq. (12): the enlargement multiplier `ε = √(1 + s·n_c)` at `coordination` (≥ 0).
    pub fn multiplier(&self, coordination: f64) -> Result<f64> {
        let nc = input("coordination", coordination, false)?;
        Ok((1.0 + self.s * nc).sqrt())
    }

    /// The radius ratio `ζ = ε·ζ0` at `coordination`, dimensionless.
    pub fn radius_ratio(&self, coordination: f64) -> Result<f64> {
        Ok(self.multiplier(coordination)? * self.zeta0)
    }

    /// The bond radius `r_c = ε·ζ0·R̄` (m) for reference radius `reference_radius` (m).
    pub fn bond_radius(&self, coordination: f64, reference_radius: f64) -> Result<f64> {
        let r = input("reference_radius", reference_radius, true)?;
        Ok(self.radius_ratio(coordination)? * r)
    }
}
