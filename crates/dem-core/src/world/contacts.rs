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
        touching,
        ..
    } = &mut w.contacts;
    let (pairs, ids, table) = (&*pairs, &*ids, &*table);
    state
        .par_chunks_mut(per_item)
        .zip(out.par_chunks_mut(per_item))
        .zip(touching.par_chunks_mut(per_item))
        .enumerate()
        .for_each(|(ci, ((chunk, outs), touch))| {
            let base = ci * per_item;
            let entries = chunk.iter_mut().zip(outs.iter_mut()).zip(touch.iter_mut());
            for (o, ((s, f), t)) in entries.enumerate() {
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
                    *t = s.overlap > 0.0;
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
                *t = s.overlap > 0.0;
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
        touching,
        ..
    } = &mut w.wall_contacts;
    let (pairs, ids, table) = (&*pairs, &*ids, &*table);
    state
        .par_chunks_mut(per_item)
        .zip(out.par_chunks_mut(per_item))
        .zip(touching.par_chunks_mut(per_item))
        .enumerate()
        .for_each(|(ci, ((chunk, outs), touch))| {
            let base = ci * per_item;
            let entries = chunk.iter_mut().zip(outs.iter_mut()).zip(touch.iter_mut());
            for (o, ((s, f), t)) in entries.enumerate() {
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
                    *t = s.overlap > 0.0;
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
                *t = s.overlap > 0.0;
                s.wall_work += 0.5 * dt * (f_prev + s.force).dot(&probe.velocity);
            }
        });
    w.timings.contacts += t0.elapsed();
}

#[cfg(test)]
mod tests {
    use crate::contact::burgers::{Burgers, BurgersContact};
    use crate::contact::burgers_law::BurgersLaw;
    use crate::{
        BodyBuilder, ContactModel, LinearSpringDashpot, Material, MaterialTable, Params, PlaneWall,
        WallKind, World, step,
    };
    use nalgebra::{Point3, Vector3};

    /// Spheres dropped on a floor and thrown at each other in pairs, so that body and
    /// wall contacts are made, broken and made again: the scene of the touching flags'
    /// test.
    fn bouncing() -> World {
        let m = Material::new(1.0e6, 0.3, 2500.0)
            .and_then(|m| m.with_restitution(0.8))
            .unwrap();
        let mut w = World::new(MaterialTable::new(vec![m]).unwrap());
        w.add_wall(WallKind::Plane(
            PlaneWall::new(Point3::origin(), Vector3::z(), 0).unwrap(),
        ))
        .unwrap();
        let r = 0.001;
        for k in 0..6 {
            let x = 0.005 * k as f64;
            // a sphere falling on the floor from 0.5 mm up
            w.add_body(BodyBuilder::sphere(r).position(Point3::new(x, 0.0, 1.5 * r)))
                .unwrap();
            // two spheres high above the floor, approaching each other at 0.4 m/s
            for (y, v) in [(0.01, 0.2), (0.01 + 2.1 * r, -0.2)] {
                w.add_body(
                    BodyBuilder::sphere(r)
                        .position(Point3::new(x, y, 0.02))
                        .velocity(Vector3::new(0.0, v, 0.0)),
                )
                .unwrap();
            }
        }
        w
    }

    /// Steps `p` on the bouncing scene, checking after every step that each list's
    /// flag is its state's overlap; returns how many times a pair flag and a wall flag
    /// went from touching to apart.
    fn flags_follow_the_overlaps(p: &Params, steps: usize) -> (usize, usize) {
        let mut w = bouncing();
        let mut was: [Vec<bool>; 2] = Default::default();
        let mut released = [0usize; 2];
        for n in 0..steps {
            step(p, &mut w).unwrap();
            for (l, list) in [&w.contacts, &w.wall_contacts].into_iter().enumerate() {
                assert_eq!(list.touching.len(), list.state.len(), "step {n}");
                for (k, s) in list.state.iter().enumerate() {
                    assert_eq!(
                        list.touching[k],
                        s.overlap > 0.0,
                        "list {l}, entry {k}, step {n}"
                    );
                }
                // the lists are rebuilt only when the skin is used up: compare entry by
                // entry while the length holds (a rebuild at the moment of a release
                // only hides that release from the count)
                if was[l].len() == list.touching.len() {
                    released[l] += was[l]
                        .iter()
                        .zip(&list.touching)
                        .filter(|&(&a, &b)| a && !b)
                        .count();
                }
                was[l] = list.touching.clone();
            }
        }
        // and after a checkpoint's round trip, where the flags are not saved
        let bytes = crate::io::checkpoint::to_bytes(&w).unwrap();
        let r = crate::io::checkpoint::from_bytes(&bytes, "bouncing").unwrap();
        for list in [&r.contacts, &r.wall_contacts] {
            let want: Vec<bool> = list.state.iter().map(|s| s.overlap > 0.0).collect();
            assert_eq!(list.touching, want);
        }
        (released[0], released[1])
    }

    #[test]
    fn the_touching_flags_are_the_overlaps_under_every_kernel() {
        // 0.4 m/s closing speed, 1 mm spheres: contacts of about 50 µs, resolved by
        // 2 µs steps; 20 ms lets each pair bounce apart and each floor sphere bounce.
        let (dt, steps) = (2.0e-6, 10_000);
        let linear = Params::new(
            dt,
            ContactModel::Linear(LinearSpringDashpot::hooke(1.0).unwrap()),
        )
        .unwrap()
        .with_gravity(Vector3::new(0.0, 0.0, -9.81))
        .unwrap();
        // Nearly elastic Burgers elements (a stiff, lightly damped Kelvin part in series
        // with a Maxwell part that hardly creeps), so that its contacts rebound too.
        let burgers = BurgersContact {
            normal: Burgers::new(1.0e4, 1.0e6, 1.0e5, 1.0e-2).unwrap(),
            shear: Burgers::new(4.0e3, 4.0e5, 4.0e4, 4.0e-3).unwrap(),
        };
        let burgers = Params::new(dt, ContactModel::Burgers(BurgersLaw::new(burgers)))
            .unwrap()
            .with_gravity(Vector3::new(0.0, 0.0, -9.81))
            .unwrap();
        for (name, p) in [("linear", linear), ("burgers", burgers)] {
            let (pairs, walls) = flags_follow_the_overlaps(&p, steps);
            // the check must have seen contacts end, in both lists, or a kernel that
            // never clears a flag would pass it
            assert!(
                pairs >= 6 && walls >= 1,
                "{name}: {pairs} pair and {walls} wall releases"
            );
        }
    }
}
