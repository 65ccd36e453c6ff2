//! The bonds of a run ([`BondSet`]) and the hooks that drive them ([`BondHooks`]).
//!
//! Bonds are keyed by the pair of **global** body ids `(a, b)`, `a < b`, and kept sorted
//! by that key, so their order (and the order in which each body sums its bond forces)
//! does not depend on storage order, spatial sorting or thread count. A bond is
//! independent of the contact list: a bonded pair that leaves the Verlet list keeps its
//! bond, which goes on acting while it is intact. The frame normal of a bond points from
//! body `a` (the smaller id) to body `b`; forces and moments of its state are those on
//! body `a`. Walls are never bonded.

use super::{
    BondBreak, BondCounters, BondFormationRule, BondMemo, BondModel, BondProperties,
    ConstantBondModel, ParallelBond,
};
use crate::body::BodySet;
use crate::error::Result;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::sync::Arc;

/// The bond model (per-cycle property hook) and formation rule of a run, held by
/// [`crate::Params::with_bonds`]. Not saved in checkpoints: like the contact law, they
/// are parameters of the run, supplied again on restart.
#[derive(Clone)]
pub struct BondHooks {
    model: Arc<dyn BondModel>,
    rule: Arc<dyn BondFormationRule>,
    fixed: Option<BondProperties>,
}

impl BondHooks {
    /// Hooks from a bond model and a formation rule.
    pub fn new(model: Arc<dyn BondModel>, rule: Arc<dyn BondFormationRule>) -> BondHooks {
        BondHooks {
            model,
            rule,
            fixed: None,
        }
    }

    /// Bonds with fixed `properties` (checked here): the engine skips the per-bond
    /// hook call (and the coordination count it needs). The reference against which
    /// the cost of the hook is measured.
    pub fn fixed(
        properties: BondProperties,
        rule: Arc<dyn BondFormationRule>,
    ) -> Result<BondHooks> {
        Ok(BondHooks {
            model: Arc::new(ConstantBondModel::new(properties)?),
            rule,
            fixed: Some(properties),
        })
    }

    /// The fixed properties, when the hooks were made by [`BondHooks::fixed`].
    pub fn fixed_properties(&self) -> Option<&BondProperties> {
        self.fixed.as_ref()
    }

    /// The per-cycle bond model.
    pub fn model(&self) -> &dyn BondModel {
        &*self.model
    }

    /// The formation (re-gluing) rule.
    pub fn rule(&self) -> &dyn BondFormationRule {
        &*self.rule
    }
}

impl fmt::Debug for BondHooks {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("BondHooks")
            .field("max_gap", &self.rule.max_gap())
            .finish_non_exhaustive()
    }
}

impl PartialEq for BondHooks {
    /// Equal when both hooks are the same objects.
    fn eq(&self, other: &BondHooks) -> bool {
        Arc::ptr_eq(&self.model, &other.model)
            && Arc::ptr_eq(&self.rule, &other.rule)
            && self.fixed == other.fixed
    }
}

/// What one bond exerts this cycle: force on body `a`, torques on `a` and `b`.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct BondForce {
    pub force_a: Vector3<f64>,
    pub torque_a: Vector3<f64>,
    pub torque_b: Vector3<f64>,
}

/// Derived data rebuilt after list rebuilds, set changes and loading (not saved).
#[derive(Debug, Clone, Default)]
pub(crate) struct Cache {
    /// Whether the cache matches the set and the body storage of `built_at`.
    pub valid: bool,
    /// The contact-list build count the storage indices belong to.
    pub built_at: u64,
    /// Storage indices `[a, b]` of each bond.
    pub index: Vec<[u32; 2]>,
    /// Bond indices sorted by storage key `(min, max)`, for the walk along the contact list.
    pub order: Vec<u32>,
    /// Per-body bond entries (`2k` for side `a`, `2k + 1` for side `b`), bond order.
    pub start: Vec<u32>,
    pub entries: Vec<u32>,
    /// This cycle's loads, one per bond.
    pub out: Vec<BondForce>,
    /// Which bonds' pairs were listed this cycle (formation), reused every cycle.
    pub seen: Vec<bool>,
    /// Bond sites between the same two stones, per bond (empty without clumps).
    pub shared: Vec<u32>,
    /// Whether `shared` matches the set (it depends on the bonds and the stones, not on
    /// the storage order, so list builds keep it; new bonds do not).
    pub shared_valid: bool,
    /// The bond of each listed body pair (contact-list order), [`NO_BOND`] for none:
    /// formation reads it instead of searching the bonds for every pair every cycle.
    pub pair_bond: Vec<u32>,
    /// Formation's offers, one buffer per work item, kept between cycles so that a
    /// cycle in steady state allocates nothing.
    pub offers: Vec<Vec<super::cycle::Offer>>,
    /// The stage's per-cycle inputs (stones, coordination numbers), kept between
    /// cycles for the same reason; filled by the world's bond stage.
    pub scratch: Scratch,
    /// The list build of the last retirement pass (`None` before the first refresh of
    /// a run or of a loaded world: that refresh retires nothing, so a run resumed from
    /// a checkpoint retires at the same builds as one never interrupted).
    pub retired_at: Option<u64>,
}

/// The bond stage's per-cycle buffers ([`Cache::scratch`]).
#[derive(Debug, Clone, Default)]
pub(crate) struct Scratch {
    /// The stones of a world with clumps (unused without).
    pub stones: super::cycle::Stones,
    /// Distinct touching neighbours (stones, walls, a mesh) per stone.
    pub per_stone: Vec<u32>,
    /// Coordination number per body (storage order).
    pub coord: Vec<u32>,
}

/// A bond formation made this cycle: its key, its (zero) state, and the storage pair
/// and list slot of its pair.
pub(crate) struct Formed {
    pub key: [u64; 2],
    pub bond: ParallelBond,
    pub pair: [u32; 2],
    pub contact: u32,
}

/// Inserts each `(position, value)` of `at` (sorted by position; equal positions keep
/// their order) before the old element at that position, moving each old run once.
fn insert_at<T: Copy>(v: &mut Vec<T>, at: &[(usize, T)]) {
    let Some(&(_, fill)) = at.first() else {
        return;
    };
    let old = v.len();
    v.resize(old + at.len(), fill);
    let (mut src_end, mut dst_end) = (old, old + at.len());
    for &(p, x) in at.iter().rev() {
        let run = src_end - p;
        v.copy_within(p..src_end, dst_end - run);
        dst_end -= run + 1;
        v[dst_end] = x;
        src_end = p;
    }
}

/// One bond to merge into the set ([`BondSet::insert_entries`]).
struct Entry {
    key: [u64; 2],
    bond: ParallelBond,
    props: Option<BondProperties>,
    memo: BondMemo,
    armed: bool,
    dissipated: f64,
}

/// [`Cache::pair_bond`] of a listed pair without a bond.
pub(crate) const NO_BOND: u32 = u32::MAX;

/// A broken bond whose pair has left the contact list, kept as its key, the frame
/// normal it broke in and how it broke: all a broken bond holds (its state is zero in
/// that frame), so that it is restored bit for bit when its pair is listed again.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct Retired {
    pub key: [u64; 2],
    pub normal: Vector3<f64>,
    pub broke: BondBreak,
}

/// The indices of the `retired` records whose pairs `contacts` lists, in no set order.
/// `by_records`: each record looks its two bodies up by id and its pair up in the
/// (sorted) list, `O(R log P)`; else each listed pair looks its ids up in the records
/// (sorted by key), `O(P log R)`. Both give the same set; the caller walks the shorter
/// list, so a few retired bonds do not cost a pass over every listed pair at each build.
pub(crate) fn restorable(
    retired: &[Retired],
    bodies: &BodySet,
    contacts: &crate::contact::ContactList,
    by_records: bool,
) -> Vec<usize> {
    use rayon::prelude::*;
    if retired.is_empty() || contacts.pairs.is_empty() {
        return Vec::new();
    }
    if by_records {
        return retired
            .par_iter()
            .with_min_len(crate::split::len(crate::split::BONDS))
            .enumerate()
            .filter_map(|(r, rec)| {
                let i = bodies.index_of(rec.key[0])?;
                let j = bodies.index_of(rec.key[1])?;
                let pair = [i.min(j) as u32, i.max(j) as u32];
                contacts.pairs.binary_search(&pair).ok().map(|_| r)
            })
            .collect();
    }
    contacts
        .pairs
        .par_iter()
        .with_min_len(crate::split::len(crate::split::CONTACTS))
        .filter_map(|&[i, j]| {
            let (a, b) = (bodies.id[i as usize], bodies.id[j as usize]);
            retired
                .binary_search_by_key(&[a.min(b), a.max(b)], |r| r.key)
                .ok()
        })
        .collect()
}

/// Every bond of a run, intact or broken, with the step counters.
///
/// **Retired bonds.** At each list build a broken bond that is armed (its pair has been
/// seen apart since it broke, so the rule would re-glue it at the next contact) and
/// whose pair the new list does not hold is *retired*: removed from the bond arrays and
/// kept as a record (its key, the frame normal it broke in and how it broke), its dissipated energy moved to the set's total. The
/// bond loops, the per-body index and the critical-step bound then no longer walk the
/// bonds of pairs that have come apart for good. When a retired pair is listed again
/// (at a later build) it is restored as the broken, armed bond it was, before anything
/// reads it, so the formation rule sees it as a pair bonded before and re-gluing counts
/// it as such: a run with retirement makes the same bonds, forces and counters as one
/// without. What is not kept: the properties of the bond's last update
/// ([`BondSet::properties`] of a restored bond is `None` until it re-glues and updates).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct BondSet {
    pub(crate) ids: Vec<[u64; 2]>,
    pub(crate) bonds: Vec<ParallelBond>,
    /// The properties of each bond's last update (`None` before its first).
    pub(crate) props: Vec<Option<BondProperties>>,
    /// The bond model's record at each bond ([`BondMemo`]; empty in a checkpoint of a
    /// build before it, filled at load).
    #[serde(default)]
    pub(crate) memo: Vec<BondMemo>,
    /// A broken bond may re-glue only once its pair has been seen outside the
    /// formation rule since it broke (the gap must *fall* to `g_s`).
    pub(crate) armed: Vec<bool>,
    /// Energy dissipated by each bond's dashpot and released when it broke, J.
    pub(crate) dissipated: Vec<f64>,
    pub(crate) last: BondCounters,
    pub(crate) total: BondCounters,
    /// The retired bonds, sorted by key (no key is both here and in `ids`).
    #[serde(default)]
    pub(crate) retired: Vec<Retired>,
    /// Energy dissipated and released by the retired bonds, J.
    #[serde(default)]
    pub(crate) retired_dissipated: f64,
    #[serde(skip)]
    pub(crate) cache: Cache,
}

impl BondSet {
    /// Number of bonds held: the intact ones and the broken ones whose pair is still
    /// listed (or was at the last list build); the retired ones are counted by
    /// [`BondSet::retired`].
    pub fn len(&self) -> usize {
        self.ids.len()
    }

    /// Whether no pair was ever bonded.
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty() && self.retired.is_empty()
    }

    /// Number of retired bonds: broken, their pairs apart beyond the contact list's
    /// reach (the type's docs).
    pub fn retired(&self) -> usize {
        self.retired.len()
    }

    /// Number of intact bonds.
    pub fn intact(&self) -> usize {
        use rayon::prelude::*;
        self.bonds
            .par_iter()
            .with_min_len(crate::split::len(crate::split::BONDS))
            .filter(|b| b.is_intact())
            .count()
    }

    /// The bond between global ids `a` and `b` (either order), intact or broken (`None`
    /// for a retired one). Its normal points from the smaller id to the larger, and its
    /// forces are those on the body of the smaller id.
    pub fn get(&self, a: u64, b: u64) -> Option<&ParallelBond> {
        let key = [a.min(b), a.max(b)];
        self.ids.binary_search(&key).ok().map(|k| &self.bonds[k])
    }

    /// Every bond with its global-id pair (smaller id first), in key order.
    pub fn iter(&self) -> impl Iterator<Item = ([u64; 2], &ParallelBond)> {
        self.ids.iter().copied().zip(&self.bonds)
    }

    /// The properties the bond `k` (key order) was last updated with.
    pub fn properties(&self, k: usize) -> Option<&BondProperties> {
        self.props.get(k).and_then(|p| p.as_ref())
    }

    /// The bond model's record at bond `k` (key order) after its last update
    /// ([`BondMemo`]).
    pub fn memo(&self, k: usize) -> Option<&BondMemo> {
        self.memo.get(k)
    }

    /// Fills the memos of a set decoded from a checkpoint written before they existed
    /// (all empty: the model starts afresh at each bond).
    pub(crate) fn fill_memos(&mut self) {
        if self.memo.is_empty() {
            self.memo = vec![BondMemo::EMPTY; self.ids.len()];
        }
    }

    /// The counters of the last step (intact at its end; breaks, re-gluings and new
    /// bonds during it).
    pub fn counters(&self) -> BondCounters {
        self.last
    }

    /// Counters summed over the run (`intact` is that of the last step).
    pub fn totals(&self) -> BondCounters {
        self.total
    }

    /// Strain energy of the intact bonds with their last properties, J:
    /// `F̄_n²/(2k̄_nĀ) + |F̄_s|²/(2k̄_sĀ) + M̄_t²/(2k̄_sJ̄) + |M̄_b|²/(2k̄_nĪ)`.
    pub fn strain_energy(&self) -> f64 {
        self.bonds
            .iter()
            .zip(&self.props)
            .filter(|(b, _)| b.is_intact())
            .filter_map(|(b, p)| p.as_ref().map(|p| strain_energy(b, p)))
            .sum()
    }

    /// Energy dissipated by bond dashpots and released by breaking bonds, J.
    pub fn dissipated(&self) -> f64 {
        self.dissipated.iter().sum::<f64>() + self.retired_dissipated
    }

    /// Retires the broken, armed bonds whose pairs `contacts` (this build's list) does
    /// not hold, and restores the retired ones whose pairs it holds (the type's docs).
    /// Returns whether the set changed. In parallel over the bonds, and over the shorter
    /// of the retired records and the listed pairs ([`restorable`]);
    /// the records are applied in key order, so the result does not depend on the
    /// thread count.
    pub(crate) fn retire_and_restore(
        &mut self,
        bodies: &BodySet,
        contacts: &crate::contact::ContactList,
    ) -> bool {
        use rayon::prelude::*;
        let min = crate::split::len(crate::split::BONDS);
        let (ids, bonds, armed) = (&self.ids, &self.bonds, &self.armed);
        let listed = |k: usize| match (bodies.index_of(ids[k][0]), bodies.index_of(ids[k][1])) {
            (Some(i), Some(j)) => {
                let key = [i.min(j) as u32, i.max(j) as u32];
                contacts.pairs.binary_search(&key).is_ok()
            }
            // A bonded body not in the set: left for the index refresh to report.
            _ => true,
        };
        let retiring: Vec<usize> = (0..ids.len())
            .into_par_iter()
            .with_min_len(min)
            .filter(|&k| !bonds[k].is_intact() && armed[k] && !listed(k))
            .collect();
        let by_records = self.retired.len() < contacts.pairs.len();
        let mut restoring = restorable(&self.retired, bodies, contacts, by_records);
        if retiring.is_empty() && restoring.is_empty() {
            return false;
        }
        restoring.sort_unstable();
        let back: Vec<Retired> = restoring.iter().map(|&r| self.retired[r]).collect();
        let mut out = vec![false; self.retired.len()];
        for &r in &restoring {
            out[r] = true;
        }
        let mut gone = out.iter();
        self.retired
            .retain(|_| !gone.next().copied().unwrap_or(false));
        let mut keep = vec![true; self.ids.len()];
        for &k in &retiring {
            keep[k] = false;
            self.retired_dissipated += self.dissipated[k];
            if let Some(broke) = self.bonds[k].broken() {
                self.retired.push(Retired {
                    key: self.ids[k],
                    normal: self.bonds[k].state().frame_normal(),
                    broke,
                });
            }
        }
        // Keys are unique: the sort's order is the only one.
        self.retired.sort_unstable_by_key(|r| r.key);
        fn retain_kept<T>(v: &mut Vec<T>, keep: &[bool]) {
            let mut it = keep.iter();
            v.retain(|_| it.next().copied().unwrap_or(true));
        }
        retain_kept(&mut self.ids, &keep);
        retain_kept(&mut self.bonds, &keep);
        retain_kept(&mut self.props, &keep);
        retain_kept(&mut self.memo, &keep);
        retain_kept(&mut self.armed, &keep);
        retain_kept(&mut self.dissipated, &keep);
        self.cache.out.clear();
        self.insert_entries(
            back.into_iter()
                .map(|r| Entry {
                    key: r.key,
                    bond: ParallelBond::broken_in(r.normal, r.broke),
                    props: None,
                    memo: BondMemo::EMPTY,
                    armed: true,
                    dissipated: 0.0,
                })
                .collect(),
        );
        self.cache.valid = false;
        self.cache.shared_valid = false;
        true
    }

    /// Inserts new intact bonds (distinct keys, none present) with zero force.
    pub(crate) fn insert_sorted(&mut self, fresh: Vec<([u64; 2], ParallelBond)>) {
        self.insert_entries(
            fresh
                .into_iter()
                .map(|(key, bond)| Entry {
                    key,
                    bond,
                    props: None,
                    memo: BondMemo::EMPTY,
                    armed: false,
                    dissipated: 0.0,
                })
                .collect(),
        );
    }

    /// Inserts the bonds formation made this cycle (distinct keys, none present), and
    /// brings the cache up to date in place when it was current: the storage indices,
    /// the storage-key order, the bond of each listed pair and the per-body entries of
    /// the old bonds are renumbered (an old bond `k` moves to `k + s(k)`, `s(k)` the new
    /// keys below its key) and the new ones merged in where a full refresh would put
    /// them, so that the cycle does not redo the lookups, the sort and the pair search
    /// of the whole set (`a_formation_cycle_keeps_the_cache_a_refresh_would_build`
    /// checks the two agree). In parallel where the work grows with the set.
    pub(crate) fn insert_formed(&mut self, mut fresh: Vec<Formed>) {
        use rayon::prelude::*;
        if fresh.is_empty() {
            return;
        }
        fresh.sort_by_key(|f| f.key);
        let c = &self.cache;
        let current = c.valid
            && c.index.len() == self.ids.len()
            && c.order.len() == self.ids.len()
            && c.entries.len() == 2 * self.ids.len()
            && fresh
                .iter()
                .all(|f| (f.contact as usize) < c.pair_bond.len());
        // Where each new key goes among the old ones, and its index in the new set.
        let at: Vec<usize> = fresh
            .iter()
            .map(|f| self.ids.partition_point(|k| *k < f.key))
            .collect();
        let new_index: Vec<u32> = at
            .iter()
            .enumerate()
            .map(|(e, &a)| (a + e) as u32)
            .collect();
        let pairs: Vec<[u32; 2]> = fresh.iter().map(|f| f.pair).collect();
        let contacts: Vec<u32> = fresh.iter().map(|f| f.contact).collect();
        let mut cache = std::mem::take(&mut self.cache);
        // This cycle's loads go through the merge with their bonds, at the positions
        // found above (the keys are sorted).
        self.cache.out = std::mem::take(&mut cache.out);
        let entries: Vec<Entry> = fresh
            .into_iter()
            .map(|f| Entry {
                key: f.key,
                bond: f.bond,
                props: None,
                memo: BondMemo::EMPTY,
                armed: false,
                dissipated: 0.0,
            })
            .collect();
        self.insert_entries_at(&entries, &at);
        cache.out = std::mem::take(&mut self.cache.out);
        cache.shared_valid = false;
        if !current {
            cache.valid = false;
            self.cache = cache;
            return;
        }
        let min = crate::split::len(crate::split::BONDS);
        // Old bond k is now k + (new keys before it).
        let renumber = |k: u32| k + at.partition_point(|&a| a <= k as usize) as u32;
        // Storage indices: the old ones with the new ones inserted at their keys.
        insert_at(
            &mut cache.index,
            &at.iter()
                .zip(&pairs)
                .map(|(&a, &p)| (a, p))
                .collect::<Vec<_>>(),
        );
        // Storage-key order: renumbered, then the new bonds merged in by storage key.
        let skey = |p: &[u32; 2]| (p[0].min(p[1]), p[0].max(p[1]));
        cache
            .order
            .par_iter_mut()
            .with_min_len(min)
            .for_each(|o| *o = renumber(*o));
        let index = &cache.index;
        let mut into_order: Vec<(usize, (u32, u32), u32)> = new_index
            .iter()
            .zip(&pairs)
            .map(|(&q, p)| {
                let key = skey(p);
                let pos = cache
                    .order
                    .partition_point(|&o| skey(&index[o as usize]) < key);
                (pos, key, q)
            })
            .collect();
        into_order.sort_unstable();
        insert_at(
            &mut cache.order,
            &into_order
                .iter()
                .map(|&(pos, _, q)| (pos, q))
                .collect::<Vec<_>>(),
        );
        // The bond of each listed pair.
        cache
            .pair_bond
            .par_iter_mut()
            .with_min_len(crate::split::len(crate::split::CONTACTS))
            .for_each(|b| {
                if *b != NO_BOND {
                    *b = renumber(*b);
                }
            });
        for (&c, &q) in contacts.iter().zip(&new_index) {
            cache.pair_bond[c as usize] = q;
        }
        // Per-body entries: renumbered in place (the order within a body is kept), the
        // new ones merged into their bodies' runs, and the starts moved up.
        cache
            .entries
            .par_iter_mut()
            .with_min_len(min)
            .for_each(|v| *v = (renumber(*v >> 1) << 1) | (*v & 1));
        let (start, entries) = (&cache.start, &cache.entries);
        // (position, body, value): at a run's end and the next run's start the position
        // is the same, and the body puts them in order.
        let mut into_entries: Vec<(usize, usize, u32)> = new_index
            .iter()
            .zip(&pairs)
            .flat_map(|(&q, &[i, j])| [(i as usize, 2 * q), (j as usize, 2 * q + 1)])
            .map(|(body, v)| {
                let (a, e) = (start[body] as usize, start[body + 1] as usize);
                (a + entries[a..e].partition_point(|&x| x < v), body, v)
            })
            .collect();
        into_entries.sort_unstable();
        let mut bodies: Vec<usize> = into_entries.iter().map(|e| e.1).collect();
        bodies.sort_unstable();
        insert_at(
            &mut cache.entries,
            &into_entries
                .iter()
                .map(|&(pos, _, v)| (pos, v))
                .collect::<Vec<_>>(),
        );
        cache
            .start
            .par_iter_mut()
            .with_min_len(crate::split::len(crate::split::BODIES))
            .enumerate()
            .for_each(|(b, s)| *s += bodies.partition_point(|&x| x < b) as u32);
        self.cache = cache;
    }

    /// Merges `fresh` (distinct keys, none present) into the key-sorted arrays; this
    /// cycle's loads stay with their bonds, the rest of the cache is rebuilt.
    fn insert_entries(&mut self, mut fresh: Vec<Entry>) {
        if fresh.is_empty() {
            return;
        }
        fresh.sort_by_key(|e| e.key);
        // Where each new key goes among the old ones.
        let at: Vec<usize> = fresh
            .iter()
            .map(|e| self.ids.partition_point(|k| *k < e.key))
            .collect();
        self.insert_entries_at(&fresh, &at);
    }

    /// Merges `fresh` (sorted, distinct keys, none present) into the key-sorted arrays,
    /// `at[e]` being the number of old keys below `fresh[e]`'s. Each array is merged by
    /// moving each old run once ([`insert_at`], one memmove per run), the arrays side by
    /// side on the pool. (A merge element by element, one iterator over all six arrays,
    /// moved every bond through the stack: 12 % of the samples of the full slab's
    /// compaction, 86,000 stones, where bonds form at nearly every cycle.)
    fn insert_entries_at(&mut self, fresh: &[Entry], at: &[usize]) {
        debug_assert_eq!(fresh.len(), at.len());
        if fresh.is_empty() {
            return;
        }
        fn placed<T>(at: &[usize], fresh: &[Entry], f: impl Fn(&Entry) -> T) -> Vec<(usize, T)> {
            at.iter().zip(fresh).map(|(&a, e)| (a, f(e))).collect()
        }
        let n = self.ids.len();
        self.cache.out.resize(n, BondForce::default());
        let (ids, bonds, props, memo) = (
            &mut self.ids,
            &mut self.bonds,
            &mut self.props,
            &mut self.memo,
        );
        let (armed, diss, out) = (&mut self.armed, &mut self.dissipated, &mut self.cache.out);
        rayon::join(
            || {
                insert_at(bonds, &placed(at, fresh, |e| e.bond));
                insert_at(ids, &placed(at, fresh, |e| e.key));
            },
            || {
                insert_at(props, &placed(at, fresh, |e| e.props));
                insert_at(memo, &placed(at, fresh, |e| e.memo));
                insert_at(armed, &placed(at, fresh, |e| e.armed));
                insert_at(diss, &placed(at, fresh, |e| e.dissipated));
                insert_at(out, &placed(at, fresh, |_| BondForce::default()));
            },
        );
        self.cache.valid = false;
        self.cache.shared_valid = false;
    }

    /// Adds this cycle's bond loads on body `i` to `f` and `t`, in bond order.
    #[inline]
    pub(crate) fn add_to(&self, i: usize, f: &mut Vector3<f64>, t: &mut Vector3<f64>) {
        let c = &self.cache;
        if i + 1 >= c.start.len() {
            return;
        }
        for &e in &c.entries[c.start[i] as usize..c.start[i + 1] as usize] {
            let o = &c.out[(e >> 1) as usize];
            if e & 1 == 0 {
                *f += o.force_a;
                *t += o.torque_a;
            } else {
                *f -= o.force_a;
                *t += o.torque_b;
            }
        }
    }

    /// Adds the intact bonds' stiffness to the per-body critical-step bound of
    /// [`crate::World::critical_timestep`] (`bound`: `ω²_max` row sums, 1/s²; `zeta`:
    /// largest damping ratio; `count`: interactions per body).
    ///
    /// Per body `a` and bond to `b` (mass-normalised Gershgorin rows; `m̃`, `Ĩ` the
    /// scaled mass and inertia, `r` the radii as lever arms, cross terms only when the
    /// other body moves), the translational row is
    /// `max(k̄_nĀ, k̄_sĀ)(1/m̃_a + 1/√(m̃_a m̃_b)) + k̄_sĀ(r_a/√(m̃_aĨ_a) + r_b/√(m̃_aĨ_b))`
    /// and the rotational row is
    /// `(max(k̄_nĪ, k̄_sJ̄) + k̄_sĀ r_a(r_a + r_b))(1/Ĩ_a + 1/√(Ĩ_aĨ_b))
    /// + k̄_sĀ r_a(1/√(Ĩ_a m̃_a) + 1/√(Ĩ_a m̃_b))`.
    /// The larger row is added, which bounds the largest eigenvalue from above. Damping
    /// ratio of the
    /// normal dashpot `η̄_nĀ/(2√(k̄_nĀ m_eff))`.
    ///
    /// With the bond index current for the body storage of list build `builds` (the
    /// world refreshes it at every build) the rows are gathered per body in parallel,
    /// each body adding its bonds in bond order: the serial scatter's order, so the
    /// same bits. Otherwise (a world just loaded) the bonds are found by id, serially.
    pub(crate) fn add_bounds(
        &self,
        bodies: &BodySet,
        mass_scale: f64,
        builds: u64,
        bound: &mut [f64],
        zeta: &mut [f64],
        count: &mut [u32],
    ) {
        let c = &self.cache;
        let n = bodies.len();
        if !(c.valid && c.built_at == builds && c.start.len() == n + 1) {
            for (k, [a, b]) in self.ids.iter().enumerate() {
                let (Some(i), Some(j)) = (bodies.index_of(*a), bodies.index_of(*b)) else {
                    continue;
                };
                for (x, y) in [(i, j), (j, i)] {
                    if let Some((row, z)) = self.bound_row(k, (i, j), (x, y), bodies, mass_scale) {
                        bound[x] += row;
                        zeta[x] = zeta[x].max(z);
                        count[x] += 1;
                    }
                }
            }
            return;
        }
        crate::world::for_each_row(bound, zeta, count, |x, bound, zeta, count| {
            for &e in &c.entries[c.start[x] as usize..c.start[x + 1] as usize] {
                let k = (e >> 1) as usize;
                let [i, j] = c.index[k].map(|v| v as usize);
                let y = if e & 1 == 0 { j } else { i };
                if let Some((row, z)) = self.bound_row(k, (i, j), (x, y), bodies, mass_scale) {
                    *bound += row;
                    *zeta = f64::max(*zeta, z);
                    *count += 1;
                }
            }
        });
    }

    /// The row bond `k` (storage `(i, j)`) adds to body `x` (its partner `y`) and the
    /// bond's damping ratio, per [`BondSet::add_bounds`]; `None` for a broken bond, one
    /// never updated, or invalid properties.
    #[inline]
    fn bound_row(
        &self,
        k: usize,
        (i, j): (usize, usize),
        (x, y): (usize, usize),
        bodies: &BodySet,
        mass_scale: f64,
    ) -> Option<(f64, f64)> {
        let (Some(p), true) = (self.props[k], self.bonds[k].is_intact()) else {
            return None;
        };
        let st = ParallelBond::stiffnesses(&p).ok()?;
        let movable = |i: usize| !(bodies.flags[i].fixed || bodies.flags[i].ghost);
        let eta = p.normal_viscosity * st.normal / p.normal_stiffness;
        let m = |x: usize| mass_scale * bodies.mass[x];
        let inr = |x: usize| mass_scale * bodies.inertia[x];
        let m_eff = match (movable(i), movable(j)) {
            (true, false) => m(i),
            (false, true) => m(j),
            _ => m(i) * m(j) / (m(i) + m(j)),
        };
        let z = eta / (2.0 * (st.normal * m_eff).sqrt());
        let other = if movable(y) { 1.0 } else { 0.0 };
        let (mx, my, ix, iy) = (m(x), m(y), inr(x), inr(y));
        let (rx, ry) = (bodies.radius[x], bodies.radius[y]);
        let trans = st.normal.max(st.shear) * (1.0 / mx + other / (mx * my).sqrt())
            + st.shear * (rx / (mx * ix).sqrt() + other * ry / (mx * iy).sqrt());
        let rot = (st.bending.max(st.twist) + st.shear * rx * (rx + ry))
            * (1.0 / ix + other / (ix * iy).sqrt())
            + st.shear * rx * (1.0 / (ix * mx).sqrt() + other / (ix * my).sqrt());
        Some((trans.max(rot), z))
    }
}

/// Strain energy of bond `b` with properties `p`, J (0 if the geometry is invalid).
pub(crate) fn strain_energy(b: &ParallelBond, p: &BondProperties) -> f64 {
    strain_energy_of(b.state(), p)
}

/// Strain energy of a bond in state `s` with properties `p`, J (0 if the geometry is
/// invalid).
pub(crate) fn strain_energy_of(s: &super::BondState, p: &BondProperties) -> f64 {
    let Ok(st) = ParallelBond::stiffnesses(p) else {
        return 0.0;
    };
    let fnn = s.normal_force().tension();
    fnn * fnn / (2.0 * st.normal)
        + s.shear_force().norm_squared() / (2.0 * st.shear)
        + s.twist_moment() * s.twist_moment() / (2.0 * st.twist)
        + s.bending_moment().norm_squared() / (2.0 * st.bending)
}

#[cfg(test)]
mod tests {
    use super::{Retired, restorable};
    use crate::bond::BondBreak;
    use crate::contact::{Coefficients, ContactList, ContactState};
    use crate::{BodyBuilder, Material, MaterialTable, World};
    use nalgebra::{Point3, Vector3};

    /// The two restore scans find the same records: 400 bodies whose ids are not their
    /// indices (id `10_000 + 37·k mod 400`), a list of 1,200 pairs, and 300 records
    /// keyed by ids, a third of them listed (in either id order of their bodies), the
    /// others not listed or naming a body that is not in the set. Each scan is checked
    /// against the records built to be found, with the work split into one-item pieces
    /// as well, so that a scan that drops or duplicates a record or mixes ids and
    /// indices fails.
    #[test]
    fn both_restore_scans_find_the_listed_records() {
        let m = Material::new(1.0e6, 0.3, 2500.0).unwrap();
        let mut w = World::new(MaterialTable::new(vec![m]).unwrap());
        let n = 400u64;
        let id = |k: u64| 10_000 + (37 * k) % n;
        for k in 0..n {
            let x = Point3::new(0.01 * k as f64, 0.0, 0.0);
            w.add_body(BodyBuilder::sphere(0.001).position(x).id(id(k)))
                .unwrap();
        }
        let b = w.bodies();
        let mut pairs: Vec<[u32; 2]> = (0..n as u32)
            .flat_map(|i| [1, 2, 5].map(|d| [i, (i + d) % n as u32]))
            .map(|[i, j]| [i.min(j), i.max(j)])
            .collect();
        pairs.sort_unstable();
        pairs.dedup();
        let p = pairs.len();
        let contacts = ContactList::from_ids(
            pairs.clone(),
            vec![0; p],
            vec![Coefficients::default()],
            vec![ContactState::default(); p],
        );
        let key = |i: u32, j: u32| {
            let (a, c) = (b.id(i as usize), b.id(j as usize));
            [a.min(c), a.max(c)]
        };
        let mut records: Vec<([u64; 2], bool)> = Vec::new();
        for r in 0..300u32 {
            let (i, j) = (r % n as u32, (r * 7 + 3) % n as u32);
            if i == j {
                continue;
            }
            let listed = pairs.binary_search(&[i.min(j), i.max(j)]).is_ok();
            records.push((key(i, j), listed));
            if r % 3 == 0 {
                // One of the listed pairs, keyed with its ids in either order.
                let [a, c] = pairs[(r as usize * 5) % p];
                records.push((key(a, c), true));
            }
            if r % 10 == 0 {
                records.push(([99_999, 100_000 + u64::from(r)], false));
            }
        }
        records.sort_by_key(|r| r.0);
        records.dedup_by_key(|r| r.0);
        let retired: Vec<Retired> = records
            .iter()
            .map(|&(key, _)| Retired {
                key,
                normal: Vector3::z(),
                broke: BondBreak::Tension,
            })
            .collect();
        let want: Vec<usize> = (0..records.len()).filter(|&r| records[r].1).collect();
        assert!(
            want.len() > 80 && want.len() < records.len() - 80,
            "{}",
            want.len()
        );
        for divisor in [1, 1 << 20] {
            crate::split::set_divisor(divisor);
            for by_records in [true, false] {
                let mut got = restorable(&retired, b, &contacts, by_records);
                got.sort_unstable();
                assert_eq!(got, want, "by_records {by_records}, divisor {divisor}");
            }
            crate::split::set_divisor(1);
        }
    }
}
