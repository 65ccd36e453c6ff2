//! Parallel bonds inside the engine's cycle, against closed forms written here:
//! tension break at `σ̄_c·Ā`, Mohr–Coulomb shear break at `(c̄ + σ tan φ̄)·Ā`,
//! re-gluing within `g_s`, an Euler–Bernoulli cantilever of bonded spheres, the hook
//! called for every bond every cycle, determinism across thread counts and restarts.
//!
//! Kinematic driving: a huge mass scale (`s = 1e12`) makes the bodies' inertia so large
//! that the bond forces (a few N) change their velocities by less than 1e-6 relative over
//! a test, so prescribed velocities stay prescribed.

use crate::scenes::{bits, jittered_box, on_threads};
use dem_core::bond::{
    BondFormationRule, BondModel, BondProperties, BondQuery, ConstantBondModel, FormationQuery,
    GapRule,
};
use dem_core::io::checkpoint;
use dem_core::na::{Point3, Vector3};
use dem_core::{
    BodyBuilder, ContactModel, Damping, LinearSpringDashpot, Material, MaterialTable, Params,
    World, step,
};
use std::f64::consts::PI;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

const R: f64 = 1.0e-3;
const DT: f64 = 1.0e-6;

/// Mortar-like bond, `R̄ = R`: `k̄_n = 1e11`, `k̄_s = 4e10` Pa/m, `σ̄_c = 1 MPa`,
/// `c̄ = 2 MPa`, `φ̄ = 30°`, `β̄ = 1`, no dashpot.
fn mortar() -> BondProperties {
    BondProperties {
        normal_stiffness: 1.0e11,
        shear_stiffness: 0.4e11,
        radius: R,
        tensile_strength: 1.0e6,
        cohesion: 2.0e6,
        friction_angle: 30f64.to_radians(),
        moment_factor: 1.0,
        normal_viscosity: 0.0,
    }
}

fn area() -> f64 {
    PI * R * R
}

fn material(density: f64) -> Material {
    Material::new(1.0e7, 0.3, density)
        .unwrap()
        .with_friction(0.5)
        .unwrap()
}

/// Two spheres of radius `R` touching along x, body 0 at the origin.
fn pair(g_s: f64) -> (World, Params) {
    let mut w = World::new(MaterialTable::new(vec![material(2500.0)]).unwrap());
    w.add_body(BodyBuilder::sphere(R).position(Point3::origin()))
        .unwrap();
    w.add_body(BodyBuilder::sphere(R).position(Point3::new(2.0 * R, 0.0, 0.0)))
        .unwrap();
    w.set_mass_scale(1.0e12).unwrap();
    let model = ContactModel::Linear(LinearSpringDashpot::fixed(1.0e4, 1.0e4).unwrap());
    let p = Params::new(DT, model)
        .unwrap()
        .with_skin(1.0e-6)
        .unwrap()
        .with_bonds(
            Arc::new(ConstantBondModel::new(mortar()).unwrap()),
            Arc::new(GapRule::new(g_s).unwrap()),
        );
    (w, p)
}

fn normal_tension(w: &World) -> f64 {
    w.bonds()
        .get(0, 1)
        .unwrap()
        .state()
        .normal_force()
        .tension()
}

/// Pulls body 1 at speed `v` until the bond breaks; returns the bond tension of the
/// last intact step and the body force on body 1 then.
fn pull_to_break(w: &mut World, p: &Params, v: f64, max: usize) -> (f64, Vector3<f64>) {
    w.bodies_mut()
        .set_velocity(1, Vector3::new(v, 0.0, 0.0))
        .unwrap();
    let (mut last, mut force) = (0.0, Vector3::zeros());
    let broken0 = w.bonds().totals().broken_tension;
    for _ in 0..max {
        step(p, w).unwrap();
        if w.bonds().totals().broken_tension > broken0 {
            return (last, force);
        }
        last = normal_tension(w);
        force = w.bodies().force(1);
    }
    panic!("the bond did not break in {max} steps");
}

/// Parameters that gain a bond rule between steps make the list reach the rule's gap
/// at once: a pair 20 µm apart, listed first with a 1 µm skin and no bonds, bonds in
/// the first step with `g_s = 50 µm` (before the list followed the rule, it bonded only
/// once the bodies had moved half a skin, here never).
#[test]
fn a_bond_rule_added_between_steps_reaches_its_gap_in_the_next_step() {
    let (_, bonded) = pair(5.0e-5);
    let mut w = World::new(MaterialTable::new(vec![material(2500.0)]).unwrap());
    for x in [0.0, 2.0 * R + 2.0e-5] {
        w.add_body(BodyBuilder::sphere(R).position(Point3::new(x, 0.0, 0.0)))
            .unwrap();
    }
    let model = ContactModel::Linear(LinearSpringDashpot::fixed(1.0e4, 1.0e4).unwrap());
    let plain = Params::new(DT, model).unwrap().with_skin(1.0e-6).unwrap();
    for _ in 0..3 {
        step(&plain, &mut w).unwrap();
    }
    assert!(w.bonds().is_empty());
    step(&bonded, &mut w).unwrap();
    assert!(w.bonds().get(0, 1).is_some_and(|b| b.is_intact()));
}

#[test]
fn a_bonded_pair_pulled_apart_breaks_at_tensile_strength_times_area() {
    let (mut w, p) = pair(1.0e-6);
    assert_eq!(w.bond_touching(&p).unwrap(), 1);
    // Opening per step v·Δt = 1e-9 m against σ̄_c/k̄_n = 1e-5 m: 1/10000 per step.
    let (f, body) = pull_to_break(&mut w, &p, 1.0e-3, 20_000);
    let expected = 1.0e6 * area();
    // 0.5 %: the required tolerance; the overshoot is one increment, 1e-4 relative.
    assert!(
        (f - expected).abs() <= 5e-3 * expected,
        "break at {f} N, σ̄_c·Ā = {expected} N"
    );
    // The bond pulls body 1 back towards body 0 with that tension.
    assert!((body.x + f).abs() <= 1e-9 * f, "{body:?} vs {f}");
    let c = w.bonds().counters();
    assert_eq!((c.broken_tension, c.intact), (1, 0));
    // After the break only the contact law acts: apart, no force at all.
    step(&p, &mut w).unwrap();
    assert_eq!(w.bodies().force(1), Vector3::zeros());
}

#[test]
fn a_bonded_pair_sheared_under_compression_breaks_at_mohr_coulomb_strength() {
    let (mut w, p) = pair(1.0e-6);
    w.bond_touching(&p).unwrap();
    // Compress the bond by δ = v·N·Δt = 2e-6 m: F_c = k̄_nĀ·δ, σ_comp = k̄_n·δ = 0.2 MPa.
    let (v, n) = (1.0e-3, 2000);
    w.bodies_mut()
        .set_velocity(1, Vector3::new(-v, 0.0, 0.0))
        .unwrap();
    for _ in 0..n {
        step(&p, &mut w).unwrap();
    }
    let sigma = mortar().normal_stiffness * v * n as f64 * DT;
    let fc = -normal_tension(&w);
    // 1e-6: the driven bodies keep their speeds to that (mass scale, see the header).
    assert!(
        (fc - sigma * area()).abs() <= 1e-6 * fc,
        "{fc} vs {}",
        sigma * area()
    );
    // Shear: both spheres spin at ω about z; their contact points slide at
    // ω(a_i + a_j) along −y while the centres stay put (no change of the gap).
    let omega = 0.5;
    let b = w.bodies_mut();
    b.set_velocity(1, Vector3::zeros()).unwrap();
    b.set_angular_velocity(0, Vector3::new(0.0, 0.0, omega))
        .unwrap();
    b.set_angular_velocity(1, Vector3::new(0.0, 0.0, omega))
        .unwrap();
    // Equal spins: no relative rotation, hence no bending or twist moment.
    let broken0 = w.bonds().totals().broken_shear;
    let mut last = 0.0;
    for _ in 0..200_000 {
        step(&p, &mut w).unwrap();
        if w.bonds().totals().broken_shear > broken0 {
            break;
        }
        last = w.bonds().get(0, 1).unwrap().state().shear_force().norm();
    }
    assert_eq!(
        w.bonds().totals().broken_shear,
        broken0 + 1,
        "no shear break"
    );
    assert_eq!(w.bonds().totals().broken_tension, 0);
    let expected = (2.0e6 + sigma * 30f64.to_radians().tan()) * area();
    // 0.5 %: the required tolerance; one increment is ~1e-4 of the break force.
    assert!(
        (last - expected).abs() <= 5e-3 * expected,
        "shear break at {last} N, (c + σ tan φ)Ā = {expected} N"
    );
}

#[test]
fn a_broken_pair_pushed_back_within_the_gap_reglues_and_breaks_again_at_strength() {
    let g_s = 1.0e-6;
    let (mut w, p) = pair(g_s);
    w.bond_touching(&p).unwrap();
    let (f1, _) = pull_to_break(&mut w, &p, 1.0e-3, 20_000);
    // Open further, beyond g_s, then push back.
    for _ in 0..2000 {
        step(&p, &mut w).unwrap();
    }
    assert_eq!(w.bonds().totals().reglued, 0, "re-glued while opening");
    w.bodies_mut()
        .set_velocity(1, Vector3::new(-1.0e-3, 0.0, 0.0))
        .unwrap();
    let mut glued_at = None;
    for _ in 0..40_000 {
        step(&p, &mut w).unwrap();
        if w.bonds().counters().reglued == 1 {
            glued_at = Some(w.bodies().position(1).x - 2.0 * R);
            break;
        }
    }
    let gap = glued_at.expect("no re-gluing");
    // It re-glues at the first step with gap ≤ g_s (one step moves 1e-9 m).
    assert!(gap <= g_s && gap > g_s - 2.0e-9, "re-glued at gap {gap}");
    assert!(w.bonds().get(0, 1).unwrap().is_intact());
    assert_eq!(w.bonds().totals().reglued, 1);
    // Zero initial force: pulled again, it breaks once more at σ̄_c·Ā.
    let (f2, _) = pull_to_break(&mut w, &p, 1.0e-3, 40_000);
    let expected = 1.0e6 * area();
    // 0.5 %, as above.
    assert!((f1 - expected).abs() <= 5e-3 * expected);
    assert!(
        (f2 - expected).abs() <= 5e-3 * expected,
        "{f2} vs {expected}"
    );
    assert_eq!(w.bonds().totals().broken_tension, 2);
}

/// The gap rule, remembering whether any pair it formed a bond for was bonded before.
struct Recording(GapRule, std::sync::atomic::AtomicBool);

impl BondFormationRule for Recording {
    fn forms(&self, q: &FormationQuery) -> bool {
        let forms = self.0.forms(q);
        if forms && q.was_bonded {
            self.1.store(true, Ordering::Relaxed);
        }
        forms
    }

    fn max_gap(&self) -> Option<f64> {
        BondFormationRule::max_gap(&self.0)
    }
}

/// A broken bond whose pair comes apart beyond the list's reach is retired at the next
/// build (the set holds no bond, the dissipated energy stays in the account), and when
/// the pair closes again it is restored before formation sees it: the rule is told the
/// pair was bonded, and it counts as re-glued, not as a new bond.
#[test]
fn a_broken_bond_apart_beyond_the_list_is_retired_and_restored_when_its_pair_returns() {
    let g_s = 1.0e-6;
    let (mut w, p) = pair(g_s);
    let rule = Arc::new(Recording(
        GapRule::new(g_s).unwrap(),
        std::sync::atomic::AtomicBool::new(false),
    ));
    let p = p.with_bonds(
        Arc::new(ConstantBondModel::new(mortar()).unwrap()),
        rule.clone(),
    );
    w.bond_touching(&p).unwrap();
    pull_to_break(&mut w, &p, 1.0e-3, 20_000);
    assert_eq!((w.bonds().len(), w.bonds().retired()), (1, 0));
    let released = w.bonds().dissipated();
    assert!(released > 0.0);
    // It broke 10 µm open (σ̄_c/k̄_n); 10 µm further: beyond skin + g_s = 2 µm, with
    // list builds on the way.
    for _ in 0..10_000 {
        step(&p, &mut w).unwrap();
    }
    assert_eq!((w.bonds().len(), w.bonds().retired()), (0, 1));
    assert!(w.bonds().get(0, 1).is_none());
    assert_eq!(w.bonds().dissipated(), released);
    w.bodies_mut()
        .set_velocity(1, Vector3::new(-1.0e-3, 0.0, 0.0))
        .unwrap();
    // 1 nm per step: about 20,000 steps back to g_s.
    for _ in 0..30_000 {
        step(&p, &mut w).unwrap();
        if w.bonds().totals().reglued > 0 {
            break;
        }
    }
    let totals = w.bonds().totals();
    assert_eq!((totals.reglued, totals.formed), (1, 0));
    assert!(
        rule.1.load(Ordering::Relaxed),
        "the rule was not told of the old bond"
    );
    assert_eq!((w.bonds().len(), w.bonds().retired()), (1, 0));
    assert!(w.bonds().get(0, 1).unwrap().is_intact());
}

/// A model counting its calls and returning constant properties.
struct Counting(BondProperties, AtomicU64);

impl BondModel for Counting {
    fn properties(&self, q: &BondQuery) -> dem_core::Result<BondProperties> {
        self.1.fetch_add(1, Ordering::Relaxed);
        assert!(q.bond_length > 0.0 && q.time >= 0.0);
        Ok(self.0)
    }
}

/// A chain of `n + 1` spheres along x, spaced `L = 2R + g0`, sphere 0 fixed; the tip
/// sphere has `tip_density`.
fn chain(n: usize, g0: f64, tip_density: f64, model: Arc<dyn BondModel>) -> (World, Params) {
    let mats = MaterialTable::new(vec![material(2500.0), material(tip_density)]).unwrap();
    let mut w = World::new(mats);
    let l = 2.0 * R + g0;
    for k in 0..=n {
        let b = BodyBuilder::sphere(R)
            .position(Point3::new(k as f64 * l, 0.0, 0.0))
            .fixed(k == 0)
            .material(if k == n { 1 } else { 0 });
        w.add_body(b).unwrap();
    }
    let law = ContactModel::Linear(LinearSpringDashpot::fixed(1.0e4, 1.0e4).unwrap());
    let p = Params::new(DT, law)
        .unwrap()
        .with_skin(2.0 * g0)
        .unwrap()
        .with_gravity(Vector3::new(0.0, 0.0, -9.81))
        .unwrap()
        .with_damping(Damping::new(0.7, 0.0).unwrap())
        .with_bonds(model, Arc::new(GapRule::new(2.0 * g0).unwrap()));
    (w, p)
}

fn strong() -> BondProperties {
    BondProperties {
        normal_stiffness: 1.0e11,
        shear_stiffness: 1.0e11,
        radius: R,
        tensile_strength: 1.0e12,
        cohesion: 1.0e12,
        friction_angle: 0.0,
        moment_factor: 1.0,
        normal_viscosity: 0.0,
    }
}

/// Cantilever of bonded spheres under its weight and a heavy tip sphere.
///
/// Derivation of the equivalent beam. Sphere `k` sits at `x_k = kL`; the clamp is the
/// fixed sphere 0 (it does not rotate). The bond between spheres `m` and `m + 1` turns
/// its two spheres relative to each other by `θ_m = M_m/(k̄_nĪ)` under a bending moment
/// `M_m`, so over the segment length `L` the curvature is `κ = θ_m/L = M_m/(k̄_nĪL)`:
/// each bond is a beam segment of bending stiffness `EI = k̄_n·Ī·L`. Summing the
/// rotations times their lever arms to the tip gives, for a tip load `P` on `n` segments,
/// `δ = P L_b³/(3EI)·(1 − 1/(4n²))` with `L_b = nL` (the midpoint rule for `∫x²dx`);
/// the bond shear compliance adds `nP/(k̄_sĀ)`, a fraction `3k̄_nR̄²/(4k̄_s n²L²) ≈ 0.1 %`
/// here. Loads `P_k = m_k g` at every sphere superpose as Euler–Bernoulli's
/// `δ_tip = Σ P_k x_k²(3L_b − x_k)/(6EI)`.
#[test]
fn a_cantilever_of_bonded_spheres_deflects_as_euler_bernoulli() {
    let n = 15;
    let g0 = 1.0e-7;
    let counting = Arc::new(Counting(strong(), AtomicU64::new(0)));
    let (mut w, p) = chain(n, g0, 25_000.0, counting.clone());
    assert_eq!(w.bond_touching(&p).unwrap(), n);
    let mut steps = 0u64;
    let mut prev = 0.0;
    loop {
        for _ in 0..5000 {
            step(&p, &mut w).unwrap();
        }
        steps += 5000;
        let z = w.bodies().position(n).z;
        if (z - prev).abs() < 1e-7 * z.abs() || steps >= 600_000 {
            break;
        }
        prev = z;
    }
    // The hook was called for every bond at every cycle (and at set-up and priming).
    let calls = counting.1.load(Ordering::Relaxed);
    assert_eq!(calls, n as u64 * (steps + 2), "hook calls");
    assert_eq!(w.bonds().counters().intact, n as u64);
    let l = 2.0 * R + g0;
    let lb = n as f64 * l;
    let ei = strong().normal_stiffness * PI * R.powi(4) / 4.0 * l;
    let vol = 4.0 / 3.0 * PI * R.powi(3);
    let mut expected = 0.0;
    for k in 1..=n {
        let rho = if k == n { 25_000.0 } else { 2500.0 };
        let pk = rho * vol * 9.81;
        let x = k as f64 * l;
        expected += pk * x * x * (3.0 * lb - x) / (6.0 * ei);
    }
    let delta = -w.bodies().position(n).z;
    // 5 %: the required tolerance; the discrete and shear corrections derived above are
    // ~0.3 % together, the rest is the convergence to static (1e-7 per 5000 steps).
    assert!(
        (delta - expected).abs() <= 0.05 * expected,
        "tip deflection {delta} m, Euler–Bernoulli {expected} m after {steps} steps"
    );
}

/// Weak, small bonds so that some break during a run and some form.
pub fn weak_bond() -> BondProperties {
    BondProperties {
        normal_stiffness: 2.0e9,
        shear_stiffness: 1.0e9,
        radius: 0.5e-3,
        tensile_strength: 2.0e4,
        cohesion: 3.0e4,
        friction_angle: 0.3,
        moment_factor: 1.0,
        normal_viscosity: 10.0,
    }
}

/// A jittered box whose touching pairs are bonded with weak, damped bonds.
pub fn bonded_box(n: usize, seed: u64) -> (World, Params) {
    let (mut w, p) = jittered_box(n, seed, false);
    let p = p.with_bonds(
        Arc::new(ConstantBondModel::new(weak_bond()).unwrap()),
        Arc::new(GapRule::new(1.0e-4).unwrap()),
    );
    w.bond_touching(&p).unwrap();
    (w, p)
}

/// [`bits`] plus every bond key, state and intactness.
pub fn bond_bits(w: &World) -> Vec<u64> {
    let mut out = bits(w);
    for (ids, b) in w.bonds().iter() {
        out.extend(ids);
        let s = b.state();
        out.push(s.normal_force().tension().to_bits());
        out.extend(s.shear_force().iter().map(|x| x.to_bits()));
        out.extend(s.bending_moment().iter().map(|x| x.to_bits()));
        out.push(s.twist_moment().to_bits());
        out.push(b.is_intact() as u64);
    }
    out
}

#[test]
fn bonded_runs_are_bitwise_identical_on_one_and_two_threads() {
    let run = |threads| {
        on_threads(threads, || {
            let (mut w, p) = bonded_box(96, 5);
            let mut tot = dem_core::bond::BondCounters::default();
            for _ in 0..1500 {
                step(&p, &mut w).unwrap();
                tot = w.bonds().totals();
            }
            // The scene must bond, break and form for the test to mean anything.
            assert!(w.bonds().len() > 10, "{} bonds", w.bonds().len());
            assert!(tot.broken_tension + tot.broken_shear > 0, "{tot:?}");
            assert!(tot.formed + tot.reglued > 0, "{tot:?}");
            (bond_bits(&w), tot)
        })
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn a_bonded_run_restarts_bitwise_from_a_checkpoint() {
    let (mut w, p) = bonded_box(64, 9);
    for _ in 0..300 {
        step(&p, &mut w).unwrap();
    }
    let bytes = checkpoint::to_bytes(&w).unwrap();
    for _ in 0..300 {
        step(&p, &mut w).unwrap();
    }
    let mut r = checkpoint::from_bytes(&bytes, "memory").unwrap();
    assert!(!r.bonds().is_empty());
    for _ in 0..300 {
        step(&p, &mut r).unwrap();
    }
    assert_eq!(bond_bits(&w), bond_bits(&r));
    assert_eq!(w.bonds().totals(), r.bonds().totals());
    assert_eq!(w.energy(&p), r.energy(&p));
}

#[test]
fn the_critical_step_includes_bond_stiffness() {
    // A free pair joined by a bond only (apart by 0.5 µm, no contact): the critical step
    // must be at most that of the bond's normal spring on the reduced mass,
    // 2/√(2k̄_nĀ/m), and finite.
    let mut w = World::new(MaterialTable::new(vec![material(2500.0)]).unwrap());
    w.add_body(BodyBuilder::sphere(R).position(Point3::origin()))
        .unwrap();
    w.add_body(BodyBuilder::sphere(R).position(Point3::new(2.0 * R + 5e-7, 0.0, 0.0)))
        .unwrap();
    let p = Params::new(
        1e-9,
        ContactModel::Linear(LinearSpringDashpot::fixed(1.0, 1.0).unwrap()),
    )
    .unwrap()
    .with_skin(2e-6)
    .unwrap()
    .with_bonds(
        Arc::new(ConstantBondModel::new(mortar()).unwrap()),
        Arc::new(GapRule::new(1e-6).unwrap()),
    );
    w.bond_touching(&p).unwrap();
    step(&p, &mut w).unwrap();
    let (dt, what) = w.critical_timestep(&p).unwrap();
    let m = 2500.0 * 4.0 / 3.0 * PI * R.powi(3);
    let normal_only = 2.0 / (2.0 * 1e11 * area() / m).sqrt();
    assert!(
        dt <= normal_only && dt > 0.05 * normal_only,
        "{dt} vs {normal_only}: {what}"
    );
    // A step above it is refused, naming the bonds.
    let big = p.clone().with_dt(2.0 * normal_only).unwrap();
    let mut w2 = w.clone();
    w2.bodies_mut();
    let e = step(&big, &mut w2).unwrap_err().to_string();
    assert!(e.contains("bonds"), "{e}");
}

#[test]
fn bonds_without_a_model_are_refused_naming_the_bond() {
    let (mut w, p) = pair(1.0e-6);
    w.bond_touching(&p).unwrap();
    let bare = Params::new(DT, *p.model()).unwrap();
    let e = step(&bare, &mut w).unwrap_err().to_string();
    assert!(
        e.contains("bond model") && e.contains("bodies 0 and 1"),
        "{e}"
    );
    let e = w.bond_touching(&bare).unwrap_err().to_string();
    assert!(e.contains("params.bonds"), "{e}");
}

#[test]
fn an_undamped_bonded_pair_conserves_kinetic_plus_bond_strain_energy() {
    // Two free spheres 0.1 µm apart (no contact), joined by a strong bond, set vibrating
    // in stretch, shear, bending and twist. Velocity Verlet keeps the total within its
    // O((ωΔt)²) fluctuation: with Δt a twentieth of the (conservative) critical step,
    // (ωΔt)² ≤ 1e-2, and the bound is 1e-3 (measured: 1.7e-4).
    let mut w = World::new(MaterialTable::new(vec![material(2500.0)]).unwrap());
    w.add_body(BodyBuilder::sphere(R).position(Point3::origin()))
        .unwrap();
    w.add_body(
        BodyBuilder::sphere(R)
            .position(Point3::new(2.0 * R + 1e-7, 0.0, 0.0))
            .velocity(Vector3::new(1e-3, 5e-4, 0.0))
            .angular_velocity(Vector3::new(1.0, 0.5, 0.2)),
    )
    .unwrap();
    let law = ContactModel::Linear(LinearSpringDashpot::fixed(1.0e4, 1.0e4).unwrap());
    let p0 = Params::new(1e-9, law)
        .unwrap()
        .with_skin(4e-7)
        .unwrap()
        .with_bonds(
            Arc::new(ConstantBondModel::new(strong()).unwrap()),
            Arc::new(GapRule::new(2e-7).unwrap()),
        );
    assert_eq!(w.bond_touching(&p0).unwrap(), 1);
    step(&p0, &mut w).unwrap();
    let (crit, _) = w.critical_timestep(&p0).unwrap();
    let p = p0.with_dt(crit / 20.0).unwrap();
    let total = |w: &World| {
        let e = w.energy(&p);
        e.kinetic_translational + e.kinetic_rotational + e.bond_elastic
    };
    let e0 = total(&w);
    let mut worst: f64 = 0.0;
    let mut peak_strain: f64 = 0.0;
    for _ in 0..20_000 {
        step(&p, &mut w).unwrap();
        worst = worst.max((total(&w) - e0).abs());
        peak_strain = peak_strain.max(w.energy(&p).bond_elastic);
    }
    assert!(w.bonds().get(0, 1).unwrap().is_intact());
    // The bond must really exchange energy with the motion for the test to mean much.
    assert!(peak_strain > 0.3 * e0, "peak strain {peak_strain} of {e0}");
    assert!(worst <= 1e-3 * e0, "energy drift {worst} of {e0}");
    assert_eq!(w.energy(&p).dissipated_bonds, 0.0);
}

/// A 4×4×4 simple cubic lattice of touching spheres, added in reverse raster order (so
/// that a spatial sort reorders them), all neighbours bonded with [`mortar`] bonds,
/// small seeded velocities.
fn bonded_lattice(sort: bool) -> (World, Params) {
    let mut w = World::new(MaterialTable::new(vec![material(2500.0)]).unwrap());
    let m = 4;
    let mut seed: u64 = 7;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    for k in (0..m * m * m).rev() {
        let (x, y, z) = (k % m, (k / m) % m, k / (m * m));
        let v = Vector3::new(rnd(), rnd(), rnd()) * 1.0e-2;
        let c = Point3::new(x as f64, y as f64, z as f64) * (2.0 * R);
        w.add_body(BodyBuilder::sphere(R).position(c).velocity(v).id(k as u64))
            .unwrap();
    }
    let law = ContactModel::Linear(LinearSpringDashpot::fixed(1.0e4, 1.0e4).unwrap());
    let mut p = Params::new(2.0e-7, law)
        .unwrap()
        .with_skin(1.0e-5)
        .unwrap()
        .with_bonds(
            Arc::new(ConstantBondModel::new(mortar()).unwrap()),
            Arc::new(GapRule::new(1.0e-6).unwrap()),
        );
    if sort {
        p = p.with_spatial_sort(1);
    }
    assert_eq!(w.bond_touching(&p).unwrap(), 3 * m * m * (m - 1));
    (w, p)
}

#[test]
fn bonds_follow_their_bodies_through_spatial_sorting() {
    // Reordering the bodies changes only storage (and summation order, hence round-off):
    // every bond keeps its pair, its state and, after 2000 steps, its force to 1e-6
    // relative.
    let (mut a, p) = bonded_lattice(false);
    let (mut b, sorted) = bonded_lattice(true);
    for _ in 0..2000 {
        step(&p, &mut a).unwrap();
        step(&sorted, &mut b).unwrap();
    }
    let moved = (0..b.bodies().len()).any(|i| b.bodies().id(i) != a.bodies().id(i));
    assert!(moved, "the sort left the storage order alone");
    assert_eq!(a.bonds().len(), b.bonds().len());
    let mut compared = 0;
    for ((ka, ba), (kb, bb)) in a.bonds().iter().zip(b.bonds().iter()) {
        assert_eq!(ka, kb);
        assert_eq!(ba.is_intact(), bb.is_intact(), "bond {ka:?}");
        let (fa, fb) = (
            ba.state().normal_force().tension(),
            bb.state().normal_force().tension(),
        );
        let (sa, sb) = (ba.state().shear_force(), bb.state().shear_force());
        let scale = fa.abs().max(sa.norm()).max(1e-9);
        assert!((fa - fb).abs() <= 1e-6 * scale, "bond {ka:?}: {fa} vs {fb}");
        assert!(
            (sa - sb).norm() <= 1e-6 * scale,
            "bond {ka:?}: {sa} vs {sb}"
        );
        compared += usize::from(ba.is_intact() && fa.abs() > 1e-6);
    }
    assert!(compared > 20, "{compared} loaded intact bonds compared");
}

/// A bond model that records the queries of the last cycle.
struct Recorder(std::sync::Mutex<Vec<BondQuery>>);

impl BondModel for Recorder {
    fn properties(&self, q: &BondQuery) -> dem_core::Result<BondProperties> {
        self.0.lock().unwrap().push(*q);
        Ok(mortar())
    }
}

#[test]
fn clumps_are_asked_about_at_the_stone_level() {
    use dem_core::clump::{ClumpBuilder, ClumpTemplate};
    // Two 2-pebble clumps side by side along x, each pebble of one touching its
    // neighbour in the other (two pebble contacts), and a free sphere touching the
    // second clump's upper pebble from above.
    let r = 1.0e-3;
    let t = ClumpTemplate::from_spheres(
        &[Point3::new(0.0, 0.0, -r), Point3::new(0.0, 0.0, r)],
        &[r, r],
    )
    .unwrap();
    let mut w = World::new(MaterialTable::new(vec![material(2500.0)]).unwrap());
    let shape = w.add_clump_template(&t).unwrap();
    let c0 = Point3::new(0.0, 0.0, 0.0);
    // Overlap 1e-7 m at each pebble pair so the contacts touch.
    let c1 = Point3::new(2.0 * r - 1.0e-7, 0.0, 0.0);
    w.add_clump(ClumpBuilder::new(shape).position(c0)).unwrap();
    w.add_clump(ClumpBuilder::new(shape).position(c1)).unwrap();
    let top = Point3::new(c1.x, 0.0, 3.0 * r - 1.0e-7);
    w.add_body(BodyBuilder::sphere(r).position(top)).unwrap();
    w.set_mass_scale(1.0e12).unwrap();
    let rec = Arc::new(Recorder(std::sync::Mutex::new(Vec::new())));
    let model = ContactModel::Linear(LinearSpringDashpot::fixed(1.0e4, 1.0e4).unwrap());
    let p = Params::new(DT, model)
        .unwrap()
        .with_skin(1.0e-6)
        .unwrap()
        .with_bonds(rec.clone(), Arc::new(GapRule::new(1.0e-6).unwrap()));
    // The first cycle forms the three bonds (the gap rule); the second asks about them.
    step(&p, &mut w).unwrap();
    assert_eq!(w.bonds().len(), 3);
    rec.0.lock().unwrap().clear();
    step(&p, &mut w).unwrap();
    let qs = rec.0.lock().unwrap().clone();
    assert_eq!(qs.len(), 3, "{qs:?}");
    // The union of two spheres overlapping by r: the clump's volume as dem-core
    // integrates it, equivalent radius (3V/4π)^(1/3).
    let v = w.clumps().volume(0);
    let r_eq = (3.0 * v / (4.0 * PI)).cbrt();
    for q in &qs {
        let clump_pair = q.equivalent_radius == [r_eq, r_eq];
        if clump_pair {
            // Two pebble bonds share the pair of stones; centroid distance of the clumps;
            // each clump touches one other stone, the second clump two (the sphere too).
            assert_eq!(q.shared, 2);
            assert!((q.bond_length - (c1.x - c0.x)).abs() < 1e-12, "{q:?}");
            let mut c = q.coordination;
            c.sort();
            assert_eq!(c, [1, 2]);
        } else {
            // Clump–sphere: the sphere's own radius, one site, centroid distance from
            // the clump's centre to the sphere's.
            let mut radii = q.equivalent_radius;
            radii.sort_by(f64::total_cmp);
            assert_eq!(radii, [r, r_eq]);
            assert_eq!(q.shared, 1);
            let d = (top - c1).norm();
            assert!((q.bond_length - d).abs() < 1e-12, "{q:?}");
            let mut c = q.coordination;
            c.sort();
            assert_eq!(c, [1, 2]);
        }
    }
    assert_eq!(qs.iter().filter(|q| q.shared == 2).count(), 2);
}
