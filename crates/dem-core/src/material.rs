//! Materials and the rules that mix two of them into the properties of a contact.
//!
//! A [`Material`] holds Young's modulus `E`, Poisson's ratio `ν`, density `ρ`, and the
//! contact properties restitution `e`, sliding friction `μ` and rolling friction `μ_r`.
//! Walls carry a material id of the same table, so particle–particle and
//! particle–wall contacts mix by the same rules ([`MaterialTable::pair`]):
//!
//! - effective modulus (Hertz; Johnson, *Contact Mechanics*, 1985, eq. 4.22):
//!   `1/E* = (1 − ν₁²)/E₁ + (1 − ν₂²)/E₂`;
//! - effective shear modulus (Mindlin; Di Renzo & Di Maio 2004, eq. 13):
//!   `1/G* = 2(2 − ν₁)(1 + ν₁)/E₁ + 2(2 − ν₂)(1 + ν₂)/E₂`;
//! - restitution, friction and rolling friction: the smaller of the two values (the
//!   lossier, less frictional partner governs), unless the pair is set explicitly with
//!   [`MaterialTable::set_pair`].
//!
//! The dashpot constants that realise a restitution coefficient are computed here once
//! per pair, because they depend only on `e`: the damping ratio of the linear law
//! `ζ = −ln e/√(π² + ln² e)` and the dimensionless damping `c` of the Hertz law found
//! by [`crate::contact::hertz::damping_for_restitution`].

use crate::contact::hertz::damping_for_restitution;
use crate::error::{DemError, Result, in_range, non_negative, positive};
use serde::{Deserialize, Serialize};

/// One material. Build with [`Material::new`], then set contact properties.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// Young's modulus `E`, Pa.
    pub young_modulus: f64,
    /// Poisson's ratio `ν`, dimensionless, in (−1, 0.5].
    pub poisson_ratio: f64,
    /// Density `ρ`, kg/m³ (bodies take their mass from it).
    pub density: f64,
    /// Coefficient of normal restitution `e`, in (0, 1] (default 1).
    pub restitution: f64,
    /// Coulomb sliding friction coefficient `μ` ≥ 0 (default 0).
    pub friction: f64,
    /// Rolling friction coefficient `μ_r` ≥ 0, dimensionless (default 0).
    pub rolling_friction: f64,
}

impl Material {
    /// A material with Young's modulus `young_modulus` (Pa), Poisson's ratio
    /// `poisson_ratio` and density `density` (kg/m³); elastic, frictionless.
    pub fn new(young_modulus: f64, poisson_ratio: f64, density: f64) -> Result<Material> {
        Ok(Material {
            young_modulus: positive("material.young_modulus", young_modulus)?,
            poisson_ratio: in_range(
                "material.poisson_ratio",
                poisson_ratio,
                -0.999,
                0.5,
                "must lie in (-1, 0.5]",
            )?,
            density: positive("material.density", density)?,
            restitution: 1.0,
            friction: 0.0,
            rolling_friction: 0.0,
        })
    }

    /// Sets the coefficient of restitution `e` (in [0.01, 1]).
    pub fn with_restitution(mut self, e: f64) -> Result<Material> {
        self.restitution = in_range(
            "material.restitution",
            e,
            0.01,
            1.0,
            "must lie in [0.01, 1]",
        )?;
        Ok(self)
    }

    /// Sets the sliding friction coefficient `μ` (≥ 0).
    pub fn with_friction(mut self, mu: f64) -> Result<Material> {
        self.friction = non_negative("material.friction", mu)?;
        Ok(self)
    }

    /// Sets the rolling friction coefficient `μ_r` (≥ 0).
    pub fn with_rolling_friction(mut self, mu_r: f64) -> Result<Material> {
        self.rolling_friction = non_negative("material.rolling_friction", mu_r)?;
        Ok(self)
    }

    /// Shear modulus `G = E/(2(1 + ν))`, Pa.
    pub fn shear_modulus(&self) -> f64 {
        self.young_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }
}

/// The mixed properties of a pair of materials (see the module docs for the rules).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MaterialPair {
    /// Effective modulus `E*`, Pa.
    pub effective_modulus: f64,
    /// Effective shear modulus `G*`, Pa.
    pub effective_shear_modulus: f64,
    /// Restitution coefficient `e` of the pair.
    pub restitution: f64,
    /// Sliding friction `μ` of the pair.
    pub friction: f64,
    /// Rolling friction `μ_r` of the pair.
    pub rolling_friction: f64,
    /// Linear-law damping ratio `ζ = −ln e/√(π² + ln² e)`.
    pub linear_damping_ratio: f64,
    /// Hertz-law dimensionless damping `c` with `F_d = c·√(K m*)·δ^¼·δ̇`.
    pub hertz_damping: f64,
}

/// Contact properties to set on one pair explicitly, instead of the mixing rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairOverride {
    /// Restitution `e` in [0.01, 1].
    pub restitution: f64,
    /// Sliding friction `μ` ≥ 0.
    pub friction: f64,
    /// Rolling friction `μ_r` ≥ 0.
    pub rolling_friction: f64,
}

/// All materials of a scene and their mixed pairs (precomputed, `n²` entries).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MaterialTable {
    materials: Vec<Material>,
    pairs: Vec<MaterialPair>,
}

impl MaterialTable {
    /// A table of `materials` (ids are the positions in the vector); at least one.
    pub fn new(materials: Vec<Material>) -> Result<MaterialTable> {
        if materials.is_empty() {
            return Err(DemError::InvalidParameter {
                field: "materials.len",
                value: 0.0,
                reason: "a table needs at least one material",
            });
        }
        let n = materials.len();
        let mut pairs = Vec::with_capacity(n * n);
        for a in &materials {
            for b in &materials {
                pairs.push(mix(a, b, None));
            }
        }
        Ok(MaterialTable { materials, pairs })
    }

    /// Number of materials.
    pub fn len(&self) -> usize {
        self.materials.len()
    }

    /// Always false (a table holds at least one material).
    pub fn is_empty(&self) -> bool {
        self.materials.is_empty()
    }

    /// The material `id`.
    pub fn get(&self, id: usize) -> Result<&Material> {
        self.materials.get(id).ok_or(DemError::UnknownMaterial {
            id,
            count: self.materials.len(),
        })
    }

    /// Entries of the mixed-pair table (`n²` for `n` materials in a sound table).
    pub(crate) fn pairs_len(&self) -> usize {
        self.pairs.len()
    }

    /// Material `id`, already validated (bodies and walls check ids on insertion).
    pub(crate) fn by_id(&self, id: usize) -> &Material {
        &self.materials[id]
    }

    /// The mixed pair `(a, b)`; symmetric. Ids must exist (checked when bodies and
    /// walls are added, so the engine never asks for a missing one).
    pub fn pair(&self, a: usize, b: usize) -> &MaterialPair {
        &self.pairs[a * self.materials.len() + b]
    }

    /// Sets the contact properties of pair `(a, b)` (and `(b, a)`) explicitly.
    pub fn set_pair(&mut self, a: usize, b: usize, o: PairOverride) -> Result<()> {
        let (ma, mb) = (*self.get(a)?, *self.get(b)?);
        in_range(
            "pair.restitution",
            o.restitution,
            0.01,
            1.0,
            "must lie in [0.01, 1]",
        )?;
        non_negative("pair.friction", o.friction)?;
        non_negative("pair.rolling_friction", o.rolling_friction)?;
        let n = self.materials.len();
        self.pairs[a * n + b] = mix(&ma, &mb, Some(o));
        self.pairs[b * n + a] = mix(&mb, &ma, Some(o));
        Ok(())
    }
}

fn mix(a: &Material, b: &Material, o: Option<PairOverride>) -> MaterialPair {
    let inv_e = (1.0 - a.poisson_ratio * a.poisson_ratio) / a.young_modulus
        + (1.0 - b.poisson_ratio * b.poisson_ratio) / b.young_modulus;
    let inv_g = 2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.young_modulus
        + 2.0 * (2.0 - b.poisson_ratio) * (1.0 + b.poisson_ratio) / b.young_modulus;
    let (e, mu, mu_r) = match o {
        Some(o) => (o.restitution, o.friction, o.rolling_friction),
        None => (
            a.restitution.min(b.restitution),
            a.friction.min(b.friction),
            a.rolling_friction.min(b.rolling_friction),
        ),
    };
    let ln_e = e.ln();
    MaterialPair {
        effective_modulus: 1.0 / inv_e,
        effective_shear_modulus: 1.0 / inv_g,
        restitution: e,
        friction: mu,
        rolling_friction: mu_r,
        linear_damping_ratio: -ln_e / (std::f64::consts::PI.powi(2) + ln_e * ln_e).sqrt(),
        hertz_damping: damping_for_restitution(e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_materials_mix_to_half_plane_strain_modulus() {
        let m = Material::new(5.0e6, 0.3, 2500.0).unwrap();
        let t = MaterialTable::new(vec![m]).unwrap();
        // Equal materials: E* = E/(2(1 − ν²)) (LIGGGHTS's Y* for one type).
        let expect = 5.0e6 / (2.0 * (1.0 - 0.09));
        assert!((t.pair(0, 0).effective_modulus - expect).abs() < 1e-9 * expect);
        // G* = E/(4(2 − ν)(1 + ν)).
        let g = 5.0e6 / (4.0 * 1.7 * 1.3);
        assert!((t.pair(0, 0).effective_shear_modulus - g).abs() < 1e-9 * g);
    }

    #[test]
    fn invalid_inputs_name_the_field() {
        let err = Material::new(-1.0, 0.3, 2500.0).unwrap_err().to_string();
        assert!(err.contains("material.young_modulus"), "{err}");
        let err = Material::new(1.0, 0.3, 1.0)
            .unwrap()
            .with_restitution(1.5)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("material.restitution") && err.contains("1.5"),
            "{err}"
        );
        assert!(MaterialTable::new(vec![]).is_err());
    }

    #[test]
    fn override_is_symmetric_and_mixing_takes_the_smaller() {
        let a = Material::new(1e9, 0.2, 1000.0)
            .unwrap()
            .with_restitution(0.9)
            .unwrap()
            .with_friction(0.5)
            .unwrap();
        let b = Material::new(2e9, 0.3, 1000.0)
            .unwrap()
            .with_restitution(0.5)
            .unwrap()
            .with_friction(0.3)
            .unwrap();
        let mut t = MaterialTable::new(vec![a, b]).unwrap();
        assert_eq!(t.pair(0, 1).restitution, 0.5);
        assert_eq!(t.pair(1, 0).friction, 0.3);
        t.set_pair(
            0,
            1,
            PairOverride {
                restitution: 0.7,
                friction: 0.1,
                rolling_friction: 0.0,
            },
        )
        .unwrap();
        assert_eq!(t.pair(1, 0).restitution, 0.7);
        assert_eq!(t.pair(0, 1).friction, 0.1);
        assert!(t.set_pair(0, 2, t_override()).is_err());
    }

    fn t_override() -> PairOverride {
        PairOverride {
            restitution: 0.5,
            friction: 0.1,
            rolling_friction: 0.0,
        }
    }
}
