//! The step pipeline: one function, read top to bottom.

use super::{Params, World};
use super::{
    bonds::bond_cycle,
    contacts::contact_stage,
    motion::{drive_walls, kick_drift, sum_forces},
};
use crate::contact::{ContactLaw, ContactModel};
use crate::error::Result;
use crate::periodic;
use std::time::Instant;

/// Advances `world` by one step of `params.dt` (velocity Verlet; see
/// [`crate::integrate`]). Stops with an error naming the body and step when a force,
/// torque or position becomes non-finite, and (by default) when the step exceeds the
/// critical step of a contact.
pub fn step(params: &Params, world: &mut World) -> Result<()> {
    match &params.model {
        ContactModel::Linear(l) => step_with(l, params, world),
        ContactModel::HertzMindlin(h) => step_with(h, params, world),
        ContactModel::Burgers(b) => step_with(b, params, world),
    }
}

pub(super) fn step_with<L: ContactLaw>(law: &L, p: &Params, w: &mut World) -> Result<()> {
    if !w.primed {
        w.rebuild(law, p)?;
        contact_stage(law, p, w, false)?;
        bond_cycle(p, w, false)?;
        sum_forces(p, w, false)?;
        drive_walls(p, w, false)?;
        w.primed = true;
    }
    let t0 = Instant::now();
    kick_drift(p, w)?;
    if w.periodic.is_periodic() {
        periodic::wrap_all(&w.periodic, &mut w.bodies.position);
    }
    w.walls.advance(p.dt);
    w.steps += 1;
    w.time = w.steps as f64 * p.dt;
    let t1 = Instant::now();
    w.timings.integration += t1 - t0;
    if w.needs_rebuild(p) {
        w.rebuild(law, p)?;
    }
    contact_stage(law, p, w, true)?;
    bond_cycle(p, w, true)?;
    sum_forces(p, w, true)?;
    drive_walls(p, w, true)
}
