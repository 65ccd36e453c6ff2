//! Bodies: a structure of arrays, global ids apart from storage indices.
//!
//! Every body is a rigid body; in this version its collision geometry is one sphere
//! centred on its centre of mass (mass `m = ρ·4πR³/3`, moment of inertia `I = 2mR²/5`).
//! Storage index `i` addresses the arrays; the global id is the body's name across
//! checkpoints, output and (later) subdomains, and [`BodySet::index_of`] maps it back.

use crate::error::{DemError, Result, finite_vec, positive};
use crate::fast_hash::FastMap;
use crate::material::MaterialTable;
use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

/// The owner of a free sphere in the body → clump index ([`BodySet::clump_of`]).
pub(crate) const FREE: u32 = u32::MAX;

/// Flags of a body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct BodyFlags {
    /// Not integrated: position and velocity stay as set (it still feels forces).
    pub fixed: bool,
    /// A copy of a body owned by another subdomain: it takes part in contacts with
    /// owned bodies but is neither integrated nor paired with other ghosts.
    pub ghost: bool,
}

/// How to make one spherical body; validated by [`BodySet::insert`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyBuilder {
    radius: f64,
    position: Vector3<f64>,
    velocity: Vector3<f64>,
    angular_velocity: Vector3<f64>,
    material: usize,
    flags: BodyFlags,
    id: Option<u64>,
}

impl BodyBuilder {
    /// A sphere of radius `radius` (m) at the origin, at rest, material 0.
    pub fn sphere(radius: f64) -> BodyBuilder {
        BodyBuilder {
            radius,
            position: Vector3::zeros(),
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            material: 0,
            flags: BodyFlags::default(),
            id: None,
        }
    }
    /// Centre position, m.
    pub fn position(mut self, p: Point3<f64>) -> Self {
        self.position = p.coords;
        self
    }
    /// Velocity, m/s.
    pub fn velocity(mut self, v: Vector3<f64>) -> Self {
        self.velocity = v;
        self
    }
    /// Angular velocity, rad/s.
    pub fn angular_velocity(mut self, w: Vector3<f64>) -> Self {
        self.angular_velocity = w;
        self
    }
    /// Material id in the [`MaterialTable`].
    pub fn material(mut self, id: usize) -> Self {
        self.material = id;
        self
    }
    /// Fixed (not integrated) or free.
    pub fn fixed(mut self, fixed: bool) -> Self {
        self.flags.fixed = fixed;
        self
    }
    /// A ghost copy of a body owned elsewhere.
    pub fn ghost(mut self, ghost: bool) -> Self {
        self.flags.ghost = ghost;
        self
    }
    /// Global id (default: one more than the largest so far).
    pub fn id(mut self, id: u64) -> Self {
        self.id = Some(id);
        self
    }
}

/// A copy of one body's state ([`BodySet::get`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyState {
    /// Global id.
    pub id: u64,
    /// Centre, m.
    pub position: Point3<f64>,
    /// Velocity, m/s.
    pub velocity: Vector3<f64>,
    /// Angular velocity, rad/s.
    pub angular_velocity: Vector3<f64>,
    /// Total force at the last evaluation, N.
    pub force: Vector3<f64>,
    /// Total torque at the last evaluation, N·m.
    pub torque: Vector3<f64>,
    /// Radius, m.
    pub radius: f64,
    /// Physical mass, kg (see [`BodySet::mass`]).
    pub mass: f64,
    /// Physical moment of inertia, kg·m².
    pub inertia: f64,
    /// Material id.
    pub material: usize,
    /// Flags.
    pub flags: BodyFlags,
}

/// All bodies, one array per field.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct BodySet {
    pub(crate) id: Vec<u64>,
    pub(crate) position: Vec<Vector3<f64>>,
    pub(crate) velocity: Vec<Vector3<f64>>,
    pub(crate) angular_velocity: Vec<Vector3<f64>>,
    pub(crate) force: Vec<Vector3<f64>>,
    pub(crate) torque: Vec<Vector3<f64>>,
    pub(crate) radius: Vec<f64>,
    pub(crate) mass: Vec<f64>,
    pub(crate) inertia: Vec<f64>,
    pub(crate) material: Vec<u32>,
    pub(crate) flags: Vec<BodyFlags>,
    /// Energy removed by local and global damping from each body, J.
    pub(crate) damping_dissipated: Vec<f64>,
    /// Storage index of the clump a pebble belongs to ([`FREE`] for a free sphere).
    #[serde(default)]
    pub(crate) owner: Vec<u32>,
    /// Pebble slot of a pebble in [`crate::clump::ClumpSet`] (its principal-frame
    /// offset), [`FREE`] for a free sphere.
    #[serde(default)]
    pub(crate) slot: Vec<u32>,
    next_id: u64,
    /// Global id → storage index, with the engine's fast hash: the bond stage looks
    /// up both bodies of every bond at each list build ([`crate::fast_hash`]).
    #[serde(skip)]
    index: FastMap<u64, usize>,
}

impl BodySet {
    /// An empty set.
    pub fn new() -> BodySet {
        BodySet::default()
    }

    /// Adds a body; returns its storage index. Refuses a non-positive radius,
    /// non-finite vectors, an unknown material or a repeated id.
    pub fn insert(&mut self, b: BodyBuilder, materials: &MaterialTable) -> Result<usize> {
        let r = positive("body.radius", b.radius)?;
        finite_vec("body.position", &b.position)?;
        finite_vec("body.velocity", &b.velocity)?;
        finite_vec("body.angular_velocity", &b.angular_velocity)?;
        let mat = materials.get(b.material)?;
        let id = b.id.unwrap_or(self.next_id);
        if id == u64::MAX {
            return Err(DemError::ReservedId { what: "body", id });
        }
        if self.index.contains_key(&id) {
            return Err(DemError::DuplicateId { id });
        }
        let m = mat.density * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        let i = self.id.len();
        self.id.push(id);
        self.position.push(b.position);
        self.velocity.push(b.velocity);
        self.angular_velocity.push(b.angular_velocity);
        self.force.push(Vector3::zeros());
        self.torque.push(Vector3::zeros());
        self.radius.push(r);
        self.mass.push(m);
        self.inertia.push(0.4 * m * r * r);
        self.material.push(b.material as u32);
        self.flags.push(b.flags);
        self.damping_dissipated.push(0.0);
        self.owner.push(FREE);
        self.slot.push(FREE);
        self.index.insert(id, i);
        self.next_id = self.next_id.max(id + 1);
        Ok(i)
    }

    /// Marks bodies missing from the owner arrays (checkpoints written before clumps
    /// existed) as free spheres.
    pub(crate) fn fill_owners(&mut self) {
        let n = self.id.len();
        self.owner.resize(n, FREE);
        self.slot.resize(n, FREE);
    }

    /// Rebuilds the id → index map (after deserialising).
    pub(crate) fn reindex(&mut self) {
        self.index = self.id.iter().enumerate().map(|(i, &g)| (g, i)).collect();
    }

    /// Number of bodies.
    pub fn len(&self) -> usize {
        self.id.len()
    }
    /// Whether there are no bodies.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }
    /// Storage index of global id `id`.
    pub fn index_of(&self, id: u64) -> Option<usize> {
        self.index.get(&id).copied()
    }
    /// Everything about body `i`, `None` if there is no body `i`: the checked form of
    /// the accessors below (which index directly and panic past the end).
    pub fn get(&self, i: usize) -> Option<BodyState> {
        (i < self.len()).then(|| BodyState {
            id: self.id[i],
            position: Point3::from(self.position[i]),
            velocity: self.velocity[i],
            angular_velocity: self.angular_velocity[i],
            force: self.force[i],
            torque: self.torque[i],
            radius: self.radius[i],
            mass: self.mass[i],
            inertia: self.inertia[i],
            material: self.material[i] as usize,
            flags: self.flags[i],
        })
    }
    fn check_index(&self, i: usize) -> Result<()> {
        if i < self.len() {
            Ok(())
        } else {
            Err(DemError::IndexOutOfRange {
                what: "body",
                index: i,
                len: self.len(),
            })
        }
    }
    /// Global id of body `i`.
    pub fn id(&self, i: usize) -> u64 {
        self.id[i]
    }
    /// Centre of body `i`, m.
    pub fn position(&self, i: usize) -> Point3<f64> {
        Point3::from(self.position[i])
    }
    /// Velocity of body `i`, m/s.
    pub fn velocity(&self, i: usize) -> Vector3<f64> {
        self.velocity[i]
    }
    /// Angular velocity of body `i`, rad/s.
    pub fn angular_velocity(&self, i: usize) -> Vector3<f64> {
        self.angular_velocity[i]
    }
    /// Total force on body `i` at the last evaluation (contacts, gravity, damping), N.
    pub fn force(&self, i: usize) -> Vector3<f64> {
        self.force[i]
    }
    /// Total torque on body `i` at the last evaluation, N·m.
    pub fn torque(&self, i: usize) -> Vector3<f64> {
        self.torque[i]
    }
    /// Radius of body `i`, m.
    pub fn radius(&self, i: usize) -> f64 {
        self.radius[i]
    }
    /// Physical mass of body `i`, kg (before mass scaling). For a pebble of a clump,
    /// the mass it contributes to contact constants and to the critical step: the
    /// effective mass `m* = 1/(1/M + |p|²/I₁)` of its clump at its centre (see
    /// [`crate::clump::set`]).
    pub fn mass(&self, i: usize) -> f64 {
        self.mass[i]
    }
    /// Physical moment of inertia of body `i`, kg·m².
    pub fn inertia(&self, i: usize) -> f64 {
        self.inertia[i]
    }
    /// Material id of body `i`.
    pub fn material(&self, i: usize) -> usize {
        self.material[i] as usize
    }
    /// Flags of body `i`.
    pub fn flags(&self, i: usize) -> BodyFlags {
        self.flags[i]
    }
    /// Storage index in [`crate::clump::ClumpSet`] of the clump body `i` is a pebble
    /// of, `None` for a free sphere. A pebble is moved by its clump: setting its
    /// velocity has no effect on the motion.
    pub fn clump_of(&self, i: usize) -> Option<usize> {
        match self.owner.get(i) {
            Some(&c) if c != FREE => Some(c as usize),
            _ => None,
        }
    }
    /// All centres (storage order), m.
    pub fn positions(&self) -> &[Vector3<f64>] {
        &self.position
    }
    /// All velocities (storage order), m/s.
    pub fn velocities(&self) -> &[Vector3<f64>] {
        &self.velocity
    }
    /// All radii (storage order), m.
    pub fn radii(&self) -> &[f64] {
        &self.radius
    }

    /// Sets the velocity of body `i` (m/s, finite; `i` in range).
    pub fn set_velocity(&mut self, i: usize, v: Vector3<f64>) -> Result<()> {
        self.check_index(i)?;
        self.velocity[i] = finite_vec("body.velocity", &v)?;
        Ok(())
    }
    /// Sets the angular velocity of body `i` (rad/s, finite; `i` in range).
    pub fn set_angular_velocity(&mut self, i: usize, w: Vector3<f64>) -> Result<()> {
        self.check_index(i)?;
        self.angular_velocity[i] = finite_vec("body.angular_velocity", &w)?;
        Ok(())
    }
}
