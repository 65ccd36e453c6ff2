//! The clump part of [`World`]: shapes, placement, clump-level counts.

use super::World;
use crate::clump::set::Frame;
use crate::clump::{ClumpBuilder, ClumpSet, ClumpTemplate, MASS_RESOLUTION, motion};
use crate::error::{DemError, Result, finite_vec};
use crate::integrate::rotation::RigidRotor;
use nalgebra::Vector3;

impl World {
    /// Registers a clump shape, its union mass properties computed once at
    /// [`MASS_RESOLUTION`] grid cells along it (see [`crate::clump::set`]); returns the
    /// shape id for [`ClumpBuilder::new`].
    pub fn add_clump_template(&mut self, template: &ClumpTemplate) -> Result<usize> {
        self.clumps.add_shape(template, MASS_RESOLUTION)
    }

    /// Registers a clump shape with its mass properties at `resolution` grid cells
    /// along it (≥ 1; see [`crate::clump::mass`] for the error at each resolution).
    pub fn add_clump_template_with_resolution(
        &mut self,
        template: &ClumpTemplate,
        resolution: usize,
    ) -> Result<usize> {
        self.clumps.add_shape(template, resolution)
    }

    /// Registers a shape whose mass properties are already computed (a
    /// [`crate::clump::ClumpShape`] from [`crate::clump::ClumpShape::new`], or one of
    /// them [`crate::clump::ClumpShape::scaled`]); returns the shape id for
    /// [`ClumpBuilder::new`].
    pub fn add_clump_shape(&mut self, shape: crate::clump::ClumpShape) -> usize {
        self.clumps.push_shape(shape)
    }

    /// Places a clump: its pebbles become bodies (spheres) of the [`crate::BodySet`],
    /// moved by the clump. Returns the clump's storage index in [`World::clumps`].
    /// Refuses an unknown shape or material, non-finite vectors or orientation, or a
    /// repeated clump id, naming the field.
    pub fn add_clump(&mut self, b: ClumpBuilder) -> Result<usize> {
        let c = self.clumps.insert(b, &mut self.bodies, &self.materials)?;
        self.verlet.stale = true;
        self.primed = false;
        Ok(c)
    }

    /// Sets the velocity of clump `c` (storage index) to `velocity` (m/s, finite) and
    /// its space-frame angular velocity to `angular_velocity` (rad/s, finite): the body
    /// momentum becomes `L_b = I·(q⁻¹ω)` and every pebble takes the rigid-body velocity
    /// `v_k = v + ω × (x_k − x_c)` and `ω_k = ω`. (Pebble velocities set through
    /// [`World::bodies_mut`] are overwritten by their clump at the next step.)
    pub fn set_clump_velocity(
        &mut self,
        c: usize,
        velocity: Vector3<f64>,
        angular_velocity: Vector3<f64>,
    ) -> Result<()> {
        if c >= self.clumps.len() {
            return Err(DemError::InvalidParameter {
                field: "clump",
                value: c as f64,
                reason: "no clump has this storage index",
            });
        }
        finite_vec("clump.velocity", &velocity)?;
        finite_vec("clump.angular_velocity", &angular_velocity)?;
        let r = &self.clumps.rotor[c];
        self.clumps.rotor[c] =
            RigidRotor::from_angular_velocity(r.moments, r.orientation, angular_velocity)?;
        self.clumps.velocity[c] = velocity;
        // The cached frames that place the pebbles (empty after a checkpoint load until
        // the first drift).
        self.clumps.ensure_frames();
        let cs = &mut self.clumps;
        cs.frame[c] = Frame::of(&cs.rotor[c], cs.position[c], velocity);
        let domain = self.periodic;
        motion::place_pebbles(&mut self.clumps, &mut self.bodies, &domain, None);
        self.primed = false;
        Ok(())
    }

    /// Clumps.
    pub fn clumps(&self) -> &ClumpSet {
        &self.clumps
    }

    /// Mean clump coordination number: `2·(distinct pairs of clumps with at least one
    /// touching pebble contact)/(clumps)`; contacts with walls and free spheres are not
    /// counted (0 without clumps).
    pub fn clump_coordination(&self) -> f64 {
        if self.clumps.is_empty() {
            return 0.0;
        }
        let st = &self.contacts.state;
        let pairs = motion::touching_pairs(&self.bodies.owner, &self.contacts.pairs, |k| {
            st[k].overlap > 0.0
        });
        2.0 * pairs as f64 / self.clumps.len() as f64
    }
}
