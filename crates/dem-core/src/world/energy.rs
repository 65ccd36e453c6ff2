//! The energy account of a run ([`Energy`]) and how [`World::energy`] books it.

use super::{Params, World};
use crate::body::FREE;
use crate::clump::motion as clump_motion;
use crate::wall::WallMotion;
use serde::{Deserialize, Serialize};

/// The energy account of a run, J. [`Energy::total`] is conserved up to the
/// time-integration error.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Energy {
    /// `Σ m̃v²/2`.
    pub kinetic_translational: f64,
    /// `Σ Ĩω²/2`.
    pub kinetic_rotational: f64,
    /// Energy in the contact springs (normal and tangential).
    pub elastic: f64,
    /// Gravitational potential `−Σ m g·x` (zero at the origin). In a periodic domain
    /// gravity along a periodic axis is refused, so wrapping never changes it.
    pub gravitational: f64,
    /// Dissipated by contact dashpots, sliders and rolling resistance.
    pub dissipated_contacts: f64,
    /// Dissipated by local and global damping.
    pub dissipated_damping: f64,
    /// Work done on the bodies by moving walls: by their prescribed motion (the free
    /// motion of force-driven walls is booked through [`Energy::wall_kinetic`],
    /// [`Energy::wall_gravitational`] and [`Energy::wall_applied_work`] instead).
    pub wall_work: f64,
    /// Strain energy of the intact bonds.
    #[serde(default)]
    pub bond_elastic: f64,
    /// Dissipated by bond dashpots and released by breaking bonds.
    #[serde(default)]
    pub dissipated_bonds: f64,
    /// Kinetic energy of the free motion of force-driven walls, `Σ M|P v|²/2`
    /// ([`crate::wall::motion`]).
    #[serde(default)]
    pub wall_kinetic: f64,
    /// Gravitational potential of force-driven walls, `−Σ M g·P x`.
    #[serde(default)]
    pub wall_gravitational: f64,
    /// Work of the applied forces on force-driven walls.
    #[serde(default)]
    pub wall_applied_work: f64,
}

impl Energy {
    /// Kinetic + elastic + gravitational + dissipated − wall work, plus the driven
    /// walls' kinetic and gravitational energy minus the work of their applied forces
    /// ([`crate::wall::motion`]).
    pub fn total(&self) -> f64 {
        self.kinetic_translational
            + self.kinetic_rotational
            + self.elastic
            + self.gravitational
            + self.dissipated_contacts
            + self.dissipated_damping
            + self.bond_elastic
            + self.dissipated_bonds
            - self.wall_work
            + self.wall_kinetic
            + self.wall_gravitational
            - self.wall_applied_work
    }
}

impl World {
    /// The energy account under `params` (gravity comes from there).
    pub fn energy(&self, params: &Params) -> Energy {
        let s = self.mass_scale;
        let b = &self.bodies;
        let mut e = Energy::default();
        for i in 0..b.len() {
            if b.flags[i].ghost || b.owner[i] != FREE {
                continue;
            }
            e.kinetic_translational += 0.5 * s * b.mass[i] * b.velocity[i].norm_squared();
            e.kinetic_rotational += 0.5 * s * b.inertia[i] * b.angular_velocity[i].norm_squared();
            e.gravitational -= b.mass[i] * params.gravity.dot(&b.position[i]);
            e.dissipated_damping += b.damping_dissipated[i];
        }
        for list in [&self.contacts, &self.wall_contacts] {
            for st in &list.state {
                e.dissipated_contacts += st.dissipated;
                e.wall_work += st.wall_work;
                e.elastic += st.elastic;
            }
        }
        if !self.clumps.is_empty() {
            let [kt, kr, g, d] = clump_motion::energy(&self.clumps, &params.gravity, s);
            e.kinetic_translational += kt;
            e.kinetic_rotational += kr;
            e.gravitational += g;
            e.dissipated_damping += d;
        }
        e.bond_elastic = self.bonds.strain_energy();
        e.dissipated_bonds = self.bonds.dissipated();
        let (d, w, el) = self.mesh_contacts.books();
        e.dissipated_contacts += d + self.retired_dissipated;
        e.wall_work += w + self.retired_wall_work;
        e.elastic += el;
        let driven = self
            .walls
            .motions
            .iter()
            .enumerate()
            .filter_map(|(k, m)| match m {
                WallMotion::Driven(d) => Some((d, self.walls.walls[k].position())),
                WallMotion::Kinematic => None,
            });
        let retired = self.retired_driven.iter().map(|(d, x)| (d, *x));
        for (d, x) in driven.chain(retired) {
            e.wall_kinetic += d.kinetic();
            e.wall_gravitational += d.potential(&params.gravity, &x);
            e.wall_applied_work += d.applied_work();
            e.wall_work -= d.contact_work();
        }
        e
    }
}
