//! Periodic boundaries in the engine: wrapping without spurious rebuilds, the period
//! and gravity checks, bonds and contacts across a face, determinism across thread
//! counts and restarts, old checkpoints.

use crate::scenes::{bits, on_threads};
use dem_core::bond::{BondProperties, GapRule};
use dem_core::io::{checkpoint, vtk};
use dem_core::na::{Point3, Vector3};
use dem_core::{
    BodyBuilder, ContactModel, HertzMindlin, LinearSpringDashpot, Material, MaterialTable, Params,
    PeriodicDomain, PlaneWall, WallKind, World, step,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const R: f64 = 1.0e-3;

fn material() -> MaterialTable {
    let m = Material::new(1.0e7, 0.3, 2500.0)
        .unwrap()
        .with_restitution(0.6)
        .unwrap()
        .with_friction(0.5)
        .unwrap();
    MaterialTable::new(vec![m]).unwrap()
}

fn hertz(dt: f64, skin: f64) -> Params {
    Params::new(dt, ContactModel::HertzMindlin(HertzMindlin::new()))
        .unwrap()
        .with_skin(skin)
        .unwrap()
}

fn periodic_x(lo: f64, hi: f64) -> PeriodicDomain {
    PeriodicDomain::open().with_x(lo, hi).unwrap()
}

/// A frictional granular gas (radius 0.8–1.1 mm) periodic in x and y over 15 mm,
/// between a floor and a lid, vertical gravity; seeded.
pub fn gas(seed: u64, sort: u32) -> (World, Params) {
    let mut w = World::new(material());
    let side = 0.015;
    for (p, n) in [
        (Point3::new(0.0, 0.0, 0.0), Vector3::z()),
        (Point3::new(0.0, 0.0, 0.012), -Vector3::z()),
    ] {
        w.add_wall(WallKind::Plane(PlaneWall::new(p, n, 0).unwrap()))
            .unwrap();
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let pitch = side / 6.0;
    for iz in 0..4 {
        for iy in 0..6 {
            for ix in 0..6 {
                let c = Point3::new(
                    (ix as f64 + 0.5) * pitch + rng.random_range(-2e-4..2e-4),
                    (iy as f64 + 0.5) * pitch + rng.random_range(-2e-4..2e-4),
                    0.0013 + iz as f64 * 0.0026,
                );
                let v = Vector3::new(
                    rng.random_range(-1.5..1.5),
                    rng.random_range(-1.5..1.5),
                    rng.random_range(-1.0..1.0),
                );
                let r = rng.random_range(0.0008..0.0011);
                w.add_body(BodyBuilder::sphere(r).position(c).velocity(v))
                    .unwrap();
            }
        }
    }
    w.set_periodic(
        PeriodicDomain::open()
            .with_x(0.0, side)
            .unwrap()
            .with_y(0.0, side)
            .unwrap(),
    );
    let p = Params::new(
        1.0e-6,
        ContactModel::Linear(LinearSpringDashpot::hooke(1.0).unwrap()),
    )
    .unwrap()
    .with_gravity(Vector3::new(0.0, 0.0, -9.81))
    .unwrap()
    .with_skin(1.0e-4)
    .unwrap()
    .with_spatial_sort(sort);
    (w, p)
}

#[test]
fn a_body_crossing_the_face_is_wrapped_and_triggers_no_rebuild() {
    let mut w = World::new(material());
    let l = 0.01;
    for x in [l - 1.0e-4, 0.5 * l] {
        w.add_body(
            BodyBuilder::sphere(R)
                .position(Point3::new(x, 0.0, 0.0))
                .velocity(Vector3::new(1.0, 0.0, 0.0)),
        )
        .unwrap();
    }
    w.set_periodic(periodic_x(0.0, l));
    // 200 steps of 1 µm: 0.2 mm, below half the 1 mm skin, across the face x = L.
    let p = hertz(1.0e-6, 1.0e-3);
    for _ in 0..200 {
        step(&p, &mut w).unwrap();
    }
    let x = w.bodies().position(0).x;
    // x₀ + vt − L = −1e-4 + 2e-4, up to the rounding of 200 additions at the size of
    // L (≤ ulp(L)/2 ≈ 8.7e-19 m each): 1.7e-16 m.
    assert!((x - 1.0e-4).abs() < 1.8e-16, "{x}");
    assert!((0.0..l).contains(&x));
    assert_eq!(w.list_builds(), 1, "a wrap is not a displacement");
}

#[test]
fn positions_outside_the_box_are_wrapped_at_the_first_build() {
    let mut w = World::new(material());
    w.add_body(BodyBuilder::sphere(R).position(Point3::new(0.025, 0.0, 0.0)))
        .unwrap();
    w.add_body(BodyBuilder::sphere(R).position(Point3::new(-0.0095, 0.0, 0.0)))
        .unwrap();
    w.set_periodic(periodic_x(0.0, 0.01));
    step(&hertz(1.0e-6, 0.0), &mut w).unwrap();
    let b = w.bodies();
    // 0.025 − 2·0.01 and −0.0095 + 0.01, to round-off.
    assert!((b.position(0).x - 0.005).abs() < 1e-17);
    assert!((b.position(1).x - 0.0005).abs() < 1e-17);
}

#[test]
fn a_period_shorter_than_twice_the_search_cutoff_is_refused() {
    // Cutoff 2R + skin = 2.1 mm: a period of 4.1 mm is below 2 × 2.1 mm = 4.2 mm.
    let mut w = World::new(material());
    w.add_body(BodyBuilder::sphere(R).position(Point3::new(0.001, 0.0, 0.0)))
        .unwrap();
    w.add_body(BodyBuilder::sphere(R).position(Point3::new(0.003, 0.0, 0.0)))
        .unwrap();
    w.set_periodic(periodic_x(0.0, 0.0041));
    let e = step(&hertz(1.0e-6, 1.0e-4), &mut w).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("periodic.x.length") && msg.contains("0.0041"),
        "{msg}"
    );
    // Without the skin the cutoff is 2 mm and 4.1 mm is enough.
    step(&hertz(1.0e-6, 0.0), &mut w).unwrap();
    // A bond formation gap counts too: 2R + g_s = 2.1 mm again.
    let bonded = hertz(1.0e-6, 0.0).with_bond_hooks(
        dem_core::bond::BondHooks::fixed(
            BondProperties {
                normal_stiffness: 1.0e11,
                shear_stiffness: 4.0e10,
                radius: R,
                tensile_strength: 1.0e6,
                cohesion: 2.0e6,
                friction_angle: 0.5,
                moment_factor: 1.0,
                normal_viscosity: 0.0,
            },
            std::sync::Arc::new(GapRule::new(1.0e-4).unwrap()),
        )
        .unwrap(),
    );
    let e = w.bond_touching(&bonded).unwrap_err();
    assert!(e.to_string().contains("periodic.x.length"), "{e}");
}

#[test]
fn gravity_along_a_periodic_axis_is_refused_and_vertical_gravity_is_not() {
    let mut w = World::new(material());
    w.add_body(BodyBuilder::sphere(R).position(Point3::new(0.001, 0.001, 0.0)))
        .unwrap();
    w.set_periodic(PeriodicDomain::open().with_y(0.0, 0.01).unwrap());
    let p = hertz(1.0e-6, 0.0)
        .with_gravity(Vector3::new(0.0, -1.0, -9.81))
        .unwrap();
    let e = step(&p, &mut w).unwrap_err();
    assert!(e.to_string().contains("params.gravity"), "{e}");
    // Along x (not periodic here) and z it is accepted.
    let p = hertz(1.0e-6, 0.0)
        .with_gravity(Vector3::new(1.0, 0.0, -9.81))
        .unwrap();
    step(&p, &mut w).unwrap();
}

#[test]
fn a_pair_touching_across_the_face_is_listed_bonded_and_drawn_short() {
    let l = 0.01;
    // Centres 0.3R + 1.6R = 1.9R apart through the face x = 0: overlapping by 0.1R.
    // The twin is the same pair in an open domain, body 1 at its image −1.6R.
    let pair = |x1: f64| {
        let mut w = World::new(material());
        w.add_body(BodyBuilder::sphere(R).position(Point3::new(0.3 * R, 0.0, 0.0)))
            .unwrap();
        w.add_body(BodyBuilder::sphere(R).position(Point3::new(x1, 0.0, 0.0)))
            .unwrap();
        w
    };
    let mut w = pair(l - 1.6 * R);
    w.set_periodic(periodic_x(0.0, l));
    let mut twin = pair(-1.6 * R);
    let p = hertz(1.0e-7, 0.0).with_bond_hooks(
        dem_core::bond::BondHooks::fixed(
            BondProperties {
                normal_stiffness: 1.0e11,
                shear_stiffness: 4.0e10,
                radius: R,
                tensile_strength: 1.0e6,
                cohesion: 2.0e6,
                friction_angle: 0.5,
                moment_factor: 1.0,
                normal_viscosity: 0.0,
            },
            std::sync::Arc::new(GapRule::new(1.0e-6).unwrap()),
        )
        .unwrap(),
    );
    assert_eq!(w.bond_touching(&p).unwrap(), 1);
    assert_eq!(twin.bond_touching(&p).unwrap(), 1);
    step(&p, &mut w).unwrap();
    step(&p, &mut twin).unwrap();
    assert_eq!(w.contacts().len(), 1);
    let (s, t) = (w.contacts().state(0), twin.contacts().state(0));
    // The twin's overlap and force, to the round-off of positions of size L (a few
    // ulp(L) ≈ 1.7e-18 m against an overlap of 1e-4 m).
    assert!(
        (s.overlap - t.overlap).abs() < 1e-16,
        "{} {}",
        s.overlap,
        t.overlap
    );
    // One step of motion: the contact force (≈ 0.16 N on 1e-5 kg) moves each body by
    // (F/m)Δt²/2 ≈ 8e-11 m.
    assert!((s.overlap - 0.1 * R).abs() < 1e-9, "{}", s.overlap);
    // Hertz force ∝ δ^{3/2}: a relative overlap error of 1e-12 is 1.5e-12 in force.
    assert!((s.force - t.force).norm() < 1e-10 * t.force.norm());
    // Body 0 (at x = 0.3R) is pushed towards +x, away from its image neighbour at −1.6R.
    assert!(w.bodies().force(0).x > 0.0);
    assert!(w.bodies().force(1).x < 0.0);
    // The contact line runs from x_i = 0.3R to its partner's image at −1.6R, not
    // across the box.
    let doc = vtk::contacts_vtu(&w);
    let points = doc
        .split("<Points>")
        .nth(1)
        .and_then(|t| t.split("</Points>").next())
        .unwrap();
    let xs: Vec<f64> = points
        .lines()
        .filter_map(|l| l.split_whitespace().next()?.parse().ok())
        .collect();
    assert_eq!(xs.len(), 2, "{points}");
    assert!((xs[0] - xs[1]).abs() < 2.0 * R, "{xs:?}");
}

#[test]
fn a_periodic_gas_is_bitwise_identical_on_one_and_two_threads() {
    for sort in [0, 1] {
        let run = |threads| {
            on_threads(threads, || {
                let (mut w, p) = gas(11, sort);
                for _ in 0..600 {
                    step(&p, &mut w).unwrap();
                }
                w
            })
        };
        let (a, b) = (run(1), run(2));
        assert_eq!(bits(&a), bits(&b), "spatial sort {sort}");
        assert!(
            a.bodies()
                .positions()
                .iter()
                .all(|x| (0.0..0.015).contains(&x.x) && (0.0..0.015).contains(&x.y))
        );
    }
}

#[test]
fn a_periodic_restart_continues_bitwise_identically() {
    let (mut w, p) = gas(5, 0);
    for _ in 0..400 {
        step(&p, &mut w).unwrap();
    }
    let bytes = checkpoint::to_bytes(&w).unwrap();
    let mut r = checkpoint::from_bytes(&bytes, "mem").unwrap();
    assert_eq!(r.periodic(), w.periodic());
    for _ in 0..400 {
        step(&p, &mut w).unwrap();
        step(&p, &mut r).unwrap();
    }
    assert_eq!(bits(&w), bits(&r));
    assert_eq!(w.list_builds(), r.list_builds());
}

fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

#[test]
fn a_checkpoint_without_the_periodic_field_loads_as_an_open_domain() {
    let (w, _) = gas(3, 0);
    let bytes = checkpoint::to_json_bytes(&w).unwrap();
    let body = bytes.splitn(4, |&b| b == b'\n').nth(3).unwrap();
    let mut json: serde_json::Value = serde_json::from_slice(body).unwrap();
    assert!(json.as_object_mut().unwrap().remove("periodic").is_some());
    let json = serde_json::to_vec(&json).unwrap();
    let mut old = format!(
        "dem-core checkpoint 1\nlength {}\nfnv1a64 {:016x}\n",
        json.len(),
        fnv1a64(&json)
    )
    .into_bytes();
    old.extend_from_slice(&json);
    let r = checkpoint::from_bytes(&old, "old").unwrap();
    assert!(!r.periodic().is_periodic());
    assert_eq!(r.bodies().len(), w.bodies().len());
}

/// Spheres resting near the face `x = 0` of a slab periodic in `x` over 0.1 m, pressed
/// by a drum whose centre sits near the other face (`x = 0.099`): the drum reaches over
/// the face and must act on the spheres through their images. `shift` moves the
/// spheres by a period in an open twin of the scene, where the drum meets them as
/// they are.
fn drum_over_the_face(periodic: bool) -> World {
    let mut w = World::new(material());
    let shift = if periodic { 0.0 } else { 0.1 };
    w.add_wall(WallKind::Plane(
        PlaneWall::new(Point3::origin(), Vector3::z(), 0).unwrap(),
    ))
    .unwrap();
    for x in [0.0005, 0.0028, 0.0051] {
        w.add_body(BodyBuilder::sphere(R).position(Point3::new(x + shift, 0.0, R)))
            .unwrap();
    }
    let drum = dem_core::wall::CylinderWall::new(
        Point3::new(0.099, 0.0, 2.0 * R + 0.01 - 1.0e-4),
        Vector3::y(),
        0.01,
        0.01,
        0,
    )
    .unwrap()
    .with_velocity(Vector3::new(0.05, 0.0, 0.0))
    .unwrap()
    .with_spin(-5.0)
    .unwrap();
    w.add_wall(WallKind::Cylinder(drum)).unwrap();
    if periodic {
        w.set_periodic(periodic_x(0.0, 0.1));
    }
    w
}

#[test]
fn a_drum_near_one_periodic_face_presses_the_bodies_near_the_other() {
    let p = Params::new(
        1.0e-6,
        ContactModel::Linear(LinearSpringDashpot::hooke(1.0).unwrap()),
    )
    .unwrap()
    .with_gravity(Vector3::new(0.0, 0.0, -9.81))
    .unwrap()
    .with_skin(2.0e-4)
    .unwrap();
    let (mut a, mut b) = (drum_over_the_face(true), drum_over_the_face(false));
    let mut touched = 0;
    for _ in 0..3000 {
        step(&p, &mut a).unwrap();
        step(&p, &mut b).unwrap();
        let drum = |w: &World| {
            let l = w.wall_contacts();
            (0..l.len())
                .filter(|&c| l.pair(c).1 == 1 && l.state(c).overlap > 0.0)
                .count()
        };
        assert_eq!(drum(&a), drum(&b));
        touched = touched.max(drum(&a));
    }
    assert!(touched >= 1, "the drum must press the spheres ({touched})");
    for i in 0..3 {
        let (fa, fb) = (a.bodies().force(i), b.bodies().force(i));
        // The two runs differ only by the rounding of positions stored a period apart
        // (1e-17 m on 0.1 m), amplified by a stiff contact over 3000 steps: 1e-9 of
        // the weight (the net force is a small residual of weight, floor and drum).
        // Without the images the periodic drum never touches: the forces differ by
        // the whole drum load.
        let weight = a.bodies().mass(i) * 9.81;
        assert!((fa - fb).norm() <= 1e-9 * weight, "{fa:?} vs {fb:?}");
        let (xa, xb) = (a.bodies().position(i), b.bodies().position(i));
        assert!((xa.x + 0.1 - xb.x).abs() < 1e-12 && (xa.z - xb.z).abs() < 1e-12);
    }
}

#[test]
fn walls_that_cannot_act_on_images_are_refused_by_name() {
    let p = hertz(1.0e-6, 1.0e-4);
    // A plane facing the periodic axis.
    let mut w = World::new(material());
    w.add_body(BodyBuilder::sphere(R).position(Point3::new(0.05, 0.0, 0.0)))
        .unwrap();
    w.add_wall(WallKind::Plane(
        PlaneWall::new(Point3::origin(), Vector3::x(), 0).unwrap(),
    ))
    .unwrap();
    w.set_periodic(periodic_x(0.0, 0.1));
    match step(&p, &mut w) {
        Err(dem_core::DemError::WallAcrossPeriod {
            wall: 0, axis: "x", ..
        }) => {}
        r => panic!("{r:?}"),
    }
    // A drum across the axis wider than half the period (radius 0.06 of 0.1).
    let mut w = World::new(material());
    w.add_body(BodyBuilder::sphere(R).position(Point3::new(0.05, 0.0, 0.0)))
        .unwrap();
    let big =
        dem_core::wall::CylinderWall::new(Point3::new(0.05, 0.0, 0.2), Vector3::y(), 0.06, 0.01, 0)
            .unwrap();
    w.add_wall(WallKind::Cylinder(big)).unwrap();
    w.set_periodic(periodic_x(0.0, 0.1));
    assert!(matches!(
        step(&p, &mut w),
        Err(dem_core::DemError::WallAcrossPeriod { wall: 0, .. })
    ));
    // A drum along the axis spanning the whole period is the same everywhere: accepted.
    let mut w = World::new(material());
    w.add_body(BodyBuilder::sphere(R).position(Point3::new(0.05, 0.0, 0.0)))
        .unwrap();
    let across =
        dem_core::wall::CylinderWall::new(Point3::new(0.05, 0.0, 0.2), Vector3::x(), 0.06, 0.1, 0)
            .unwrap();
    w.add_wall(WallKind::Cylinder(across)).unwrap();
    w.set_periodic(periodic_x(0.0, 0.1));
    step(&p, &mut w).unwrap();
}
