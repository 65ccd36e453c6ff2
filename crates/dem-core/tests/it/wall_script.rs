//! Walls changed by a script during a run ([`World::set_wall_velocity`],
//! [`World::set_wall_force`], [`World::move_wall`], [`World::remove_wall`], …) and the
//! freely spinning drum, against closed forms and the energy account.

use crate::scenes::jittered_box;
use dem_core::na::{Point3, Vector3};
use dem_core::wall::{CylinderWall, DrivenMotion, WallMotion};
use dem_core::{
    BodyBuilder, ContactHistories, ContactModel, DemError, LinearSpringDashpot, Material,
    MaterialTable, Params, PlaneWall, WallKind, World, evaluate, step,
};

fn steel() -> MaterialTable {
    let m = Material::new(2.0e8, 0.3, 7800.0)
        .unwrap()
        .with_restitution(0.5)
        .unwrap()
        .with_friction(0.3)
        .unwrap();
    MaterialTable::new(vec![m]).unwrap()
}

fn params(dt: f64, g: f64) -> Params {
    Params::new(
        dt,
        ContactModel::Linear(LinearSpringDashpot::hooke(1.0).unwrap()),
    )
    .unwrap()
    .with_gravity(Vector3::new(0.0, 0.0, -g))
    .unwrap()
    .with_skin(1.0e-3)
    .unwrap()
}

/// A lone sphere far below, so the world has a body; the walls meet nothing.
fn lone_sphere(w: &mut World) {
    w.add_body(
        BodyBuilder::sphere(1.0e-3)
            .position(Point3::new(0.0, 0.0, -10.0))
            .fixed(true),
    )
    .unwrap();
}

#[test]
fn a_driven_lid_follows_its_applied_force_changed_mid_run() {
    // No contacts, no gravity on the wall: `M ẍ = F`, piecewise constant. Velocity
    // Verlet is exact for a constant force, and the change takes effect at the step it
    // is made (the prime evaluates the new force before the next half kick).
    let mut w = World::new(steel());
    lone_sphere(&mut w);
    let (m, f1, f2) = (2.0, 3.0, -5.0);
    let lid = PlaneWall::new(Point3::new(0.0, 0.0, 1.0), -Vector3::z(), 0).unwrap();
    let motion = DrivenMotion::vertical(m)
        .unwrap()
        .with_gravity(false)
        .with_force(Vector3::new(0.0, 0.0, f1))
        .unwrap();
    let k = w
        .add_wall_with(WallKind::Plane(lid), WallMotion::Driven(motion))
        .unwrap();
    let p = params(1.0e-4, 9.81);
    let (n1, n2) = (1000, 700);
    for _ in 0..n1 {
        step(&p, &mut w).unwrap();
    }
    w.set_wall_force(k, Vector3::new(0.0, 0.0, f2)).unwrap();
    for _ in 0..n2 {
        step(&p, &mut w).unwrap();
    }
    let (t1, t2) = (n1 as f64 * p.dt(), n2 as f64 * p.dt());
    let (a1, a2) = (f1 / m, f2 / m);
    let v1 = a1 * t1;
    let z = 1.0 + 0.5 * a1 * t1 * t1 + v1 * t2 + 0.5 * a2 * t2 * t2;
    let got = w.walls().get(k).position().z;
    // Exact up to the round-off of 1700 drifts (~1e-16 m each).
    assert!((got - z).abs() < 1e-12, "z = {got}, expected {z}");
    let WallMotion::Driven(d) = w.walls().motion(k) else {
        panic!("driven")
    };
    assert!((d.velocity().z - (v1 + a2 * t2)).abs() < 1e-12);
}

#[test]
fn a_kinematic_wall_reverses_when_its_velocity_is_set() {
    let mut w = World::new(steel());
    lone_sphere(&mut w);
    let v = 0.3;
    let plane = PlaneWall::new(Point3::new(0.0, 0.0, 0.5), Vector3::z(), 0)
        .unwrap()
        .with_velocity(Vector3::new(0.0, 0.0, v))
        .unwrap();
    let k = w.add_wall(WallKind::Plane(plane)).unwrap();
    let p = params(1.0e-4, 0.0);
    for _ in 0..400 {
        step(&p, &mut w).unwrap();
    }
    w.set_wall_velocity(k, Vector3::new(0.0, 0.0, -2.0 * v))
        .unwrap();
    for _ in 0..100 {
        step(&p, &mut w).unwrap();
    }
    let z = 0.5 + v * 400.0 * p.dt() - 2.0 * v * 100.0 * p.dt();
    // 500 drifts of round-off.
    assert!((w.walls().get(k).position().z - z).abs() < 1e-13);
}

/// A drum pressing into a settled bed of spheres and rolling along it.
fn drum_on_bed() -> (World, Params, usize) {
    let (mut w, p) = jittered_box(96, 4, false);
    for _ in 0..6000 {
        step(&p, &mut w).unwrap();
    }
    let top = (0..w.bodies().len())
        .map(|i| w.bodies().position(i).z + w.bodies().radius(i))
        .fold(0.0, f64::max);
    let r = 0.01;
    let drum = CylinderWall::new(
        Point3::new(0.015, 0.015, top + r - 1.0e-4),
        Vector3::y(),
        r,
        0.03,
        0,
    )
    .unwrap()
    .with_velocity(Vector3::new(0.05, 0.0, 0.0))
    .unwrap()
    .with_spin(5.0)
    .unwrap();
    let k = w.add_wall(WallKind::Cylinder(drum)).unwrap();
    for _ in 0..500 {
        step(&p, &mut w).unwrap();
    }
    (w, p, k)
}

fn drum_contacts(w: &World, k: usize) -> Vec<(usize, Vector3<f64>)> {
    let l = w.wall_contacts();
    (0..l.len())
        .filter(|&c| l.pair(c).1 == k && l.state(c).overlap > 0.0)
        .map(|c| (l.pair(c).0, l.state(c).shear))
        .collect()
}

#[test]
fn moving_a_drum_back_clears_its_contacts_and_keeps_the_energy_account() {
    let (mut w, p, k) = drum_on_bed();
    assert!(
        !drum_contacts(&w, k).is_empty(),
        "the drum must touch the bed"
    );
    let e0 = w.energy(&p).total();
    let start = w.walls().get(k).position() + Vector3::new(0.0, 0.0, 0.05);
    w.move_wall(k, Point3::from(start), ContactHistories::Clear)
        .unwrap();
    evaluate(&p, &mut w).unwrap();
    assert!(drum_contacts(&w, k).is_empty());
    assert_eq!(w.walls().get(k).position(), start);
    // The drum's springs end as in a separation: their stored energy is booked as
    // dissipated, the total is unchanged to round-off.
    let e1 = w.energy(&p).total();
    assert!((e1 - e0).abs() <= 1e-12 * e0.abs(), "{e0} -> {e1}");
    for _ in 0..50 {
        step(&p, &mut w).unwrap();
    }
}

#[test]
fn a_small_move_that_keeps_histories_keeps_the_drum_springs() {
    let (mut w, p, k) = drum_on_bed();
    let before = drum_contacts(&w, k);
    assert!(before.iter().any(|(_, s)| s.norm() > 0.0));
    let to = w.walls().get(k).position() + Vector3::new(1.0e-7, 0.0, 0.0);
    w.move_wall(k, Point3::from(to), ContactHistories::Keep)
        .unwrap();
    let e0 = w.energy(&p).total();
    evaluate(&p, &mut w).unwrap();
    let after = drum_contacts(&w, k);
    assert_eq!(before.len(), after.len());
    for ((i, a), (j, b)) in before.iter().zip(&after) {
        assert_eq!(i, j);
        // Re-rotated into a tangent plane turned by ~1e-5 rad: the length is kept.
        assert!((a.norm() - b.norm()).abs() <= 1e-12 * a.norm());
    }
    // The kept springs' change of stored energy is booked against their dissipation.
    let e1 = w.energy(&p).total();
    assert!((e1 - e0).abs() <= 1e-12 * e0.abs(), "{e0} -> {e1}");
}

#[test]
fn removing_a_wall_renumbers_the_later_walls_and_keeps_their_histories() {
    let (mut w, p) = jittered_box(96, 4, false);
    for _ in 0..6000 {
        step(&p, &mut w).unwrap();
    }
    let l = w.wall_contacts();
    let side: Vec<(usize, usize, Vector3<f64>)> = (0..l.len())
        .filter(|&c| l.pair(c).1 >= 1 && l.state(c).overlap > 0.0)
        .map(|c| (l.pair(c).0, l.pair(c).1, l.state(c).shear))
        .collect();
    assert!(!side.is_empty(), "spheres must lean on the side walls");
    let floor_touching = (0..l.len())
        .filter(|&c| l.pair(c).1 == 0 && l.state(c).overlap > 0.0)
        .count();
    assert!(floor_touching > 0);
    let e0 = w.energy(&p).total();
    let removed = w.remove_wall(0).unwrap();
    assert!(matches!(removed, WallKind::Plane(_)));
    assert_eq!(w.walls().len(), 4);
    let l = w.wall_contacts();
    for (i, k, shear) in &side {
        let c = (0..l.len())
            .find(|&c| l.pair(c) == (*i, k - 1))
            .expect("side contact kept under its new wall index");
        assert_eq!(l.state(c).shear, *shear);
    }
    assert!((0..l.len()).all(|c| l.state(c).overlap == 0.0 || l.pair(c).1 < 4));
    // The floor's contacts end as separations: the total is unchanged to round-off.
    let e1 = w.energy(&p).total();
    assert!((e1 - e0).abs() <= 1e-12 * e0.abs(), "{e0} -> {e1}");
    // Without the floor the bed falls: after 20 ms its lowest sphere is well below
    // the old floor (free fall alone gives g t²/2 = 2 mm).
    for _ in 0..10_000 {
        step(&p, &mut w).unwrap();
    }
    let low = (0..w.bodies().len())
        .map(|i| w.bodies().position(i).z - w.bodies().radius(i))
        .fold(f64::INFINITY, f64::min);
    assert!(low < -1.0e-3, "lowest point {low}");
}

#[test]
fn a_freely_spinning_drum_is_braked_by_sliding_friction_at_two_mu_g_over_r() {
    // A drum (mass M, radius R, I = M R²/2, free to move vertically and to spin)
    // resting under gravity on one fixed sphere, spinning at Ω0: the contact slides,
    // the friction μ F_n acts at lever R, and with F_n = M g on average
    // `Ω̇ = −μ M g R / I = −2 μ g / R`, until the drum stops.
    let mut w = World::new(steel());
    let r_s = 5.0e-3;
    w.add_body(
        BodyBuilder::sphere(r_s)
            .position(Point3::origin())
            .fixed(true),
    )
    .unwrap();
    let (m, r, omega0, g, mu) = (1.0, 0.05, 10.0, 9.81, 0.3);
    let inertia = 0.5 * m * r * r;
    let drum = CylinderWall::new(
        Point3::new(0.0, 0.0, r_s + r - 1.0e-5),
        Vector3::y(),
        r,
        0.02,
        0,
    )
    .unwrap()
    .with_spin(omega0)
    .unwrap();
    let motion = DrivenMotion::vertical(m)
        .unwrap()
        .with_free_spin(inertia)
        .unwrap();
    let k = w
        .add_wall_with(WallKind::Cylinder(drum), WallMotion::Driven(motion))
        .unwrap();
    let p = params(2.0e-6, g);
    let spin = |w: &World| match w.walls().motion(k) {
        WallMotion::Driven(d) => d.spin().unwrap(),
        _ => unreachable!(),
    };
    // Start at the static overlap `M g / k_n`, so the drum hardly rings (what rings
    // decays at restitution 0.5 before the braking is measured).
    evaluate(&p, &mut w).unwrap();
    let kn = w.wall_contacts().coefficients(0).kn;
    let to = Point3::new(0.0, 0.0, r_s + r - m * g / kn);
    w.move_wall(k, to, ContactHistories::Keep).unwrap();
    for _ in 0..5_000 {
        step(&p, &mut w).unwrap();
    }
    let (o1, e1) = (spin(&w), w.energy(&p).total());
    let n = 20_000;
    let (mut fz, mut tq) = (0.0, 0.0);
    for _ in 0..n {
        step(&p, &mut w).unwrap();
        if let WallMotion::Driven(d) = w.walls().motion(k) {
            fz += d.reaction().z / n as f64;
            tq += d.spin_torque().unwrap() / n as f64;
        }
    }
    let o2 = spin(&w);
    let t = n as f64 * p.dt();
    let expected = -2.0 * mu * g / r * t;
    // Started at its static overlap the drum does not ring: the reaction is M g and
    // the torque μ M g R to round-off (measured: ΔΩ within 4e-12 of the closed form);
    // 1e-9 leaves room for round-off over 20,000 steps, while a lever arm, inertia
    // or friction wrong by any amount that matters fails.
    assert!((fz - m * g).abs() < 1e-9 * m * g, "mean reaction {fz} N");
    assert!(
        (tq + mu * m * g * r).abs() < 1e-9 * mu * m * g * r,
        "torque {tq} N m"
    );
    assert!(
        ((o2 - o1) - expected).abs() < 1e-9 * expected.abs(),
        "ΔΩ = {}, expected {expected}",
        o2 - o1
    );
    assert!(o2 > 0.0 && o2 < omega0);
    // The rotational energy lost goes to the slider: the total holds to the
    // integration error (1e-4 of the rotational energy).
    let e2 = w.energy(&p).total();
    let rot = 0.5 * inertia * o1 * o1;
    assert!(
        (e2 - e1).abs() < 1e-4 * rot,
        "{e1} -> {e2} (rotation {rot} J)"
    );
}

#[test]
fn scripted_wall_changes_are_validated_by_name() {
    let mut w = World::new(steel());
    lone_sphere(&mut w);
    let plane = w
        .add_wall(WallKind::Plane(
            PlaneWall::new(Point3::origin(), Vector3::z(), 0).unwrap(),
        ))
        .unwrap();
    let drum = w
        .add_wall(WallKind::Cylinder(
            CylinderWall::new(Point3::new(0.0, 0.0, 1.0), Vector3::y(), 0.1, 0.1, 0).unwrap(),
        ))
        .unwrap();
    let field = |e: DemError| match e {
        DemError::InvalidParameter { field, .. } => field,
        e => panic!("{e}"),
    };
    assert_eq!(
        field(w.set_wall_velocity(7, Vector3::zeros()).unwrap_err()),
        "wall"
    );
    assert_eq!(
        field(
            w.set_wall_velocity(plane, Vector3::new(f64::NAN, 0.0, 0.0))
                .unwrap_err()
        ),
        "wall.velocity"
    );
    assert_eq!(
        field(w.set_wall_spin(plane, Vector3::x()).unwrap_err()),
        "wall.spin"
    );
    assert_eq!(
        field(w.set_wall_spin(drum, Vector3::x()).unwrap_err()),
        "wall.spin"
    );
    w.set_wall_spin(drum, Vector3::new(0.0, 3.0, 0.0)).unwrap();
    assert_eq!(
        field(w.set_wall_force(plane, Vector3::z()).unwrap_err()),
        "wall.force"
    );
    let free = DrivenMotion::vertical(1.0)
        .unwrap()
        .with_free_spin(1.0)
        .unwrap();
    assert_eq!(
        field(
            w.set_wall_motion(plane, WallMotion::Driven(free))
                .unwrap_err()
        ),
        "motion.spin_inertia"
    );
    assert_eq!(
        field(
            w.move_wall(9, Point3::origin(), ContactHistories::Keep)
                .unwrap_err()
        ),
        "wall"
    );
    assert_eq!(field(w.remove_wall(2).unwrap_err()), "wall");
    assert!(
        DrivenMotion::vertical(1.0)
            .unwrap()
            .with_free_spin(0.0)
            .is_err()
    );
}

#[test]
fn a_light_driven_motion_given_mid_run_is_refused_at_the_next_step() {
    // The drum pressing the bed becomes force-driven with a mass so small that its
    // springs ring faster than the step: the next step refuses, naming the wall.
    let (mut w, p, k) = drum_on_bed();
    let light = DrivenMotion::vertical(1.0e-9).unwrap();
    w.set_wall_motion(k, WallMotion::Driven(light)).unwrap();
    match step(&p, &mut w) {
        Err(DemError::TimeStepAboveCritical { limit, .. }) => {
            assert!(limit.contains(&format!("driven wall {k}")), "{limit}")
        }
        r => panic!("{r:?}"),
    }
}

#[test]
fn a_damped_driven_wall_falls_at_its_terminal_speed_and_books_the_dissipation() {
    // No contacts: M v̇ = −M g − c v. Closed form from rest:
    // v(t) = −(M g / c)(1 − e^(−c t / M)), z(t) = z0 − (M g / c)(t − (M / c)(1 − e^(−c t/M))).
    let mut w = World::new(steel());
    lone_sphere(&mut w);
    let (m, c, g, dt) = (5.0, 50.0, 9.81, 1.0e-4);
    let lid = PlaneWall::new(Point3::new(0.0, 0.0, 1.0), -Vector3::z(), 0).unwrap();
    let motion = DrivenMotion::vertical(m).unwrap().with_damping(c).unwrap();
    let k = w
        .add_wall_with(WallKind::Plane(lid), WallMotion::Driven(motion))
        .unwrap();
    let p = params(dt, g);
    let n = 5000; // t = 0.5 s = 5 time constants M/c
    for _ in 0..n {
        step(&p, &mut w).unwrap();
    }
    let t = n as f64 * dt;
    let tau = m / c;
    let v_exact = -(m * g / c) * (1.0 - (-t / tau).exp());
    let z_exact = 1.0 - (m * g / c) * (t - tau * (1.0 - (-t / tau).exp()));
    let WallMotion::Driven(d) = w.walls().motion(k) else {
        panic!("driven")
    };
    let v = d.velocity().z;
    let z = w.walls().get(k).position().z;
    // The damper uses the drift velocity of the step before: first order in Δt/τ =
    // 1e-3, so 2e-3 relative bounds the error of both.
    assert!(
        (v - v_exact).abs() < 2e-3 * v_exact.abs(),
        "{v} vs {v_exact}"
    );
    assert!(
        (z - z_exact).abs() < 2e-3 * (1.0 - z_exact).abs(),
        "{z} vs {z_exact}"
    );
    // Energy: the damper's work is the loss of potential less the kinetic energy gained,
    // −c ∫ v² dt = −(M g |Δz| − M v²/2), to the same order.
    let lost = m * g * (1.0 - z) - 0.5 * m * v * v;
    assert!(d.applied_work() < 0.0);
    assert!(
        (d.applied_work() + lost).abs() < 2e-3 * lost,
        "damper work {} vs {}",
        d.applied_work(),
        -lost
    );
    assert!(matches!(
        DrivenMotion::vertical(m).unwrap().with_damping(-1.0),
        Err(DemError::InvalidParameter {
            field: "motion.damping",
            ..
        })
    ));
}

/// A drum rolling 40 mm over a row of fixed spheres (80 half-skins of travel) rebuilds
/// its own list, not the body list: one body-list build in the whole run, and at every
/// step the touching sphere–drum pairs are exactly those the geometry says (the distance
/// from each centre to the drum's axis against `R + r`), so no contact is missed.
#[test]
fn a_rolling_drum_rebuilds_its_own_list_and_misses_no_contact() {
    let (r, big, skin, v, dt) = (1.0e-3, 0.05, 5.0e-4, 1.0, 2.0e-6);
    let mut w = World::new(steel());
    for k in 0..25 {
        w.add_body(
            BodyBuilder::sphere(r)
                .position(Point3::new(2.0 * r * k as f64, 0.0, r))
                .fixed(true),
        )
        .unwrap();
    }
    // The drum's mantle 0.2 mm into the top of the row: it presses every sphere it passes.
    let z = 2.0 * r + big - 2.0e-4;
    let drum = CylinderWall::new(Point3::new(-0.005, 0.0, z), Vector3::y(), big, 0.01, 0)
        .unwrap()
        .with_velocity(Vector3::new(v, 0.0, 0.0))
        .unwrap()
        .with_spin(v / big)
        .unwrap();
    w.add_wall(WallKind::Cylinder(drum)).unwrap();
    let p = params(dt, 0.0).with_skin(skin).unwrap();
    let steps = (0.04 / (v * dt)) as usize;
    let mut touched = 0;
    for _ in 0..steps {
        step(&p, &mut w).unwrap();
        let c = w.walls().get(0).position();
        let b = w.bodies();
        let expected = (0..b.len())
            .filter(|&i| {
                let d = b.position(i).coords - c;
                (d.x * d.x + d.z * d.z).sqrt() < big + r
            })
            .count();
        assert_eq!(w.wall_contacts().touching(), expected, "step {}", w.steps());
        touched += expected;
    }
    // the drum pressed spheres all the way (not a test of an empty list)
    assert!(
        touched > steps,
        "{touched} touching pairs over {steps} steps"
    );
    assert_eq!(w.list_builds(), 1);
}
