//! Numerical guards: a NaN or infinity arising in a step stops the run with an error
//! naming the body, contact or bond and the step, and a checkpoint written before stays
//! loadable and equal to the state it was written from.

use dem_core::bond::{BondModel, BondProperties, BondQuery, GapRule};
use dem_core::contact::burgers::{Burgers, BurgersContact, BurgersModel, BurgersQuery};
use dem_core::io::checkpoint;
use dem_core::na::{Point3, Vector3};
use dem_core::{
    BodyBuilder, BurgersLaw, ContactModel, DemError, LinearSpringDashpot, Material, MaterialTable,
    Params, PlaneWall, WallKind, World, step,
};
use std::path::PathBuf;
use std::sync::Arc;

/// Mastic-like Burgers constants for millimetre spheres (those of `burgers.rs`).
fn contact(maxwell_viscosity: f64) -> BurgersContact {
    BurgersContact {
        normal: Burgers::new(1.0e4, maxwell_viscosity, 5.0e3, 5.0).unwrap(),
        shear: Burgers::new(4.0e3, 4.0e1, 2.0e3, 2.0).unwrap(),
    }
}

/// Constants that are sound before `from` (s) and, from then on, have a Maxwell
/// viscosity of 1e-320 N·s/m: positive and finite (a subnormal; so the hook is not
/// refused), but the dashpot increment `Δt·f/(2η)` of a millinewton force over a 10 µs
/// step, ~5e311 m, overflows, as an Arrhenius viscosity underflowing at a temperature
/// far past its fit would.
struct Underflowing {
    from: f64,
}

impl BurgersModel for Underflowing {
    fn contact(&self, q: &BurgersQuery) -> dem_core::Result<BurgersContact> {
        Ok(contact(if q.time < self.from { 1.0e2 } else { 1.0e-320 }))
    }
}

fn material() -> Material {
    Material::new(1.0e7, 0.3, 2500.0)
        .unwrap()
        .with_friction(0.5)
        .unwrap()
}

/// Sphere 7 resting on a floor and sphere 8 on it, pressed by gravity: two contacts
/// that stay closed.
fn stack(model: ContactModel, dt: f64) -> (World, Params) {
    let mut w = World::new(MaterialTable::new(vec![material()]).unwrap());
    let floor = PlaneWall::new(Point3::origin(), Vector3::z(), 0).unwrap();
    w.add_wall(WallKind::Plane(floor)).unwrap();
    let r = 0.002;
    w.add_body(
        BodyBuilder::sphere(r)
            .id(7)
            .position(Point3::new(0.0, 0.0, 0.99 * r)),
    )
    .unwrap();
    w.add_body(
        BodyBuilder::sphere(r)
            .id(8)
            .position(Point3::new(0.0, 0.0, 2.97 * r)),
    )
    .unwrap();
    let p = Params::new(dt, model)
        .unwrap()
        .with_gravity(Vector3::new(0.0, 0.0, -9.81))
        .unwrap();
    (w, p)
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dem-core-guard-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs until the first error; a checkpoint is saved every 10 steps. Returns the error,
/// the step of the last checkpoint and its bytes at the time it was written.
fn run_to_failure(p: &Params, w: &mut World, path: &std::path::Path) -> (DemError, u64, Vec<u8>) {
    let mut saved = (0, Vec::new());
    for _ in 0..10_000 {
        if w.steps().is_multiple_of(10) {
            checkpoint::save(path, w).unwrap();
            saved = (w.steps(), checkpoint::to_bytes(w).unwrap());
        }
        if let Err(e) = step(p, w) {
            return (e, saved.0, saved.1);
        }
    }
    panic!("the run never failed");
}

/// The checkpoint at `path` loads, is at step `at` and re-encodes to `bytes`.
fn intact(path: &std::path::Path, at: u64, bytes: &[u8]) {
    let back = checkpoint::load(path).expect("the last checkpoint loads");
    assert_eq!(back.steps(), at);
    assert_eq!(checkpoint::to_bytes(&back).unwrap(), bytes);
    for v in back.bodies().positions() {
        assert!(v.iter().all(|c| c.is_finite()));
    }
}

/// Sphere 7 squeezed between a floor and a ceiling 1.98 radii apart: two wall
/// contacts that never open. Off centre by 1e-4 radii when `offset`.
fn squeezed(model: ContactModel, dt: f64, offset: bool) -> (World, Params) {
    let r = 0.002;
    let mut w = World::new(MaterialTable::new(vec![material()]).unwrap());
    let floor = PlaneWall::new(Point3::origin(), Vector3::z(), 0).unwrap();
    let ceiling = PlaneWall::new(Point3::new(0.0, 0.0, 1.98 * r), -Vector3::z(), 0).unwrap();
    w.add_wall(WallKind::Plane(floor)).unwrap();
    w.add_wall(WallKind::Plane(ceiling)).unwrap();
    let z = if offset { 0.9901 * r } else { 0.99 * r };
    w.add_body(
        BodyBuilder::sphere(r)
            .id(7)
            .position(Point3::new(0.0, 0.0, z)),
    )
    .unwrap();
    (w, Params::new(dt, model).unwrap())
}

#[test]
fn an_overflowing_burgers_history_names_the_contact_and_step() {
    let dt = 1.0e-5;
    let law = BurgersLaw::new(contact(1.0e2));
    let (mut w, p) = squeezed(ContactModel::Burgers(law), dt, false);
    // the constants turn at t = 45.5 dt: step 46 is the first evaluated with them
    let p = p.with_burgers_model(Arc::new(Underflowing { from: 45.5 * dt }));
    let dir = scratch("burgers");
    let path = dir.join("world.bin");
    let (e, at, bytes) = run_to_failure(&p, &mut w, &path);
    match &e {
        DemError::ContactNonFinite {
            quantity,
            body,
            with,
            step,
        } => {
            assert_eq!(*step, 46, "{e}");
            // both wall contacts see the constants; the floor's comes first in list order
            assert_eq!((*body, with.as_str()), (7, "wall 0"), "{e}");
            assert!(["force", "history"].contains(quantity), "{e}");
        }
        other => panic!("expected ContactNonFinite, got {other:?}"),
    }
    assert_eq!(at, 40);
    intact(&path, at, &bytes);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Bond properties that are sound before `from` (s) and NaN in stiffness from then on,
/// as a mortar law fed a NaN temperature would give.
struct Poisoned {
    from: f64,
}

fn mortar() -> BondProperties {
    BondProperties {
        normal_stiffness: 2.0e12,
        shear_stiffness: 1.0e12,
        radius: 0.5e-3,
        tensile_strength: 2.0e6,
        cohesion: 3.0e6,
        friction_angle: 0.3,
        moment_factor: 1.0,
        normal_viscosity: 0.0,
    }
}

impl BondModel for Poisoned {
    fn properties(&self, q: &BondQuery) -> dem_core::Result<BondProperties> {
        let mut p = mortar();
        if q.time >= self.from {
            p.normal_stiffness = f64::NAN;
        }
        Ok(p)
    }
}

#[test]
fn a_nan_bond_property_names_the_bond_and_step() {
    let dt = 1.0e-6;
    let linear = ContactModel::Linear(LinearSpringDashpot::hooke(1.0).unwrap());
    let (mut w, p) = stack(linear, dt);
    let p = p.with_bonds(
        Arc::new(Poisoned { from: 25.5 * dt }),
        Arc::new(GapRule::new(1.0e-4).unwrap()),
    );
    assert_eq!(w.bond_touching(&p).unwrap(), 1);
    let dir = scratch("bond");
    let path = dir.join("world.bin");
    let (e, at, bytes) = run_to_failure(&p, &mut w, &path);
    match &e {
        DemError::Bond {
            body_i,
            body_j,
            step,
            ..
        } => assert_eq!((*body_i, *body_j, *step), (7, 8, 26), "{e}"),
        other => panic!("expected a Bond error, got {other:?}"),
    }
    assert_eq!(at, 20);
    intact(&path, at, &bytes);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_runaway_body_names_the_body_and_step_and_the_checkpoint_survives() {
    // sphere 7 squeezed between a floor and a ceiling (always in contact), a step 3x
    // the critical one under the warn policy: the oscillation grows by a constant
    // factor each step until the force overflows, and the run must stop at that step
    // with sphere 7 named, not carry on with NaN.
    let linear = ContactModel::Linear(LinearSpringDashpot::hooke(1.0).unwrap());
    let (w, probe) = squeezed(linear, 1.0, true);
    let dt = 3.0 * w.estimate_critical_timestep(&probe);
    let (mut w, p) = squeezed(linear, dt, true);
    let p = p
        .with_policy(dem_core::TimeStepPolicy::Warn)
        .with_skin(0.001)
        .unwrap();
    let dir = scratch("runaway");
    let path = dir.join("world.bin");
    let (e, at, bytes) = run_to_failure(&p, &mut w, &path);
    match &e {
        DemError::NonFinite { body, step, .. } => {
            assert_eq!(*body, 7, "{e}");
            // the last good checkpoint is at most 10 steps before the failing one
            assert!(*step > at && *step <= at + 11, "{e} (checkpoint at {at})");
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    intact(&path, at, &bytes);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A force-driven lid of 1 g above the stack, pulled upwards (away from the spheres,
/// so no contact ever sees it) from step 25 by the largest finite force (`f64::MAX` N,
/// as a controller fed a diverging error would set). Each half kick adds
/// `F Δt/(2M)` ≈ 9e304 m/s to its speed; the step whose kick first overflows, found by
/// repeating the kicks' arithmetic here, stops with the wall and step named, and the
/// last checkpoint stays intact.
#[test]
fn a_driven_wall_whose_motion_overflows_names_the_wall_and_step() {
    use dem_core::wall::{DrivenMotion, WallMotion};
    let (dt, mass) = (1.0e-6, 1.0e-3);
    let linear = ContactModel::Linear(LinearSpringDashpot::hooke(1.0).unwrap());
    let (mut w, p) = stack(linear, dt);
    let lid = PlaneWall::new(Point3::new(0.0, 0.0, 0.02), -Vector3::z(), 0).unwrap();
    let motion = WallMotion::Driven(DrivenMotion::vertical(mass).unwrap());
    let k = w.add_wall_with(WallKind::Plane(lid), motion).unwrap();
    for _ in 0..25 {
        step(&p, &mut w).unwrap();
    }
    w.set_wall_force(k, Vector3::new(0.0, 0.0, f64::MAX))
        .unwrap();
    // The kicks' arithmetic (`crate::wall::motion`): v += F_total·(Δt/2M), twice a step,
    // with F_total = F + M g (M g is lost to rounding against f64::MAX).
    let WallMotion::Driven(d) = w.walls().motion(k) else {
        panic!("the lid is driven");
    };
    let (mut v, total) = (d.velocity().z, f64::MAX + mass * -9.81);
    // The engine names a step by the evaluation that ends it (time `n Δt`), as the
    // bond and Burgers guards do: the call that starts at step n fails as step n + 1.
    let mut expected = w.steps() + 1;
    loop {
        v += total * (0.5 * dt / mass);
        v += total * (0.5 * dt / mass);
        if !v.is_finite() {
            break;
        }
        expected += 1;
    }
    assert!(
        expected > 1000,
        "about 1000 steps of 1.8e305 m/s each: {expected}"
    );
    let dir = scratch("wall");
    let path = dir.join("world.bin");
    let (e, at, bytes) = run_to_failure(&p, &mut w, &path);
    match e {
        DemError::WallNonFinite { wall, step } => {
            assert_eq!(wall, k);
            assert_eq!(step, expected);
        }
        other => panic!("expected WallNonFinite, got {other:?}"),
    }
    assert_eq!(at, (expected - 1) / 10 * 10);
    intact(&path, at, &bytes);
    let _ = std::fs::remove_dir_all(&dir);
}
