//! Verification cases of the Burgers contact law in the `dem-core` engine (through
//! `step`, a sphere against a plane wall), against closed forms and an independent
//! integration written here (Itasca PFC "Burger's model": Kelvin and Maxwell elements in
//! series, tension switch, Coulomb slider):
//!
//! - creep of a sphere pressed by a constant force `F`:
//!   `δ(t) = F/K_m + F t/C_m + (F/K_k)(1 − e^{−K_k t/C_k})`;
//! - the same at `Δt = 100` dashpot times (Kelvin and Maxwell both 10 ms): bounded, and
//!   the long-time creep rate `F/C_m`;
//! - a sphere sliding down a steep "incline" (gravity with a tangential part twice the
//!   normal one, `μ = 0.3 < tan θ/3.5`, so it slides rather than rolls): friction
//!   `μ·F_n`, acceleration `g_t − μ g_n`;
//! - a sphere pushed into the plane and pulled back at a prescribed speed: with the
//!   tension switch on the force follows the Burgers law into tension (reference: RK4
//!   of `u̇_k = (f − K_k u_k)/C_k`, `ḟ = K_m(u̇ − u̇_k − f/C_m)`); off, it never pulls.

use crate::case::{Case, CaseError, Context, err};
use crate::record::Row;
use dem_core::contact::burgers::{Burgers, BurgersContact};
use dem_core::na::{Point3, Vector3};
use dem_core::{
    BodyBuilder, BurgersLaw, ContactModel, Damping, Material, MaterialTable, Params, PlaneWall,
    WallKind, World, step,
};
use std::f64::consts::PI;

/// The constants of one element.
#[derive(Clone, Copy)]
struct Elem {
    km: f64,
    cm: f64,
    kk: f64,
    ck: f64,
}

impl Elem {
    fn burgers(&self) -> Result<Burgers, CaseError> {
        Burgers::new(self.km, self.cm, self.kk, self.ck).map_err(err("burgers"))
    }
    /// `δ(t) = F/K_m + F t/C_m + (F/K_k)(1 − e^{−K_k t/C_k})`, written out here.
    fn creep(&self, f: f64, t: f64) -> f64 {
        f / self.km + f * t / self.cm + f / self.kk * (1.0 - (-t * self.kk / self.ck).exp())
    }
    /// Compliance of one Crank–Nicolson step `Δt` (m/N):
    /// `1/K_m + Δt/(2C_m) + Δt/(2C_k(1 + K_kΔt/(2C_k)))`.
    fn step_compliance(&self, dt: f64) -> f64 {
        1.0 / self.km
            + dt / (2.0 * self.cm)
            + dt / (2.0 * self.ck * (1.0 + self.kk * dt / (2.0 * self.ck)))
    }
}

/// Mastic-like: Maxwell 0.1 s, Kelvin 10 ms (as the kernel cases).
const MASTIC: Elem = Elem {
    km: 1.0e6,
    cm: 1.0e5,
    kk: 5.0e5,
    ck: 5.0e3,
};
/// Shear element: 0.4 of the normal one.
const MASTIC_SHEAR: Elem = Elem {
    km: 4.0e5,
    cm: 4.0e4,
    kk: 2.0e5,
    ck: 2.0e3,
};

const DENSITY: f64 = 2500.0;

fn mass(r: f64) -> f64 {
    DENSITY * 4.0 / 3.0 * PI * r.powi(3)
}

/// A world with one sphere of radius `r` at height `z` above the plane `z = 0`.
fn sphere_on_plane(r: f64, z: f64, mu: f64) -> Result<World, CaseError> {
    let mat = Material::new(1.0e7, 0.3, DENSITY)
        .and_then(|m| m.with_friction(mu))
        .map_err(err("material"))?;
    let mut w = World::new(MaterialTable::new(vec![mat]).map_err(err("table"))?);
    w.add_wall(WallKind::Plane(
        PlaneWall::new(Point3::origin(), Vector3::z(), 0).map_err(err("plane"))?,
    ))
    .map_err(err("wall"))?;
    w.add_body(BodyBuilder::sphere(r).position(Point3::new(0.0, 0.0, z)))
        .map_err(err("sphere"))?;
    Ok(w)
}

fn law(normal: Elem, shear: Elem, tension: bool) -> Result<ContactModel, CaseError> {
    Ok(ContactModel::Burgers(
        BurgersLaw::new(BurgersContact {
            normal: normal.burgers()?,
            shear: shear.burgers()?,
        })
        .with_tension(tension),
    ))
}

/// Overlap of the sphere with the plane, m.
fn overlap(w: &World) -> f64 {
    w.bodies().radius(0) - w.bodies().position(0).z
}

fn creep(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (r, force) = (5.0e-3, 10.0);
    let e = MASTIC;
    // Δt = τ_k/1000 (quick) or /2000: well below the critical 2√(m/K_m) = 72 µs.
    let dt = if ctx.full() { 5.0e-6 } else { 1.0e-5 };
    let total = 0.5; // five Maxwell times, fifty Kelvin times
    // Placed at the instantaneous overlap F/K_m and moving at the initial creep rate
    // F/C_m + F/C_k (the quasi-static solution at t = 0): the load is on from the first
    // step and the sphere need not first be accelerated to the creep speed.
    let mut w = sphere_on_plane(r, r - force / e.km, 0.5)?;
    w.bodies_mut()
        .set_velocity(0, Vector3::new(0.0, 0.0, -(force / e.cm + force / e.ck)))
        .map_err(err("velocity"))?;
    let g = force / mass(r);
    // Local damping 0.7 removes the oscillation of the sphere on the Maxwell spring
    // (ω = √(K_m/m) = 2.8e4 rad/s), which the quasi-static closed form does not have;
    // in steady creep the net force is ~0, so it does not act on the creep itself.
    let p = Params::new(dt, law(e, MASTIC_SHEAR, false)?)
        .map_err(err("params"))?
        .with_gravity(Vector3::new(0.0, 0.0, -g))
        .map_err(err("gravity"))?
        .with_skin(1.0e-4)
        .map_err(err("skin"))?
        .with_damping(Damping::new(0.7, 0.0).map_err(err("damping"))?);
    let steps = (total / dt).round() as usize;
    let (mut worst, mut worst_t) = (0.0f64, 0.0);
    let mut late = 0.0;
    for n in 1..=steps {
        step(&p, &mut w).map_err(err("step"))?;
        let t = n as f64 * dt;
        let want = e.creep(force, t);
        let rel = (overlap(&w) - want).abs() / want;
        if rel > worst {
            worst = rel;
            worst_t = t;
        }
        if n == steps * 9 / 10 {
            late = overlap(&w);
        }
    }
    let t_late = (steps * 9 / 10) as f64 * dt;
    let rate = (overlap(&w) - late) / (total - t_late);
    let rate_closed = (e.creep(force, total) - e.creep(force, t_late)) / (total - t_late);
    let f_n = w.wall_contacts().state(0).normal_force;
    let h = *w
        .wall_contacts()
        .burgers_history(0)
        .ok_or_else(|| CaseError("no Burgers history".into()))?;
    Ok(vec![
        // 1 %: the required tolerance, over the whole curve.
        Row::range("creep_max_relative_error", worst, None, Some(0.01), "1"),
        Row::measured("creep_max_error_at", worst_t, "s"),
        Row::relative(
            "creep_final_overlap",
            overlap(&w),
            e.creep(force, total),
            0.01,
            "m",
        ),
        // Over the last 10 % of the run; the same 1 %.
        Row::relative("creep_rate_late", rate, rate_closed, 0.01, "m/s"),
        // Static balance: the contact carries the load (inertia and damping ~0).
        Row::relative("normal_force_final", f_n, force, 1e-3, "N"),
        // The split of the creep: Maxwell dashpot F t/C_m, Kelvin (F/K_k)(1 − e^{−t/τ_k}).
        Row::relative(
            "maxwell_dashpot_displacement",
            h.dashpot_normal,
            force * total / e.cm,
            0.01,
            "m",
        ),
        Row::relative(
            "kelvin_displacement",
            h.kelvin_normal,
            force / e.kk * (1.0 - (-total * e.kk / e.ck).exp()),
            0.01,
            "m",
        ),
    ])
}

fn large_step(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
    // Kelvin and Maxwell times both 10 ms; Δt = 1 s = 100 of each.
    let e = Elem {
        km: 1.0e6,
        cm: 1.0e4,
        kk: 5.0e5,
        ck: 5.0e3,
    };
    let tau = (e.ck / e.kk).max(e.cm / e.km);
    let dt = 100.0 * tau;
    let (r, force) = (10.0e-3, 0.05);
    let k_step = 1.0 / e.step_compliance(dt);
    // Inertia scaled so that ω Δt = 0.2 against the step stiffness 1/C (critical: 2):
    // the explicit integration of the body needs it, the Burgers update does not.
    let m = mass(r);
    let scale = k_step / 0.04 / m;
    // Moving at the creep rate F/C_m, placed so that the first evaluated overlap is
    // F·C (the first step carries the load F). At Δt ≫ C_m/K_m the element is a dashpot
    // to the body; it relaxes any start-up mismatch in m̃/C_m = 47 s (8.5 times over
    // the run), so no damping is used (local damping would bias the creep rate against
    // the step-to-step alternation of the Crank–Nicolson Kelvin state).
    let v0 = force / e.cm;
    let mut w = sphere_on_plane(r, r - (force * e.step_compliance(dt) - v0 * dt), 0.5)?;
    w.set_mass_scale(scale).map_err(err("mass scale"))?;
    w.bodies_mut()
        .set_velocity(0, Vector3::new(0.0, 0.0, -v0))
        .map_err(err("velocity"))?;
    let p = Params::new(dt, law(e, e, false)?)
        .map_err(err("params"))?
        .with_gravity(Vector3::new(0.0, 0.0, -force / m))
        .map_err(err("gravity"))?
        .with_skin(1.0e-3)
        .map_err(err("skin"))?;
    let steps = 400;
    let (mut max_overlap, mut finite) = (0.0f64, true);
    let mut at_300 = 0.0;
    for n in 1..=steps {
        step(&p, &mut w).map_err(err("step"))?;
        let d = overlap(&w);
        finite &= d.is_finite() && w.bodies().velocity(0).iter().all(|v| v.is_finite());
        max_overlap = max_overlap.max(d.abs());
        if n == 300 {
            at_300 = d;
        }
    }
    let total = steps as f64 * dt;
    let rate = (overlap(&w) - at_300) / (100.0 * dt);
    let (critical, _) = w
        .critical_timestep(&p)
        .ok_or_else(|| CaseError("no critical step".into()))?;
    Ok(vec![
        Row::relative("dt_over_dashpot_time", dt / tau, 100.0, 1e-12, "1"),
        Row::absolute("finite", f64::from(u8::from(finite)), 1.0, 0.0, "1"),
        // Bounded: never beyond the closed-form creep at the end of the run (+10 %
        // for the start-up transient of the damped sphere).
        Row::range(
            "max_overlap_over_closed_form",
            max_overlap / e.creep(force, total),
            None,
            Some(1.1),
            "1",
        ),
        // The Kelvin element has long saturated (|r|^300 ≈ 5e-6 of its CN transient
        // left): the rate is the Maxwell dashpot's F/C_m, within the required 1 %.
        Row::relative("creep_rate_late", rate, force / e.cm, 0.01, "m/s"),
        Row::relative(
            "creep_overlap_final",
            overlap(&w),
            e.creep(force, total),
            0.01,
            "m",
        ),
        // The engine accepted the step: the critical one (2√(m̃C)) is above it.
        Row::range("critical_over_dt", critical / dt, Some(1.0), None, "1"),
    ])
}

fn slider(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (r, f_n, mu) = (5.0e-3, 10.0, 0.3);
    let m = mass(r);
    let (g_n, g_t) = (f_n / m, 2.0 * f_n / m);
    let dt = 1.0e-5;
    let mut w = sphere_on_plane(r, r - f_n / MASTIC.km, mu)?;
    let p = Params::new(dt, law(MASTIC, MASTIC_SHEAR, false)?)
        .map_err(err("params"))?
        .with_gravity(Vector3::new(g_t, 0.0, -g_n))
        .map_err(err("gravity"))?
        .with_skin(1.0e-3)
        .map_err(err("skin"))?;
    let (steps, onset) = (500usize, 50usize);
    let (mut worst_ratio, mut v_onset, mut worst_against) = (0.0f64, 0.0, 0.0f64);
    let mut sum_t = 0.0;
    for n in 1..=steps {
        step(&p, &mut w).map_err(err("step"))?;
        if n == onset {
            v_onset = w.bodies().velocity(0).x;
        }
        if n > onset {
            let s = w.wall_contacts().state(0);
            let ft = Vector3::new(s.force.x, s.force.y, 0.0);
            worst_ratio = worst_ratio.max((ft.norm() / (mu * s.normal_force) - 1.0).abs());
            // Friction opposes the slip (+x): the force on the sphere points along −x.
            worst_against = worst_against.max(ft.x / ft.norm() + 1.0);
            sum_t += ft.norm();
        }
    }
    let mean_t = sum_t / (steps - onset) as f64;
    let accel = (w.bodies().velocity(0).x - v_onset) / ((steps - onset) as f64 * dt);
    let w_r = w.bodies().angular_velocity(0).y * r;
    Ok(vec![
        // Round-off of the scaling to μF_n.
        Row::range(
            "shear_over_mu_normal_deviation",
            worst_ratio,
            None,
            Some(1e-12),
            "1",
        ),
        Row::range(
            "shear_direction_deviation",
            worst_against,
            None,
            Some(1e-12),
            "1",
        ),
        // 1 %: the normal force is the static m g_n up to the creep transient (< 0.1 %).
        Row::relative("friction_force_mean", mean_t, mu * m * g_n, 0.01, "N"),
        Row::relative("acceleration", accel, g_t - mu * g_n, 0.01, "m/s^2"),
        // Still sliding at the end: the contact point moves (v > ωR).
        Row::range(
            "slip_velocity_over_velocity",
            (w.bodies().velocity(0).x - w_r) / w.bodies().velocity(0).x,
            Some(0.1),
            None,
            "1",
        ),
    ])
}

/// RK4 of the Burgers element under a prescribed displacement rate `rate(t)` from rest,
/// sampled at `t = n·dt`, `n = 0..=steps`, with `sub` substeps per sample.
fn reference_force(e: &Elem, rate: impl Fn(f64) -> f64, dt: f64, steps: usize) -> Vec<f64> {
    let sub = 20;
    let h = dt / sub as f64;
    let deriv = |t: f64, f: f64, uk: f64| {
        let duk = (f - e.kk * uk) / e.ck;
        (e.km * (rate(t) - duk - f / e.cm), duk)
    };
    let (mut f, mut uk) = (0.0f64, 0.0f64);
    let mut out = vec![0.0];
    for n in 0..steps {
        for s in 0..sub {
            let t = n as f64 * dt + s as f64 * h;
            let (a1, b1) = deriv(t, f, uk);
            let (a2, b2) = deriv(t + 0.5 * h, f + 0.5 * h * a1, uk + 0.5 * h * b1);
            let (a3, b3) = deriv(t + 0.5 * h, f + 0.5 * h * a2, uk + 0.5 * h * b2);
            let (a4, b4) = deriv(t + h, f + h * a3, uk + h * b3);
            f += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
            uk += h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
        }
        out.push(f);
    }
    out
}

/// The push–pull run: normal force and overlap after every step.
fn push_pull(tension: bool, dt: f64, half: usize, v: f64) -> Result<Vec<(f64, f64)>, CaseError> {
    let r = 5.0e-3;
    let mut w = sphere_on_plane(r, r, 0.5)?;
    // Inertia × 1e12: contact forces of a few N change the prescribed speed by < 1e-5.
    w.set_mass_scale(1.0e12).map_err(err("mass scale"))?;
    let p = Params::new(dt, law(MASTIC, MASTIC_SHEAR, tension)?)
        .map_err(err("params"))?
        .with_skin(1.0e-4)
        .map_err(err("skin"))?;
    let mut out = Vec::new();
    for (dir, n) in [(-1.0, half), (1.0, half + half / 4)] {
        w.bodies_mut()
            .set_velocity(0, Vector3::new(0.0, 0.0, dir * v))
            .map_err(err("velocity"))?;
        for _ in 0..n {
            step(&p, &mut w).map_err(err("step"))?;
            let s = w.wall_contacts();
            let f = if s.is_empty() {
                0.0
            } else {
                s.state(0).normal_force
            };
            out.push((f, overlap(&w)));
        }
    }
    Ok(out)
}

fn tension_switch(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
    // Push in at 0.1 mm/s for 0.1 s (one Maxwell time), pull back at the same speed.
    let (dt, half, v) = (1.0e-4, 1000usize, 1.0e-4);
    let on = push_pull(true, dt, half, v)?;
    let off = push_pull(false, dt, half, v)?;
    let rate = |t: f64| if t < half as f64 * dt { v } else { -v };
    let reference = reference_force(&MASTIC, rate, dt, on.len());
    let peak = reference.iter().fold(0.0f64, |a, f| a.max(f.abs()));
    // Compare while the surfaces overlap by more than 1e-3 of the largest overlap
    // (the step at which the overlap crosses zero is where the contact ends).
    let max_overlap = on.iter().fold(0.0f64, |a, x| a.max(x.1));
    let (mut worst, mut min_on, mut k_min) = (0.0f64, f64::INFINITY, 0usize);
    for (k, &(f, d)) in on.iter().enumerate() {
        if d > 1e-3 * max_overlap {
            worst = worst.max((f - reference[k + 1]).abs() / peak);
            if f < min_on {
                min_on = f;
                k_min = k;
            }
        }
    }
    let min_off = off.iter().fold(f64::INFINITY, |a, x| a.min(x.0));
    let first_tension = on.iter().position(|x| x.0 < 0.0).unwrap_or(on.len());
    let same_before = on[..first_tension]
        .iter()
        .zip(&off[..first_tension])
        .fold(0.0f64, |a, (x, y)| a.max((x.0 - y.0).abs()));
    let (last_f, last_d) = *off.last().ok_or_else(|| CaseError("no steps".into()))?;
    Ok(vec![
        // 1e-3 of the peak force: CN at Δt = τ_k/100 is second order (measured 5.6e-5,
        // mostly at the reversal of the speed); the prescribed speed drifts by < 1e-5.
        Row::range("on_force_vs_reference_max", worst, None, Some(1e-3), "1"),
        Row::range("on_min_normal_force", min_on, None, Some(-0.1 * peak), "N"),
        Row::relative(
            "on_min_normal_force_vs_reference",
            min_on,
            reference[k_min + 1],
            1e-2,
            "N",
        ),
        // Switch off: the force never pulls (the clamp is exact), it is the same as with
        // the switch on until the first step that would pull, and it is zero where the
        // switch-on run pulls hardest.
        Row::absolute("off_min_normal_force", min_off, 0.0, 0.0, "N"),
        Row::absolute("off_same_before_tension", same_before, 0.0, 0.0, "N"),
        Row::absolute("off_force_at_on_min", off[k_min].0, 0.0, 0.0, "N"),
        // Pulled on: the sphere leaves the plane and carries nothing.
        Row::range("off_final_overlap", last_d, None, Some(0.0), "m"),
        Row::absolute("off_final_force", last_f, 0.0, 0.0, "N"),
    ])
}

fn verify(name: &'static str, summary: &'static str, run: crate::case::CaseFn) -> Case {
    Case::verify("dem-core", name, summary, run)
}

/// The Burgers engine cases of `dem-core`.
pub fn cases() -> Vec<Case> {
    vec![
        verify(
            "burgers-engine-creep",
            "A sphere pressed on a plane by a constant 10 N through step (Burgers, Maxwell 0.1 s, Kelvin 10 ms): overlap against the closed-form creep curve (1 %) and the late creep rate.",
            creep,
        ),
        verify(
            "burgers-engine-large-step",
            "The same sphere at dt = 100 dashpot times (Kelvin and Maxwell 10 ms, dt = 1 s): finite, bounded, long-time creep rate F/C_m and creep overlap (1 %).",
            large_step,
        ),
        verify(
            "burgers-engine-slider",
            "A sphere sliding on a plane under gravity with a tangential part twice the normal one (mu = 0.3): friction = mu * F_n (round-off), mean friction and acceleration g_t - mu g_n (1 %).",
            slider,
        ),
        verify(
            "burgers-engine-tension-switch",
            "A sphere pushed into a plane and pulled back at 0.1 mm/s: switch on, the force follows the Burgers law (RK4 reference, 1e-3) into tension; switch off, it never pulls and the sphere leaves.",
            tension_switch,
        ),
    ]
}
