//! Momentum of an isolated pair, energy of an elastic assembly, energy book-keeping.

use crate::scenes::add_box;
use dem_core::na::{Point3, Vector3};
use dem_core::{
    BodyBuilder, ContactModel, HertzMindlin, LinearSpringDashpot, Material, MaterialTable, Params,
    World, step,
};
use proptest::prelude::*;

fn pair_world(
    r: (f64, f64),
    gap: f64,
    dir: Vector3<f64>,
    v: (Vector3<f64>, Vector3<f64>),
    w: (Vector3<f64>, Vector3<f64>),
) -> World {
    let a = Material::new(7.0e10, 0.3, 2700.0)
        .unwrap()
        .with_restitution(0.7)
        .unwrap()
        .with_friction(0.4)
        .unwrap()
        .with_rolling_friction(0.1)
        .unwrap();
    let b = Material::new(2.0e10, 0.25, 7800.0)
        .unwrap()
        .with_restitution(0.7)
        .unwrap()
        .with_friction(0.4)
        .unwrap()
        .with_rolling_friction(0.1)
        .unwrap();
    let mut world = World::new(MaterialTable::new(vec![a, b]).unwrap());
    let n = dir.normalize();
    let d = r.0 + r.1 + gap;
    world
        .add_body(
            BodyBuilder::sphere(r.0)
                .position(Point3::origin())
                .velocity(v.0)
                .angular_velocity(w.0),
        )
        .unwrap();
    world
        .add_body(
            BodyBuilder::sphere(r.1)
                .position(Point3::from(n * d))
                .velocity(v.1)
                .angular_velocity(w.1)
                .material(1),
        )
        .unwrap();
    world
}

fn momenta(world: &World) -> (Vector3<f64>, Vector3<f64>) {
    let b = world.bodies();
    let mut p = Vector3::zeros();
    let mut l = Vector3::zeros();
    for i in 0..b.len() {
        let pi = b.velocity(i) * b.mass(i);
        p += pi;
        l += b.position(i).coords.cross(&pi) + b.angular_velocity(i) * b.inertia(i);
    }
    (p, l)
}

fn vec3() -> impl Strategy<Value = Vector3<f64>> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn isolated_pair_conserves_momentum(
        r0 in 0.002..0.02f64, r1 in 0.002..0.02f64,
        gap_frac in -0.01..0.05f64,
        dir in vec3().prop_filter("non-zero", |d| d.norm() > 0.1),
        v0 in vec3(), v1 in vec3(), w0 in vec3(), w1 in vec3(),
        hertz in any::<bool>(),
    ) {
        // Approach along the line of centres plus random oblique parts and spins.
        let n = dir.normalize();
        let va = v0 + n * 1.0;
        let vb = v1 - n * 1.0;
        let world0 = pair_world((r0, r1), gap_frac * r0.min(r1), dir, (va, vb), (w0 * 100.0, w1 * 100.0));
        let model = if hertz {
            ContactModel::HertzMindlin(HertzMindlin::new())
        } else {
            ContactModel::Linear(LinearSpringDashpot::fixed(1.0e6, 1.0e6).unwrap())
        };
        let mut world = world0;
        let probe = Params::new(1.0, model).unwrap();
        let dt = 0.02 * world.estimate_critical_timestep(&probe);
        let params = Params::new(dt, model).unwrap();
        let (p0, l0) = momenta(&world);
        let mut touched = false;
        for _ in 0..3000 {
            step(&params, &mut world).unwrap();
            touched |= world.contacts().touching() > 0;
        }
        prop_assume!(touched);
        let (p1, l1) = momenta(&world);
        // Forces on the pair are equal and opposite and torques cancel with the lever
        // arms, so momenta change only by round-off: a few ulps of the momentum scale
        // per step, 1e-12 relative over 3000 steps.
        let scale = world.bodies().mass(0) * va.norm() + world.bodies().mass(1) * vb.norm();
        prop_assert!((p1 - p0).norm() <= 1e-12 * scale, "linear momentum moved by {}", (p1 - p0).norm());
        let lscale = scale * (r0 + r1) + (w0.norm() * world.bodies().inertia(0) + w1.norm() * world.bodies().inertia(1)) * 100.0;
        prop_assert!((l1 - l0).norm() <= 1e-11 * lscale, "angular momentum moved by {}", (l1 - l0).norm());
    }
}

/// `n` elastic frictionless spheres in a closed box under gravity; returns the
/// relative drift of total energy after `steps` steps.
pub fn elastic_box_drift(n_side: usize, steps: usize) -> f64 {
    let mat = Material::new(1.0e7, 0.3, 2500.0).unwrap();
    let mut world = World::new(MaterialTable::new(vec![mat]).unwrap());
    let side = n_side as f64 * 0.005;
    add_box(&mut world, side);
    // A lid: the box is closed.
    world
        .add_wall(dem_core::WallKind::Plane(
            dem_core::PlaneWall::new(Point3::new(0.0, 0.0, side), -Vector3::z(), 0).unwrap(),
        ))
        .unwrap();
    let mut k = 0u64;
    for ix in 0..n_side {
        for iy in 0..n_side {
            for iz in 0..n_side {
                k += 1;
                let c = Point3::new(
                    0.0025 + ix as f64 * 0.005,
                    0.0025 + iy as f64 * 0.005,
                    0.0025 + iz as f64 * 0.005,
                );
                // Deterministic pseudo-random velocities (no RNG needed here).
                let h = |s: u64| ((k * 2654435761 + s * 40503) % 1000) as f64 / 1000.0 - 0.5;
                let v = Vector3::new(h(1), h(2), h(3)) * 1.0;
                world
                    .add_body(BodyBuilder::sphere(0.0018).position(c).velocity(v))
                    .unwrap();
            }
        }
    }
    let model = ContactModel::Linear(LinearSpringDashpot::hooke(1.0).unwrap());
    let probe = Params::new(1.0, model).unwrap();
    let dt = 0.05 * world.estimate_critical_timestep(&probe);
    let params = Params::new(dt, model)
        .unwrap()
        .with_gravity(Vector3::new(0.0, 0.0, -9.81))
        .unwrap()
        .with_skin(0.0003)
        .unwrap();
    let e0 = world.energy(&params).total();
    // Reference level: the energy above the lowest possible state (all at rest on
    // the floor), so that the gravity offset does not dilute the drift.
    let floor: f64 = (0..world.bodies().len())
        .map(|i| world.bodies().mass(i) * 9.81 * 0.0018)
        .sum();
    let mut worst = 0.0f64;
    for _ in 0..steps {
        step(&params, &mut world).unwrap();
        let e = world.energy(&params).total();
        worst = worst.max((e - e0).abs());
    }
    worst / (e0 - floor)
}

#[test]
fn elastic_assembly_keeps_its_energy() {
    // 125 spheres, 4000 steps at 5 % of the critical step: velocity Verlet keeps the
    // energy of smooth linear contacts to O(Δt²); the required bound is 1e-3.
    let drift = elastic_box_drift(5, 4000);
    assert!(drift < 1e-3, "relative energy drift {drift}");
}

#[test]
fn energy_books_balance_for_a_damped_bounce() {
    // A sphere dropped obliquely with spin onto the floor, e = 0.5. Kinetic + potential
    // + elastic + dissipated must stay the initial energy. Frictionless, the books are
    // exact by construction (work booked with the same trapezoid velocity Verlet
    // applies; the Verlet kinetic-energy remainder telescopes to zero once the contact
    // is over): round-off only, 1e-10. With friction μ = 0.3 the tangential work uses
    // the lever arm of the current step for both ends of the trapezoid, an O(Δt) error
    // per contact: measured 1e-5 at 2 % of the critical step, bounded here by 1e-4.
    for (mu, tol) in [(0.0, 1e-10), (0.3, 1e-4)] {
        let mat = Material::new(1.0e8, 0.3, 2500.0)
            .unwrap()
            .with_restitution(0.5)
            .unwrap()
            .with_friction(mu)
            .unwrap();
        let mut world = World::new(MaterialTable::new(vec![mat]).unwrap());
        add_box(&mut world, 1.0);
        world
            .add_body(
                BodyBuilder::sphere(0.005)
                    .position(Point3::new(0.5, 0.5, 0.0051))
                    .velocity(Vector3::new(0.3, 0.1, -1.0))
                    .angular_velocity(Vector3::new(5.0, -20.0, 3.0)),
            )
            .unwrap();
        for hertz in [false, true] {
            let mut w = world.clone();
            let model = if hertz {
                ContactModel::HertzMindlin(HertzMindlin::new())
            } else {
                ContactModel::Linear(LinearSpringDashpot::hooke(1.0).unwrap())
            };
            let probe = Params::new(1.0, model).unwrap();
            let dt = 0.02 * w.estimate_critical_timestep(&probe);
            let p = Params::new(dt, model)
                .unwrap()
                .with_gravity(Vector3::new(0.0, 0.0, -9.81))
                .unwrap();
            let e0 = w.energy(&p).total();
            for _ in 0..400 {
                step(&p, &mut w).unwrap();
            }
            let e = w.energy(&p);
            assert!(
                e.dissipated_contacts > 0.1 * e0,
                "the bounce must dissipate"
            );
            assert!(
                (e.total() - e0).abs() < tol * e0,
                "μ {mu}, hertz {hertz}: {e:?} vs {e0}"
            );
        }
    }
}
