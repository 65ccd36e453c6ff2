//! The prime evaluation (the forces of the current state, evaluated once after a change
//! from outside: `bodies_mut`, `add_body`, `add_wall`, `set_mass_scale`,
//! `set_periodic`, a loaded checkpoint) advances no history: no tangential-spring
//! increment, no work, no dissipation. Before this was fixed, every prime under the
//! linear and Hertz laws added one spurious increment `k_t v_t Δt` to every touching
//! contact's spring and booked the trapezoid work of a step that never happened.

use dem_core::na::{Point3, Vector3};
use dem_core::wall::MeshWall;
use dem_core::{
    BodyBuilder, ContactModel, Damping, HertzMindlin, LinearSpringDashpot, Material, MaterialTable,
    Params, PlaneWall, WallKind, World, evaluate, step,
};

/// A sphere on a plane floor, a sphere on a flat mesh floor, and a sphere resting on a
/// fixed sphere, each set moving tangentially: one touching contact of each list
/// (pair, wall, mesh feature) with a loaded tangential spring (friction 0.9). Local
/// damping on, so the damping account is exercised too.
fn scene(hertz: bool) -> (World, Params) {
    let mat = Material::new(1.0e7, 0.3, 2500.0)
        .unwrap()
        .with_restitution(0.5)
        .unwrap()
        .with_friction(0.9)
        .unwrap();
    let mut w = World::new(MaterialTable::new(vec![mat]).unwrap());
    let r = 1.0e-3;
    // Plane floor at z = 0 under x < 0.01; the mesh floor at z = 0 lies at x > 0.02
    // (the plane is infinite: the mesh sphere sits on both, which is fine, the plane's
    // contact is one more wall contact).
    w.add_wall(WallKind::Plane(
        PlaneWall::new(Point3::origin(), Vector3::z(), 0).unwrap(),
    ))
    .unwrap();
    let v = vec![
        Point3::new(0.02, -0.01, 0.0005),
        Point3::new(0.04, -0.01, 0.0005),
        Point3::new(0.04, 0.01, 0.0005),
        Point3::new(0.02, 0.01, 0.0005),
    ];
    w.add_wall(WallKind::Mesh(
        MeshWall::new(v, vec![[0, 1, 2], [0, 2, 3]], 0).unwrap(),
    ))
    .unwrap();
    // Touching with no overlap: gravity loads the contacts while the run settles.
    let push = 0.0;
    w.add_body(
        BodyBuilder::sphere(r)
            .position(Point3::new(0.0, 0.0, r - push))
            .velocity(Vector3::new(0.01, 0.0, 0.0)),
    )
    .unwrap();
    w.add_body(
        BodyBuilder::sphere(r)
            .position(Point3::new(0.03, 0.0, 0.0005 + r - push))
            .velocity(Vector3::new(0.0, 0.01, 0.0)),
    )
    .unwrap();
    w.add_body(
        BodyBuilder::sphere(r)
            .position(Point3::new(-0.01, 0.0, r))
            .fixed(true),
    )
    .unwrap();
    w.add_body(
        BodyBuilder::sphere(r)
            .position(Point3::new(-0.01, 0.0, 3.0 * r - push))
            .velocity(Vector3::new(0.0, 0.01, 0.0)),
    )
    .unwrap();
    let model = if hertz {
        ContactModel::HertzMindlin(HertzMindlin::new())
    } else {
        ContactModel::Linear(LinearSpringDashpot::hooke(1.0).unwrap())
    };
    let p = Params::new(1.0e-6, model)
        .unwrap()
        .with_gravity(Vector3::new(0.0, 0.0, -9.81))
        .unwrap()
        .with_skin(2.0e-4)
        .unwrap()
        .with_damping(Damping::new(0.1, 0.0).unwrap());
    (w, p)
}

/// The history of every listed contact: tangential spring, stored and dissipated
/// energy, wall work and normal force, pair and wall lists and mesh features.
fn history(w: &World) -> Vec<[f64; 7]> {
    let mut out = Vec::new();
    for list in [w.contacts(), w.wall_contacts()] {
        for k in 0..list.len() {
            let s = list.state(k);
            out.push([
                s.shear.x,
                s.shear.y,
                s.shear.z,
                s.elastic,
                s.dissipated,
                s.wall_work,
                s.normal_force,
            ]);
        }
    }
    for pair in w.mesh_contacts().iter() {
        for e in pair.entries() {
            let s = e.state;
            out.push([
                s.shear.x,
                s.shear.y,
                s.shear.z,
                s.elastic,
                s.dissipated,
                s.wall_work,
                s.normal_force,
            ]);
        }
    }
    out
}

fn prime_changes_no_history(hertz: bool) {
    let (mut w, p) = scene(hertz);
    // Settle for 3 ms (the spheres come to rest on their contacts), then set every
    // free sphere sliding at 1 cm/s: a script setting velocities, the case that primes.
    for _ in 0..3000 {
        step(&p, &mut w).unwrap();
    }
    for (i, v) in [(0, Vector3::x()), (1, Vector3::y()), (3, Vector3::y())] {
        w.bodies_mut().set_velocity(i, v * 0.01).unwrap();
    }
    let before = history(&w);
    let e0 = w.energy(&p);
    // Every list must hold a touching contact with a loaded spring for the test to
    // mean anything.
    assert!(w.contacts().touching() == 1, "{}", w.summary(&p));
    assert!(w.wall_contacts().touching() >= 1, "{}", w.summary(&p));
    assert!(w.mesh_contacts().touching() >= 1, "{}", w.summary(&p));
    let spring = |h: &[f64; 7]| (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
    evaluate(&p, &mut w).unwrap();
    let after = history(&w);
    assert_eq!(before.len(), after.len());
    for (b, a) in before.iter().zip(&after) {
        // The spring is re-rotated into the tangent plane it already lies in: that
        // changes it by round-off only (a few ulps of its length or of the normal
        // force it is limited by). The bug added `k_t v_t Δt`: 4.1e-6 N on a
        // 1.0e-4 N spring under the linear law, 6.1e-7 N on 9.6e-5 N under Hertz.
        let scale = spring(b).max(b[6].abs());
        let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
        assert!(d <= 1e-12 * scale, "spring moved by {d:e} of {scale:e}");
        // Stored energy: the same overlap and spring, to round-off; dissipation and
        // wall work: nothing booked (the bug booked the trapezoid work of a step).
        assert!(
            (a[3] - b[3]).abs() <= 1e-12 * b[3].abs(),
            "elastic {} -> {}",
            b[3],
            a[3]
        );
        let books = b[3].abs() + b[4].abs() + b[5].abs();
        assert!(
            (a[4] - b[4]).abs() <= 1e-12 * books,
            "dissipated {} -> {}",
            b[4],
            a[4]
        );
        assert!(a[5] == b[5], "wall work {} -> {}", b[5], a[5]);
    }
    let e1 = w.energy(&p);
    // Damping books its work over the step it acts for; the prime spans no time.
    assert_eq!(e1.dissipated_damping, e0.dissipated_damping);
    let scale = e0.kinetic_translational + e0.elastic.abs() + e0.dissipated_contacts.abs();
    assert!(
        (e1.total() - e0.total()).abs() <= 1e-12 * scale,
        "{} -> {}",
        e0.total(),
        e1.total()
    );
}

#[test]
fn a_prime_changes_no_history_under_the_linear_law() {
    prime_changes_no_history(false);
}

#[test]
fn a_prime_changes_no_history_under_hertz_mindlin() {
    prime_changes_no_history(true);
}
