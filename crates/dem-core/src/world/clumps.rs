//! The clump part of [`World`]: shapes, placement, clump-level counts.

use super::World;
use crate::clump::{ClumpBuilder, ClumpSet, ClumpTemplate, MASS_RESOLUTION, motion};
use crate::error::Result;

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
