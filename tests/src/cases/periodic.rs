//! Verification cases of `dem-core` periodic boundaries ([`dem_core::periodic`]):
//!
//! - a collision across a periodic face is the same collision in an open domain with
//!   the partner placed at its image `x + L e_x`: the branch vectors
//!   `min_image(x_j − x_i) = (x_j + L) − x_i` agree to a few ulp of `L`, so the force
//!   histories (normal and tangential) agree to round-off, also through the step at
//!   which a body wraps (its tangential history is keyed by the pair, not the position);
//! - a bonded pair translating across the face keeps its bond, and its tension is the
//!   open-domain one and the closed form `k̄_n Ā Δv t` of a bond opened at the relative
//!   speed `Δv`;
//! - a granular gas periodic in `x` and `y` between frictionless planes conserves linear
//!   momentum along `x` and `y` (pair forces are equal and opposite, and no wall acts
//!   along those axes) to round-off, and, elastic and frictionless, its energy.

use crate::case::{Case, CaseError, Context, err};
use crate::record::Row;
use dem_core::bond::{BondModel, BondProperties, BondQuery, ConstantBondModel, GapRule};
use dem_core::na::{Point3, Vector3};
use dem_core::{
    BodyBuilder, ContactModel, HertzMindlin, LinearSpringDashpot, Material, MaterialTable, Params,
    PeriodicDomain, PlaneWall, WallKind, World, step,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::{Arc, Mutex};

fn verify(name: &'static str, summary: &'static str, run: crate::case::CaseFn) -> Case {
    Case::verify("dem-core", name, summary, run)
}

/// Sphere radius of the pair cases, m.
const R: f64 = 1.0e-3;
/// Period of the pair cases, m.
const L: f64 = 10.0e-3;

fn flag(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

/// One step of a pair run: force on body 0, its tangential part, overlap, x of body 0.
#[derive(Clone, Copy)]
struct Sample {
    force: Vector3<f64>,
    shear: f64,
    overlap: f64,
    x0: f64,
}

/// Two Hertz–Mindlin spheres (E = 10 MPa, e = 0.7, μ = 0.5) in an oblique, spinning
/// collision; body 1 starts at `x1`. Periodic in x over `[0, L)` when `periodic`.
fn collision(x1: f64, periodic: bool, steps: usize) -> Result<(Vec<Sample>, u64), CaseError> {
    let mat = Material::new(1.0e7, 0.3, 2500.0)
        .and_then(|m| m.with_restitution(0.7))
        .and_then(|m| m.with_friction(0.5))
        .map_err(err("material"))?;
    let mut w = World::new(MaterialTable::new(vec![mat]).map_err(err("table"))?);
    w.add_body(
        BodyBuilder::sphere(R)
            .position(Point3::new(L - 0.15 * R, 5.0 * R, 0.0))
            .velocity(Vector3::new(0.9, 0.0, 0.0))
            .angular_velocity(Vector3::new(0.0, 0.0, 150.0)),
    )
    .map_err(err("sphere 0"))?;
    w.add_body(
        BodyBuilder::sphere(R)
            .position(Point3::new(x1, 5.6 * R, 0.0))
            .velocity(Vector3::new(-0.1, 0.0, 0.0)),
    )
    .map_err(err("sphere 1"))?;
    if periodic {
        w.set_periodic(
            PeriodicDomain::open()
                .with_x(0.0, L)
                .map_err(err("domain"))?,
        );
    }
    let p = Params::new(1.0e-6, ContactModel::HertzMindlin(HertzMindlin::new()))
        .and_then(|p| p.with_skin(0.1 * R))
        .map_err(err("params"))?;
    let mut out = Vec::with_capacity(steps);
    for _ in 0..steps {
        step(&p, &mut w).map_err(err("collision step"))?;
        let c = w.contacts();
        let (force, shear, overlap) = if c.is_empty() {
            (Vector3::zeros(), 0.0, 0.0)
        } else {
            let s = c.state(0);
            (s.force, s.shear.norm(), s.overlap)
        };
        out.push(Sample {
            force,
            shear,
            overlap,
            x0: w.bodies().position(0).x,
        });
    }
    Ok((out, w.list_builds()))
}

fn contact_crossing(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
    // Body 0 starts at L − 0.15 R (0.9 µm per step: it wraps after ~170 steps), body 1
    // at 1.85 R inside the box, in the open reference at its image 1.85 R + L: the gap
    // (0.09 R along x) closes at 1 µm per step, and the contact lasts ~210 steps.
    let steps = 500;
    let (per, builds_per) = collision(1.85 * R, true, steps)?;
    let (open, builds_open) = collision(1.85 * R + L, false, steps)?;
    let peak = open.iter().map(|s| s.force.norm()).fold(0.0, f64::max);
    let peak_shear = open.iter().map(|s| s.shear).fold(0.0, f64::max);
    let dev = per
        .iter()
        .zip(&open)
        .map(|(a, b)| (a.force - b.force).norm())
        .fold(0.0, f64::max)
        / peak;
    let dev_shear = per
        .iter()
        .zip(&open)
        .map(|(a, b)| (a.shear - b.shear).abs())
        .fold(0.0, f64::max)
        / peak_shear;
    // The step at which body 0 wraps (its x drops by about L), and the contact steps.
    let wrap = per.windows(2).position(|w| w[1].x0 < w[0].x0 - 0.5 * L);
    let touching: Vec<usize> = (0..steps).filter(|&k| per[k].overlap > 0.0).collect();
    let (first, last) = (
        touching.first().copied().unwrap_or(0),
        touching.last().copied().unwrap_or(0),
    );
    let wrap_step = wrap.map_or(0, |k| k + 1);
    let during = wrap.is_some() && first < wrap_step && wrap_step <= last;
    let shear_at_wrap = per[wrap_step].shear;
    let shear_ref = open[wrap_step].shear;
    // Round-off: the branch vectors differ by a few ulp(L) ≈ 1.7e-18 m per step, about
    // 3e-14 of the peak overlap (≈ 6e-5 m); the tangential spring sums ~300 such
    // increments over the contact, 1e-11 at most. 1e-9 keeps a margin of 100.
    let tol = 1.0e-9;
    Ok(vec![
        Row::absolute("force_history_deviation_over_peak", dev, 0.0, tol, "1"),
        Row::absolute(
            "tangential_history_deviation_over_peak",
            dev_shear,
            0.0,
            tol,
            "1",
        ),
        Row::absolute("body_wraps_while_touching", flag(during), 1.0, 0.0, "1"),
        Row::relative(
            "tangential_force_at_wrap",
            shear_at_wrap,
            shear_ref,
            tol,
            "N",
        ),
        // The history is kept: at the wrap the tangential force is a sizeable part of
        // its peak (an erased history would restart from 0).
        Row::range(
            "tangential_force_at_wrap_over_peak",
            shear_at_wrap / peak_shear,
            Some(0.05),
            None,
            "1",
        ),
        Row::absolute(
            "list_builds_periodic_minus_open",
            builds_per as f64 - builds_open as f64,
            0.0,
            0.0,
            "1",
        ),
        Row::measured("peak_force", peak, "N"),
        Row::measured("contact_steps", touching.len() as f64, "1"),
        Row::measured("wrap_step", wrap_step as f64, "1"),
        Row::measured("first_contact_step", first as f64, "1"),
    ])
}

/// Mortar-like bond of radius `R`: `k̄_n = 1e11`, `k̄_s = 4e10` Pa/m, `σ̄_c = 1 MPa`,
/// `c̄ = 2 MPa`, `φ̄ = 30°`, no dashpot.
fn mortar() -> BondProperties {
    BondProperties {
        normal_stiffness: 1.0e11,
        shear_stiffness: 0.4e11,
        radius: R,
        tensile_strength: 1.0e6,
        cohesion: 2.0e6,
        friction_angle: 30f64.to_radians(),
        moment_factor: 1.0,
        normal_viscosity: 0.0,
    }
}

/// A constant bond model that records the contact points it is asked about.
struct Recording {
    inner: ConstantBondModel,
    points: Mutex<Vec<Point3<f64>>>,
}

impl BondModel for Recording {
    fn properties(&self, q: &BondQuery) -> dem_core::Result<BondProperties> {
        if let Ok(mut v) = self.points.lock() {
            v.push(q.contact_point);
        }
        self.inner.properties(q)
    }
}

struct BondRun {
    tension: Vec<f64>,
    shear: Vec<f64>,
    points: Vec<Point3<f64>>,
    wraps: usize,
    intact: usize,
    broken: u64,
    reglued: u64,
    formed: u64,
}

/// Two touching spheres along x from `x0`, bonded, translating at 1 m/s along x with
/// body 1 moving at `dv` more (opening and shearing the bond); kinematic (mass scale
/// 1e12: the bond's ~1 N changes the velocities by 1e-13 m/s per step, 4e-7 of `dv`
/// over the run).
fn bonded(x0: f64, periodic: bool, dv: Vector3<f64>, steps: usize) -> Result<BondRun, CaseError> {
    let mat = Material::new(1.0e7, 0.3, 2500.0)
        .and_then(|m| m.with_friction(0.5))
        .map_err(err("material"))?;
    let mut w = World::new(MaterialTable::new(vec![mat]).map_err(err("table"))?);
    for (k, x) in [x0, x0 + 2.0 * R].into_iter().enumerate() {
        let v = Vector3::x() + if k == 1 { dv } else { Vector3::zeros() };
        w.add_body(
            BodyBuilder::sphere(R)
                .position(Point3::new(x, 0.0, 0.0))
                .velocity(v),
        )
        .map_err(err("sphere"))?;
    }
    w.set_mass_scale(1.0e12).map_err(err("mass scale"))?;
    if periodic {
        w.set_periodic(
            PeriodicDomain::open()
                .with_x(0.0, L)
                .map_err(err("domain"))?,
        );
    }
    let model = Arc::new(Recording {
        inner: ConstantBondModel::new(mortar()).map_err(err("bond model"))?,
        points: Mutex::new(Vec::new()),
    });
    let law = LinearSpringDashpot::fixed(1.0e4, 1.0e4).map_err(err("law"))?;
    let p = Params::new(1.0e-6, ContactModel::Linear(law))
        .and_then(|p| p.with_skin(1.0e-6))
        .map_err(err("params"))?
        .with_bonds(
            model.clone(),
            Arc::new(GapRule::new(1.0e-6).map_err(err("rule"))?),
        );
    let made = w.bond_touching(&p).map_err(err("bond_touching"))?;
    if made != 1 {
        return Err(CaseError(format!("{made} bonds made, 1 expected")));
    }
    let mut tension = Vec::with_capacity(steps);
    let mut shear = Vec::with_capacity(steps);
    let mut wraps = 0;
    let mut last = [x0, x0 + 2.0 * R];
    let mut points = Vec::with_capacity(steps);
    for _ in 0..steps {
        if let Ok(mut v) = model.points.lock() {
            v.clear();
        }
        step(&p, &mut w).map_err(err("bond step"))?;
        let b = w.bodies();
        for (k, l) in last.iter_mut().enumerate() {
            let i = b.index_of(k as u64).unwrap_or(k);
            let x = b.position(i).x;
            if x < *l - 0.5 * L {
                wraps += 1;
            }
            *l = x;
        }
        let bond = w.bonds().get(0, 1);
        tension.push(bond.map_or(f64::NAN, |b| b.state().normal_force().tension()));
        shear.push(bond.map_or(f64::NAN, |b| b.state().shear_force().norm()));
        if let Ok(v) = model.points.lock() {
            points.push(v.last().copied().unwrap_or(Point3::new(f64::NAN, 0.0, 0.0)));
        }
    }
    let t = w.bonds().totals();
    Ok(BondRun {
        tension,
        shear,
        points,
        wraps,
        intact: w.bonds().intact(),
        broken: t.broken_tension + t.broken_shear,
        reglued: t.reglued,
        formed: t.formed,
    })
}

fn bond_crossing(_ctx: &Context) -> Result<Vec<Row>, CaseError> {
    // 3500 steps of 1 µm: both centres (from L − 2.5R and L − 0.5R) cross x = L.
    let (steps, dt) = (3500, 1.0e-6);
    let dv = Vector3::new(1.0e-3, 0.5e-3, 0.0);
    let x0 = L - 2.5 * R;
    let per = bonded(x0, true, dv, steps)?;
    let open = bonded(x0, false, dv, steps)?;
    let deviation = |a: &[f64], b: &[f64]| {
        let peak = b.iter().copied().fold(0.0, f64::max);
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
            / peak
    };
    let dev = deviation(&per.tension, &open.tension);
    let dev_shear = deviation(&per.shear, &open.shear);
    // The contact point of the periodic run is the open one wrapped into the box.
    let dom = PeriodicDomain::open()
        .with_x(0.0, L)
        .map_err(err("domain"))?;
    let point_dev = per
        .points
        .iter()
        .zip(&open.points)
        .map(|(a, b)| (a.coords - dom.wrapped(b.coords)).norm())
        .fold(0.0, f64::max);
    let inside = per.points.iter().all(|q| q.x >= 0.0 && q.x < L);
    // Closed form: the openings v_c·n Δt sum to the change of the centre distance,
    // |d(t)| − 2R with d(t) = (2R + Δv_x t, Δv_y t); tension k̄_n·Ā·(|d(t)| − 2R).
    let p = mortar();
    let area = std::f64::consts::PI * p.radius * p.radius;
    let t = steps as f64 * dt;
    let d = Vector3::new(2.0 * R + dv.x * t, dv.y * t, 0.0);
    let closed = p.normal_stiffness * area * (d.norm() - 2.0 * R);
    let last = per.tension.last().copied().unwrap_or(f64::NAN);
    // Round-off of the branch vector, a few ulp(L) ≈ 1.7e-18 m per step, turns the
    // normal by ~1e-15 rad; summed over 3500 steps of increments: < 1e-11 of the
    // peak; 1e-9 keeps a margin of 100.
    let tol = 1.0e-9;
    Ok(vec![
        Row::absolute("tension_history_deviation_over_peak", dev, 0.0, tol, "1"),
        Row::absolute(
            "shear_history_deviation_over_peak",
            dev_shear,
            0.0,
            tol,
            "1",
        ),
        // 1e-6: the velocities drift by 4e-7 of Δv (kinematic drive), and the sum of
        // openings differs from |d(t)| − 2R by ½Δt Δv·(n(t) − n(0)) ≈ 6e-8 relative.
        Row::relative("final_tension", last, closed, 1.0e-6, "N"),
        Row::absolute("bodies_wrapped", per.wraps as f64, 2.0, 0.0, "1"),
        Row::absolute("bonds_intact", per.intact as f64, 1.0, 0.0, "1"),
        Row::absolute("bonds_broken", per.broken as f64, 0.0, 0.0, "1"),
        Row::absolute(
            "bonds_formed_or_reglued",
            (per.formed + per.reglued) as f64,
            0.0,
            0.0,
            "1",
        ),
        // Contact points agree to round-off of positions of size L: 1e-15 m is 60 ulp(L).
        Row::absolute("contact_point_deviation", point_dev, 0.0, 1.0e-15, "m"),
        Row::absolute("contact_points_inside_box", flag(inside), 1.0, 0.0, "1"),
    ])
}

/// Period and height of the gas box, m.
const GAS_L: f64 = 0.020;
const GAS_H: f64 = 0.0130;

/// A gas of `nx × nx × 5` spheres (radius 0.8–1.1 mm) on a 2.5 mm jittered lattice,
/// random velocities (±1 m/s, mean nonzero) and spins, periodic in x and y over
/// `[0, 20 mm)`, frictionless floor and lid at z = 0 and 13 mm, no gravity.
/// `elastic`: Hertz–Mindlin, e = 1, μ = 0; otherwise Hooke, e = 0.5, μ = 0.5.
pub fn gas(nx: usize, seed: u64, elastic: bool) -> Result<(World, Params), CaseError> {
    let (e, mu) = if elastic { (1.0, 0.0) } else { (0.5, 0.5) };
    let grain = Material::new(1.0e7, 0.3, 2500.0)
        .and_then(|m| m.with_restitution(e))
        .and_then(|m| m.with_friction(mu))
        .map_err(err("material"))?;
    // The walls' μ = 0 makes every wall contact frictionless (the smaller μ governs).
    let wall = Material::new(1.0e7, 0.3, 2500.0)
        .and_then(|m| m.with_restitution(e))
        .map_err(err("wall material"))?;
    let mut w = World::new(MaterialTable::new(vec![grain, wall]).map_err(err("table"))?);
    for (p, n) in [
        (Point3::new(0.0, 0.0, 0.0), Vector3::z()),
        (Point3::new(0.0, 0.0, GAS_H), -Vector3::z()),
    ] {
        w.add_wall(WallKind::Plane(
            PlaneWall::new(p, n, 1).map_err(err("plane"))?,
        ))
        .map_err(err("wall"))?;
    }
    let pitch = GAS_L / nx as f64;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for iz in 0..5 {
        for iy in 0..nx {
            for ix in 0..nx {
                let mut j = || rng.random_range(-0.0002..0.0002);
                let c = Point3::new(
                    (ix as f64 + 0.5) * pitch + j(),
                    (iy as f64 + 0.5) * pitch + j(),
                    0.00125 + iz as f64 * 0.0025 + j(),
                );
                let r = rng.random_range(0.0008..0.0011);
                let v = Vector3::new(
                    0.3 + rng.random_range(-1.0..1.0),
                    -0.2 + rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                );
                let om = Vector3::new(
                    rng.random_range(-300.0..300.0),
                    rng.random_range(-300.0..300.0),
                    rng.random_range(-300.0..300.0),
                );
                w.add_body(
                    BodyBuilder::sphere(r)
                        .position(c)
                        .velocity(v)
                        .angular_velocity(om),
                )
                .map_err(err("sphere"))?;
            }
        }
    }
    let dom = PeriodicDomain::open()
        .with_x(0.0, GAS_L)
        .and_then(|d| d.with_y(0.0, GAS_L))
        .map_err(err("domain"))?;
    w.set_periodic(dom);
    let model = if elastic {
        ContactModel::HertzMindlin(HertzMindlin::new())
    } else {
        ContactModel::Linear(LinearSpringDashpot::hooke(1.0).map_err(err("law"))?)
    };
    let p = Params::new(1.0e-6, model)
        .and_then(|p| p.with_skin(1.0e-4))
        .map_err(err("params"))?;
    Ok((w, p))
}

fn momentum(w: &World) -> (Vector3<f64>, f64) {
    let b = w.bodies();
    let s = w.mass_scale();
    let mut p = Vector3::zeros();
    let mut scale = 0.0;
    for i in 0..b.len() {
        p += b.velocity(i) * (s * b.mass(i));
        scale += s * b.mass(i) * b.velocity(i).norm();
    }
    (p, scale)
}

fn periodic_momentum(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (nx, steps) = if ctx.full() { (8, 20_000) } else { (8, 3_000) };
    let mut rows = Vec::new();
    for elastic in [false, true] {
        let label = if elastic { "elastic" } else { "inelastic" };
        let (mut w, p) = gas(nx, 2024, elastic)?;
        let n = w.bodies().len();
        step(&p, &mut w).map_err(err("first step"))?;
        let (p0, scale) = momentum(&w);
        let e0 = w.energy(&p);
        let mut wraps = 0usize;
        let mut across = 0usize;
        let mut prev: Vec<Vector3<f64>> = w.bodies().positions().to_vec();
        for _ in 1..steps {
            step(&p, &mut w).map_err(err("gas step"))?;
            let pos = w.bodies().positions();
            wraps += pos
                .iter()
                .zip(&prev)
                .filter(|(a, b)| (a.x - b.x).abs() > 0.5 * GAS_L || (a.y - b.y).abs() > 0.5 * GAS_L)
                .count();
            let c = w.contacts();
            across = across.max(
                (0..c.len())
                    .filter(|&k| {
                        let (i, j) = c.pair(k);
                        c.state(k).overlap > 0.0 && {
                            let d = pos[j] - pos[i];
                            d.x.abs() > 0.5 * GAS_L || d.y.abs() > 0.5 * GAS_L
                        }
                    })
                    .count(),
            );
            prev.clear();
            prev.extend_from_slice(pos);
        }
        let (p1, _) = momentum(&w);
        let e1 = w.energy(&p);
        // Round-off: each step changes each body's momentum by a sum of equal and
        // opposite pair terms, rounded a few times (≤ 4ε of Σm|v| per step and body);
        // the worst case over the run is 4ε·steps·n.
        let tol = 4.0 * f64::EPSILON * steps as f64 * n as f64;
        rows.push(Row::absolute(
            &format!("{label}_momentum_x_drift_over_sum_m_abs_v"),
            (p1.x - p0.x).abs() / scale,
            0.0,
            tol,
            "1",
        ));
        rows.push(Row::absolute(
            &format!("{label}_momentum_y_drift_over_sum_m_abs_v"),
            (p1.y - p0.y).abs() / scale,
            0.0,
            tol,
            "1",
        ));
        rows.push(Row::range(
            &format!("{label}_wraps"),
            wraps as f64,
            Some(1.0),
            None,
            "1",
        ));
        rows.push(Row::range(
            &format!("{label}_most_touching_pairs_across_boundary"),
            across as f64,
            Some(1.0),
            None,
            "1",
        ));
        if elastic {
            let drift = (e1.total() - e0.total()).abs() / e0.total();
            // Velocity Verlet on Hertz contacts at Δt ≈ t_c/150 (t_c ≈ 1.5e-4 s at
            // 1 m/s, ωΔt ≈ πΔt/t_c ≈ 0.02): a bounded shadow-energy error of order
            // (ωΔt)² ≈ 4e-4 of the energy held in the contacts, itself below the
            // total; 1e-3 of the total lies above that bound.
            rows.push(Row::absolute(
                "elastic_energy_drift_over_total",
                drift,
                0.0,
                1.0e-3,
                "1",
            ));
        }
        rows.push(Row::measured(&format!("{label}_bodies"), n as f64, "1"));
    }
    Ok(rows)
}

/// Bit patterns of every position, velocity and angular velocity.
fn bits(w: &World) -> Vec<u64> {
    let b = w.bodies();
    (0..b.len())
        .flat_map(|i| {
            let (x, v, om) = (b.position(i).coords, b.velocity(i), b.angular_velocity(i));
            [x.x, x.y, x.z, v.x, v.y, v.z, om.x, om.y, om.z].map(f64::to_bits)
        })
        .collect()
}

fn run_on(threads: usize, w: &mut World, p: &Params, steps: usize) -> Result<(), CaseError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| CaseError::from_err("thread pool", e))?;
    pool.install(|| {
        for _ in 0..steps {
            step(p, w).map_err(err("gas step"))?;
        }
        Ok(())
    })
}

/// The frictional gas on one and two threads, and restarted from a checkpoint halfway:
/// the same bits each way.
fn periodic_determinism(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let steps = if ctx.full() { 10_000 } else { 1_000 };
    let (w0, p) = gas(8, 77, false)?;
    let mut one = w0.clone();
    run_on(1, &mut one, &p, steps)?;
    let mut two = w0.clone();
    run_on(2, &mut two, &p, steps)?;
    let mut first = w0;
    run_on(2, &mut first, &p, steps / 2)?;
    let bytes = dem_core::io::checkpoint::to_bytes(&first).map_err(err("checkpoint"))?;
    let mut restarted =
        dem_core::io::checkpoint::from_bytes(&bytes, "memory").map_err(err("restart"))?;
    run_on(2, &mut restarted, &p, steps - steps / 2)?;
    Ok(vec![
        Row::absolute(
            "identical_on_1_and_2_threads",
            flag(bits(&one) == bits(&two)),
            1.0,
            0.0,
            "1",
        ),
        Row::absolute(
            "restart_identical",
            flag(bits(&restarted) == bits(&two)),
            1.0,
            0.0,
            "1",
        ),
        Row::absolute(
            "restart_keeps_the_domain",
            flag(restarted.periodic() == two.periodic() && two.periodic().is_periodic()),
            1.0,
            0.0,
            "1",
        ),
    ])
}

/// The cases of this module.
pub fn cases() -> Vec<Case> {
    vec![
        verify(
            "periodic-contact-crossing",
            "Two Hertz-Mindlin spheres (R = 1 mm, oblique, spinning) collide across the face x = L of a 10 mm period while one wraps: force and tangential history equal, to round-off (1e-9 of the peak), those of the same collision in an open domain with the partner at its image.",
            contact_crossing,
        ),
        verify(
            "periodic-bond-crossing",
            "A bonded pair translating at 1 m/s, opened at 1 mm/s and sheared at 0.5 mm/s, crosses the face of a 10 mm period (both bodies wrap): the bond stays intact, no break or re-form, tension and shear equal to the open-domain run to 1e-9, tension to k_n A (|d| - 2R) to 1e-6, contact points the open ones wrapped.",
            bond_crossing,
        ),
        verify(
            "periodic-momentum",
            "320 spheres periodic in x and y between frictionless planes, no gravity: linear momentum along x and y conserved to round-off (inelastic frictional Hooke and elastic Hertz runs), energy of the elastic run to 1e-3.",
            periodic_momentum,
        ),
        verify(
            "periodic-determinism",
            "The 320-sphere frictional periodic gas: the same bits on 1 and 2 threads, and after a restart from a checkpoint halfway.",
            periodic_determinism,
        ),
    ]
}
