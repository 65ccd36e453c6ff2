//! Parallel bonds and the Burgers kernel against closed forms written here:
//! tension and Mohr–Coulomb shear breaks (Potyondy & Cundall 2004), bending and twisting
//! stiffness `k̄_nĪ`, `k̄_sJ̄` (with `Ī`, `J̄` also by quadrature over the disc), frame
//! rotation, the Kelvin–Voigt dashpot, re-gluing under the gap rule, and Burgers creep.

use dem_core::DemError;
use dem_core::bond::{
    BondBreak, BondCounters, BondFormationRule, BondIncrement, BondModel, BondProperties,
    BondQuery, ConstantBondModel, FormationQuery, GapRule, NormalForce, ParallelBond,
};
use dem_core::contact::burgers::{
    Burgers, BurgersContact, BurgersModel, BurgersQuery, BurgersState, BurgersVectorState,
    ConstantBurgersModel,
};
use dem_core::na::{Point3, Rotation3, Vector3};
use std::f64::consts::PI;

/// Mortar-like bond: `E* = 1 GPa` over `L = 10 mm` gives `k̄ = 1e11 Pa/m`; `R̄ = 2 mm`.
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

const DT: f64 = 1.0e-6;

fn z() -> Vector3<f64> {
    Vector3::z()
}

fn inc(opening: f64, shear: Vector3<f64>, rotation: Vector3<f64>) -> BondIncrement {
    BondIncrement {
        normal: z(),
        opening,
        shear,
        rotation,
        frame_spin: 0.0,
        dt: DT,
    }
}

/// Drives `bond` with the same increment until it breaks (at most `max` steps); returns
/// the outcome of the breaking step and the number of steps.
fn drive(
    bond: &mut ParallelBond,
    p: &BondProperties,
    i: &BondIncrement,
    max: usize,
) -> (dem_core::bond::BondOutcome, usize) {
    for n in 1..=max {
        let o = bond.update(p, i).unwrap();
        if o.broke.is_some() {
            return (o, n);
        }
    }
    panic!("the bond did not break in {max} steps");
}

#[test]
fn pulled_apart_breaks_in_tension_at_strength_times_area() {
    let p = mortar();
    let area = PI * p.radius * p.radius;
    let f_c = p.tensile_strength * area; // 12.566 N
    // Opening per step: 1/2000 of the opening at break, so the overshoot is ≤ 0.05 %.
    let d = f_c / (p.normal_stiffness * area) / 2000.0;
    let mut bond = ParallelBond::new(&z()).unwrap();
    let (o, steps) = drive(
        &mut bond,
        &p,
        &inc(d, Vector3::zeros(), Vector3::zeros()),
        5000,
    );
    assert_eq!(o.broke, Some(BondBreak::Tension));
    assert_eq!(bond.broken(), Some(BondBreak::Tension));
    // 0.5 %: the required tolerance; the step overshoot above is 0.05 %.
    let f = o.normal_force.tension();
    assert!((f - f_c).abs() <= 0.005 * f_c, "{f} N vs {f_c} N");
    assert!(f >= f_c, "broke below strength: {f} < {f_c}");
    // The break opening is 2000 increments; round-off may add one.
    assert!((2000..=2001).contains(&steps), "{steps} steps");
    // Broken: no force, no stiffness, stays broken.
    let after = bond
        .update(&p, &inc(-d, Vector3::zeros(), Vector3::zeros()))
        .unwrap();
    assert!(!after.intact);
    assert_eq!(after.load.force_on_i, Vector3::zeros());
    assert_eq!(bond.state().normal_force(), NormalForce::ZERO);
}

/// Compress by `sigma_comp` (Pa), then shear along x until the bond breaks; returns the
/// shear force at break (N) and the mode.
fn shear_break(p: &BondProperties, sigma_comp: f64) -> (f64, BondBreak) {
    let area = PI * p.radius * p.radius;
    let mut bond = ParallelBond::new(&z()).unwrap();
    let closing = sigma_comp * area / (p.normal_stiffness * area);
    bond.update(p, &inc(-closing, Vector3::zeros(), Vector3::zeros()))
        .unwrap();
    let expect = (p.cohesion + sigma_comp * p.friction_angle.tan()) * area;
    let ds = expect / (p.shear_stiffness * area) / 2000.0;
    let (o, _) = drive(
        &mut bond,
        p,
        &inc(0.0, Vector3::x() * ds, Vector3::zeros()),
        10_000,
    );
    (o.shear_force, o.broke.unwrap())
}

#[test]
fn sheared_under_compression_breaks_at_mohr_coulomb_strength() {
    let p = mortar();
    let area = PI * p.radius * p.radius;
    for sigma_comp in [0.0, 1.5e6, 5.0e6] {
        let (fs, mode) = shear_break(&p, sigma_comp);
        let expect = (p.cohesion + sigma_comp * (30f64.to_radians()).tan()) * area;
        assert_eq!(mode, BondBreak::Shear, "sigma = {sigma_comp}");
        // 0.5 %: the required tolerance; the step overshoot is 0.05 %.
        assert!(
            (fs - expect).abs() <= 0.005 * expect,
            "{fs} N vs {expect} N"
        );
    }
}

#[test]
fn shear_strength_falls_under_tension() {
    // Tension σ = 0.5 σ̄_c lowers the strength to c̄ − σ tan φ̄.
    let p = mortar();
    let area = PI * p.radius * p.radius;
    let (fs, mode) = shear_break(&p, -0.5e6);
    let expect = (2.0e6 - 0.5e6 * (30f64.to_radians()).tan()) * area;
    assert_eq!(mode, BondBreak::Shear);
    assert!(
        (fs - expect).abs() <= 0.005 * expect,
        "{fs} N vs {expect} N"
    );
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

#[test]
fn bending_stiffness_is_kn_times_inertia() {
    let p = BondProperties {
        moment_factor: 0.0,
        ..mortar()
    };
    let mut bond = ParallelBond::new(&z()).unwrap();
    let dtheta = 1.0e-6;
    let steps = 100;
    let mut last = None;
    for _ in 0..steps {
        last = Some(
            bond.update(&p, &inc(0.0, Vector3::zeros(), Vector3::x() * dtheta))
                .unwrap(),
        );
    }
    let m = last.unwrap().load.moment_on_i;
    let theta = dtheta * steps as f64;
    let k = m.x / theta;
    let closed = p.normal_stiffness * PI * p.radius.powi(4) / 4.0;
    // A pie of normal springs rotated by θ about x: stress k̄_n θ y, moment ∫ k̄_n θ y² dA.
    let quad = p.normal_stiffness * disc_integral(p.radius, 400, |r, t| (r * t.sin()).powi(2));
    // 1e-12: the same sum of 100 equal increments in floating point.
    assert!((k - closed).abs() <= 1e-12 * closed, "{k} vs {closed}");
    // 1e-4: midpoint-rule error on a 400×400 grid is ~1/(4·400²) relative.
    assert!((k - quad).abs() <= 1e-4 * quad, "{k} vs {quad}");
    assert!(m.y.abs() + m.z.abs() <= 1e-12 * m.x.abs());
}

#[test]
fn twisting_stiffness_is_ks_times_polar_moment() {
    let p = BondProperties {
        moment_factor: 0.0,
        ..mortar()
    };
    let mut bond = ParallelBond::new(&z()).unwrap();
    let dtheta = 1.0e-6;
    let mut last = None;
    for _ in 0..100 {
        last = Some(
            bond.update(&p, &inc(0.0, Vector3::zeros(), Vector3::z() * dtheta))
                .unwrap(),
        );
    }
    let m = last.unwrap().load.moment_on_i;
    let k = m.z / (100.0 * dtheta);
    let closed = p.shear_stiffness * PI * p.radius.powi(4) / 2.0;
    // Shear springs twisted by θ: stress k̄_s θ r, moment ∫ k̄_s θ r² dA.
    let quad = p.shear_stiffness * disc_integral(p.radius, 400, |r, _| r * r);
    assert!((k - closed).abs() <= 1e-12 * closed, "{k} vs {closed}");
    assert!((k - quad).abs() <= 1e-4 * quad, "{k} vs {quad}");
}

#[test]
fn bending_breaks_in_tension_at_peripheral_stress() {
    // β̄ = 1: σ̄ = |M̄_b| R̄/Ī reaches σ̄_c at M = σ̄_c Ī/R̄ = σ̄_c π R̄³/4.
    let p = mortar();
    let m_c = p.tensile_strength * PI * p.radius.powi(3) / 4.0;
    let kb = p.normal_stiffness * PI * p.radius.powi(4) / 4.0;
    let d = m_c / kb / 2000.0;
    let mut bond = ParallelBond::new(&z()).unwrap();
    let mut m_prev = 0.0;
    let mut broke = None;
    for _ in 0..5000 {
        let o = bond
            .update(&p, &inc(0.0, Vector3::zeros(), Vector3::y() * d))
            .unwrap();
        if let Some(mode) = o.broke {
            broke = Some((mode, o.stresses.tensile));
            break;
        }
        m_prev = o.load.moment_on_i.norm();
    }
    let (mode, sigma) = broke.expect("bond must break");
    assert_eq!(mode, BondBreak::Tension);
    assert!((sigma - p.tensile_strength).abs() <= 0.005 * p.tensile_strength);
    // 0.1 %: one step of 1/2000 below the break moment.
    assert!((m_prev - m_c).abs() <= 1e-3 * m_c, "{m_prev} vs {m_c}");
}

#[test]
fn shear_force_turns_with_the_pair() {
    // Shear δ along x, then the pair turns rigidly by 30° about y in 300 steps: the shear
    // force keeps its length and turns with the frame (no relative motion).
    let p = mortar();
    let area = PI * p.radius * p.radius;
    let mut bond = ParallelBond::new(&z()).unwrap();
    let ds = 1.0e-6;
    bond.update(&p, &inc(0.0, Vector3::x() * ds, Vector3::zeros()))
        .unwrap();
    let total = 30f64.to_radians();
    let mut n = z();
    for k in 1..=300 {
        let rot = Rotation3::from_axis_angle(&Vector3::y_axis(), total * k as f64 / 300.0);
        n = rot * z();
        let step = BondIncrement {
            normal: n,
            ..inc(0.0, Vector3::zeros(), Vector3::zeros())
        };
        bond.update(&p, &step).unwrap();
    }
    let expect = Rotation3::from_axis_angle(&Vector3::y_axis(), total)
        * Vector3::x()
        * (p.shear_stiffness * area * ds);
    let fs = bond.state().shear_force();
    assert!(
        (fs - expect).norm() <= 1e-12 * expect.norm(),
        "{fs} vs {expect}"
    );
    assert!(fs.dot(&n).abs() <= 1e-12 * expect.norm());
}

#[test]
fn shear_and_bending_turn_with_a_rigid_spin_about_the_normal() {
    // Shear along x and bending about x, then both bodies spin together about n = z by
    // 90° in 90 steps: F̄_s and M̄_b turn to y, keeping their length; M̄_t is unchanged.
    let p = mortar();
    let area = PI * p.radius * p.radius;
    let mut bond = ParallelBond::new(&z()).unwrap();
    bond.update(
        &p,
        &inc(0.0, Vector3::x() * 1e-6, Vector3::new(1e-5, 0.0, 2e-5)),
    )
    .unwrap();
    let twist = bond.state().twist_moment();
    for _ in 0..90 {
        let step = BondIncrement {
            frame_spin: 1f64.to_radians(),
            ..inc(0.0, Vector3::zeros(), Vector3::zeros())
        };
        bond.update(&p, &step).unwrap();
    }
    let fs = p.shear_stiffness * area * 1e-6;
    let mb = p.normal_stiffness * PI * p.radius.powi(4) / 4.0 * 1e-5;
    // 1e-12: 90 exact rotations in floating point.
    assert!((bond.state().shear_force() - Vector3::y() * fs).norm() <= 1e-12 * fs);
    assert!((bond.state().bending_moment() - Vector3::y() * mb).norm() <= 1e-12 * mb);
    assert_eq!(bond.state().twist_moment(), twist);
}

#[test]
fn kelvin_voigt_dashpot_adds_rate_force() {
    let p = BondProperties {
        normal_viscosity: 2.0e5, // Pa·s/m
        ..mortar()
    };
    let area = PI * p.radius * p.radius;
    let d = 1.0e-9;
    let mut bond = ParallelBond::new(&z()).unwrap();
    let mut o = None;
    for _ in 0..10 {
        o = Some(
            bond.update(&p, &inc(d, Vector3::zeros(), Vector3::zeros()))
                .unwrap(),
        );
    }
    // F = k̄_n Ā δ + η̄_n Ā δ̇, δ = 10 d, δ̇ = d/Δt.
    let expect = p.normal_stiffness * area * 10.0 * d + 2.0e5 * area * d / DT;
    let f = o.unwrap().normal_force.tension();
    assert!((f - expect).abs() <= 1e-12 * expect, "{f} vs {expect}");
    // The dashpot is a rate term: the stored spring force excludes it.
    let spring = bond.state().normal_force().tension();
    assert!((spring - p.normal_stiffness * area * 10.0 * d).abs() <= 1e-12 * spring);
}

#[test]
fn bond_load_conserves_angular_momentum() {
    // Moments about the origin of both bodies' loads sum to zero.
    let p = mortar();
    let mut bond = ParallelBond::new(&z()).unwrap();
    let o = bond
        .update(
            &p,
            &inc(
                1e-7,
                Vector3::new(2e-7, -1e-7, 0.0),
                Vector3::new(1e-5, 2e-5, -3e-5),
            ),
        )
        .unwrap();
    let (a_i, a_j) = (4.0e-3, 6.0e-3);
    let xi = Point3::new(0.1, 0.2, 0.3);
    let xj = xi + z() * (a_i + a_j);
    let [ti, tj] = o.load.torques(&z(), a_i, a_j);
    let f = o.load.force_on_i;
    let total = xi.coords.cross(&f) + ti + xj.coords.cross(&(-f)) + tj;
    assert!(
        total.norm() <= 1e-12 * (f.norm() * 0.3 + ti.norm()),
        "{total}"
    );
}

#[test]
fn broken_bond_reforms_when_gap_falls_to_gs() {
    let p = mortar();
    let gs = 5.0e-5;
    let rule = GapRule::new(gs).unwrap();
    let mut bond = ParallelBond::new(&z()).unwrap();
    let mut counters = BondCounters::default();
    let (o, _) = drive(
        &mut bond,
        &p,
        &inc(1e-8, Vector3::zeros(), Vector3::zeros()),
        10_000,
    );
    counters.record(&o);
    assert_eq!(counters.broken_tension, 1);
    // The pair moves apart to a gap of 1e-4 m, then back by 1e-6 m a step.
    let dg = 1.0e-6;
    let mut formed_at = None;
    for k in 0..200 {
        let gap = 1.0e-4 - k as f64 * dg;
        let q = FormationQuery {
            gap,
            contact_point: Point3::origin(),
            was_bonded: true,
            time: 0.0,
        };
        if !bond.is_intact() && rule.forms(&q) {
            bond.reform(&z()).unwrap();
            counters.record_reglue();
            formed_at = Some(gap);
        }
    }
    let g = formed_at.expect("the bond must reform");
    // First gap of the sequence at or below g_s: within one step of g_s, never above it.
    assert!(
        g <= gs && g > gs - dg * (1.0 + 1e-9),
        "formed at {g}, g_s = {gs}"
    );
    assert!(bond.is_intact());
    assert_eq!(bond.state().normal_force(), NormalForce::ZERO);
    assert_eq!(counters.reglued, 1);
    // The new bond carries load again from zero.
    let o = bond
        .update(&p, &inc(1e-8, Vector3::zeros(), Vector3::zeros()))
        .unwrap();
    let expect = p.normal_stiffness * PI * p.radius.powi(2) * 1e-8;
    assert!((o.normal_force.tension() - expect).abs() <= 1e-12 * expect);
    assert!(!rule.forms(&FormationQuery {
        gap: gs * 1.01,
        contact_point: Point3::origin(),
        was_bonded: true,
        time: 0.0
    }));
}

#[test]
fn constant_model_and_invalid_input() {
    let m = ConstantBondModel::new(mortar()).unwrap();
    let q = BondQuery {
        contact_point: Point3::origin(),
        bond_length: 0.01,
        coordination: [4, 6],
        equivalent_radius: [0.005, 0.005],
        shared: 1,
        time: 1.0,
    };
    let model: &dyn BondModel = &m;
    assert_eq!(model.properties(&q).unwrap(), mortar());
    let bad = BondProperties {
        radius: f64::NAN,
        ..mortar()
    };
    match ConstantBondModel::new(bad) {
        Err(DemError::InvalidParameter { field, .. }) => assert_eq!(field, "bond.radius"),
        other => panic!("{other:?}"),
    }
    let bad = BondProperties {
        friction_angle: PI / 2.0,
        ..mortar()
    };
    assert!(bad.check().is_err());
    assert!(ParallelBond::new(&Vector3::new(0.0, 0.0, 2.0)).is_err());
    let mut bond = ParallelBond::new(&z()).unwrap();
    assert!(
        bond.update(
            &mortar(),
            &inc(f64::INFINITY, Vector3::zeros(), Vector3::zeros())
        )
        .is_err()
    );
    assert!(GapRule::new(f64::NAN).is_err());
}

// ---------- Burgers ----------

/// An asphalt-mastic-like contact: `K_m = 1e6 N/m`, `C_m = 1e5 N·s/m` (0.1 s),
/// `K_k = 5e5 N/m`, `C_k = 5e3 N·s/m` (10 ms).
fn mastic() -> Burgers {
    Burgers::new(1.0e6, 1.0e5, 5.0e5, 5.0e3).unwrap()
}

/// Holds the force at `force` for one step of `dt`: finds the displacement increment by
/// the linearity of the update (two probes), so it does not reuse the update's algebra.
fn hold(b: &Burgers, s: &mut BurgersState, force: f64, dt: f64) -> f64 {
    let f0 = b.step(&mut s.clone(), 0.0, dt).unwrap();
    let probe = 1.0e-6;
    let f1 = b.step(&mut s.clone(), probe, dt).unwrap();
    let du = (force - f0) * probe / (f1 - f0);
    b.step(s, du, dt).unwrap();
    du
}

/// `u(t) = F/K_m + F t/C_m + (F/K_k)(1 − e^{−K_k t/C_k})`, written out here.
fn creep_closed(f: f64, t: f64) -> f64 {
    f / 1.0e6 + f * t / 1.0e5 + f / 5.0e5 * (1.0 - (-t * 5.0e5 / 5.0e3).exp())
}

#[test]
fn burgers_creep_matches_closed_form() {
    let b = mastic();
    let f = 10.0;
    let mut s = BurgersState::default();
    // The load is applied in a step 1e-9 of the Kelvin time: the instantaneous response.
    let t0 = 1.0e-11;
    let mut u = hold(&b, &mut s, f, t0);
    let mut t = t0;
    let dt = b.kelvin_time() / 50.0;
    let mut worst = 0.0f64;
    for _ in 0..1000 {
        u += hold(&b, &mut s, f, dt);
        t += dt;
        worst = worst.max((u - creep_closed(f, t)).abs() / creep_closed(f, t));
    }
    // 1 %: the required tolerance; Crank–Nicolson at Δt = τ_k/50 is within ~1e-4.
    assert!(worst <= 0.01, "worst relative creep error {worst}");
    assert!((s.force - f).abs() <= 1e-9 * f);
    assert!((b.creep(f, t) - creep_closed(f, t)).abs() <= 1e-12 * creep_closed(f, t));
}

#[test]
fn burgers_is_stable_at_100_kelvin_times() {
    let b = mastic();
    let f = 10.0;
    let dt = 100.0 * b.kelvin_time();
    let mut s = BurgersState::default();
    let mut u = hold(&b, &mut s, f, 1.0e-11);
    // Crank–Nicolson Kelvin factor r = A/B; under constant force u_k,n = (F/K_k)(1 − rⁿ)
    // from u_k,0 ≈ 0: bounded by 2F/K_k, decaying.
    let h = 5.0e5 * dt / (2.0 * 5.0e3);
    let r = (1.0 - h) / (1.0 + h);
    let mut t = 1.0e-11;
    for n in 1..=300 {
        u += hold(&b, &mut s, f, dt);
        t += dt;
        let expect_uk = f / 5.0e5 * (1.0 - r.powi(n));
        assert!(
            (s.kelvin_displacement - expect_uk).abs() <= 1e-6 * f / 5.0e5,
            "step {n}: {} vs {expect_uk}",
            s.kelvin_displacement
        );
        assert!(s.kelvin_displacement.abs() <= 2.0 * f / 5.0e5);
    }
    // After 300 steps |r|³⁰⁰ ≈ 6e-6: the creep matches the closed form within 1 %.
    let rel = (u - creep_closed(f, t)).abs() / creep_closed(f, t);
    assert!(rel <= 0.01, "{rel}");
}

#[test]
fn burgers_relaxation_never_gains_energy_at_large_steps() {
    // Held displacement: the stored energy f²/(2K_m) + K_k u_k²/2 must not grow, at any
    // step size (an explicit update grows it without bound here).
    let b = mastic();
    for dt in [1e-4, 1.0, 1e3] {
        let mut s = BurgersState::default();
        b.step(&mut s, 1.0e-5, 1.0e-12).unwrap();
        let mut e = b.stored_energy(&s);
        assert!(e > 0.0);
        for _ in 0..1000 {
            b.step(&mut s, 0.0, dt).unwrap();
            let e1 = b.stored_energy(&s);
            assert!(e1 <= e * (1.0 + 1e-12), "dt {dt}: {e1} > {e}");
            e = e1;
        }
        assert!(s.force.is_finite());
    }
}

#[test]
fn burgers_instantaneous_stiffness_and_vector_form() {
    let b = mastic();
    let dt = 1.0e-3;
    let kin = b.instantaneous_stiffness(dt).unwrap();
    let bb = 1.0 + 5.0e5 * dt / (2.0 * 5.0e3);
    let c = 1.0 / 1.0e6 + dt / (2.0 * 1.0e5) + dt / (2.0 * 5.0e3 * bb);
    assert!((kin - 1.0 / c).abs() <= 1e-12 / c);
    assert!(kin < 1.0e6);
    // Slope of the force against the increment from rest equals 1/C.
    let f = b.step(&mut BurgersState::default(), 1e-6, dt).unwrap();
    assert!((f / 1e-6 - kin).abs() <= 1e-9 * kin);
    // The vector form is the scalar form per component.
    let mut sv = BurgersVectorState::default();
    let mut sx = BurgersState::default();
    let mut sy = BurgersState::default();
    for k in 0..50 {
        let du = Vector3::new(1e-6 * k as f64, -2e-7, 0.0);
        b.step_vector(&mut sv, &du, dt).unwrap();
        b.step(&mut sx, du.x, dt).unwrap();
        b.step(&mut sy, du.y, dt).unwrap();
    }
    assert_eq!(sv.force.x, sx.force);
    assert_eq!(sv.force.y, sy.force);
    assert!(Burgers::new(1.0, -1.0, 1.0, 1.0).is_err());
    assert!(b.step(&mut sx, f64::NAN, dt).is_err());
    assert!(b.step(&mut sx, 0.0, 0.0).is_err());
}

#[test]
fn bond_state_round_trips_through_json_bit_for_bit() {
    // Checkpoints must restore a bond exactly: same bits, same next update.
    let p = mortar();
    let mut bond = ParallelBond::new(&z()).unwrap();
    for k in 0..7 {
        let t = 1e-7 * (k as f64 + 0.3);
        bond.update(
            &p,
            &inc(
                t,
                Vector3::new(t, -0.7 * t, 0.0),
                Vector3::new(3.0 * t, t, 9.0 * t),
            ),
        )
        .unwrap();
    }
    let text = serde_json::to_string(&bond).unwrap();
    let mut back: ParallelBond = serde_json::from_str(&text).unwrap();
    assert_eq!(back, bond);
    let i = inc(
        1e-7,
        Vector3::new(0.0, 1e-7, 0.0),
        Vector3::new(0.0, 0.0, 1e-6),
    );
    assert_eq!(back.update(&p, &i).unwrap(), bond.update(&p, &i).unwrap());
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(32))]

    /// In a fixed frame the bond is linear elastic: after any sequence of increments its
    /// force and moments equal the stiffnesses times the summed increments.
    #[test]
    fn fixed_frame_response_is_path_independent(
        steps in proptest::collection::vec(
            (-1e-9..1e-9f64, -1e-9..1e-9f64, -1e-9..1e-9f64, -1e-7..1e-7f64, -1e-7..1e-7f64, -1e-7..1e-7f64),
            1..40,
        )
    ) {
        let p = mortar();
        let (a, i, j) = (PI * 4e-6, PI * 16e-12 / 4.0, PI * 16e-12 / 2.0);
        let mut bond = ParallelBond::new(&z()).unwrap();
        let (mut dn, mut ds, mut th) = (0.0, Vector3::zeros(), Vector3::zeros());
        for &(n, sx, sy, rx, ry, rz) in &steps {
            let s = Vector3::new(sx, sy, 0.0);
            let r = Vector3::new(rx, ry, rz);
            let o = bond.update(&p, &inc(n, s, r)).unwrap();
            proptest::prop_assert!(o.intact, "small increments never break the bond");
            dn += n;
            ds += s;
            th += r;
        }
        let st = bond.state();
        // Round-off of summing ≤ 40 increments is ~1e-14 of the sums' scale (1e-8 m,
        // 1e-6 rad); 1e-9 of that scale leaves a wide margin yet catches any wrong factor.
        let tol = 1e-9;
        proptest::prop_assert!((st.normal_force().tension() - 1e11 * a * dn).abs() <= tol * 1e11 * a * 1e-8);
        proptest::prop_assert!((st.shear_force() - ds * (0.4e11 * a)).norm() <= tol * 0.4e11 * a * 1e-8);
        proptest::prop_assert!((st.twist_moment() - 0.4e11 * j * th.z).abs() <= tol * 0.4e11 * j * 1e-6);
        let mb = Vector3::new(th.x, th.y, 0.0) * (1e11 * i);
        proptest::prop_assert!((st.bending_moment() - mb).norm() <= tol * 1e11 * i * 1e-6);
    }
}

#[test]
fn burgers_hook_returns_its_constants_and_the_larger_stiffness() {
    let shear = Burgers::new(4.0e5, 4.0e4, 2.0e5, 2.0e3).unwrap();
    let contact = BurgersContact {
        normal: mastic(),
        shear,
    };
    let model: &dyn BurgersModel = &ConstantBurgersModel { contact };
    let q = BurgersQuery {
        body_i: 0,
        body_j: Some(1),
        contact_point: Point3::origin(),
        distance: 0.01,
        time: 2.0,
    };
    let got = model.contact(&q).unwrap();
    assert_eq!(got, contact);
    // The normal element is the stiffer: 1/C with K_m = 1e6 N/m beats K_m = 4e5 N/m.
    let dt = 1.0e-4;
    let k = got.instantaneous_stiffness(dt).unwrap();
    assert_eq!(k, mastic().instantaneous_stiffness(dt).unwrap());
    assert!(k > shear.instantaneous_stiffness(dt).unwrap());
}
