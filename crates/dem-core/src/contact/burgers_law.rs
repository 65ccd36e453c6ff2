//! The Burgers viscoelastic law as an engine contact model ([`BurgersLaw`], the
//! [`super::ContactModel::Burgers`] variant), after Itasca's Burger's contact model (PFC 5
//! / PFC 7 manual "Burger's Model": a Kelvin and a Maxwell element in series in the
//! normal and in the shear direction, a tension switch and a Coulomb slider on the shear
//! force; the contact carries a force only, no moment).
//!
//! # The law per contact and step
//!
//! With the kinematics of [`super`] (normal `n` from `i` to `j`, overlap `δ`, relative
//! contact-point velocity `v_c`, tangential part `v_t`), over a step `Δt`:
//!
//! 1. **Constants.** The normal and shear elements `(K_m, C_m, K_k, C_k)` come from the
//!    [`BurgersModel`] of [`crate::Params::with_burgers_model`], asked every step for
//!    every touching contact with its contact point, the two bodies and the time;
//!    without a model, from the variant's constants. The friction coefficient `μ` is the
//!    material pair's.
//! 2. **Normal.** The displacement increment is the change of overlap since the last
//!    evaluation, `Δu_n = δ − δ_prev` (`δ_prev = 0` when the contact forms, so the element
//!    starts unstrained at first touch). The Crank–Nicolson update of
//!    [`super::burgers`] gives `F_n'` (repulsive positive) from the state `(u_k,n, F_n)`.
//! 3. **Shear.** The previous shear force `F_s` and Kelvin displacement `u_k,s` are
//!    rotated into the current tangent plane keeping their lengths (as the linear law's
//!    history); the increment is `Δu_s = v_t Δt` and the same update, component by
//!    component, gives the trial force `F_s'` (on body `i`, along the motion of `j`
//!    relative to `i`).
//! 4. **Tension switch.** Off (the default, PFC `M_t = 1`): when `F_n' < 0` the contact
//!    would pull; its normal and shear forces are set to zero and its whole Burgers state
//!    is reset (`u_k,n = u_k,s = 0`, `F_n = F_s = 0`, dashpot displacements 0), so it restarts unstrained from the
//!    current overlap. On (PFC `M_t = 0`): `F_n'` may be negative (tension) for as long as
//!    the surfaces overlap. In both cases the contact is released when `δ ≤ 0`.
//! 5. **Slider.** If `|F_s'| > μ·max(F_n', 0)` the shear force is scaled to that length
//!    (no shear strength in tension). The Kelvin shear element is then advanced with the
//!    force actually transmitted: `u_k,s' = [A u_k,s + (Δt/2C_k)(F_s' + F_s)]/B` with the
//!    capped `F_s'`; the Maxwell spring holds `F_s'/K_m`, the Maxwell dashpot moves by
//!    the trapezoid `Δt(F_s' + F_s)/(2C_m)`, and the rest of `Δu_s` is slip. The normal
//!    Kelvin element is advanced likewise with `F_n'`.
//! 6. **Force.** `F = −F_n' n + F_s'` on `i` and `−F` on `j` (or the wall); torques
//!    `a_i n × F_s'` on `i` and `a_j n × F_s'` on `j`. No rolling resistance.
//!
//! **Energy.** Stored per contact:
//! `U = F_n²/(2K_m,n) + K_k,n u_k,n²/2 + |F_s|²/(2K_m,s) + K_k,s|u_k,s|²/2`; dissipated: the work done on the contact over the step (the
//! trapezoid of [`super`]) minus the change of `U`. It covers the four dashpots, the
//! slider and the energy released by a tension reset, so [`crate::Energy::total`] stays
//! closed. A model that changes the constants of a contact between steps changes `U`;
//! that change is booked as dissipation.
//!
//! **Stability.** Both dashpots are implicit (Crank–Nicolson), so the viscous part is
//! stable for any `Δt`. The explicit integration of the bodies sees, per contact, the
//! instantaneous stiffness of the update `k = max(1/C_n, 1/C_s)`,
//! `1/C = 1/(1/K_m + Δt/2C_m + Δt/(2C_kB))` (`< K_m`); the critical step is the
//! per-body bound of the linear law, `2/ω_max` with
//! `ω²_max = max_i Σ_c k_c(1/m̃_i + 1/√(m̃_i m̃_j))` (no dashpot term: the dashpots are
//! inside `1/C`), with `k_c` from the contact's last evaluation (the variant's constants
//! for contacts not yet evaluated).
//!
//! **Prime evaluations.** The force evaluation that [`crate::step`] makes before its
//! first step (and after [`crate::World::bodies_mut`]) does not advance the Burgers
//! state, so that re-evaluating at the same positions adds no creep.

use super::burgers::{Burgers, BurgersContact, BurgersModel, BurgersQuery, Step};
use super::{Coefficients, ContactForce, ContactLaw, ContactList, ContactState, Kinematics};
use super::{PairProperties, release};
use crate::body::BodySet;
use crate::error::{DemError, Result};
use crate::periodic::Branch;
use crate::wall::{Wall, WallKind};
use nalgebra::{Point3, Vector3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::sync::Arc;

/// Contacts per parallel work item (fixed, so the split never changes results).
const CHUNK: usize = crate::split::CONTACTS;

/// The Burgers contact model: default constants of the normal and shear elements and the
/// tension switch. Friction comes from the material pair.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BurgersLaw {
    contact: BurgersContact,
    tension: bool,
}

impl BurgersLaw {
    /// Burgers contacts with these constants (used when no [`BurgersModel`] is set on the
    /// parameters), no tension (PFC `M_t = 1`).
    pub fn new(contact: BurgersContact) -> BurgersLaw {
        BurgersLaw {
            contact,
            tension: false,
        }
    }

    /// The tension switch: `true` lets a contact carry tension while its surfaces
    /// overlap (PFC `M_t = 0`); `false` (default) clamps the normal force at zero and
    /// resets the contact's Burgers state when it would pull.
    pub fn with_tension(mut self, tension: bool) -> BurgersLaw {
        self.tension = tension;
        self
    }

    /// The default constants.
    pub fn contact(&self) -> &BurgersContact {
        &self.contact
    }

    /// Whether tension is allowed.
    pub fn tension(&self) -> bool {
        self.tension
    }
}

impl ContactLaw for BurgersLaw {
    /// `kn`, `kt`: the Maxwell spring stiffnesses (N/m), the instantaneous stiffness in
    /// the limit `Δt → 0`; `critical_dt = 2√(m*/max(K_m,n, K_m,s))`, the step that bound
    /// allows (a lower bound of the true one, used before any contact exists).
    fn coefficients(&self, p: &PairProperties) -> Coefficients {
        let kn = self.contact.normal.maxwell_stiffness();
        let kt = self.contact.shear.maxwell_stiffness();
        Coefficients {
            kn,
            kt,
            gn: 0.0,
            gt: 0.0,
            friction: p.pair.friction,
            rolling_friction: 0.0,
            radius_eff: p.radius_eff,
            critical_dt: 2.0 * (p.mass_eff / kn.max(kt)).sqrt(),
        }
    }
    /// The instantaneous (Maxwell spring) response; the engine integrates the full law
    /// in this module instead.
    fn normal(&self, c: &Coefficients, overlap: f64, _rate: f64) -> (f64, f64) {
        (c.kn * overlap, 0.0)
    }
    fn tangential(&self, c: &Coefficients, _overlap: f64) -> (f64, f64) {
        (c.kt, 0.0)
    }
    fn normal_energy(&self, c: &Coefficients, overlap: f64) -> f64 {
        0.5 * c.kn * overlap * overlap
    }
    fn name(&self) -> &'static str {
        "Burgers"
    }
    fn burgers(&self) -> Option<&BurgersLaw> {
        Some(self)
    }
}

/// The Burgers state of one contact that [`ContactState`] does not hold: the Kelvin and
/// Maxwell-dashpot displacements. (The forces `F_n`, `F_s` are the contact's
/// `normal_force` and `shear`, so the Maxwell springs hold `F/K_m`; the overlap of the
/// last evaluation is its `overlap`.) The update needs only `u_k` and `F`; the dashpot
/// displacements are kept as output: the viscous (permanent) part of the deformation.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BurgersHistory {
    /// Kelvin displacement of the normal element `u_k,n`, m (along the overlap).
    pub kelvin_normal: f64,
    /// Kelvin displacement of the shear element `u_k,s`, m (tangent plane).
    pub kelvin_shear: Vector3<f64>,
    /// Maxwell dashpot displacement of the normal element `u_mC,n`, m:
    /// `u_mC' = u_mC + Δt(F_n' + F_n)/(2C_m)`.
    #[serde(default)]
    pub dashpot_normal: f64,
    /// Maxwell dashpot displacement of the shear element `u_mC,s`, m (tangent plane).
    #[serde(default)]
    pub dashpot_shear: Vector3<f64>,
    /// Instantaneous stiffness `max(1/C_n, 1/C_s)` of the last evaluation, N/m (0 before
    /// the first), for the critical step.
    pub stiffness: f64,
}

/// A [`BurgersModel`] set on the parameters (not saved with them).
#[derive(Clone)]
pub(crate) struct BurgersHook(pub Arc<dyn BurgersModel>);

impl fmt::Debug for BurgersHook {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("BurgersHook").finish_non_exhaustive()
    }
}

impl PartialEq for BurgersHook {
    /// Equal when both hooks are the same object.
    fn eq(&self, other: &BurgersHook) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

/// What a force evaluation needs besides bodies and contacts.
pub(crate) struct Cycle<'a> {
    /// Time step, s.
    pub dt: f64,
    /// Simulated time of the evaluation, s.
    pub time: f64,
    /// Whether the Burgers state advances (false for the prime evaluation).
    pub advance: bool,
    /// The step being evaluated (named by a non-finite error).
    pub step: u64,
    /// The constants hook, if any.
    pub hook: Option<&'a dyn BurgersModel>,
}

/// The two elements of a contact with their step coefficients.
#[derive(Clone, Copy)]
struct Elements {
    normal: Burgers,
    shear: Burgers,
    n: Step,
    s: Step,
}

impl Elements {
    fn new(c: &BurgersContact, dt: f64) -> Result<Elements> {
        Ok(Elements {
            normal: c.normal,
            shear: c.shear,
            n: c.normal.coefficients(dt)?,
            s: c.shear.coefficients(dt)?,
        })
    }
}

/// Rotates `v` into the plane normal to `n`, keeping its length.
#[inline(always)]
fn into_plane(v: Vector3<f64>, n: &Vector3<f64>) -> Vector3<f64> {
    let along = v.dot(n);
    if along == 0.0 {
        return v;
    }
    let len2 = v.norm_squared();
    let p = v - n * along;
    let l2 = p.norm_squared();
    if l2 > 0.0 { p * (len2 / l2).sqrt() } else { p }
}

/// Steps 2–6 of the module docs for one touching contact. Returns the quantity that
/// came out NaN or infinite (`"force"`, or `"history"` for a Kelvin or Maxwell element
/// state, which feeds the next step's force), or `None`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
#[must_use]
fn respond_burgers(
    tension: bool,
    e: &Elements,
    c: &Coefficients,
    s: &mut ContactState,
    h: &mut BurgersHistory,
    o: &mut ContactForce,
    k: &Kinematics,
    dt: f64,
    advance: bool,
) -> Option<&'static str> {
    let n = k.n;
    let vn = k.v_c.dot(&n);
    let vt = k.v_c - n * vn;
    // 2. normal element.
    let (uk_n, f_n) = (h.kelvin_normal, s.normal_force);
    let mut fn_new = e.n.force(k.overlap - s.overlap, uk_n, f_n);
    // 3. shear element in the current tangent plane.
    let fs = into_plane(s.shear, &n);
    let uk_s = into_plane(h.kelvin_shear, &n);
    let um_s = into_plane(h.dashpot_shear, &n);
    let mut fs_new = e.s.force_vec(&(vt * dt), &uk_s, &fs);
    let (uk_n_new, uk_s_new, um_n_new, um_s_new);
    if !tension && fn_new < 0.0 {
        // 4. tension switch off: no pull; the Burgers state restarts.
        fn_new = 0.0;
        fs_new = Vector3::zeros();
        uk_n_new = 0.0;
        uk_s_new = Vector3::zeros();
        um_n_new = 0.0;
        um_s_new = Vector3::zeros();
    } else {
        // 5. slider, then the Kelvin elements with the forces transmitted.
        let limit = c.friction * fn_new.max(0.0);
        let len2 = fs_new.norm_squared();
        if len2 > limit * limit {
            fs_new *= limit / len2.sqrt();
        }
        uk_n_new = e.n.kelvin(uk_n, f_n, fn_new);
        uk_s_new = e.s.kelvin_vec(&uk_s, &fs, &fs_new);
        um_n_new = h.dashpot_normal + dt * (fn_new + f_n) / (2.0 * e.normal.maxwell_viscosity());
        um_s_new = um_s + (fs_new + fs) * (dt / (2.0 * e.shear.maxwell_viscosity()));
    }
    // 6. force and torques.
    let force = fs_new - n * fn_new;
    let lever = n.cross(&fs_new);
    o.force = force;
    o.torque_i = lever * k.a_i;
    o.torque_j = lever * k.a_j;
    let finite = |v: &Vector3<f64>| v.iter().all(|c| c.is_finite());
    let bad = if !(finite(&force) && finite(&o.torque_i) && finite(&o.torque_j)) {
        Some("force")
    } else if advance
        && !(uk_n_new.is_finite() && um_n_new.is_finite() && finite(&uk_s_new) && finite(&um_s_new))
    {
        Some("history")
    } else {
        None
    };
    if !advance {
        s.force = force;
        return bad;
    }
    let stored = fn_new * fn_new / (2.0 * e.normal.maxwell_stiffness())
        + 0.5 * e.normal.kelvin_stiffness() * uk_n_new * uk_n_new
        + fs_new.norm_squared() / (2.0 * e.shear.maxwell_stiffness())
        + 0.5 * e.shear.kelvin_stiffness() * uk_s_new.norm_squared();
    let work = 0.5 * dt * ((s.force + force).dot(&k.v_c) - s.rolling.dot(&k.w_rel));
    s.dissipated += work - (stored - s.elastic);
    s.force = force;
    s.rolling = Vector3::zeros();
    s.elastic = stored;
    s.overlap = k.overlap;
    s.normal_force = fn_new;
    s.shear = fs_new;
    h.kelvin_normal = uk_n_new;
    h.kelvin_shear = uk_s_new;
    h.dashpot_normal = um_n_new;
    h.dashpot_shear = um_s_new;
    h.stiffness = e.n.stiffness().max(e.s.stiffness());
    bad
}

/// The elements of one contact: from the hook, or the defaults.
#[inline(always)]
fn elements(
    cy: &Cycle,
    defaults: &Elements,
    query: impl FnOnce() -> BurgersQuery,
) -> Result<Elements> {
    match cy.hook {
        None => Ok(*defaults),
        Some(m) => Elements::new(&m.contact(&query())?, cy.dt),
    }
}

/// The first error in list order (so the reported error never depends on threads).
fn first_error(errors: Vec<Option<DemError>>) -> Result<()> {
    match errors.into_iter().flatten().next() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// Makes the side array as long as the list (entries not carried start unstrained).
fn sized(list: &mut ContactList) {
    if list.burgers.len() != list.pairs.len() {
        list.burgers
            .resize(list.pairs.len(), BurgersHistory::default());
    }
}

/// Burgers forces of the body–body contacts; `branch` gives the branch vector
/// `x_j − x_i` (the minimum image in a periodic domain).
pub(crate) fn pair_forces<B: Branch>(
    law: &BurgersLaw,
    cy: &Cycle,
    bodies: &BodySet,
    list: &mut ContactList,
    branch: &B,
) -> Result<()> {
    let per_item = crate::split::len(CHUNK);
    sized(list);
    let defaults = Elements::new(&law.contact, cy.dt)?;
    let (pos, vel, omega, rad, id) = (
        &bodies.position,
        &bodies.velocity,
        &bodies.angular_velocity,
        &bodies.radius,
        &bodies.id,
    );
    let ContactList {
        pairs,
        ids,
        table,
        state,
        out,
        touching,
        burgers,
    } = list;
    let (pairs, ids, table) = (&*pairs, &*ids, &*table);
    let dt = cy.dt;
    let errors: Vec<Option<DemError>> = state
        .par_chunks_mut(per_item)
        .zip(out.par_chunks_mut(per_item))
        .zip(burgers.par_chunks_mut(per_item))
        .zip(touching.par_chunks_mut(per_item))
        .enumerate()
        .map(|(ci, (((chunk, outs), hist), touch))| {
            let base = ci * per_item;
            let entries = chunk.iter_mut().zip(outs.iter_mut()).zip(hist).zip(touch);
            for (o, (((s, f), h), t)) in entries.enumerate() {
                let kx = base + o;
                let [i, j] = pairs[kx];
                let (i, j) = (i as usize, j as usize);
                let d = branch.branch(pos[j] - pos[i]);
                let sum = rad[i] + rad[j];
                let d2 = d.norm_squared();
                if d2 >= sum * sum {
                    if s.overlap > 0.0 && cy.advance {
                        let n = d / d2.sqrt();
                        let v_c = (vel[j] - omega[j].cross(&n) * rad[j])
                            - (vel[i] + omega[i].cross(&n) * rad[i]);
                        release(s, f, &v_c, &(omega[i] - omega[j]), dt);
                        *h = BurgersHistory::default();
                    } else if !cy.advance {
                        *f = ContactForce::default();
                    }
                    *t = s.overlap > 0.0;
                    continue;
                }
                let dist = d2.sqrt();
                let n = if dist > 0.0 { d / dist } else { Vector3::z() };
                let overlap = sum - dist;
                let a_i = rad[i] - 0.5 * overlap;
                let a_j = rad[j] - 0.5 * overlap;
                let e = match elements(cy, &defaults, || BurgersQuery {
                    body_i: id[i],
                    body_j: Some(id[j]),
                    contact_point: Point3::from(pos[i] + n * a_i),
                    distance: dist,
                    time: cy.time,
                }) {
                    Ok(e) => e,
                    Err(e) => return Some(e),
                };
                let v_c = (vel[j] - omega[j].cross(&n) * a_j) - (vel[i] + omega[i].cross(&n) * a_i);
                let kin = Kinematics {
                    n,
                    overlap,
                    a_i,
                    a_j,
                    v_c,
                    w_rel: omega[i] - omega[j],
                };
                let c = &table[ids[kx] as usize];
                let failed = respond_burgers(law.tension, &e, c, s, h, f, &kin, dt, cy.advance);
                *t = s.overlap > 0.0;
                if let Some(quantity) = failed {
                    return Some(DemError::ContactNonFinite {
                        quantity,
                        body: id[i],
                        with: format!("body {}", id[j]),
                        step: cy.step,
                    });
                }
            }
            None
        })
        .collect();
    first_error(errors)
}

/// Burgers forces of the body–wall contacts (with the wall's work, as for every law).
pub(crate) fn wall_forces(
    law: &BurgersLaw,
    cy: &Cycle,
    bodies: &BodySet,
    walls: &[WallKind],
    images: &crate::periodic::WallImages,
    list: &mut ContactList,
) -> Result<()> {
    let per_item = crate::split::len(CHUNK);
    sized(list);
    let defaults = Elements::new(&law.contact, cy.dt)?;
    let (pos, vel, omega, rad, id) = (
        &bodies.position,
        &bodies.velocity,
        &bodies.angular_velocity,
        &bodies.radius,
        &bodies.id,
    );
    let ContactList {
        pairs,
        ids,
        table,
        state,
        out,
        touching,
        burgers,
    } = list;
    let (pairs, ids, table) = (&*pairs, &*ids, &*table);
    let dt = cy.dt;
    let errors: Vec<Option<DemError>> = state
        .par_chunks_mut(per_item)
        .zip(out.par_chunks_mut(per_item))
        .zip(burgers.par_chunks_mut(per_item))
        .zip(touching.par_chunks_mut(per_item))
        .enumerate()
        .map(|(ci, (((chunk, outs), hist), touch))| {
            let base = ci * per_item;
            let entries = chunk.iter_mut().zip(outs.iter_mut()).zip(hist).zip(touch);
            for (o, (((s, f), h), t)) in entries.enumerate() {
                let kx = base + o;
                let [i, wk] = pairs[kx];
                let i = i as usize;
                let probe = walls[wk as usize].probe(&images.of(&pos[i], wk as usize));
                let overlap = rad[i] - probe.distance;
                let n = probe.normal;
                if overlap <= 0.0 {
                    if s.overlap > 0.0 && cy.advance {
                        let v_c = probe.velocity - (vel[i] + omega[i].cross(&n) * rad[i]);
                        s.wall_work += 0.5 * dt * s.force.dot(&probe.velocity);
                        release(s, f, &v_c, &omega[i], dt);
                        *h = BurgersHistory::default();
                    } else if !cy.advance {
                        *f = ContactForce::default();
                    }
                    *t = s.overlap > 0.0;
                    continue;
                }
                let a_i = rad[i] - overlap;
                let e = match elements(cy, &defaults, || BurgersQuery {
                    body_i: id[i],
                    body_j: None,
                    contact_point: Point3::from(pos[i] + n * a_i),
                    distance: probe.distance,
                    time: cy.time,
                }) {
                    Ok(e) => e,
                    Err(e) => return Some(e),
                };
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
                let c = &table[ids[kx] as usize];
                let failed = respond_burgers(law.tension, &e, c, s, h, f, &kin, dt, cy.advance);
                *t = s.overlap > 0.0;
                if let Some(quantity) = failed {
                    return Some(DemError::ContactNonFinite {
                        quantity,
                        body: id[i],
                        with: format!("wall {wk}"),
                        step: cy.step,
                    });
                }
                if cy.advance {
                    s.wall_work += 0.5 * dt * (f_prev + s.force).dot(&probe.velocity);
                }
            }
            None
        })
        .collect();
    first_error(errors)
}

/// The Burgers histories of a freshly merged list, carried over from the list before
/// the merge by pair (both lists are sorted by pair; new pairs start unstrained).
pub(crate) fn carry_history(
    old_pairs: &[[u32; 2]],
    old: &[BurgersHistory],
    new_pairs: &[[u32; 2]],
) -> Vec<BurgersHistory> {
    let mut k = 0;
    new_pairs
        .iter()
        .map(|p| {
            while k < old_pairs.len() && old_pairs[k] < *p {
                k += 1;
            }
            if k < old_pairs.len() && old_pairs[k] == *p {
                old.get(k).copied().unwrap_or_default()
            } else {
                BurgersHistory::default()
            }
        })
        .collect()
}

/// The Burgers histories after the bodies are renumbered by `new_of`, in the order of
/// the renumbered, re-sorted list. A body pair whose order flips has its shear Kelvin
/// displacement expressed for the other body (negated); `walls` lists renumber only
/// the body.
pub(crate) fn remap_history(
    pairs: &[[u32; 2]],
    hist: Vec<BurgersHistory>,
    new_of: &[u32],
    walls: bool,
) -> Vec<BurgersHistory> {
    if hist.len() != pairs.len() {
        return Vec::new();
    }
    let mut entries: Vec<([u32; 2], BurgersHistory)> = pairs
        .iter()
        .zip(hist)
        .map(|(&[i, j], mut h)| {
            let ni = new_of[i as usize];
            if walls {
                return ([ni, j], h);
            }
            let nj = new_of[j as usize];
            if ni < nj {
                ([ni, nj], h)
            } else {
                h.kelvin_shear = -h.kelvin_shear;
                h.dashpot_shear = -h.dashpot_shear;
                ([nj, ni], h)
            }
        })
        .collect();
    entries.sort_by_key(|e| e.0);
    entries.into_iter().map(|e| e.1).collect()
}

/// The critical step of a Burgers run at step `dt` (s), and what sets it (module docs:
/// the per-body bound with the instantaneous stiffness of the update; bonds included).
#[allow(clippy::too_many_arguments)]
pub(crate) fn critical_timestep(
    law: &BurgersLaw,
    dt: f64,
    bodies: &BodySet,
    mass_scale: f64,
    contacts: &ContactList,
    wall_contacts: &ContactList,
    bonds: &crate::world::BondRows,
    bonded: bool,
) -> Option<(f64, String)> {
    let b = bodies;
    let s = mass_scale;
    let n = b.len();
    let default = law.contact.instantaneous_stiffness(dt).unwrap_or(0.0);
    let stiffness = |list: &ContactList, k: usize| match list.burgers.get(k) {
        Some(h) if h.stiffness > 0.0 => h.stiffness,
        _ => default,
    };
    let (mut bound, mut zeta, mut count) = (vec![0.0f64; n], vec![0.0f64; n], vec![0u32; n]);
    let movable = |i: usize| !(b.flags[i].fixed || b.flags[i].ghost);
    for (k, &[i, j]) in contacts.pairs.iter().enumerate() {
        let (i, j) = (i as usize, j as usize);
        let kc = stiffness(contacts, k);
        let (mi, mj) = (s * b.mass[i], s * b.mass[j]);
        let cross = kc / (mi * mj).sqrt();
        for (a, ma, other) in [(i, mi, movable(j)), (j, mj, movable(i))] {
            bound[a] += kc / ma + if other { cross } else { 0.0 };
            count[a] += 1;
        }
    }
    for (k, &[i, _]) in wall_contacts.pairs.iter().enumerate() {
        let i = i as usize;
        bound[i] += stiffness(wall_contacts, k) / (s * b.mass[i]);
        count[i] += 1;
    }
    bonds.add_to(&mut bound, &mut zeta, &mut count);
    let mut best: Option<(f64, usize)> = None;
    for i in (0..n).filter(|&i| movable(i) && bound[i] > 0.0) {
        let z = zeta[i];
        let step = 2.0 / bound[i].sqrt() * ((1.0 + z * z).sqrt() - z);
        if best.is_none_or(|(d, _)| step < d) {
            best = Some((step, i));
        }
    }
    best.map(|(step, i)| {
        (
            step,
            format!(
                "the Burgers contacts{} of body {} ({} listed)",
                if bonded { " and bonds" } else { "" },
                b.id[i],
                count[i]
            ),
        )
    })
}
