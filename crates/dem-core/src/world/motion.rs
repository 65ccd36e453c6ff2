//! Integration of the step: kick and drift of bodies and clumps, per-body force summation with damping, and the force-driven walls.

use super::{Params, World};
use crate::body::FREE;
use crate::clump::motion as clump_motion;
use crate::error::{DemError, Result};
use crate::integrate::sign;
use crate::wall::{Wall, WallKind, WallMotion};
use nalgebra::Vector3;
use rayon::prelude::*;
use std::time::Instant;

pub(super) fn kick_drift(p: &Params, w: &mut World) -> Result<()> {
    if w.clumps.is_empty() {
        return kick_drift_bodies::<false>(p, w);
    }
    kick_drift_bodies::<true>(p, w)?;
    let (dt, s, step) = (p.dt, w.mass_scale, w.steps + 1);
    clump_motion::kick_drift(&mut w.clumps, &mut w.bodies, &w.periodic, dt, s, step)
}

/// Kick and drift of the free bodies (`CLUMPS`: skip pebbles, which their clumps move).
pub(super) fn kick_drift_bodies<const CLUMPS: bool>(p: &Params, w: &mut World) -> Result<()> {
    let half = 0.5 * p.dt;
    let dt = p.dt;
    let s = w.mass_scale;
    let b = &mut w.bodies;
    let (force, torque, mass, inertia, flags, owner) =
        (&b.force, &b.torque, &b.mass, &b.inertia, &b.flags, &b.owner);
    let ok = b
        .position
        .par_iter_mut()
        .with_min_len(crate::split::len(crate::split::BODIES))
        .zip(b.velocity.par_iter_mut())
        .zip(b.angular_velocity.par_iter_mut())
        .enumerate()
        .map(|(i, ((x, v), om))| {
            if flags[i].fixed || flags[i].ghost || (CLUMPS && owner[i] != FREE) {
                return true;
            }
            *v += force[i] * (half / (s * mass[i]));
            *om += torque[i] * (half / (s * inertia[i]));
            *x += *v * dt;
            x.iter().all(|c| c.is_finite())
        })
        .reduce(|| true, |a, b| a && b);
    if !ok {
        let i = (0..b.len())
            .find(|&i| !b.position[i].iter().all(|c| c.is_finite()))
            .unwrap_or(0);
        return Err(DemError::NonFinite {
            quantity: "position",
            body: b.id[i],
            step: w.steps + 1,
        });
    }
    Ok(())
}

/// Per-body force summation, damping and the second half kick; monomorphised on
/// whether mesh contacts exist, so that scenes without them pay nothing.
pub(super) fn sum_forces(p: &Params, w: &mut World, kick: bool) -> Result<()> {
    let clumps = !w.clumps.is_empty();
    match (w.mesh_contacts.is_empty(), clumps) {
        (true, false) => sum_forces_bodies::<false, false>(p, w, kick)?,
        (false, false) => sum_forces_bodies::<true, false>(p, w, kick)?,
        (true, true) => sum_forces_bodies::<false, true>(p, w, kick)?,
        (false, true) => sum_forces_bodies::<true, true>(p, w, kick)?,
    }
    if !clumps {
        return Ok(());
    }
    let t0 = Instant::now();
    let (g, d, dt, s, step) = (p.gravity, p.damping, p.dt, w.mass_scale, w.steps);
    let dom = w.periodic;
    let r =
        clump_motion::sum_and_kick(&mut w.clumps, &mut w.bodies, &dom, &g, d, dt, s, kick, step);
    w.timings.integration += t0.elapsed();
    r
}

/// Force summation, damping and kick of the bodies (`MESH`: add the sphere–mesh
/// contacts; `CLUMPS`: pebbles get their contact and bond forces only, no gravity,
/// damping or kick; their clumps take them).
pub(super) fn sum_forces_bodies<const MESH: bool, const CLUMPS: bool>(
    p: &Params,
    w: &mut World,
    kick: bool,
) -> Result<()> {
    let t0 = Instant::now();
    let half = 0.5 * p.dt;
    let dt = p.dt;
    let g = p.gravity;
    let damp = p.damping;
    let s = w.mass_scale;
    let csr = &w.csr;
    let (cs, ws) = (&w.contacts.out, &w.wall_contacts.out);
    let bonds = &w.bonds;
    let mesh = &w.mesh_contacts;
    let b = &mut w.bodies;
    let (mass, inertia, flags, owner) = (&b.mass, &b.inertia, &b.flags, &b.owner);
    let ok = b
        .force
        .par_iter_mut()
        .with_min_len(crate::split::len(crate::split::FORCE_SUMS))
        .zip(b.torque.par_iter_mut())
        .zip(b.velocity.par_iter_mut())
        .zip(b.angular_velocity.par_iter_mut())
        .zip(b.damping_dissipated.par_iter_mut())
        .enumerate()
        .map(|(i, ((((f_out, t_out), v), om), diss))| {
            let pebble = CLUMPS && owner[i] != FREE;
            let mut f = if pebble {
                Vector3::zeros()
            } else {
                g * mass[i]
            };
            let mut t = Vector3::zeros();
            let (a, e) = (csr.start[i] as usize, csr.start[i + 1] as usize);
            for &entry in &csr.entries[a..e] {
                let c = &cs[(entry >> 1) as usize];
                if entry & 1 == 0 {
                    f += c.force;
                    t += c.torque_i;
                } else {
                    f -= c.force;
                    t += c.torque_j;
                }
            }
            let (a, e) = (csr.wall_start[i] as usize, csr.wall_start[i + 1] as usize);
            for c in &ws[a..e] {
                f += c.force;
                t += c.torque_i;
            }
            if MESH {
                mesh.add_to(i, &mut f, &mut t);
            }
            bonds.add_to(i, &mut f, &mut t);
            let movable = !(flags[i].fixed || flags[i].ghost || pebble);
            if movable && (damp.local > 0.0 || damp.global > 0.0) {
                let mut fd = Vector3::zeros();
                let mut td = Vector3::zeros();
                if damp.local > 0.0 {
                    for k in 0..3 {
                        fd[k] = -damp.local * f[k].abs() * sign(v[k]);
                        td[k] = -damp.local * t[k].abs() * sign(om[k]);
                    }
                }
                if damp.global > 0.0 {
                    fd -= *v * (damp.global * s * mass[i]);
                    td -= *om * (damp.global * s * inertia[i]);
                }
                // Booked over the step the damping acts for; the prime evaluation
                // (no kick) spans no time.
                if kick {
                    *diss -= (fd.dot(v) + td.dot(om)) * dt;
                }
                f += fd;
                t += td;
            }
            *f_out = f;
            *t_out = t;
            let finite = f.iter().chain(t.iter()).all(|c| c.is_finite());
            if kick && movable {
                *v += f * (half / (s * mass[i]));
                *om += t * (half / (s * inertia[i]));
            }
            finite
        })
        .reduce(|| true, |a, b| a && b);
    w.timings.integration += t0.elapsed();
    if !ok {
        let b = &w.bodies;
        let bad = |v: &Vector3<f64>| !v.iter().all(|c| c.is_finite());
        let (i, q) = (0..b.len())
            .find_map(|i| {
                if bad(&b.force[i]) {
                    Some((i, "force"))
                } else if bad(&b.torque[i]) {
                    Some((i, "torque"))
                } else {
                    None
                }
            })
            .unwrap_or((0, "force"));
        if let Some(c) = b.clump_of(i) {
            return Err(DemError::ClumpNonFinite {
                quantity: q,
                clump: w.clumps.id(c),
                step: w.steps,
            });
        }
        return Err(DemError::NonFinite {
            quantity: q,
            body: b.id[i],
            step: w.steps,
        });
    }
    Ok(())
}

/// The force-driven walls' reactions (every contact of each wall, summed in list
/// order) and their second half kick ([`crate::wall::motion`]); nothing without
/// driven walls.
pub(super) fn drive_walls(p: &Params, w: &mut World, kick: bool) -> Result<()> {
    if !w.walls.any_driven() {
        return Ok(());
    }
    let mut reaction = vec![Vector3::zeros(); w.walls.len()];
    let list = &w.wall_contacts;
    for (&[_, k], o) in list.pairs.iter().zip(&list.out) {
        reaction[k as usize] -= o.force;
    }
    w.mesh_contacts.reactions_into(&mut reaction);
    let torque = free_spin_torques(w);
    match w.walls.drive(&reaction, &torque, &p.gravity, p.dt, kick) {
        Some(wall) => Err(DemError::WallNonFinite {
            wall,
            step: w.steps,
        }),
        None => Ok(()),
    }
}

/// The axial torque of the contacts on each freely spinning drum,
/// `τ = â·Σ_c [(y_c − p) × (−F_c) − M_{r,c}]`, in contact-list order
/// ([`crate::wall::motion`], "Free spin"); zeros for every other wall.
fn free_spin_torques(w: &World) -> Vec<f64> {
    let mut torque = vec![0.0; w.walls.len()];
    if !w.walls.any_free_spin() {
        return torque;
    }
    let list = &w.wall_contacts;
    let images = crate::periodic::WallImages::new(&w.periodic, &w.walls.walls);
    for ((&[i, k], o), s) in list.pairs.iter().zip(&list.out).zip(&list.state) {
        let (i, k) = (i as usize, k as usize);
        let WallKind::Cylinder(c) = &w.walls.walls[k] else {
            continue;
        };
        if !matches!(w.walls.motion(k), WallMotion::Driven(d) if d.free_spin()) || s.overlap <= 0.0
        {
            continue;
        }
        let x = images.of(&w.bodies.position[i], k);
        let probe = c.probe(&x);
        let y = x + probe.normal * probe.distance;
        let tau = (y - c.centre().coords).cross(&(-o.force)) - s.rolling;
        torque[k] += tau.dot(&c.axis());
    }
    torque
}
