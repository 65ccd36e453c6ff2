//! Bonds: the asphalt mortar as parallel ("pie-shaped") bonds that break and re-glue.
//!
//! A bond joins two bodies at a contact and acts in parallel with the contact law, as
//! PFC's linear parallel bond does (Potyondy & Cundall 2004, *Int. J. Rock Mech. Min.
//! Sci.* 41:1329–1364, "pb"; Itasca PFC 7 `linearpbond` contact model manual). The bond
//! is a disc of cement of radius `R̄` between the two bodies; it carries a force and a
//! moment, and it breaks when the stress at its rim exceeds its strength. After it
//! breaks only the contact law acts (compression only); a pair without an intact bond
//! whose gap falls to `g_s` or below may form a new bond, as a [`BondFormationRule`]
//! decides.
//!
//! This module holds the per-bond kernel ([`ParallelBond`]), the per-cycle property hook
//! ([`BondModel`], with [`ConstantBondModel`], and the record a model may keep at each
//! bond between cycles, [`BondMemo`]), the re-gluing rule
//! ([`BondFormationRule`], with [`GapRule`]) and the counters ([`BondCounters`]).
//!
//! **In the engine.** [`crate::Params::with_bonds`] turns bonds on with a model and a
//! rule ([`BondHooks`]; [`BondHooks::fixed`] for fixed properties without a hook call);
//! [`crate::World::bond_touching`] bonds a specimen at set-up; [`crate::World::bonds`]
//! gives the [`BondSet`] (keyed by global body ids, kept across neighbour-list
//! rebuilds, saved in checkpoints) with the per-step counters. Every cycle, after the
//! contact forces, each intact bond is updated from the bodies' motion, the hook giving
//! its properties; its force and torques join the contact forces in each body's
//! fixed-order sum, and listed pairs without an intact bond are offered to the rule. A
//! broken bond re-glues only after its gap has been outside the rule since it broke.
//! Bond stiffnesses enter the critical step; bond strain energy and bond dissipation
//! enter [`crate::Energy`].
//!
//! # Theory (Potyondy & Cundall 2004; Itasca `linearpbond`)
//!
//! **Frame and signs.** The contact frame is the one of [`crate::contact`]: unit normal
//! `n` from body `i` to body `j`. Relative motion is that of `j` with respect to `i`
//! at the contact point over one step: normal opening `Δδ_n` (m, positive when the
//! bodies move apart), tangential displacement `Δδ_s ⟂ n` (m), relative rotation
//! `Δθ = (ω_j − ω_i)Δt` (rad), split into twist `Δθ_t = (Δθ·n)` about `n` and bending
//! `Δθ_b = Δθ − (Δθ·n)n`. Forces and moments are those the bond exerts **on body `i`**
//! (body `j` receives the opposite). The normal force is **tension positive**, held in
//! the [`NormalForce`] type, whose only accessors say which sign they return. Itasca
//! stores `F̄_n` compression positive; the two conventions are the same physics.
//!
//! **Geometry (3D):** `Ā = πR̄²`, `Ī = πR̄⁴/4`, `J̄ = 2Ī = πR̄⁴/2` ([`BondGeometry`]).
//!
//! **Incremental update** (per step; `k̄_n`, `k̄_s` in Pa/m = N/m³):
//!
//! - `F̄_n ← F̄_n + k̄_n·Ā·Δδ_n` (tension positive; Itasca: `F̄_n ← F̄_n − k̄_nĀΔδ_n`
//!   compression positive);
//! - `F̄_s ← F̄_s + k̄_s·Ā·Δδ_s`;
//! - `M̄_t ← M̄_t + k̄_s·J̄·Δθ_t` (twist, about `n`);
//! - `M̄_b ← M̄_b + k̄_n·Ī·Δθ_b` (bending, `⟂ n`).
//!
//! Before the increment the vector state (`F̄_s`, `M̄_b`) is carried from the previous
//! frame into the current one by the smallest rotation taking the old normal onto the new
//! one (Rodrigues), then turned about `n` by the pair's mean spin `½(ω_i + ω_j)·n Δt`
//! (the rigid-body part of the frame motion, as PFC does), then projected on the new
//! tangent plane against round-off. The twist moment is a scalar about `n` and needs no
//! rotation.
//!
//! The update is incremental, as PFC's: when the hook changes `k̄_n`, `k̄_s` or `R̄`
//! between cycles (e.g. with temperature), the force already carried is kept and only
//! later increments see the new stiffness; the strength check uses the current `R̄`.
//!
//! **Kelvin–Voigt mortar.** A normal dashpot of viscosity per area `η̄_n` (Pa·s/m) adds
//! `F̄_d = η̄_n·Ā·Δδ_n/Δt` (tension positive) to the normal force the bond exerts and
//! whose stress it must carry; it is not accumulated (it is a rate term), so the mortar
//! stress is `σ = k̄_n δ_n + η̄_n δ̇_n`, the Kelvin–Voigt law. With `η̄_n = 0` the bond is
//! exactly Potyondy & Cundall's.
//!
//! **Peripheral stresses** (maximum over the bond rim, moment contribution factor
//! `β̄ ∈ [0, 1]`, PFC default 1):
//!
//! - `σ̄ = F̄_n/Ā + β̄·|M̄_b|·R̄/Ī` (tension positive; Itasca: `−F̄_n/Ā + …`);
//! - `τ̄ = |F̄_s|/Ā + β̄·|M̄_t|·R̄/J̄`.
//!
//! **Strength and breakage** (tension is checked first):
//!
//! - tension: break if `σ̄ ≥ σ̄_c`;
//! - else shear, Mohr–Coulomb: break if `τ̄ ≥ τ̄_c = c̄ − σ·tan φ̄`, where
//!   `σ = F̄_n/Ā` is the mean normal stress, **tension positive**, i.e.
//!   `τ̄_c = c̄ + σ_comp·tan φ̄` with `σ_comp = −σ` the compressive stress (the form of
//!   `mortar_model`'s `shear_strength`).
//!
//! A broken bond carries no force, moment or stiffness ([`BondBreak`] records why).
//!
//! **Stiffnesses** seen by the bodies: translational `k̄_nĀ`, `k̄_sĀ` (N/m); twist
//! `k̄_sJ̄`, bending `k̄_nĪ` (N·m/rad), from [`ParallelBond::stiffnesses`]; they belong
//! in each body's stiffness sum for the critical time step (with the damped
//! critical-step formula of [`crate::contact::linear`] when `η̄_n > 0`).
//!
//! **Re-gluing.** Every cycle, for each pair without an intact bond, the rule is asked;
//! the default [`GapRule`] forms a bond with zero force and moment when the surface gap
//! `g = |x_j − x_i| − R_i − R_j` (m, negative when overlapping) satisfies `g ≤ g_s`.
//! Intact bonds keep their state.
//!
//! **Per-cycle hook.** Every cycle, for every bond, the engine asks a [`BondModel`] for
//! the bond's [`BondProperties`] given the contact point, the bond length `L` (centroid
//! distance, m), the two bodies' coordination numbers and the time. With the mortar
//! law of the paper, `k̄_n = k̄_s = E*/L` and `σ̄_c`, `c̄`, `φ̄`, `R̄ = ζ·R` come from the
//! mortar state; dem-core knows nothing about temperature.
//!
//! **Viscoelastic contacts.** The Burgers (Maxwell + Kelvin) contact kernel with its
//! Crank–Nicolson update is documented in [`crate::contact::burgers`].
//!
//! **Verification** (closed forms in `tests/it/bond.rs` and the `bond-` cases): pull-out
//! at `σ̄_cĀ`; shear at `(c̄ + σ_comp tan φ̄)Ā`; bending and twist stiffness `k̄_nĪ`, `k̄_sJ̄`
//! against quadrature over the spring pie; bending break at `σ̄_cĪ/(β̄R̄)`; rigid turning
//! of the pair keeps `|F̄_s|`; re-gluing at the first gap `≤ g_s`.

pub(crate) mod cycle;
mod parallel;
mod set;

pub use set::{BondHooks, BondSet};

pub use parallel::{
    BondGeometry, BondIncrement, BondLoad, BondOutcome, BondProperties, BondState, BondStiffness,
    NormalForce, ParallelBond, PeripheralStresses,
};

use crate::error::{DemError, Result};
use nalgebra::Point3;
use serde::{Deserialize, Serialize};

/// Why a bond broke.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum BondBreak {
    /// Peripheral tensile stress reached the tensile strength: `σ̄ ≥ σ̄_c`.
    Tension,
    /// Peripheral shear stress reached the Mohr–Coulomb strength: `τ̄ ≥ c̄ − σ·tan φ̄`.
    Shear,
}

/// What the engine tells a [`BondModel`] about one bond, every cycle.
///
/// **Stones.** The mortar law of the paper is written for stones: `n_c` counts the
/// other stones a stone touches, `L` is the distance between stone centroids and `R̄`
/// the stone's equivalent-sphere radius (eqs. 3, 8–12). A free sphere is its own
/// stone. In a world with clumps ([`crate::clump`]) a stone is a clump, and the engine
/// answers at the stone level: `coordination` counts the distinct other stones in
/// touching contact (and each wall once), `bond_length` is the distance between the
/// two clumps' centres of mass, `equivalent_radius` is `(3V/4π)^{1/3}` of each clump's
/// volume. Two stones touching through several pebble pairs carry one bond per pebble
/// pair (each at its own contact point, so the pair resists bending by their spread),
/// and `shared` tells the model how many bond sites the two stones have, so that it
/// can split one stone-level bond's mortar area among them (`R̄_each = R̄/√shared`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BondQuery {
    /// Contact point of the bond (where a field is sampled), m.
    pub contact_point: Point3<f64>,
    /// Bond length `L`: distance between the two stones' centroids, m.
    pub bond_length: f64,
    /// Coordination numbers of the stones of bodies `i` and `j`: touching contacts with
    /// distinct other stones and with walls, dimensionless.
    pub coordination: [u32; 2],
    /// Equivalent-sphere radii of the two stones (a sphere's own radius), m.
    pub equivalent_radius: [f64; 2],
    /// Bond sites (bonds, intact or broken) between the same two stones, ≥ 1: 1 between
    /// two spheres; counted at each neighbour-list rebuild.
    pub shared: u32,
    /// Simulated time, s.
    pub time: f64,
}

/// What a [`BondModel`] keeps at one bond from one update to the next: its own record,
/// for example the temperature and coordination it last evaluated a law at and the
/// law's answer, or the mesh cell its sampling point was found in.
///
/// The engine stores one memo beside each bond, hands it to
/// [`BondModel::properties_memo`] at every update of that bond (and at the bond's
/// formation), moves it with the bond when the bond arrays are renumbered, saves it in
/// checkpoints (so a resumed run continues bit for bit, whatever the model keeps) and
/// starts it [`BondMemo::EMPTY`] for a new bond, including one that re-glues. The
/// engine never reads it.
///
/// **Invariant.** The slots hold finite numbers (a JSON checkpoint cannot store a NaN):
/// a model marks a memo as used by its `tag`, not by a NaN.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BondMemo {
    /// The model's mark: 0 for an empty memo; what other values mean is the model's.
    pub tag: u32,
    /// The model's numbers (finite).
    pub slots: [f64; 7],
}

impl BondMemo {
    /// The memo of a bond the model has not yet seen.
    pub const EMPTY: BondMemo = BondMemo {
        tag: 0,
        slots: [0.0; 7],
    };
}

impl Default for BondMemo {
    fn default() -> Self {
        BondMemo::EMPTY
    }
}

/// The per-cycle bond-update hook: bond properties from the bond's place and time.
///
/// Called every cycle for every bond, so an implementation should be cheap and pure
/// (same inputs, same output). It must return finite, admissible properties or an error;
/// the engine checks them with [`BondProperties::check`] before use.
///
/// The engine calls [`BondModel::properties_memo`], which by default ignores the memo
/// and calls [`BondModel::properties`]. A model whose answer is costly overrides it to
/// keep what it needs at the bond between cycles ([`BondMemo`]). The result must remain
/// a function of the query and the memo alone (never of the thread or of the order
/// of the bonds), so that a run gives the same bits on any number of threads.
pub trait BondModel: Send + Sync {
    /// The properties of the bond described by `query`.
    fn properties(&self, query: &BondQuery) -> Result<BondProperties>;

    /// The properties of the bond described by `query`, with `memo` the record this
    /// model left at the bond at its previous update ([`BondMemo::EMPTY`] at the first);
    /// the model may rewrite it. The default ignores it: [`BondModel::properties`].
    fn properties_memo(&self, query: &BondQuery, memo: &mut BondMemo) -> Result<BondProperties> {
        let _ = memo;
        self.properties(query)
    }

    /// Runs `cycle` with the model to ask for every bond of one cycle at simulated time
    /// `time` (s): `Some(model)`, or `None` for `self`. The engine calls it once per
    /// cycle, and every query it makes of that model has `query.time == time`.
    ///
    /// A model whose answer has a part that depends on the time alone (where a moving
    /// heat source is, say) overrides it to work that part out once per cycle and hand
    /// `cycle` a model that holds it, made on the stack (nothing is allocated). The model
    /// handed over must give the same answers as `self`, to the bit, for queries at
    /// `time`, so that whether it is used never shows in a run. An override must call
    /// `cycle` exactly once; the engine reports an error if it does not. The default
    /// calls `cycle(None)`.
    fn with_cycle(&self, time: f64, cycle: &mut dyn FnMut(Option<&dyn BondModel>)) {
        let _ = time;
        cycle(None)
    }
}

/// A [`BondModel`] that returns the same properties for every bond and time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConstantBondModel {
    properties: BondProperties,
}

impl ConstantBondModel {
    /// A model returning `properties` (checked here, once).
    pub fn new(properties: BondProperties) -> Result<ConstantBondModel> {
        properties.check()?;
        Ok(ConstantBondModel { properties })
    }

    /// The properties it returns.
    pub fn constant(&self) -> &BondProperties {
        &self.properties
    }
}

impl BondModel for ConstantBondModel {
    fn properties(&self, _query: &BondQuery) -> Result<BondProperties> {
        Ok(self.properties)
    }
}

/// What the engine tells a [`BondFormationRule`] about a pair without an intact bond.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FormationQuery {
    /// Surface gap `g = |x_j − x_i| − R_i − R_j`, m (negative when overlapping).
    pub gap: f64,
    /// Contact point (midpoint of the gap on the line of centres), m.
    pub contact_point: Point3<f64>,
    /// Whether the pair was bonded before (the bond broke).
    pub was_bonded: bool,
    /// Simulated time, s.
    pub time: f64,
}

/// Decides every cycle whether a pair without an intact bond forms a new one (with zero
/// initial force and moment).
pub trait BondFormationRule: Send + Sync {
    /// Whether the pair described by `query` forms a bond now.
    fn forms(&self, query: &FormationQuery) -> bool;

    /// The largest gap (m) at which the rule can form a bond, if it has one. The engine
    /// asks the rule only about listed pairs; it extends the neighbour list's reach by
    /// this gap (skin + gap) so that every pair within it is asked at every cycle, and
    /// it does not ask about a pair surely farther apart than this gap (its squared
    /// centre distance against `(R_i + R_j + gap)²`: no frame computed). With `None`
    /// (the default) every pair within the Verlet skin is asked.
    fn max_gap(&self) -> Option<f64> {
        None
    }
}

/// The default formation rule: a bond forms when the gap is at most `g_s`
/// (PFC `contact method bond gap g_s`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GapRule {
    max_gap: f64,
}

impl GapRule {
    /// A rule forming bonds at gaps `g ≤ max_gap` (m, finite; may be negative to require
    /// an overlap).
    pub fn new(max_gap: f64) -> Result<GapRule> {
        if max_gap.is_finite() {
            Ok(GapRule { max_gap })
        } else {
            Err(DemError::InvalidParameter {
                field: "gap_rule.max_gap",
                value: max_gap,
                reason: "must be finite",
            })
        }
    }

    /// The gap `g_s` at or below which a bond forms, m.
    pub fn max_gap(&self) -> f64 {
        self.max_gap
    }
}

impl BondFormationRule for GapRule {
    fn forms(&self, query: &FormationQuery) -> bool {
        // A non-finite gap (a corrupt pair) never forms a bond.
        query.gap.is_finite() && query.gap <= self.max_gap
    }

    fn max_gap(&self) -> Option<f64> {
        Some(self.max_gap)
    }
}

/// Bond counts of one step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct BondCounters {
    /// Bonds intact at the end of the step.
    pub intact: u64,
    /// Bonds that broke in tension during the step.
    pub broken_tension: u64,
    /// Bonds that broke in shear during the step.
    pub broken_shear: u64,
    /// Bonds that formed again (re-glued) during the step.
    pub reglued: u64,
    /// Bonds that formed during the step between pairs never bonded before.
    #[serde(default)]
    pub formed: u64,
}

impl BondCounters {
    /// Books one break.
    pub fn record_break(&mut self, mode: BondBreak) {
        match mode {
            BondBreak::Tension => self.broken_tension += 1,
            BondBreak::Shear => self.broken_shear += 1,
        }
    }

    /// Books the outcome of one bond update: a break if any, and the bond as intact
    /// otherwise.
    pub fn record(&mut self, outcome: &BondOutcome) {
        match outcome.broke {
            Some(mode) => self.record_break(mode),
            None if outcome.intact => self.intact += 1,
            None => {}
        }
    }

    /// Books one re-gluing (the new bond is counted intact by its next update).
    pub fn record_reglue(&mut self) {
        self.reglued += 1;
    }

    /// Adds the counts of `other` to these.
    pub fn add(&mut self, other: &BondCounters) {
        self.intact += other.intact;
        self.broken_tension += other.broken_tension;
        self.broken_shear += other.broken_shear;
        self.reglued += other.reglued;
        self.formed += other.formed;
    }
}
