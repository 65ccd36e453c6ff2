//! Contact kernels of the step: body–body and body–wall forces under the shared kernel, mesh-wall features, and the Burgers loops.

use super::{Params, World};
use crate::contact::burgers_law::{self, BurgersLaw};
use crate::contact::{ContactLaw, ContactList, Kinematics, release, respond};
use crate::error::{DemError, Result};
use crate::periodic::{Branch, Open, WallImages};
use crate::wall::Wall;
use nalgebra::Vector3;
use rayon::prelude::*;
use std::time::Instant;

/// Contacts per parallel work item; fixed so the work split never changes results
/// (each contact is computed alone; only its storage slot is shared).
const CHUNK: usize = crate::split::CONTACTS;

/// The sphere–mesh contacts of the step ([`crate::wall::mesh_contacts`]); nothing
/// without mesh candidates. `dt` is the step the histories advance by (0 when priming).
pub(super) fn mesh_forces<L: ContactLaw>(law: &L, dt: f64, w: &mut World) {
    if w.mesh_contacts.is_empty() {
        return;
    }
    let t0 = Instant::now();
    let b = &w.bodies;
    let images = WallImages::new(&w.periodic, &w.walls.walls);
    w.mesh_contacts.forces(
        law,
        &w.walls.walls,
        &images,
        &b.position,
        &b.velocity,
        &b.angular_velocity,
        &b.radius,
        dt,
    );
    w.timings.contacts += t0.elapsed();
}

/// The contact forces of the step: the Burgers law has its own loops (chosen once per
/// step; monomorphised away for the other laws), every other law the shared kernel.
/// `advance` is false for the prime evaluation: the forces of the current state are
/// evaluated with a zero history increment (no spring increment, no work, no
/// dissipation), as LAMMPS and LIGGGHTS evaluate their setup forces without updating
/// the shear history.
#[inline(always)]
pub(super) fn contact_stage<L: ContactLaw>(
    law: &L,
    p: &Params,
    w: &mut World,
    advance: bool,
) -> Result<()> {
    match law.burgers() {
        Some(b) => burgers_forces(b, p, w, advance),
        None => {
            let dt = if advance { p.dt } else { 0.0 };
            forces(law, dt, w);
            mesh_forces(law, dt, w);
            Ok(())
        }
    }
}

/// Burgers contact forces ([`crate::contact::burgers_law`]), timed with the contacts.
pub(super) fn burgers_forces(
    law: &BurgersLaw,
    p: &Params,
    w: &mut World,
    advance: bool,
) -> Result<()> {
    if w.walls.any_mesh() {
        // The per-feature mesh histories hold no Burgers state yet: refuse rather than
        // run the mesh contacts with the instantaneous spring alone.
        return Err(DemError::InvalidParameter {
            field: "params.model",
            value: f64::NAN,
            reason: "the Burgers law does not support triangle-mesh walls; use plane or \
                     cylinder walls, or the linear or Hertz-Mindlin law",
        });
    }
    let t0 = Instant::now();
    let cycle = burgers_law::Cycle {
        dt: p.dt,
        time: w.time,
        advance,
        step: w.steps,
        hook: p.burgers_model(),
    };
    if w.periodic.is_periodic() {
        let dom = w.periodic;
        burgers_law::pair_forces(law, &cycle, &w.bodies, &mut w.contacts, &dom)?;
    } else {
        burgers_law::pair_forces(law, &cycle, &w.bodies, &mut w.contacts, &Open)?;
    }
    let images = WallImages::new(&w.periodic, &w.walls.walls);
    burgers_law::wall_forces(
        law,
        &cycle,
        &w.bodies,
        &w.walls.walls,
        &images,
        &mut w.wall_contacts,
    )?;
    w.timings.contacts += t0.elapsed();
    Ok(())
}

/// The contact forces, compiled once for open domains and once for periodic ones (the
/// choice is made here, once per step, not per contact). `dt` is the step the
/// histories advance by (0 when priming).
pub(super) fn forces<L: ContactLaw>(law: &L, dt: f64, w: &mut World) {
    if w.periodic.is_periodic() {
        let dom = w.periodic;
        contact_forces(law, &dom, dt, w);
    } else {
        contact_forces(law, &Open, dt, w);
    }
}

pub(super) fn contact_forces<L: ContactLaw, B: Branch>(
    law: &L,
    branch: &B,
    dt: f64,
    w: &mut World,
) {
    let t0 = Instant::now();
    let per_item = crate::split::len(CHUNK);
    let b = &w.bodies;
    let (pos, vel, omega, rad) = (&b.position, &b.velocity, &b.angular_velocity, &b.radius);
    let ContactList {
        pairs,
        ids,
        table,
        state,
        out,
        ..
    } = &mut w.contacts;
    let (pairs, ids, table) = (&*pairs, &*ids, &*table);
    state
        .par_chunks_mut(per_item)
        .zip(out.par_chunks_mut(per_item))
        .enumerate()
        .for_each(|(ci, (chunk, outs))| {
            let base = ci * per_item;
            for (o, (s, f)) in chunk.iter_mut().zip(outs.iter_mut()).enumerate() {
                let k = base + o;
                let [i, j] = pairs[k];
                let (i, j) = (i as usize, j as usize);
                let d = branch.branch(pos[j] - pos[i]);
                let sum = rad[i] + rad[j];
                let d2 = d.norm_squared();
                if d2 >= sum * sum {
                    if s.overlap > 0.0 {
                        let n = d / d2.sqrt();
                        let v_c = (vel[j] - omega[j].cross(&n) * rad[j])
                            - (vel[i] + omega[i].cross(&n) * rad[i]);
                        release(s, f, &v_c, &(omega[i] - omega[j]), dt);
                    }
                    continue;
                }
                let dist = d2.sqrt();
                let n = if dist > 0.0 { d / dist } else { Vector3::z() };
                let overlap = sum - dist;
                let a_i = rad[i] - 0.5 * overlap;
                let a_j = rad[j] - 0.5 * overlap;
                let v_c = (vel[j] - omega[j].cross(&n) * a_j) - (vel[i] + omega[i].cross(&n) * a_i);
                let kin = Kinematics {
                    n,
                    overlap,
                    a_i,
                    a_j,
                    v_c,
                    w_rel: omega[i] - omega[j],
                };
                respond(law, &table[ids[k] as usize], s, f, &kin, dt);
            }
        });
    let walls = &w.walls.walls;
    let images = WallImages::new(&w.periodic, walls);
    let ContactList {
        pairs,
        ids,
        table,
        state,
        out,
        ..
    } = &mut w.wall_contacts;
    let (pairs, ids, table) = (&*pairs, &*ids, &*table);
    state
        .par_chunks_mut(per_item)
        .zip(out.par_chunks_mut(per_item))
        .enumerate()
        .for_each(|(ci, (chunk, outs))| {
            let base = ci * per_item;
            for (o, (s, f)) in chunk.iter_mut().zip(outs.iter_mut()).enumerate() {
                let k = base + o;
                let [i, wk] = pairs[k];
                let i = i as usize;
                let probe = walls[wk as usize].probe(&images.of(&pos[i], wk as usize));
                let overlap = rad[i] - probe.distance;
                let n = probe.normal;
                if overlap <= 0.0 {
                    if s.overlap > 0.0 {
                        let v_c = probe.velocity - (vel[i] + omega[i].cross(&n) * rad[i]);
                        s.wall_work += 0.5 * dt * s.force.dot(&probe.velocity);
                        release(s, f, &v_c, &omega[i], dt);
                    }
                    continue;
                }
                let a_i = rad[i] - overlap;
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
                respond(law, &table[ids[k] as usize], s, f, &kin, dt);
                s.wall_work += 0.5 * dt * (f_prev + s.force).dot(&probe.velocity);
            }
        });
    w.timings.contacts += t0.elapsed();
}
