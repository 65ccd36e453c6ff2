//! A specimen: the stones with their poses in the box, and how it becomes a DEM world.
//!
//! Each stone `i` is its polyhedron (or sphere) of sieve size `d_i` placed by a pose:
//! a point `o_i` (the polyhedron's centroid frame origin, m) and a rotation `q_i` from
//! the polyhedron frame to space, so a point `y` of the unit shape lies at
//! `o_i + q_i (d_i y)`. In the DEM a stone is a clump of the shape's fitted pebbles at
//! its size (or one sphere of diameter `d_i`); clump `i` (or body `i`) of the world is
//! stone `i`. The shapes and clumps are rebuilt from [`StoneModel`], deterministically,
//! so a specimen stores only the stones and their poses.

use crate::error::Result;
use crate::mix::MixDesign;
use crate::polyhedron::Polyhedron;
use crate::shape::{AggregateShape, FittedClump, StoneModel, fit_clump};
use crate::slab::Slab;
use crate::stones::Stone;
use dem_core::clump::{ClumpBuilder, ClumpShape, ClumpTemplate, Pebble};
use dem_core::na::{Point3, UnitQuaternion, Vector3};
use dem_core::{BodyBuilder, Material, MaterialTable, PeriodicDomain, PlaneWall, WallKind, World};
use serde::{Deserialize, Serialize};

/// Grid cells along a stone at which dem-core computes each shape's clump mass
/// properties, once per shape at unit size (every stone registers an exact scaled copy,
/// [`dem_core::clump::ClumpShape::scaled`]): moments within about 10⁻³ (dem-core's
/// stated figures at 100–200 cells).
pub const STONE_MASS_RESOLUTION: usize = 128;

/// The geometry of a stone model: the five shapes and, for clumps, their fitted pebbles.
#[derive(Debug, Clone)]
pub struct StoneGeometry {
    /// The model.
    pub model: StoneModel,
    /// The five shapes of Fig. 3 (also listed for spheres: a sphere model uses one
    /// shape index, 0, and the volume factor `π/6`).
    pub shapes: Vec<AggregateShape>,
    /// The fitted clump of each shape at unit size (clump model only).
    pub clumps: Vec<FittedClump>,
    /// The engine's shape (union mass properties) of each fitted clump at unit size,
    /// computed once at [`STONE_MASS_RESOLUTION`] (clump model only).
    pub mass_shapes: Vec<ClumpShape>,
}

impl StoneGeometry {
    /// Builds the shapes and fits the clumps of `model`.
    pub fn new(model: StoneModel) -> Result<StoneGeometry> {
        let shapes = AggregateShape::paper_five()?;
        let clumps = match model {
            StoneModel::Spheres => Vec::new(),
            StoneModel::Clumps { pebbles } => shapes
                .iter()
                .map(|s| fit_clump(s, pebbles))
                .collect::<Result<_>>()?,
        };
        let mass_shapes = clumps
            .iter()
            .map(|c: &FittedClump| ClumpShape::new(&c.template, STONE_MASS_RESOLUTION))
            .collect::<std::result::Result<_, _>>()?;
        Ok(StoneGeometry {
            model,
            shapes,
            clumps,
            mass_shapes,
        })
    }
    /// Volume factors `κ` (`V = κ d³`) of the stone kinds drawn.
    pub fn volume_factors(&self) -> Vec<f64> {
        match self.model {
            StoneModel::Spheres => vec![std::f64::consts::PI / 6.0],
            StoneModel::Clumps { .. } => self.shapes.iter().map(|s| s.volume).collect(),
        }
    }
    /// The pebbles of a stone of shape `shape` and size `size` (m), scaled by `scale`.
    pub fn template(&self, shape: usize, size: f64, scale: f64) -> Result<ClumpTemplate> {
        let k = size * scale;
        let unit = self.clumps[shape].template.pebbles();
        Ok(ClumpTemplate::new(
            unit.iter()
                .map(|p| Pebble {
                    centre: Point3::from(p.centre.coords * k),
                    radius: p.radius * k,
                })
                .collect(),
        )?)
    }
    /// The polyhedron of shape `shape` at size `size` (m), in its own frame.
    pub fn polyhedron(&self, shape: usize, size: f64) -> Polyhedron {
        self.shapes[shape]
            .polyhedron
            .transformed(&Vector3::zeros(), &Vector3::repeat(size))
    }
}

/// Contact and damping settings of the DEM runs that make and test a specimen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DemSettings {
    /// Young's modulus of the stones for the contact stiffness, Pa (LIGGGHTS `hooke`).
    pub young_modulus: f64,
    /// Poisson's ratio of the stones.
    pub poisson_ratio: f64,
    /// Restitution coefficient of stone contacts.
    pub restitution: f64,
    /// Characteristic impact speed of the `hooke` stiffness, m/s.
    pub characteristic_velocity: f64,
    /// Local (Cundall) damping, in [0, 1).
    pub local_damping: f64,
    /// Time step as a fraction of the critical step, in (0, 1).
    pub dt_fraction: f64,
}

impl Default for DemSettings {
    /// A stiff elastic contact (E = 50 MPa: overlaps under the specimen's own weight
    /// ≈ 10⁻⁵ of a radius) with strong damping for quasi-static relaxation.
    fn default() -> Self {
        DemSettings {
            young_modulus: 5.0e7,
            poisson_ratio: 0.25,
            restitution: 0.3,
            characteristic_velocity: 1.0,
            local_damping: 0.7,
            dt_fraction: 0.3,
        }
    }
}

impl DemSettings {
    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        use crate::error::{fraction, positive};
        positive("dem.young_modulus", self.young_modulus)?;
        fraction("dem.poisson_ratio", self.poisson_ratio, 0.0, 0.5)?;
        fraction("dem.restitution", self.restitution, 0.01, 1.0)?;
        positive("dem.characteristic_velocity", self.characteristic_velocity)?;
        fraction("dem.local_damping", self.local_damping, 0.0, 1.0)?;
        fraction("dem.dt_fraction", self.dt_fraction, 1e-6, 1.0)?;
        Ok(())
    }
    /// The material table: one stone material (wall contacts use it too).
    pub fn materials(&self, density: f64, friction: f64) -> Result<MaterialTable> {
        let m = Material::new(self.young_modulus, self.poisson_ratio, density)?
            .with_restitution(self.restitution)?
            .with_friction(friction)?;
        Ok(MaterialTable::new(vec![m])?)
    }
}

/// A packed specimen (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Specimen {
    /// The mix design.
    pub mix: MixDesign,
    /// The slab.
    pub slab: Slab,
    /// The stone model.
    pub model: StoneModel,
    /// The seed of the stones and of their placement.
    pub seed: u64,
    /// The box `L × W × H_i`, m (floor at `z` = 0, corner at the origin).
    pub box_size: [f64; 3],
    /// The stones.
    pub stones: Vec<Stone>,
    /// The pose origin `o_i` of each stone, m.
    pub origin: Vec<Point3<f64>>,
    /// The pose rotation `q_i` of each stone (polyhedron frame to space).
    pub orientation: Vec<UnitQuaternion<f64>>,
}

/// Where the walls of a world stand.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Walls {
    /// Height of the lid above the floor (m), or `None` for an open top.
    pub lid: Option<f64>,
    /// Downward speed of the lid, m/s (0 for a fixed lid).
    pub lid_speed: f64,
}

impl Specimen {
    /// Permutes the stones, with their poses, into the Morton (Z-order) order of their
    /// pose origins in the box (2²¹ cells per side, origins outside the box clamped to
    /// it; ties keep their order), so that stones near in space sit near in a world's
    /// storage: a clump's pebbles are stored together, and a contact pair's two bodies
    /// lie close in memory when the world is built from the stones in this order
    /// (Morton 1966; the atom sorting of LAMMPS, `atom_modify sort`). Deterministic:
    /// the order depends only on the poses.
    pub fn sort_spatially(&mut self) {
        let order = morton_order(&self.origin, self.box_size);
        if order.iter().enumerate().all(|(k, &i)| k == i) {
            return;
        }
        self.stones = order.iter().map(|&i| self.stones[i]).collect();
        self.origin = order.iter().map(|&i| self.origin[i]).collect();
        self.orientation = order.iter().map(|&i| self.orientation[i]).collect();
    }

    /// Total true stone volume, m³.
    pub fn stone_volume(&self) -> f64 {
        self.stones.iter().map(|s| s.volume).sum()
    }

    /// A world of this specimen's stones at `scale` (1 = full size), at rest, in the box
    /// (floor, the ends `x = 0` and `x = L`, the sides `y = 0` and `y = W` as walls or
    /// a periodic domain of period `W` as [`Slab::sides`] says; a lid as given), with
    /// friction `friction`.
    pub fn world(
        &self,
        geometry: &StoneGeometry,
        dem: &DemSettings,
        friction: f64,
        scale: f64,
        walls: Walls,
    ) -> Result<World> {
        let mut world = World::new(dem.materials(self.mix.stone_density, friction)?);
        let [l, w, _] = self.box_size;
        let mut planes = vec![
            (Point3::origin(), Vector3::z()),
            (Point3::origin(), Vector3::x()),
            (Point3::new(l, 0.0, 0.0), -Vector3::x()),
        ];
        if self.slab.is_periodic() {
            world.set_periodic(PeriodicDomain::open().with_y(0.0, w)?);
        } else {
            planes.push((Point3::origin(), Vector3::y()));
            planes.push((Point3::new(0.0, w, 0.0), -Vector3::y()));
        }
        for (p, n) in planes {
            world.add_wall(WallKind::Plane(PlaneWall::new(p, n, 0)?))?;
        }
        if let Some(h) = walls.lid {
            let lid = PlaneWall::new(Point3::new(0.0, 0.0, h), -Vector3::z(), 0)?
                .with_velocity(Vector3::new(0.0, 0.0, -walls.lid_speed))?;
            world.add_wall(WallKind::Plane(lid))?;
        }
        for (i, s) in self.stones.iter().enumerate() {
            let (o, q) = (self.origin[i], self.orientation[i]);
            match geometry.model {
                StoneModel::Spheres => {
                    world.add_body(BodyBuilder::sphere(0.5 * s.size * scale).position(o))?;
                }
                StoneModel::Clumps { .. } => {
                    let shape = geometry.mass_shapes[s.shape as usize].scaled(s.size * scale)?;
                    let id = world.add_clump_shape(shape);
                    let centre = world.clumps().shapes()[id].principal().centre;
                    world.add_clump(
                        ClumpBuilder::new(id)
                            .position(o + q * centre.coords)
                            .orientation(q),
                    )?;
                }
            }
        }
        Ok(world)
    }

    /// Reads the poses back from a world made by [`Specimen::world`] at `scale`.
    pub fn read_poses(&mut self, world: &World, _scale: f64) {
        match self.model {
            StoneModel::Spheres => {
                for i in 0..self.stones.len() {
                    self.origin[i] = world.bodies().position(i);
                }
            }
            StoneModel::Clumps { .. } => {
                let c = world.clumps();
                for i in 0..self.stones.len() {
                    let q = c.orientation(i);
                    let centre = c.shapes()[c.shape(i)].principal().centre;
                    self.origin[i] = c.position(i) - q * centre.coords;
                    self.orientation[i] = q;
                }
            }
        }
    }
}

/// Indices of `points` in Morton order of their cells (2²¹ per side of the box
/// `size`, corner at the origin), ties by index.
fn morton_order(points: &[Point3<f64>], size: [f64; 3]) -> Vec<usize> {
    const CELLS: f64 = (1u64 << 21) as f64;
    // Spreads the low 21 bits of `v` to every third bit (bit k to bit 3k).
    fn spread(v: u64) -> u64 {
        let mut x = v & 0x1f_ffff;
        x = (x | x << 32) & 0x001f_0000_0000_ffff;
        x = (x | x << 16) & 0x001f_0000_ff00_00ff;
        x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
        x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
        (x | x << 2) & 0x1249_2492_4924_9249
    }
    let cell = |x: f64, l: f64| -> u64 {
        // A NaN origin maps to cell 0 (`as` saturates); the world refuses it later.
        ((x / l) * CELLS).clamp(0.0, CELLS - 1.0) as u64
    };
    let mut keyed: Vec<(u64, usize)> = points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let key = spread(cell(p.x, size[0]))
                | spread(cell(p.y, size[1])) << 1
                | spread(cell(p.z, size[2])) << 2;
            (key, i)
        })
        .collect();
    keyed.sort_unstable();
    keyed.into_iter().map(|(_, i)| i).collect()
}
