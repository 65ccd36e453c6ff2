//! Clumps in the engine: a free asymmetric rotor through `step`, a collision of two
//! clumps with several pebble contacts at once, a clump coming to rest on a plane,
//! elastic clumps in a box, thread and restart identity, validation.

use crate::scenes::{add_box, on_threads, square};
use dem_core::clump::{ClumpBuilder, ClumpTemplate};
use dem_core::io::checkpoint;
use dem_core::na::{Point3, UnitQuaternion, Vector3};
use dem_core::{
    ContactModel, Damping, DemError, LinearSpringDashpot, Material, MaterialTable, Params, World,
    step,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const RHO: f64 = 2650.0;

fn materials(e: f64, mu: f64) -> MaterialTable {
    let m = Material::new(1.0e7, 0.3, RHO)
        .unwrap()
        .with_restitution(e)
        .unwrap()
        .with_friction(mu)
        .unwrap();
    MaterialTable::new(vec![m]).unwrap()
}

fn hooke() -> ContactModel {
    ContactModel::Linear(LinearSpringDashpot::hooke(1.0).unwrap())
}

/// Three overlapping pebbles off any symmetry: `I₁ < I₂ < I₃`, all distinct.
fn asymmetric() -> ClumpTemplate {
    ClumpTemplate::from_spheres(
        &[
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(0.012, 0.0, 0.0),
            Point3::new(0.0, 0.009, 0.002),
        ],
        &[0.010, 0.008, 0.006],
    )
    .unwrap()
}

/// Total linear momentum `Σ M v` and angular momentum about the origin
/// `Σ (x × M v + L)` of the clumps.
fn momenta(w: &World) -> (Vector3<f64>, Vector3<f64>) {
    let c = w.clumps();
    let mut p = Vector3::zeros();
    let mut l = Vector3::zeros();
    for k in 0..c.len() {
        let mv = c.velocity(k) * c.mass(k);
        p += mv;
        l += c.position(k).coords.cross(&mv) + c.angular_momentum(k);
    }
    (p, l)
}

pub fn clump_bits(w: &World) -> Vec<u64> {
    let c = w.clumps();
    let mut out = crate::scenes::bits(w);
    for k in 0..c.len() {
        let r = c.rotor(k);
        for v in [
            c.position(k).coords,
            c.velocity(k),
            r.body_momentum,
            c.force(k),
            c.torque(k),
        ] {
            out.extend(v.iter().map(|x| x.to_bits()));
        }
        out.extend(r.orientation.coords.iter().map(|x| x.to_bits()));
    }
    out
}

#[test]
fn torque_free_asymmetric_clump_keeps_momentum_and_energy_through_step() {
    let mut w = World::new(materials(0.5, 0.5));
    let shape = w.add_clump_template(&asymmetric()).unwrap();
    let v0 = Vector3::new(0.1, -0.05, 0.02);
    let x0 = Point3::new(0.3, 0.2, 0.1);
    w.add_clump(
        ClumpBuilder::new(shape)
            .position(x0)
            .velocity(v0)
            .angular_velocity(Vector3::new(3.0, 0.4, 4.0)),
    )
    .unwrap();
    let moments = w.clumps().rotor(0).moments.get();
    assert!(moments.x < moments.y && moments.y < moments.z, "{moments}");
    let p = Params::new(1.0e-4, hooke()).unwrap();
    let (l0, e0) = (w.clumps().angular_momentum(0), w.energy(&p).total());
    let q0 = w.clumps().rotor(0).orientation;
    let n = 100_000;
    for _ in 0..n {
        step(&p, &mut w).unwrap();
    }
    let c = w.clumps();
    let l = c.angular_momentum(0);
    // The required drift bound over 1e5 steps; the splitting keeps L to rounding and
    // T with a bounded O(dt²) error (|ω|dt = 5e-4 here).
    assert!((l - l0).norm() / l0.norm() < 1e-4, "{l} vs {l0}");
    let e = w.energy(&p).total();
    assert!((e - e0).abs() / e0 < 1e-4, "{e} vs {e0}");
    // The body did turn: more than 90° from its start.
    assert!(c.rotor(0).orientation.angle_to(&q0) > 1.5);
    // Free flight: x = x0 + v0 t, exact up to rounding of 1e5 additions.
    let t = n as f64 * 1.0e-4;
    assert!((c.position(0) - (x0 + v0 * t)).norm() < 1e-12 * n as f64);
    // Pebbles sit at x_c + q·p_k with the rigid-body velocity.
    let b = w.bodies();
    let (xc, vc, om) = (c.position(0), c.velocity(0), c.angular_velocity(0));
    let unit = c.shapes()[0].principal();
    for (k, &i) in c.pebbles(0).iter().enumerate() {
        let i = i as usize;
        let r = c.rotor(0).orientation * unit.template.pebbles()[k].centre.coords;
        assert!((b.position(i) - (xc + r)).norm() < 1e-15);
        assert!((b.velocity(i) - (vc + om.cross(&r))).norm() < 1e-14);
        assert_eq!(b.clump_of(i), Some(0));
    }
}

/// Clump A at the origin, B above it turned 10° about `z` and shifted, flying at each
/// other face to face; returns the world and its parameters (dt at 10 % of the
/// estimated critical step).
fn colliding_pair(e: f64, mu: f64) -> (World, Params) {
    let mut w = World::new(materials(e, mu));
    let shape = w.add_clump_template(&square()).unwrap();
    w.add_clump(
        ClumpBuilder::new(shape)
            .velocity(Vector3::new(0.0, 0.0, 0.5))
            .angular_velocity(Vector3::new(0.0, 0.0, -1.0)),
    )
    .unwrap();
    w.add_clump(
        ClumpBuilder::new(shape)
            .position(Point3::new(0.002, 0.001, 0.0205))
            .orientation(UnitQuaternion::from_euler_angles(0.0, 0.0, 0.17))
            .velocity(Vector3::new(0.05, 0.0, -1.0))
            .angular_velocity(Vector3::new(0.0, 0.0, 2.0)),
    )
    .unwrap();
    let p = Params::new(1.0, hooke()).unwrap();
    let dt = 0.1 * w.estimate_critical_timestep(&p);
    (w, p.with_dt(dt).unwrap())
}

#[test]
fn two_clumps_colliding_conserve_linear_and_angular_momentum() {
    let (mut w, p) = colliding_pair(0.5, 0.5);
    let (p0, l0) = momenta(&w);
    let mut most = 0;
    let mut touched = false;
    for _ in 0..20_000 {
        step(&p, &mut w).unwrap();
        let t = w.contacts().touching();
        most = most.max(t);
        touched |= t > 0;
        if touched && t == 0 {
            break;
        }
    }
    assert!(most >= 4, "only {most} pebble contacts at once");
    assert_eq!(w.contacts().touching(), 0, "the clumps did not separate");
    let (p1, l1) = momenta(&w);
    // Round-off: pair forces are equal and opposite at one point, the rotor keeps L to
    // rounding; a few thousand steps of 1e-16 relative errors stay below 1e-12 of the
    // momentum scale M|v| (and M|v|·size for L).
    let m = w.clumps().mass(0);
    let scale = m * 1.0;
    assert!((p1 - p0).norm() < 1e-12 * scale, "{p1} vs {p0}");
    assert!((l1 - l0).norm() < 1e-12 * scale * 0.02, "{l1} vs {l0}");
    // The collision did something: B bounced back up.
    assert!(w.clumps().velocity(1).z > 0.0);
}

/// Four pebbles of different sizes on a tetrahedron: it rests on three of them.
fn tetrahedron() -> ClumpTemplate {
    ClumpTemplate::from_spheres(
        &[
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(0.014, 0.0, 0.0),
            Point3::new(0.006, 0.012, 0.0),
            Point3::new(0.006, 0.005, 0.011),
        ],
        &[0.009, 0.008, 0.0075, 0.007],
    )
    .unwrap()
}

#[test]
fn clump_comes_to_rest_on_a_plane_with_wall_force_mg() {
    let mut w = World::new(materials(0.3, 0.5));
    add_box(&mut w, 1.0);
    let shape = w.add_clump_template(&tetrahedron()).unwrap();
    w.add_clump(
        ClumpBuilder::new(shape)
            .position(Point3::new(0.5, 0.5, 0.03))
            .orientation(UnitQuaternion::from_euler_angles(0.3, -0.2, 0.5))
            .angular_velocity(Vector3::new(2.0, -1.0, 3.0)),
    )
    .unwrap();
    let g = 9.81;
    let p = Params::new(1.0, hooke())
        .unwrap()
        .with_gravity(Vector3::new(0.0, 0.0, -g))
        .unwrap()
        .with_skin(0.001)
        .unwrap()
        .with_damping(Damping::new(0.3, 0.0).unwrap());
    let dt = 0.1 * w.estimate_critical_timestep(&p);
    let p = p.with_dt(dt).unwrap();
    let steps = (1.5 / dt) as usize;
    for _ in 0..steps {
        step(&p, &mut w).unwrap();
    }
    let c = w.clumps();
    let wc = w.wall_contacts();
    let f: Vector3<f64> = (0..wc.len()).map(|k| wc.state(k).force).sum();
    let mg = c.mass(0) * g;
    // Static equilibrium: the floor carries the weight, F_wall = M g. Local damping
    // and the dashpots take the motion to rest exponentially; 1.5 s is many decay
    // times, so the residual M·a is far below 1e-6 of M g.
    assert!((f.z - mg).abs() < 1e-6 * mg, "{} vs {mg}", f.z);
    assert!(f.xy().norm() < 1e-6 * mg, "{f}");
    assert!(
        c.angular_velocity(0).norm() < 1e-6,
        "{}",
        c.angular_velocity(0)
    );
    assert!(c.velocity(0).norm() < 1e-6);
    // It rests on three pebbles.
    assert_eq!(wc.touching(), 3);
}

/// `n` clumps of `template` at random orientations on a jittered lattice of pitch
/// `pitch` from `(pitch, pitch, pitch)`, random velocities up to `speed`.
fn random_clumps(
    w: &mut World,
    template: &ClumpTemplate,
    n: usize,
    pitch: f64,
    speed: f64,
    seed: u64,
) {
    let shape = w.add_clump_template(template).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let per = 3;
    for k in 0..n {
        let (ix, iy, iz) = (k % per, (k / per) % per, k / (per * per));
        let c = Point3::new(
            pitch * (1 + ix) as f64,
            pitch * (1 + iy) as f64,
            pitch * (1 + iz) as f64,
        );
        let q = UnitQuaternion::from_euler_angles(
            rng.random_range(-3.0..3.0),
            rng.random_range(-1.5..1.5),
            rng.random_range(-3.0..3.0),
        );
        let mut r = || rng.random_range(-speed..speed);
        let v = Vector3::new(r(), r(), r());
        let om = Vector3::new(r(), r(), r()) * 100.0;
        w.add_clump(
            ClumpBuilder::new(shape)
                .position(c)
                .orientation(q)
                .velocity(v)
                .angular_velocity(om),
        )
        .unwrap();
    }
}

#[test]
fn elastic_frictionless_clumps_in_a_box_keep_total_energy() {
    let mut w = World::new(materials(1.0, 0.0));
    add_box(&mut w, 0.18);
    // Pitch 0.045 m > twice the bounding radius (0.021 m): no overlap at the start.
    random_clumps(&mut w, &asymmetric(), 18, 0.045, 1.0, 5);
    let p = Params::new(1.0, hooke())
        .unwrap()
        .with_gravity(Vector3::new(0.0, 0.0, -9.81))
        .unwrap()
        .with_skin(0.001)
        .unwrap();
    let dt = 0.05 * w.estimate_critical_timestep(&p);
    let p = p.with_dt(dt).unwrap();
    assert_eq!(w.contacts().touching() + w.wall_contacts().touching(), 0);
    // Elastic (e = 1: no dashpots) and frictionless (no slider): no force dissipates,
    // so the mechanical energy, kinetic + elastic + gravitational, is conserved.
    let mech = |e: &dem_core::Energy| {
        e.kinetic_translational + e.kinetic_rotational + e.elastic + e.gravitational
    };
    let e0 = w.energy(&p);
    let mut worst = 0.0f64;
    let mut touches = 0;
    for _ in 0..20_000 {
        step(&p, &mut w).unwrap();
        let e = w.energy(&p);
        assert_eq!(e.dissipated_damping, 0.0);
        worst = worst.max((mech(&e) - mech(&e0)).abs());
        touches = touches.max(w.contacts().touching() + w.wall_contacts().touching());
    }
    assert!(touches > 5, "only {touches} contacts at once");
    let scale = e0.kinetic_translational + e0.kinetic_rotational;
    // Velocity Verlet on a linear spring has a bounded energy error of order
    // (ω dt)²/8 of the energy in the springs; ω dt ≤ 0.1 at 5 % of the critical
    // step gives 1.25e-3 of the kinetic energy at most, with nothing to accumulate
    // (measured: 1.6e-3, 4.0e-4, 1.0e-4 at 10, 5, 2.5 % — second order).
    assert!(worst < 1.25e-3 * scale, "{worst} of {scale}");
}

pub fn settling_clumps() -> (World, Params) {
    let mut w = World::new(materials(0.5, 0.5));
    add_box(&mut w, 0.1);
    random_clumps(&mut w, &tetrahedron(), 27, 0.03, 0.5, 9);
    let p = Params::new(1.0, hooke())
        .unwrap()
        .with_gravity(Vector3::new(0.0, 0.0, -9.81))
        .unwrap()
        .with_skin(0.001)
        .unwrap()
        .with_spatial_sort(3)
        .with_damping(Damping::new(0.1, 0.5).unwrap());
    let dt = 0.1 * w.estimate_critical_timestep(&p);
    (w, p.with_dt(dt).unwrap())
}

#[test]
fn clump_runs_are_identical_on_one_and_two_threads() {
    let run = |threads| {
        on_threads(threads, || {
            let (mut w, p) = settling_clumps();
            for _ in 0..3000 {
                step(&p, &mut w).unwrap();
            }
            assert!(w.clump_coordination() > 0.5, "{}", w.clump_coordination());
            assert!(w.list_builds() > 3);
            clump_bits(&w)
        })
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn clump_restart_from_checkpoint_continues_bitwise() {
    let (mut w, p) = settling_clumps();
    for _ in 0..1500 {
        step(&p, &mut w).unwrap();
    }
    let dir = std::env::temp_dir().join(format!("dem-core-clump-ckpt-{}", std::process::id()));
    let path = dir.join("run.ckpt");
    checkpoint::save(&path, &w).unwrap();
    for _ in 0..1500 {
        step(&p, &mut w).unwrap();
    }
    let mut r = checkpoint::load(&path).unwrap();
    for _ in 0..1500 {
        step(&p, &mut r).unwrap();
    }
    assert_eq!(clump_bits(&w), clump_bits(&r));
    assert_eq!(w.energy(&p), r.energy(&p));
    assert_eq!(w.list_builds(), r.list_builds());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn pebbles_of_one_clump_never_form_a_contact() {
    let (mut w, p) = settling_clumps();
    for _ in 0..500 {
        step(&p, &mut w).unwrap();
    }
    let b = w.bodies();
    let c = w.contacts();
    assert!(!c.is_empty());
    for k in 0..c.len() {
        let (i, j) = c.pair(k);
        assert_ne!(b.clump_of(i), b.clump_of(j), "pebbles {i}, {j}");
    }
}

#[test]
fn clump_energy_and_mass_follow_the_mass_scale() {
    let mut w = World::new(materials(0.5, 0.5));
    let shape = w.add_clump_template(&asymmetric()).unwrap();
    w.add_clump(
        ClumpBuilder::new(shape)
            .velocity(Vector3::new(1.0, 0.0, 0.0))
            .angular_velocity(Vector3::new(0.0, 2.0, 0.0)),
    )
    .unwrap();
    let p = Params::new(1.0e-4, hooke()).unwrap();
    let e1 = w.energy(&p);
    w.set_mass_scale(4.0).unwrap();
    let e4 = w.energy(&p);
    // Inertial mass and moments scale by s: both kinetic energies by 4 exactly.
    assert_eq!(e4.kinetic_translational, 4.0 * e1.kinetic_translational);
    assert!((e4.kinetic_rotational - 4.0 * e1.kinetic_rotational).abs() < 1e-15);
    // ½Mv² with M = ρ·V of the union.
    let c = w.clumps();
    let m = RHO * c.volume(0);
    assert_eq!(c.mass(0), m);
    assert!((e1.kinetic_translational - 0.5 * m).abs() < 1e-15 * m);
}

#[test]
fn invalid_clumps_are_refused_naming_the_field() {
    let mut w = World::new(materials(0.5, 0.5));
    let shape = w.add_clump_template(&asymmetric()).unwrap();
    let field = |e: DemError| match e {
        DemError::InvalidParameter { field, .. } => field,
        DemError::UnknownMaterial { .. } => "material",
        other => panic!("{other}"),
    };
    assert_eq!(
        field(w.add_clump(ClumpBuilder::new(7)).unwrap_err()),
        "clump.shape"
    );
    let nan = Point3::new(f64::NAN, 0.0, 0.0);
    assert_eq!(
        field(
            w.add_clump(ClumpBuilder::new(shape).position(nan))
                .unwrap_err()
        ),
        "clump.position"
    );
    let inf = Vector3::new(0.0, f64::INFINITY, 0.0);
    assert_eq!(
        field(
            w.add_clump(ClumpBuilder::new(shape).angular_velocity(inf))
                .unwrap_err()
        ),
        "clump.angular_velocity"
    );
    assert_eq!(
        field(
            w.add_clump(ClumpBuilder::new(shape).material(3))
                .unwrap_err()
        ),
        "material"
    );
    w.add_clump(ClumpBuilder::new(shape).id(5)).unwrap();
    assert_eq!(
        field(w.add_clump(ClumpBuilder::new(shape).id(5)).unwrap_err()),
        "clump.id"
    );
    // Nothing was added by the refused builders.
    assert_eq!(w.clumps().len(), 1);
    assert_eq!(w.bodies().len(), 3);
}

#[test]
fn a_non_finite_clump_stops_the_run_naming_the_clump_and_step() {
    let mut w = World::new(materials(0.5, 0.5));
    let shape = w.add_clump_template(&asymmetric()).unwrap();
    w.add_clump(
        ClumpBuilder::new(shape)
            .id(42)
            .velocity(Vector3::new(1e300, 0.0, 0.0)),
    )
    .unwrap();
    let p = Params::new(1.0e10, hooke()).unwrap();
    let mut err = None;
    for _ in 0..10 {
        if let Err(e) = step(&p, &mut w) {
            err = Some(e);
            break;
        }
    }
    match err {
        Some(DemError::ClumpNonFinite { clump, step, .. }) => {
            assert_eq!(clump, 42);
            assert_eq!(step, 1);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn checkpoints_without_clump_fields_still_load_and_run() {
    // A checkpoint written before clumps existed has no `owner`, `slot` or `clumps`:
    // it must load as free spheres and continue exactly as the world it came from.
    let (mut w, p) = crate::scenes::jittered_box(16, 4, false);
    for _ in 0..50 {
        step(&p, &mut w).unwrap();
    }
    let bytes = checkpoint::to_json_bytes(&w).unwrap();
    let json_part = bytes.splitn(4, |&b| b == b'\n').nth(3).unwrap();
    let mut json: serde_json::Value = serde_json::from_slice(json_part).unwrap();
    let obj = json.as_object_mut().unwrap();
    assert!(obj.remove("clumps").is_some());
    let bodies = obj["bodies"].as_object_mut().unwrap();
    assert!(bodies.remove("owner").is_some() && bodies.remove("slot").is_some());
    let body = serde_json::to_vec(&json).unwrap();
    // The header of `io::checkpoint`: magic, length, FNV-1a 64 of the JSON.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in &body {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    let mut bytes = format!(
        "dem-core checkpoint 1\nlength {}\nfnv1a64 {h:016x}\n",
        body.len()
    )
    .into_bytes();
    bytes.extend_from_slice(&body);
    let mut old = checkpoint::from_bytes(&bytes, "old").unwrap();
    assert!(old.clumps().is_empty());
    assert_eq!(old.bodies().clump_of(0), None);
    for _ in 0..50 {
        step(&p, &mut w).unwrap();
        step(&p, &mut old).unwrap();
    }
    assert_eq!(crate::scenes::bits(&w), crate::scenes::bits(&old));
}

#[test]
fn a_clump_given_a_velocity_moves_its_pebbles_rigidly_and_flies_free() {
    let mut w = World::new(materials(0.5, 0.5));
    let shape = w.add_clump_template(&asymmetric()).unwrap();
    let c = w
        .add_clump(
            ClumpBuilder::new(shape)
                .position(Point3::new(0.1, 0.2, 0.3))
                .orientation(UnitQuaternion::from_euler_angles(0.3, -0.2, 0.7)),
        )
        .unwrap();
    let (v, om) = (Vector3::new(0.4, -0.1, 0.25), Vector3::new(3.0, -1.0, 2.0));
    w.set_clump_velocity(c, v, om).unwrap();
    let xc = w.clumps().position(c);
    let b = w.bodies();
    for k in 0..b.len() {
        // The rigid-body velocity of each pebble centre, computed here.
        let expected = v + om.cross(&(b.position(k) - xc));
        assert!(
            (b.velocity(k) - expected).norm() < 1e-15,
            "pebble {k}: {} vs {expected}",
            b.velocity(k)
        );
        // ω from the cached rotation matrix against ω from the quaternion: rounding.
        assert!(
            (b.angular_velocity(k) - om).norm() < 1e-14,
            "pebble {k} spin"
        );
    }
    assert!((w.clumps().angular_velocity(c) - om).norm() < 1e-14);
    let l0 = w.clumps().angular_momentum(c);
    let p = Params::new(1.0e-4, hooke()).unwrap();
    let n = 1000;
    for _ in 0..n {
        step(&p, &mut w).unwrap();
    }
    // Free flight: x = x0 + v t (velocity Verlet is exact without forces; rounding of
    // n additions of v·Δt on 0.3 m), and the space angular momentum is kept.
    let t = n as f64 * 1.0e-4;
    let dx = (w.clumps().position(c) - (xc + v * t)).norm();
    assert!(dx < 1e-13, "{dx} m");
    let l1 = w.clumps().angular_momentum(c);
    assert!((l1 - l0).norm() < 1e-12 * l0.norm(), "{l1} vs {l0}");
    let bad = w.set_clump_velocity(5, v, om).unwrap_err();
    assert!(matches!(
        bad,
        DemError::InvalidParameter { field: "clump", .. }
    ));
    let nan = w
        .set_clump_velocity(c, Vector3::new(f64::NAN, 0.0, 0.0), om)
        .unwrap_err();
    assert!(
        matches!(
            nan,
            DemError::InvalidParameter {
                field: "clump.velocity",
                ..
            }
        ),
        "{nan}"
    );
}
