//! Features together: clumps colliding and crossing a periodic face, Burgers contacts
//! across a periodic face, and the refusal of Burgers contacts on mesh walls.

use crate::scenes::square;
use dem_core::clump::{ClumpBuilder, ClumpTemplate};
use dem_core::contact::burgers::{Burgers, BurgersContact};
use dem_core::contact::burgers_law::BurgersLaw;
use dem_core::na::{Point3, UnitQuaternion, Vector3};
use dem_core::wall::MeshWall;
use dem_core::{
    BodyBuilder, ContactModel, DemError, LinearSpringDashpot, Material, MaterialTable, Params,
    PeriodicDomain, WallKind, World, step,
};

const L: f64 = 0.1;

fn materials() -> MaterialTable {
    let m = Material::new(1.0e7, 0.3, 2650.0)
        .unwrap()
        .with_restitution(0.5)
        .unwrap()
        .with_friction(0.5)
        .unwrap();
    MaterialTable::new(vec![m]).unwrap()
}

/// Two flat clumps meeting face to face along `x` just across the face `x = L` of a
/// period (`periodic`), or at the image position in an open domain; both drift in `+x`
/// so that the first crosses the face after the collision.
fn clump_pair(periodic: bool) -> (World, Params) {
    let mut w = World::new(materials());
    let shape = w.add_clump_template(&square()).unwrap();
    let face_x = UnitQuaternion::from_euler_angles(0.0, std::f64::consts::FRAC_PI_2, 0.0);
    w.add_clump(
        ClumpBuilder::new(shape)
            .position(Point3::new(L - 0.012, 0.05, 0.05))
            .orientation(face_x)
            .velocity(Vector3::new(3.0, 0.0, 0.05))
            .angular_velocity(Vector3::new(0.0, 0.0, 3.0)),
    )
    .unwrap();
    let xb = if periodic { 0.0125 } else { L + 0.0125 };
    w.add_clump(
        ClumpBuilder::new(shape)
            .position(Point3::new(xb, 0.0505, 0.0502))
            .orientation(face_x * UnitQuaternion::from_euler_angles(0.0, 0.0, 0.1))
            .velocity(Vector3::new(1.0, 0.02, 0.0)),
    )
    .unwrap();
    if periodic {
        w.set_periodic(PeriodicDomain::open().with_x(0.0, L).unwrap());
    }
    let p = Params::new(
        1.0,
        ContactModel::Linear(LinearSpringDashpot::hooke(1.0).unwrap()),
    )
    .unwrap()
    .with_skin(0.001)
    .unwrap();
    let dt = 0.1 * w.estimate_critical_timestep(&p);
    (w, p.with_dt(dt).unwrap())
}

#[test]
fn clumps_collide_and_cross_a_periodic_face_as_in_an_open_domain() {
    let (mut a, pa) = clump_pair(true);
    let (mut b, pb) = clump_pair(false);
    let mut most = 0;
    let mut crossed = false;
    let mut fastest: f64 = 0.0;
    // Until the first clump has crossed the face after the collision (in the periodic
    // run the two meet again later through the other image, which the open run cannot
    // reproduce).
    let mut after = 0;
    for _ in 0..6000 {
        step(&pa, &mut a).unwrap();
        step(&pb, &mut b).unwrap();
        most = most.max(a.contacts().touching());
        crossed |= a.clumps().position(0).x < 0.5 * L;
        for k in 0..a.bodies().len() {
            fastest = fastest.max(a.bodies().velocity(k).norm());
        }
        if crossed && most > 0 && a.contacts().touching() == 0 {
            after += 1;
            if after == 20 {
                break;
            }
        }
    }
    assert!(most >= 2, "only {most} pebble contacts across the face");
    assert_eq!(a.contacts().touching(), 0, "the clumps did not separate");
    assert!(crossed, "the first clump never crossed the face");
    // No pebble ever sees a jump of one period as a velocity (L/Δt ≈ 10⁴ m/s): the
    // fastest pebble point moves at the drift plus the spin, a few m/s.
    assert!(fastest < 4.0, "a pebble moved at {fastest} m/s");
    let (ca, cb) = (a.clumps(), b.clumps());
    for k in 0..2 {
        // The branch vectors differ from the open run's by the rounding of a subtraction
        // of L (1e-17 m on centimetres), amplified over a few thousand steps of a
        // collision: 1e-9 of the velocity scale (3 m/s) and of the size (1 cm) is far
        // above that and far below any physical difference.
        let dv = (ca.velocity(k) - cb.velocity(k)).norm();
        assert!(dv < 3e-9, "clump {k}: velocity differs by {dv} m/s");
        let dl = (ca.angular_momentum(k) - cb.angular_momentum(k)).norm();
        let scale = ca.mass(k) * 3.0 * 0.01;
        assert!(
            dl < 1e-9 * scale,
            "clump {k}: angular momentum differs by {dl}"
        );
        let dx = (ca.position(k).coords - cb.position(k).coords).x;
        let dx = dx - L * (dx / L).round();
        assert!(dx.abs() < 1e-11, "clump {k}: position differs by {dx} m");
        assert!(
            (0.0..L).contains(&ca.position(k).x),
            "clump {k} not wrapped"
        );
    }
}

#[test]
fn a_clump_longer_than_half_the_period_is_refused() {
    // Two small pebbles 4 cm apart: the search cutoff 2·2 mm + skin allows a 3 cm
    // period, but the pebble arms (2 cm) would have ambiguous minimum images.
    let mut w = World::new(materials());
    let rod = ClumpTemplate::from_spheres(
        &[Point3::new(-0.02, 0.0, 0.0), Point3::new(0.02, 0.0, 0.0)],
        &[0.002, 0.002],
    )
    .unwrap();
    let shape = w.add_clump_template(&rod).unwrap();
    w.add_clump(ClumpBuilder::new(shape).position(Point3::new(0.015, 0.0, 0.0)))
        .unwrap();
    w.set_periodic(PeriodicDomain::open().with_x(0.0, 0.03).unwrap());
    let p = Params::new(
        1.0e-6,
        ContactModel::Linear(LinearSpringDashpot::hooke(1.0).unwrap()),
    )
    .unwrap()
    .with_skin(0.001)
    .unwrap();
    let err = step(&p, &mut w).unwrap_err();
    assert!(
        matches!(err, DemError::InvalidParameter { field, value, .. }
            if field.starts_with("periodic.x") && value == 0.03),
        "{err}"
    );
}

fn burgers() -> BurgersLaw {
    BurgersLaw::new(BurgersContact {
        normal: Burgers::new(1.0e4, 1.0e2, 5.0e3, 5.0).unwrap(),
        shear: Burgers::new(4.0e3, 4.0e1, 2.0e3, 2.0).unwrap(),
    })
}

/// Two millimetre spheres pressed together by an approach speed across the face
/// `x = L` (or at the image position in an open domain), with an oblique component.
fn burgers_pair(periodic: bool) -> (World, Params) {
    let mut w = World::new(materials());
    let r = 0.001;
    w.add_body(
        BodyBuilder::sphere(r)
            .position(Point3::new(L - 0.0011, 0.05, 0.05))
            .velocity(Vector3::new(0.01, 0.002, 0.0)),
    )
    .unwrap();
    let xb = if periodic { 0.00095 } else { L + 0.00095 };
    w.add_body(
        BodyBuilder::sphere(r)
            .position(Point3::new(xb, 0.0502, 0.05))
            .velocity(Vector3::new(-0.01, 0.0, 0.0)),
    )
    .unwrap();
    if periodic {
        w.set_periodic(PeriodicDomain::open().with_x(0.0, L).unwrap());
    }
    let p = Params::new(2.0e-6, ContactModel::Burgers(burgers()))
        .unwrap()
        .with_skin(0.0002)
        .unwrap();
    (w, p)
}

#[test]
fn burgers_contacts_across_a_periodic_face_match_the_open_domain() {
    let (mut a, pa) = burgers_pair(true);
    let (mut b, pb) = burgers_pair(false);
    let mut touching = 0;
    let mut peak: f64 = 0.0;
    let mut worst: f64 = 0.0;
    for _ in 0..3000 {
        step(&pa, &mut a).unwrap();
        step(&pb, &mut b).unwrap();
        if a.contacts().touching() > 0 {
            touching += 1;
        }
        let (fa, fb) = (a.bodies().force(0), b.bodies().force(0));
        peak = peak.max(fb.norm());
        worst = worst.max((fa - fb).norm());
    }
    assert!(
        touching > 20,
        "the spheres touched for {touching} steps only"
    );
    assert!(peak > 0.0);
    // The open run's second sphere sits at x ≈ L, where a position carries rounding
    // of ε·L ≈ 1.4e-17 m per drift against ≈ 2e-19 m near 0: after n steps the overlaps
    // may differ by up to n·ε·L, i.e. forces by K_m·n·ε·L (K_m = 1e4 N/m, the Maxwell
    // spring): 4e-10 N here, against a peak of 5e-3 N. A missed minimum image would
    // differ by the whole force.
    let bound = 1.0e4 * 3000.0 * f64::EPSILON * L;
    assert!(
        worst < bound,
        "forces differ by {worst} N (peak {peak} N, bound {bound} N)"
    );
}

#[test]
fn burgers_contacts_on_a_mesh_wall_are_refused() {
    let mut w = World::new(materials());
    let mesh = MeshWall::new(
        vec![
            Point3::new(-1.0, -1.0, 0.0),
            Point3::new(1.0, -1.0, 0.0),
            Point3::new(1.0, 1.0, 0.0),
            Point3::new(-1.0, 1.0, 0.0),
        ],
        vec![[0, 1, 2], [0, 2, 3]],
        0,
    )
    .unwrap();
    w.add_wall(WallKind::Mesh(mesh)).unwrap();
    w.add_body(BodyBuilder::sphere(0.001).position(Point3::new(0.0, 0.0, 0.0009)))
        .unwrap();
    let p = Params::new(1.0e-5, ContactModel::Burgers(burgers())).unwrap();
    let err = step(&p, &mut w).unwrap_err();
    assert!(
        matches!(
            err,
            DemError::InvalidParameter {
                field: "params.model",
                ..
            }
        ),
        "{err}"
    );
}
