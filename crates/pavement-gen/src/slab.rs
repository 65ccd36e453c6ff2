//! The slab to be made and its stone budget: total stone volume and the share of each
//! sieve class (Zhou et al. 2018, §3.3 steps (i)–(ii)).
//!
//! A slab of plan `L × W` and compacted thickness `H` at the target air voids `n_t`
//! holds the solid volume `L W H (1 − n_t)`, of which the stones are the share `φ_s`
//! of the mix design ([`crate::mix`]):
//!
//! `V_stone = L W H (1 − n_t) φ_s`, and class `k` holds `V_k = V_stone · f_k/p_s`,
//!
//! `f_k` the class's mass fraction of the aggregate and `p_s` that of all stones (one
//! stone density, so mass and volume shares agree). Before compaction the same stones
//! and mortar stand loose at the initial air voids `n_i ≥ n_t`, in the thickness
//! `H_i = H (1 − n_t)/(1 − n_i)`: the box in which the specimen is packed.

use crate::error::{PavementError, Result, fraction, positive};
use crate::gradation::SieveClass;
use crate::mix::{MixDesign, Volumetrics};
use serde::{Deserialize, Serialize};

/// How the slab is bounded on its two sides along the roller's travel, `y = 0` and
/// `y = W`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sides {
    /// Rigid frictional plane walls, as the mould of the paper's model (the default).
    #[default]
    Walls,
    /// Periodic across the width: the slab is one period `W` of a lane that repeats
    /// along `y` ([`dem_core::PeriodicDomain`] with `y ∈ [0, W)`), so no stone meets a
    /// side wall, a stone leaving through `y = W` enters at `y = 0`, and contacts and
    /// bonds act across. The period must be at least twice the search cutoff
    /// (`2 D_max` plus the skin: 4.5 cm for PA 0/16), which dem-core checks by name.
    Periodic,
}

impl Sides {
    /// Whether the sides are walls (the default, left out of the written form).
    pub fn is_walls(&self) -> bool {
        *self == Sides::Walls
    }
}

/// The slab: plan, compacted thickness, target and initial air voids, and its sides.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Slab {
    /// Length along `x`, m.
    pub length: f64,
    /// Width along `y`, m.
    pub width: f64,
    /// Compacted thickness along `z`, m.
    pub thickness: f64,
    /// Air voids after compaction (fraction, 0–0.6).
    pub target_air_voids: f64,
    /// Air voids of the loose, uncompacted layer (fraction, `target ≤ initial < 0.7`):
    /// the state the packing makes.
    pub initial_air_voids: f64,
    /// The sides `y = 0` and `y = W` ([`Sides::Walls`] unless set; left out of the
    /// written form when walls, so walled specimens keep their bytes).
    #[serde(default, skip_serializing_if = "Sides::is_walls")]
    pub sides: Sides,
}

impl Slab {
    /// The paper's pavement model, 50 × 50 × 8 cm, 20 % target air voids (the Dutch
    /// requirement for PA), 25 % loose (an assumption: the paper's initial value is in
    /// its Fig. 11, not in the text).
    pub fn paper() -> Slab {
        Slab {
            length: 0.5,
            width: 0.5,
            thickness: 0.08,
            target_air_voids: 0.20,
            initial_air_voids: 0.25,
            sides: Sides::Walls,
        }
    }

    /// The slab with its sides `sides`.
    pub fn with_sides(mut self, sides: Sides) -> Slab {
        self.sides = sides;
        self
    }

    /// Whether the slab is periodic across its width ([`Sides::Periodic`]).
    pub fn is_periodic(&self) -> bool {
        self.sides == Sides::Periodic
    }

    /// A validated slab with walls on its sides ([`Slab::with_sides`] for others).
    pub fn new(length: f64, width: f64, thickness: f64, target: f64, initial: f64) -> Result<Slab> {
        let s = Slab {
            length,
            width,
            thickness,
            target_air_voids: target,
            initial_air_voids: initial,
            sides: Sides::Walls,
        };
        s.validate()?;
        Ok(s)
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        positive("slab.length", self.length)?;
        positive("slab.width", self.width)?;
        positive("slab.thickness", self.thickness)?;
        fraction("slab.target_air_voids", self.target_air_voids, 0.0, 0.6)?;
        fraction("slab.initial_air_voids", self.initial_air_voids, 0.0, 0.7)?;
        if self.initial_air_voids < self.target_air_voids {
            return Err(PavementError::InvalidParameter {
                field: "slab.initial_air_voids",
                value: self.initial_air_voids,
                reason: "the loose layer cannot be denser than the compacted one (initial ≥ target)",
            });
        }
        Ok(())
    }

    /// Thickness of the loose layer `H_i = H (1 − n_t)/(1 − n_i)`, m.
    pub fn loose_thickness(&self) -> f64 {
        self.thickness * (1.0 - self.target_air_voids) / (1.0 - self.initial_air_voids)
    }
    /// Plan area `L W`, m².
    pub fn area(&self) -> f64 {
        self.length * self.width
    }
}

/// Stone volume per sieve class, with the mix's volumetrics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoneBudget {
    /// The stone classes, coarsest first.
    pub classes: Vec<SieveClass>,
    /// Stone volume of each class, m³.
    pub class_volume: Vec<f64>,
    /// Total stone volume, m³.
    pub stone_volume: f64,
    /// Total void-free mortar volume, m³.
    pub mortar_volume: f64,
    /// The mix's volumetrics.
    pub volumetrics: Volumetrics,
}

impl StoneBudget {
    /// The budget of `slab` made of `mix` (module docs).
    pub fn new(mix: &MixDesign, slab: &Slab) -> Result<StoneBudget> {
        slab.validate()?;
        let vol = mix.volumetrics()?;
        let classes = mix.gradation.stone_classes(mix.cut_size_mm)?;
        let solids = slab.area() * slab.thickness * (1.0 - slab.target_air_voids);
        let stone_volume = solids * vol.stone_share;
        let class_volume = classes
            .iter()
            .map(|c| stone_volume * c.mass_fraction / vol.stone_mass_fraction)
            .collect();
        Ok(StoneBudget {
            classes,
            class_volume,
            stone_volume,
            mortar_volume: solids - stone_volume,
            volumetrics: vol,
        })
    }
}
