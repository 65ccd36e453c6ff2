//! A packing scene: everything that makes one specimen, as one TOML file (`ihc pack
//! SCENE.toml`; `ihc pack --print-default` prints [`PackScene::default`]).
//!
//! ```toml
//! seed = 1
//! pebbles = 0            # 0: spheres; else clumps of this many pebbles (1–64)
//!
//! [slab]                 # crate::slab::Slab, all five fields
//! length = 0.15
//! width = 0.15
//! thickness = 0.08
//! target_air_voids = 0.2
//! initial_air_voids = 0.25
//!
//! [mix]                  # crate::mix::MixDesign; omit for PA 0/16 (Table 1)
//! # [mix.gradation] sieves_mm = [...], cumulative_retained = [...]
//! #                 (or retained_by_weight = [...])
//!
//! [pack]                 # crate::pack::PackOptions; any subset
//! shrink = 50.0
//! stages = 10
//!
//! [measure]
//! voxel_size = 0.00025   # m, voxel air voids of clumps
//! ```
//!
//! Every table but `[slab]` and `[mix]` may give any subset of its keys; the rest keep
//! the defaults. `[slab]` and `[mix]` are read whole (their fields depend on each
//! other: a target needs its initial air voids, a cut size needs its gradation).
//! Unknown keys are refused with the key and its line ([`PavementError::Scene`]); values
//! are then checked field by field ([`PackScene::validate`]).
//!
//! The default is the reduced slab of 15 × 15 × 8 cm of PA 0/16 in spheres (about
//! 7,900 stones), which packs in about a minute and a half on two cores.

use crate::error::{PavementError, Result, positive};
use crate::mix::MixDesign;
use crate::pack::{PackOptions, PackProgress, Packed, pack};
use crate::shape::StoneModel;
use crate::slab::Slab;
use serde::{Deserialize, Serialize};

/// Most pebbles per clump a scene may ask for (the fit's own limit,
/// [`crate::shape::fit_clump`]).
pub const MAX_PEBBLES: usize = 64;

/// A packing scene (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PackScene {
    /// Seed of the stones' sizes, shapes and placement (portable ChaCha8 streams: the
    /// same specimen bits on every machine and thread count).
    pub seed: u64,
    /// Pebbles per stone: 0 for spheres, else clumps of this many pebbles (1–64)
    /// fitted to the five polyhedra of Fig. 3.
    pub pebbles: usize,
    /// The slab: plan, compacted thickness, target and initial air voids.
    pub slab: Slab,
    /// The mix design (gradation, cut size, binder content, densities).
    pub mix: MixDesign,
    /// The shrink-and-grow procedure (Fig. 8) and the settling.
    pub pack: PackOptions,
    /// How the packed specimen is measured.
    pub measure: PackMeasure,
}

/// How a packed specimen is measured ([`crate::report`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PackMeasure {
    /// Cell side of the voxel air-void counts (clumps, and regions a closed form does
    /// not cover), m. The count's error is reported beside each figure
    /// ([`crate::measure::AirVoids::error`]).
    pub voxel_size: f64,
}

impl Default for PackMeasure {
    /// 0.25 mm: an eighth of the smallest stone (2 mm); at this cell the voxel air
    /// voids of a sphere specimen are within 0.1 point of the closed form
    /// (verification case `pack-voxel-convergence`).
    fn default() -> Self {
        PackMeasure { voxel_size: 2.5e-4 }
    }
}

impl Default for PackScene {
    /// The reduced slab of the module docs: 15 × 15 × 8 cm of PA 0/16, spheres, 20 %
    /// target and 25 % loose air voids, seed 1, the paper's `S = 50` in 10 stages.
    fn default() -> Self {
        PackScene {
            seed: 1,
            pebbles: 0,
            slab: Slab {
                length: 0.15,
                width: 0.15,
                thickness: 0.08,
                target_air_voids: 0.20,
                initial_air_voids: 0.25,
                sides: crate::slab::Sides::Walls,
            },
            mix: MixDesign::pa_0_16(),
            pack: PackOptions::default(),
            measure: PackMeasure::default(),
        }
    }
}

impl PackScene {
    /// Parses a TOML scene; missing keys keep the defaults, unknown keys and bad values
    /// are refused with the key and line ([`PavementError::Scene`]), and the result is
    /// validated ([`PackScene::validate`]).
    pub fn from_toml(text: &str) -> Result<PackScene> {
        let scene: PackScene =
            toml::from_str(text).map_err(|e| PavementError::Scene(e.to_string()))?;
        scene.validate()?;
        Ok(scene)
    }

    /// The scene as TOML (every key, so that the printed default is a complete
    /// template).
    pub fn to_toml(&self) -> String {
        // Plain data of finite numbers: serialising cannot fail.
        toml::to_string(self).unwrap_or_default()
    }

    /// Checks every value; the error names the field.
    pub fn validate(&self) -> Result<()> {
        if self.pebbles > MAX_PEBBLES {
            return Err(PavementError::InvalidParameter {
                field: "pebbles",
                value: self.pebbles as f64,
                reason: "must be 0 (spheres) or 1 to 64 pebbles per clump",
            });
        }
        self.slab.validate()?;
        self.mix.validate()?;
        self.pack.validate()?;
        positive("measure.voxel_size", self.measure.voxel_size)?;
        // A cell larger than the smallest stone would count it as a point.
        let smallest = self.mix.cut_size_mm * 1e-3;
        if self.measure.voxel_size > 0.5 * smallest {
            return Err(PavementError::InvalidParameter {
                field: "measure.voxel_size",
                value: self.measure.voxel_size,
                reason: "must be at most half the cut size (the smallest stone)",
            });
        }
        Ok(())
    }

    /// The stone model: spheres for `pebbles = 0`, else clumps.
    pub fn model(&self) -> StoneModel {
        if self.pebbles == 0 {
            StoneModel::Spheres
        } else {
            StoneModel::Clumps {
                pebbles: self.pebbles,
            }
        }
    }

    /// Packs the scene's specimen ([`crate::pack::pack`]), reporting progress.
    pub fn pack(&self, progress: &mut dyn FnMut(&PackProgress)) -> Result<Packed> {
        self.validate()?;
        pack(
            &self.mix,
            &self.slab,
            self.model(),
            self.seed,
            &self.pack,
            progress,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_round_trips_through_toml() {
        let d = PackScene::default();
        let back = PackScene::from_toml(&d.to_toml()).unwrap();
        assert_eq!(back, d);
    }

    #[test]
    fn empty_file_is_the_default() {
        assert_eq!(PackScene::from_toml("").unwrap(), PackScene::default());
    }

    #[test]
    fn a_subset_of_pack_keys_keeps_the_rest() {
        let s = PackScene::from_toml("pebbles = 4\n[pack]\nstages = 5\n").unwrap();
        assert_eq!(s.pebbles, 4);
        assert_eq!(s.pack.stages, 5);
        assert_eq!(s.pack.shrink, PackOptions::default().shrink);
        assert_eq!(s.model(), StoneModel::Clumps { pebbles: 4 });
    }

    #[test]
    fn unknown_key_is_named_with_its_line() {
        let e = PackScene::from_toml("seed = 2\n[pack]\nshrinkk = 40.0\n").unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("shrinkk"), "{msg}");
        assert!(msg.contains("line 3"), "{msg}");
    }

    #[test]
    fn out_of_range_values_name_the_field() {
        let cases = [
            ("pebbles = 65\n", "pebbles"),
            ("[pack]\nshrink = 0.5\n", "pack.shrink"),
            ("[measure]\nvoxel_size = 0.0015\n", "measure.voxel_size"),
            ("[measure]\nvoxel_size = -1.0\n", "measure.voxel_size"),
            (
                "[slab]\nlength = 0.1\nwidth = 0.1\nthickness = 0.05\n\
                 target_air_voids = 0.3\ninitial_air_voids = 0.25\n",
                "slab.initial_air_voids",
            ),
        ];
        for (text, field) in cases {
            let msg = PackScene::from_toml(text).unwrap_err().to_string();
            assert!(msg.contains(field), "{text:?}: {msg}");
        }
    }

    #[test]
    fn a_gradation_by_weight_is_read() {
        // Table 1 of the paper as % retained per sieve (differences of its cumulative
        // curve): the scene must give the same gradation as the built-in one.
        let g = crate::Gradation::pa_0_16();
        let sieves: Vec<String> = g.sieves_mm().iter().map(|s| format!("{s:?}")).collect();
        let by_weight: Vec<String> = g
            .retained_by_weight()
            .iter()
            .map(|s| format!("{s:?}"))
            .collect();
        let m = MixDesign::pa_0_16();
        let text = format!(
            "[mix]\ncut_size_mm = {:?}\nbinder_content = {:?}\nstone_density = {:?}\n\
             sand_density = {:?}\nfiller_density = {:?}\nbinder_density = {:?}\n\
             [mix.gradation]\nsieves_mm = [{}]\nretained_by_weight = [{}]\n",
            m.cut_size_mm,
            m.binder_content,
            m.stone_density,
            m.sand_density,
            m.filler_density,
            m.binder_density,
            sieves.join(", "),
            by_weight.join(", ")
        );
        let s = PackScene::from_toml(&text).unwrap();
        for (a, b) in s
            .mix
            .gradation
            .cumulative_retained()
            .iter()
            .zip(g.cumulative_retained())
        {
            // Differences then sums of the same decimals: a few ulps.
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
    }
}
