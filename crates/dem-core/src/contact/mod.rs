//! Contacts: the law trait, the per-contact history and the shared force kernel.
//!
//! A contact joins body `i` to body `j` (or to a wall). Its unit normal `n` points from
//! `i` towards `j`; the overlap is `δ = R_i + R_j − |x_j − x_i|` (against a plane,
//! `δ = R_i − d`, `d` the centre–plane distance). The contact point lies at
//! `a_i = R_i − δ/2` from the centre of `i` along `n` (`a_i = R_i − δ` on a plane) and at
//! `a_j = R_j − δ/2` from `j` along `−n`. The velocity of `j` relative to `i` there is
//!
//! `v_c = (v_j + ω_j × (−a_j n)) − (v_i + ω_i × (a_i n))`,  `δ̇ = −v_c·n`,
//! `v_t = v_c − (v_c·n) n`.
//!
//! A [`ContactLaw`] gives the normal force `F_n(δ, δ̇)` (repulsive positive) and the
//! tangential stiffness and dashpot `k_t(δ)`, `γ_t(δ)`. The kernel (`respond`), the
//! same for every law, then does (Cundall & Strack 1979; LIGGGHTS `tangential history`):
//!
//! 1. rotate the tangential spring force `F_s` into the current tangent plane, keeping its
//!    length: `F_s ← |F_s|·(F_s − (F_s·n)n)/|F_s − (F_s·n)n|`;
//! 2. increment it: `F_s ← F_s + k_t·v_t·Δt`;
//! 3. Coulomb: if `|F_s| > μ·max(F_n, 0)`, scale `F_s` to that length (the slider slips;
//!    the dashpot is dropped while slipping) and `F_t = F_s`; else `F_t = F_s + γ_t v_t`;
//! 4. force on `i`: `F = −F_n n + F_t`; on `j`: `−F`; torques `a_i n × F_t` on `i` and
//!    `a_j n × F_t` on `j`;
//! 5. rolling resistance (constant directional torque, Ai et al. 2011 model A; LIGGGHTS
//!    `rolling_friction cdt`): `M_r = −μ_r·R*·max(F_n, 0)·ω̂_r` on `i` and `−M_r` on `j`,
//!    with `ω_r = ω_i − ω_j`.
//!
//! Dissipation is booked per contact as the work done on it minus the change of its
//! stored energy: `ΔW = (Δt/2)·[(F_prev + F)·v_c − (M_r,prev + M_r)·ω_r]` (the
//! trapezoid that velocity Verlet applies), `ΔD = ΔW − (U − U_prev)`, with
//! `U = U_n(δ) + |F_s|²/(2k_t)`. It covers dashpots, the slider and rolling resistance
//! together and is second order in `Δt`.

pub mod burgers;
pub mod burgers_law;
pub mod hertz;
pub mod linear;

pub use burgers_law::BurgersLaw;
pub use hertz::HertzMindlin;
pub use linear::{LinearSpringDashpot, LinearStiffness};

use crate::material::{Material, MaterialPair};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// What a law is told about a new contact, to compute its [`Coefficients`].
#[derive(Debug, Clone, Copy)]
pub struct PairProperties {
    /// Radius of body `i`, m.
    pub radius_i: f64,
    /// Inertial mass of body `i` (after mass scaling), kg.
    pub mass_i: f64,
    /// Material of body `i`.
    pub material_i: Material,
    /// Radius (m), inertial mass (kg) and material of body `j`; `None` for a wall.
    pub body_j: Option<(f64, f64, Material)>,
    /// Reduced radius `R* = R_iR_j/(R_i + R_j)` (`R_i` against a wall), m.
    pub radius_eff: f64,
    /// Reduced inertial mass `m* = m_im_j/(m_i + m_j)` (`m_i` against a wall), kg.
    pub mass_eff: f64,
    /// The mixed material pair.
    pub pair: MaterialPair,
}

/// The constants of one contact, computed once when the contact is first found.
/// Their meaning is the law's (linear: N/m and N·s/m; Hertz: prefactors of `δ^{3/2}`,
/// `δ^{1/2}`, `δ^{1/4}`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Coefficients {
    /// Normal stiffness or its prefactor.
    pub kn: f64,
    /// Tangential stiffness or its prefactor.
    pub kt: f64,
    /// Normal dashpot or its prefactor.
    pub gn: f64,
    /// Tangential dashpot or its prefactor.
    pub gt: f64,
    /// Sliding friction `μ`.
    pub friction: f64,
    /// Rolling friction `μ_r`.
    pub rolling_friction: f64,
    /// Reduced radius `R*`, m.
    pub radius_eff: f64,
    /// Critical time step of this contact, s.
    pub critical_dt: f64,
}

/// A contact law: normal force and tangential stiffness as functions of the overlap.
/// Adding a law is one file implementing this trait and one variant of
/// [`ContactModel`]; the kernel and the integrator do not change.
pub trait ContactLaw: Send + Sync {
    /// The constants of a new contact.
    fn coefficients(&self, p: &PairProperties) -> Coefficients;
    /// `(elastic, damping)` parts of the normal force (N, repulsive positive) at overlap
    /// `overlap` (m, > 0) and overlap rate `rate` (m/s, > 0 approaching).
    fn normal(&self, c: &Coefficients, overlap: f64, rate: f64) -> (f64, f64);
    /// `(k_t, γ_t)`: tangential stiffness (N/m) and dashpot (N·s/m) at `overlap`.
    fn tangential(&self, c: &Coefficients, overlap: f64) -> (f64, f64);
    /// Elastic energy stored in the normal spring at `overlap`, J.
    fn normal_energy(&self, c: &Coefficients, overlap: f64) -> f64;
    /// Name used in messages.
    fn name(&self) -> &'static str;
    /// Whether the critical step follows from a constant stiffness `kn` (linear laws:
    /// the per-body bound of [`crate::World::critical_timestep`]) rather than from
    /// [`Coefficients::critical_dt`] alone (Hertz: the Rayleigh step).
    fn constant_stiffness(&self) -> bool {
        false
    }
    /// The Burgers law, when this is one: its forces come from [`burgers_law`] instead
    /// of the shared kernel (decided once per step; `None` for every other law).
    #[inline(always)]
    fn burgers(&self) -> Option<&BurgersLaw> {
        None
    }
}

/// The contact law of a run: the one place where laws are dispatched.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum ContactModel {
    /// Linear spring–dashpot ([`linear`]).
    Linear(LinearSpringDashpot),
    /// Hertz–Mindlin ([`hertz`]).
    HertzMindlin(HertzMindlin),
    /// Burgers viscoelastic contacts ([`burgers_law`]).
    Burgers(BurgersLaw),
}

impl ContactModel {
    /// The law as a trait object (for cold paths; the force loop is monomorphised).
    pub fn law(&self) -> &dyn ContactLaw {
        match self {
            ContactModel::Linear(l) => l,
            ContactModel::HertzMindlin(h) => h,
            ContactModel::Burgers(b) => b,
        }
    }
}

/// The constant table of a list being built from an old list's entries and new ones
/// (the contact-list merge of every neighbour rebuild, the spatial sort).
///
/// An entry carried over from the old list brings its old table slot
/// ([`Interner::carried`]): the first use copies the constants into the new table,
/// later uses reuse that slot through an index, with no hashing; the old table's
/// entries were distinct, so the copies are too. Constants computed afresh
/// ([`Interner::fresh`]) are looked up by bit pattern in a hash map.
///
/// Whether the map also holds the carried constants depends on the old table: when it
/// is small against its list (`8·table ≤ entries + 64`: a monodisperse or few-material
/// scene, where sharing pays) every distinct constant goes through the map, so a fresh
/// entry equal to a carried one shares its slot and the table stays as small as the
/// distinct values. When nearly every entry had its own constants (a polydisperse bed:
/// the radii differ pair by pair), hashing all of them at every rebuild cost more than
/// the rest of the merge together (7–15 ms of a 30 ms rebuild of 57,000 contacts,
/// sampled), and sharing would save little: the map then holds the fresh constants
/// only, and a fresh entry equal to a carried one gets a slot of its own. Either way
/// every entry reads the constants it was given; only the table's layout differs.
pub(crate) struct Interner<'a> {
    old: &'a [Coefficients],
    /// New slot of each old slot, `u32::MAX` until first used.
    remap: Vec<u32>,
    table: Vec<Coefficients>,
    index: crate::fast_hash::FastMap<[u64; 8], u32>,
    /// Whether carried constants go through `index` (see the type's docs).
    share_carried: bool,
}

impl<'a> Interner<'a> {
    /// An interner over the old list's `table`, for a list of about `entries` entries.
    pub(crate) fn new(old: &'a [Coefficients], entries: usize) -> Interner<'a> {
        Interner {
            old,
            remap: vec![u32::MAX; old.len()],
            table: Vec::new(),
            index: Default::default(),
            share_carried: 8 * old.len() <= entries + 64,
        }
    }

    /// The slot of constants computed afresh.
    pub(crate) fn fresh(&mut self, c: &Coefficients) -> u32 {
        let table = &mut self.table;
        *self.index.entry(ContactList::key(c)).or_insert_with(|| {
            table.push(*c);
            (table.len() - 1) as u32
        })
    }

    /// The slot of the constants in the old table's slot `old_id`.
    pub(crate) fn carried(&mut self, old_id: u32) -> u32 {
        let o = old_id as usize;
        if self.remap[o] == u32::MAX {
            let c = self.old[o];
            self.remap[o] = if self.share_carried {
                self.fresh(&c)
            } else {
                self.table.push(c);
                (self.table.len() - 1) as u32
            };
        }
        self.remap[o]
    }

    /// The table built.
    pub(crate) fn finish(self) -> Vec<Coefficients> {
        self.table
    }
}

/// The changing state of one contact, and its force output of the current step.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ContactState {
    /// Tangential spring force `F_s` (history), N, on body `i`.
    pub shear: Vector3<f64>,
    /// Overlap at the last force evaluation, m (0 when apart).
    pub overlap: f64,
    /// Normal force at the last evaluation, N (repulsive positive).
    pub normal_force: f64,
    /// Energy dissipated by this contact since it was created, J.
    pub dissipated: f64,
    /// Energy stored in its springs at the last evaluation, J.
    pub elastic: f64,
    /// Rolling-resistance torque on body `i` at the last evaluation, N·m.
    pub rolling: Vector3<f64>,
    /// Work done on the body by the wall of a wall contact, J (0 for pairs).
    pub wall_work: f64,
    /// Force on body `i`, N.
    pub force: Vector3<f64>,
}

/// What one contact applies to its two bodies this step; kept apart from the history
/// so that the per-body summation reads a compact array.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct ContactForce {
    pub force: Vector3<f64>,
    pub torque_i: Vector3<f64>,
    pub torque_j: Vector3<f64>,
}

/// A list of contacts (pairs of bodies, or a body and a wall), structure of arrays,
/// sorted by `(i, j)`: the order fixes the order of force summation per body.
///
/// Constants are stored once per distinct value (a monodisperse scene has one set) and
/// referenced by index, which keeps the force loop's memory traffic low.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ContactList {
    pub(crate) pairs: Vec<[u32; 2]>,
    pub(crate) ids: Vec<u32>,
    pub(crate) table: Vec<Coefficients>,
    pub(crate) state: Vec<ContactState>,
    /// Recomputed every step before it is read; not saved.
    #[serde(skip)]
    pub(crate) out: Vec<ContactForce>,
    /// Whether entry `k` touches: `touching[k] == (state[k].overlap > 0.0)` for every
    /// entry at all times (the invariant). Made from the states where a list is made
    /// ([`ContactList::from_ids`], [`ContactList::refresh_touching`] after loading),
    /// kept in step by [`ContactList::retain_pairs`], and written by the force kernels
    /// beside the overlap they write. The per-body coordination counts of the bond
    /// stage read it, one byte per entry, instead of the entries' states (112 bytes
    /// each, half of them out of order per body). Not saved.
    #[serde(skip)]
    pub(crate) touching: Vec<bool>,
    /// Burgers histories, one per entry under the Burgers law, empty under any other.
    #[serde(default)]
    pub(crate) burgers: Vec<burgers_law::BurgersHistory>,
}

impl ContactList {
    /// Number of listed pairs (touching or within the skin).
    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    /// Whether the list is empty.
    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }

    /// Storage indices `(i, j)` of entry `k` (`j` is a wall index in a wall list).
    pub fn pair(&self, k: usize) -> (usize, usize) {
        let [i, j] = self.pairs[k];
        (i as usize, j as usize)
    }

    /// State (history and force) of entry `k`.
    pub fn state(&self, k: usize) -> &ContactState {
        &self.state[k]
    }

    /// Burgers history of entry `k` (`None` unless the run uses the Burgers law).
    pub fn burgers_history(&self, k: usize) -> Option<&burgers_law::BurgersHistory> {
        self.burgers.get(k)
    }

    /// Constants of entry `k`.
    pub fn coefficients(&self, k: usize) -> &Coefficients {
        &self.table[self.ids[k] as usize]
    }

    /// Constants of every entry, in list order.
    pub(crate) fn coeffs(&self) -> impl Iterator<Item = &Coefficients> {
        self.ids.iter().map(|&i| &self.table[i as usize])
    }

    /// A list from its pairs, constant slots into `table`, and states.
    pub(crate) fn from_ids(
        pairs: Vec<[u32; 2]>,
        ids: Vec<u32>,
        table: Vec<Coefficients>,
        state: Vec<ContactState>,
    ) -> ContactList {
        let out = vec![ContactForce::default(); pairs.len()];
        let touching = state.iter().map(|s| s.overlap > 0.0).collect();
        ContactList {
            pairs,
            ids,
            table,
            state,
            out,
            touching,
            burgers: Vec::new(),
        }
    }

    /// Remakes [`ContactList::touching`] from the states (after deserialising, where it
    /// is not saved).
    pub(crate) fn refresh_touching(&mut self) {
        self.touching.clear();
        self.touching
            .extend(self.state.iter().map(|s| s.overlap > 0.0));
    }

    /// The bit pattern of a set of constants: the key of equal constants.
    fn key(c: &Coefficients) -> [u64; 8] {
        [
            c.kn,
            c.kt,
            c.gn,
            c.gt,
            c.friction,
            c.rolling_friction,
            c.radius_eff,
            c.critical_dt,
        ]
        .map(f64::to_bits)
    }

    /// Keeps the entries whose pair `keep` accepts (with their constants, states,
    /// outputs and Burgers histories), in order.
    pub(crate) fn retain_pairs(&mut self, mut keep: impl FnMut(&[u32; 2]) -> bool) {
        let flags: Vec<bool> = self.pairs.iter().map(&mut keep).collect();
        fn filter<T>(v: &mut Vec<T>, flags: &[bool]) {
            if v.len() == flags.len() {
                let mut k = 0;
                v.retain(|_| {
                    k += 1;
                    flags[k - 1]
                });
            }
        }
        filter(&mut self.pairs, &flags);
        filter(&mut self.ids, &flags);
        filter(&mut self.state, &flags);
        filter(&mut self.out, &flags);
        filter(&mut self.touching, &flags);
        filter(&mut self.burgers, &flags);
    }

    /// Number of entries with a positive overlap.
    pub fn touching(&self) -> usize {
        self.state.iter().filter(|s| s.overlap > 0.0).count()
    }
}

/// Kinematics of one touching contact, as the kernel sees it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Kinematics {
    pub n: Vector3<f64>,
    pub overlap: f64,
    pub a_i: f64,
    pub a_j: f64,
    pub v_c: Vector3<f64>,
    pub w_rel: Vector3<f64>,
}

/// The shared contact kernel (steps 1–5 of the module docs). Writes force, torques,
/// history, stored energy and dissipation into `s`.
#[inline(always)]
pub(crate) fn respond<L: ContactLaw>(
    law: &L,
    c: &Coefficients,
    s: &mut ContactState,
    o: &mut ContactForce,
    k: &Kinematics,
    dt: f64,
) {
    let n = k.n;
    let vn = k.v_c.dot(&n);
    let rate = -vn;
    let vt = k.v_c - n * vn;
    let (fe, fd) = law.normal(c, k.overlap, rate);
    let f_n = fe + fd;

    // 1. rotate the history into the tangent plane, keeping its length.
    let mut fs = s.shear;
    let along = fs.dot(&n);
    if along != 0.0 {
        let len2 = fs.norm_squared();
        fs -= n * along;
        let l2 = fs.norm_squared();
        if l2 > 0.0 {
            fs *= (len2 / l2).sqrt();
        }
    }
    // 2. increment.
    let (kt, gt) = law.tangential(c, k.overlap);
    fs += vt * (kt * dt);
    // 3. Coulomb slider.
    let limit = c.friction * f_n.max(0.0);
    let fs_len2 = fs.norm_squared();
    let ft = if fs_len2 > limit * limit {
        fs *= limit / fs_len2.sqrt();
        fs
    } else {
        fs + vt * gt
    };
    s.shear = fs;
    // 4. force and torques.
    let lever = n.cross(&ft);
    let force = ft - n * f_n;
    o.force = force;
    o.torque_i = lever * k.a_i;
    o.torque_j = lever * k.a_j;
    // 5. rolling resistance.
    let mut rolling = Vector3::zeros();
    if c.rolling_friction > 0.0 {
        let w2 = k.w_rel.norm_squared();
        if w2 > 0.0 {
            let m = c.rolling_friction * c.radius_eff * f_n.max(0.0);
            rolling = k.w_rel * (-m / w2.sqrt());
            o.torque_i += rolling;
            o.torque_j -= rolling;
        }
    }
    // Energy: the work done on the contact over the step (trapezoid in the force, as
    // velocity Verlet applies it) minus the change of the energy stored in its springs.
    let stored = law.normal_energy(c, k.overlap)
        + if kt > 0.0 {
            0.5 * fs.norm_squared() / kt
        } else {
            0.0
        };
    let work = 0.5 * dt * ((s.force + force).dot(&k.v_c) - (s.rolling + rolling).dot(&k.w_rel));
    s.dissipated += work - (stored - s.elastic);
    s.force = force;
    s.rolling = rolling;
    s.elastic = stored;
    s.overlap = k.overlap;
    s.normal_force = f_n;
}

/// Closes the books of a contact that has just come apart (its last force acted for
/// half of this step; its stored energy is released) and clears force and history.
#[inline(always)]
pub(crate) fn release(
    s: &mut ContactState,
    o: &mut ContactForce,
    v_c: &Vector3<f64>,
    w_rel: &Vector3<f64>,
    dt: f64,
) {
    let work = 0.5 * dt * (s.force.dot(v_c) - s.rolling.dot(w_rel));
    s.dissipated += work + s.elastic;
    s.elastic = 0.0;
    s.rolling = Vector3::zeros();
    separate(s, o);
}

/// Clears the force and history of a contact that has just come apart.
#[inline(always)]
pub(crate) fn separate(s: &mut ContactState, o: &mut ContactForce) {
    if s.overlap > 0.0 || s.shear != Vector3::zeros() {
        s.shear = Vector3::zeros();
        s.overlap = 0.0;
        s.normal_force = 0.0;
        s.force = Vector3::zeros();
        *o = ContactForce::default();
    }
}
