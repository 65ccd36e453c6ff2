//! The bond stage of the step: coordination numbers and the bond cycle ([`crate::bond::cycle`]).

use super::{Params, World};
use crate::bond::cycle::{self, Stones};
use crate::error::Result;
use crate::periodic::Open;
use rayon::prelude::*;
use std::time::Instant;

/// Touching contacts (body and wall) per body, storage order, in parallel over the
/// per-body contact index: the coordination numbers the bond hook receives.
pub(super) fn coordination(w: &World) -> Vec<u32> {
    let (csr, cs, ws) = (&w.csr, &w.contacts.state, &w.wall_contacts.state);
    let ms = &w.mesh_contacts;
    (0..w.bodies.len())
        .into_par_iter()
        .with_min_len(crate::split::len(crate::split::BODIES))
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

/// The stones of a world with clumps (`None` without): each clump is a stone, each
/// free sphere its own.
pub(super) fn stones(w: &World) -> Option<Stones> {
    if w.clumps.is_empty() {
        return None;
    }
    let (b, c) = (&w.bodies, &w.clumps);
    let nc = c.len();
    let of: Vec<u32> = (0..b.len())
        .map(|i| match b.clump_of(i) {
            Some(k) => k as u32,
            None => (nc + i) as u32,
        })
        .collect();
    let ball = |v: f64| (3.0 * v / (4.0 * std::f64::consts::PI)).cbrt();
    let mut centre: Vec<_> = (0..nc).map(|k| c.position(k).coords).collect();
    let mut radius: Vec<f64> = (0..nc).map(|k| ball(c.volume(k))).collect();
    centre.extend_from_slice(&b.position);
    radius.extend_from_slice(&b.radius);
    Some(Stones { of, centre, radius })
}

/// Stone-level coordination numbers, per body (storage order): each body gets its
/// stone's count of distinct other stones in touching contact, plus one per wall (plane
/// or drum) it touches and one if any of its pebbles touches a mesh.
pub(super) fn stone_coordination(w: &World, s: &Stones) -> Vec<u32> {
    let cs = &w.contacts;
    let mut keys: Vec<u64> = Vec::new();
    let key = |a: u32, b: u32| (u64::from(a) << 32) | u64::from(b);
    for (k, st) in cs.state.iter().enumerate() {
        if st.overlap > 0.0 {
            let [i, j] = cs.pairs[k];
            let (a, b) = (s.of[i as usize], s.of[j as usize]);
            if a != b {
                keys.push(key(a, b));
                keys.push(key(b, a));
            }
        }
    }
    // Walls take ids above every stone's.
    let nstones = s.centre.len() as u32;
    let ws = &w.wall_contacts;
    for (k, st) in ws.state.iter().enumerate() {
        if st.overlap > 0.0 {
            let [i, wall] = ws.pairs[k];
            keys.push(key(s.of[i as usize], nstones + 1 + wall));
        }
    }
    if !w.mesh_contacts.is_empty() {
        for i in 0..w.bodies.len() {
            if w.mesh_contacts.count_of(i) > 0 {
                keys.push(key(s.of[i], nstones));
            }
        }
    }
    keys.sort_unstable();
    keys.dedup();
    let mut per_stone = vec![0u32; s.centre.len()];
    for k in keys {
        per_stone[(k >> 32) as usize] += 1;
    }
    s.of.iter().map(|&a| per_stone[a as usize]).collect()
}

/// The bond work of the cycle ([`crate::bond::cycle`]), timed with the contacts.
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
    let stones = if wants_coordination { stones(w) } else { None };
    let coord = match (&stones, wants_coordination) {
        (Some(s), _) => stone_coordination(w, s),
        (None, true) => coordination(w),
        (None, false) => Vec::new(),
    };
    let (hooks, bodies, contacts, bonds) = (p.bonds.as_ref(), &w.bodies, &w.contacts, &mut w.bonds);
    let st = stones.as_ref();
    let r = if w.periodic.is_periodic() {
        let dom = w.periodic;
        cycle::run(
            &dom, hooks, bodies, contacts, bonds, &coord, st, &clock, advance,
        )
    } else {
        cycle::run(
            &Open, hooks, bodies, contacts, bonds, &coord, st, &clock, advance,
        )
    };
    w.timings.contacts += t0.elapsed();
    r
}
