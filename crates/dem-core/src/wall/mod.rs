//! Walls: a small trait, the wall kinds, and the set of walls of a scene.
//!
//! A wall answers one question for a sphere: where is its surface, which way is it,
//! how fast does it move there ([`Wall::probe`]). Contacts with walls use the same law
//! and kernel as body pairs, with the wall's material from the same table, its mass and
//! radius infinite (`R* = R_i`, `m* = m_i`). New kinds (cylinders, meshes) are a new
//! file and one variant of [`WallKind`]: dispatch happens in [`WallKind`]'s impl only.
//!
//! A plane or a cylinder touches a sphere at most once: its contacts are entries of the
//! world's wall [`crate::ContactList`]. A triangle mesh may touch it at several
//! features at once: its contacts live in a [`MeshContactSet`] with a history per
//! feature ([`mesh_contacts`]). Every kind moves kinematically or force-driven along
//! chosen axes ([`motion`]); the motion is held by the [`WallSet`], beside the wall.

pub mod cylinder;
pub mod mesh;
pub mod mesh_contacts;
pub mod motion;
pub mod plane;

pub use cylinder::CylinderWall;
pub use mesh::{MeshContact, MeshFeature, MeshWall, MeshWallData};
pub use mesh_contacts::{MeshContactSet, MeshEntry};
pub use motion::{DrivenMotion, WallMotion};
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
// A scene has a handful of walls: the mesh's inline size costs nothing, and keeps
// `WallKind::Mesh(mesh)` as plain as the other kinds.
#[allow(clippy::large_enum_variant)]
pub enum WallKind {
    /// An infinite plane.
    Plane(PlaneWall),
    /// A finite solid cylinder (a roller drum), analytic.
    Cylinder(CylinderWall),
    /// A rigid triangle mesh (several contacts per sphere, one per feature).
    Mesh(MeshWall),
}

impl WallKind {
    /// The wall's reference point (plane point, drum centre, mesh origin), m: the
    /// point its translation moves.
    pub fn position(&self) -> Vector3<f64> {
        match self {
            WallKind::Plane(p) => p.point().coords,
            WallKind::Cylinder(c) => c.centre().coords,
            WallKind::Mesh(m) => m.origin().coords,
        }
    }
    /// Translation velocity, m/s.
    pub fn velocity(&self) -> Vector3<f64> {
        match self {
            WallKind::Plane(p) => p.velocity(),
            WallKind::Cylinder(c) => c.velocity(),
            WallKind::Mesh(m) => m.velocity(),
        }
    }
    pub(crate) fn set_velocity(&mut self, v: Vector3<f64>) {
        match self {
            WallKind::Plane(p) => p.set_velocity(v),
            WallKind::Cylinder(c) => c.set_velocity(v),
            WallKind::Mesh(m) => m.set_velocity(v),
        }
    }
    /// The point periodic images are taken about ([`crate::periodic`]): the plane
    /// point, the drum centre, the centre of the mesh's world box, m.
    pub fn image_centre(&self) -> Vector3<f64> {
        match self {
            WallKind::Plane(p) => p.point().coords,
            WallKind::Cylinder(c) => c.centre().coords,
            WallKind::Mesh(m) => {
                let (lo, hi) = m.world_box();
                0.5 * (lo + hi)
            }
        }
    }
    /// Moves the wall by `d` (m) at once: its reference point, and every point with it.
    pub(crate) fn translate(&mut self, d: &Vector3<f64>) {
        match self {
            WallKind::Plane(p) => p.translate(d),
            WallKind::Cylinder(c) => c.translate(d),
            WallKind::Mesh(m) => m.translate(d),
        }
    }
    /// Whether this wall's contacts go to the mesh contact set.
    #[inline(always)]
    pub fn is_mesh(&self) -> bool {
        matches!(self, WallKind::Mesh(_))
    }
}

impl Wall for WallKind {
    #[inline(always)]
    fn probe(&self, centre: &Vector3<f64>) -> WallProbe {
        match self {
            WallKind::Plane(p) => p.probe(centre),
            WallKind::Cylinder(c) => c.probe(centre),
            WallKind::Mesh(m) => Wall::probe(m, centre),
        }
    }
    fn advance(&mut self, dt: f64) {
        match self {
            WallKind::Plane(p) => p.advance(dt),
            WallKind::Cylinder(c) => c.advance(dt),
            WallKind::Mesh(m) => Wall::advance(m, dt),
        }
    }
    fn travel(&self) -> f64 {
        match self {
            WallKind::Plane(p) => p.travel(),
            WallKind::Cylinder(c) => c.travel(),
            WallKind::Mesh(m) => Wall::travel(m),
        }
    }
    fn mark_built(&mut self) {
        match self {
            WallKind::Plane(p) => p.mark_built(),
            WallKind::Cylinder(c) => c.mark_built(),
            WallKind::Mesh(m) => Wall::mark_built(m),
        }
    }
    fn material(&self) -> usize {
        match self {
            WallKind::Plane(p) => p.material(),
            WallKind::Cylinder(c) => c.material(),
            WallKind::Mesh(m) => Wall::material(m),
        }
    }
}

/// A motion started on wall `w`: free axes at the wall's velocity, a free spin at its
/// spin.
pub(crate) fn start_motion(w: &WallKind, motion: WallMotion) -> WallMotion {
    match motion {
        WallMotion::Driven(mut d) => {
            d.start(&w.velocity());
            if let WallKind::Cylinder(c) = w {
                d.start_spin(c.spin());
            }
            WallMotion::Driven(d)
        }
        m => m,
    }
}

/// Refuses a free spin on a wall that is not a drum.
pub(crate) fn check_motion(w: &WallKind, motion: &WallMotion) -> crate::Result<()> {
    match (w, motion) {
        (WallKind::Cylinder(_), _) | (_, WallMotion::Kinematic) => Ok(()),
        (_, WallMotion::Driven(d)) if !d.free_spin() => Ok(()),
        _ => Err(crate::DemError::InvalidParameter {
            field: "motion.spin_inertia",
            value: f64::NAN,
            reason: "a free spin needs a drum (cylinder wall); plane and mesh walls keep \
                     their prescribed spin",
        }),
    }
}

/// The walls of a scene.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct WallSet {
    pub(crate) walls: Vec<WallKind>,
    /// Motion per wall; missing entries (checkpoints of old versions) are kinematic.
    #[serde(default)]
    pub(crate) motions: Vec<WallMotion>,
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
    ///
    /// # Panics
    /// If there is no wall `k`; [`WallSet::try_get`] is the checked form.
    pub fn get(&self, k: usize) -> &WallKind {
        &self.walls[k]
    }
    /// Wall `k`, or an error naming the index and the number of walls.
    pub fn try_get(&self, k: usize) -> crate::Result<&WallKind> {
        self.walls.get(k).ok_or(crate::DemError::IndexOutOfRange {
            what: "wall",
            index: k,
            len: self.walls.len(),
        })
    }
    /// All walls.
    pub fn iter(&self) -> impl Iterator<Item = &WallKind> {
        self.walls.iter()
    }
    /// The motion of wall `k`.
    pub fn motion(&self, k: usize) -> &WallMotion {
        self.motions.get(k).unwrap_or(&WallMotion::Kinematic)
    }
    /// Whether any wall is force-driven.
    pub fn any_driven(&self) -> bool {
        self.motions
            .iter()
            .any(|m| matches!(m, WallMotion::Driven(_)))
    }
    /// Whether any wall is a mesh.
    pub fn any_mesh(&self) -> bool {
        self.walls.iter().any(WallKind::is_mesh)
    }

    /// Whether any driven wall spins freely.
    pub fn any_free_spin(&self) -> bool {
        self.motions
            .iter()
            .any(|m| matches!(m, WallMotion::Driven(d) if d.free_spin()))
    }

    /// Adds a wall with its motion (a driven wall starts at the wall's own velocity on
    /// its free axes, and a free spin at the drum's own spin).
    pub(crate) fn push(&mut self, w: WallKind, motion: WallMotion) {
        let motion = start_motion(&w, motion);
        self.motions.resize(self.walls.len(), WallMotion::Kinematic);
        self.walls.push(w);
        self.motions.push(motion);
    }

    /// Moves every wall over `dt` (s): a driven wall first takes its half kick and sets
    /// its drift velocity (module [`motion`]).
    pub(crate) fn advance(&mut self, dt: f64) {
        for (k, w) in self.walls.iter_mut().enumerate() {
            if let Some(WallMotion::Driven(d)) = self.motions.get_mut(k) {
                let v = d.kick_drift(dt, &w.velocity());
                w.set_velocity(v);
                if let (Some(omega), WallKind::Cylinder(c)) = (d.kick_drift_spin(dt), &mut *w) {
                    c.set_spin(omega);
                }
            }
            w.advance(dt);
        }
    }

    /// Gives each driven wall the force of this evaluation from the contact reactions
    /// `reaction` (N, per wall) and gravity `g`, and the second half kick when `kick`.
    /// Returns the index of the first wall whose motion became non-finite.
    pub(crate) fn drive(
        &mut self,
        reaction: &[Vector3<f64>],
        torque: &[f64],
        g: &Vector3<f64>,
        dt: f64,
        kick: bool,
    ) -> Option<usize> {
        let mut bad = None;
        for (k, m) in self.motions.iter_mut().enumerate() {
            if let WallMotion::Driven(d) = m {
                d.evaluate(&reaction[k], g, if kick { dt } else { 0.0 });
                d.evaluate_spin(torque[k], if kick { dt } else { 0.0 });
                if kick {
                    d.kick(dt);
                }
                if !d.finite() && bad.is_none() {
                    bad = Some(k);
                }
            }
        }
        bad
    }
}
