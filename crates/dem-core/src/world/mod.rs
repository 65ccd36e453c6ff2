//! The state of a run ([`World`]) and the one [`step`] that advances it.
//!
//! The folder follows the stages of a step, in the manner of rapier's pipeline:
//!
//! | file | stage |
//! |---|---|
//! | `params.rs` | what a step needs that is not state: [`Params`], [`Warning`], [`Timings`] |
//! | `pipeline.rs` | [`step`]: the order of the stages, top to bottom |
//! | `rebuild.rs` | the neighbour rebuild: Verlet test, list merge with histories, per-body contact index |
//! | `sort.rs` | the optional spatial sort of bodies |
//! | `contacts.rs` | the contact kernels (body–body, body–wall, mesh features, Burgers) |
//! | `bonds.rs` | the bond cycle |
//! | `motion.rs` | kick, drift, force summation and damping, force-driven walls |
//! | `critical.rs` | the critical time step |
//! | `energy.rs` | the energy account |
//! | `walls.rs` | walls changed by a script during a run |
//! | `clumps.rs` | clump shapes and placement |
//!
//! # Invariants
//!
//! - Contact lists are sorted by pair and every per-body sum runs over the per-body
//!   index in list order, so results do not depend on the thread count.
//! - `primed` is true when the forces of the current state have been evaluated; any
//!   change of state from outside (bodies, walls, mass scale, periodic domain) clears
//!   it, and the next step evaluates the forces once without advancing any history.
//! - A step runs its loops on the rayon pool it is called from ([`step`], "Threads").

use crate::body::{BodyBuilder, BodySet};
use crate::bond::{BondSet, cycle};
use crate::clump::ClumpSet;
use crate::clump::set::drop_internal;
use crate::contact::{ContactList, PairProperties};
use crate::error::{DemError, Result, positive};
use crate::material::MaterialTable;
use crate::periodic::{self, Open, PeriodicDomain};
use crate::search;
use crate::wall::{DrivenMotion, MeshContactSet, Wall, WallKind, WallMotion, WallSet};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

mod bonds;
mod clumps;
mod consistency;
mod contacts;
mod critical;
mod energy;
mod motion;
mod params;
mod pipeline;
mod rebuild;
mod sort;
mod walls;

pub(crate) use critical::{BondRows, for_each_row};
pub use energy::Energy;
pub use params::{Params, Timings, Warning};
pub use pipeline::{evaluate, step};
use rebuild::{Csr, Verlet};
pub use walls::ContactHistories;

/// The time and step count at which the current time step `dt` took over. Simulated
/// time is `t = time + (steps − step)·dt`: for a constant step the same bits as
/// `steps·dt`, and continuous when the step changes (after mass scaling, say). A
/// checkpoint without it (older versions) loads as `dt = 0`, which the first step
/// replaces by the current time and step.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
struct Epoch {
    time: f64,
    step: u64,
    dt: f64,
}

/// The whole state of a run: bodies, walls, contacts with their history, time,
/// counters, energy account. Serialisable (see [`crate::io::checkpoint`]).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct World {
    materials: MaterialTable,
    bodies: BodySet,
    walls: WallSet,
    contacts: ContactList,
    wall_contacts: ContactList,
    verlet: Verlet,
    time: f64,
    steps: u64,
    /// Where the current time step began: simulated time is accumulated across
    /// changes of the step, not recomputed as steps × the current step.
    #[serde(default)]
    epoch: Epoch,
    mass_scale: f64,
    retired_dissipated: f64,
    retired_wall_work: f64,
    /// Force-driven motions whose wall was removed or given another motion, with the
    /// wall's last reference point: their energy stays in the account.
    #[serde(default)]
    retired_driven: Vec<(DrivenMotion, Vector3<f64>)>,
    warnings: Vec<Warning>,
    primed: bool,
    #[serde(default)]
    bonds: BondSet,
    /// Sphere–mesh contacts, a history per feature ([`crate::wall::mesh_contacts`]).
    #[serde(default)]
    mesh_contacts: MeshContactSet,
    #[serde(default)]
    periodic: PeriodicDomain,
    #[serde(default)]
    clumps: ClumpSet,
    #[serde(skip)]
    csr: Csr,
    /// The bonds' rows of the critical-step bound at the last body-list build
    /// ([`critical`]'s invariant).
    #[serde(skip)]
    bond_rows: BondRows,
    #[serde(skip)]
    timings: Timings,
}

impl World {
    /// An empty world with these materials.
    pub fn new(materials: MaterialTable) -> World {
        World {
            materials,
            bodies: BodySet::new(),
            walls: WallSet::new(),
            contacts: ContactList::default(),
            wall_contacts: ContactList::default(),
            verlet: Verlet {
                stale: true,
                ..Verlet::default()
            },
            time: 0.0,
            steps: 0,
            epoch: Epoch::default(),
            mass_scale: 1.0,
            retired_dissipated: 0.0,
            retired_wall_work: 0.0,
            retired_driven: Vec::new(),
            warnings: Vec::new(),
            primed: false,
            bonds: BondSet::default(),
            mesh_contacts: MeshContactSet::default(),
            periodic: PeriodicDomain::open(),
            clumps: ClumpSet::default(),
            csr: Csr::default(),
            bond_rows: BondRows::default(),
            timings: Timings::default(),
        }
    }

    /// Adds a body; returns its storage index.
    pub fn add_body(&mut self, b: BodyBuilder) -> Result<usize> {
        let i = self.bodies.insert(b, &self.materials)?;
        self.verlet.stale = true;
        self.primed = false;
        Ok(i)
    }

    /// Adds a kinematic wall; returns its index.
    pub fn add_wall(&mut self, w: WallKind) -> Result<usize> {
        self.add_wall_with(w, WallMotion::Kinematic)
    }

    /// Adds a wall with its motion (kinematic or force-driven,
    /// [`crate::wall::motion`]); returns its index.
    pub fn add_wall_with(&mut self, w: WallKind, motion: WallMotion) -> Result<usize> {
        self.materials.get(w.material())?;
        crate::wall::check_motion(&w, &motion)?;
        self.walls.push(w, motion);
        self.verlet.stale = true;
        self.primed = false;
        Ok(self.walls.len() - 1)
    }

    /// Makes the domain periodic in `x` and/or `y` (or open again with
    /// [`PeriodicDomain::open`]); see [`crate::periodic`]. Positions are wrapped into
    /// the box at the next contact-list build and after every drift. Every step then
    /// refuses a period shorter than `2(2R_max + skin + bond gap)` and gravity along a
    /// periodic axis.
    pub fn set_periodic(&mut self, domain: PeriodicDomain) {
        self.periodic = domain;
        self.verlet.stale = true;
        self.primed = false;
    }

    /// The periodic domain (open unless set with [`World::set_periodic`]).
    pub fn periodic(&self) -> &PeriodicDomain {
        &self.periodic
    }

    /// Sets the mass-scaling factor `s` (> 0): inertial mass `s·m` and inertia `s·I`.
    pub fn set_mass_scale(&mut self, s: f64) -> Result<()> {
        self.mass_scale = positive("world.mass_scale", s)?;
        self.verlet.stale = true;
        self.verlet.recompute = true;
        self.primed = false;
        Ok(())
    }

    /// The mass-scaling factor.
    pub fn mass_scale(&self) -> f64 {
        self.mass_scale
    }
    /// Materials.
    pub fn materials(&self) -> &MaterialTable {
        &self.materials
    }
    /// Bodies.
    pub fn bodies(&self) -> &BodySet {
        &self.bodies
    }
    /// Bodies, to set velocities (positions are moved only by [`step`]).
    pub fn bodies_mut(&mut self) -> &mut BodySet {
        self.primed = false;
        &mut self.bodies
    }
    /// Walls.
    pub fn walls(&self) -> &WallSet {
        &self.walls
    }
    /// Body–body contact list (touching pairs and pairs within the skin).
    pub fn contacts(&self) -> &ContactList {
        &self.contacts
    }
    /// Body–wall contact list.
    pub fn wall_contacts(&self) -> &ContactList {
        &self.wall_contacts
    }
    /// Sphere–mesh candidates with their per-feature contacts.
    pub fn mesh_contacts(&self) -> &MeshContactSet {
        &self.mesh_contacts
    }
    /// Bonds, intact and broken, with their counters.
    pub fn bonds(&self) -> &BondSet {
        &self.bonds
    }

    /// Specimen set-up: bonds every pair of bodies the bond rule of `params` accepts
    /// among those within the rule's gap (or the skin when the rule states no gap),
    /// with zero force; pairs already bonded are left alone. Returns the number of new
    /// bonds. Refuses parameters without bonds.
    pub fn bond_touching(&mut self, params: &Params) -> Result<usize> {
        let Some(hooks) = params.bonds.as_ref() else {
            return Err(DemError::InvalidParameter {
                field: "params.bonds",
                value: f64::NAN,
                reason: "no bond model and rule: set them with Params::with_bonds",
            });
        };
        let reach = hooks.rule().max_gap().unwrap_or(params.skin).max(0.0);
        let b = &self.bodies;
        let dom = self.periodic;
        if dom.is_periodic() {
            periodic::check_scene(&dom, &b.radius, reach, &params.gravity)?;
        }
        let mut pairs = search::periodic_body_pairs(&dom, &b.position, &b.radius, &b.flags, reach);
        if !self.clumps.is_empty() {
            pairs = drop_internal(pairs, &b.owner);
        }
        let stones = (!self.clumps.is_empty()).then(|| {
            let mut s = cycle::Stones::default();
            bonds::stones(self, &mut s);
            s
        });
        let coord = match &stones {
            Some(s) => {
                let (mut per_stone, mut coord) = (Vec::new(), Vec::new());
                bonds::stone_coordination(self, s, &mut per_stone, &mut coord);
                coord
            }
            None => {
                let mut c = cycle::coordination(b.len(), &self.contacts, &self.wall_contacts);
                self.mesh_contacts.count_into(&mut c);
                c
            }
        };
        let clock = self.bond_clock(params);
        let (bodies, bonds) = (&self.bodies, &mut self.bonds);
        let st = stones.as_ref();
        if dom.is_periodic() {
            cycle::bond_all(&dom, hooks, bodies, &pairs, &coord, st, bonds, &clock)
        } else {
            cycle::bond_all(&Open, hooks, bodies, &pairs, &coord, st, bonds, &clock)
        }
    }

    pub(super) fn bond_clock(&self, p: &Params) -> cycle::Clock {
        cycle::Clock {
            time: self.time,
            step: self.steps,
            dt: p.dt,
            builds: self.verlet.builds,
        }
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Number of body-list builds so far (a wall that moved rebuilds the wall lists
    /// alone, which this does not count).
    pub fn list_builds(&self) -> u64 {
        self.verlet.builds
    }
    /// Warnings recorded so far.
    pub fn warnings(&self) -> &[Warning] {
        &self.warnings
    }
    /// Time spent per stage since this world was made or loaded.
    pub fn timings(&self) -> Timings {
        self.timings
    }

    /// Mean coordination number: `2·(touching body pairs)/(owned bodies)`; wall
    /// contacts are not counted. Pebbles of clumps count as bodies (pairs within a
    /// clump are never listed); [`World::clump_coordination`] counts clumps.
    pub fn mean_coordination(&self) -> f64 {
        let owned = self.bodies.flags.iter().filter(|f| !f.ghost).count();
        if owned == 0 {
            return 0.0;
        }
        2.0 * self.contacts.touching() as f64 / owned as f64
    }

    /// Touching contacts (body, wall and mesh features) per body, storage order.
    pub fn contact_counts(&self) -> Vec<u32> {
        let mut c = vec![0u32; self.bodies.len()];
        for (k, s) in self.contacts.state.iter().enumerate() {
            if s.overlap > 0.0 {
                let [i, j] = self.contacts.pairs[k];
                c[i as usize] += 1;
                c[j as usize] += 1;
            }
        }
        for (k, s) in self.wall_contacts.state.iter().enumerate() {
            if s.overlap > 0.0 {
                c[self.wall_contacts.pairs[k][0] as usize] += 1;
            }
        }
        self.mesh_contacts.count_into(&mut c);
        c
    }

    /// A short report of the run's settings and state (mass scaling is named here).
    pub fn summary(&self, params: &Params) -> String {
        format!(
            "{} bodies, {} walls, {} listed pairs ({} touching), t = {} s after {} steps, \
             dt = {} s, skin = {} m, mass scaling s = {}, damping local {} global {} 1/s, law {}",
            self.bodies.len(),
            self.walls.len(),
            self.contacts.len(),
            self.contacts.touching(),
            self.time,
            self.steps,
            params.dt,
            params.skin,
            self.mass_scale,
            params.damping.local,
            params.damping.global,
            params.model.law().name()
        )
    }

    /// Rebuilds derived, unsaved data after deserialising.
    pub(crate) fn restore(&mut self) {
        if self.verlet.reference.len() != self.bodies.len() {
            // a world saved before its first neighbour build: build on the next step
            self.verlet.stale = true;
        }
        self.bodies.reindex();
        self.bodies.fill_owners();
        self.clumps.reindex();
        self.bonds.fill_memos();
        for list in [&mut self.contacts, &mut self.wall_contacts] {
            list.out = vec![Default::default(); list.pairs.len()];
            list.refresh_touching();
        }
        self.mesh_contacts.index(self.bodies.len());
        self.build_csr();
    }

    pub(super) fn pair_properties(&self, i: usize, j: Option<usize>) -> PairProperties {
        let b = &self.bodies;
        let s = self.mass_scale;
        let mi = s * b.mass[i];
        let mat_i = *self.materials.by_id(b.material(i));
        match j {
            Some(j) => {
                let mj = s * b.mass[j];
                let (ri, rj) = (b.radius[i], b.radius[j]);
                let mass_eff = match (b.flags[i].fixed, b.flags[j].fixed) {
                    (true, false) => mj,
                    (false, true) => mi,
                    _ => mi * mj / (mi + mj),
                };
                let mat_j = *self.materials.by_id(b.material(j));
                PairProperties {
                    radius_i: ri,
                    mass_i: mi,
                    material_i: mat_i,
                    body_j: Some((rj, mj, mat_j)),
                    radius_eff: ri * rj / (ri + rj),
                    mass_eff,
                    pair: *self.materials.pair(b.material(i), b.material(j)),
                }
            }
            None => PairProperties {
                radius_i: b.radius[i],
                mass_i: mi,
                material_i: mat_i,
                body_j: None,
                radius_eff: b.radius[i],
                mass_eff: mi,
                pair: *self.materials.pair(b.material(i), b.material(i)),
            },
        }
    }
}
