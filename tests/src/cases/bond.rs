//! Verification cases of the `dem-core` bond and Burgers kernels, against closed forms
//! written here (Potyondy & Cundall 2004, *Int. J. Rock Mech. Min. Sci.* 41:1329;
//! Itasca `linearpbond` and Burger's model manuals):
//!
//! - tension break at `F = σ̄_c·Ā`, `Ā = πR̄²`;
//! - shear break at `F_s = (c̄ + σ_comp·tan φ̄)·Ā` (`σ_comp` compressive stress; a
//!   tensile mean stress lowers it to `c̄ − σ tan φ̄`);
//! - bending stiffness `k̄_nĪ`, twist stiffness `k̄_sJ̄`, `Ī = πR̄⁴/4`, `J̄ = 2Ī`, and the
//!   same moments integrated over a pie of springs by quadrature; bending break at
//!   `M = σ̄_c·Ī/(β̄R̄)`;
//! - re-gluing at the first gap `g ≤ g_s`;
//! - in the engine (through `step`, a bonded pair with one body fixed and the other
//!   turned by `θ`): bending moment `k̄_nĪθ` and twist moment `k̄_sJ̄θ`;
//! - Burgers creep `u(t) = F/K_m + F t/C_m + (F/K_k)(1 − e^{−K_k t/C_k})`, and at
//!   `Δt = 100·C_k/K_k` the Crank–Nicolson Kelvin response `u_k,n = (F/K_k)(1 − rⁿ)`,
//!   `r = (1 − h)/(1 + h)`, `h = K_kΔt/(2C_k)`.
//!
//! Quick and full fidelity differ only in the number of load increments (the overshoot of
//! a break is one increment: 1/2000 at quick, 1/20000 at full).

use crate::case::{Case, CaseError, Context, Kind, err};
use crate::record::Row;
use dem_core::bond::{
    BondBreak, BondFormationRule, BondIncrement, BondOutcome, BondProperties, FormationQuery,
    GapRule, ParallelBond,
};
use dem_core::contact::burgers::{Burgers, BurgersState};
use dem_core::na::{Point3, Vector3};
use std::f64::consts::PI;

/// Mortar-like bond: `E* = 1 GPa` over `L = 10 mm` gives `k̄_n = 1e11 Pa/m`, `R̄ = 2 mm`,
/// `σ̄_c = 1 MPa`, `c̄ = 2 MPa`, `φ̄ = 30°`, `β̄ = 1`, no dashpot.
fn mortar() -> BondProperties {
    BondProperties {
        normal_stiffness: 1.0e11,
        shear_stiffness: 0.4e11,
        radius: 2.0e-3,
        tensile_strength: 1.0e6,
        cohesion: 2.0e6,
        friction_angle: 30f64.to_radians(),
        moment_factor: 1.0,
        normal_viscosity: 0.0,
    }
}

fn increments(ctx: &Context) -> f64 {
    if ctx.full() { 20_000.0 } else { 2_000.0 }
}

fn area(p: &BondProperties) -> f64 {
    PI * p.radius * p.radius
}

fn inc(opening: f64, shear: Vector3<f64>, rotation: Vector3<f64>) -> BondIncrement {
    BondIncrement {
        normal: Vector3::z(),
        opening,
        shear,
        rotation,
        frame_spin: 0.0,
        dt: 1.0e-6,
    }
}

/// Repeats `i` until the bond breaks (at most `max` steps).
fn drive(
    bond: &mut ParallelBond,
    p: &BondProperties,
    i: &BondIncrement,
    max: usize,
) -> Result<BondOutcome, CaseError> {
    for _ in 0..max {
        let o = bond.update(p, i).map_err(err("bond update"))?;
        if o.broke.is_some() {
            return Ok(o);
        }
    }
    Err(CaseError(format!("the bond did not break in {max} steps")))
}

fn mode_row(quantity: &str, o: &BondOutcome, want: BondBreak) -> Row {
    let got = if o.broke == Some(want) { 1.0 } else { 0.0 };
    Row::absolute(quantity, got, 1.0, 0.0, "1")
}

fn tension_break(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let p = mortar();
    let f_c = p.tensile_strength * area(&p);
    let d = f_c / (p.normal_stiffness * area(&p)) / increments(ctx);
    let mut bond = ParallelBond::new(&Vector3::z()).map_err(err("bond"))?;
    let o = drive(
        &mut bond,
        &p,
        &inc(d, Vector3::zeros(), Vector3::zeros()),
        1_000_000,
    )?;
    Ok(vec![
        // 0.5 %: the required tolerance (one increment overshoots by ≤ 0.05 %).
        Row::relative("break_force", o.normal_force.tension(), f_c, 0.005, "N"),
        mode_row("broke_in_tension", &o, BondBreak::Tension),
    ])
}

/// Shear force at break after a normal stress `sigma_comp` (Pa, compression positive).
fn shear_at(ctx: &Context, sigma_comp: f64) -> Result<(f64, f64, BondOutcome), CaseError> {
    let p = mortar();
    let a = area(&p);
    let mut bond = ParallelBond::new(&Vector3::z()).map_err(err("bond"))?;
    bond.update(
        &p,
        &inc(
            -sigma_comp / p.normal_stiffness,
            Vector3::zeros(),
            Vector3::zeros(),
        ),
    )
    .map_err(err("compress"))?;
    let expect = (p.cohesion + sigma_comp * 30f64.to_radians().tan()) * a;
    let ds = expect / (p.shear_stiffness * a) / increments(ctx);
    let o = drive(
        &mut bond,
        &p,
        &inc(0.0, Vector3::x() * ds, Vector3::zeros()),
        1_000_000,
    )?;
    Ok((o.shear_force, expect, o))
}

fn shear_break(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let mut rows = Vec::new();
    for (label, sigma) in [
        ("0mpa", 0.0),
        ("1.5mpa", 1.5e6),
        ("5mpa", 5.0e6),
        ("tension_0.5mpa", -0.5e6),
    ] {
        let (fs, expect, o) = shear_at(ctx, sigma)?;
        // 0.5 %: the required tolerance (one increment overshoots by ≤ 0.05 %).
        rows.push(Row::relative(
            &format!("shear_break_force_sigma_{label}"),
            fs,
            expect,
            0.005,
            "N",
        ));
        rows.push(mode_row(
            &format!("broke_in_shear_sigma_{label}"),
            &o,
            BondBreak::Shear,
        ));
    }
    Ok(rows)
}

/// `∫ w(r, θ) dA` over the disc of radius `r0`, midpoint rule on an `n × n` polar grid.
fn disc_integral(r0: f64, n: usize, w: impl Fn(f64, f64) -> f64) -> f64 {
    let (dr, dt) = (r0 / n as f64, 2.0 * PI / n as f64);
    let mut s = 0.0;
    for a in 0..n {
        let r = (a as f64 + 0.5) * dr;
        for b in 0..n {
            let t = (b as f64 + 0.5) * dt;
            s += w(r, t) * r * dr * dt;
        }
    }
    s
}

/// Moment (N·m) after rotating by `steps` increments of `dtheta` (rad) about `axis`.
fn moment_after(
    p: &BondProperties,
    axis: Vector3<f64>,
    dtheta: f64,
    steps: usize,
) -> Result<Vector3<f64>, CaseError> {
    let mut bond = ParallelBond::new(&Vector3::z()).map_err(err("bond"))?;
    let mut m = Vector3::zeros();
    for _ in 0..steps {
        let o = bond
            .update(p, &inc(0.0, Vector3::zeros(), axis * dtheta))
            .map_err(err("rotate"))?;
        if o.broke.is_some() {
            return Err(CaseError("the bond broke while measuring stiffness".into()));
        }
        m = o.load.moment_on_i;
    }
    Ok(m)
}

fn bending_stiffness(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let p = mortar();
    let (dtheta, steps) = (1.0e-6, 100);
    let k = moment_after(&p, Vector3::x(), dtheta, steps)?.x / (dtheta * steps as f64);
    let closed = p.normal_stiffness * PI * p.radius.powi(4) / 4.0;
    // Normal springs rotated by θ about x: stress k̄_n θ y, moment ∫ k̄_n θ y² dA.
    let quad = p.normal_stiffness * disc_integral(p.radius, 400, |r, t| (r * t.sin()).powi(2));
    // Bending to break: σ̄ = β̄|M|R̄/Ī = σ̄_c at M = σ̄_c Ī/(β̄R̄).
    let m_c = p.tensile_strength * (PI * p.radius.powi(4) / 4.0) / p.radius;
    let d = m_c / closed / increments(ctx);
    let mut bond = ParallelBond::new(&Vector3::z()).map_err(err("bond"))?;
    let o = drive(
        &mut bond,
        &p,
        &inc(0.0, Vector3::zeros(), Vector3::y() * d),
        1_000_000,
    )?;
    Ok(vec![
        // 1e-12: the closed form summed over 100 equal increments in floating point.
        Row::relative("bending_stiffness", k, closed, 1e-12, "N*m/rad"),
        // 1e-4: midpoint quadrature on 400 x 400 cells errs by ~1/(2*400^2).
        Row::relative("bending_stiffness_vs_quadrature", k, quad, 1e-4, "N*m/rad"),
        // 0.5 %: one increment overshoots by ≤ 0.05 %.
        Row::relative(
            "bending_break_peripheral_stress",
            o.stresses.tensile,
            p.tensile_strength,
            0.005,
            "Pa",
        ),
        mode_row("bending_broke_in_tension", &o, BondBreak::Tension),
    ])
}

fn twist_stiffness(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let p = mortar();
    let (dtheta, steps) = (1.0e-6, 100);
    let k = moment_after(&p, Vector3::z(), dtheta, steps)?.z / (dtheta * steps as f64);
    let closed = p.shear_stiffness * PI * p.radius.powi(4) / 2.0;
    // Shear springs twisted by θ: stress k̄_s θ r, moment ∫ k̄_s θ r² dA.
    let quad = p.shear_stiffness * disc_integral(p.radius, 400, |r, _| r * r);
    Ok(vec![
        Row::relative("twist_stiffness", k, closed, 1e-12, "N*m/rad"),
        Row::relative("twist_stiffness_vs_quadrature", k, quad, 1e-4, "N*m/rad"),
    ])
}

fn reglue(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let p = mortar();
    let gs = 5.0e-5;
    let rule = GapRule::new(gs).map_err(err("gap rule"))?;
    let mut bond = ParallelBond::new(&Vector3::z()).map_err(err("bond"))?;
    drive(
        &mut bond,
        &p,
        &inc(1e-8, Vector3::zeros(), Vector3::zeros()),
        10_000,
    )?;
    // Apart to a gap of 0.1 mm, then back by 1 µm a step.
    let dg = 1.0e-6;
    let mut formed_at = f64::NAN;
    for k in 0..200 {
        let gap = 1.0e-4 - k as f64 * dg;
        let q = FormationQuery {
            gap,
            contact_point: Point3::origin(),
            was_bonded: true,
            time: 0.0,
        };
        if !bond.is_intact() && rule.forms(&q) {
            bond.reform(&Vector3::z()).map_err(err("reform"))?;
            formed_at = gap;
        }
    }
    let o = bond
        .update(&p, &inc(1e-8, Vector3::zeros(), Vector3::zeros()))
        .map_err(err("reloaded"))?;
    let reload = p.normal_stiffness * area(&p) * 1e-8;
    Ok(vec![
        // The first gap of the sequence at or below g_s lies within one step below it.
        Row::range(
            "reform_gap",
            formed_at,
            Some(gs - dg * (1.0 + 1e-9)),
            Some(gs),
            "m",
        ),
        // Zero initial force: one opening increment gives exactly k̄_nĀ·Δδ.
        Row::relative(
            "reformed_force_after_one_step",
            o.normal_force.tension(),
            reload,
            1e-12,
            "N",
        ),
    ])
}

const KM: f64 = 1.0e6;
const CM: f64 = 1.0e5;
const KK: f64 = 5.0e5;
const CK: f64 = 5.0e3;
const FORCE: f64 = 10.0;

/// Asphalt-mastic-like contact: Maxwell 0.1 s, Kelvin 10 ms.
fn mastic() -> Result<Burgers, CaseError> {
    Burgers::new(KM, CM, KK, CK).map_err(err("burgers"))
}

/// `u(t) = F/K_m + F t/C_m + (F/K_k)(1 − e^{−K_k t/C_k})`.
fn creep_closed(t: f64) -> f64 {
    FORCE / KM + FORCE * t / CM + FORCE / KK * (1.0 - (-t * KK / CK).exp())
}

/// One step holding the force at `FORCE`: the displacement increment found from two
/// probes of the (linear) update, so the case does not reuse its algebra.
fn hold(b: &Burgers, s: &mut BurgersState, dt: f64) -> Result<f64, CaseError> {
    let f0 = b.step(&mut s.clone(), 0.0, dt).map_err(err("probe"))?;
    let probe = 1.0e-6;
    let f1 = b.step(&mut s.clone(), probe, dt).map_err(err("probe"))?;
    let du = (FORCE - f0) * probe / (f1 - f0);
    b.step(s, du, dt).map_err(err("step"))?;
    Ok(du)
}

/// The load goes on in a step of 1e-11 s (1e-9 Kelvin times): the instantaneous response.
const LOAD_STEP: f64 = 1.0e-11;

fn burgers_creep(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let b = mastic()?;
    let dt = CK / KK / if ctx.full() { 200.0 } else { 50.0 };
    let steps = (0.5 / dt) as usize; // 0.5 s: five Maxwell times, fifty Kelvin times
    let mut s = BurgersState::default();
    let mut u = hold(&b, &mut s, LOAD_STEP)?;
    let mut t = LOAD_STEP;
    let mut worst = 0.0f64;
    for _ in 0..steps {
        u += hold(&b, &mut s, dt)?;
        t += dt;
        worst = worst.max((u - creep_closed(t)).abs() / creep_closed(t));
    }
    Ok(vec![
        // 1 %: the required tolerance, over the whole curve.
        Row::range("creep_max_relative_error", worst, None, Some(0.01), "1"),
        Row::relative("creep_final_displacement", u, creep_closed(t), 0.01, "m"),
    ])
}

fn burgers_large_step(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let b = mastic()?;
    let dt = 100.0 * CK / KK;
    let h = KK * dt / (2.0 * CK);
    let r = (1.0 - h) / (1.0 + h);
    let mut s = BurgersState::default();
    let mut u = hold(&b, &mut s, LOAD_STEP)?;
    let mut t = LOAD_STEP;
    let (mut worst_uk, mut max_uk) = (0.0f64, 0.0f64);
    for n in 1..=300 {
        u += hold(&b, &mut s, dt)?;
        t += dt;
        let expect = FORCE / KK * (1.0 - r.powi(n));
        worst_uk = worst_uk.max((s.kelvin_displacement - expect).abs() / (FORCE / KK));
        max_uk = max_uk.max(s.kelvin_displacement.abs() / (FORCE / KK));
    }
    // Relaxation at a held displacement, same step: the stored energy never grows.
    let mut relax = BurgersState::default();
    b.step(&mut relax, 1.0e-5, LOAD_STEP).map_err(err("load"))?;
    let mut e = b.stored_energy(&relax);
    let mut growth = 0.0f64;
    // 200 steps: the energy falls by many decades but stays a normal f64.
    for _ in 0..200 {
        b.step(&mut relax, 0.0, dt).map_err(err("relax"))?;
        let e1 = b.stored_energy(&relax);
        growth = growth.max((e1 - e) / e.max(f64::MIN_POSITIVE));
        e = e1;
    }
    Ok(vec![
        Row::relative("dt_over_kelvin_time", dt * KK / CK, 100.0, 1e-12, "1"),
        // Round-off only: the Kelvin state follows the discrete closed form.
        Row::range(
            "kelvin_vs_discrete_closed_form",
            worst_uk,
            None,
            Some(1e-6),
            "1",
        ),
        // Bounded: |u_k| ≤ 2F/K_k (|r| < 1), so the ratio stays below 2.
        Row::range("kelvin_max_over_static", max_uk, None, Some(2.0), "1"),
        // After 300 steps |r|^300 ≈ 6e-6: the creep matches the closed form within 1 %.
        Row::relative(
            "creep_displacement_300_steps",
            u,
            creep_closed(t),
            0.01,
            "m",
        ),
        Row::range("relaxation_energy_growth", growth, None, Some(1e-12), "1"),
    ])
}

/// The engine's bonded pair: two spheres of `R = 1 mm` touching along x, bonded by the
/// set-up helper (`g_s = 1 µm`), `R̄ = R`, `k̄_n = 1e11 Pa/m`, `σ̄_c = 1 MPa`. A mass scale
/// of 1e12 makes the bodies kinematic drivers (bond forces of a few N change their
/// speeds by < 1e-6 relative).
mod engine {
    use super::err;
    use crate::case::{CaseError, Context};
    use crate::record::Row;
    use dem_core::bond::{BondHooks, BondModel, BondProperties, ConstantBondModel, GapRule};
    use dem_core::na::{Point3, Vector3};
    use dem_core::{
        BodyBuilder, ContactModel, Damping, LinearSpringDashpot, Material, MaterialTable, Params,
        World, step,
    };
    use std::f64::consts::PI;
    use std::sync::Arc;
    use std::sync::atomic::{AtomicU64, Ordering};
    use std::time::Instant;

    const R: f64 = 1.0e-3;
    const DT: f64 = 1.0e-6;

    fn material(density: f64) -> Result<Material, CaseError> {
        Material::new(1.0e7, 0.3, density).map_err(err("material"))
    }

    fn law() -> Result<ContactModel, CaseError> {
        Ok(ContactModel::Linear(
            LinearSpringDashpot::fixed(1.0e4, 1.0e4).map_err(err("law"))?,
        ))
    }

    fn bond(strength: f64, ks: f64) -> BondProperties {
        BondProperties {
            normal_stiffness: 1.0e11,
            shear_stiffness: ks,
            radius: R,
            tensile_strength: strength,
            cohesion: 2.0 * strength,
            friction_angle: 30f64.to_radians(),
            moment_factor: 1.0,
            normal_viscosity: 0.0,
        }
    }

    pub fn pair_tension(ctx: &Context) -> Result<Vec<Row>, CaseError> {
        let mut w = World::new(MaterialTable::new(vec![material(2500.0)?]).map_err(err("table"))?);
        for x in [0.0, 2.0 * R] {
            w.add_body(BodyBuilder::sphere(R).position(Point3::new(x, 0.0, 0.0)))
                .map_err(err("body"))?;
        }
        w.set_mass_scale(1.0e12).map_err(err("mass scale"))?;
        let props = bond(1.0e6, 0.4e11);
        let p = Params::new(DT, law()?)
            .map_err(err("params"))?
            .with_skin(1.0e-6)
            .map_err(err("skin"))?
            .with_bonds(
                Arc::new(ConstantBondModel::new(props).map_err(err("model"))?),
                Arc::new(GapRule::new(1.0e-6).map_err(err("rule"))?),
            );
        let made = w.bond_touching(&p).map_err(err("bond set-up"))?;
        // Opening per step v·Δt against σ̄_c/k̄_n = 1e-5 m: 1/2000 (quick), 1/20000 (full).
        let per_step = if ctx.full() { 5.0e-10 } else { 5.0e-9 };
        w.bodies_mut()
            .set_velocity(1, Vector3::new(per_step / DT, 0.0, 0.0))
            .map_err(err("velocity"))?;
        let mut last = 0.0;
        let mut broke = false;
        for _ in 0..100_000 {
            step(&p, &mut w).map_err(err("step"))?;
            if w.bonds().totals().broken_tension > 0 {
                broke = true;
                break;
            }
            last = w
                .bonds()
                .get(0, 1)
                .map(|b| b.state().normal_force().tension())
                .unwrap_or(0.0);
        }
        if !broke {
            return Err(CaseError("the engine's bond did not break".into()));
        }
        step(&p, &mut w).map_err(err("step after break"))?;
        let f_c = props.tensile_strength * PI * R * R;
        Ok(vec![
            Row::absolute("bonds_made", made as f64, 1.0, 0.0, "1"),
            // 0.5 %: the required tolerance (one increment is 1/2000 of the break force).
            Row::relative("break_force", last, f_c, 0.005, "N"),
            Row::absolute(
                "broken_in_tension",
                w.bonds().totals().broken_tension as f64,
                1.0,
                0.0,
                "1",
            ),
            // After the break only the (compression-only) contact law acts: apart, none.
            Row::absolute(
                "force_after_break",
                w.bodies().force(1).norm(),
                0.0,
                0.0,
                "N",
            ),
        ])
    }

    /// A bonded pair, body 0 fixed, body 1 spun at a constant angular velocity about
    /// `axis` for `steps` steps (a total rotation `theta`), through [`step`]. Returns the
    /// bond's `(bending moment, twist moment)` on body 0 after the run, the rotation
    /// `theta` the bond saw and the relative drift of body 1's angular velocity.
    fn rotate_pair(
        axis: Vector3<f64>,
        theta: f64,
        steps: usize,
    ) -> Result<(Vector3<f64>, f64, f64), CaseError> {
        let mut w = World::new(MaterialTable::new(vec![material(2500.0)?]).map_err(err("table"))?);
        for x in [0.0, 2.0 * R] {
            w.add_body(
                BodyBuilder::sphere(R)
                    .position(Point3::new(x, 0.0, 0.0))
                    .fixed(x == 0.0),
            )
            .map_err(err("body"))?;
        }
        // Inertia × 1e12: the bond torque (≈ 1e-4 N·m) changes the prescribed spin by
        // a few 1e-8 relative over the run (measured and reported below).
        w.set_mass_scale(1.0e12).map_err(err("mass scale"))?;
        // Strengths far above the peripheral stresses (≈ 1e5 Pa at θ = 1e-3): no break.
        let props = BondProperties {
            tensile_strength: 1.0e12,
            cohesion: 1.0e12,
            ..bond(1.0e12, 0.4e11)
        };
        let p = Params::new(DT, law()?)
            .map_err(err("params"))?
            .with_skin(1.0e-6)
            .map_err(err("skin"))?
            .with_bonds(
                Arc::new(ConstantBondModel::new(props).map_err(err("model"))?),
                Arc::new(GapRule::new(1.0e-6).map_err(err("rule"))?),
            );
        if w.bond_touching(&p).map_err(err("bond set-up"))? != 1 {
            return Err(CaseError("the pair was not bonded".into()));
        }
        let omega = axis * (theta / (steps as f64 * DT));
        w.bodies_mut()
            .set_angular_velocity(1, omega)
            .map_err(err("spin"))?;
        for _ in 0..steps {
            step(&p, &mut w).map_err(err("step"))?;
        }
        let drift = (w.bodies().angular_velocity(1) - omega).norm() / omega.norm();
        let b = w
            .bonds()
            .get(0, 1)
            .filter(|b| b.is_intact())
            .ok_or_else(|| CaseError("the bond did not survive".into()))?;
        Ok((b.state().bending_moment(), b.state().twist_moment(), drift))
    }

    /// The steps of the prescribed rotation and its size, rad: small against the break
    /// and the frame (the centres do not move, so the bond normal stays x).
    const ROT_STEPS: usize = 1000;
    const THETA: f64 = 1.0e-3;

    /// Bending: body 1 turned by `θ` about y (perpendicular to the bond normal x); the
    /// bond moment is `k̄_n·Ī·θ`, `Ī = πR̄⁴/4` (Potyondy & Cundall 2004, eq. 7).
    pub fn bending(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
        let (m_b, m_t, drift) = rotate_pair(Vector3::y(), THETA, ROT_STEPS)?;
        let i_bar = PI * R.powi(4) / 4.0;
        let expected = 1.0e11 * i_bar * THETA;
        Ok(vec![
            // 1e-6: the spin drifts by `drift` (< 1e-7, checked below), so the rotation
            // the bond saw differs from θ by less than that; the rest is round-off of
            // 1000 equal increments.
            Row::relative("bending_moment", m_b.y, expected, 1e-6, "N*m"),
            // The moment lies along the rotation axis: no component about x or z
            // beyond round-off of the expected value.
            Row::absolute(
                "bending_moment_off_axis",
                (m_b - Vector3::y() * m_b.y).norm(),
                0.0,
                1e-9 * expected,
                "N*m",
            ),
            Row::absolute("twist_moment", m_t, 0.0, 1e-9 * expected, "N*m"),
            Row::range("spin_drift", drift, None, Some(1e-7), "1"),
        ])
    }

    /// Twist: body 1 turned by `θ` about x (the bond normal); the bond moment is
    /// `k̄_s·J̄·θ`, `J̄ = πR̄⁴/2` (Potyondy & Cundall 2004, eq. 7).
    pub fn twist(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
        let (m_b, m_t, drift) = rotate_pair(Vector3::x(), THETA, ROT_STEPS)?;
        let j_bar = PI * R.powi(4) / 2.0;
        let expected = 0.4e11 * j_bar * THETA;
        Ok(vec![
            // 1e-6: as for bending, bounded by the measured spin drift.
            Row::relative("twist_moment", m_t, expected, 1e-6, "N*m"),
            Row::absolute("bending_moment", m_b.norm(), 0.0, 1e-9 * expected, "N*m"),
            Row::range("spin_drift", drift, None, Some(1e-7), "1"),
        ])
    }

    struct Counting(BondProperties, AtomicU64);

    impl BondModel for Counting {
        fn properties(&self, _q: &dem_core::bond::BondQuery) -> dem_core::Result<BondProperties> {
            self.1.fetch_add(1, Ordering::Relaxed);
            Ok(self.0)
        }
    }

    /// The relative error of the bonded cantilever against Euler–Bernoulli that the model
    /// predicts: the discrete (midpoint) error `1/(4n²)` plus the shear compliance
    /// `3k̄_nR̄²/(4k̄_s n²L²)` (segment length `l`).
    pub(crate) fn cantilever_predicted_error(n: usize, props: &BondProperties, l: f64) -> f64 {
        let n2 = (n * n) as f64;
        let r2 = props.radius * props.radius;
        1.0 / (4.0 * n2)
            + 3.0 * props.normal_stiffness * r2 / (4.0 * props.shear_stiffness * n2 * l * l)
    }

    /// The tip-deflection row: the tolerance is the predicted model error (both terms
    /// taken at full size, whatever their signs), not a flat 5 % that would pass a beam
    /// 4 % too soft.
    pub(crate) fn cantilever_row(deflection: f64, expected: f64, predicted: f64) -> Row {
        Row::relative("tip_deflection", deflection, expected, predicted, "m")
    }

    /// Cantilever of `n` bonded segments under gravity with a 10× dense tip sphere;
    /// Euler–Bernoulli with `EI = k̄_nĪL` (each bond a beam segment of length `L`: the
    /// relative rotation `M/(k̄_nĪ)` over `L` is the curvature `M/EI`), the point loads
    /// superposed: `δ = Σ P_k x_k²(3L_b − x_k)/(6EI)`. The discrete (midpoint) error
    /// `1/(4n²)` and the shear compliance `3k̄_nR̄²/(4k̄_s n²L²)` are ≤ 0.5 % together
    /// ([`cantilever_predicted_error`]: 0.30 % at n = 12, 0.11 % at n = 20).
    pub fn cantilever(ctx: &Context) -> Result<Vec<Row>, CaseError> {
        let n = if ctx.full() { 20 } else { 12 };
        let g0 = 1.0e-7;
        let tip_rho = 25_000.0;
        let mats = MaterialTable::new(vec![material(2500.0)?, material(tip_rho)?])
            .map_err(err("table"))?;
        let mut w = World::new(mats);
        let l = 2.0 * R + g0;
        for k in 0..=n {
            let b = BodyBuilder::sphere(R)
                .position(Point3::new(k as f64 * l, 0.0, 0.0))
                .fixed(k == 0)
                .material(usize::from(k == n));
            w.add_body(b).map_err(err("body"))?;
        }
        let props = BondProperties {
            tensile_strength: 1.0e12,
            cohesion: 1.0e12,
            ..bond(1.0e12, 1.0e11)
        };
        let counting = Arc::new(Counting(props, AtomicU64::new(0)));
        let p = Params::new(DT, law()?)
            .map_err(err("params"))?
            .with_skin(2.0 * g0)
            .map_err(err("skin"))?
            .with_gravity(Vector3::new(0.0, 0.0, -9.81))
            .map_err(err("gravity"))?
            .with_damping(Damping::new(0.7, 0.0).map_err(err("damping"))?)
            .with_bonds(
                counting.clone(),
                Arc::new(GapRule::new(2.0 * g0).map_err(err("rule"))?),
            );
        let made = w.bond_touching(&p).map_err(err("bond set-up"))?;
        let (mut steps, mut prev, mut change) = (0u64, 0.0f64, f64::INFINITY);
        while steps < 2_000_000 {
            for _ in 0..5000 {
                step(&p, &mut w).map_err(err("step"))?;
            }
            steps += 5000;
            let z = w.bodies().position(n).z;
            change = (z - prev).abs() / z.abs();
            prev = z;
            if change < 1e-7 {
                break;
            }
        }
        let lb = n as f64 * l;
        let ei = props.normal_stiffness * PI * R.powi(4) / 4.0 * l;
        let vol = 4.0 / 3.0 * PI * R.powi(3);
        let expected: f64 = (1..=n)
            .map(|k| {
                let rho = if k == n { tip_rho } else { 2500.0 };
                let x = k as f64 * l;
                rho * vol * 9.81 * x * x * (3.0 * lb - x) / (6.0 * ei)
            })
            .sum();
        let calls = counting.1.load(Ordering::Relaxed) as f64;
        Ok(vec![
            Row::absolute("bonds_made", made as f64, n as f64, 0.0, "1"),
            cantilever_row(
                -w.bodies().position(n).z,
                expected,
                cantilever_predicted_error(n, &props, l),
            ),
            Row::range(
                "last_relative_change_per_5000_steps",
                change,
                None,
                Some(1e-7),
                "1",
            ),
            // Every bond asked once per cycle (plus set-up and the first evaluation).
            Row::absolute(
                "hook_calls_per_bond_cycle",
                calls / (n as f64 * (steps as f64 + 2.0)),
                1.0,
                0.0,
                "1",
            ),
            Row::absolute(
                "intact_bonds",
                w.bonds().counters().intact as f64,
                n as f64,
                0.0,
                "1",
            ),
        ])
    }

    /// A simple cubic lattice of `m³` touching spheres, all neighbour pairs bonded,
    /// small seeded velocities; returns the world and the number of bonds.
    fn lattice(m: usize, hooks: BondHooks) -> Result<(World, Params, usize), CaseError> {
        let mut w = World::new(MaterialTable::new(vec![material(2500.0)?]).map_err(err("table"))?);
        let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for k in 0..m * m * m {
            let (x, y, z) = (k % m, (k / m) % m, k / (m * m));
            let v = Vector3::new(rnd(), rnd(), rnd()) * 1.0e-3;
            w.add_body(
                BodyBuilder::sphere(R)
                    .position(Point3::new(x as f64, y as f64, z as f64) * (2.0 * R))
                    .velocity(v),
            )
            .map_err(err("body"))?;
        }
        let p = Params::new(2.0e-7, law()?)
            .map_err(err("params"))?
            .with_skin(0.1 * R)
            .map_err(err("skin"))?
            .with_bond_hooks(hooks);
        let made = w.bond_touching(&p).map_err(err("bond set-up"))?;
        Ok((w, p, made))
    }

    /// Mean wall time per cycle of `steps` steps after a warm-up, and of its bond
    /// stage ([`dem_core::Timings::bonds`]), s.
    fn cycle_time(w: &mut World, p: &Params, steps: usize) -> Result<(f64, f64), CaseError> {
        for _ in 0..steps / 4 + 1 {
            step(p, w).map_err(err("warm-up"))?;
        }
        let before = w.timings().bonds;
        let t0 = Instant::now();
        for _ in 0..steps {
            step(p, w).map_err(err("step"))?;
        }
        let bonds = (w.timings().bonds - before).as_secs_f64();
        Ok((
            t0.elapsed().as_secs_f64() / steps as f64,
            bonds / steps as f64,
        ))
    }

    /// Cycle time of a bonded packing with a constant-returning hook against the same
    /// bonds with fixed properties (no hook call, no coordination count).
    pub fn update_overhead(ctx: &Context) -> Result<Vec<Row>, CaseError> {
        let (m, steps) = if ctx.full() { (26, 200) } else { (8, 20) };
        let props = BondProperties {
            tensile_strength: 1.0e9,
            cohesion: 1.0e9,
            ..bond(1.0e9, 0.4e11)
        };
        let rule = || GapRule::new(1.0e-3 * R).map_err(err("rule"));
        let mut rows = Vec::new();
        for &threads in &ctx.threads {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .map_err(|e| CaseError::from_err("thread pool", e))?;
            let (hook, fixed, stage, bonds) =
                pool.install(|| -> Result<(f64, f64, f64, usize), CaseError> {
                    let model = Arc::new(ConstantBondModel::new(props).map_err(err("model"))?);
                    let (mut w1, p1, n1) = lattice(m, BondHooks::new(model, Arc::new(rule()?)))?;
                    let fixed = BondHooks::fixed(props, Arc::new(rule()?)).map_err(err("fixed"))?;
                    let (mut w2, p2, _) = lattice(m, fixed)?;
                    // Alternate the two so that machine noise hits both alike.
                    let (mut a, mut b, mut s) = (0.0, 0.0, 0.0);
                    for _ in 0..3 {
                        let (ta, sa) = cycle_time(&mut w1, &p1, steps)?;
                        a += ta;
                        s += sa;
                        b += cycle_time(&mut w2, &p2, steps)?.0;
                    }
                    Ok((a / 3.0, b / 3.0, s / 3.0, n1))
                })?;
            rows.push(Row::measured("bonds", bonds as f64, "1").with_threads(threads));
            rows.push(Row::measured("cycle_time_hook", hook, "s").with_threads(threads));
            rows.push(Row::measured("cycle_time_fixed", fixed, "s").with_threads(threads));
            rows.push(Row::measured("bond_stage_time_hook", stage, "s").with_threads(threads));
            rows.push(
                Row::measured("hook_overhead", 100.0 * (hook / fixed - 1.0), "%")
                    .with_threads(threads),
            );
        }
        Ok(rows)
    }
}

fn verify(name: &'static str, summary: &'static str, run: crate::case::CaseFn) -> Case {
    Case::verify("dem-core", name, summary, run)
}

/// The bond and Burgers cases of `dem-core`.
pub fn cases() -> Vec<Case> {
    vec![
        verify(
            "bond-tension-break",
            "Parallel bond (R = 2 mm, kn = 1e11 Pa/m) pulled apart in small increments: breaks in tension at sigma_c * A (0.5 %).",
            tension_break,
        ),
        verify(
            "bond-shear-break",
            "Parallel bond under normal stress 0, 1.5, 5 MPa compression and 0.5 MPa tension, then sheared: breaks in shear at (c + sigma_comp tan phi) * A (0.5 %).",
            shear_break,
        ),
        verify(
            "bond-bending-stiffness",
            "Parallel bond bent about a diameter: moment/angle = kn * pi R^4/4 and the quadrature of the spring pie; breaks in tension at sigma_c * I/R.",
            bending_stiffness,
        ),
        verify(
            "bond-twist-stiffness",
            "Parallel bond twisted about its normal: moment/angle = ks * pi R^4/2 and the quadrature of the spring pie.",
            twist_stiffness,
        ),
        verify(
            "bond-reglue",
            "A broken bond re-forms with zero force under the gap rule at the first gap <= g_s as the pair closes.",
            reglue,
        ),
        verify(
            "burgers-creep",
            "Burgers contact (Maxwell 0.1 s, Kelvin 10 ms) under constant force: creep curve against the closed form (1 %).",
            burgers_creep,
        ),
        verify(
            "burgers-large-step",
            "Burgers contact at dt = 100 Kelvin times: Kelvin state follows the Crank-Nicolson closed form, stays bounded, creep within 1 %, relaxation energy never grows.",
            burgers_large_step,
        ),
        verify(
            "bond-pair-tension-engine",
            "Two bonded spheres pulled apart at constant speed through the engine's cycle: the bond breaks in tension at sigma_c * A (0.5 %), then no force acts.",
            engine::pair_tension,
        ),
        verify(
            "bond-bending-engine",
            "A bonded pair in the engine, one body fixed, the other turned by 1 mrad about an axis perpendicular to the bond normal: bond moment = kn * pi R^4/4 * theta (1e-6).",
            engine::bending,
        ),
        verify(
            "bond-twist-engine",
            "A bonded pair in the engine, one body fixed, the other turned by 1 mrad about the bond normal: bond moment = ks * pi R^4/2 * theta (1e-6).",
            engine::twist,
        ),
        verify(
            "bond-cantilever",
            "A row of bonded spheres (12 quick, 20 full), one end fixed, under gravity and a dense tip sphere, damped to static: tip deflection against Euler-Bernoulli with EI = kn * I * L (tolerance: the predicted discretisation and shear error, 0.30 % quick, 0.11 % full); the hook is called once per bond per cycle.",
            engine::cantilever,
        ),
        Case {
            name: "bond-update-overhead",
            krate: "dem-core",
            kind: Kind::Bench,
            summary: "Simple cubic packing of bonded spheres (26^3: 50,700 bonds full; 8^3 quick): cycle time with a constant-returning bond hook against fixed bond properties, the overhead in percent, and the bond stage's time per cycle (coordination, updates, formation).",
            run: engine::update_overhead,
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::engine::{cantilever_predicted_error, cantilever_row};
    use dem_core::bond::BondProperties;

    fn props() -> BondProperties {
        BondProperties {
            normal_stiffness: 1.0e11,
            shear_stiffness: 1.0e11,
            radius: 1.0e-3,
            tensile_strength: 1.0e12,
            cohesion: 1.0e12,
            friction_angle: 0.5,
            moment_factor: 1.0,
            normal_viscosity: 0.0,
        }
    }

    #[test]
    fn a_mis_scaled_beam_fails_the_cantilever_row() {
        // n = 12 segments of l = 2R: 1/(4·144) + 3/(16·144) = 7/2304 = 0.304 %
        let pred = cantilever_predicted_error(12, &props(), 2.0e-3);
        assert!((pred - 7.0 / 2304.0).abs() < 1e-15, "{pred}");
        let expected = 1.0e-4;
        // a beam 2 % too soft (EI mis-scaled) passed the old 5 % row and fails now
        assert!(!cantilever_row(1.02 * expected, expected, pred).ok());
        assert!(!cantilever_row(0.98 * expected, expected, pred).ok());
        // within the predicted model error it passes
        assert!(cantilever_row((1.0 + 0.9 * pred) * expected, expected, pred).ok());
    }
}
