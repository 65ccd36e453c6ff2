//! The neighbour rebuild: Verlet skin test, contact-list build and merge (histories kept), mesh candidates, the per-body contact index, and the time-step check that follows every build.

use super::{Params, Warning, World};
use crate::bond::cycle;
use crate::clump::set::drop_internal;
use crate::contact::burgers_law::{self};
use crate::contact::{ContactLaw, ContactList, ContactState, Interner};
use crate::error::{DemError, Result};
use crate::integrate::TimeStepPolicy;
use crate::periodic;
use crate::search;
use crate::wall::{MeshContactSet, Wall};
use nalgebra::Vector3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub(super) struct Verlet {
    pub(super) reference: Vec<Vector3<f64>>,
    pub(super) skin: f64,
    pub(super) builds: u64,
    pub(super) stale: bool,
    pub(super) recompute: bool,
    /// The body list's reach at its last build (skin + the bond rule's gap), m: a
    /// change of the bond rule between steps rebuilds the list, so that formation sees
    /// every pair within its gap. Not saved: after a load it is unknown (`None`), and the
    /// first build sets it.
    #[serde(skip)]
    pub(super) reach: Option<f64>,
}

/// How far the body list reaches for `p`: the skin, plus the bond rule's gap (bond
/// formation must see every pair within it), m.
fn list_reach(p: &Params) -> f64 {
    p.skin
        + p.bonds
            .as_ref()
            .and_then(|h| h.rule().max_gap())
            .unwrap_or(0.0)
            .max(0.0)
}

/// Contact indices per body, in contact order: the fixed order of force summation.
#[derive(Debug, Clone, Default)]
pub(super) struct Csr {
    pub(super) start: Vec<u32>,
    pub(super) entries: Vec<u32>,
    pub(super) wall_start: Vec<u32>,
}

/// What the Verlet test of a step asks for ([`World::needs_rebuild`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Rebuild {
    /// The lists hold every pair that can touch this step.
    Nothing,
    /// Only the walls have moved more than half a skin since their list was built: the
    /// wall and mesh lists are rebuilt ([`World::rebuild_walls`]), the body list stays.
    Walls,
    /// A body has moved more than half a skin, or the skin, the bond rule's reach or
    /// the pair constants changed: everything is rebuilt ([`World::rebuild`]).
    Everything,
}

impl World {
    /// The Verlet test, after the drift of a step.
    ///
    /// **Invariant.** Every pair that can touch before the next rebuild is listed. The
    /// body list, built with reach `skin (+ g_s)` at reference positions `x⁰`, holds
    /// while every body stays within `skin/2` of `x⁰` (two bodies close by at most
    /// `skin`). A wall list built at positions `x¹` with reach `skin + d`, `d` the
    /// largest `|x¹ − x⁰|`, holds while the bodies stay within `skin/2` of `x⁰` and the
    /// walls within `skin/2` of their pose at that build: a gap closes by at most
    /// `|x − x¹| + skin/2 ≤ (skin/2 + d) + skin/2`. So a moving wall (the roller) needs
    /// only its own list rebuilt, at the cost of a search over the walls, never the
    /// body list's search, merge and bond index.
    pub(super) fn needs_rebuild(&self, p: &Params) -> Rebuild {
        if self.verlet.stale
            || self.verlet.recompute
            || self.verlet.skin != p.skin
            || self.verlet.reach.is_some_and(|r| r != list_reach(p))
        {
            return Rebuild::Everything;
        }
        let half = 0.5 * p.skin;
        if self.largest_move_squared(Some(half * half)) > half * half {
            return Rebuild::Everything;
        }
        if self.walls.walls.iter().any(|w| w.travel() > half) {
            return Rebuild::Walls;
        }
        Rebuild::Nothing
    }

    /// The largest squared displacement of a body since the body list's build (minimum
    /// image in a periodic domain), m²; with `stop_above`, any value above it as soon
    /// as one is found (the Verlet test needs no more).
    fn largest_move_squared(&self, stop_above: Option<f64>) -> f64 {
        let (pos, refp) = (&self.bodies.position, &self.verlet.reference);
        let dom = &self.periodic;
        let min = crate::split::len(crate::split::BODIES);
        let moved = |(x, r): (&Vector3<f64>, &Vector3<f64>)| {
            if dom.is_periodic() {
                dom.min_image(x - r).norm_squared()
            } else {
                (x - r).norm_squared()
            }
        };
        let it = pos.par_iter().with_min_len(min).zip(refp.par_iter());
        match stop_above {
            Some(limit) => {
                if it.map(moved).any(|d| d > limit) {
                    f64::INFINITY
                } else {
                    0.0
                }
            }
            None => it.map(moved).reduce(|| 0.0, f64::max),
        }
    }

    pub(super) fn rebuild(&mut self, law: &dyn ContactLaw, p: &Params) -> Result<()> {
        let t0 = Instant::now();
        let reach = list_reach(p);
        if self.periodic.is_periodic() {
            periodic::check_scene(&self.periodic, &self.bodies.radius, reach, &p.gravity)?;
            let r_max = self.bodies.radius.iter().copied().fold(0.0, f64::max);
            periodic::check_walls(&self.periodic, &self.walls.walls, r_max + p.skin)?;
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
        let mut pairs = if self.periodic.is_periodic() {
            search::periodic_body_pairs(&self.periodic, &b.position, &b.radius, &b.flags, reach)
        } else {
            search::body_pairs(&b.position, &b.radius, &b.flags, reach)
        };
        if !self.clumps.is_empty() {
            pairs = drop_internal(pairs, &b.owner);
        }
        let wall_pairs = search::periodic_wall_pairs(
            &self.periodic,
            &b.position,
            &b.radius,
            &b.flags,
            &self.walls.walls,
            p.skin,
        );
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
        self.merge_wall_list(law, wall_pairs, recompute);
        self.rebuild_mesh_contacts(law, p.skin, recompute);
        self.build_csr();
        self.verlet.reference.clone_from(&self.bodies.position);
        self.verlet.skin = p.skin;
        self.verlet.reach = Some(reach);
        self.verlet.builds += 1;
        self.verlet.stale = false;
        self.verlet.recompute = false;
        for w in &mut self.walls.walls {
            w.mark_built();
        }
        self.timings.search += t0.elapsed();
        if !self.bonds.is_empty() {
            // The bond index of the new storage order, read by the step check next and
            // by the bond stage of this cycle (counted there).
            let t1 = Instant::now();
            let clock = self.bond_clock(p);
            cycle::refresh(&mut self.bonds, &self.bodies, &self.contacts, &clock)?;
            self.timings.bonds += t1.elapsed();
        }
        self.check_step(p)
    }

    /// Rebuilds the wall and mesh lists alone, with reach `skin + d` (`d` the largest
    /// body displacement since the body list's build; [`World::needs_rebuild`] says
    /// why that suffices), then checks the step as every build does.
    pub(super) fn rebuild_walls(&mut self, law: &dyn ContactLaw, p: &Params) -> Result<()> {
        let t0 = Instant::now();
        let reach = p.skin + self.largest_move_squared(None).sqrt();
        let b = &self.bodies;
        if self.periodic.is_periodic() {
            let r_max = b.radius.iter().copied().fold(0.0, f64::max);
            periodic::check_walls(&self.periodic, &self.walls.walls, r_max + reach)?;
        }
        let wall_pairs = search::periodic_wall_pairs(
            &self.periodic,
            &b.position,
            &b.radius,
            &b.flags,
            &self.walls.walls,
            reach,
        );
        self.merge_wall_list(law, wall_pairs, false);
        self.rebuild_mesh_contacts(law, reach, false);
        self.csr.wall_start = wall_index(self.bodies.len(), &self.wall_contacts.pairs);
        for w in &mut self.walls.walls {
            w.mark_built();
        }
        self.timings.search += t0.elapsed();
        self.check_step(p)
    }

    /// The wall pairs of a build merged into the wall list (histories kept).
    fn merge_wall_list(&mut self, law: &dyn ContactLaw, pairs: Vec<[u32; 2]>, recompute: bool) {
        let burgers = law.burgers().is_some();
        let mut old = std::mem::take(&mut self.wall_contacts);
        let carried = burgers.then(|| (old.pairs.clone(), std::mem::take(&mut old.burgers)));
        let (mut list, d, w) = merge(old, pairs, recompute, |[i, k]| {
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
    }

    /// The time-step check that follows every build: refuses (or warns of, once) a step
    /// above the critical step of the listed contacts and bonds, by the policy of `p`.
    /// The bonds' rows are evaluated once per build of the body list (each counts in
    /// `verlet.builds`) and kept; a build of the wall lists alone uses the kept rows
    /// ([`super::critical`]'s invariant).
    fn check_step(&mut self, p: &Params) -> Result<()> {
        let t0 = Instant::now();
        let kept = &self.bond_rows;
        let current = kept.builds == Some(self.verlet.builds)
            && (self.bonds.is_empty() || kept.bound.len() == self.bodies.len());
        if !current {
            self.bond_rows = self.bond_rows_now();
        }
        let critical = self.critical_timestep_with(p, &self.bond_rows);
        self.timings.search += t0.elapsed();
        if let Some((critical, limit)) = critical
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

    /// The mesh candidates within `skin` of this build ([`search::mesh_pairs`]) merged
    /// into the old set (no work without mesh walls).
    pub(super) fn rebuild_mesh_contacts(
        &mut self,
        law: &dyn ContactLaw,
        skin: f64,
        recompute: bool,
    ) {
        if self.mesh_contacts.is_empty() && !self.walls.any_mesh() {
            return;
        }
        let b = &self.bodies;
        let pairs = search::periodic_mesh_pairs(
            &self.periodic,
            &b.position,
            &b.radius,
            &b.flags,
            &self.walls.walls,
            skin,
        );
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

    pub(super) fn build_csr(&mut self) {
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
        self.csr = Csr {
            start,
            entries,
            wall_start: wall_index(n, &self.wall_contacts.pairs),
        };
    }
}

/// The start of each body's run in a wall list sorted by body (`n + 1` entries).
fn wall_index(n: usize, pairs: &[[u32; 2]]) -> Vec<u32> {
    let mut start = vec![0u32; n + 1];
    for &[i, _] in pairs {
        start[i as usize + 1] += 1;
    }
    for k in 0..n {
        start[k + 1] += start[k];
    }
    start
}

/// Merges a fresh sorted pair list into the old one: kept pairs keep history and
/// constants, new pairs get constants from `make`, dropped pairs retire their
/// dissipated energy and wall work (returned). The constants' table is rebuilt by an
/// [`Interner`]: a kept entry reuses its old slot without hashing.
pub(super) fn merge(
    old: ContactList,
    pairs: Vec<[u32; 2]>,
    recompute: bool,
    make: impl Fn([u32; 2]) -> crate::contact::Coefficients,
) -> (ContactList, f64, f64) {
    let mut table = Interner::new(&old.table, pairs.len());
    let mut ids = Vec::with_capacity(pairs.len());
    let mut state = Vec::with_capacity(pairs.len());
    let (mut dissipated, mut work) = (0.0, 0.0);
    let mut kept = Vec::with_capacity(pairs.len());
    let mut k = 0;
    // A dropped pair that was touching at the last evaluation stays listed until the
    // force loop has seen it apart and closed its energy books (matters for skin 0).
    let mut retire = |k: usize,
                      table: &mut Interner,
                      kept: &mut Vec<[u32; 2]>,
                      ids: &mut Vec<u32>,
                      state: &mut Vec<ContactState>| {
        if old.state[k].overlap > 0.0 {
            kept.push(old.pairs[k]);
            ids.push(table.carried(old.ids[k]));
            state.push(old.state[k]);
        } else {
            dissipated += old.state[k].dissipated;
            work += old.state[k].wall_work;
        }
    };
    for &p in &pairs {
        while k < old.pairs.len() && old.pairs[k] < p {
            retire(k, &mut table, &mut kept, &mut ids, &mut state);
            k += 1;
        }
        kept.push(p);
        if k < old.pairs.len() && old.pairs[k] == p {
            ids.push(if recompute {
                table.fresh(&make(p))
            } else {
                table.carried(old.ids[k])
            });
            state.push(old.state[k]);
            k += 1;
        } else {
            ids.push(table.fresh(&make(p)));
            state.push(ContactState::default());
        }
    }
    for k in k..old.pairs.len() {
        retire(k, &mut table, &mut kept, &mut ids, &mut state);
    }
    let table = table.finish();
    (
        ContactList::from_ids(kept, ids, table, state),
        dissipated,
        work,
    )
}

#[cfg(test)]
mod tests {
    use super::{Rebuild, merge};
    use crate::contact::{Coefficients, ContactList, ContactState};
    use crate::{
        BodyBuilder, ContactModel, LinearSpringDashpot, Material, MaterialTable, Params, PlaneWall,
        WallKind, World, evaluate,
    };
    use nalgebra::{Point3, Vector3};

    /// A wall list rebuilt alone must reach `skin + d`, `d` the bodies' displacement
    /// since the body list's build (the invariant of `World::needs_rebuild`): a sphere
    /// that has moved 0.45 skins away from a plane may turn back and close 0.95 skins
    /// before the next build, and the plane 0.5 more, so a pair 1.2 skins apart must be
    /// listed (a reach of one skin would leave it out).
    #[test]
    fn a_wall_list_rebuilt_alone_reaches_past_the_bodies_displacement() {
        let (r, s, v) = (1.0e-3, 1.0e-3, 1.0);
        let m = Material::new(1.0e7, 0.3, 2500.0).unwrap();
        let mut w = World::new(MaterialTable::new(vec![m]).unwrap());
        w.add_body(BodyBuilder::sphere(r).position(Point3::origin()))
            .unwrap();
        // Gap 1.35 s now; after the moves below, 1.35 + 0.45 − 0.6 = 1.2 s.
        let plane = PlaneWall::new(Point3::new(r + 1.35 * s, 0.0, 0.0), -Vector3::x(), 0)
            .unwrap()
            .with_velocity(Vector3::new(-v, 0.0, 0.0))
            .unwrap();
        w.add_wall(WallKind::Plane(plane)).unwrap();
        let law = LinearSpringDashpot::fixed(1.0e3, 1.0e3).unwrap();
        let p = Params::new(1.0e-6, ContactModel::Linear(law))
            .unwrap()
            .with_skin(s)
            .unwrap();
        evaluate(&p, &mut w).unwrap();
        assert_eq!(w.wall_contacts.len(), 0, "1.35 skins apart: not listed");
        w.bodies.position[0].x -= 0.45 * s;
        w.walls.advance(0.6 * s / v);
        assert_eq!(w.needs_rebuild(&p), Rebuild::Walls);
        w.rebuild_walls(p.model.law(), &p).unwrap();
        assert_eq!(w.wall_contacts.pairs, vec![[0, 0]]);
        assert_eq!(w.needs_rebuild(&p), Rebuild::Nothing);
        // The sphere past half a skin from the body list's build: everything.
        w.bodies.position[0].x -= 0.1 * s;
        assert_eq!(w.needs_rebuild(&p), Rebuild::Everything);
    }

    /// The step check after a rebuild of the wall lists alone reads the bond rows kept
    /// from the body list's build; a body-list build takes them afresh
    /// ([`crate::world::critical`]'s invariant). Two bonded spheres, a plane wall moving
    /// away from them; after a build every bond's properties are made 100 times
    /// stiffer in place (as a temperature change between builds would), and the step is
    /// set between the soft and the stiff critical steps. The wall-only rebuild must
    /// pass (it would refuse had it evaluated the bonds again), the body-list build
    /// must refuse, naming the bonds (it would pass had it kept the old rows).
    #[test]
    fn a_wall_rebuild_checks_the_kept_bond_rows_and_a_body_build_fresh_ones() {
        use crate::bond::{BondProperties, ConstantBondModel, GapRule};
        use crate::error::DemError;
        use std::sync::Arc;
        let r = 1.0e-3;
        let m = Material::new(1.0e7, 0.3, 2500.0).unwrap();
        let mut w = World::new(MaterialTable::new(vec![m]).unwrap());
        for x in [-r, r] {
            w.add_body(BodyBuilder::sphere(r).position(Point3::new(x, 0.0, 0.0)))
                .unwrap();
        }
        let plane = PlaneWall::new(Point3::new(0.0, 0.0, -0.1), Vector3::z(), 0)
            .unwrap()
            .with_velocity(Vector3::new(0.0, 0.0, -1.0))
            .unwrap();
        w.add_wall(WallKind::Plane(plane)).unwrap();
        let soft = BondProperties {
            normal_stiffness: 1.0e9,
            shear_stiffness: 4.0e8,
            radius: 5.0e-4,
            tensile_strength: 1.0e9,
            cohesion: 1.0e9,
            friction_angle: 0.5,
            moment_factor: 1.0,
            normal_viscosity: 0.0,
        };
        let law = LinearSpringDashpot::fixed(1.0e3, 1.0e3).unwrap();
        let skin = 1.0e-4;
        let params = |dt: f64| {
            Params::new(dt, ContactModel::Linear(law))
                .unwrap()
                .with_skin(skin)
                .unwrap()
                .with_bonds(
                    Arc::new(ConstantBondModel::new(soft).unwrap()),
                    Arc::new(GapRule::new(0.0).unwrap()),
                )
        };
        let p = params(1.0e-9);
        evaluate(&p, &mut w).unwrap();
        w.bond_touching(&p).unwrap();
        crate::step(&p, &mut w).unwrap();
        w.verlet.stale = true;
        crate::step(&p, &mut w).unwrap();
        assert_eq!(w.bonds.intact(), 1);
        let (soft_dt, _) = w.critical_timestep(&p).unwrap();
        // Every bond 100 times stiffer: its critical step falls about tenfold.
        for q in w.bonds.props.iter_mut().flatten() {
            q.normal_stiffness *= 100.0;
            q.shear_stiffness *= 100.0;
        }
        let (stiff_dt, _) = w.critical_timestep(&p).unwrap();
        assert!(stiff_dt < 0.2 * soft_dt, "{stiff_dt} against {soft_dt}");
        let p = params((soft_dt * stiff_dt).sqrt());
        // The wall has moved more than half a skin: its lists alone are rebuilt.
        w.walls.advance(0.6 * skin);
        assert_eq!(w.needs_rebuild(&p), Rebuild::Walls);
        w.rebuild_walls(p.model.law(), &p).unwrap();
        match w.rebuild(p.model.law(), &p) {
            Err(DemError::TimeStepAboveCritical {
                critical, limit, ..
            }) => {
                assert_eq!(critical, stiff_dt);
                assert!(limit.contains("bonds"), "{limit}");
            }
            other => panic!("the body-list build must refuse: {other:?}"),
        }
    }

    fn co(kn: f64) -> Coefficients {
        Coefficients {
            kn,
            kt: 0.5 * kn,
            gn: 0.0,
            gt: 0.0,
            friction: 0.5,
            rolling_friction: 0.0,
            radius_eff: 1.0e-3,
            critical_dt: 1.0e-6,
        }
    }

    /// A list of the given pairs, each with its own constants `kn = 1 + k` (one table
    /// slot per entry: a polydisperse bed), apart, each with 1 J dissipated.
    fn distinct(pairs: Vec<[u32; 2]>) -> ContactList {
        let n = pairs.len();
        let state = ContactState {
            dissipated: 1.0,
            ..Default::default()
        };
        ContactList::from_ids(
            pairs,
            (0..n as u32).collect(),
            (0..n).map(|k| co(1.0 + k as f64)).collect(),
            vec![state; n],
        )
    }

    /// Kept entries read their old constants, new ones `make`'s, a dropped touching
    /// pair stays with its constants, and the others retire their energy: checked entry
    /// by entry against the old list, for a table of one slot per entry (the map then
    /// holds the fresh constants only).
    #[test]
    fn a_merge_keeps_every_entrys_constants_when_each_has_its_own() {
        let old_pairs: Vec<[u32; 2]> = (0..200).map(|i| [i, i + 1]).collect();
        let mut old = distinct(old_pairs.clone());
        // Entry 7 (odd, dropped below) touches: it must stay listed.
        old.state[7].overlap = 1.0e-6;
        // New list: the even old pairs, and pairs [i, i + 2] that are new.
        let mut pairs: Vec<[u32; 2]> = (0..200).step_by(2).map(|i| [i, i + 1]).collect();
        pairs.extend((0..200).step_by(4).map(|i| [i, i + 2]));
        pairs.sort_unstable();
        // New pairs get kn = 1 (equal to the old entry 0's) or 5000 + i.
        let make = |[i, _]: [u32; 2]| co(if i == 8 { 1.0 } else { 5000.0 + f64::from(i) });
        let (list, dissipated, work) = merge(old.clone(), pairs.clone(), false, make);
        let mut want: Vec<[u32; 2]> = pairs.clone();
        want.push(old_pairs[7]);
        want.sort_unstable();
        assert_eq!(list.pairs, want);
        for (k, p) in list.pairs.iter().enumerate() {
            let expected = match old_pairs.iter().position(|q| q == p) {
                Some(o) => co(1.0 + o as f64),
                None => make(*p),
            };
            assert_eq!(*list.coefficients(k), expected, "entry {k} {p:?}");
        }
        // 100 odd entries dropped, one of them kept touching: 99 J retired, exactly.
        assert_eq!(dissipated, 99.0);
        assert_eq!(work, 0.0);
        // One slot per entry: the fresh kn = 1 did not search the carried slots.
        assert_eq!(list.table.len(), list.len());
    }

    /// With one shared slot (a monodisperse bed) fresh constants equal to the carried
    /// ones share it, merge after merge: the table stays one slot.
    #[test]
    fn a_merge_shares_equal_constants_when_the_table_is_small() {
        let n = 300;
        let mut list = ContactList::from_ids(
            (0..n).map(|i| [i, i + 1]).collect(),
            vec![0; n as usize],
            vec![co(7.0)],
            vec![ContactState::default(); n as usize],
        );
        for round in 1..=3u32 {
            let pairs: Vec<[u32; 2]> = (0..n).map(|i| [i, i + 1 + round]).collect();
            let (next, _, _) = merge(list, pairs, false, |_| co(7.0));
            assert_eq!(next.table.len(), 1, "round {round}");
            assert!(next.coeffs().all(|c| *c == co(7.0)));
            list = next;
        }
        // A second value joins as a second slot, once.
        let pairs: Vec<[u32; 2]> = (0..n).map(|i| [i, i + 9]).collect();
        let (next, _, _) = merge(list, pairs, false, |[i, _]| {
            co(if i % 2 == 0 { 7.0 } else { 8.0 })
        });
        assert_eq!(next.table.len(), 2);
    }
}
