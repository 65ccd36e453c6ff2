//! Parameters of a run ([`Params`]) and what it reports besides state: warnings and stage timings.

use crate::bond::{BondFormationRule, BondHooks, BondModel};
use crate::contact::ContactModel;
use crate::contact::burgers::BurgersModel;
use crate::contact::burgers_law::BurgersHook;
use crate::error::{Result, finite_vec, non_negative, positive};
use crate::integrate::{Damping, TimeStepPolicy};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use std::time::Duration;

/// Parameters of a run: everything [`step`](crate::step) needs that is not state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Params {
    pub(crate) dt: f64,
    pub(crate) gravity: Vector3<f64>,
    pub(crate) model: ContactModel,
    pub(crate) skin: f64,
    pub(crate) damping: Damping,
    pub(crate) policy: TimeStepPolicy,
    #[serde(default)]
    pub(crate) sort_every: u32,
    #[serde(skip)]
    pub(crate) bonds: Option<BondHooks>,
    #[serde(skip)]
    pub(crate) burgers: Option<BurgersHook>,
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
    /// indices then change: address bodies by global id ([`BodySet::index_of`](crate::BodySet::index_of)).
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
    /// Neighbour search and contact-list rebuilds (the search, the list merge, the
    /// per-body contact index and the critical-step check that follows every build).
    pub search: Duration,
    /// Contact forces (body, wall and mesh contacts).
    pub contacts: Duration,
    /// The bond stage: coordination numbers, bond updates, formation and re-gluing
    /// ([`crate::bond`]'s cycle).
    pub bonds: Duration,
    /// Force summation per body, damping, Verlet kicks and drift.
    pub integration: Duration,
}
