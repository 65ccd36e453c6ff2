//! The bond stage of the step: coordination numbers and the bond cycle ([`crate::bond::cycle`]).

use super::{Params, World};
use crate::bond::cycle;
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
