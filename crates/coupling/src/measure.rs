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
//!
//! **The profile of a pass** ([`PassProfile`], before rolling and after each pass) tells
//! a slab that loosens from a surface that roughens, which `h_s` alone cannot: the
//! surface along `x` (per row of columns, the mean, lowest and highest column top over
//! `y`), the quantiles and the spread of all column tops, and the air voids of layers
//! at fixed heights from the floor (`measure.profile_layer` thick, up to the highest
//! column top), which do not move with `h_s`, and bands along `x` with the stones'
//! volume in each and the band's air voids to its own surface. A layer below the
//! lowest column tops that keeps its air voids while the top third's rise says the
//! rise is the surface's; one that loosens says the skeleton dilates; bands that gain
//! or lose stones say the drum carries them along the slab, and their air voids, each
//! to its own `h_s` as the midpoint region's are, say whether a band densifies where
//! one mean `h_s` over a tilted slab cannot.

use crate::error::Result;
use dem_core::World;
use dem_core::na::Point3;
use pavement_gen::measure::{
    Region, SurfaceStrip, air_voids_layer, air_voids_voxel, column_tops, coordination, f64_or_nan,
};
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

/// Three numbers, each NaN for `null` (how `serde_json` writes a NaN).
fn f64s_or_nan<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<[f64; 3], D::Error> {
    let v = <[Option<f64>; 3]>::deserialize(d)?;
    Ok(v.map(|x| x.unwrap_or(f64::NAN)))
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
    let l = specimen.box_size[0];
    let h = surface_height(specimen, world, 0.0, l);
    let span = |z0: f64, z1: f64| -> Result<f64> {
        Ok(air_voids_layer(specimen, world, geometry, voxel, z0, z1)?.air_voids)
    };
    let whole = span(0.0, h)?;
    let bottom = span(0.0, h / 3.0)?;
    let top = span(2.0 * h / 3.0, h)?;
    let (m0, m1) = (0.5 * l - half_width, 0.5 * l + half_width);
    let (mid, _) = window_air_voids(specimen, geometry, world, m0, m1, voxel)?;
    Ok((mid, whole, top, bottom, h))
}

/// The air voids of the slab over `x ∈ [x0, x1]` (all `y`) from the floor to its own
/// surface height there (module docs): `(air voids, h_s)`, the air voids a fraction
/// counted on voxels of side `voxel` (m), `h_s` the mean column top of the window (m).
/// A window holding no stone gives `(NaN, 0)`.
pub fn window_air_voids(
    specimen: &Specimen,
    geometry: &StoneGeometry,
    world: &World,
    x0: f64,
    x1: f64,
    voxel: f64,
) -> Result<(f64, f64)> {
    let h = surface_height(specimen, world, x0, x1);
    if h <= 0.0 {
        return Ok((f64::NAN, h));
    }
    let region = Region {
        lo: Point3::new(x0, 0.0, 0.0),
        hi: Point3::new(x1, specimen.box_size[1], h),
    };
    Ok((
        air_voids_voxel(specimen, geometry, &region, voxel)?.air_voids,
        h,
    ))
}

/// The air voids of one horizontal layer of the slab ([`PassProfile::layers`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Layer {
    /// Bottom of the layer, m.
    pub z0: f64,
    /// Top of the layer, m.
    pub z1: f64,
    /// Air voids of the layer over the whole plan (fraction), exact for spheres, voxel
    /// otherwise ([`pavement_gen::measure`]).
    pub air_voids: f64,
}

/// The stones of one band of the slab along `x` ([`PassProfile::bands`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Band {
    /// Start of the band, m.
    pub x0: f64,
    /// End of the band, m.
    pub x1: f64,
    /// Share of all the stones' true volume whose stones' centres of mass lie in the
    /// band (fraction; the bands of a profile sum to 1).
    pub volume_share: f64,
    /// Volume-weighted mean height of those centres, m (NaN when the band is empty).
    #[serde(deserialize_with = "f64_or_nan")]
    pub mean_height: f64,
    /// The band's own surface height `h_s` (the mean column top over the band), m (0
    /// when no stone is there; NaN in a checkpoint written before it was kept).
    #[serde(default = "nan", deserialize_with = "f64_or_nan")]
    pub height: f64,
    /// Air voids of the band from the floor to its own `height`, voxel-counted as the
    /// midpoint region is ([`window_air_voids`]; fraction, NaN for an empty band or a
    /// checkpoint written before it was kept). A slab the drum tilts reads as loosening
    /// to one mean `h_s` (a heap at one end lifts it over the hollow at the other);
    /// each band to its own surface does not.
    #[serde(default = "nan", deserialize_with = "f64_or_nan")]
    pub air_voids: f64,
}

fn nan() -> f64 {
    f64::NAN
}

/// The slab's surface and its air voids at fixed heights at one moment (module docs):
/// before rolling (`pass` 0) and at the end of each pass.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PassProfile {
    /// Pass just ended (0: before rolling).
    pub pass: u32,
    /// Surface height `h_s` over the whole slab (the mean column top), m.
    pub height: f64,
    /// The 10 %, 50 % and 90 % quantiles of the column tops over the plan, m (NaN when
    /// no column holds a body).
    #[serde(deserialize_with = "f64s_or_nan")]
    pub quantiles: [f64; 3],
    /// Standard deviation of the column tops about `h_s`, m.
    pub roughness: f64,
    /// The surface along `x`: per row of `D_max/2` columns, the mean, lowest and highest
    /// column top over `y`, m.
    pub surface: Vec<SurfaceStrip>,
    /// Layers `[k·t, (k+1)·t]` from the floor, `t` = `measure.profile_layer`, up to the
    /// highest column top.
    pub layers: Vec<Layer>,
    /// The stones along the slab: bands `[k·b, (k+1)·b]` from `x = 0`, `b` the
    /// midpoint region's width `2a`, the last one cut at `L`. Mass moved along the slab
    /// (the drum carrying stones ahead of it or behind it) shows here, at constant
    /// total, and each band's air voids to its own surface. Empty in a checkpoint
    /// written before bands were kept.
    #[serde(default)]
    pub bands: Vec<Band>,
}

impl PassProfile {
    /// The air voids of the bands lying within `x ∈ [x0, x1]` (m) taken together, each
    /// to its own surface (fraction): their solids over their boxes,
    /// `n = 1 − Σ_k (1 − n_k) V_k / Σ_k V_k` with `V_k = (x1_k − x0_k)·W·h_k` (from
    /// `n_k = 1 − V_{s,k}/(φ_s V_k)`, the width `W` cancelling). Bands without a
    /// surface or air voids (empty, or a checkpoint written before they were kept) are
    /// left out; NaN when none is left. Over the whole slab this is the density a tilted
    /// surface does not hide (module docs).
    pub fn banded_air_voids(&self, x0: f64, x1: f64) -> f64 {
        let (mut solid, mut boxes) = (0.0, 0.0);
        for b in &self.bands {
            if b.x0 < x0 || b.x1 > x1 || !(b.air_voids.is_finite() && b.height > 0.0) {
                continue;
            }
            let v = (b.x1 - b.x0) * b.height;
            solid += (1.0 - b.air_voids) * v;
            boxes += v;
        }
        if boxes > 0.0 {
            1.0 - solid / boxes
        } else {
            f64::NAN
        }
    }
}

/// The stones' volume shares and mean heights in bands of width `band` (m, > 0) along
/// the slab ([`PassProfile::bands`]), by each stone's centre of mass (a sphere's centre;
/// a clump's centre of mass in `world`), a centre outside `[0, L]` counted in the end
/// band it is nearest; and each band's surface height and air voids to it
/// ([`window_air_voids`], voxels of side `voxel`, m).
pub fn bands_along_x(
    specimen: &Specimen,
    geometry: &StoneGeometry,
    world: &World,
    band: f64,
    voxel: f64,
) -> Result<Vec<Band>> {
    let l = specimen.box_size[0];
    // At least one band; `ceil` of a finite ratio of two positive lengths.
    let n = ((l / band).ceil() as usize).max(1);
    let mut vol = vec![0.0; n];
    let mut moment = vec![0.0; n];
    let mut total = 0.0;
    for (i, stone) in specimen.stones.iter().enumerate() {
        let c = match specimen.model {
            StoneModel::Spheres => world.bodies().position(i),
            StoneModel::Clumps { .. } => world.clumps().position(i),
        };
        // The float-to-integer cast saturates: a centre before x = 0 lands in band 0.
        let k = ((c.x / band) as usize).min(n - 1);
        vol[k] += stone.volume;
        moment[k] += stone.volume * c.z;
        total += stone.volume;
    }
    (0..n)
        .map(|k| {
            let (x0, x1) = (k as f64 * band, ((k + 1) as f64 * band).min(l));
            let (air_voids, height) = window_air_voids(specimen, geometry, world, x0, x1, voxel)?;
            Ok(Band {
                x0,
                x1,
                volume_share: if total > 0.0 { vol[k] / total } else { 0.0 },
                mean_height: if vol[k] > 0.0 {
                    moment[k] / vol[k]
                } else {
                    f64::NAN
                },
                height,
                air_voids,
            })
        })
        .collect()
}

/// The profile of the world now ([`PassProfile`], module docs): layers `layer` thick
/// (m, > 0), bands along the slab `band` wide (m, > 0), voxels of side `voxel` for
/// clumps. `specimen` must hold the world's current poses.
#[allow(clippy::too_many_arguments)]
pub fn pass_profile(
    specimen: &Specimen,
    geometry: &StoneGeometry,
    world: &World,
    layer: f64,
    band: f64,
    voxel: f64,
    pass: u32,
) -> Result<PassProfile> {
    let l = specimen.box_size[0];
    let tops = column_tops(specimen, world, 0.0, l);
    let highest = tops.filled().fold(0.0, f64::max);
    // Whole layers up to the highest top; `ceil` of a finite ratio of two positive
    // lengths, and at least one layer.
    let n = ((highest / layer).ceil() as usize).max(1);
    let mut layers = Vec::with_capacity(n);
    for k in 0..n {
        let (z0, z1) = (k as f64 * layer, (k + 1) as f64 * layer);
        let air_voids = air_voids_layer(specimen, world, geometry, voxel, z0, z1)?.air_voids;
        layers.push(Layer { z0, z1, air_voids });
    }
    Ok(PassProfile {
        pass,
        height: tops.mean(),
        quantiles: [tops.quantile(0.1), tops.quantile(0.5), tops.quantile(0.9)],
        roughness: tops.roughness(),
        surface: tops.along_x(),
        layers,
        bands: bands_along_x(specimen, geometry, world, band, voxel)?,
    })
}

/// Mean stone coordination number of the world.
pub fn mean_coordination(world: &World, stones: usize) -> f64 {
    coordination(world, stones).mean
}
