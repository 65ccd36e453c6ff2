//! The bond stage of the step: coordination numbers and the bond cycle ([`crate::bond::cycle`]).

use super::{Params, World};
use crate::bond::cycle::{self, Stones};
use crate::error::Result;
use crate::periodic::Open;
use rayon::prelude::*;
use std::time::Instant;

/// Touching contacts (body and wall) per body, storage order, in parallel over the
/// per-body contact index, into `out` (kept between cycles): the coordination numbers
/// the bond hook receives. Reads the lists' touching flags
/// ([`crate::contact::ContactList`]'s invariant), not their states.
pub(super) fn coordination(w: &World, out: &mut Vec<u32>) {
    let (csr, cs, ws) = (&w.csr, &w.contacts.touching, &w.wall_contacts.touching);
    let ms = &w.mesh_contacts;
    (0..w.bodies.len())
        .into_par_iter()
        .with_min_len(crate::split::len(crate::split::BODIES))
        .map(|i| {
            let (a, e) = (csr.start[i] as usize, csr.start[i + 1] as usize);
            let body = csr.entries[a..e]
                .iter()
                .filter(|&&k| cs[(k >> 1) as usize])
                .count();
            let (a, e) = (csr.wall_start[i] as usize, csr.wall_start[i + 1] as usize);
            let wall = ws[a..e].iter().filter(|&&t| t).count();
            let mesh = if ms.is_empty() { 0 } else { ms.count_of(i) };
            (body + wall + mesh) as u32
        })
        .collect_into_vec(out);
}

/// Fills `s` with the stones of a world with clumps: each clump is a stone (centre of
/// mass, equivalent-sphere radius `(3V/4π)^(1/3)`), each free sphere its own. In
/// parallel, into the kept buffers.
pub(super) fn stones(w: &World, s: &mut Stones) {
    let (b, c) = (&w.bodies, &w.clumps);
    let nc = c.len();
    let min = crate::split::len(crate::split::BODIES);
    (0..b.len())
        .into_par_iter()
        .with_min_len(min)
        .map(|i| match b.clump_of(i) {
            Some(k) => k as u32,
            None => (nc + i) as u32,
        })
        .collect_into_vec(&mut s.of);
    let ball = |v: f64| (3.0 * v / (4.0 * std::f64::consts::PI)).cbrt();
    (0..nc + b.len())
        .into_par_iter()
        .with_min_len(min)
        .map(|k| {
            if k < nc {
                (c.position(k).coords, ball(c.volume(k)))
            } else {
                (b.position[k - nc], b.radius[k - nc])
            }
        })
        .unzip_into_vecs(&mut s.centre, &mut s.radius);
}

/// Neighbour entries a stone gathers on the stack before it spills to the heap: a
/// 16-pebble stone with six touching contacts per pebble needs 96.
const ON_STACK: usize = 256;

/// Stone-level coordination numbers into `coord` (storage order, kept between cycles):
/// each body gets its stone's count of distinct other stones in touching contact, plus
/// one per wall (plane or drum) it touches and one if any of its pebbles touches a
/// mesh. In parallel over the stones, each gathering its pebbles' touching neighbours
/// from the per-body contact index and counting the distinct ones.
pub(super) fn stone_coordination(
    w: &World,
    s: &Stones,
    per_stone: &mut Vec<u32>,
    coord: &mut Vec<u32>,
) {
    stone_coordination_with::<ON_STACK>(w, s, per_stone, coord);
}

/// [`stone_coordination`] with `STACK` entries on the stack per stone (tests force the
/// spill to the heap with a small one).
fn stone_coordination_with<const STACK: usize>(
    w: &World,
    s: &Stones,
    per_stone: &mut Vec<u32>,
    coord: &mut Vec<u32>,
) {
    let (csr, cs, ws) = (&w.csr, &w.contacts, &w.wall_contacts);
    let (ms, c) = (&w.mesh_contacts, &w.clumps);
    let nc = c.len();
    let nstones = s.centre.len() as u32;
    let min = crate::split::len(crate::split::BODIES);
    // Bodies added since the last list build have no listed contacts (the index covers
    // the bodies of that build, as the lists do).
    let known = csr.start.len().saturating_sub(1);
    // Walls take ids above every stone's; a mesh is `nstones`.
    let gather = |body: usize, stone: u32, push: &mut dyn FnMut(u32)| {
        if body >= known {
            return;
        }
        let (a, e) = (csr.start[body] as usize, csr.start[body + 1] as usize);
        for &k in &csr.entries[a..e] {
            let contact = (k >> 1) as usize;
            if cs.touching[contact] {
                let other = cs.pairs[contact][1 - (k & 1) as usize];
                let b = s.of[other as usize];
                if b != stone {
                    push(b);
                }
            }
        }
        let (a, e) = (
            csr.wall_start[body] as usize,
            csr.wall_start[body + 1] as usize,
        );
        for k in a..e {
            if ws.touching[k] {
                push(nstones + 1 + ws.pairs[k][1]);
            }
        }
        if !ms.is_empty() && ms.count_of(body) > 0 {
            push(nstones);
        }
    };
    (0..nstones as usize)
        .into_par_iter()
        .with_min_len(min)
        .map(|stone| {
            let mut stack = [0u32; STACK];
            let mut len = 0usize;
            let mut heap: Vec<u32> = Vec::new();
            let mut push = |v: u32| {
                if len < STACK {
                    stack[len] = v;
                    len += 1;
                } else {
                    if heap.is_empty() {
                        heap.extend_from_slice(&stack);
                    }
                    heap.push(v);
                }
            };
            if stone < nc {
                for slot in c.slots(stone) {
                    gather(c.member[slot] as usize, stone as u32, &mut push);
                }
            } else if s.of[stone - nc] as usize == stone {
                // a free sphere (a pebble's own stone number is unused)
                gather(stone - nc, stone as u32, &mut push);
            }
            let found: &mut [u32] = if heap.is_empty() {
                &mut stack[..len]
            } else {
                &mut heap
            };
            found.sort_unstable();
            let mut distinct = 0u32;
            for (k, v) in found.iter().enumerate() {
                if k == 0 || *v != found[k - 1] {
                    distinct += 1;
                }
            }
            distinct
        })
        .collect_into_vec(per_stone);
    s.of.par_iter()
        .with_min_len(min)
        .map(|&a| per_stone[a as usize])
        .collect_into_vec(coord);
}

/// The bond work of the cycle ([`crate::bond::cycle`]), timed as [`super::Timings::bonds`].
pub(super) fn bond_cycle(p: &Params, w: &mut World, advance: bool) -> Result<()> {
    if w.bonds.is_empty() && p.bonds.is_none() {
        return Ok(());
    }
    let t0 = Instant::now();
    let clock = w.bond_clock(p);
    let wants_coordination = p
        .bonds
        .as_ref()
        .is_some_and(|h| h.fixed_properties().is_none());
    // The buffers are taken out of the bond set for the cycle and put back after it.
    let mut scratch = std::mem::take(&mut w.bonds.cache.scratch);
    let with_stones = wants_coordination && !w.clumps.is_empty();
    if with_stones {
        stones(w, &mut scratch.stones);
        stone_coordination(
            w,
            &scratch.stones,
            &mut scratch.per_stone,
            &mut scratch.coord,
        );
    } else if wants_coordination {
        coordination(w, &mut scratch.coord);
    } else {
        scratch.coord.clear();
    }
    let (hooks, bodies, contacts, bonds) = (p.bonds.as_ref(), &w.bodies, &w.contacts, &mut w.bonds);
    let st = with_stones.then_some(&scratch.stones);
    let coord = &scratch.coord;
    let r = if w.periodic.is_periodic() {
        let dom = w.periodic;
        cycle::run(
            &dom, hooks, bodies, contacts, bonds, coord, st, &clock, advance,
        )
    } else {
        cycle::run(
            &Open, hooks, bodies, contacts, bonds, coord, st, &clock, advance,
        )
    };
    w.bonds.cache.scratch = scratch;
    w.timings.bonds += t0.elapsed();
    r
}

#[cfg(test)]
mod tests {
    use super::{Stones, stone_coordination_with, stones};
    use crate::bond::cycle;
    use crate::bond::{BondProperties, ConstantBondModel, GapRule};
    use crate::clump::{ClumpBuilder, ClumpTemplate};
    use crate::{
        BodyBuilder, ContactModel, LinearSpringDashpot, Material, MaterialTable, Params, PlaneWall,
        WallKind, World, step,
    };
    use nalgebra::{Point3, Vector3};
    use std::collections::BTreeSet;
    use std::sync::Arc;

    /// Three-pebble clumps and free spheres dropped into a box of five planes, settled
    /// until most touch: many stone pairs, walls and several pebbles per stone.
    fn bed() -> World {
        bed_after(20_000)
    }

    /// The bed of [`bed`] after `steps` steps of 2 µs of its fall.
    fn bed_after(steps: usize) -> World {
        let m = Material::new(1.0e6, 0.3, 2500.0)
            .and_then(|m| m.with_restitution(0.3))
            .unwrap();
        let mut w = World::new(MaterialTable::new(vec![m]).unwrap());
        let side = 0.012;
        for (p, n) in [
            (Point3::origin(), Vector3::z()),
            (Point3::origin(), Vector3::x()),
            (Point3::new(side, 0.0, 0.0), -Vector3::x()),
            (Point3::origin(), Vector3::y()),
            (Point3::new(0.0, side, 0.0), -Vector3::y()),
        ] {
            w.add_wall(WallKind::Plane(PlaneWall::new(p, n, 0).unwrap()))
                .unwrap();
        }
        let t = ClumpTemplate::from_spheres(
            &[
                Point3::new(-0.0008, 0.0, 0.0),
                Point3::new(0.0008, 0.0, 0.0),
                Point3::new(0.0, 0.0008, 0.0),
            ],
            &[0.0007, 0.0007, 0.0006],
        )
        .unwrap();
        let shape = w.add_clump_template(&t).unwrap();
        for k in 0..60 {
            let c = Point3::new(
                0.0015 + 0.003 * (k % 4) as f64,
                0.0015 + 0.003 * ((k / 4) % 4) as f64,
                0.0015 + 0.0025 * (k / 16) as f64,
            );
            let v = Vector3::new(0.0, 0.0, -0.3);
            if k % 3 == 0 {
                w.add_body(BodyBuilder::sphere(0.0009).position(c).velocity(v))
                    .unwrap();
            } else {
                w.add_clump(ClumpBuilder::new(shape).position(c).velocity(v))
                    .unwrap();
            }
        }
        let p = Params::new(
            2.0e-6,
            ContactModel::Linear(LinearSpringDashpot::hooke(1.0).unwrap()),
        )
        .unwrap()
        .with_gravity(Vector3::new(0.0, 0.0, -9.81))
        .unwrap();
        // 40 ms: the bed has fallen (the top layer 12 mm at 0.3 m/s) and piled up
        for _ in 0..steps {
            step(&p, &mut w).unwrap();
        }
        w
    }

    /// The count of distinct touching neighbours of each stone, from the contact lists
    /// directly (pairs of stone ids in a set), independent of the per-body index.
    fn reference(w: &World, s: &Stones) -> Vec<u32> {
        let nstones = s.centre.len() as u32;
        let mut seen: BTreeSet<(u32, u32)> = BTreeSet::new();
        let cs = &w.contacts;
        for k in 0..cs.pairs.len() {
            if cs.state[k].overlap > 0.0 {
                let [i, j] = cs.pairs[k];
                let (a, b) = (s.of[i as usize], s.of[j as usize]);
                if a != b {
                    seen.insert((a, b));
                    seen.insert((b, a));
                }
            }
        }
        let ws = &w.wall_contacts;
        for k in 0..ws.pairs.len() {
            if ws.state[k].overlap > 0.0 {
                let [i, wall] = ws.pairs[k];
                seen.insert((s.of[i as usize], nstones + 1 + wall));
            }
        }
        let mut per_stone = vec![0u32; nstones as usize];
        for (a, _) in seen {
            per_stone[a as usize] += 1;
        }
        s.of.iter().map(|&a| per_stone[a as usize]).collect()
    }

    #[test]
    fn stone_coordination_counts_distinct_touching_stones_and_walls() {
        let w = bed();
        let mut s = Stones::default();
        stones(&w, &mut s);
        let expected = reference(&w, &s);
        // not a trivial bed: of the 140 bodies, most touch something, and some stones
        // touch three others or walls
        assert!(
            expected.iter().filter(|&&c| c > 0).count() > 70,
            "{expected:?}"
        );
        assert!(expected.iter().any(|&c| c >= 3), "{expected:?}");
        let (mut per_stone, mut coord) = (Vec::new(), Vec::new());
        stone_coordination_with::<256>(&w, &s, &mut per_stone, &mut coord);
        assert_eq!(coord, expected);
        // two entries on the stack: every stone with more spills to the heap
        stone_coordination_with::<2>(&w, &s, &mut per_stone, &mut coord);
        assert_eq!(coord, expected);
    }

    /// The critical-step rows gathered per body in parallel (split into one-body work
    /// items) have the bits of the serial scatter over the lists and the bonds, and
    /// name the same body.
    #[test]
    fn the_gathered_step_bound_has_the_scattered_bits() {
        let mut w = bed();
        let p = bonded_params();
        w.bond_touching(&p).unwrap();
        // Two steps: the bonds have properties, and a build has refreshed their index.
        step(&p, &mut w).unwrap();
        w.verlet.stale = true;
        step(&p, &mut w).unwrap();
        assert!(w.bonds.intact() > 20, "{} bonds", w.bonds.intact());
        assert!(w.csr_is_current() && w.bonds.cache.valid);
        crate::split::set_divisor(1 << 20);
        let (mut bg, mut zg, mut cg) = w.contact_bounds_gathered();
        let (mut bs, mut zs, mut cs) = w.contact_bounds_scattered();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!((bits(&bg), bits(&zg), &cg), (bits(&bs), bits(&zs), &cs));
        let (b, s, builds) = (&w.bodies, w.mass_scale, w.verlet.builds);
        w.bonds.add_bounds(b, s, builds, &mut bg, &mut zg, &mut cg);
        let mut stale = w.bonds.clone();
        stale.cache.valid = false;
        stale.add_bounds(b, s, builds, &mut bs, &mut zs, &mut cs);
        crate::split::set_divisor(1);
        assert_eq!((bits(&bg), bits(&zg), &cg), (bits(&bs), bits(&zs), &cs));
        // The bonds are in it (not a test of contacts alone).
        assert!(cg.iter().sum::<u32>() > w.contacts.len() as u32 * 2);
        let fresh = w.critical_timestep(&p).unwrap();
        let mut loaded = w.clone();
        loaded.csr = Default::default();
        loaded.bonds.cache.valid = false;
        assert_eq!(loaded.critical_timestep(&p).unwrap(), fresh);
    }

    /// Bonds formed while a bed falls together, cycle after cycle: after each cycle the
    /// cache kept in place by the insertion (storage indices, storage-key order, the
    /// bond of each listed pair, per-body entries) equals the one a full refresh builds,
    /// and the insertion took that path (the cache stayed valid) on many cycles.
    /// Bonds strong enough not to break in the formation tests' bed.
    fn formation_props() -> BondProperties {
        BondProperties {
            normal_stiffness: 1.0e9,
            shear_stiffness: 4.0e8,
            radius: 3.0e-4,
            tensile_strength: 1.0e5,
            cohesion: 1.0e5,
            friction_angle: 0.5,
            moment_factor: 1.0,
            normal_viscosity: 0.0,
        }
    }

    /// The formation tests' parameters: the bed's fall with bonds of `model` and a skin
    /// ten times the re-gluing gap, so that pairs listed at a build close to `g_s`
    /// between builds.
    fn formation_params(model: Arc<dyn crate::bond::BondModel>) -> Params {
        Params::new(
            2.0e-6,
            ContactModel::Linear(LinearSpringDashpot::hooke(1.0).unwrap()),
        )
        .unwrap()
        .with_gravity(Vector3::new(0.0, 0.0, -9.81))
        .unwrap()
        .with_skin(2.0e-4)
        .unwrap()
        .with_bonds(model, Arc::new(GapRule::new(2.0e-5).unwrap()))
    }

    #[test]
    fn a_formation_cycle_keeps_the_cache_a_refresh_would_build() {
        let mut w = bed_after(4_000);
        let p = formation_params(Arc::new(ConstantBondModel::new(formation_props()).unwrap()));
        crate::split::set_divisor(1 << 20);
        let mut kept = 0;
        for _ in 0..3_000 {
            let (builds, formed) = (w.verlet.builds, w.bonds.totals().formed);
            step(&p, &mut w).unwrap();
            if w.verlet.builds != builds || w.bonds.totals().formed == formed {
                continue;
            }
            assert!(w.bonds.cache.valid, "the insertion dropped the cache");
            kept += 1;
            let mut fresh = w.bonds.clone();
            fresh.cache.valid = false;
            let clock = w.bond_clock(&p);
            cycle::refresh(&mut fresh, &w.bodies, &w.contacts, &clock).unwrap();
            let (a, b) = (&w.bonds.cache, &fresh.cache);
            assert_eq!(a.index, b.index, "step {}", w.steps);
            assert_eq!(a.order, b.order, "step {}", w.steps);
            assert_eq!(a.pair_bond, b.pair_bond, "step {}", w.steps);
            assert_eq!(
                (&a.start, &a.entries),
                (&b.start, &b.entries),
                "step {}",
                w.steps
            );
        }
        crate::split::set_divisor(1);
        assert!(
            kept >= 10,
            "bonds formed between builds in only {kept} cycles"
        );
    }

    fn bonded_params() -> Params {
        let bond = bonded_params_bond();
        Params::new(
            1.0e-7,
            ContactModel::Linear(LinearSpringDashpot::hooke(1.0).unwrap()),
        )
        .unwrap()
        .with_bonds(
            Arc::new(ConstantBondModel::new(bond).unwrap()),
            Arc::new(GapRule::new(1.0e-6).unwrap()),
        )
    }

    /// A bond model that keeps, in each bond's memo, the contact point of its last update
    /// and the number of its updates, and refuses a memo whose point is not near the
    /// bond's (a memo handed to another bond: contact points of distinct bonds lie a
    /// pebble apart, a bond's own moves by far less than its radius in a step).
    struct Follower(BondProperties);

    impl crate::bond::BondModel for Follower {
        fn properties(&self, _q: &crate::bond::BondQuery) -> crate::Result<BondProperties> {
            Ok(self.0)
        }
        fn properties_memo(
            &self,
            q: &crate::bond::BondQuery,
            memo: &mut crate::bond::BondMemo,
        ) -> crate::Result<BondProperties> {
            let p = q.contact_point;
            if memo.tag == 7 {
                let kept = Point3::new(memo.slots[0], memo.slots[1], memo.slots[2]);
                // a tenth of the smallest pebble radius (0.6 mm)
                if (p - kept).norm() > 6.0e-5 {
                    return Err(crate::DemError::InvalidParameter {
                        field: "memo",
                        value: (p - kept).norm(),
                        reason: "the memo of another bond",
                    });
                }
            } else {
                assert_eq!(*memo, crate::bond::BondMemo::EMPTY, "a new bond's memo");
            }
            let count = if memo.tag == 7 { memo.slots[3] } else { 0.0 };
            *memo = crate::bond::BondMemo {
                tag: 7,
                slots: [p.x, p.y, p.z, count + 1.0, 0.0, 0.0, 0.0],
            };
            Ok(self.0)
        }
    }

    #[test]
    fn a_bond_memo_follows_its_bond_through_formations_and_checkpoints() {
        let mut w = bed_after(4_000);
        // the formation scene of the test above: bonds form between builds, so the
        // bond arrays are renumbered while the memos must stay with their bonds
        let p = formation_params(Arc::new(Follower(formation_props())));
        crate::split::set_divisor(1 << 20);
        let (mut formed_between_builds, mut first) = (0, std::collections::BTreeMap::new());
        for _ in 0..1_500 {
            let (builds, formed) = (w.verlet.builds, w.bonds.totals().formed);
            step(&p, &mut w).unwrap();
            if w.verlet.builds == builds && w.bonds.totals().formed > formed {
                formed_between_builds += 1;
            }
            // every intact bond's memo counts the cycles since its first update
            for (k, key) in w.bonds.ids.iter().enumerate() {
                let m = w.bonds.memo(k).unwrap();
                if m.tag == 7 && w.bonds.bonds[k].is_intact() {
                    let since = *first.entry(*key).or_insert(w.steps - m.slots[3] as u64);
                    assert_eq!(m.slots[3] as u64, w.steps - since, "bond {key:?}");
                }
            }
        }
        crate::split::set_divisor(1);
        assert!(formed_between_builds >= 5, "{formed_between_builds}");
        // a checkpoint holds the memos, and the run goes on from them bit for bit
        for bytes in [
            crate::io::checkpoint::to_bytes(&w).unwrap(),
            crate::io::checkpoint::to_json_bytes(&w).unwrap(),
        ] {
            let mut back = crate::io::checkpoint::from_bytes(&bytes, "memory").unwrap();
            assert_eq!(back.bonds.memo, w.bonds.memo);
            let mut ahead = w.clone();
            for _ in 0..50 {
                step(&p, &mut back).unwrap();
                step(&p, &mut ahead).unwrap();
            }
            assert_eq!(back.bonds.memo, ahead.bonds.memo);
        }
    }

    /// A model whose `with_cycle` hands over another model (`Some`), calls the cycle
    /// not at all (`None`) or twice.
    struct Prepared {
        calls: Option<u32>,
        other: ConstantBondModel,
    }

    impl crate::bond::BondModel for Prepared {
        fn properties(&self, _q: &crate::bond::BondQuery) -> crate::Result<BondProperties> {
            Ok(bonded_params_bond())
        }

        fn with_cycle(
            &self,
            _time: f64,
            cycle: &mut dyn FnMut(Option<&dyn crate::bond::BondModel>),
        ) {
            match self.calls {
                Some(1) => cycle(Some(&self.other)),
                Some(n) => (0..n).for_each(|_| cycle(None)),
                None => {}
            }
        }
    }

    /// The bond properties of [`bonded_params`].
    fn bonded_params_bond() -> BondProperties {
        BondProperties {
            normal_stiffness: 1.0e10,
            shear_stiffness: 4.0e9,
            radius: 3.0e-4,
            tensile_strength: 1.0e9,
            cohesion: 1.0e9,
            friction_angle: 0.5,
            moment_factor: 1.0,
            normal_viscosity: 0.0,
        }
    }

    #[test]
    fn the_cycle_asks_the_model_that_with_cycle_hands_over_and_refuses_a_miscount() {
        let mut w = bed();
        w.bond_touching(&bonded_params()).unwrap();
        assert!(!w.bonds.is_empty());
        let other = BondProperties {
            normal_stiffness: 2.0e10,
            ..bonded_params_bond()
        };
        let with = |calls: Option<u32>| {
            let model = Prepared {
                calls,
                other: ConstantBondModel::new(other).unwrap(),
            };
            bonded_params().with_bonds(Arc::new(model), Arc::new(GapRule::new(1.0e-6).unwrap()))
        };
        // handed over: every intact bond got the other model's properties this cycle
        let mut a = w.clone();
        step(&with(Some(1)), &mut a).unwrap();
        let got: Vec<_> = (0..a.bonds.len())
            .filter_map(|k| a.bonds.properties(k).copied())
            .collect();
        assert!(!got.is_empty());
        assert!(got.iter().all(|p| *p == other), "{:?}", got[0]);
        // never run, or run twice: an error naming the hook, not a silent cycle
        for calls in [None, Some(2)] {
            let mut b = w.clone();
            let e = step(&with(calls), &mut b).unwrap_err().to_string();
            assert!(e.contains("with_cycle"), "{calls:?}: {e}");
        }
    }

    #[test]
    fn a_bond_cycle_reuses_its_buffers() {
        let mut w = bed();
        let p = bonded_params();
        w.bond_touching(&p).unwrap();
        step(&p, &mut w).unwrap();
        let scratch = &w.bonds.cache.scratch;
        let ptrs = (scratch.coord.as_ptr(), scratch.stones.of.as_ptr());
        assert_eq!(scratch.coord.len(), w.bodies.len());
        step(&p, &mut w).unwrap();
        let scratch = &w.bonds.cache.scratch;
        assert_eq!((scratch.coord.as_ptr(), scratch.stones.of.as_ptr()), ptrs);
    }
}
