//! The state of a run ([`World`]), its parameters ([`Params`]) and the one [`step`].

use crate::body::{BodyBuilder, BodySet, FREE};
use crate::bond::{BondFormationRule, BondHooks, BondModel, BondSet, cycle};
use crate::clump::ClumpSet;
use crate::clump::{motion as clump_motion, set::drop_internal};
use crate::contact::burgers::BurgersModel;
use crate::contact::burgers_law::{self, BurgersHook, BurgersLaw};
use crate::contact::{
    ContactLaw, ContactList, ContactModel, ContactState, Kinematics, PairProperties, release,
    respond,
};
use crate::error::{DemError, Result, finite_vec, non_negative, positive};
use crate::integrate::{Damping, TimeStepPolicy, sign};
use crate::material::MaterialTable;
use crate::periodic::{self, Branch, Open, PeriodicDomain};
use crate::search;
use crate::wall::{MeshContactSet, Wall, WallKind, WallMotion, WallSet};
use nalgebra::Vector3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use std::time::{Duration, Instant};

mod clumps;

/// Contacts per parallel work item; fixed so the work split never changes results
/// (each contact is computed alone; only its storage slot is shared).
const CHUNK: usize = 2048;

/// Parameters of a run: everything [`step`] needs that is not state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Params {
    dt: f64,
    gravity: Vector3<f64>,
    model: ContactModel,
    skin: f64,
    damping: Damping,
    policy: TimeStepPolicy,
    #[serde(default)]
    sort_every: u32,
    #[serde(skip)]
    bonds: Option<BondHooks>,
    #[serde(skip)]
    burgers: Option<BurgersHook>,
}

impl Params {
    /// Time step `dt` (s, > 0) and contact law; no gravity, no damping, skin 0,
    /// steps above the critical one refused.
    pub fn new(dt: f64, model: ContactModel) -> Result<Params> {
        Ok(Params {
            dt: positive("params.dt", dt)?,
            gravity: Vector3::zeros(),
            model,
            skin: 0.0,
            damping: Damping::none(),
            policy: TimeStepPolicy::Refuse,
            sort_every: 0,
            bonds: None,
            burgers: None,
        })
    }
    /// Gravitational acceleration, m/s².
    pub fn with_gravity(mut self, g: Vector3<f64>) -> Result<Params> {
        self.gravity = finite_vec("params.gravity", &g)?;
        Ok(self)
    }
    /// Verlet skin (m, ≥ 0): the list is rebuilt when a body moved more than half of it.
    pub fn with_skin(mut self, skin: f64) -> Result<Params> {
        self.skin = non_negative("params.skin", skin)?;
        Ok(self)
    }
    /// Damping options.
    pub fn with_damping(mut self, d: Damping) -> Params {
        self.damping = d;
        self
    }
    /// What to do above the critical step.
    pub fn with_policy(mut self, p: TimeStepPolicy) -> Params {
        self.policy = p;
        self
    }
    /// Reorders the bodies in space (cell order) at every `every`-th contact-list build,
    /// so that neighbours sit close in memory (0, the default, never reorders). Storage
    /// indices then change: address bodies by global id ([`BodySet::index_of`]).
    pub fn with_spatial_sort(mut self, every: u32) -> Params {
        self.sort_every = every;
        self
    }

    /// Bonds: every cycle `model` gives each bond its properties and `rule` decides
    /// which listed pairs without an intact bond form one (see [`crate::bond`]). Not
    /// saved with the parameters; supply them again after a restart.
    pub fn with_bonds(
        mut self,
        model: Arc<dyn BondModel>,
        rule: Arc<dyn BondFormationRule>,
    ) -> Params {
        self.bonds = Some(BondHooks::new(model, rule));
        self
    }
    /// Bonds with hooks already made (e.g. [`BondHooks::fixed`]).
    pub fn with_bond_hooks(mut self, hooks: BondHooks) -> Params {
        self.bonds = Some(hooks);
        self
    }
    /// The bond hooks, if bonds are on.
    pub fn bond_hooks(&self) -> Option<&BondHooks> {
        self.bonds.as_ref()
    }

    /// Burgers constants per contact: under [`ContactModel::Burgers`], every step `model`
    /// gives each touching contact its normal and shear elements (see
    /// [`crate::contact::burgers_law`]); without it the variant's constants apply. Not
    /// saved with the parameters; supply it again after a restart.
    pub fn with_burgers_model(mut self, model: Arc<dyn BurgersModel>) -> Params {
        self.burgers = Some(BurgersHook(model));
        self
    }
    /// The Burgers constants hook, if set.
    pub fn burgers_model(&self) -> Option<&dyn BurgersModel> {
        self.burgers.as_ref().map(|h| &*h.0)
    }

    /// The same parameters with another time step (s, > 0).
    pub fn with_dt(mut self, dt: f64) -> Result<Params> {
        self.dt = positive("params.dt", dt)?;
        Ok(self)
    }
    /// Time step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// Gravity, m/s².
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }
    /// Contact law.
    pub fn model(&self) -> &ContactModel {
        &self.model
    }
    /// Verlet skin, m.
    pub fn skin(&self) -> f64 {
        self.skin
    }
    /// Damping.
    pub fn damping(&self) -> Damping {
        self.damping
    }
}

/// Something the run noticed and went on with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Warning {
    /// The time step exceeded the critical step of a contact ([`TimeStepPolicy::Warn`]).
    TimeStepAboveCritical {
        /// The time step, s.
        dt: f64,
        /// The critical step, s.
        critical: f64,
        /// Which contact set it.
        limit: String,
        /// The step at which it was found.
        step: u64,
    },
}

/// Wall-clock time spent in each stage since the world was made (not saved).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Timings {
    /// Neighbour search and contact-list rebuilds.
    pub search: Duration,
    /// Contact forces.
    pub contacts: Duration,
    /// Force summation per body, damping, Verlet kicks and drift.
    pub integration: Duration,
}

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

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Verlet {
    reference: Vec<Vector3<f64>>,
    skin: f64,
    builds: u64,
    stale: bool,
    recompute: bool,
}

/// Contact indices per body, in contact order: the fixed order of force summation.
#[derive(Debug, Clone, Default)]
struct Csr {
    start: Vec<u32>,
    entries: Vec<u32>,
    wall_start: Vec<u32>,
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
    mass_scale: f64,
    retired_dissipated: f64,
    retired_wall_work: f64,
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
            mass_scale: 1.0,
            retired_dissipated: 0.0,
            retired_wall_work: 0.0,
            warnings: Vec::new(),
            primed: false,
            bonds: BondSet::default(),
            mesh_contacts: MeshContactSet::default(),
            periodic: PeriodicDomain::open(),
            clumps: ClumpSet::default(),
            csr: Csr::default(),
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
        let mut coord = cycle::coordination(b.len(), &self.contacts, &self.wall_contacts);
        self.mesh_contacts.count_into(&mut coord);
        let clock = self.bond_clock(params);
        let (bodies, bonds) = (&self.bodies, &mut self.bonds);
        if dom.is_periodic() {
            cycle::bond_all(&dom, hooks, bodies, &pairs, &coord, bonds, &clock)
        } else {
            cycle::bond_all(&Open, hooks, bodies, &pairs, &coord, bonds, &clock)
        }
    }

    fn bond_clock(&self, p: &Params) -> cycle::Clock {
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
    /// Number of contact-list builds so far.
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
        for (k, m) in self.walls.motions.iter().enumerate() {
            if let WallMotion::Driven(d) = m {
                e.wall_kinetic += d.kinetic();
                e.wall_gravitational +=
                    d.potential(&params.gravity, &self.walls.walls[k].position());
                e.wall_applied_work += d.applied_work();
                e.wall_work -= d.contact_work();
            }
        }
        e
    }

    /// The critical step of the listed contacts and what sets it (`None` before the
    /// first step or with no contacts listed). Linear laws: the per-body bound
    /// `2(√(1+ζ²) − ζ)/ω_max`, `ω²_max = max_i Σ_c k_c(1/m̃_i + 1/√(m̃_i m̃_j))` over the
    /// listed contacts (touching or within the skin), `ζ` the largest damping ratio
    /// among them, and for each force-driven wall of mass `M` the step `2/√(Σ_c k_c/M)`
    /// of its listed contacts; Burgers: the same bound with the step stiffness `1/C` of
    /// each contact and no dashpot term ([`crate::contact::burgers_law`]); other laws:
    /// the smallest per-contact step (Rayleigh for Hertz).
    pub fn critical_timestep(&self, params: &Params) -> Option<(f64, String)> {
        if let ContactModel::Burgers(b) = &params.model {
            return burgers_law::critical_timestep(
                b,
                params.dt,
                &self.bodies,
                self.mass_scale,
                &self.contacts,
                &self.wall_contacts,
                &self.bonds,
            );
        }
        let law = params.model.law();
        let name = law.name();
        let b = &self.bodies;
        let s = self.mass_scale;
        if law.constant_stiffness() {
            let n = b.len();
            let mut bound = vec![0.0f64; n];
            let mut zeta = vec![0.0f64; n];
            let mut count = vec![0u32; n];
            let movable = |i: usize| !(b.flags[i].fixed || b.flags[i].ghost);
            for (c, &[i, j]) in self.contacts.coeffs().zip(&self.contacts.pairs) {
                let (i, j) = (i as usize, j as usize);
                let (mi, mj) = (s * b.mass[i], s * b.mass[j]);
                let m_eff = match (movable(i), movable(j)) {
                    (true, false) => mi,
                    (false, true) => mj,
                    _ => mi * mj / (mi + mj),
                };
                let z = c.gn / (2.0 * (c.kn * m_eff).sqrt());
                let cross = c.kn / (mi * mj).sqrt();
                for (a, ma, other) in [(i, mi, movable(j)), (j, mj, movable(i))] {
                    bound[a] += c.kn / ma + if other { cross } else { 0.0 };
                    zeta[a] = zeta[a].max(z);
                    count[a] += 1;
                }
            }
            for (c, &[i, _]) in self.wall_contacts.coeffs().zip(&self.wall_contacts.pairs) {
                let i = i as usize;
                let mi = s * b.mass[i];
                bound[i] += c.kn / mi;
                zeta[i] = zeta[i].max(c.gn / (2.0 * (c.kn * mi).sqrt()));
                count[i] += 1;
            }
            // A mesh candidate stiffens its sphere once per touching feature (once at
            // least: it may touch by the next evaluation).
            for (i, c, features) in self.mesh_contacts.limits() {
                let mi = s * b.mass[i];
                bound[i] += c.kn / mi * features.max(1) as f64;
                zeta[i] = zeta[i].max(c.gn / (2.0 * (c.kn * mi).sqrt()));
                count[i] += features.max(1) as u32;
            }
            self.bonds
                .add_bounds(b, s, &mut bound, &mut zeta, &mut count);
            clump_motion::gather_bounds(&self.clumps, &mut bound, &mut zeta, &mut count);
            let mut best: Option<(f64, usize)> = None;
            for i in (0..n).filter(|&i| movable(i) && bound[i] > 0.0) {
                let z = zeta[i];
                let dt = 2.0 / bound[i].sqrt() * ((1.0 + z * z).sqrt() - z);
                if best.is_none_or(|(d, _)| dt < d) {
                    best = Some((dt, i));
                }
            }
            let bodies = best.map(|(dt, i)| {
                (
                    dt,
                    format!(
                        "the {name} {} of body {} ({} listed)",
                        if self.bonds.is_empty() {
                            "contacts"
                        } else {
                            "contacts and bonds"
                        },
                        b.id[i],
                        count[i]
                    ),
                )
            });
            return match self.driven_wall_critical_timestep() {
                Some(w) if bodies.as_ref().is_none_or(|b| w.0 < b.0) => Some(w),
                _ => bodies,
            };
        }
        let mut best: Option<(f64, String)> = None;
        if !self.bonds.is_empty() {
            let n = b.len();
            let (mut bound, mut zeta, mut count) = (vec![0.0; n], vec![0.0; n], vec![0u32; n]);
            self.bonds
                .add_bounds(b, s, &mut bound, &mut zeta, &mut count);
            for i in (0..n).filter(|&i| bound[i] > 0.0) {
                let z = zeta[i];
                let dt = 2.0 / bound[i].sqrt() * ((1.0 + z * z).sqrt() - z);
                if best.as_ref().is_none_or(|b| dt < b.0) {
                    best = Some((dt, format!("the bonds of body {} ({})", b.id[i], count[i])));
                }
            }
        }
        for (list, wall) in [(&self.contacts, false), (&self.wall_contacts, true)] {
            let Some((k, c)) = list
                .coeffs()
                .enumerate()
                .min_by(|a, b| a.1.critical_dt.total_cmp(&b.1.critical_dt))
            else {
                continue;
            };
            if best.as_ref().is_none_or(|b| c.critical_dt < b.0) {
                let [i, j] = list.pairs[k];
                let what = if wall {
                    format!("{name} contact of body {} with wall {j}", b.id[i as usize])
                } else {
                    format!(
                        "{name} contact of bodies {} and {}",
                        b.id[i as usize], b.id[j as usize]
                    )
                };
                best = Some((c.critical_dt, what));
            }
        }
        for (k, p) in self.mesh_contacts.iter().enumerate() {
            let c = p.coefficients();
            if best.as_ref().is_none_or(|b| c.critical_dt < b.0) {
                let what = format!(
                    "{name} contact of body {} with mesh wall {} (candidate {k})",
                    b.id[p.body()],
                    p.wall()
                );
                best = Some((c.critical_dt, what));
            }
        }
        best
    }

    /// The smallest critical step of the force-driven walls' free motion under linear
    /// contacts: `2/√(Σ_c k_c/M)` over the wall's listed contacts (its bodies held still:
    /// the wall on its springs), `None` without driven walls or contacts.
    fn driven_wall_critical_timestep(&self) -> Option<(f64, String)> {
        if !self.walls.any_driven() {
            return None;
        }
        let mut stiffness = vec![0.0f64; self.walls.len()];
        for (c, &[_, k]) in self.wall_contacts.coeffs().zip(&self.wall_contacts.pairs) {
            stiffness[k as usize] += c.kn;
        }
        for p in self.mesh_contacts.iter() {
            stiffness[p.wall()] += p.coefficients().kn * p.entries().len().max(1) as f64;
        }
        let mut best: Option<(f64, String)> = None;
        for (k, m) in self.walls.motions.iter().enumerate() {
            if let WallMotion::Driven(d) = m
                && stiffness[k] > 0.0
            {
                let dt = 2.0 / (stiffness[k] / d.mass()).sqrt();
                if best.as_ref().is_none_or(|b| dt < b.0) {
                    best = Some((
                        dt,
                        format!("the contacts of driven wall {k} (mass {} kg)", d.mass()),
                    ));
                }
            }
        }
        best
    }

    /// An estimate of the critical step before any contact exists: every body against
    /// a copy of itself and against every wall, s (`∞` without bodies).
    pub fn estimate_critical_timestep(&self, params: &Params) -> f64 {
        let law = params.model.law();
        let mut dt = f64::INFINITY;
        for i in 0..self.bodies.len() {
            dt = dt.min(
                law.coefficients(&self.pair_properties(i, Some(i)))
                    .critical_dt,
            );
            for w in &self.walls.walls {
                let mut p = self.pair_properties(i, None);
                p.pair = *self.materials.pair(self.bodies.material(i), w.material());
                dt = dt.min(law.coefficients(&p).critical_dt);
            }
        }
        dt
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
        self.bodies.reindex();
        self.bodies.fill_owners();
        self.clumps.reindex();
        for list in [&mut self.contacts, &mut self.wall_contacts] {
            list.out = vec![Default::default(); list.pairs.len()];
        }
        self.mesh_contacts.index(self.bodies.len());
        self.build_csr();
    }

    fn pair_properties(&self, i: usize, j: Option<usize>) -> PairProperties {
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

    fn needs_rebuild(&self, p: &Params) -> bool {
        if self.verlet.stale || self.verlet.skin != p.skin {
            return true;
        }
        let half = 0.5 * p.skin;
        if self.walls.walls.iter().any(|w| w.travel() > half) {
            return true;
        }
        let lim = half * half;
        let (pos, refp) = (&self.bodies.position, &self.verlet.reference);
        if self.periodic.is_periodic() {
            return periodic::moved_beyond(&self.periodic, pos, refp, lim);
        }
        pos.par_iter()
            .with_min_len(4096)
            .zip(refp.par_iter())
            .any(|(x, r)| (x - r).norm_squared() > lim)
    }

    fn rebuild(&mut self, law: &dyn ContactLaw, p: &Params) -> Result<()> {
        let t0 = Instant::now();
        if self.periodic.is_periodic() {
            let reach = p.skin
                + p.bonds
                    .as_ref()
                    .and_then(|h| h.rule().max_gap())
                    .unwrap_or(0.0)
                    .max(0.0);
            periodic::check_scene(&self.periodic, &self.bodies.radius, reach, &p.gravity)?;
            // Lever arms `x_k − x_c` are taken as minimum images: every pebble must lie
            // within half a period of its centre of mass.
            let arm = self
                .clumps
                .offset
                .iter()
                .map(|o| o.norm())
                .fold(0.0, f64::max);
            self.periodic.check_cutoff(arm)?;
            periodic::wrap_all(&self.periodic, &mut self.bodies.position);
        }
        if p.sort_every > 0 && self.verlet.builds.is_multiple_of(p.sort_every as u64) {
            self.spatial_sort(p.skin);
        }
        let b = &self.bodies;
        // Bond formation sees every pair within its gap: the list reaches `g_s` further.
        let bond_reach = p.bonds.as_ref().and_then(|h| h.rule().max_gap());
        let reach = p.skin + bond_reach.unwrap_or(0.0).max(0.0);
        let mut pairs = if self.periodic.is_periodic() {
            search::periodic_body_pairs(&self.periodic, &b.position, &b.radius, &b.flags, reach)
        } else {
            search::body_pairs(&b.position, &b.radius, &b.flags, reach)
        };
        if !self.clumps.is_empty() {
            pairs = drop_internal(pairs, &b.owner);
        }
        let wall_pairs =
            search::wall_pairs(&b.position, &b.radius, &b.flags, &self.walls.walls, p.skin);
        let recompute = self.verlet.recompute;
        let burgers = law.burgers().is_some();
        let mut old = std::mem::take(&mut self.contacts);
        let carried = burgers.then(|| (old.pairs.clone(), std::mem::take(&mut old.burgers)));
        let (mut list, d, _) = merge(old, pairs, recompute, |[i, j]| {
            law.coefficients(&self.pair_properties(i as usize, Some(j as usize)))
        });
        if let Some((p, h)) = carried {
            list.burgers = burgers_law::carry_history(&p, &h, &list.pairs);
        }
        self.contacts = list;
        self.retired_dissipated += d;
        let mut old = std::mem::take(&mut self.wall_contacts);
        let carried = burgers.then(|| (old.pairs.clone(), std::mem::take(&mut old.burgers)));
        let (mut list, d, w) = merge(old, wall_pairs, recompute, |[i, k]| {
            let mut prop = self.pair_properties(i as usize, None);
            let mw = self.walls.walls[k as usize].material();
            prop.pair = *self.materials.pair(self.bodies.material(i as usize), mw);
            law.coefficients(&prop)
        });
        if let Some((p, h)) = carried {
            list.burgers = burgers_law::carry_history(&p, &h, &list.pairs);
        }
        self.wall_contacts = list;
        self.retired_dissipated += d;
        self.retired_wall_work += w;
        self.rebuild_mesh_contacts(law, p, recompute);
        self.build_csr();
        self.verlet.reference.clone_from(&self.bodies.position);
        self.verlet.skin = p.skin;
        self.verlet.builds += 1;
        self.verlet.stale = false;
        self.verlet.recompute = false;
        for w in &mut self.walls.walls {
            w.mark_built();
        }
        self.timings.search += t0.elapsed();
        if let Some((critical, limit)) = self.critical_timestep(p)
            && p.dt > critical
        {
            match p.policy {
                TimeStepPolicy::Refuse => {
                    return Err(DemError::TimeStepAboveCritical {
                        dt: p.dt,
                        critical,
                        limit,
                    });
                }
                TimeStepPolicy::Warn => {
                    if !self
                        .warnings
                        .iter()
                        .any(|w| matches!(w, Warning::TimeStepAboveCritical { .. }))
                    {
                        self.warnings.push(Warning::TimeStepAboveCritical {
                            dt: p.dt,
                            critical,
                            limit,
                            step: self.steps,
                        });
                    }
                }
            }
        }
        Ok(())
    }

    /// Permutes the bodies into the raster order of a grid of cell `2R_min + skin`
    /// (ties by global id) and remaps both contact lists, keeping every history: a pair
    /// whose order flips has its vectors expressed for the other body. In a periodic
    /// domain the positions were wrapped just before (in `rebuild`), so the cells cover
    /// the box, and a flipped pair's minimum image is the exact negative of the old one.
    fn spatial_sort(&mut self, skin: f64) {
        let b = &mut self.bodies;
        let n = b.len();
        if n < 2 {
            return;
        }
        let r_min = b.radius.iter().copied().fold(f64::INFINITY, f64::min);
        let cell = 2.0 * r_min + skin;
        let lo = b
            .position
            .iter()
            .fold(Vector3::repeat(f64::INFINITY), |a, p| a.inf(p));
        let key = |p: &Vector3<f64>| -> [u64; 3] {
            let c = (p - lo) / cell;
            [c.z as u64, c.y as u64, c.x as u64]
        };
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&i| (key(&b.position[i]), b.id[i]));
        let mut new_of = vec![0u32; n];
        for (new, &old) in order.iter().enumerate() {
            new_of[old] = new as u32;
        }
        fn permute<T: Copy>(v: &mut Vec<T>, order: &[usize]) {
            let out: Vec<T> = order.iter().map(|&i| v[i]).collect();
            *v = out;
        }
        permute(&mut b.id, &order);
        permute(&mut b.position, &order);
        permute(&mut b.velocity, &order);
        permute(&mut b.angular_velocity, &order);
        permute(&mut b.force, &order);
        permute(&mut b.torque, &order);
        permute(&mut b.radius, &order);
        permute(&mut b.mass, &order);
        permute(&mut b.inertia, &order);
        permute(&mut b.material, &order);
        permute(&mut b.flags, &order);
        permute(&mut b.damping_dissipated, &order);
        permute(&mut b.owner, &order);
        permute(&mut b.slot, &order);
        b.reindex();
        self.clumps.remap(&new_of);
        if self.verlet.reference.len() == n {
            permute(&mut self.verlet.reference, &order);
        }
        let hist = std::mem::take(&mut self.contacts.burgers);
        let (pairs, coeff, state) = std::mem::take(&mut self.contacts).into_parts();
        let hist = burgers_law::remap_history(&pairs, hist, &new_of, false);
        let mut entries: Vec<([u32; 2], crate::contact::Coefficients, ContactState)> = pairs
            .iter()
            .zip(coeff)
            .zip(state)
            .map(|((&[i, j], co), mut st)| {
                let (ni, nj) = (new_of[i as usize], new_of[j as usize]);
                if ni < nj {
                    ([ni, nj], co, st)
                } else {
                    st.shear = -st.shear;
                    st.force = -st.force;
                    st.rolling = -st.rolling;
                    ([nj, ni], co, st)
                }
            })
            .collect();
        entries.sort_by_key(|e| e.0);
        self.contacts = ContactList::from_parts(
            entries.iter().map(|e| e.0).collect(),
            entries.iter().map(|e| e.1).collect(),
            entries.into_iter().map(|e| e.2).collect(),
        );
        self.contacts.burgers = hist;
        let wall_hist = std::mem::take(&mut self.wall_contacts.burgers);
        let (pairs, coeff, state) = std::mem::take(&mut self.wall_contacts).into_parts();
        let wall_hist = burgers_law::remap_history(&pairs, wall_hist, &new_of, true);
        let mut entries: Vec<([u32; 2], crate::contact::Coefficients, ContactState)> = pairs
            .iter()
            .zip(coeff)
            .zip(state)
            .map(|((&[i, k], co), st)| ([new_of[i as usize], k], co, st))
            .collect();
        entries.sort_by_key(|e| e.0);
        self.wall_contacts = ContactList::from_parts(
            entries.iter().map(|e| e.0).collect(),
            entries.iter().map(|e| e.1).collect(),
            entries.into_iter().map(|e| e.2).collect(),
        );
        self.wall_contacts.burgers = wall_hist;
        self.mesh_contacts.remap(&new_of);
    }

    /// The mesh candidates of this build ([`search::mesh_pairs`]) merged into the old
    /// set (no work without mesh walls).
    fn rebuild_mesh_contacts(&mut self, law: &dyn ContactLaw, p: &Params, recompute: bool) {
        if self.mesh_contacts.is_empty() && !self.walls.any_mesh() {
            return;
        }
        let b = &self.bodies;
        let pairs = search::mesh_pairs(&b.position, &b.radius, &b.flags, &self.walls.walls, p.skin);
        let old = std::mem::take(&mut self.mesh_contacts);
        let (mut set, d, w) = MeshContactSet::merge(old, pairs, recompute, |[i, k]| {
            let mut prop = self.pair_properties(i as usize, None);
            let mw = self.walls.walls[k as usize].material();
            prop.pair = *self.materials.pair(self.bodies.material(i as usize), mw);
            law.coefficients(&prop)
        });
        set.index(self.bodies.len());
        self.mesh_contacts = set;
        self.retired_dissipated += d;
        self.retired_wall_work += w;
    }

    fn build_csr(&mut self) {
        let n = self.bodies.len();
        let mut start = vec![0u32; n + 1];
        for &[i, j] in &self.contacts.pairs {
            start[i as usize + 1] += 1;
            start[j as usize + 1] += 1;
        }
        for k in 0..n {
            start[k + 1] += start[k];
        }
        let mut fill = start.clone();
        let mut entries = vec![0u32; 2 * self.contacts.len()];
        for (k, &[i, j]) in self.contacts.pairs.iter().enumerate() {
            entries[fill[i as usize] as usize] = 2 * k as u32;
            fill[i as usize] += 1;
            entries[fill[j as usize] as usize] = 2 * k as u32 + 1;
            fill[j as usize] += 1;
        }
        let mut wall_start = vec![0u32; n + 1];
        for &[i, _] in &self.wall_contacts.pairs {
            wall_start[i as usize + 1] += 1;
        }
        for k in 0..n {
            wall_start[k + 1] += wall_start[k];
        }
        self.csr = Csr {
            start,
            entries,
            wall_start,
        };
    }
}

/// Merges a fresh sorted pair list into the old one: kept pairs keep history and
/// constants, new pairs get constants from `make`, dropped pairs retire their
/// dissipated energy and wall work (returned).
fn merge(
    old: ContactList,
    pairs: Vec<[u32; 2]>,
    recompute: bool,
    make: impl Fn([u32; 2]) -> crate::contact::Coefficients,
) -> (ContactList, f64, f64) {
    let mut coeff = Vec::with_capacity(pairs.len());
    let mut state = Vec::with_capacity(pairs.len());
    let (mut dissipated, mut work) = (0.0, 0.0);
    let mut kept = Vec::with_capacity(pairs.len());
    let mut k = 0;
    // A dropped pair that was touching at the last evaluation stays listed until the
    // force loop has seen it apart and closed its energy books (matters for skin 0).
    let mut retire = |k: usize,
                      kept: &mut Vec<[u32; 2]>,
                      coeff: &mut Vec<crate::contact::Coefficients>,
                      state: &mut Vec<ContactState>| {
        if old.state[k].overlap > 0.0 {
            kept.push(old.pairs[k]);
            coeff.push(*old.coefficients(k));
            state.push(old.state[k]);
        } else {
            dissipated += old.state[k].dissipated;
            work += old.state[k].wall_work;
        }
    };
    for &p in &pairs {
        while k < old.pairs.len() && old.pairs[k] < p {
            retire(k, &mut kept, &mut coeff, &mut state);
            k += 1;
        }
        kept.push(p);
        if k < old.pairs.len() && old.pairs[k] == p {
            coeff.push(if recompute {
                make(p)
            } else {
                *old.coefficients(k)
            });
            state.push(old.state[k]);
            k += 1;
        } else {
            coeff.push(make(p));
            state.push(ContactState::default());
        }
    }
    for k in k..old.pairs.len() {
        retire(k, &mut kept, &mut coeff, &mut state);
    }
    (
        ContactList::from_parts(kept, coeff, state),
        dissipated,
        work,
    )
}

/// Advances `world` by one step of `params.dt` (velocity Verlet; see
/// [`crate::integrate`]). Stops with an error naming the body and step when a force,
/// torque or position becomes non-finite, and (by default) when the step exceeds the
/// critical step of a contact.
pub fn step(params: &Params, world: &mut World) -> Result<()> {
    match &params.model {
        ContactModel::Linear(l) => step_with(l, params, world),
        ContactModel::HertzMindlin(h) => step_with(h, params, world),
        ContactModel::Burgers(b) => step_with(b, params, world),
    }
}

fn step_with<L: ContactLaw>(law: &L, p: &Params, w: &mut World) -> Result<()> {
    if !w.primed {
        w.rebuild(law, p)?;
        contact_stage(law, p, w, false)?;
        bond_cycle(p, w, false)?;
        sum_forces(p, w, false)?;
        drive_walls(p, w, false)?;
        w.primed = true;
    }
    let t0 = Instant::now();
    kick_drift(p, w)?;
    if w.periodic.is_periodic() {
        periodic::wrap_all(&w.periodic, &mut w.bodies.position);
    }
    w.walls.advance(p.dt);
    w.steps += 1;
    w.time = w.steps as f64 * p.dt;
    let t1 = Instant::now();
    w.timings.integration += t1 - t0;
    if w.needs_rebuild(p) {
        w.rebuild(law, p)?;
    }
    contact_stage(law, p, w, true)?;
    bond_cycle(p, w, true)?;
    sum_forces(p, w, true)?;
    drive_walls(p, w, true)
}

/// The sphere–mesh contacts of the step ([`crate::wall::mesh_contacts`]); nothing
/// without mesh candidates.
fn mesh_forces<L: ContactLaw>(law: &L, p: &Params, w: &mut World) {
    if w.mesh_contacts.is_empty() {
        return;
    }
    let t0 = Instant::now();
    let b = &w.bodies;
    w.mesh_contacts.forces(
        law,
        &w.walls.walls,
        &b.position,
        &b.velocity,
        &b.angular_velocity,
        &b.radius,
        p.dt,
    );
    w.timings.contacts += t0.elapsed();
}

/// The force-driven walls' reactions (every contact of each wall, summed in list
/// order) and their second half kick ([`crate::wall::motion`]); nothing without
/// driven walls.
fn drive_walls(p: &Params, w: &mut World, kick: bool) -> Result<()> {
    if !w.walls.any_driven() {
        return Ok(());
    }
    let mut reaction = vec![Vector3::zeros(); w.walls.len()];
    let list = &w.wall_contacts;
    for (&[_, k], o) in list.pairs.iter().zip(&list.out) {
        reaction[k as usize] -= o.force;
    }
    w.mesh_contacts.reactions_into(&mut reaction);
    match w.walls.drive(&reaction, &p.gravity, p.dt, kick) {
        Some(wall) => Err(DemError::WallNonFinite {
            wall,
            step: w.steps,
        }),
        None => Ok(()),
    }
}

/// The contact forces of the step: the Burgers law has its own loops (chosen once per
/// step; monomorphised away for the other laws), every other law the shared kernel.
/// `advance` is false for the prime evaluation.
#[inline(always)]
fn contact_stage<L: ContactLaw>(law: &L, p: &Params, w: &mut World, advance: bool) -> Result<()> {
    match law.burgers() {
        Some(b) => burgers_forces(b, p, w, advance),
        None => {
            forces(law, p, w);
            mesh_forces(law, p, w);
            Ok(())
        }
    }
}

/// Burgers contact forces ([`crate::contact::burgers_law`]), timed with the contacts.
fn burgers_forces(law: &BurgersLaw, p: &Params, w: &mut World, advance: bool) -> Result<()> {
    if w.walls.any_mesh() {
        // The per-feature mesh histories hold no Burgers state yet: refuse rather than
        // run the mesh contacts with the instantaneous spring alone.
        return Err(DemError::InvalidParameter {
            field: "params.model",
            value: f64::NAN,
            reason: "the Burgers law does not support triangle-mesh walls; use plane or \
                     cylinder walls, or the linear or Hertz-Mindlin law",
        });
    }
    let t0 = Instant::now();
    let cycle = burgers_law::Cycle {
        dt: p.dt,
        time: w.time,
        advance,
        hook: p.burgers_model(),
    };
    if w.periodic.is_periodic() {
        let dom = w.periodic;
        burgers_law::pair_forces(law, &cycle, &w.bodies, &mut w.contacts, &dom)?;
    } else {
        burgers_law::pair_forces(law, &cycle, &w.bodies, &mut w.contacts, &Open)?;
    }
    burgers_law::wall_forces(law, &cycle, &w.bodies, &w.walls.walls, &mut w.wall_contacts)?;
    w.timings.contacts += t0.elapsed();
    Ok(())
}

/// Touching contacts (body and wall) per body, storage order, in parallel over the
/// per-body contact index: the coordination numbers the bond hook receives.
fn coordination(w: &World) -> Vec<u32> {
    let (csr, cs, ws) = (&w.csr, &w.contacts.state, &w.wall_contacts.state);
    let ms = &w.mesh_contacts;
    (0..w.bodies.len())
        .into_par_iter()
        .with_min_len(4096)
        .map(|i| {
            let (a, e) = (csr.start[i] as usize, csr.start[i + 1] as usize);
            let body = csr.entries[a..e]
                .iter()
                .filter(|&&k| cs[(k >> 1) as usize].overlap > 0.0)
                .count();
            let (a, e) = (csr.wall_start[i] as usize, csr.wall_start[i + 1] as usize);
            let wall = ws[a..e].iter().filter(|s| s.overlap > 0.0).count();
            let mesh = if ms.is_empty() { 0 } else { ms.count_of(i) };
            (body + wall + mesh) as u32
        })
        .collect()
}

/// The bond work of the cycle ([`crate::bond::cycle`]), timed with the contacts.
fn bond_cycle(p: &Params, w: &mut World, advance: bool) -> Result<()> {
    if w.bonds.is_empty() && p.bonds.is_none() {
        return Ok(());
    }
    let t0 = Instant::now();
    let clock = w.bond_clock(p);
    let wants_coordination = p
        .bonds
        .as_ref()
        .is_some_and(|h| h.fixed_properties().is_none());
    let coord = if wants_coordination {
        coordination(w)
    } else {
        Vec::new()
    };
    let (hooks, bodies, contacts, bonds) = (p.bonds.as_ref(), &w.bodies, &w.contacts, &mut w.bonds);
    let r = if w.periodic.is_periodic() {
        let dom = w.periodic;
        cycle::run(
            &dom, hooks, bodies, contacts, bonds, &coord, &clock, advance,
        )
    } else {
        cycle::run(
            &Open, hooks, bodies, contacts, bonds, &coord, &clock, advance,
        )
    };
    w.timings.contacts += t0.elapsed();
    r
}

fn kick_drift(p: &Params, w: &mut World) -> Result<()> {
    if w.clumps.is_empty() {
        return kick_drift_bodies::<false>(p, w);
    }
    kick_drift_bodies::<true>(p, w)?;
    let (dt, s, step) = (p.dt, w.mass_scale, w.steps + 1);
    clump_motion::kick_drift(&mut w.clumps, &mut w.bodies, &w.periodic, dt, s, step)
}

/// Kick and drift of the free bodies (`CLUMPS`: skip pebbles, which their clumps move).
fn kick_drift_bodies<const CLUMPS: bool>(p: &Params, w: &mut World) -> Result<()> {
    let half = 0.5 * p.dt;
    let dt = p.dt;
    let s = w.mass_scale;
    let b = &mut w.bodies;
    let (force, torque, mass, inertia, flags, owner) =
        (&b.force, &b.torque, &b.mass, &b.inertia, &b.flags, &b.owner);
    let ok = b
        .position
        .par_iter_mut()
        .with_min_len(4096)
        .zip(b.velocity.par_iter_mut())
        .zip(b.angular_velocity.par_iter_mut())
        .enumerate()
        .map(|(i, ((x, v), om))| {
            if flags[i].fixed || flags[i].ghost || (CLUMPS && owner[i] != FREE) {
                return true;
            }
            *v += force[i] * (half / (s * mass[i]));
            *om += torque[i] * (half / (s * inertia[i]));
            *x += *v * dt;
            x.iter().all(|c| c.is_finite())
        })
        .reduce(|| true, |a, b| a && b);
    if !ok {
        let i = (0..b.len())
            .find(|&i| !b.position[i].iter().all(|c| c.is_finite()))
            .unwrap_or(0);
        return Err(DemError::NonFinite {
            quantity: "position",
            body: b.id[i],
            step: w.steps + 1,
        });
    }
    Ok(())
}

/// The contact forces, compiled once for open domains and once for periodic ones (the
/// choice is made here, once per step, not per contact).
fn forces<L: ContactLaw>(law: &L, p: &Params, w: &mut World) {
    if w.periodic.is_periodic() {
        let dom = w.periodic;
        contact_forces(law, &dom, p, w);
    } else {
        contact_forces(law, &Open, p, w);
    }
}

fn contact_forces<L: ContactLaw, B: Branch>(law: &L, branch: &B, p: &Params, w: &mut World) {
    let t0 = Instant::now();
    let dt = p.dt;
    let b = &w.bodies;
    let (pos, vel, omega, rad) = (&b.position, &b.velocity, &b.angular_velocity, &b.radius);
    let ContactList {
        pairs,
        ids,
        table,
        state,
        out,
        ..
    } = &mut w.contacts;
    let (pairs, ids, table) = (&*pairs, &*ids, &*table);
    state
        .par_chunks_mut(CHUNK)
        .zip(out.par_chunks_mut(CHUNK))
        .enumerate()
        .for_each(|(ci, (chunk, outs))| {
            let base = ci * CHUNK;
            for (o, (s, f)) in chunk.iter_mut().zip(outs.iter_mut()).enumerate() {
                let k = base + o;
                let [i, j] = pairs[k];
                let (i, j) = (i as usize, j as usize);
                let d = branch.branch(pos[j] - pos[i]);
                let sum = rad[i] + rad[j];
                let d2 = d.norm_squared();
                if d2 >= sum * sum {
                    if s.overlap > 0.0 {
                        let n = d / d2.sqrt();
                        let v_c = (vel[j] - omega[j].cross(&n) * rad[j])
                            - (vel[i] + omega[i].cross(&n) * rad[i]);
                        release(s, f, &v_c, &(omega[i] - omega[j]), dt);
                    }
                    continue;
                }
                let dist = d2.sqrt();
                let n = if dist > 0.0 { d / dist } else { Vector3::z() };
                let overlap = sum - dist;
                let a_i = rad[i] - 0.5 * overlap;
                let a_j = rad[j] - 0.5 * overlap;
                let v_c = (vel[j] - omega[j].cross(&n) * a_j) - (vel[i] + omega[i].cross(&n) * a_i);
                let kin = Kinematics {
                    n,
                    overlap,
                    a_i,
                    a_j,
                    v_c,
                    w_rel: omega[i] - omega[j],
                };
                respond(law, &table[ids[k] as usize], s, f, &kin, dt);
            }
        });
    let walls = &w.walls.walls;
    let ContactList {
        pairs,
        ids,
        table,
        state,
        out,
        ..
    } = &mut w.wall_contacts;
    let (pairs, ids, table) = (&*pairs, &*ids, &*table);
    state
        .par_chunks_mut(CHUNK)
        .zip(out.par_chunks_mut(CHUNK))
        .enumerate()
        .for_each(|(ci, (chunk, outs))| {
            let base = ci * CHUNK;
            for (o, (s, f)) in chunk.iter_mut().zip(outs.iter_mut()).enumerate() {
                let k = base + o;
                let [i, wk] = pairs[k];
                let i = i as usize;
                let probe = walls[wk as usize].probe(&pos[i]);
                let overlap = rad[i] - probe.distance;
                let n = probe.normal;
                if overlap <= 0.0 {
                    if s.overlap > 0.0 {
                        let v_c = probe.velocity - (vel[i] + omega[i].cross(&n) * rad[i]);
                        s.wall_work += 0.5 * dt * s.force.dot(&probe.velocity);
                        release(s, f, &v_c, &omega[i], dt);
                    }
                    continue;
                }
                let a_i = rad[i] - overlap;
                let v_c = probe.velocity - (vel[i] + omega[i].cross(&n) * a_i);
                let kin = Kinematics {
                    n,
                    overlap,
                    a_i,
                    a_j: 0.0,
                    v_c,
                    w_rel: omega[i],
                };
                let f_prev = s.force;
                respond(law, &table[ids[k] as usize], s, f, &kin, dt);
                s.wall_work += 0.5 * dt * (f_prev + s.force).dot(&probe.velocity);
            }
        });
    w.timings.contacts += t0.elapsed();
}

/// Per-body force summation, damping and the second half kick; monomorphised on
/// whether mesh contacts exist, so that scenes without them pay nothing.
fn sum_forces(p: &Params, w: &mut World, kick: bool) -> Result<()> {
    let clumps = !w.clumps.is_empty();
    match (w.mesh_contacts.is_empty(), clumps) {
        (true, false) => sum_forces_bodies::<false, false>(p, w, kick)?,
        (false, false) => sum_forces_bodies::<true, false>(p, w, kick)?,
        (true, true) => sum_forces_bodies::<false, true>(p, w, kick)?,
        (false, true) => sum_forces_bodies::<true, true>(p, w, kick)?,
    }
    if !clumps {
        return Ok(());
    }
    let t0 = Instant::now();
    let (g, d, dt, s, step) = (p.gravity, p.damping, p.dt, w.mass_scale, w.steps);
    let dom = w.periodic;
    let r =
        clump_motion::sum_and_kick(&mut w.clumps, &mut w.bodies, &dom, &g, d, dt, s, kick, step);
    w.timings.integration += t0.elapsed();
    r
}

/// Force summation, damping and kick of the bodies (`MESH`: add the sphere–mesh
/// contacts; `CLUMPS`: pebbles get their contact and bond forces only, no gravity,
/// damping or kick; their clumps take them).
fn sum_forces_bodies<const MESH: bool, const CLUMPS: bool>(
    p: &Params,
    w: &mut World,
    kick: bool,
) -> Result<()> {
    let t0 = Instant::now();
    let half = 0.5 * p.dt;
    let dt = p.dt;
    let g = p.gravity;
    let damp = p.damping;
    let s = w.mass_scale;
    let csr = &w.csr;
    let (cs, ws) = (&w.contacts.out, &w.wall_contacts.out);
    let bonds = &w.bonds;
    let mesh = &w.mesh_contacts;
    let b = &mut w.bodies;
    let (mass, inertia, flags, owner) = (&b.mass, &b.inertia, &b.flags, &b.owner);
    let ok = b
        .force
        .par_iter_mut()
        .with_min_len(2048)
        .zip(b.torque.par_iter_mut())
        .zip(b.velocity.par_iter_mut())
        .zip(b.angular_velocity.par_iter_mut())
        .zip(b.damping_dissipated.par_iter_mut())
        .enumerate()
        .map(|(i, ((((f_out, t_out), v), om), diss))| {
            let pebble = CLUMPS && owner[i] != FREE;
            let mut f = if pebble {
                Vector3::zeros()
            } else {
                g * mass[i]
            };
            let mut t = Vector3::zeros();
            let (a, e) = (csr.start[i] as usize, csr.start[i + 1] as usize);
            for &entry in &csr.entries[a..e] {
                let c = &cs[(entry >> 1) as usize];
                if entry & 1 == 0 {
                    f += c.force;
                    t += c.torque_i;
                } else {
                    f -= c.force;
                    t += c.torque_j;
                }
            }
            let (a, e) = (csr.wall_start[i] as usize, csr.wall_start[i + 1] as usize);
            for c in &ws[a..e] {
                f += c.force;
                t += c.torque_i;
            }
            if MESH {
                mesh.add_to(i, &mut f, &mut t);
            }
            bonds.add_to(i, &mut f, &mut t);
            let movable = !(flags[i].fixed || flags[i].ghost || pebble);
            if movable && (damp.local > 0.0 || damp.global > 0.0) {
                let mut fd = Vector3::zeros();
                let mut td = Vector3::zeros();
                if damp.local > 0.0 {
                    for k in 0..3 {
                        fd[k] = -damp.local * f[k].abs() * sign(v[k]);
                        td[k] = -damp.local * t[k].abs() * sign(om[k]);
                    }
                }
                if damp.global > 0.0 {
                    fd -= *v * (damp.global * s * mass[i]);
                    td -= *om * (damp.global * s * inertia[i]);
                }
                *diss -= (fd.dot(v) + td.dot(om)) * dt;
                f += fd;
                t += td;
            }
            *f_out = f;
            *t_out = t;
            let finite = f.iter().chain(t.iter()).all(|c| c.is_finite());
            if kick && movable {
                *v += f * (half / (s * mass[i]));
                *om += t * (half / (s * inertia[i]));
            }
            finite
        })
        .reduce(|| true, |a, b| a && b);
    w.timings.integration += t0.elapsed();
    if !ok {
        let b = &w.bodies;
        let bad = |v: &Vector3<f64>| !v.iter().all(|c| c.is_finite());
        let (i, q) = (0..b.len())
            .find_map(|i| {
                if bad(&b.force[i]) {
                    Some((i, "force"))
                } else if bad(&b.torque[i]) {
                    Some((i, "torque"))
                } else {
                    None
                }
            })
            .unwrap_or((0, "force"));
        if let Some(c) = b.clump_of(i) {
            return Err(DemError::ClumpNonFinite {
                quantity: q,
                clump: w.clumps.id(c),
                step: w.steps,
            });
        }
        return Err(DemError::NonFinite {
            quantity: q,
            body: b.id[i],
            step: w.steps,
        });
    }
    Ok(())
}
