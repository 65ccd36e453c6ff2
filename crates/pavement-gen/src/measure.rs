//! Measurements of a specimen: air voids in a box region, coordination numbers, the
//! gradation by mass, the height of the free surface, and the air-void profile by
//! thirds of the depth.
//!
//! # The free surface
//!
//! The box holds exactly the solids of the initial air voids, so the air voids of the
//! whole box are the set value by construction (less any overlap left). A specimen
//! settled under gravity sinks below the lid and leaves a rough free top: its height
//! `h_s` ([`surface_height`]) is the mean, over square columns of side `D_max/2`, of the
//! highest body top in each column, and the air voids below it ([`air_voids_to`]) are
//! those of the specimen as it stands (the figure a compaction run starts from).
//!
//! # Air voids
//!
//! The mortar travels with the stones ([`crate::mix`]), so a region of volume `V`
//! holding the stone volume `V_s` has the air voids `n = 1 − V_s/(φ_s V)`; `V_s` is the
//! stones' true volume (polyhedra, not pebbles) inside the region.
//!
//! Across a periodic width ([`crate::Sides::Periodic`]) a stone straddling a side is
//! counted whole: the layers of the plan take all of its slices, the voxel count adds
//! its image across the period, and a lens is taken through the nearest image.
//!
//! - **Exact** (spheres, regions spanning the box's plan `[0, L] × [0, W]`): a sphere of
//!   radius `R` at height `z_c` holds between `z₀` and `z₁` the volume
//!   `π [R² t − t³/3]` over `t = z − z_c` clipped to `[−R, R]` (the slice areas
//!   `π(R² − t²)` integrated). Overlapping spheres would count their lens twice; the
//!   lens `π (R₁ + R₂ − d)² (d² + 2d(R₁ + R₂) − 3(R₁ − R₂)²)/(12 d)` of each touching pair
//!   whose contact point lies in the region is subtracted, and the sum of all lenses is
//!   reported as [`AirVoids::overlap_volume`].
//! - **Voxel** (any stones, any box region): the region is cut into cubic cells of side
//!   `h` (adjusted to fit), and a cell is solid when its centre lies in a stone (the
//!   polyhedron by its face planes, or the sphere). Each stone counts its own cells: its
//!   true volume clipped to the region. Where the polyhedra of two clumps interpenetrate
//!   (the pebbles, not the polyhedra, make the contacts, and they leave the corners
//!   free) both count, as both stones are whole in the mix; the interpenetrated volume
//!   (the per-stone sum less the union of the cells) is reported as
//!   [`AirVoids::overlap_volume`], a measure of the clump's shape fidelity. The error is
//!   estimated as the change from the same count at `2h`, `|n(h) − n(2h)|`
//!   (first-order convergence of the boundary cells), reported as [`AirVoids::error`].

use crate::error::{PavementError, Result, positive};
use crate::polyhedron::Polyhedron;
use crate::shape::StoneModel;
use crate::specimen::{Specimen, StoneGeometry};
use dem_core::World;
use dem_core::na::{Point3, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// An axis-aligned box region, m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Region {
    /// Lower corner, m.
    pub lo: Point3<f64>,
    /// Upper corner, m.
    pub hi: Point3<f64>,
}

impl Region {
    /// The slab of the specimen's box plan between heights `z0 < z1` (m).
    pub fn layer(specimen: &Specimen, z0: f64, z1: f64) -> Region {
        let [l, w, _] = specimen.box_size;
        Region {
            lo: Point3::new(0.0, 0.0, z0),
            hi: Point3::new(l, w, z1),
        }
    }
    /// The whole box.
    pub fn whole(specimen: &Specimen) -> Region {
        Region::layer(specimen, 0.0, specimen.box_size[2])
    }
    /// Volume, m³.
    pub fn volume(&self) -> f64 {
        let e = self.hi - self.lo;
        e.x * e.y * e.z
    }
    fn validate(&self) -> Result<()> {
        let e = self.hi - self.lo;
        for k in 0..3 {
            if !(self.lo[k].is_finite() && self.hi[k].is_finite() && e[k] > 0.0) {
                return Err(PavementError::InvalidParameter {
                    field: "region",
                    value: e[k],
                    reason: "corners must be finite with hi > lo on every axis",
                });
            }
        }
        Ok(())
    }
}

/// How air voids were measured.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum AirVoidMethod {
    /// Closed form (spheres).
    Exact,
    /// Voxel count with cells of this side, m.
    Voxel {
        /// Cell side, m.
        cell: f64,
    },
}

/// Air voids of a region.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AirVoids {
    /// Air voids (fraction).
    pub air_voids: f64,
    /// True stone volume inside the region, m³.
    pub stone_volume: f64,
    /// Volume of the region, m³.
    pub region_volume: f64,
    /// The method.
    pub method: AirVoidMethod,
    /// Estimated error of `air_voids` (0 for the closed form, which is exact up to the
    /// overlaps reported apart).
    pub error: f64,
    /// Volume counted twice: the lenses of touching spheres (exact method), or the
    /// interpenetration of the stones' polyhedra (voxel method), m³.
    pub overlap_volume: f64,
}

/// Exact air voids of a sphere specimen in `region`, which must span the box plan
/// (module docs). Overlaps are taken from the touching contacts of `world`, the world
/// of the specimen (body `i` is stone `i`).
pub fn air_voids_exact(specimen: &Specimen, world: &World, region: &Region) -> Result<AirVoids> {
    region.validate()?;
    if specimen.model != StoneModel::Spheres {
        return Err(PavementError::InvalidParameter {
            field: "model",
            value: 0.0,
            reason: "the closed form is for spheres; use air_voids_voxel for clumps",
        });
    }
    let [l, w, _] = specimen.box_size;
    if region.lo.x > 0.0 || region.lo.y > 0.0 || region.hi.x < l || region.hi.y < w {
        return Err(PavementError::InvalidParameter {
            field: "region",
            value: region.volume(),
            reason: "the closed form needs a region spanning the box plan [0, L] x [0, W]",
        });
    }
    let (z0, z1) = (region.lo.z, region.hi.z);
    let mut v = 0.0;
    for (i, s) in specimen.stones.iter().enumerate() {
        let r = 0.5 * s.size;
        let zc = specimen.origin[i].z;
        let a = (z0 - zc).clamp(-r, r);
        let b = (z1 - zc).clamp(-r, r);
        let f = |t: f64| r * r * t - t * t * t / 3.0;
        v += PI * (f(b) - f(a));
    }
    let c = world.contacts();
    let bodies = world.bodies();
    let mut lens_all = 0.0;
    for k in 0..c.len() {
        if c.state(k).overlap <= 0.0 {
            continue;
        }
        let (i, j) = c.pair(k);
        let (r1, r2) = (bodies.radius(i), bodies.radius(j));
        let p1 = bodies.position(i);
        // Through the nearest image across a periodic width (the identity otherwise).
        let branch = world.periodic().min_image(bodies.position(j) - p1);
        let p2 = p1 + branch;
        let d = branch.norm();
        if d <= 0.0 || d >= r1 + r2 {
            continue;
        }
        let lens =
            PI * (r1 + r2 - d).powi(2) * (d * d + 2.0 * d * (r1 + r2) - 3.0 * (r1 - r2).powi(2))
                / (12.0 * d);
        lens_all += lens;
        // The contact point: on the line of centres, where the two caps meet.
        let t = (d * d + r1 * r1 - r2 * r2) / (2.0 * d * d);
        let zc = p1.z + t * (p2.z - p1.z);
        if zc >= z0 && zc < z1 {
            v -= lens;
        }
    }
    let vol = specimen.mix.volumetrics()?;
    Ok(AirVoids {
        air_voids: vol.air_voids(v, region.volume()),
        stone_volume: v,
        region_volume: region.volume(),
        method: AirVoidMethod::Exact,
        error: 0.0,
        overlap_volume: lens_all,
    })
}

/// Voxel air voids of any specimen in any `region` with cells of side about `cell` (m),
/// with the error estimate of the module docs.
pub fn air_voids_voxel(
    specimen: &Specimen,
    geometry: &StoneGeometry,
    region: &Region,
    cell: f64,
) -> Result<AirVoids> {
    region.validate()?;
    positive("cell", cell)?;
    let fine = voxel_volume(specimen, geometry, region, cell)?;
    let coarse = voxel_volume(specimen, geometry, region, 2.0 * cell)?;
    let vol = specimen.mix.volumetrics()?;
    let n = vol.air_voids(fine.0, region.volume());
    let n2 = vol.air_voids(coarse.0, region.volume());
    Ok(AirVoids {
        air_voids: n,
        stone_volume: fine.0,
        region_volume: region.volume(),
        method: AirVoidMethod::Voxel { cell: fine.1 },
        error: (n - n2).abs(),
        overlap_volume: fine.2,
    })
}

/// Largest number of voxels one count may use.
pub const MAX_VOXELS: f64 = 4.0e9;

/// Solid volume counted on the grid (per stone, summed), the cell side used, and the
/// volume counted by more than one stone.
fn voxel_volume(
    specimen: &Specimen,
    geometry: &StoneGeometry,
    region: &Region,
    cell: f64,
) -> Result<(f64, f64, f64)> {
    let e = region.hi - region.lo;
    let n = [0, 1, 2].map(|k| (e[k] / cell).round().max(1.0) as usize);
    let total = n[0] as f64 * n[1] as f64 * n[2] as f64;
    if total > MAX_VOXELS {
        return Err(PavementError::InvalidParameter {
            field: "cell",
            value: cell,
            reason: "too fine for this region (more than MAX_VOXELS cells)",
        });
    }
    let h = Vector3::new(e.x / n[0] as f64, e.y / n[1] as f64, e.z / n[2] as f64);
    let mut bits = vec![0u64; (total as usize).div_ceil(64)];
    let mut own = 0u64;
    let planes: Vec<Vec<(Vector3<f64>, f64)>> = geometry
        .shapes
        .iter()
        .map(|s| s.polyhedron.planes())
        .collect();
    let reach: Vec<f64> = geometry
        .shapes
        .iter()
        .map(|s| {
            s.polyhedron
                .vertices()
                .iter()
                .map(|v| v.coords.norm())
                .fold(0.0, f64::max)
        })
        .collect();
    // Across a periodic width a stone near one side also fills the cells of its image
    // near the other: each stone is counted at `o`, `o − W e_y` and `o + W e_y`, the
    // images that miss the region costing nothing (their cell ranges are empty).
    let width = specimen.box_size[1];
    let images: &[f64] = if specimen.slab.is_periodic() {
        &[0.0, -width, width]
    } else {
        &[0.0]
    };
    for (i, s) in specimen.stones.iter().enumerate() {
        for &shift in images {
            let o = specimen.origin[i] + Vector3::new(0.0, shift, 0.0);
            let (rad, inv_q) = match specimen.model {
                StoneModel::Spheres => (0.5 * s.size, None),
                StoneModel::Clumps { .. } => (
                    reach[s.shape as usize] * s.size,
                    Some(specimen.orientation[i].inverse()),
                ),
            };
            let mut lo = [0usize; 3];
            let mut hi = [0usize; 3];
            for k in 0..3 {
                let a = ((o[k] - rad - region.lo[k]) / h[k]).floor();
                let b = ((o[k] + rad - region.lo[k]) / h[k]).ceil();
                lo[k] = a.clamp(0.0, n[k] as f64) as usize;
                hi[k] = b.clamp(0.0, n[k] as f64) as usize;
            }
            for iz in lo[2]..hi[2] {
                for iy in lo[1]..hi[1] {
                    for ix in lo[0]..hi[0] {
                        let x = Point3::new(
                            region.lo.x + (ix as f64 + 0.5) * h.x,
                            region.lo.y + (iy as f64 + 0.5) * h.y,
                            region.lo.z + (iz as f64 + 0.5) * h.z,
                        );
                        let inside = match inv_q {
                            None => (x - o).norm_squared() <= rad * rad,
                            Some(q) => {
                                let y = Point3::from(q * (x - o) / s.size);
                                Polyhedron::contains(&planes[s.shape as usize], &y)
                            }
                        };
                        if inside {
                            own += 1;
                            let idx = (iz * n[1] + iy) * n[0] + ix;
                            bits[idx / 64] |= 1u64 << (idx % 64);
                        }
                    }
                }
            }
        }
    }
    let union: u64 = bits.iter().map(|b| b.count_ones() as u64).sum();
    let cell_volume = h.x * h.y * h.z;
    Ok((
        own as f64 * cell_volume,
        h.x.max(h.y).max(h.z),
        (own - union) as f64 * cell_volume,
    ))
}

/// Coordination numbers of the stones: for each stone the number of other stones it
/// touches (a clump counts stones, not pebbles; wall contacts are not counted).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Coordination {
    /// Per stone, in stone order.
    pub per_stone: Vec<u32>,
    /// Mean over the stones `n̄_c`.
    pub mean: f64,
}

/// The coordination numbers of the stones of `world` (a world of
/// [`Specimen::world`]: body or clump `i` is stone `i`).
pub fn coordination(world: &World, stones: usize) -> Coordination {
    let c = world.contacts();
    let b = world.bodies();
    let stone_of = |i: usize| b.clump_of(i).unwrap_or(i);
    let mut pairs: Vec<(usize, usize)> = (0..c.len())
        .filter(|&k| c.state(k).overlap > 0.0)
        .map(|k| {
            let (i, j) = c.pair(k);
            let (a, bb) = (stone_of(i), stone_of(j));
            (a.min(bb), a.max(bb))
        })
        .filter(|(a, bb)| a != bb)
        .collect();
    pairs.sort_unstable();
    pairs.dedup();
    let mut per_stone = vec![0u32; stones];
    for (a, bb) in &pairs {
        per_stone[*a] += 1;
        per_stone[*bb] += 1;
    }
    let mean = if stones > 0 {
        2.0 * pairs.len() as f64 / stones as f64
    } else {
        0.0
    };
    Coordination { per_stone, mean }
}

/// The gradation of a specimen by mass: each stone sieved by its size (it is retained on
/// the largest sieve not above its sieve size), the material below the cut in the mix
/// design's share. Returns the cumulative % retained on each sieve of the mix's
/// gradation down to the cut size.
pub fn specimen_gradation(specimen: &Specimen) -> Result<Vec<f64>> {
    gradation_of(&specimen.mix, &specimen.stones)
}

/// The gradation by mass of `stones` made of `mix` (see [`specimen_gradation`]).
pub fn gradation_of(
    mix: &crate::mix::MixDesign,
    stones: &[crate::stones::Stone],
) -> Result<Vec<f64>> {
    let g = &mix.gradation;
    let vol = mix.volumetrics()?;
    let sieves = g.sieves_mm();
    let cut = sieves
        .iter()
        .position(|&s| s == mix.cut_size_mm)
        .unwrap_or(sieves.len() - 1);
    let mut retained = vec![0.0; cut + 1];
    for s in stones {
        let d_mm = s.size * 1e3;
        // Largest sieve not above the size (ties: retained on that sieve).
        let k = sieves
            .iter()
            .position(|&a| a <= d_mm)
            .unwrap_or(cut)
            .min(cut);
        retained[k] += s.volume;
    }
    let total: f64 = retained.iter().sum();
    let mut acc = 0.0;
    Ok(retained
        .iter()
        .map(|v| {
            acc += v;
            100.0 * vol.stone_mass_fraction * acc / total
        })
        .collect())
}

/// Air voids of the bottom, middle and top thirds of the box height (the paper's
/// Fig. 11c,d), exact for spheres, voxel (cells `cell`) otherwise.
pub fn air_void_profile(
    specimen: &Specimen,
    world: &World,
    geometry: &StoneGeometry,
    cell: f64,
) -> Result<[AirVoids; 3]> {
    air_void_profile_to(specimen, world, geometry, cell, specimen.box_size[2])
}

/// Air voids of the whole plan from the floor to `top` (m), exact for spheres, voxel
/// (cells `cell`) otherwise: with `top` the [`surface_height`], the air voids of the
/// specimen below its free surface, which a settled specimen leaves under the lid.
pub fn air_voids_to(
    specimen: &Specimen,
    world: &World,
    geometry: &StoneGeometry,
    cell: f64,
    top: f64,
) -> Result<AirVoids> {
    air_voids_layer(specimen, world, geometry, cell, 0.0, top)
}

/// Air voids of the layer `z ∈ [z0, z1]` (m) over the whole plan, exact for spheres,
/// voxel (cells `cell`) otherwise: the one dispatch between the two methods for layers
/// of the plan.
pub fn air_voids_layer(
    specimen: &Specimen,
    world: &World,
    geometry: &StoneGeometry,
    cell: f64,
    z0: f64,
    z1: f64,
) -> Result<AirVoids> {
    let r = Region::layer(specimen, z0, z1);
    match specimen.model {
        StoneModel::Spheres => air_voids_exact(specimen, world, &r),
        StoneModel::Clumps { .. } => air_voids_voxel(specimen, geometry, &r, cell),
    }
}

/// Air voids of the bottom, middle and top thirds of the height `top` (m) over the
/// whole plan, as [`air_void_profile`] does for the box; with `top` the
/// [`surface_height`], the thirds of the settled specimen.
pub fn air_void_profile_to(
    specimen: &Specimen,
    world: &World,
    geometry: &StoneGeometry,
    cell: f64,
    top: f64,
) -> Result<[AirVoids; 3]> {
    let h = top;
    let third = |k: usize| {
        let (z0, z1) = (h * k as f64 / 3.0, h * (k + 1) as f64 / 3.0);
        air_voids_layer(specimen, world, geometry, cell, z0, z1)
    };
    Ok([third(0)?, third(1)?, third(2)?])
}

/// The tops of the plan's square columns over `x ∈ [x0, x1]` (all `y ∈ [0, W)`): the
/// grid of [`surface_height`], columns of side `D_max/2` (`D_max` the largest stone)
/// from `x0`, and in each the highest body top `z + r` (for clumps the pebbles), m.
///
/// **Invariant:** `tops.len() == nx · ny`, column `(ix, iy)` at `tops[iy · nx + ix]`;
/// a column holding no body centre is `f64::NEG_INFINITY`.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnTops {
    /// Start of the window along `x`, m.
    pub x0: f64,
    /// Column side, m.
    pub cell: f64,
    /// Columns along `x`.
    pub nx: usize,
    /// Columns along `y`.
    pub ny: usize,
    /// Highest body top per column, m (`NEG_INFINITY`: no body).
    pub tops: Vec<f64>,
}

/// The surface of one row of columns at one `x` ([`ColumnTops::along_x`]), m. JSON
/// has no NaN: `serde_json` writes the NaN of an empty row as `null`, read back as NaN.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SurfaceStrip {
    /// Centre of the columns along `x`, m.
    pub x: f64,
    /// Mean of the row's column tops over `y`, m (NaN when the row holds no body).
    #[serde(deserialize_with = "f64_or_nan")]
    pub mean: f64,
    /// Lowest column top of the row, m (NaN when empty).
    #[serde(deserialize_with = "f64_or_nan")]
    pub min: f64,
    /// Highest column top of the row, m (NaN when empty).
    #[serde(deserialize_with = "f64_or_nan")]
    pub max: f64,
}

/// A number, or NaN for `null` (how `serde_json` writes a NaN): for a serde
/// `deserialize_with` of a field that may hold NaN.
pub fn f64_or_nan<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

impl ColumnTops {
    /// The filled columns' tops, in column order (`iy` major), m.
    pub fn filled(&self) -> impl Iterator<Item = f64> + '_ {
        self.tops.iter().copied().filter(|t| t.is_finite())
    }

    /// Mean of the filled columns' tops: the surface height `h_s`, m (0 when no
    /// column is filled).
    pub fn mean(&self) -> f64 {
        let (sum, n) = self
            .filled()
            .fold((0.0, 0usize), |(s, n), t| (s + t, n + 1));
        if n == 0 { 0.0 } else { sum / n as f64 }
    }

    /// The `q`-quantile (`q ∈ [0, 1]`, clamped) of the filled columns' tops, m, by
    /// linear interpolation between order statistics (NaN when none is filled).
    pub fn quantile(&self, q: f64) -> f64 {
        let mut v: Vec<f64> = self.filled().collect();
        if v.is_empty() {
            return f64::NAN;
        }
        v.sort_by(f64::total_cmp);
        let pos = q.clamp(0.0, 1.0) * (v.len() - 1) as f64;
        let k = pos as usize;
        let f = pos - k as f64;
        if k + 1 < v.len() {
            v[k] + f * (v[k + 1] - v[k])
        } else {
            v[k]
        }
    }

    /// Standard deviation of the filled columns' tops about their mean, m (0 when
    /// fewer than two are filled): the roughness of the surface.
    pub fn roughness(&self) -> f64 {
        let m = self.mean();
        let (ss, n) = self
            .filled()
            .fold((0.0, 0usize), |(s, n), t| (s + (t - m) * (t - m), n + 1));
        if n < 2 { 0.0 } else { (ss / n as f64).sqrt() }
    }

    /// The surface along `x`: per row of columns at one `x`, the mean, lowest and
    /// highest top over `y` ([`SurfaceStrip`]).
    pub fn along_x(&self) -> Vec<SurfaceStrip> {
        (0..self.nx)
            .map(|ix| {
                let (mut sum, mut n) = (0.0, 0usize);
                let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                for iy in 0..self.ny {
                    let t = self.tops[iy * self.nx + ix];
                    if t.is_finite() {
                        sum += t;
                        n += 1;
                        lo = lo.min(t);
                        hi = hi.max(t);
                    }
                }
                let x = self.x0 + (ix as f64 + 0.5) * self.cell;
                if n == 0 {
                    SurfaceStrip {
                        x,
                        mean: f64::NAN,
                        min: f64::NAN,
                        max: f64::NAN,
                    }
                } else {
                    SurfaceStrip {
                        x,
                        mean: sum / n as f64,
                        min: lo,
                        max: hi,
                    }
                }
            })
            .collect()
    }
}

/// The column tops of the world's bodies over `x ∈ [x0, x1]` ([`ColumnTops`]): the
/// columns of side `D_max/2` from `x0` (the last one may reach past `x1`), a body
/// counted in the column holding its centre.
pub fn column_tops(specimen: &Specimen, world: &World, x0: f64, x1: f64) -> ColumnTops {
    let d_max = specimen
        .stones
        .iter()
        .map(|s| s.size)
        .fold(0.0, f64::max)
        .max(1e-6);
    let cell = 0.5 * d_max;
    let [_, w, _] = specimen.box_size;
    let nx = (((x1 - x0) / cell).ceil() as usize).max(1);
    let ny = ((w / cell).ceil() as usize).max(1);
    let mut tops = vec![f64::NEG_INFINITY; nx * ny];
    let b = world.bodies();
    for i in 0..b.len() {
        let p = b.position(i);
        if p.x < x0 || p.x >= x1 || p.y < 0.0 || p.y >= w {
            continue;
        }
        let ix = (((p.x - x0) / cell) as usize).min(nx - 1);
        let iy = ((p.y / cell) as usize).min(ny - 1);
        let t = p.z + b.radii()[i];
        let c = &mut tops[iy * nx + ix];
        if t > *c {
            *c = t;
        }
    }
    ColumnTops {
        x0,
        cell,
        nx,
        ny,
        tops,
    }
}

/// The height `h_s` of the slab's surface over `x ∈ [x0, x1]` (a free surface: the mean, over
/// square columns of side `D_max/2` of the plan, `D_max` the largest stone, of the
/// highest body top in each column; columns holding no body are skipped), m. For clumps
/// the bodies are the pebbles, the surface the DEM sees. Returns 0 for an empty window.
/// The columns are [`column_tops`]; this is their [`ColumnTops::mean`].
pub fn surface_height(specimen: &Specimen, world: &World, x0: f64, x1: f64) -> f64 {
    column_tops(specimen, world, x0, x1).mean()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two rows along `y` of three columns along `x`; column (1, 0) is empty. The
    /// filled tops are 1, 2, 3, 4, 5 (mm, in m).
    fn grid() -> ColumnTops {
        let e = f64::NEG_INFINITY;
        ColumnTops {
            x0: 0.1,
            cell: 0.002,
            nx: 3,
            ny: 2,
            tops: vec![1e-3, e, 3e-3, 2e-3, 4e-3, 5e-3],
        }
    }

    #[test]
    fn the_column_statistics_are_those_of_the_filled_columns() {
        let g = grid();
        // Hand sums over {1, 2, 3, 4, 5} mm; the tolerance is a few ulps of the
        // millimetre values' sums.
        let tol = 1e-18;
        assert!((g.mean() - 3e-3).abs() < tol);
        // Order statistics 1..5 mm at positions 0..4: q = 0.1 → position 0.4 → 1.4 mm;
        // 0.5 → 3 mm; 0.9 → 3.6 → 4.6 mm; out-of-range q clamps to the extremes.
        assert!((g.quantile(0.1) - 1.4e-3).abs() < tol);
        assert!((g.quantile(0.5) - 3e-3).abs() < tol);
        assert!((g.quantile(0.9) - 4.6e-3).abs() < tol);
        assert_eq!(g.quantile(-1.0), 1e-3);
        assert_eq!(g.quantile(2.0), 5e-3);
        // Population deviation of 1..5: sqrt((4 + 1 + 0 + 1 + 4)/5) = sqrt(2) mm.
        assert!((g.roughness() - 2f64.sqrt() * 1e-3).abs() < tol);
    }

    #[test]
    fn the_surface_along_x_takes_each_row_of_columns_over_y() {
        let s = grid().along_x();
        assert_eq!(s.len(), 3);
        // Column centres at x0 + (ix + 1/2) cell.
        for (ix, c) in s.iter().enumerate() {
            assert!((c.x - (0.1 + (ix as f64 + 0.5) * 0.002)).abs() < 1e-15);
        }
        // ix = 0: {1, 2} mm; ix = 1: {4} (the other empty); ix = 2: {3, 5}.
        assert_eq!((s[0].min, s[0].max), (1e-3, 2e-3));
        assert!((s[0].mean - 1.5e-3).abs() < 1e-18);
        assert_eq!((s[1].mean, s[1].min, s[1].max), (4e-3, 4e-3, 4e-3));
        assert_eq!((s[2].min, s[2].max), (3e-3, 5e-3));
        assert!((s[2].mean - 4e-3).abs() < 1e-18);
    }

    #[test]
    fn an_empty_window_has_no_surface() {
        let g = ColumnTops {
            x0: 0.0,
            cell: 1e-3,
            nx: 2,
            ny: 1,
            tops: vec![f64::NEG_INFINITY; 2],
        };
        assert_eq!(g.mean(), 0.0);
        assert!(g.quantile(0.5).is_nan());
        assert_eq!(g.roughness(), 0.0);
        assert!(
            g.along_x()
                .iter()
                .all(|c| c.mean.is_nan() && c.min.is_nan())
        );
    }
}
