//! The motion of clumps within a step: the wrench of the pebble forces, damping,
//! velocity Verlet for the centre of mass, the symplectic rotor for the orientation,
//! and the pebbles placed from the clump.
//!
//! Per step of length `Δt`, with mass scaling `s` (inertial `M̃ = sM`, `Ĩ = sI`):
//!
//! 1. `v_c ← v_c + (Δt/2) F/M̃`; `L ← L + (Δt/2) T/s`
//!    ([`crate::integrate::rotation::RigidRotor::kick`], `L` the physical angular
//!    momentum `I ω`);
//! 2. `x_c ← x_c + Δt v_c`; [`crate::integrate::rotation::RigidRotor::drift`] over
//!    `Δt`; then every pebble `x_k = x_c + q·p_k`, `ω_k = ω`, and the velocity the
//!    contact laws see, the chord velocity `v_k = (x_k^{n+1} − x_k^n)/Δt` (below);
//! 3. pebble forces `f_k` and torques `t_k` (contacts, walls, bonds; no gravity),
//!    then, in the clump's pebble order, `F = Σ_k f_k + M g`,
//!    `T = Σ_k [(x_k − x_c) × f_k + t_k]` ([`Wrench`]); damping on `F`, `T`;
//! 4. the second half kick of step 1, and the pebble velocities
//!    `v_k = v_c + ω × (x_k − x_c)`, `ω_k = ω` (what a step leaves in the body set).
//!
//! The chord velocity of step 2 is the pebble's mean velocity over the step, as the
//! half-step velocity `v_{n+1/2} = (x^{n+1} − x^n)/Δt` is for a sphere; it differs
//! from the rigid-body velocity `v_c + ω × (x_k − x_c)` at the end of the drift by
//! `O(Δt)` (the lever arm turns during the step). With it the trapezoid work that the
//! contact kernel books, `(Δt/2)(F_prev + F)·v_c`, is the work along the pebble's
//! actual path, so the dissipation account of a clump against a wall is second order
//! in `Δt`; with the end-of-drift velocity it was first order (measured: an elastic
//! clump bouncing off a plane, 3.6·10⁻⁵, 9·10⁻⁶, 2.3·10⁻⁶ of the energy at 10, 5,
//! 2.5 % of the critical step, against a first-order error before).
//!
//! Local damping acts per component of the clump's `F` and `T` (`−α|F_k| sign v_k`,
//! `−α|T_k| sign ω_k`), global damping as `−c M̃ v_c` and `−c Ĩω = −c s L`. Work in
//! parallel is per clump (a clump sums its own pebbles in a fixed order) or per pebble
//! (placement), so results do not depend on the number of threads.

use super::rigid::Wrench;
use super::set::{ClumpSet, Frame};
use crate::body::{BodySet, FREE};
use crate::error::{DemError, Result};
use crate::integrate::{Damping, sign};
use crate::periodic::PeriodicDomain;
use nalgebra::{Point3, Vector3};
use rayon::prelude::*;

/// Clumps per parallel work item.
const MIN_LEN: usize = crate::split::CLUMPS;

fn finite(v: &Vector3<f64>) -> bool {
    v.iter().all(|c| c.is_finite())
}

/// Steps 1 and 2: half kick, drift, rotor drift, pebbles placed. `step` is the number
/// of the step being taken (for errors). In a periodic `domain` the centre of mass is
/// wrapped into the box after the drift and each pebble is stored wrapped, its chord
/// velocity taken through the minimum image (a pebble that crosses a face does not
/// see a jump of one period).
pub(crate) fn kick_drift(
    clumps: &mut ClumpSet,
    bodies: &mut BodySet,
    domain: &PeriodicDomain,
    dt: f64,
    s: f64,
    step: u64,
) -> Result<()> {
    let half = 0.5 * dt;
    clumps.frame.resize(clumps.id.len(), Frame::default());
    let (force, torque, mass) = (&clumps.force, &clumps.torque, &clumps.mass);
    let ok = clumps
        .position
        .par_iter_mut()
        .with_min_len(crate::split::len(MIN_LEN))
        .zip(clumps.velocity.par_iter_mut())
        .zip(clumps.rotor.par_iter_mut())
        .zip(clumps.frame.par_iter_mut())
        .enumerate()
        .map(|(c, (((x, v), rotor), frame))| {
            *v += force[c] * (half / (s * mass[c]));
            rotor.kick(&torque[c], half / s);
            *x += *v * dt;
            domain.wrap(x);
            rotor.drift(dt);
            *frame = Frame::of(rotor, *x, *v);
            finite(x) && rotor.orientation.coords.iter().all(|c| c.is_finite())
        })
        .reduce(|| true, |a, b| a && b);
    if !ok {
        let c = (0..clumps.len())
            .find(|&c| {
                !(finite(&clumps.position[c])
                    && clumps.rotor[c]
                        .orientation
                        .coords
                        .iter()
                        .all(|x| x.is_finite()))
            })
            .unwrap_or(0);
        return Err(DemError::ClumpNonFinite {
            quantity: "position or orientation",
            clump: clumps.id[c],
            step,
        });
    }
    place_pebbles(clumps, bodies, domain, Some(dt));
    Ok(())
}

/// Pebble velocities and angular velocities from the clump state, in parallel over
/// bodies; with `drift = Some(dt)` the positions too, and the velocity is then the
/// chord velocity of the step (see the module docs).
pub(crate) fn place_pebbles(
    clumps: &mut ClumpSet,
    bodies: &mut BodySet,
    domain: &PeriodicDomain,
    drift: Option<f64>,
) {
    clumps.refresh_levers(bodies);
    let owner = &bodies.owner;
    let (frame, lever) = (&clumps.frame, &clumps.lever);
    bodies
        .position
        .par_iter_mut()
        .with_min_len(crate::split::len(crate::split::BODIES))
        .zip(bodies.velocity.par_iter_mut())
        .zip(bodies.angular_velocity.par_iter_mut())
        .enumerate()
        .for_each(|(i, ((x, v), om))| {
            let c = owner[i];
            if c == FREE {
                return;
            }
            let f = &frame[c as usize];
            let r = f.rotation * lever[i];
            let w = f.omega;
            match drift {
                Some(dt) => {
                    let x_new = f.centre + r;
                    *v = domain.min_image(x_new - *x) / dt;
                    *x = domain.wrapped(x_new);
                }
                None => *v = f.velocity + w.cross(&r),
            }
            *om = w;
        });
}

/// Steps 3 and 4: the clump wrench from the pebble forces already summed per body,
/// gravity on `M`, damping, and (when `kick`) the second half kick and the pebble
/// velocities. `step` is the number of the step just taken (for errors). Lever arms
/// `x_k − x_c` are minimum images in a periodic `domain`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn sum_and_kick(
    clumps: &mut ClumpSet,
    bodies: &mut BodySet,
    domain: &PeriodicDomain,
    gravity: &Vector3<f64>,
    damp: Damping,
    dt: f64,
    s: f64,
    kick: bool,
    step: u64,
) -> Result<()> {
    let half = 0.5 * dt;
    let b = &*bodies;
    clumps.frame.resize(clumps.id.len(), Frame::default());
    let ClumpSet {
        position,
        velocity,
        rotor,
        mass,
        force,
        torque,
        damping_dissipated,
        start,
        member,
        frame,
        ..
    } = clumps;
    let (position, mass, start, member) = (&*position, &*mass, &*start, &*member);
    let n_slots = member.len();
    let ok = force
        .par_iter_mut()
        .with_min_len(crate::split::len(MIN_LEN))
        .zip(torque.par_iter_mut())
        .zip(velocity.par_iter_mut())
        .zip(rotor.par_iter_mut())
        .zip(damping_dissipated.par_iter_mut())
        .zip(frame.par_iter_mut())
        .enumerate()
        .map(|(c, (((((f_out, t_out), v), rot), diss), fr))| {
            let xc = Point3::from(position[c]);
            let mut w = Wrench::zero();
            let a = start[c] as usize;
            let e = start.get(c + 1).map_or(n_slots, |&x| x as usize);
            for &i in &member[a..e] {
                let i = i as usize;
                let arm = domain.min_image(b.position[i] - xc.coords);
                w.add_force_at(&xc, &Point3::from(xc.coords + arm), &b.force[i]);
                w.add_torque(&b.torque[i]);
            }
            let mut f = w.force + gravity * mass[c];
            let mut t = w.torque;
            if damp.local > 0.0 || damp.global > 0.0 {
                let om = rot.angular_velocity();
                let mut fd = Vector3::zeros();
                let mut td = Vector3::zeros();
                if damp.local > 0.0 {
                    for k in 0..3 {
                        fd[k] = -damp.local * f[k].abs() * sign(v[k]);
                        td[k] = -damp.local * t[k].abs() * sign(om[k]);
                    }
                }
                if damp.global > 0.0 {
                    fd -= *v * (damp.global * s * mass[c]);
                    td -= rot.space_momentum() * (damp.global * s);
                }
                // Booked over the step the damping acts for; the prime evaluation
                // (no kick) spans no time.
                if kick {
                    *diss -= (fd.dot(v) + td.dot(&om)) * dt;
                }
                f += fd;
                t += td;
            }
            *f_out = f;
            *t_out = t;
            let ok = finite(&f) && finite(&t);
            if kick {
                *v += f * (half / (s * mass[c]));
                rot.kick(&t, half / s);
                fr.omega = fr.rotation * rot.body_angular_velocity();
                fr.velocity = *v;
            }
            ok
        })
        .reduce(|| true, |a, b| a && b);
    if !ok {
        let (c, q) = (0..clumps.len())
            .find_map(|c| {
                if !finite(&clumps.force[c]) {
                    Some((c, "force"))
                } else if !finite(&clumps.torque[c]) {
                    Some((c, "torque"))
                } else {
                    None
                }
            })
            .unwrap_or((0, "force"));
        return Err(DemError::ClumpNonFinite {
            quantity: q,
            clump: clumps.id[c],
            step,
        });
    }
    if kick {
        place_pebbles(clumps, bodies, domain, None);
    }
    Ok(())
}

/// Adds each clump's sum of its pebbles' critical-step terms to its first pebble and
/// clears the others, so that the per-body bound of the critical step becomes a
/// per-clump bound (`ω² ≤ Σ_c k_c/m*_c` over every contact of the clump).
pub(crate) fn gather_bounds(
    clumps: &ClumpSet,
    bound: &mut [f64],
    zeta: &mut [f64],
    count: &mut [u32],
) {
    for c in 0..clumps.len() {
        let slots = clumps.slots(c);
        let pebbles = &clumps.member[slots];
        let Some((&first, rest)) = pebbles.split_first() else {
            continue;
        };
        let first = first as usize;
        for &i in rest {
            let i = i as usize;
            bound[first] += bound[i];
            zeta[first] = zeta[first].max(zeta[i]);
            count[first] += count[i];
            bound[i] = 0.0;
            count[i] = 0;
        }
    }
}

/// Kinetic (translational, rotational), gravitational and damping energy of the
/// clumps, J: `½M̃v_c²`, `s·Σ L_k²/(2I_k)`, `−M g·x_c`.
pub(crate) fn energy(clumps: &ClumpSet, gravity: &Vector3<f64>, s: f64) -> [f64; 4] {
    let mut e = [0.0; 4];
    for c in 0..clumps.len() {
        e[0] += 0.5 * s * clumps.mass[c] * clumps.velocity[c].norm_squared();
        e[1] += s * clumps.rotor[c].kinetic_energy();
        e[2] -= clumps.mass[c] * gravity.dot(&clumps.position[c]);
        e[3] += clumps.damping_dissipated[c];
    }
    e
}

/// Number of distinct pairs of clumps with at least one touching pebble contact.
pub(crate) fn touching_pairs(
    owner: &[u32],
    pairs: &[[u32; 2]],
    touching: impl Fn(usize) -> bool,
) -> usize {
    let mut p: Vec<(u32, u32)> = pairs
        .iter()
        .enumerate()
        .filter_map(|(k, &[i, j])| {
            let (a, b) = (owner[i as usize], owner[j as usize]);
            (a != FREE && b != FREE && touching(k)).then(|| (a.min(b), a.max(b)))
        })
        .collect();
    p.sort_unstable();
    p.dedup();
    p.len()
}
