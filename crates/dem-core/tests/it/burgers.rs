//! The Burgers contact law in the engine: energy closure, thread identity, checkpoint
//! restart, the constants hook and the critical step.

use crate::scenes::{add_box, bits, on_threads};
use dem_core::contact::burgers::{
    Burgers, BurgersContact, BurgersModel, BurgersQuery, ConstantBurgersModel,
};
use dem_core::io::checkpoint;
use dem_core::na::{Point3, Vector3};
use dem_core::{
    BodyBuilder, BurgersLaw, ContactModel, Material, MaterialTable, Params, World, step,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// Mastic-like constants for millimetre spheres: Maxwell 10 ms, Kelvin 1 ms.
fn contact() -> BurgersContact {
    BurgersContact {
        normal: Burgers::new(1.0e4, 1.0e2, 5.0e3, 5.0).unwrap(),
        shear: Burgers::new(4.0e3, 4.0e1, 2.0e3, 2.0).unwrap(),
    }
}

/// Constants that stiffen with depth (a stand-in for a temperature field), counting
/// its calls.
struct Graded(AtomicU64);

impl BurgersModel for Graded {
    fn contact(&self, q: &BurgersQuery) -> dem_core::Result<BurgersContact> {
        self.0.fetch_add(1, Ordering::Relaxed);
        let f = 1.0 + 10.0 * (0.03 - q.contact_point.z).clamp(0.0, 0.03);
        let c = contact();
        let scale = |b: Burgers| {
            Burgers::new(
                b.maxwell_stiffness() * f,
                b.maxwell_viscosity() * f,
                b.kelvin_stiffness() * f,
                b.kelvin_viscosity() * f,
            )
        };
        Ok(BurgersContact {
            normal: scale(c.normal)?,
            shear: scale(c.shear)?,
        })
    }
}

/// `n` spheres (1 to 3 mm) from a jittered lattice with random velocities in a 30 mm
/// box, friction 0.5, Burgers contacts (tension allowed when `tension`), gravity.
fn burgers_box(n: usize, seed: u64, dt: f64, tension: bool) -> (World, Params) {
    burgers_box_mu(n, seed, dt, tension, 0.5)
}

fn burgers_box_mu(n: usize, seed: u64, dt: f64, tension: bool, mu: f64) -> (World, Params) {
    let mat = Material::new(1.0e7, 0.3, 2500.0)
        .unwrap()
        .with_friction(mu)
        .unwrap();
    let mut world = World::new(MaterialTable::new(vec![mat]).unwrap());
    add_box(&mut world, 0.030);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (pitch, per) = (0.0062, 4usize);
    for k in 0..n {
        let (ix, iy, iz) = (k % per, (k / per) % per, k / (per * per));
        let c = Point3::new(
            0.004 + ix as f64 * pitch + rng.random_range(-0.0004..0.0004),
            0.004 + iy as f64 * pitch + rng.random_range(-0.0004..0.0004),
            0.004 + iz as f64 * pitch + rng.random_range(-0.0004..0.0004),
        );
        let r = rng.random_range(0.0010..0.0030);
        let v = Vector3::new(
            rng.random_range(-2.0..2.0),
            rng.random_range(-2.0..2.0),
            rng.random_range(-2.0..2.0),
        );
        world
            .add_body(BodyBuilder::sphere(r).position(c).velocity(v))
            .unwrap();
    }
    let law = BurgersLaw::new(contact()).with_tension(tension);
    let params = Params::new(dt, ContactModel::Burgers(law))
        .unwrap()
        .with_gravity(Vector3::new(0.0, 0.0, -9.81))
        .unwrap()
        .with_skin(0.0003)
        .unwrap();
    (world, params)
}

/// Energy closure error `|E(t) − E(0)|` over the initial kinetic energy (largest over
/// the run) of the box run for `time` seconds at step `dt`; also the number of
/// contact-steps (touching contacts summed over the steps).
fn closure(dt: f64, time: f64, tension: bool, mu: f64) -> (f64, usize) {
    let (mut w, p) = burgers_box_mu(48, 5, dt, tension, mu);
    let e0 = w.energy(&p).total();
    let scale = {
        let e = w.energy(&p);
        e.kinetic_translational + e.kinetic_rotational
    };
    let (mut worst, mut touching) = (0.0f64, 0usize);
    for _ in 0..(time / dt).round() as usize {
        step(&p, &mut w).unwrap();
        touching += w.contacts().touching() + w.wall_contacts().touching();
        worst = worst.max((w.energy(&p).total() - e0).abs() / scale);
    }
    (worst, touching)
}

#[test]
fn energy_account_stays_closed_and_converges_with_the_step() {
    for tension in [false, true] {
        // Frictionless: the work is booked with the trapezoid velocity Verlet applies;
        // the remainder is the Verlet kinetic-energy term of the contacts in progress,
        // second order in dt (it telescopes to zero once a contact is over). Measured
        // 4.1e-5 of the initial kinetic energy at dt = 4 µs, 1.0e-5 at 2 µs.
        let (exact, touching) = closure(4.0e-6, 0.02, tension, 0.0);
        let (exact2, _) = closure(2.0e-6, 0.02, tension, 0.0);
        assert!(touching > 1000, "only {touching} contact-steps");
        assert!(
            exact < 1e-4,
            "frictionless closure error {exact} (tension {tension})"
        );
        assert!(
            exact2 * 3.5 < exact,
            "frictionless closure {exact} -> {exact2} when dt halves (tension {tension})"
        );
        // With friction the tangential work uses the lever arm of the current step at
        // both ends of the trapezoid (as for every law of the engine): an O(dt) error,
        // measured 4.3e-4 at dt = 4 µs; halving dt must about halve it.
        let (coarse, _) = closure(4.0e-6, 0.02, tension, 0.5);
        let (fine, _) = closure(2.0e-6, 0.02, tension, 0.5);
        assert!(
            coarse < 1e-3,
            "closure error {coarse} of the initial kinetic energy (tension {tension})"
        );
        assert!(
            fine * 1.6 < coarse,
            "closure error {coarse} -> {fine} when dt halves (tension {tension})"
        );
    }
}

fn hooked(threads: usize) -> (Vec<u64>, u64) {
    on_threads(threads, || {
        let (mut w, p) = burgers_box(64, 7, 2.0e-6, false);
        let graded = Arc::new(Graded(AtomicU64::new(0)));
        let p = p.with_burgers_model(graded.clone());
        let mut touching = 0;
        for _ in 0..4000 {
            step(&p, &mut w).unwrap();
            touching += w.contacts().touching() + w.wall_contacts().touching();
        }
        assert!(touching > 1000, "only {touching} contact-steps");
        (bits(&w), graded.0.load(Ordering::Relaxed))
    })
}

#[test]
fn one_and_two_threads_give_identical_bits_with_a_hook() {
    let (a, calls) = hooked(1);
    let (b, _) = hooked(2);
    assert!(calls > 1000, "the hook was called {calls} times");
    assert_eq!(a, b);
}

#[test]
fn restart_from_checkpoint_continues_bitwise() {
    let (mut w, p) = burgers_box(64, 11, 2.0e-6, true);
    let p = p.with_burgers_model(Arc::new(ConstantBurgersModel { contact: contact() }));
    let mut touching = 0;
    for _ in 0..2000 {
        step(&p, &mut w).unwrap();
        touching += w.contacts().touching() + w.wall_contacts().touching();
    }
    let bytes = checkpoint::to_bytes(&w).unwrap();
    for _ in 0..2000 {
        step(&p, &mut w).unwrap();
        touching += w.contacts().touching() + w.wall_contacts().touching();
    }
    let mut r = checkpoint::from_bytes(&bytes, "burgers").unwrap();
    assert_eq!(r.steps(), 2000);
    for _ in 0..2000 {
        step(&p, &mut r).unwrap();
    }
    assert!(touching > 1000, "only {touching} contact-steps");
    assert_eq!(bits(&w), bits(&r));
    assert_eq!(w.energy(&p), r.energy(&p));
    for k in 0..w.contacts().len() {
        assert_eq!(
            w.contacts().burgers_history(k),
            r.contacts().burgers_history(k)
        );
    }
}

#[test]
fn the_constant_hook_matches_the_variant_constants_bitwise() {
    let (mut a, p) = burgers_box(32, 3, 2.0e-6, false);
    let (mut b, _) = burgers_box(32, 3, 2.0e-6, false);
    let q = p
        .clone()
        .with_burgers_model(Arc::new(ConstantBurgersModel { contact: contact() }));
    for _ in 0..3000 {
        step(&p, &mut a).unwrap();
        step(&q, &mut b).unwrap();
    }
    assert_eq!(bits(&a), bits(&b));
}

#[test]
fn critical_step_uses_the_instantaneous_stiffness() {
    // One sphere resting on the floor, against a wall contact only: 2√(m/k) with
    // k = 1/C of the normal element, C = 1/K_m + Δt/(2C_m) + Δt/(2C_k(1 + K_kΔt/(2C_k))).
    let mat = Material::new(1.0e7, 0.3, 2500.0).unwrap();
    let mut w = World::new(MaterialTable::new(vec![mat]).unwrap());
    add_box(&mut w, 0.030);
    let r = 0.002;
    w.add_body(BodyBuilder::sphere(r).position(Point3::new(0.015, 0.015, r * 0.999)))
        .unwrap();
    let dt = 1.0e-4;
    let p = Params::new(dt, ContactModel::Burgers(BurgersLaw::new(contact())))
        .unwrap()
        .with_skin(1.0e-4)
        .unwrap();
    step(&p, &mut w).unwrap();
    let (got, what) = w.critical_timestep(&p).unwrap();
    let (km, cm, kk, ck) = (1.0e4, 1.0e2, 5.0e3, 5.0);
    let c = 1.0 / km + dt / (2.0 * cm) + dt / (2.0 * ck * (1.0 + kk * dt / (2.0 * ck)));
    let m = w.bodies().mass(0);
    let expected = 2.0 * (m * c).sqrt();
    // Round-off of a few operations.
    assert!(
        (got - expected).abs() <= 1e-12 * expected,
        "{got} vs {expected} ({what})"
    );
    assert!(what.contains("Burgers"), "{what}");
    // A step 4× above it is refused at the next list build (touching the bodies
    // forces one).
    let big = p.with_dt(4.0 * expected).unwrap();
    w.bodies_mut();
    match step(&big, &mut w) {
        Err(dem_core::DemError::TimeStepAboveCritical { .. }) => {}
        other => panic!("a step 4x the critical one gave {other:?}"),
    }
}

#[test]
fn a_hook_error_stops_the_step() {
    struct Failing;
    impl BurgersModel for Failing {
        fn contact(&self, _q: &BurgersQuery) -> dem_core::Result<BurgersContact> {
            Burgers::new(-1.0, 1.0, 1.0, 1.0).map(|b| BurgersContact {
                normal: b,
                shear: b,
            })
        }
    }
    let (mut w, p) = burgers_box(32, 3, 2.0e-6, false);
    let p = p.with_burgers_model(Arc::new(Failing));
    let mut failed = false;
    for _ in 0..3000 {
        if let Err(e) = step(&p, &mut w) {
            assert!(e.to_string().contains("maxwell_stiffness"), "{e}");
            failed = true;
            break;
        }
    }
    assert!(failed, "the failing hook was never reported");
}

#[test]
fn spatial_sort_carries_the_burgers_histories() {
    let run = |sort: u32| {
        let (mut w, p) = burgers_box(64, 9, 2.0e-6, false);
        let p = p.with_spatial_sort(sort);
        let mut touching = 0;
        for _ in 0..STEPS {
            step(&p, &mut w).unwrap();
            touching += w.contacts().touching();
        }
        (w, touching)
    };
    const STEPS: usize = 3000;
    let ((s, touching), (u, _)) = (run(1), run(0));
    assert!(touching > 1000, "only {touching} body contact-steps");
    assert!(s.list_builds() > 3, "the test must cross several rebuilds");
    assert!((0..s.bodies().len()).any(|i| s.bodies().id(i) != i as u64));
    // Reordering changes only the order of floating-point sums: measured 1.6e-17 m
    // apart after 3000 steps. A shear Kelvin state carried without its sign flip for a
    // reordered pair moves the bodies by 2e-5 m (checked by breaking it).
    let pos = |w: &World| {
        let b = w.bodies();
        let mut v: Vec<(u64, Point3<f64>)> =
            (0..b.len()).map(|i| (b.id(i), b.position(i))).collect();
        v.sort_by_key(|e| e.0);
        v
    };
    let worst = pos(&s)
        .into_iter()
        .zip(pos(&u))
        .map(|((_, a), (_, b))| (a - b).norm())
        .fold(0.0f64, f64::max);
    assert!(
        worst < 1e-12,
        "sorted and unsorted runs differ by {worst} m"
    );
}
