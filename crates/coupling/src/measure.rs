//! What a compaction run measures (Fig. 11): air voids of the midpoint region, of the
//! whole slab and of its top and bottom thirds, the coordination, the bonds, and the
//! roller.
//!
//! **The slab's height.** The top of a granular slab is rough and falls as it
//! compacts. Its height `h_s` over a plan window is the mean, over square columns of
//! side `D_max/2` (`D_max` the largest stone), of the highest stone top in each column
//! (columns holding no stone are skipped). The regions are boxes from the floor to
//! `h_s`: the whole slab, the thirds `[0, h_s/3]` and `[2h_s/3, h_s]`, and the midpoint
//! region `|x − L/2| ≤ a` (all `y`, its own `h_s`). Air voids follow
//! [`pavement_gen::measure`]: `n = 1 − V_s/(φ_s V)` with the stones' true volume,
//! exact for spheres in regions spanning the plan, voxel counts otherwise.

use crate::error::Result;
use dem_core::World;
use dem_core::na::Point3;
use pavement_gen::measure::{Region, air_voids_exact, air_voids_voxel, coordination};
use pavement_gen::{Specimen, StoneGeometry, StoneModel};
use serde::{Deserialize, Serialize};

/// The height `h_s` of the slab's surface over `x ∈ [x0, x1]` (module docs), m: moved
/// to [`pavement_gen::measure::surface_height`], which the packing reports too.
pub use pavement_gen::measure::surface_height;

/// One record of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// Simulated time, s.
    pub time: f64,
    /// DEM cycles so far.
    pub cycle: u64,
    /// Pass (1-based) the record belongs to.
    pub pass: u32,
    /// Drum centre `x`, m.
    pub drum_x: f64,
    /// Drum centre `z`, m.
    pub drum_z: f64,
    /// Sinkage of the drum below its first resting height, m.
    pub sinkage: f64,
    /// Vertical reaction of the slab on the drum, N.
    pub reaction: f64,
    /// Air voids of the midpoint region (fraction).
    pub air_voids_mid: f64,
    /// Air voids of the whole slab (fraction).
    pub air_voids: f64,
    /// Air voids of the top third (fraction).
    pub air_voids_top: f64,
    /// Air voids of the bottom third (fraction).
    pub air_voids_bottom: f64,
    /// Slab height `h_s`, m.
    pub height: f64,
    /// Mean stone coordination number.
    pub coordination: f64,
    /// Intact bonds.
    pub bonds_intact: u64,
    /// Bonds broken so far (tension + shear).
    pub bonds_broken: u64,
    /// Bonds re-glued so far.
    pub bonds_reglued: u64,
    /// Mean temperature over the intact bonds' contact points, °C; NaN when no bond
    /// is intact. JSON has no NaN: `serde_json` writes it as `null`, which is read
    /// back as NaN, so the checkpoint of a run whose bonds have all broken resumes.
    #[serde(deserialize_with = "f64_or_nan")]
    pub bond_temperature: f64,
    /// Kinetic energy of the stones, J.
    pub kinetic_energy: f64,
}

/// A number, or NaN for `null` (how `serde_json` writes a NaN).
fn f64_or_nan<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// The air voids of the regions of the module docs: `(midpoint, whole, top, bottom,
/// h_s)`. `specimen` must hold the world's current poses.
pub fn air_voids(
    specimen: &Specimen,
    geometry: &StoneGeometry,
    world: &World,
    half_width: f64,
    voxel: f64,
) -> Result<(f64, f64, f64, f64, f64)> {
    let [l, w, _] = specimen.box_size;
    let h = surface_height(specimen, world, 0.0, l);
    let (m0, m1) = (0.5 * l - half_width, 0.5 * l + half_width);
    let hm = surface_height(specimen, world, m0, m1);
    let span = |z0: f64, z1: f64| -> Result<f64> {
        let r = Region::layer(specimen, z0, z1);
        Ok(match specimen.model {
            StoneModel::Spheres => air_voids_exact(specimen, world, &r)?.air_voids,
            StoneModel::Clumps { .. } => air_voids_voxel(specimen, geometry, &r, voxel)?.air_voids,
        })
    };
    let whole = span(0.0, h)?;
    let bottom = span(0.0, h / 3.0)?;
    let top = span(2.0 * h / 3.0, h)?;
    let mid_region = Region {
        lo: Point3::new(m0, 0.0, 0.0),
        hi: Point3::new(m1, w, hm),
    };
    let mid = air_voids_voxel(specimen, geometry, &mid_region, voxel)?.air_voids;
    Ok((mid, whole, top, bottom, h))
}

/// Mean stone coordination number of the world.
pub fn mean_coordination(world: &World, stones: usize) -> f64 {
    coordination(world, stones).mean
}
