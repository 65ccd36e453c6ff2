//! The step pipeline: one function, read top to bottom.

use super::rebuild::Rebuild;
use super::{Epoch, Params, World};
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
///
/// # Threads
///
/// A step runs its loops on the rayon pool it is called from: the global pool, or the
/// one of an enclosing `ThreadPool::install`; the bits do not depend on its size. Call
/// it from a worker of the pool (inside `install`): a loop started there runs in
/// place, while one started from another thread is queued to the pool and waited for,
/// and a step runs dozens of loops. `ihc run` does so; on the 24 cm reduced slab
/// (3,150 stones), 5,000 cycles took 1.34 times as long, on 1 and on 2 threads, when
/// stepped from the main thread.
pub fn step(params: &Params, world: &mut World) -> Result<()> {
    match &params.model {
        ContactModel::Linear(l) => step_with(l, params, world),
        ContactModel::HertzMindlin(h) => step_with(h, params, world),
        ContactModel::Burgers(b) => step_with(b, params, world),
    }
}

/// Evaluates the forces of the current state without advancing time or any history
/// (LAMMPS `run 0`): contact, bond and wall forces become readable, and the next
/// [`step`] starts from them. Nothing to do when the forces are current (after a
/// step, with no change from outside since).
pub fn evaluate(params: &Params, world: &mut World) -> Result<()> {
    match &params.model {
        ContactModel::Linear(l) => prime(l, params, world),
        ContactModel::HertzMindlin(h) => prime(h, params, world),
        ContactModel::Burgers(b) => prime(b, params, world),
    }
}

/// The prime evaluation: the forces of the current state after a change from outside
/// (bodies, walls, mass scale, periodic domain, a loaded checkpoint), with no history
/// increment, no work and no dissipation booked (velocity Verlet needs `F_n` before
/// the first half kick).
fn prime<L: ContactLaw>(law: &L, p: &Params, w: &mut World) -> Result<()> {
    if w.primed {
        return Ok(());
    }
    w.rebuild(law, p)?;
    contact_stage(law, p, w, false)?;
    bond_cycle(p, w, false)?;
    sum_forces(p, w, false)?;
    drive_walls(p, w, false)?;
    w.primed = true;
    Ok(())
}

/// One velocity-Verlet step: half kick and drift, walls moved, time advanced, the
/// neighbour list rebuilt when the skin is used up, then the forces of the new state
/// (contacts, bonds, per-body sums with the second half kick, driven walls).
pub(super) fn step_with<L: ContactLaw>(law: &L, p: &Params, w: &mut World) -> Result<()> {
    prime(law, p, w)?;
    let t0 = Instant::now();
    kick_drift(p, w)?;
    if w.periodic.is_periodic() {
        periodic::wrap_all(&w.periodic, &mut w.bodies.position);
    }
    w.walls.advance(p.dt);
    if w.epoch.dt != p.dt {
        w.epoch = Epoch {
            time: w.time,
            step: w.steps,
            dt: p.dt,
        };
    }
    w.steps += 1;
    w.time = w.epoch.time + (w.steps - w.epoch.step) as f64 * p.dt;
    let t1 = Instant::now();
    w.timings.integration += t1 - t0;
    match w.needs_rebuild(p) {
        Rebuild::Everything => w.rebuild(law, p)?,
        Rebuild::Walls => w.rebuild_walls(law, p)?,
        Rebuild::Nothing => {}
    }
    contact_stage(law, p, w, true)?;
    bond_cycle(p, w, true)?;
    sum_forces(p, w, true)?;
    drive_walls(p, w, true)
}
