//! The bond work of one cycle, between the contact forces and the per-body sums:
//!
//! 1. for every intact bond, the relative motion of the step in its current frame
//!    ([`super::BondIncrement`]), the properties from the [`super::BondModel`] hook,
//!    the incremental update and strength check, and the load on both bodies;
//! 2. formation and re-gluing: every listed pair (touching or within the Verlet skin)
//!    without an intact bond is offered to the [`super::BondFormationRule`]; a new bond
//!    starts with zero force and moment. A bond that broke re-glues only after its pair
//!    has been seen outside the rule since breaking (the gap must *fall* to `g_s`), so
//!    a bond that breaks at a gap within `g_s` does not re-form in the next cycle.
//!
//! **Kinematics** of the bond between bodies `a` (smaller global id, storage `i`) and
//! `b` (`j`): `n = (x_j − x_i)/|x_j − x_i|`, gap `g = |x_j − x_i| − R_i − R_j`, contact
//! point `x_c = x_i + a_i n` at mid-gap with lever arms `a_i = R_i + g/2`,
//! `a_j = R_j + g/2`; relative velocity of the contact point
//! `v_c = (v_j − ω_j × n a_j) − (v_i + ω_i × n a_i)` and, over the step `Δt`, opening
//! `v_c·n Δt`, shear `(v_c − (v_c·n)n)Δt`, relative rotation `(ω_j − ω_i)Δt` and frame
//! spin `½(ω_i + ω_j)·n Δt`. The velocities are the half-step ones of velocity Verlet,
//! as for the contact law. Torques: `a_i n × F̄_s + M̄` on `i`, `a_j n × F̄_s − M̄` on `j`.
//!
//! In a periodic domain ([`crate::periodic`]) `x_j − x_i` is the minimum-image branch
//! vector, and the contact point given to the hooks is `x_c = x_i + a_i n` wrapped into
//! the box. A bond is keyed by its bodies' global ids, so it survives either body
//! wrapping; its frame normal (from the smaller id to the larger) keeps its sign because
//! the minimum image is odd, `min_image(−d) = −min_image(d)`.
//!
//! The bonds are updated in parallel, each alone; the per-body sum then runs in the
//! fixed bond order of [`super::BondSet`], so results are bitwise identical for any
//! number of threads.

use super::set::{BondForce, BondSet, Cache, Formed, NO_BOND, strain_energy_of};
use super::{
    BondCounters, BondHooks, BondIncrement, BondMemo, BondModel, BondQuery, FormationQuery,
    ParallelBond,
};
use crate::body::BodySet;
use crate::contact::ContactList;
use crate::error::{DemError, Result};
use crate::periodic::Branch;
use nalgebra::{Point3, Vector3};
use rayon::prelude::*;

/// Bonds per parallel work item (fixed, so the split never changes results).
const CHUNK: usize = crate::split::BONDS;

/// Where in the run the cycle happens.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Clock {
    /// Simulated time, s.
    pub time: f64,
    /// Step number.
    pub step: u64,
    /// Time step, s.
    pub dt: f64,
    /// Contact-list build count (storage indices change only at builds).
    pub builds: u64,
}

fn bond_error(ids: [u64; 2], step: u64, reason: String) -> DemError {
    DemError::Bond {
        body_i: ids[0],
        body_j: ids[1],
        step,
        reason,
    }
}

/// The stones of a world with clumps, for the stone-level [`BondQuery`] (its docs): a
/// stone is a clump, or a free sphere on its own.
#[derive(Debug, Clone, Default)]
pub(crate) struct Stones {
    /// Stone of each body (storage order).
    pub of: Vec<u32>,
    /// Centre of mass of each stone, m.
    pub centre: Vec<Vector3<f64>>,
    /// Equivalent-sphere radius of each stone, m.
    pub radius: Vec<f64>,
}

/// Bond sites per bond: how many bonds join the same two stones. The sort's keys are
/// unique (they carry the bond index), so its parallel result is the serial one.
fn shared_sites(index: &[[u32; 2]], stones: &Stones) -> Vec<u32> {
    let key = |k: usize| {
        let [i, j] = index[k];
        let (a, b) = (stones.of[i as usize], stones.of[j as usize]);
        (u64::from(a.min(b)) << 32) | u64::from(a.max(b))
    };
    let mut keys: Vec<(u64, u32)> = (0..index.len())
        .into_par_iter()
        .with_min_len(crate::split::len(CHUNK))
        .map(|k| (key(k), k as u32))
        .collect();
    keys.par_sort_unstable();
    let mut shared = vec![1u32; index.len()];
    let mut a = 0;
    while a < keys.len() {
        let mut e = a + 1;
        while e < keys.len() && keys[e].0 == keys[a].0 {
            e += 1;
        }
        for &(_, k) in &keys[a..e] {
            shared[k as usize] = (e - a) as u32;
        }
        a = e;
    }
    shared
}

/// Rebuilds storage indices, the storage-key order, the per-body entries and the bond
/// of each listed pair, when the body storage or the list changed (a build) or the set
/// did. The world calls it at every list build, so that the critical-step bound that
/// follows the build reads the fresh index. The lookups, the sort and the pair map run
/// in parallel; the sort's keys are unique (one bond per pair), so its result does not
/// depend on the thread count.
pub(crate) fn refresh(
    set: &mut BondSet,
    bodies: &BodySet,
    contacts: &ContactList,
    clock: &Clock,
) -> Result<()> {
    if set.cache.valid
        && set.cache.built_at == clock.builds
        && set.cache.pair_bond.len() == contacts.pairs.len()
    {
        return Ok(());
    }
    if set.cache.retired_at.is_some_and(|b| b != clock.builds) {
        set.retire_and_restore(bodies, contacts);
    }
    set.cache.retired_at = Some(clock.builds);
    let n = bodies.len();
    let per_item = crate::split::len(CHUNK);
    let mut index = std::mem::take(&mut set.cache.index);
    set.ids
        .par_iter()
        .with_min_len(per_item)
        .map(
            |&ids| match (bodies.index_of(ids[0]), bodies.index_of(ids[1])) {
                (Some(i), Some(j)) => [i as u32, j as u32],
                _ => [u32::MAX; 2],
            },
        )
        .collect_into_vec(&mut index);
    if let Some(k) = index.iter().position(|p| p[0] == u32::MAX) {
        return Err(bond_error(
            set.ids[k],
            clock.step,
            "a bonded body is not in the body set".into(),
        ));
    }
    let key = |p: &[u32; 2]| (p[0].min(p[1]), p[0].max(p[1]));
    let mut order = std::mem::take(&mut set.cache.order);
    order.clear();
    order.extend(0..index.len() as u32);
    order.par_sort_unstable_by_key(|&k| key(&index[k as usize]));
    let mut pair_bond = std::mem::take(&mut set.cache.pair_bond);
    contacts
        .pairs
        .par_iter()
        .with_min_len(crate::split::len(PAIRS))
        .map(|pair| {
            let p = key(pair);
            let c = order.partition_point(|&o| key(&index[o as usize]) < p);
            if c < order.len() && key(&index[order[c] as usize]) == p {
                order[c]
            } else {
                NO_BOND
            }
        })
        .collect_into_vec(&mut pair_bond);
    let mut start = std::mem::take(&mut set.cache.start);
    start.clear();
    start.resize(n + 1, 0);
    for &[i, j] in &index {
        start[i as usize + 1] += 1;
        start[j as usize + 1] += 1;
    }
    for k in 0..n {
        start[k + 1] += start[k];
    }
    let mut fill = start.clone();
    let mut entries = std::mem::take(&mut set.cache.entries);
    entries.clear();
    entries.resize(2 * index.len(), 0);
    for (k, &[i, j]) in index.iter().enumerate() {
        entries[fill[i as usize] as usize] = 2 * k as u32;
        fill[i as usize] += 1;
        entries[fill[j as usize] as usize] = 2 * k as u32 + 1;
        fill[j as usize] += 1;
    }
    let mut out = std::mem::take(&mut set.cache.out);
    out.resize(index.len(), BondForce::default());
    set.cache = Cache {
        valid: true,
        built_at: clock.builds,
        out,
        index,
        order,
        start,
        entries,
        seen: std::mem::take(&mut set.cache.seen),
        shared: std::mem::take(&mut set.cache.shared),
        shared_valid: set.cache.shared_valid,
        pair_bond,
        offers: std::mem::take(&mut set.cache.offers),
        scratch: std::mem::take(&mut set.cache.scratch),
        retired_at: set.cache.retired_at,
    };
    Ok(())
}

/// Touching contacts (body–body and body–wall) per body, storage order: the
/// coordination numbers the hook receives.
pub(crate) fn coordination(n: usize, contacts: &ContactList, walls: &ContactList) -> Vec<u32> {
    let mut c = vec![0u32; n];
    for (k, s) in contacts.state.iter().enumerate() {
        if s.overlap > 0.0 {
            let [i, j] = contacts.pairs[k];
            c[i as usize] += 1;
            c[j as usize] += 1;
        }
    }
    for (k, s) in walls.state.iter().enumerate() {
        if s.overlap > 0.0 {
            c[walls.pairs[k][0] as usize] += 1;
        }
    }
    c
}

struct Geometry {
    n: Vector3<f64>,
    dist: f64,
    gap: f64,
    a_i: f64,
    a_j: f64,
}

fn geometry<B: Branch>(branch: &B, bodies: &BodySet, i: usize, j: usize) -> Option<Geometry> {
    let d = branch.branch(bodies.position[j] - bodies.position[i]);
    let dist = d.norm();
    if !(dist > 0.0 && dist.is_finite()) {
        return None;
    }
    let gap = dist - bodies.radius[i] - bodies.radius[j];
    Some(Geometry {
        n: d / dist,
        dist,
        gap,
        a_i: bodies.radius[i] + 0.5 * gap,
        a_j: bodies.radius[j] + 0.5 * gap,
    })
}

/// Whether bodies `i` and `j` are surely farther apart than gap `g_max` (m): their
/// squared distance exceeds `(R_i + R_j + g_max)²` by a relative margin of 10⁻⁹, far
/// above the rounding of the gap `|x_j − x_i| − R_i − R_j` that [`geometry`] computes
/// (a few ulps of the distance), so that a pair passed over here is one whose computed
/// gap exceeds `g_max`: a rule with that largest gap refuses it. No square root, so the
/// formation pass skips most listed pairs (within the skin, not touching) for the cost
/// of a squared distance. False for non-finite positions (left to [`geometry`]).
#[inline]
fn beyond_gap<B: Branch>(branch: &B, bodies: &BodySet, i: usize, j: usize, g_max: f64) -> bool {
    let far = bodies.radius[i] + bodies.radius[j] + g_max;
    let d2 = branch
        .branch(bodies.position[j] - bodies.position[i])
        .norm_squared();
    far > 0.0 && d2 > far * far * (1.0 + 1.0e-9)
}

/// One cycle of bond work (see the module documentation). `coord` holds the touching
/// contacts per body (storage order; may be empty with fixed properties). `advance` is
/// false for the first force evaluation of a run (no motion has happened yet: zero
/// increments).
#[allow(clippy::too_many_arguments)]
pub(crate) fn run<B: Branch>(
    branch: &B,
    hooks: Option<&BondHooks>,
    bodies: &BodySet,
    contacts: &ContactList,
    set: &mut BondSet,
    coord: &[u32],
    stones: Option<&Stones>,
    clock: &Clock,
    advance: bool,
) -> Result<()> {
    let Some(hooks) = hooks else {
        if let Some(k) = set.bonds.iter().position(|b| b.is_intact()) {
            return Err(bond_error(
                set.ids[k],
                clock.step,
                "intact bonds exist but the parameters have no bond model \
                 (Params::with_bonds)"
                    .into(),
            ));
        }
        set.cache
            .out
            .iter_mut()
            .for_each(|o| *o = BondForce::default());
        return Ok(());
    };
    refresh(set, bodies, contacts, clock)?;
    if let Some(s) = stones
        && !set.cache.shared_valid
    {
        set.cache.shared = shared_sites(&set.cache.index, s);
        set.cache.shared_valid = true;
    }
    let fixed = hooks.fixed_properties().copied();
    if fixed.is_none() && coord.len() != bodies.len() {
        return Err(DemError::InvalidParameter {
            field: "bond.coordination",
            value: coord.len() as f64,
            reason: "one coordination number per body is needed for the bond model",
        });
    }
    let dt = clock.dt;
    let h = if advance { dt } else { 0.0 };
    let (vel, omega) = (&bodies.velocity, &bodies.angular_velocity);
    let ids = &set.ids;
    let index = &set.cache.index;
    let shared = &set.cache.shared;
    let per_item = crate::split::len(CHUNK);
    // Reduced, not collected: nothing is allocated per cycle. The counters are integer
    // sums and the error kept is the one of the smallest bond index, so the reduction's
    // shape (which depends on the thread count) does not change the result. The loop
    // runs inside the model's `with_cycle`, with the model it prepared for this cycle.
    let mut cycle_bonds = |model: &dyn BondModel| {
        set.bonds
            .par_chunks_mut(per_item)
            .zip(set.props.par_chunks_mut(per_item))
            .zip(set.memo.par_chunks_mut(per_item))
            .zip(set.dissipated.par_chunks_mut(per_item))
            .zip(set.armed.par_chunks_mut(per_item))
            .zip(set.cache.out.par_chunks_mut(per_item))
            .enumerate()
            .map(|(ci, (((((bonds, props), memos), diss), armed), outs))| {
                let mut counters = BondCounters::default();
                for (o, bond) in bonds.iter_mut().enumerate() {
                    let k = ci * per_item + o;
                    outs[o] = BondForce::default();
                    if !bond.is_intact() {
                        continue;
                    }
                    let [i, j] = index[k];
                    let (i, j) = (i as usize, j as usize);
                    let fail = |reason: String| Some((k, bond_error(ids[k], clock.step, reason)));
                    let Some(g) = geometry(branch, bodies, i, j) else {
                        return (counters, fail("coincident or non-finite centres".into()));
                    };
                    let n = g.n;
                    let v_c = (vel[j] - omega[j].cross(&n) * g.a_j)
                        - (vel[i] + omega[i].cross(&n) * g.a_i);
                    let delta = v_c * h;
                    let opening = delta.dot(&n);
                    let p = match fixed {
                        Some(p) => p,
                        None => {
                            let contact_point =
                                Point3::from(branch.place(bodies.position[i] + n * g.a_i));
                            let query = stone_query(
                                branch,
                                bodies,
                                stones,
                                (i, j),
                                &g,
                                contact_point,
                                coord,
                                shared.get(k).copied().unwrap_or(1),
                                clock.time,
                            );
                            match model.properties_memo(&query, &mut memos[o]) {
                                Ok(p) => p,
                                Err(e) => {
                                    return (
                                        counters,
                                        fail(format!("the bond model refused: {e}")),
                                    );
                                }
                            }
                        }
                    };
                    let inc = BondIncrement {
                        normal: n,
                        opening,
                        shear: delta - n * opening,
                        rotation: (omega[j] - omega[i]) * h,
                        frame_spin: 0.5 * (omega[i] + omega[j]).dot(&n) * h,
                        dt,
                    };
                    // The state before the update, for the energy a break releases: kept
                    // (a copy), its energy computed only if the bond breaks.
                    let (prior, prior_props) = (*bond.state(), props[o]);
                    let outcome = match bond.update(&p, &inc) {
                        Ok(out) => out,
                        Err(e) => return (counters, fail(e.to_string())),
                    };
                    let l = &outcome.load;
                    let finite = |v: &Vector3<f64>| v.iter().all(|c| c.is_finite());
                    if !(finite(&l.force_on_i) && finite(&l.moment_on_i)) {
                        return (counters, fail("non-finite bond force or moment".into()));
                    }
                    props[o] = Some(p);
                    if p.normal_viscosity > 0.0 && advance {
                        // Dashpot work over the step: η̄_nĀ·(Δδ_n)²/Δt.
                        let area = std::f64::consts::PI * p.radius * p.radius;
                        diss[o] += p.normal_viscosity * area * opening * opening / dt;
                    }
                    if outcome.broke.is_some() {
                        // The stored strain energy is released (to within one increment).
                        diss[o] += prior_props.map_or(0.0, |q| strain_energy_of(&prior, &q));
                        armed[o] = false;
                    } else {
                        let [t_i, t_j] = l.torques(&n, g.a_i, g.a_j);
                        outs[o] = BondForce {
                            force_a: l.force_on_i,
                            torque_a: t_i,
                            torque_b: t_j,
                        };
                    }
                    counters.record(&outcome);
                }
                (counters, None)
            })
            .reduce(
                || (BondCounters::default(), None),
                |(mut a, ea), (b, eb)| {
                    a.add(&b);
                    let e = match (ea, eb) {
                        (Some(x), Some(y)) => Some(if y.0 < x.0 { y } else { x }),
                        (x, y) => x.or(y),
                    };
                    (a, e)
                },
            )
    };
    let (mut result, mut calls) = (None, 0u32);
    let model = hooks.model();
    model.with_cycle(clock.time, &mut |prepared| {
        calls += 1;
        if result.is_none() {
            result = Some(cycle_bonds(prepared.unwrap_or(model)));
        }
    });
    let (Some((mut counters, first)), 1) = (result, calls) else {
        return Err(DemError::InvalidParameter {
            field: "bond.model",
            value: f64::from(calls),
            reason: "BondModel::with_cycle must run the cycle exactly once",
        });
    };
    if let Some((_, e)) = first {
        return Err(e);
    }
    form(branch, hooks, bodies, contacts, set, clock, &mut counters)?;
    counters.intact = set.intact() as u64;
    set.last = counters;
    let intact = counters.intact;
    set.total.add(&BondCounters {
        intact: 0,
        ..counters
    });
    set.total.intact = intact;
    Ok(())
}

/// What formation found for one listed pair without an intact bond.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Offer {
    /// The pair's bond `k` is broken; whether the rule would form one now, and the
    /// frame normal (from the smaller global id to the larger).
    Broken {
        k: u32,
        forms: bool,
        normal: Vector3<f64>,
    },
    /// The pair (listed as `contact`) has never been bonded and the rule forms a bond:
    /// its key and normal.
    New {
        key: [u64; 2],
        normal: Vector3<f64>,
        contact: u32,
    },
}

/// Listed pairs per parallel work item of formation.
const PAIRS: usize = crate::split::CONTACTS;

/// Formation and re-gluing along the contact list: the rule is asked about every
/// listed pair without an intact bond in parallel (each pair alone, its bond read from
/// [`Cache::pair_bond`], built with the list), into one kept buffer per work item; the
/// offers are then applied in list order, so the result does not depend on the thread
/// count.
#[allow(clippy::too_many_arguments)]
fn form<B: Branch>(
    branch: &B,
    hooks: &BondHooks,
    bodies: &BodySet,
    contacts: &ContactList,
    set: &mut BondSet,
    clock: &Clock,
    counters: &mut BondCounters,
) -> Result<()> {
    let rule = hooks.rule();
    let rule_bounded = rule.max_gap().is_some();
    let reach = rule.max_gap().filter(|g| g.is_finite());
    let (pair_bond, bonds) = (&set.cache.pair_bond, &set.bonds);
    let per_item = crate::split::len(PAIRS);
    let mut offers = std::mem::take(&mut set.cache.offers);
    offers.resize_with(contacts.pairs.len().div_ceil(per_item), Vec::new);
    contacts
        .pairs
        .par_chunks(per_item)
        .zip(pair_bond.par_chunks(per_item))
        .zip(offers.par_iter_mut())
        .enumerate()
        .for_each(|(chunk, ((pairs, slots), buf))| {
            buf.clear();
            let first = chunk * per_item;
            let listed = pairs.iter().zip(slots).enumerate();
            buf.extend(listed.filter_map(|(o, (pair, &slot))| {
                let (i, j) = (pair[0] as usize, pair[1] as usize);
                let bonded = (slot != NO_BOND).then_some(slot);
                if bonded.is_some_and(|k| bonds[k as usize].is_intact()) {
                    return None;
                }
                if bodies.flags[i].ghost || bodies.flags[j].ghost {
                    return None;
                }
                if let Some(g_max) = reach
                    && beyond_gap(branch, bodies, i, j, g_max)
                {
                    // The rule cannot form a bond this far apart: no frame is needed.
                    return bonded.map(|k| Offer::Broken {
                        k,
                        forms: false,
                        normal: Vector3::zeros(),
                    });
                }
                // Coincident centres: no frame, nothing offered.
                let g = geometry(branch, bodies, i, j)?;
                let query = FormationQuery {
                    gap: g.gap,
                    contact_point: Point3::from(branch.place(bodies.position[i] + g.n * g.a_i)),
                    was_bonded: bonded.is_some(),
                    time: clock.time,
                };
                let forms = rule.forms(&query);
                let (ida, idb) = (bodies.id[i], bodies.id[j]);
                let normal = if ida < idb { g.n } else { -g.n };
                match bonded {
                    Some(k) => Some(Offer::Broken { k, forms, normal }),
                    None if forms => Some(Offer::New {
                        key: [ida.min(idb), ida.max(idb)],
                        normal,
                        contact: (first + o) as u32,
                    }),
                    None => None,
                }
            }));
        });
    let mut seen = std::mem::take(&mut set.cache.seen);
    seen.clear();
    seen.resize(set.len(), false);
    let mut fresh = Vec::new();
    for &offer in offers.iter().flatten() {
        match offer {
            Offer::Broken { k, forms, normal } => {
                let k = k as usize;
                seen[k] = true;
                if !set.armed[k] {
                    set.armed[k] = !forms;
                } else if forms {
                    set.bonds[k]
                        .reform(&normal)
                        .map_err(|e| bond_error(set.ids[k], clock.step, e.to_string()))?;
                    set.armed[k] = false;
                    counters.record_reglue();
                }
            }
            Offer::New {
                key,
                normal,
                contact,
            } => {
                let bond = ParallelBond::new(&normal)
                    .map_err(|e| bond_error(key, clock.step, e.to_string()))?;
                fresh.push(Formed {
                    key,
                    bond,
                    pair: contacts.pairs[contact as usize],
                    contact,
                });
            }
        }
    }
    if rule_bounded {
        // A broken bond whose pair is unlisted is beyond the list's reach (skin + g_s),
        // hence beyond `g_s`.
        set.armed
            .par_iter_mut()
            .zip(seen.par_iter())
            .zip(set.bonds.par_iter())
            .with_min_len(crate::split::len(CHUNK))
            .for_each(|((armed, &seen), bond)| {
                if !seen && !bond.is_intact() {
                    *armed = true;
                }
            });
    }
    set.cache.seen = seen;
    set.cache.offers = offers;
    counters.formed += fresh.len() as u64;
    set.insert_formed(fresh);
    if !set.cache.valid {
        refresh(set, bodies, contacts, clock)?;
    }
    Ok(())
}

/// The [`BondQuery`] of the bond between bodies `i` and `j`: at the stone level when
/// the world has clumps (the query's docs), else the two spheres'.
#[allow(clippy::too_many_arguments)]
#[inline]
fn stone_query<B: Branch>(
    branch: &B,
    bodies: &BodySet,
    stones: Option<&Stones>,
    (i, j): (usize, usize),
    g: &Geometry,
    contact_point: Point3<f64>,
    coord: &[u32],
    shared: u32,
    time: f64,
) -> BondQuery {
    let (bond_length, equivalent_radius) = match stones {
        Some(s) => {
            let (a, b) = (s.of[i] as usize, s.of[j] as usize);
            (
                branch.branch(s.centre[b] - s.centre[a]).norm(),
                [s.radius[a], s.radius[b]],
            )
        }
        None => (g.dist, [bodies.radius[i], bodies.radius[j]]),
    };
    BondQuery {
        contact_point,
        bond_length,
        coordination: [coord[i], coord[j]],
        equivalent_radius,
        shared: shared.max(1),
        time,
    }
}

/// Bonds every listed pair the rule accepts (specimen set-up), with zero force, and
/// evaluates the model once for each new bond so that the critical step sees it.
/// Returns how many bonds were made.
#[allow(clippy::too_many_arguments)]
pub(crate) fn bond_all<B: Branch>(
    branch: &B,
    hooks: &BondHooks,
    bodies: &BodySet,
    pairs: &[[u32; 2]],
    coord: &[u32],
    stones: Option<&Stones>,
    set: &mut BondSet,
    clock: &Clock,
) -> Result<usize> {
    let rule = hooks.rule();
    let mut fresh = Vec::new();
    let mut props = Vec::new();
    for &[i, j] in pairs {
        let (i, j) = (i as usize, j as usize);
        let (ida, idb) = (bodies.id[i], bodies.id[j]);
        let key = [ida.min(idb), ida.max(idb)];
        if set.ids.binary_search(&key).is_ok() {
            continue;
        }
        let Some(g) = geometry(branch, bodies, i, j) else {
            continue;
        };
        let contact_point = Point3::from(branch.place(bodies.position[i] + g.n * g.a_i));
        let q = FormationQuery {
            gap: g.gap,
            contact_point,
            was_bonded: false,
            time: clock.time,
        };
        if !rule.forms(&q) {
            continue;
        }
        // Bond sites are not known before the set is made: counted after insertion.
        let mut memo = BondMemo::EMPTY;
        let p = hooks
            .model()
            .properties_memo(
                &stone_query(
                    branch,
                    bodies,
                    stones,
                    (i, j),
                    &g,
                    contact_point,
                    coord,
                    1,
                    clock.time,
                ),
                &mut memo,
            )
            .and_then(|p| p.check().map(|()| p))
            .map_err(|e| bond_error(key, clock.step, format!("the bond model refused: {e}")))?;
        let normal = if ida < idb { g.n } else { -g.n };
        let bond =
            ParallelBond::new(&normal).map_err(|e| bond_error(key, clock.step, e.to_string()))?;
        fresh.push((key, bond));
        props.push((key, p, memo));
    }
    let made = fresh.len();
    set.insert_sorted(fresh);
    for (key, p, memo) in props {
        if let Ok(k) = set.ids.binary_search(&key) {
            set.props[k] = Some(p);
            set.memo[k] = memo;
        }
    }
    Ok(made)
}

#[cfg(test)]
mod tests {
    use super::{beyond_gap, geometry};
    use crate::bond::{BondFormationRule, FormationQuery, GapRule};
    use crate::periodic::Open;
    use crate::{BodyBuilder, BodySet, Material, MaterialTable};
    use nalgebra::{Point3, Vector3};

    /// The formation pass's cheap test never passes over a pair the rule would bond:
    /// pairs of radii from 0.1 mm to 10 mm at gaps within a few ulps of the rule's `g_s`
    /// (and at `g_s` ± 10⁻⁹ of the distance and beyond), along skewed directions, with
    /// `g_s` negative, zero and positive. For each, a pair passed over must have a
    /// computed gap above `g_s` (the rule refuses it), and a pair 10⁻⁶ of its distance
    /// beyond the gap must be passed over (the test skips work at all).
    #[test]
    fn a_pair_passed_over_is_one_the_rule_refuses() {
        let m = Material::new(1.0e7, 0.3, 2500.0).unwrap();
        let materials = MaterialTable::new(vec![m]).unwrap();
        let (mut checked, mut skipped) = (0, 0);
        for &g_s in &[-1.0e-5, 0.0, 1.0e-6, 3.0e-4] {
            let rule = GapRule::new(g_s).unwrap();
            for (a, &(ri, rj)) in [(1.0e-4, 1.0e-4), (1.0e-3, 7.3e-3), (1.0e-2, 2.0e-3)]
                .iter()
                .enumerate()
            {
                let dir = Vector3::new(1.0, 0.37 * a as f64, -0.21).normalize();
                let target = ri + rj + g_s;
                for rel in [-1.0e-6, -3.0e-16, 0.0, 2.0e-16, 5.0e-16, 1.0e-9, 1.0e-6] {
                    for ulps in -4i64..=4 {
                        let dist = f64::from_bits(
                            (target * (1.0 + rel)).to_bits().wrapping_add(ulps as u64),
                        );
                        let mut b = BodySet::new();
                        let xi = Point3::new(0.013, -0.2, 0.07);
                        b.insert(BodyBuilder::sphere(ri).position(xi), &materials)
                            .unwrap();
                        b.insert(
                            BodyBuilder::sphere(rj).position(Point3::from(xi.coords + dir * dist)),
                            &materials,
                        )
                        .unwrap();
                        let g = geometry(&Open, &b, 0, 1).unwrap();
                        let forms = rule.forms(&FormationQuery {
                            gap: g.gap,
                            contact_point: xi,
                            was_bonded: false,
                            time: 0.0,
                        });
                        if beyond_gap(&Open, &b, 0, 1, g_s) {
                            assert!(!forms, "passed over at gap {} ≤ g_s {g_s}", g.gap);
                            skipped += 1;
                        } else if rel >= 1.0e-6 {
                            panic!("not passed over 1e-6 beyond the gap (g_s {g_s})");
                        }
                        checked += 1;
                    }
                }
            }
        }
        assert!(skipped > 0 && skipped < checked, "{skipped} of {checked}");
    }
}
