//! Walls changed by a script during a run: prescribed velocity and spin, the applied
//! force and the motion of a wall, a move to a new place (the roller back at the start
//! of its next pass), and walls removed.
//!
//! Every change is validated (the wall index, finite vectors, what the wall kind can
//! do) and leaves the run consistent:
//!
//! - **forces**: the world is marked unprimed, so the next [`crate::step`] evaluates the
//!   forces of the changed state first, with no history increment (a change of velocity
//!   changes the dashpot forces of the wall's contacts);
//! - **critical step**: a change that can change it (motion, place, removal) marks the
//!   contact list stale, so the next step rebuilds it and checks the step against the
//!   new bound ([`crate::World::critical_timestep`]);
//! - **energy account**: a wall that is moved at once or removed does no work through a
//!   motion. Its contacts that end close their books as a separation does (their stored
//!   energy is booked as dissipated); a move that keeps histories lets the next prime
//!   book the change of the kept springs' stored energy against their dissipation, so
//!   [`crate::Energy::total`] stays where it was; a force-driven wall's kinetic and
//!   gravitational energy and the work of its applied force, which the account carries
//!   ([`crate::wall::motion`]), are moved into [`crate::Energy::wall_work`] when the
//!   wall is removed or moved, so the total does not jump either;
//! - **checkpoints**: every change is to saved state (walls, motions, contact lists), so
//!   a checkpoint written after it restarts bitwise.

use super::World;
use crate::error::{DemError, Result, finite_vec};
use crate::wall::{WallKind, WallMotion, start_motion};
use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

/// What the contacts of a wall keep when the wall is moved to a new place
/// ([`World::move_wall`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ContactHistories {
    /// Contacts still listed after the move keep their tangential springs (a small
    /// correction of the wall's place).
    Keep,
    /// Every contact of the wall ends at the move, as in a separation (the roller
    /// lifted and carried back to the start of its next pass).
    Clear,
}

impl World {
    fn wall_index(&self, k: usize) -> Result<()> {
        if k < self.walls.len() {
            Ok(())
        } else {
            Err(DemError::InvalidParameter {
                field: "wall",
                value: k as f64,
                reason: "no wall with this index",
            })
        }
    }

    /// Sets the translation velocity of wall `k` (m/s, finite). On a force-driven
    /// wall this sets the prescribed components and restarts the free ones from `v`.
    pub fn set_wall_velocity(&mut self, k: usize, v: Vector3<f64>) -> Result<()> {
        self.wall_index(k)?;
        finite_vec("wall.velocity", &v)?;
        self.walls.walls[k].set_velocity(v);
        if let Some(WallMotion::Driven(d)) = self.walls.motions.get_mut(k) {
            // The kinetic energy of the free motion changes by the script: carry the
            // difference so that the total does not jump.
            let before = d.kinetic();
            d.start(&v);
            self.retired_wall_work += d.kinetic() - before;
        }
        self.primed = false;
        Ok(())
    }

    /// Sets the spin of wall `k`: its angular velocity (rad/s, world frame, finite).
    /// A drum ([`crate::wall::CylinderWall`]) spins about its own axis only, so `spin`
    /// must be parallel to it (off-axis part ≤ 10⁻¹² |spin|); a mesh spins about its
    /// origin; a plane has no spin (only zero is accepted).
    pub fn set_wall_spin(&mut self, k: usize, spin: Vector3<f64>) -> Result<()> {
        self.wall_index(k)?;
        finite_vec("wall.spin", &spin)?;
        match &mut self.walls.walls[k] {
            WallKind::Plane(_) => {
                if spin != Vector3::zeros() {
                    return Err(DemError::InvalidParameter {
                        field: "wall.spin",
                        value: spin.norm(),
                        reason: "a plane wall has no spin",
                    });
                }
            }
            WallKind::Cylinder(c) => {
                let along = spin.dot(&c.axis());
                let off = (spin - c.axis() * along).norm();
                if off > 1e-12 * spin.norm() {
                    return Err(DemError::InvalidParameter {
                        field: "wall.spin",
                        value: off,
                        reason: "a drum spins about its own axis: the spin must be parallel to it",
                    });
                }
                c.set_spin(along);
            }
            WallKind::Mesh(m) => m.set_spin(spin),
        }
        self.primed = false;
        Ok(())
    }

    /// Sets the applied force of force-driven wall `k` (N, finite, world frame; only
    /// its free components act). Refused for a kinematic wall.
    pub fn set_wall_force(&mut self, k: usize, force: Vector3<f64>) -> Result<()> {
        self.wall_index(k)?;
        match self.walls.motions.get_mut(k) {
            Some(WallMotion::Driven(d)) => d.set_force(&force)?,
            _ => {
                return Err(DemError::InvalidParameter {
                    field: "wall.force",
                    value: k as f64,
                    reason: "the wall is kinematic: give it a driven motion first \
                             (World::set_wall_motion)",
                });
            }
        }
        self.primed = false;
        Ok(())
    }

    /// Replaces the motion of wall `k` (kinematic or force-driven,
    /// [`crate::wall::motion`]). A new driven motion starts at the wall's current
    /// velocity on its free axes, with no applied work yet.
    pub fn set_wall_motion(&mut self, k: usize, motion: WallMotion) -> Result<()> {
        self.wall_index(k)?;
        self.retire_driven(k);
        crate::wall::check_motion(&self.walls.walls[k], &motion)?;
        let pos = self.walls.walls[k].position();
        let motion = match start_motion(&self.walls.walls[k], motion) {
            WallMotion::Driven(mut d) => {
                // Its energy enters the account now: the potential starts at zero here
                // and the kinetic energy it starts with is carried as wall work, so
                // the total does not jump.
                d.zero_potential_at(&pos);
                self.retired_wall_work += d.kinetic();
                WallMotion::Driven(d)
            }
            m => m,
        };
        self.walls
            .motions
            .resize(self.walls.len(), WallMotion::Kinematic);
        self.walls.motions[k] = motion;
        self.verlet.stale = true;
        self.primed = false;
        Ok(())
    }

    /// Moves wall `k` at once so that its reference point (plane point, drum centre,
    /// mesh origin; [`WallKind::position`]) is at `to` (m, finite): a scripted move,
    /// not a motion (no work is done on the bodies through it). Its velocity, spin and
    /// motion are kept. `histories` says whether its contacts survive the move
    /// ([`ContactHistories`]).
    pub fn move_wall(
        &mut self,
        k: usize,
        to: Point3<f64>,
        histories: ContactHistories,
    ) -> Result<()> {
        self.wall_index(k)?;
        finite_vec("wall.position", &to.coords)?;
        let d = to.coords - self.walls.walls[k].position();
        if let Some(WallMotion::Driven(m)) = self.walls.motions.get_mut(k) {
            m.record_move(&d);
        }
        if histories == ContactHistories::Clear {
            self.close_wall_contacts(k, false);
        }
        self.walls.walls[k].translate(&d);
        self.verlet.stale = true;
        self.primed = false;
        Ok(())
    }

    /// Removes wall `k` and returns it; the walls after it move down by one index (their
    /// contacts follow, histories kept). Its contacts end as in a separation.
    pub fn remove_wall(&mut self, k: usize) -> Result<WallKind> {
        self.wall_index(k)?;
        self.retire_driven(k);
        self.close_wall_contacts(k, true);
        let wall = self.walls.walls.remove(k);
        if k < self.walls.motions.len() {
            self.walls.motions.remove(k);
        }
        self.verlet.stale = true;
        self.primed = false;
        Ok(wall)
    }

    /// Keeps the energy books of driven wall `k` (kinetic, gravitational, applied and
    /// contact work) in the account when its motion is replaced or it is removed.
    fn retire_driven(&mut self, k: usize) {
        if let Some(WallMotion::Driven(d)) = self.walls.motions.get(k) {
            let x = self.walls.walls[k].position();
            self.retired_driven.push((*d, x));
        }
    }

    /// Ends every contact of wall `k` (plane, drum and mesh features), closing its books
    /// into the retired totals; with `renumber`, walls after `k` move down by one.
    fn close_wall_contacts(&mut self, k: usize, renumber: bool) {
        let (mut dissipated, mut work) = (0.0, 0.0);
        for (pair, s) in self
            .wall_contacts
            .pairs
            .iter()
            .zip(&self.wall_contacts.state)
        {
            if pair[1] as usize == k {
                dissipated += s.dissipated + s.elastic;
                work += s.wall_work;
            }
        }
        self.wall_contacts.retain_pairs(|p| p[1] as usize != k);
        if renumber {
            for p in &mut self.wall_contacts.pairs {
                if p[1] as usize > k {
                    p[1] -= 1;
                }
            }
        }
        let (d, w) = self.mesh_contacts.drop_wall(k, renumber);
        self.retired_dissipated += dissipated + d;
        self.retired_wall_work += work + w;
        self.mesh_contacts.index(self.bodies.len());
        self.build_csr();
    }
}
