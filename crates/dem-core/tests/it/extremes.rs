//! Extremes: critical steps, non-finite detection, stiffness ratio 10⁶, overlaps near
//! zero, resting contacts, invalid input.

use crate::scenes::add_box;
use dem_core::na::{Point3, Vector3};
use dem_core::{
    BodyBuilder, ContactModel, DemError, HertzMindlin, LinearSpringDashpot, Material,
    MaterialTable, Params, PlaneWall, TimeStepPolicy, WallKind, Warning, World, step,
};

const K: f64 = 1.0e5;

/// Two equal spheres (m each), pressed together by 1 % of R, no gravity, linear law.
fn pressed_pair() -> (World, f64) {
    let mat = Material::new(1.0e9, 0.3, 2500.0).unwrap();
    let mut w = World::new(MaterialTable::new(vec![mat]).unwrap());
    let r = 0.01;
    for s in [-1.0, 1.0] {
        w.add_body(BodyBuilder::sphere(r).position(Point3::new(s * 0.99 * r, 0.0, 0.0)))
            .unwrap();
    }
    let m = w.bodies().mass(0);
    // Undamped pair: ω = √(k/m*), m* = m/2; central-difference limit Δt_c = 2/ω.
    (w, 2.0 / (K / (0.5 * m)).sqrt())
}

fn linear() -> ContactModel {
    ContactModel::Linear(LinearSpringDashpot::fixed(K, K).unwrap())
}

fn pair_energy(w: &World, p: &Params) -> f64 {
    let e = w.energy(p);
    e.kinetic_translational + e.elastic
}

#[test]
fn critical_step_is_the_central_difference_limit() {
    let (mut w, dt_c) = pressed_pair();
    let p = Params::new(1e-9, linear()).unwrap();
    step(&p, &mut w).unwrap();
    let (crit, what) = w.critical_timestep(&p).unwrap();
    assert!((crit - dt_c).abs() < 1e-12 * dt_c, "{crit} vs {dt_c}");
    assert!(
        what.contains("linear spring-dashpot contacts of body 0"),
        "{what}"
    );
    assert!((w.estimate_critical_timestep(&p) - dt_c).abs() < 1e-12 * dt_c);
}

#[test]
fn just_under_critical_is_stable_just_over_is_refused_or_grows() {
    let (w0, dt_c) = pressed_pair();
    // 0.98 Δt_c: the discrete oscillator is stable; its energy stays bounded (the
    // modified energy of Verlet differs from the true one by O((ωΔt)²), under 2×).
    let mut w = w0.clone();
    let p = Params::new(0.98 * dt_c, linear()).unwrap();
    step(&p, &mut w).unwrap();
    let e0 = pair_energy(&w, &p);
    let mut worst: f64 = 0.0;
    for _ in 0..20_000 {
        step(&p, &mut w).unwrap();
        worst = worst.max(pair_energy(&w, &p));
    }
    assert!(worst < 50.0 * e0, "energy grew to {worst} from {e0}");

    // 1.02 Δt_c, default policy: refused by name before any step is taken.
    let mut w = w0.clone();
    let p = Params::new(1.02 * dt_c, linear()).unwrap();
    match step(&p, &mut w) {
        Err(DemError::TimeStepAboveCritical {
            dt,
            critical,
            limit,
        }) => {
            assert_eq!(dt, 1.02 * dt_c);
            assert!((critical - dt_c).abs() < 1e-12 * dt_c);
            assert!(limit.contains("linear spring-dashpot"), "{limit}");
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
    assert_eq!(w.steps(), 0);

    // Over critical with the warn policy: a sphere squeezed between two planes stays
    // in contact with both, so its frequency is √(2k/m) and Δt_c = 2/√(2k/m); the
    // per-body bound gives exactly that. Started 1e-12 m off centre, at 1.02 Δt_c the
    // offset grows by |λ| ≈ 1.49 per step (ωΔt = 2.04): over 30 steps far beyond 1e3×.
    let (mut w, m) = squeezed(0.99, 1e-12);
    let dt_c = 2.0 / (2.0 * K / m).sqrt();
    let probe = Params::new(1e-9, linear()).unwrap();
    step(&probe, &mut w).unwrap();
    let (crit, what) = w.critical_timestep(&probe).unwrap();
    assert!((crit - dt_c).abs() < 1e-12 * dt_c, "{crit} vs {dt_c}");
    assert!(what.contains("body 42 (2 listed)"), "{what}");
    let centre = 0.99 * 0.01;
    let (mut w, _) = squeezed(0.99, 1e-12);
    let p = Params::new(1.02 * dt_c, linear())
        .unwrap()
        .with_policy(TimeStepPolicy::Warn);
    for _ in 0..30 {
        step(&p, &mut w).unwrap();
    }
    assert!(matches!(
        w.warnings(),
        [Warning::TimeStepAboveCritical { .. }]
    ));
    let off = (w.bodies().position(0).z - centre).abs();
    assert!(off > 1e-9, "offset only {off}");
    // Just under it the offset stays bounded: the stable Verlet oscillator's amplitude
    // exceeds the true one by at most 1/√(1 − (ωΔt/2)²) ≈ 5 at ωΔt = 1.96; 20x allows
    // for the starting phase.
    let (mut w, _) = squeezed(0.99, 1e-9);
    let p = Params::new(0.98 * dt_c, linear()).unwrap();
    for _ in 0..20_000 {
        step(&p, &mut w).unwrap();
        let off = (w.bodies().position(0).z - centre).abs();
        assert!(off < 20.0 * 1e-9, "offset {off}");
    }
}

/// A sphere (id 42) between two planes 2·`gap`·R apart, overlapping both, `offset` m
/// above the centre; returns the world and the sphere's mass.
fn squeezed(gap: f64, offset: f64) -> (World, f64) {
    let mat = Material::new(1.0e9, 0.3, 2500.0).unwrap();
    let mut w = World::new(MaterialTable::new(vec![mat]).unwrap());
    let r = 0.01;
    for (z, n) in [(0.0, Vector3::z()), (2.0 * gap * r, -Vector3::z())] {
        w.add_wall(WallKind::Plane(
            PlaneWall::new(Point3::new(0.0, 0.0, z), n, 0).unwrap(),
        ))
        .unwrap();
    }
    w.add_body(
        BodyBuilder::sphere(r)
            .position(Point3::new(0.0, 0.0, gap * r + offset))
            .id(42),
    )
    .unwrap();
    let m = w.bodies().mass(0);
    (w, m)
}

#[test]
fn runaway_motion_stops_with_an_error_naming_body_and_step() {
    // A sphere squeezed between two planes (always in contact) at twice the critical
    // step under the warn policy: the velocity grows geometrically until it overflows,
    // and the run must stop with a NonFinite error, never carry on with NaN.
    let (mut w, _) = squeezed(0.95, 1e-6);
    let r = 0.01;
    let probe = Params::new(1.0, linear()).unwrap();
    let dt = 2.0 * w.estimate_critical_timestep(&probe);
    let p = Params::new(dt, linear())
        .unwrap()
        .with_policy(TimeStepPolicy::Warn)
        .with_skin(0.5 * r)
        .unwrap();
    let mut err = None;
    for _ in 0..100_000 {
        if let Err(e) = step(&p, &mut w) {
            err = Some(e);
            break;
        }
    }
    match err {
        Some(DemError::NonFinite { body, step, .. }) => {
            assert_eq!(body, 42);
            assert!(step > 0 && step == w.steps() || step == w.steps() + 1);
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
}

#[test]
fn stiffness_ratio_of_a_million_keeps_hertz_and_restitution() {
    // A soft sphere (E = 1e5 Pa) hits a stiff one (E = 1e11 Pa) head-on: E* follows
    // the mixing rule and the overlap follows Hertz with that E*, within 1 %.
    let soft = Material::new(1.0e5, 0.3, 1000.0).unwrap();
    let hard = Material::new(1.0e11, 0.3, 1000.0).unwrap();
    let mut w = World::new(MaterialTable::new(vec![soft, hard]).unwrap());
    let r = 0.01;
    let v = 0.1;
    w.add_body(
        BodyBuilder::sphere(r)
            .position(Point3::new(-r, 0.0, 0.0))
            .velocity(Vector3::new(v, 0.0, 0.0)),
    )
    .unwrap();
    w.add_body(
        BodyBuilder::sphere(r)
            .position(Point3::new(r, 0.0, 0.0))
            .velocity(Vector3::new(-v, 0.0, 0.0))
            .material(1),
    )
    .unwrap();
    let model = ContactModel::HertzMindlin(HertzMindlin::new());
    let probe = Params::new(1.0, model).unwrap();
    // The Rayleigh step of the stiff body governs; the contact is slow and soft.
    let dt = 0.5 * w.estimate_critical_timestep(&probe);
    let p = Params::new(dt, model).unwrap();
    let m = w.bodies().mass(0);
    let e_star = 1.0 / ((1.0 - 0.09) / 1.0e5 + (1.0 - 0.09) / 1.0e11);
    let d_max = (15.0 * 0.5 * m * (2.0 * v).powi(2) / (16.0 * e_star * (0.5 * r).sqrt())).powf(0.4);
    let t_c = 2.94 * d_max / (2.0 * v);
    let mut max_overlap: f64 = 0.0;
    while w.time() < 3.0 * t_c {
        step(&p, &mut w).unwrap();
        if !w.contacts().is_empty() {
            max_overlap = max_overlap.max(w.contacts().state(0).overlap);
        }
    }
    assert!(
        (max_overlap - d_max).abs() < 0.01 * d_max,
        "{max_overlap} vs {d_max}"
    );
    let out = w.bodies().velocity(1).x - w.bodies().velocity(0).x;
    assert!(
        (out - 2.0 * v).abs() < 0.01 * 2.0 * v,
        "separation speed {out}"
    );
}

#[test]
fn overlaps_near_zero_give_finite_hertz_forces() {
    // Overlaps from 1e-15 R up: F = (4/3)E*√R* δ^{3/2} with no NaN from √δ or δ^{1/4}.
    // Elastic (e = 1) so that the force is the Hertz force of the overlap it reports.
    for &(frac, e) in &[
        (1e-15, 1.0),
        (1e-12, 1.0),
        (1e-9, 1.0),
        (1e-6, 1.0),
        (1e-15, 0.3),
    ] {
        let mat = Material::new(1.0e9, 0.25, 2000.0)
            .unwrap()
            .with_restitution(e)
            .unwrap()
            .with_friction(0.5)
            .unwrap();
        let mut w = World::new(MaterialTable::new(vec![mat]).unwrap());
        let r = 0.01;
        let d = 2.0 * r * (1.0 - frac);
        w.add_body(BodyBuilder::sphere(r).position(Point3::origin()))
            .unwrap();
        w.add_body(
            BodyBuilder::sphere(r)
                .position(Point3::new(d, 0.0, 0.0))
                .velocity(Vector3::new(0.0, 1e-3, 0.0)),
        )
        .unwrap();
        let p = Params::new(1e-9, ContactModel::HertzMindlin(HertzMindlin::new())).unwrap();
        for _ in 0..3 {
            step(&p, &mut w).unwrap();
        }
        let f = w.bodies().force(1);
        assert!(f.iter().all(|x| x.is_finite()), "frac {frac}: {f:?}");
        let s = w.contacts().state(0);
        assert!(s.overlap > 0.0, "frac {frac}: contact lost");
        if e == 1.0 {
            let e_star = 1.0e9 / (2.0 * (1.0 - 0.0625));
            let hertz = 4.0 / 3.0 * e_star * (0.5 * r).sqrt() * s.overlap.powf(1.5);
            // Same formula, different evaluation order: a few ulps.
            assert!(
                (s.normal_force - hertz).abs() <= 1e-12 * hertz,
                "frac {frac}: {} vs {hertz}",
                s.normal_force
            );
        }
    }
}

#[test]
fn spheres_at_rest_in_contact_do_not_creep() {
    // A column of three spheres resting on a floor under gravity, started at their
    // exact static overlaps (linear law: δ_k = W_k/k_n, W_k the weight above contact k).
    // By symmetry no lateral force exists; the column must stay put: lateral positions
    // exactly 0 (bitwise) and vertical ones within 1e-12 m of equilibrium.
    let mat = Material::new(1.0e9, 0.3, 2500.0)
        .unwrap()
        .with_restitution(0.5)
        .unwrap()
        .with_friction(0.5)
        .unwrap();
    let mut w = World::new(MaterialTable::new(vec![mat]).unwrap());
    w.add_wall(WallKind::Plane(
        PlaneWall::new(Point3::origin(), Vector3::z(), 0).unwrap(),
    ))
    .unwrap();
    let r = 0.005;
    let m = 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let g = 9.81;
    let mut z = r - 3.0 * m * g / K;
    let mut zs = vec![z];
    for k in 1..3 {
        z += 2.0 * r - (3 - k) as f64 * m * g / K;
        zs.push(z);
    }
    for &z in &zs {
        w.add_body(BodyBuilder::sphere(r).position(Point3::new(0.0, 0.0, z)))
            .unwrap();
    }
    let p = Params::new(1e-5, linear())
        .unwrap()
        .with_gravity(Vector3::new(0.0, 0.0, -g))
        .unwrap()
        .with_skin(0.0005)
        .unwrap();
    for _ in 0..20_000 {
        step(&p, &mut w).unwrap();
    }
    for (i, &z0) in zs.iter().enumerate() {
        let x = w.bodies().position(i);
        assert_eq!((x.x, x.y), (0.0, 0.0));
        assert!((x.z - z0).abs() < 1e-12, "body {i} moved {}", x.z - z0);
        assert!(w.bodies().velocity(i).norm() < 1e-9);
    }
}

#[test]
fn invalid_inputs_are_refused_by_name() {
    let mat = Material::new(1.0e9, 0.3, 2500.0).unwrap();
    let mut w = World::new(MaterialTable::new(vec![mat]).unwrap());
    let e = w
        .add_body(BodyBuilder::sphere(-1.0))
        .unwrap_err()
        .to_string();
    assert!(e.contains("body.radius"), "{e}");
    let e = w
        .add_body(BodyBuilder::sphere(1.0).velocity(Vector3::new(f64::NAN, 0.0, 0.0)))
        .unwrap_err()
        .to_string();
    assert!(e.contains("body.velocity"), "{e}");
    let e = w
        .add_body(BodyBuilder::sphere(1.0).material(3))
        .unwrap_err()
        .to_string();
    assert!(e.contains("material id 3"), "{e}");
    w.add_body(BodyBuilder::sphere(1.0).id(5)).unwrap();
    assert!(matches!(
        w.add_body(BodyBuilder::sphere(1.0).id(5)),
        Err(DemError::DuplicateId { id: 5 })
    ));
    assert!(Params::new(0.0, linear()).is_err());
    assert!(
        PlaneWall::new(Point3::origin(), Vector3::zeros(), 0).is_err(),
        "a zero normal must be refused"
    );
    assert!(w.set_mass_scale(0.0).is_err());
    assert!(dem_core::Damping::new(1.0, 0.0).is_err());
    let _ = add_box;
}

#[test]
fn reserved_ids_and_indices_past_the_end_are_named_errors() {
    use dem_core::clump::ClumpBuilder;
    let (mut w, _) = pressed_pair();
    // id u64::MAX used to overflow computing the next free id (`id + 1`)
    let e = w
        .add_body(BodyBuilder::sphere(0.01).id(u64::MAX))
        .unwrap_err();
    assert!(
        matches!(e, DemError::ReservedId { what: "body", id } if id == u64::MAX),
        "{e}"
    );
    assert!(e.to_string().contains("18446744073709551615"), "{e}");
    // the largest storable id is accepted; the automatic id after it would be the
    // reserved one and is refused by name, not wrapped to 0
    w.add_body(
        BodyBuilder::sphere(0.01)
            .id(u64::MAX - 1)
            .position(Point3::new(1.0, 0.0, 0.0)),
    )
    .unwrap();
    let e = w
        .add_body(BodyBuilder::sphere(0.01).position(Point3::new(2.0, 0.0, 0.0)))
        .unwrap_err();
    assert!(matches!(e, DemError::ReservedId { .. }), "{e}");
    let shape = w.add_clump_template(&crate::scenes::square()).unwrap();
    let e = w
        .add_clump(
            ClumpBuilder::new(shape)
                .id(u64::MAX)
                .position(Point3::new(5.0, 0.0, 0.0)),
        )
        .unwrap_err();
    assert!(
        matches!(e, DemError::ReservedId { what: "clump", .. }),
        "{e}"
    );
    // checked accessors: the body set and the wall set
    let b = w.bodies();
    assert_eq!(b.get(3), None);
    let s = b.get(1).unwrap();
    assert_eq!(
        (s.id, s.position, s.radius),
        (b.id(1), b.position(1), b.radius(1))
    );
    let e = w
        .bodies_mut()
        .set_velocity(7, Vector3::zeros())
        .unwrap_err();
    assert!(
        e.to_string()
            .contains("body index 7 out of range: the set holds 3"),
        "{e}"
    );
    assert!(
        w.bodies_mut()
            .set_angular_velocity(3, Vector3::zeros())
            .is_err()
    );
    w.add_wall(WallKind::Plane(
        PlaneWall::new(Point3::origin(), Vector3::z(), 0).unwrap(),
    ))
    .unwrap();
    assert!(w.walls().try_get(0).is_ok());
    let e = w.walls().try_get(1).unwrap_err();
    assert!(
        e.to_string()
            .contains("wall index 1 out of range: the set holds 1"),
        "{e}"
    );
}
