//! Clumps in the engine: registered shapes, placed clumps ([`ClumpSet`]) and how to
//! place one ([`ClumpBuilder`]).
//!
//! # Layout
//!
//! A clump's pebbles are ordinary spheres of the [`BodySet`], so the neighbour search,
//! every contact law, walls, bonds and output see them unchanged; each pebble knows its
//! clump ([`BodySet::clump_of`]). The [`ClumpSet`] holds, one array per field, the
//! rigid-body state of every clump: centre of mass `x_c`, velocity `v_c`, a
//! [`RigidRotor`] (orientation `q` from the principal frame to space, body-frame
//! angular momentum, principal moments), mass `M`, the registered shape, and the storage
//! indices of its pebbles in the shape's pebble order (a CSR index, remapped when the
//! bodies are sorted in space). Pairs of pebbles of one clump are never listed.
//!
//! # Shapes
//!
//! A [`ClumpTemplate`] is registered once ([`crate::World::add_clump_template`]): its
//! mass properties are computed once, at unit density, by the union method of
//! [`crate::clump::mass`] at [`MASS_RESOLUTION`] cells along the clump unless another
//! resolution is given, and the template is re-expressed in its principal frame
//! ([`PrincipalClump`]). A clump of material density `ρ` has `M = ρ V` and principal
//! moments `ρ I₁`, `ρ I₂`, `ρ I₃` (mass properties are linear in a uniform density).
//!
//! # The mass a pebble contributes to contacts
//!
//! Contact constants (the dashpot set by restitution) and the critical-step bound see a
//! pebble as a body of mass
//!
//! `m*_k = 1/(1/M + |p_k|²/I₁)`,
//!
//! `p_k` its centre in the principal frame and `I₁` the smallest principal moment: the
//! effective mass of the clump under a normal force through the pebble centre, at its
//! lowest over the directions of the force (a normal force `f n` on pebble `k` gives
//! the clump the acceleration `f (1/M + (p_k × n)·I⁻¹(p_k × n))` along `n`, and
//! `(p_k × n)·I⁻¹(p_k × n) ≤ |p_k|²/I₁`). It equals `M` for a pebble at the centre (a
//! one-pebble clump is a sphere) and falls below it for pebbles far out, which turn the
//! clump. The critical-step bound of a clump sums its pebbles' bounds (see
//! `docs/theory.md`, *Clumps*). The value is stored as the pebble's mass
//! ([`BodySet::mass`]); the motion uses only `M` and the moments.

use super::mass::PrincipalClump;
use super::template::{ClumpTemplate, Pebble};
use crate::body::{BodyBuilder, BodySet, FREE};
use crate::error::{DemError, Result, finite_vec};
use crate::integrate::rotation::{PrincipalMoments, RigidRotor};
use crate::material::MaterialTable;
use nalgebra::{Matrix3, Point3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// Grid resolution (cells along the clump's longest extent) at which a registered
/// template's union mass properties are computed unless another is given: moments
/// within 10⁻³ for 15-pebble ellipsoid clumps, 5·10⁻⁵ for two overlapping pebbles
/// (the bounds stated in [`crate::clump::mass`]).
pub const MASS_RESOLUTION: usize = 200;

/// A registered clump shape: the template in its principal frame with its mass
/// properties at unit density.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClumpShape {
    unit: PrincipalClump,
    original: ClumpTemplate,
    resolution: usize,
}

impl ClumpShape {
    /// Mass properties of `template` at unit density, `resolution` cells along it.
    pub fn new(template: &ClumpTemplate, resolution: usize) -> Result<ClumpShape> {
        Ok(ClumpShape {
            unit: template.to_principal(1.0, resolution)?,
            original: template.clone(),
            resolution,
        })
    }
    /// This shape scaled by `factor` (> 0, finite) about its body-frame origin: pebble
    /// centres and radii times `s`, the centre of mass times `s`, the volume (and the
    /// mass per unit density) times `s³`, the principal moments times `s⁵`, the
    /// principal frame unchanged. Exact: the union of the scaled pebbles is the scaled
    /// union, and a grid of `resolution` cells along the clump scales with it, so this
    /// equals [`ClumpShape::new`] of the scaled template up to rounding, without its
    /// `O(resolution³)` integration. A specimen of many stones of a few shapes at many
    /// sizes registers one scaled shape per stone at the cost of a copy.
    pub fn scaled(&self, factor: f64) -> Result<ClumpShape> {
        if !(factor.is_finite() && factor > 0.0) {
            return Err(DemError::InvalidParameter {
                field: "clump_shape.scale",
                value: factor,
                reason: "must be finite and > 0",
            });
        }
        let scale = |t: &ClumpTemplate| {
            ClumpTemplate::new(
                t.pebbles()
                    .iter()
                    .map(|p| Pebble {
                        centre: Point3::from(p.centre.coords * factor),
                        radius: p.radius * factor,
                    })
                    .collect(),
            )
        };
        let s3 = factor * factor * factor;
        let u = &self.unit;
        Ok(ClumpShape {
            unit: PrincipalClump {
                template: scale(&u.template)?,
                mass: u.mass * s3,
                volume: u.volume * s3,
                moments: u.moments * (s3 * factor * factor),
                centre: Point3::from(u.centre.coords * factor),
                orientation: u.orientation,
            },
            original: scale(&self.original)?,
            resolution: self.resolution,
        })
    }
    /// The template in its principal frame, mass and moments per unit density
    /// (`mass` = volume in m³, `moments` in m⁵).
    pub fn principal(&self) -> &PrincipalClump {
        &self.unit
    }
    /// The template as registered (its own body frame).
    pub fn template(&self) -> &ClumpTemplate {
        &self.original
    }
    /// Volume of the union of the pebbles, m³.
    pub fn volume(&self) -> f64 {
        self.unit.volume
    }
    /// Number of pebbles.
    pub fn len(&self) -> usize {
        self.unit.template.len()
    }
    /// Always false: a shape has at least one pebble.
    pub fn is_empty(&self) -> bool {
        self.unit.template.is_empty()
    }
    /// The grid resolution of the mass properties.
    pub fn resolution(&self) -> usize {
        self.resolution
    }
}

/// How to place one clump; validated by [`crate::World::add_clump`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClumpBuilder {
    shape: usize,
    position: Vector3<f64>,
    orientation: UnitQuaternion<f64>,
    velocity: Vector3<f64>,
    angular_velocity: Vector3<f64>,
    material: usize,
    id: Option<u64>,
}

impl ClumpBuilder {
    /// A clump of registered shape `shape` (the id from
    /// [`crate::World::add_clump_template`]) with its centre of mass at the origin, the
    /// template's body axes along the space axes, at rest, material 0.
    pub fn new(shape: usize) -> ClumpBuilder {
        ClumpBuilder {
            shape,
            position: Vector3::zeros(),
            orientation: UnitQuaternion::identity(),
            velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
            material: 0,
            id: None,
        }
    }
    /// Centre of mass, m.
    pub fn position(mut self, p: Point3<f64>) -> Self {
        self.position = p.coords;
        self
    }
    /// Rotation from the template's own body frame to space (dimensionless).
    pub fn orientation(mut self, q: UnitQuaternion<f64>) -> Self {
        self.orientation = q;
        self
    }
    /// Velocity of the centre of mass, m/s.
    pub fn velocity(mut self, v: Vector3<f64>) -> Self {
        self.velocity = v;
        self
    }
    /// Angular velocity in space, rad/s.
    pub fn angular_velocity(mut self, w: Vector3<f64>) -> Self {
        self.angular_velocity = w;
        self
    }
    /// Material id in the [`MaterialTable`] (its density gives the mass).
    pub fn material(mut self, id: usize) -> Self {
        self.material = id;
        self
    }
    /// Global clump id (default: one more than the largest so far).
    pub fn id(mut self, id: u64) -> Self {
        self.id = Some(id);
        self
    }
}

/// Every clump placed in a world, one array per field (see the module docs).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct ClumpSet {
    pub(crate) shapes: Vec<ClumpShape>,
    pub(crate) id: Vec<u64>,
    pub(crate) shape: Vec<u32>,
    pub(crate) material: Vec<u32>,
    pub(crate) position: Vec<Vector3<f64>>,
    pub(crate) velocity: Vec<Vector3<f64>>,
    pub(crate) rotor: Vec<RigidRotor>,
    pub(crate) mass: Vec<f64>,
    /// Total force at the last evaluation (pebbles, gravity, damping), N.
    pub(crate) force: Vec<Vector3<f64>>,
    /// Total torque about the centre of mass at the last evaluation, N·m.
    pub(crate) torque: Vec<Vector3<f64>>,
    /// Energy removed by local and global damping from each clump, J.
    pub(crate) damping_dissipated: Vec<f64>,
    /// First pebble slot of each clump (slots of clump `c`: `start[c]..start[c+1]`).
    pub(crate) start: Vec<u32>,
    /// Body storage index of each pebble slot.
    pub(crate) member: Vec<u32>,
    /// Principal-frame centre `p_k` of each pebble slot, m.
    pub(crate) offset: Vec<Vector3<f64>>,
    next_id: u64,
    #[serde(skip)]
    index: HashMap<u64, usize>,
    /// Rotation matrix, space angular velocity, centre and velocity of each clump,
    /// recomputed by every pass of [`crate::clump::motion`] that moves or kicks it (not
    /// saved).
    #[serde(skip)]
    pub(crate) frame: Vec<Frame>,
    /// Principal-frame centre `p_k` of every body in body storage order (zero for free
    /// bodies): `offset` gathered through the pebble slots, so that placing the pebbles
    /// reads it in the bodies' order. **Invariant:** current when its length is the
    /// body count; cleared by every change of the slots or of the body order (insert,
    /// remap), rebuilt by [`ClumpSet::refresh_levers`] (not saved).
    #[serde(skip)]
    pub(crate) lever: Vec<Vector3<f64>>,
}

/// The rotation matrix `R(q)`, angular velocity `ω` (rad/s), centre of mass `x_c` (m)
/// and velocity `v_c` (m/s) of a clump, side by side for placing its pebbles (one
/// clump's data in two adjacent cache lines).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Frame {
    pub rotation: Matrix3<f64>,
    pub omega: Vector3<f64>,
    pub centre: Vector3<f64>,
    pub velocity: Vector3<f64>,
}

impl Frame {
    pub(crate) fn of(rotor: &RigidRotor, centre: Vector3<f64>, velocity: Vector3<f64>) -> Frame {
        let rotation = *rotor.orientation.to_rotation_matrix().matrix();
        Frame {
            rotation,
            omega: rotation * rotor.body_angular_velocity(),
            centre,
            velocity,
        }
    }
}

impl ClumpSet {
    /// Registers a shape; returns its id.
    pub(crate) fn add_shape(
        &mut self,
        template: &ClumpTemplate,
        resolution: usize,
    ) -> Result<usize> {
        self.shapes.push(ClumpShape::new(template, resolution)?);
        Ok(self.shapes.len() - 1)
    }

    /// Registers a shape whose mass properties are already computed.
    pub(crate) fn push_shape(&mut self, shape: ClumpShape) -> usize {
        self.shapes.push(shape);
        self.shapes.len() - 1
    }

    /// Places a clump: validates `b`, inserts its pebbles into `bodies`, returns the
    /// clump's storage index.
    pub(crate) fn insert(
        &mut self,
        b: ClumpBuilder,
        bodies: &mut BodySet,
        materials: &MaterialTable,
    ) -> Result<usize> {
        let shape = self.shapes.get(b.shape).ok_or(DemError::InvalidParameter {
            field: "clump.shape",
            value: b.shape as f64,
            reason: "no shape of this id is registered (World::add_clump_template)",
        })?;
        finite_vec("clump.position", &b.position)?;
        finite_vec("clump.velocity", &b.velocity)?;
        finite_vec("clump.angular_velocity", &b.angular_velocity)?;
        if let Some(&bad) = b.orientation.coords.iter().find(|x| !x.is_finite()) {
            return Err(DemError::InvalidParameter {
                field: "clump.orientation",
                value: bad,
                reason: "every component must be finite",
            });
        }
        let density = materials.get(b.material)?.density;
        let id = b.id.unwrap_or(self.next_id);
        if id == u64::MAX {
            return Err(DemError::ReservedId { what: "clump", id });
        }
        if self.index.contains_key(&id) {
            return Err(DemError::InvalidParameter {
                field: "clump.id",
                value: id as f64,
                reason: "another clump has this global id",
            });
        }
        let unit = &shape.unit;
        let mass = density * unit.volume;
        let moments = PrincipalMoments::new(density * unit.moments)?;
        // Principal frame → template body frame → space.
        let q = b.orientation * unit.orientation;
        let rotor = RigidRotor::from_angular_velocity(moments, q, b.angular_velocity)?;
        let i_min = moments.get().min();
        let c = self.id.len();
        let first = self.member.len();
        let omega = rotor.angular_velocity();
        for (k, p) in unit.template.pebbles().iter().enumerate() {
            let r = q * p.centre.coords;
            let x = b.position + r;
            let v = b.velocity + omega.cross(&r);
            let body = BodyBuilder::sphere(p.radius)
                .position(Point3::from(x))
                .velocity(v)
                .angular_velocity(omega)
                .material(b.material);
            let i = match bodies.insert(body, materials) {
                Ok(i) => i,
                Err(e) => {
                    self.truncate_pebbles(bodies, first, k);
                    return Err(e);
                }
            };
            let m_eff = 1.0 / (1.0 / mass + p.centre.coords.norm_squared() / i_min);
            bodies.mass[i] = m_eff;
            bodies.inertia[i] = 0.4 * m_eff * p.radius * p.radius;
            bodies.owner[i] = c as u32;
            bodies.slot[i] = (first + k) as u32;
            self.member.push(i as u32);
            self.offset.push(p.centre.coords);
        }
        self.id.push(id);
        self.shape.push(b.shape as u32);
        self.material.push(b.material as u32);
        self.position.push(b.position);
        self.velocity.push(b.velocity);
        self.rotor.push(rotor);
        self.mass.push(mass);
        self.force.push(Vector3::zeros());
        self.torque.push(Vector3::zeros());
        self.damping_dissipated.push(0.0);
        self.frame.push(Frame::of(&rotor, b.position, b.velocity));
        self.lever.clear();
        self.start.push(first as u32);
        self.index.insert(id, c);
        self.next_id = self.next_id.max(id + 1);
        Ok(c)
    }

    /// Undoes the pebbles of a clump whose insertion failed at pebble `k` (no pebble
    /// can fail after the first, which has the clump's material, but stay safe).
    fn truncate_pebbles(&mut self, bodies: &mut BodySet, first: usize, k: usize) {
        if k > 0 {
            // Pebbles keep their bodies; mark them free so they move as spheres.
            for e in first..first + k {
                let i = self.member[e] as usize;
                bodies.owner[i] = FREE;
                bodies.slot[i] = FREE;
            }
        }
        self.member.truncate(first);
        self.offset.truncate(first);
        self.lever.clear();
    }

    /// Rebuilds the id → index map (after deserialising).
    pub(crate) fn reindex(&mut self) {
        self.index = self.id.iter().enumerate().map(|(i, &g)| (g, i)).collect();
    }

    /// Follows a permutation of the bodies (`new_of[old] = new`).
    pub(crate) fn remap(&mut self, new_of: &[u32]) {
        for m in &mut self.member {
            *m = new_of[*m as usize];
        }
        self.lever.clear();
    }

    /// Rebuilds [`ClumpSet::lever`] for `bodies` unless it is current (its invariant).
    pub(crate) fn refresh_levers(&mut self, bodies: &BodySet) {
        if self.lever.len() == bodies.len() {
            return;
        }
        self.lever.clear();
        self.lever.resize(bodies.len(), Vector3::zeros());
        for (&i, p) in self.member.iter().zip(&self.offset) {
            self.lever[i as usize] = *p;
        }
    }

    /// Every clump's [`Frame`] from its rotor, centre and velocity, when the frames are
    /// not one per clump (after a checkpoint load, until the first drift).
    pub(crate) fn ensure_frames(&mut self) {
        if self.frame.len() != self.id.len() {
            self.frame = (0..self.id.len())
                .map(|c| Frame::of(&self.rotor[c], self.position[c], self.velocity[c]))
                .collect();
        }
    }

    /// Pebble slots of clump `c`.
    #[inline]
    pub(crate) fn slots(&self, c: usize) -> std::ops::Range<usize> {
        let a = self.start[c] as usize;
        let e = self
            .start
            .get(c + 1)
            .map_or(self.member.len(), |&s| s as usize);
        a..e
    }

    /// Number of clumps.
    pub fn len(&self) -> usize {
        self.id.len()
    }
    /// Whether there are no clumps.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }
    /// Registered shapes, by id.
    pub fn shapes(&self) -> &[ClumpShape] {
        &self.shapes
    }
    /// Storage index of global clump id `id`.
    pub fn index_of(&self, id: u64) -> Option<usize> {
        self.index.get(&id).copied()
    }
    /// Global id of clump `c`.
    pub fn id(&self, c: usize) -> u64 {
        self.id[c]
    }
    /// Shape id of clump `c`.
    pub fn shape(&self, c: usize) -> usize {
        self.shape[c] as usize
    }
    /// Material id of clump `c`.
    pub fn material(&self, c: usize) -> usize {
        self.material[c] as usize
    }
    /// Centre of mass of clump `c`, m.
    pub fn position(&self, c: usize) -> Point3<f64> {
        Point3::from(self.position[c])
    }
    /// Velocity of the centre of mass of clump `c`, m/s.
    pub fn velocity(&self, c: usize) -> Vector3<f64> {
        self.velocity[c]
    }
    /// Space-frame angular velocity of clump `c`, rad/s.
    pub fn angular_velocity(&self, c: usize) -> Vector3<f64> {
        self.rotor[c].angular_velocity()
    }
    /// Space-frame angular momentum of clump `c` about its centre of mass (physical,
    /// before mass scaling), kg·m²/s.
    pub fn angular_momentum(&self, c: usize) -> Vector3<f64> {
        self.rotor[c].space_momentum()
    }
    /// Rotation from the template's own body frame to space (dimensionless).
    pub fn orientation(&self, c: usize) -> UnitQuaternion<f64> {
        let unit = &self.shapes[self.shape[c] as usize].unit;
        self.rotor[c].orientation * unit.orientation.inverse()
    }
    /// Orientation, body momentum and principal moments of clump `c` (principal frame
    /// to space; physical moments, kg·m²).
    pub fn rotor(&self, c: usize) -> &RigidRotor {
        &self.rotor[c]
    }
    /// Physical mass of clump `c`, kg (before mass scaling).
    pub fn mass(&self, c: usize) -> f64 {
        self.mass[c]
    }
    /// Volume of clump `c` (union of its pebbles), m³.
    pub fn volume(&self, c: usize) -> f64 {
        self.shapes[self.shape[c] as usize].volume()
    }
    /// Total force on clump `c` at the last evaluation (pebble contacts and bonds,
    /// gravity `M g`, damping), N.
    pub fn force(&self, c: usize) -> Vector3<f64> {
        self.force[c]
    }
    /// Total torque about the centre of mass of clump `c` at the last evaluation, N·m.
    pub fn torque(&self, c: usize) -> Vector3<f64> {
        self.torque[c]
    }
    /// Body storage indices of the pebbles of clump `c`, in its shape's pebble order.
    pub fn pebbles(&self, c: usize) -> &[u32] {
        &self.member[self.slots(c)]
    }
}

/// Drops the pairs of pebbles of one clump from a sorted pair list.
pub(crate) fn drop_internal(mut pairs: Vec<[u32; 2]>, owner: &[u32]) -> Vec<[u32; 2]> {
    pairs.retain(|&[i, j]| {
        let o = owner[i as usize];
        o == FREE || o != owner[j as usize]
    });
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;

    fn three_pebbles() -> ClumpTemplate {
        // Overlapping, off-centre and unequal: a principal frame away from the body
        // frame and an overlap the union integration must handle.
        ClumpTemplate::new(vec![
            Pebble {
                centre: Point3::new(0.0, 0.0, 0.0),
                radius: 1.0,
            },
            Pebble {
                centre: Point3::new(1.2, 0.3, 0.0),
                radius: 0.7,
            },
            Pebble {
                centre: Point3::new(-0.4, 1.0, 0.5),
                radius: 0.5,
            },
        ])
        .unwrap()
    }

    #[test]
    fn scaled_shape_equals_the_shape_of_the_scaled_template() {
        let unit = ClumpShape::new(&three_pebbles(), 48).unwrap();
        let s = 3.7e-3;
        let scaled = unit.scaled(s).unwrap();
        let direct_template = ClumpTemplate::new(
            three_pebbles()
                .pebbles()
                .iter()
                .map(|p| Pebble {
                    centre: Point3::from(p.centre.coords * s),
                    radius: p.radius * s,
                })
                .collect(),
        )
        .unwrap();
        let direct = ClumpShape::new(&direct_template, 48).unwrap();
        let (a, b) = (scaled.principal(), direct.principal());
        // The grid scales with the clump, so the two integrations see the same cells:
        // they agree to rounding (1e-9 relative leaves room for the sums' order), far
        // below the grid's own error (~1e-3 at 48 cells).
        let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
        assert!(rel(a.volume, b.volume) < 1e-9, "{} {}", a.volume, b.volume);
        assert!(rel(a.mass, b.mass) < 1e-9);
        for k in 0..3 {
            assert!(rel(a.moments[k], b.moments[k]) < 1e-9, "{k}");
            assert!((a.centre[k] - b.centre[k]).abs() < 1e-9 * s);
        }
        // Volume ∝ s³ and moments ∝ s⁵ exactly as stated.
        let u = unit.principal();
        assert!(rel(a.volume, u.volume * s * s * s) < 1e-15);
        assert!(rel(a.moments[0], u.moments[0] * s.powi(5)) < 1e-14);
        assert_eq!(scaled.len(), 3);
        assert_eq!(scaled.resolution(), 48);
    }

    #[test]
    fn scaled_refuses_a_bad_factor() {
        let unit = ClumpShape::new(&three_pebbles(), 16).unwrap();
        for f in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = unit.scaled(f).unwrap_err().to_string();
            assert!(e.contains("clump_shape.scale"), "{e}");
        }
    }
}
