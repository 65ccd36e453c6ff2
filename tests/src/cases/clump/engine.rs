//! Verification cases of clumps moving in the `dem-core` engine (`World`, `step`),
//! against conservation laws and a closed-form equilibrium written here:
//!
//! - a torque-free body keeps its space-frame angular momentum `L` and its kinetic
//!   energy `T`, and its centre moves at constant velocity (Euler's equations);
//! - contact forces between two clumps are equal and opposite and act at one point:
//!   `Σ M v` and `Σ (x × M v + L)` are conserved by the collision (Newton's third law);
//! - a clump at rest on a plane is in static equilibrium: the wall forces add up to
//!   `M g` (and no net horizontal force), the clump does not rotate;
//! - elastic, frictionless clumps keep kinetic + elastic + gravitational energy, up to
//!   the bounded `O(Δt²)` error of velocity Verlet.

use crate::case::{Case, CaseError, Context, err};
use crate::cases::dem::bench::add_walls;
use crate::record::Row;
use dem_core::clump::{ClumpBuilder, ClumpTemplate};
use dem_core::na::{Point3, UnitQuaternion, Vector3};
use dem_core::{
    ContactModel, Damping, Energy, LinearSpringDashpot, Material, MaterialTable, Params, World,
    step,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const RHO: f64 = 2650.0;

fn materials(e: f64, mu: f64) -> Result<MaterialTable, CaseError> {
    let m = Material::new(1.0e7, 0.3, RHO)
        .and_then(|m| m.with_restitution(e))
        .and_then(|m| m.with_friction(mu))
        .map_err(err("material"))?;
    MaterialTable::new(vec![m]).map_err(err("table"))
}

fn params(g: f64) -> Result<Params, CaseError> {
    let law = LinearSpringDashpot::hooke(1.0).map_err(err("law"))?;
    Params::new(1.0, ContactModel::Linear(law))
        .and_then(|p| p.with_gravity(Vector3::new(0.0, 0.0, -g)))
        .and_then(|p| p.with_skin(0.001))
        .map_err(err("params"))
}

fn template(centres: &[[f64; 3]], radii: &[f64]) -> Result<ClumpTemplate, CaseError> {
    let c: Vec<Point3<f64>> = centres
        .iter()
        .map(|&[x, y, z]| Point3::new(x, y, z))
        .collect();
    ClumpTemplate::from_spheres(&c, radii).map_err(err("template"))
}

/// Three overlapping pebbles off any symmetry (`I₁ < I₂ < I₃`).
fn asymmetric() -> Result<ClumpTemplate, CaseError> {
    template(
        &[[0.0, 0.0, 0.0], [0.012, 0.0, 0.0], [0.0, 0.009, 0.002]],
        &[0.010, 0.008, 0.006],
    )
}

fn run(p: &Params, w: &mut World, steps: usize) -> Result<(), CaseError> {
    for _ in 0..steps {
        step(p, w).map_err(err("step"))?;
    }
    Ok(())
}

fn engine_free_rotor(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let steps = if ctx.full() { 100_000 } else { 20_000 };
    let mut w = World::new(materials(0.5, 0.5)?);
    let shape = w.add_clump_template(&asymmetric()?).map_err(err("shape"))?;
    let (x0, v0) = (Point3::new(0.3, 0.2, 0.1), Vector3::new(0.1, -0.05, 0.02));
    w.add_clump(
        ClumpBuilder::new(shape)
            .position(x0)
            .velocity(v0)
            .angular_velocity(Vector3::new(3.0, 0.4, 4.0)),
    )
    .map_err(err("clump"))?;
    let dt = 1.0e-4;
    let p = params(0.0)?.with_dt(dt).map_err(err("dt"))?;
    let c = w.clumps();
    let (l0, q0) = (c.angular_momentum(0), c.rotor(0).orientation);
    let e0 = w.energy(&p).total();
    let (mut worst_l, mut worst_e) = (0.0f64, 0.0f64);
    for _ in 0..steps {
        step(&p, &mut w).map_err(err("step"))?;
        let l = w.clumps().angular_momentum(0);
        worst_l = worst_l.max((l - l0).norm() / l0.norm());
        worst_e = worst_e.max((w.energy(&p).total() - e0).abs() / e0);
    }
    let c = w.clumps();
    let drift = (c.position(0) - (x0 + v0 * (steps as f64 * dt))).norm();
    Ok(vec![
        Row::measured("steps", steps as f64, "1"),
        // The required drift bound of the space angular momentum and the energy.
        Row::range(
            "max_rel_angular_momentum_error",
            worst_l,
            None,
            Some(1e-4),
            "1",
        ),
        Row::range("max_rel_energy_error", worst_e, None, Some(1e-4), "1"),
        // x = x0 + v0·t to the rounding of one addition per step (1e-16 m each).
        Row::range("centre_drift", drift, None, Some(1e-16 * steps as f64), "m"),
        // It turned: more than 1.5 rad from its start orientation.
        Row::range(
            "turned_angle",
            c.rotor(0).orientation.angle_to(&q0),
            Some(1.5),
            None,
            "rad",
        ),
    ])
}

fn momenta(w: &World) -> (Vector3<f64>, Vector3<f64>) {
    let c = w.clumps();
    let (mut p, mut l) = (Vector3::zeros(), Vector3::zeros());
    for k in 0..c.len() {
        let mv = c.velocity(k) * c.mass(k);
        p += mv;
        l += c.position(k).coords.cross(&mv) + c.angular_momentum(k);
    }
    (p, l)
}

fn pair_momentum(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let a = 0.008;
    let square = template(
        &[[-a, -a, 0.0], [a, -a, 0.0], [a, a, 0.0], [-a, a, 0.0]],
        &[0.010; 4],
    )?;
    let mut w = World::new(materials(0.5, 0.5)?);
    let shape = w.add_clump_template(&square).map_err(err("shape"))?;
    w.add_clump(
        ClumpBuilder::new(shape)
            .velocity(Vector3::new(0.0, 0.0, 0.5))
            .angular_velocity(Vector3::new(0.0, 0.0, -1.0)),
    )
    .map_err(err("clump a"))?;
    w.add_clump(
        ClumpBuilder::new(shape)
            .position(Point3::new(0.002, 0.001, 0.0205))
            .orientation(UnitQuaternion::from_euler_angles(0.0, 0.0, 0.17))
            .velocity(Vector3::new(0.05, 0.0, -1.0))
            .angular_velocity(Vector3::new(0.0, 0.0, 2.0)),
    )
    .map_err(err("clump b"))?;
    let p = params(0.0)?;
    let dt = 0.1 * w.estimate_critical_timestep(&p);
    let p = p.with_dt(dt).map_err(err("dt"))?;
    let (p0, l0) = momenta(&w);
    let (mut most, mut touched) = (0, false);
    for _ in 0..20_000 {
        step(&p, &mut w).map_err(err("step"))?;
        let t = w.contacts().touching();
        most = most.max(t);
        touched |= t > 0;
        if touched && t == 0 {
            break;
        }
    }
    let (p1, l1) = momenta(&w);
    let scale = w.clumps().mass(0) * 1.0;
    Ok(vec![
        Row::range(
            "most_pebble_contacts_at_once",
            most as f64,
            Some(4.0),
            None,
            "1",
        ),
        Row::absolute(
            "contacts_after",
            w.contacts().touching() as f64,
            0.0,
            0.0,
            "1",
        ),
        // Round-off: a few thousand steps of 1e-16 relative errors on M|v| (and on
        // M|v|·0.02 m for L) stay below 1e-12 of the scale.
        Row::range(
            "linear_momentum_change",
            (p1 - p0).norm(),
            None,
            Some(1e-12 * scale),
            "kg m/s",
        ),
        Row::range(
            "angular_momentum_change",
            (l1 - l0).norm(),
            None,
            Some(1e-12 * scale * 0.02),
            "kg m^2/s",
        ),
        Row::range(
            "rebound_speed_b",
            w.clumps().velocity(1).z,
            Some(0.0),
            None,
            "m/s",
        ),
    ])
}

fn rest_on_plane(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let tetra = template(
        &[
            [0.0, 0.0, 0.0],
            [0.014, 0.0, 0.0],
            [0.006, 0.012, 0.0],
            [0.006, 0.005, 0.011],
        ],
        &[0.009, 0.008, 0.0075, 0.007],
    )?;
    let mut w = World::new(materials(0.3, 0.5)?);
    add_walls(&mut w, 1.0)?;
    let shape = w.add_clump_template(&tetra).map_err(err("shape"))?;
    w.add_clump(
        ClumpBuilder::new(shape)
            .position(Point3::new(0.5, 0.5, 0.03))
            .orientation(UnitQuaternion::from_euler_angles(0.3, -0.2, 0.5))
            .angular_velocity(Vector3::new(2.0, -1.0, 3.0)),
    )
    .map_err(err("clump"))?;
    let g = 9.81;
    let p = params(g)?.with_damping(Damping::new(0.3, 0.0).map_err(err("damping"))?);
    let dt = 0.1 * w.estimate_critical_timestep(&p);
    let p = p.with_dt(dt).map_err(err("dt"))?;
    run(&p, &mut w, (1.5 / dt) as usize)?;
    let wc = w.wall_contacts();
    let f: Vector3<f64> = (0..wc.len()).map(|k| wc.state(k).force).sum();
    let c = w.clumps();
    let mg = c.mass(0) * g;
    Ok(vec![
        // Static equilibrium F_wall = M g; 1.5 s is many decay times of the damped
        // contacts, so the residual M·a is far below 1e-6 of M g.
        Row::relative("wall_force_z", f.z, mg, 1e-6, "N"),
        Row::absolute("wall_force_horizontal", f.xy().norm(), 0.0, 1e-6 * mg, "N"),
        Row::absolute(
            "angular_speed",
            c.angular_velocity(0).norm(),
            0.0,
            1e-6,
            "rad/s",
        ),
        Row::absolute("speed", c.velocity(0).norm(), 0.0, 1e-6, "m/s"),
        Row::absolute("pebbles_on_the_floor", wc.touching() as f64, 3.0, 0.0, "1"),
    ])
}

fn mechanical(e: &Energy) -> f64 {
    e.kinetic_translational + e.kinetic_rotational + e.elastic + e.gravitational
}

fn elastic_box(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let steps = if ctx.full() { 40_000 } else { 10_000 };
    let mut w = World::new(materials(1.0, 0.0)?);
    add_walls(&mut w, 0.18)?;
    let shape = w.add_clump_template(&asymmetric()?).map_err(err("shape"))?;
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    // Pitch 0.045 m > twice the bounding radius (0.0165 m): no overlap at the start.
    let pitch = 0.045;
    for k in 0..18 {
        let (ix, iy, iz) = (k % 3, (k / 3) % 3, k / 9);
        let q = UnitQuaternion::from_euler_angles(
            rng.random_range(-3.0..3.0),
            rng.random_range(-1.5..1.5),
            rng.random_range(-3.0..3.0),
        );
        let mut r = || rng.random_range(-1.0..1.0);
        let v = Vector3::new(r(), r(), r());
        let om = Vector3::new(r(), r(), r()) * 100.0;
        let x = Point3::new(
            pitch * (1 + ix) as f64,
            pitch * (1 + iy) as f64,
            pitch * (1 + iz) as f64,
        );
        w.add_clump(
            ClumpBuilder::new(shape)
                .position(x)
                .orientation(q)
                .velocity(v)
                .angular_velocity(om),
        )
        .map_err(err("clump"))?;
    }
    let p = params(9.81)?;
    let dt = 0.05 * w.estimate_critical_timestep(&p);
    let p = p.with_dt(dt).map_err(err("dt"))?;
    let e0 = w.energy(&p);
    let (mut worst, mut touches) = (0.0f64, 0usize);
    for _ in 0..steps {
        step(&p, &mut w).map_err(err("step"))?;
        worst = worst.max((mechanical(&w.energy(&p)) - mechanical(&e0)).abs());
        touches = touches.max(w.contacts().touching() + w.wall_contacts().touching());
    }
    let scale = e0.kinetic_translational + e0.kinetic_rotational;
    Ok(vec![
        Row::range(
            "most_contacts_at_once",
            touches as f64,
            Some(5.0),
            None,
            "1",
        ),
        // Velocity Verlet on linear springs: a bounded error of order (ω dt)²/8 of the
        // spring energy; ω dt ≤ 0.1 at 5 % of the critical step gives 1.25e-3 of the
        // kinetic energy at most, with nothing to accumulate.
        Row::range(
            "max_rel_mechanical_energy_error",
            worst / scale,
            None,
            Some(1.25e-3),
            "1",
        ),
    ])
}

fn verify(name: &'static str, summary: &'static str, run: crate::case::CaseFn) -> Case {
    Case::verify("dem-core", name, summary, run)
}

/// The engine cases of clumps.
pub fn cases() -> Vec<Case> {
    vec![
        verify(
            "clump-engine-free-rotor",
            "A torque-free asymmetric three-pebble clump through World/step, dt = 0.1 ms, 1e5 steps (2e4 quick): space angular momentum and energy within 1e-4, centre on x0 + v0 t, the body turned.",
            engine_free_rotor,
        ),
        verify(
            "clump-pair-momentum",
            "Two flat four-pebble clumps collide face to face (four pebble contacts at once, friction 0.5, e = 0.5): total linear and angular momentum conserved to round-off.",
            pair_momentum,
        ),
        verify(
            "clump-rest-on-plane",
            "A four-pebble tetrahedral clump dropped spinning onto a plane (e = 0.3, local damping 0.3) comes to rest on three pebbles: total wall force = M g within 1e-6, no rotation.",
            rest_on_plane,
        ),
        verify(
            "clump-elastic-energy",
            "18 elastic frictionless three-pebble clumps in a box under gravity, dt at 5 % of the critical step: kinetic + elastic + gravitational energy within the (omega dt)^2/8 bound 1.25e-3.",
            elastic_box,
        ),
    ]
}
