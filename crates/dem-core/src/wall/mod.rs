//! Walls: a small trait, the wall kinds, and the set of walls of a scene.
//!
//! A wall answers one question for a sphere: where is its surface, which way is it,
//! how fast does it move there ([`Wall::probe`]). Contacts with walls use the same law
//! and kernel as body pairs, with the wall's material from the same table, its mass and
//! radius infinite (`R* = R_i`, `m* = m_i`). New kinds (cylinders, meshes) are a new
//! file and one variant of [`WallKind`]: dispatch happens in [`WallKind`]'s impl only.

pub mod cylinder;
pub mod mesh;
pub mod plane;

pub use cylinder::CylinderWall;
pub use mesh::{MeshContact, MeshFeature, MeshWall};
pub use plane::PlaneWall;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Where a wall is, seen from a sphere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallProbe {
    /// Distance from the sphere's centre to the wall surface, m (negative behind it).
    pub distance: f64,
    /// Unit normal from the sphere's centre towards the wall.
    pub normal: Vector3<f64>,
    /// Velocity of the wall surface at the contact point, m/s.
    pub velocity: Vector3<f64>,
}

/// What a wall must answer.
pub trait Wall {
    /// The wall seen from a sphere centred at `centre` (m).
    fn probe(&self, centre: &Vector3<f64>) -> WallProbe;
    /// Moves the wall by its prescribed motion over `dt` (s).
    fn advance(&mut self, dt: f64);
    /// Largest distance (m) any point of the wall has moved since `mark_built`.
    fn travel(&self) -> f64;
    /// Records the current pose as the one the contact list was built at.
    fn mark_built(&mut self);
    /// Material id of the wall.
    fn material(&self) -> usize;
}

/// Every kind of wall, as data (serialisable, dispatched in one place).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum WallKind {
    /// An infinite plane.
    Plane(PlaneWall),
    /// A finite solid cylinder (a roller drum), analytic.
    Cylinder(CylinderWall),
}

impl Wall for WallKind {
    #[inline(always)]
    fn probe(&self, centre: &Vector3<f64>) -> WallProbe {
        match self {
            WallKind::Plane(p) => p.probe(centre),
            WallKind::Cylinder(c) => c.probe(centre),
        }
    }
    fn advance(&mut self, dt: f64) {
        match self {
            WallKind::Plane(p) => p.advance(dt),
            WallKind::Cylinder(c) => c.advance(dt),
        }
    }
    fn travel(&self) -> f64 {
        match self {
            WallKind::Plane(p) => p.travel(),
            WallKind::Cylinder(c) => c.travel(),
        }
    }
    fn mark_built(&mut self) {
        match self {
            WallKind::Plane(p) => p.mark_built(),
            WallKind::Cylinder(c) => c.mark_built(),
        }
    }
    fn material(&self) -> usize {
        match self {
            WallKind::Plane(p) => p.material(),
            WallKind::Cylinder(c) => c.material(),
        }
    }
}

/// The walls of a scene.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct WallSet {
    pub(crate) walls: Vec<WallKind>,
}

impl WallSet {
    /// No walls.
    pub fn new() -> WallSet {
        WallSet::default()
    }
    /// Number of walls.
    pub fn len(&self) -> usize {
        self.walls.len()
    }
    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.walls.is_empty()
    }
    /// Wall `k`.
    pub fn get(&self, k: usize) -> &WallKind {
        &self.walls[k]
    }
    /// All walls.
    pub fn iter(&self) -> impl Iterator<Item = &WallKind> {
        self.walls.iter()
    }
}
