//! Verification and benchmark cases of `dem-core`.
//!
//! Chung & Ooi (2011, *Granular Matter* 13:643–656) impact tests with the inputs of
//! `research/dem-anchors.md` §3, against closed forms written here:
//!
//! - Hertz (Johnson 1985, §11.1): `δ_max = (15 m* v²/(16 E* √R*))^{2/5}`,
//!   `F_max = (4/3) E* √R* δ_max^{3/2}`, `t_c = 2·(2/5)·B(2/5, 1/2)·δ_max/v
//!   = 2.943275·δ_max/v`, `v` the normal approach speed;
//! - restitution out equals restitution in;
//! - oblique impact, gross sliding (`tan θ ≥ 3.5 μ(1+e)`, rigid-body impulse theory):
//!   tangential restitution `e_t = 1 − μ(1+e)/tan θ`, spin `ω' = 2.5 μ(1+e) V cos θ/R`.

pub mod accuracy;
pub mod bench;

use crate::case::{Case, CaseError, Context, Kind, err};
use crate::record::Row;
use dem_core::na::{Point3, Vector3};
use dem_core::{
    BodyBuilder, ContactModel, HertzMindlin, Material, MaterialTable, Params, PlaneWall, WallKind,
    World, step,
};

/// `t_c·v/δ_max` of an undamped Hertz impact: `2·(2/5)·B(2/5, 1/2)` (Γ-function
/// identity, evaluated to 7 digits).
const HERTZ_TIME: f64 = 2.943_275;

/// Elastic constants and density of a test material.
#[derive(Clone, Copy)]
struct Solid {
    e: f64,
    nu: f64,
    rho: f64,
}

const GLASS: Solid = Solid {
    e: 48.0e9,
    nu: 0.20,
    rho: 2800.0,
};
const LIMESTONE: Solid = Solid {
    e: 20.0e9,
    nu: 0.25,
    rho: 2500.0,
};
const AL_ALLOY: Solid = Solid {
    e: 70.0e9,
    nu: 0.30,
    rho: 2699.0,
};
const MG_ALLOY: Solid = Solid {
    e: 40.0e9,
    nu: 0.35,
    rho: 1800.0,
};
const ALUMINA: Solid = Solid {
    e: 380.0e9,
    nu: 0.23,
    rho: 4000.0,
};
const CAST_IRON: Solid = Solid {
    e: 100.0e9,
    nu: 0.25,
    rho: 7000.0,
};
const AL_ALLOY_4: Solid = Solid {
    e: 70.0e9,
    nu: 0.33,
    rho: 2700.0,
};

/// One impact: a sphere on another identical one (head-on) or on a plane 1000× stiffer.
struct Impact {
    solid: Solid,
    radius: f64,
    speed: f64,
    /// Angle of incidence from the normal, rad (plane impacts only).
    angle: f64,
    restitution: f64,
    friction: f64,
    on_plane: bool,
}

struct Outcome {
    max_overlap: f64,
    max_force: f64,
    contact_time: f64,
    restitution: f64,
    tangential_restitution: f64,
    spin: f64,
    e_star: f64,
    r_star: f64,
    m_star: f64,
}

impl Impact {
    fn run(&self, steps_per_contact: f64) -> Result<Outcome, CaseError> {
        let s = self.solid;
        let mat = Material::new(s.e, s.nu, s.rho)
            .and_then(|m| m.with_restitution(self.restitution))
            .and_then(|m| m.with_friction(self.friction))
            .map_err(err("material"))?;
        let wall = Material::new(1000.0 * s.e, s.nu, s.rho)
            .and_then(|m| m.with_restitution(self.restitution))
            .and_then(|m| m.with_friction(self.friction))
            .map_err(err("wall material"))?;
        let table = MaterialTable::new(vec![mat, wall]).map_err(err("table"))?;
        let mut world = World::new(table);
        let r = self.radius;
        let (v, th) = (self.speed, self.angle);
        let m = s.rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        let (e_star, r_star, m_star, v_n) = if self.on_plane {
            world
                .add_wall(WallKind::Plane(
                    PlaneWall::new(Point3::origin(), Vector3::z(), 1).map_err(err("plane"))?,
                ))
                .map_err(err("wall"))?;
            world
                .add_body(
                    BodyBuilder::sphere(r)
                        .position(Point3::new(0.0, 0.0, r))
                        .velocity(Vector3::new(v * th.sin(), 0.0, -v * th.cos())),
                )
                .map_err(err("sphere"))?;
            let inv = (1.0 - s.nu * s.nu) / s.e + (1.0 - s.nu * s.nu) / (1000.0 * s.e);
            (1.0 / inv, r, m, v * th.cos())
        } else {
            for sign in [-1.0, 1.0] {
                world
                    .add_body(
                        BodyBuilder::sphere(r)
                            .position(Point3::new(sign * r, 0.0, 0.0))
                            .velocity(Vector3::new(-sign * v, 0.0, 0.0)),
                    )
                    .map_err(err("sphere"))?;
            }
            (s.e / (2.0 * (1.0 - s.nu * s.nu)), r / 2.0, m / 2.0, 2.0 * v)
        };
        let d_max = (15.0 * m_star * v_n * v_n / (16.0 * e_star * r_star.sqrt())).powf(0.4);
        let t_c = HERTZ_TIME * d_max / v_n;
        let dt = t_c / steps_per_contact;
        let params = Params::new(dt, ContactModel::HertzMindlin(HertzMindlin::new()))
            .map_err(err("params"))?;
        let overlap = |w: &World| {
            let b = w.bodies();
            if self.on_plane {
                r - b.position(0).z
            } else {
                2.0 * r - (b.position(1) - b.position(0)).norm()
            }
        };
        let normal_force = |w: &World| {
            let list = if self.on_plane {
                w.wall_contacts()
            } else {
                w.contacts()
            };
            (0..list.len())
                .map(|k| list.state(k).normal_force)
                .fold(0.0, f64::max)
        };
        let (mut max_overlap, mut max_force) = (0.0f64, 0.0f64);
        let mut prev = 0.0;
        let mut end = None;
        while world.steps() < (20.0 * steps_per_contact) as u64 {
            step(&params, &mut world).map_err(err("step"))?;
            let d = overlap(&world);
            max_overlap = max_overlap.max(d);
            max_force = max_force.max(normal_force(&world));
            if d <= 0.0 && prev > 0.0 {
                // The overlap crosses zero within this step: interpolate linearly.
                end = Some(world.time() - dt + dt * prev / (prev - d));
                break;
            }
            prev = d;
        }
        let contact_time = end.ok_or_else(|| CaseError("the contact did not end".into()))?;
        let b = world.bodies();
        let (restitution, tangential_restitution, spin) = if self.on_plane {
            let vel = b.velocity(0);
            let vt0 = v * th.sin();
            (
                vel.z / v_n,
                if vt0 > 0.0 { vel.x / vt0 } else { 0.0 },
                b.angular_velocity(0).y.abs(),
            )
        } else {
            ((b.velocity(1).x - b.velocity(0).x) / v_n, 0.0, 0.0)
        };
        Ok(Outcome {
            max_overlap,
            max_force,
            contact_time,
            restitution,
            tangential_restitution,
            spin,
            e_star,
            r_star,
            m_star,
        })
    }
}

fn steps(ctx: &Context) -> f64 {
    // Steps per Hertz contact time: the sampled maxima and the interpolated end are
    // accurate to O((Δt/t_c)²), far below 1 % at either fidelity.
    if ctx.full() { 10_000.0 } else { 2_000.0 }
}

/// Hertz rows of an elastic (or any) impact: overlap, force, time against closed forms.
fn hertz_rows(o: &Outcome, v_n: f64, elastic: bool) -> Vec<Row> {
    let d_max = (15.0 * o.m_star * v_n * v_n / (16.0 * o.e_star * o.r_star.sqrt())).powf(0.4);
    let mut rows = Vec::new();
    if elastic {
        let f_max = 4.0 / 3.0 * o.e_star * o.r_star.sqrt() * d_max.powf(1.5);
        rows.push(Row::relative(
            "max_overlap",
            o.max_overlap,
            d_max,
            0.01,
            "m",
        ));
        rows.push(Row::relative("max_force", o.max_force, f_max, 0.01, "N"));
        rows.push(Row::relative(
            "contact_time",
            o.contact_time,
            HERTZ_TIME * d_max / v_n,
            0.01,
            "s",
        ));
    }
    rows
}

fn normal_case(
    ctx: &Context,
    solid: Solid,
    r: f64,
    v: f64,
    on_plane: bool,
) -> Result<Vec<Row>, CaseError> {
    let imp = Impact {
        solid,
        radius: r,
        speed: v,
        angle: 0.0,
        restitution: 1.0,
        friction: 0.0,
        on_plane,
    };
    let o = imp.run(steps(ctx))?;
    let v_n = if on_plane { v } else { 2.0 * v };
    let mut rows = hertz_rows(&o, v_n, true);
    rows.push(Row::relative(
        "restitution_out",
        o.restitution,
        1.0,
        0.01,
        "1",
    ));
    Ok(rows)
}

fn co1_glass(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    normal_case(ctx, GLASS, 0.010, 10.0, false)
}
fn co1_limestone(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    normal_case(ctx, LIMESTONE, 0.010, 10.0, false)
}
fn co2_al(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    normal_case(ctx, AL_ALLOY, 0.10, 0.2, true)
}
fn co2_mg(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    normal_case(ctx, MG_ALLOY, 0.10, 0.2, true)
}

fn co3(ctx: &Context, solid: Solid, e: f64) -> Result<Vec<Row>, CaseError> {
    let imp = Impact {
        solid,
        radius: 0.0025,
        speed: 3.9,
        angle: 0.0,
        restitution: e,
        friction: 0.0,
        on_plane: true,
    };
    let o = imp.run(steps(ctx))?;
    let mut rows = hertz_rows(&o, 3.9, e == 1.0);
    rows.push(Row::relative(
        "restitution_out",
        o.restitution,
        e,
        0.01,
        "1",
    ));
    Ok(rows)
}

fn co4(ctx: &Context, solid: Solid, degrees: f64) -> Result<Vec<Row>, CaseError> {
    let (mu, e, v, r) = (0.092, 0.98, 3.9, 0.0025);
    let th = degrees.to_radians();
    let imp = Impact {
        solid,
        radius: r,
        speed: v,
        angle: th,
        restitution: e,
        friction: mu,
        on_plane: true,
    };
    let o = imp.run(steps(ctx))?;
    // Gross sliding holds over the whole impact for tan θ ≥ 3.5 μ (1 + e).
    debug_assert!(th.tan() >= 3.5 * mu * (1.0 + e));
    Ok(vec![
        Row::relative("restitution_out", o.restitution, e, 0.01, "1"),
        Row::relative(
            "tangential_restitution",
            o.tangential_restitution,
            1.0 - mu * (1.0 + e) / th.tan(),
            0.02,
            "1",
        ),
        Row::relative(
            "spin_out",
            o.spin,
            2.5 * mu * (1.0 + e) * v * th.cos() / r,
            0.02,
            "rad/s",
        ),
    ])
}

macro_rules! cases3 {
    ($($f:ident, $solid:expr, $e:expr);* $(;)?) => {
        $(fn $f(ctx: &Context) -> Result<Vec<Row>, CaseError> { co3(ctx, $solid, $e) })*
    };
}
cases3! {
    co3_alumina_02, ALUMINA, 0.2; co3_alumina_04, ALUMINA, 0.4; co3_alumina_06, ALUMINA, 0.6;
    co3_alumina_08, ALUMINA, 0.8; co3_alumina_10, ALUMINA, 1.0;
    co3_iron_02, CAST_IRON, 0.2; co3_iron_04, CAST_IRON, 0.4; co3_iron_06, CAST_IRON, 0.6;
    co3_iron_08, CAST_IRON, 0.8; co3_iron_10, CAST_IRON, 1.0;
}

macro_rules! cases4 {
    ($($f:ident, $solid:expr, $deg:expr);* $(;)?) => {
        $(fn $f(ctx: &Context) -> Result<Vec<Row>, CaseError> { co4(ctx, $solid, $deg) })*
    };
}
cases4! {
    co4_alumina_40, ALUMINA, 40.0; co4_alumina_50, ALUMINA, 50.0; co4_alumina_60, ALUMINA, 60.0;
    co4_alumina_70, ALUMINA, 70.0; co4_alumina_80, ALUMINA, 80.0;
    co4_al_40, AL_ALLOY_4, 40.0; co4_al_50, AL_ALLOY_4, 50.0; co4_al_60, AL_ALLOY_4, 60.0;
    co4_al_70, AL_ALLOY_4, 70.0; co4_al_80, AL_ALLOY_4, 80.0;
}

/// 1,000 elastic frictionless spheres (Hooke contacts, e = 1) bouncing in a closed
/// 50 mm box under gravity for 10⁵ steps at 5 % of the critical step (quick: 125
/// spheres, 2,000 steps): the largest deviation of the total energy (kinetic, elastic
/// and gravitational, measured above the all-at-rest-on-the-floor level) stays within
/// 10⁻³ of the initial energy.
fn energy_box(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let (n_side, steps) = if ctx.full() {
        (10, 100_000)
    } else {
        (5, 2_000)
    };
    let mat = Material::new(1.0e7, 0.3, 2500.0).map_err(err("material"))?;
    let mut world = World::new(MaterialTable::new(vec![mat]).map_err(err("table"))?);
    let side = n_side as f64 * 0.005;
    let planes = [
        (Point3::new(0.0, 0.0, 0.0), Vector3::z()),
        (Point3::new(0.0, 0.0, side), -Vector3::z()),
        (Point3::new(0.0, 0.0, 0.0), Vector3::x()),
        (Point3::new(side, 0.0, 0.0), -Vector3::x()),
        (Point3::new(0.0, 0.0, 0.0), Vector3::y()),
        (Point3::new(0.0, side, 0.0), -Vector3::y()),
    ];
    for (p, n) in planes {
        world
            .add_wall(WallKind::Plane(
                PlaneWall::new(p, n, 0).map_err(err("plane"))?,
            ))
            .map_err(err("wall"))?;
    }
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
                // Deterministic scrambled velocities in [-0.5, 0.5) m/s.
                let h = |s: u64| ((k * 2_654_435_761 + s * 40_503) % 1000) as f64 / 1000.0 - 0.5;
                world
                    .add_body(
                        BodyBuilder::sphere(0.0018)
                            .position(c)
                            .velocity(Vector3::new(h(1), h(2), h(3))),
                    )
                    .map_err(err("sphere"))?;
            }
        }
    }
    let model =
        ContactModel::Linear(dem_core::LinearSpringDashpot::hooke(1.0).map_err(err("law"))?);
    let probe = Params::new(1.0, model).map_err(err("params"))?;
    let dt = 0.05 * world.estimate_critical_timestep(&probe);
    let params = Params::new(dt, model)
        .and_then(|p| p.with_gravity(Vector3::new(0.0, 0.0, -9.81)))
        .and_then(|p| p.with_skin(0.0003))
        .map_err(err("params"))?;
    let floor: f64 = (0..world.bodies().len())
        .map(|i| world.bodies().mass(i) * 9.81 * 0.0018)
        .sum();
    let e0 = world.energy(&params).total() - floor;
    let mut worst = 0.0f64;
    let mut collisions = 0usize;
    for _ in 0..steps {
        step(&params, &mut world).map_err(err("step"))?;
        worst = worst.max((world.energy(&params).total() - floor - e0).abs());
        collisions = collisions.max(world.contacts().touching());
    }
    Ok(vec![
        Row::range("energy_drift", worst / e0, None, Some(1e-3), "1"),
        // The test means something only if spheres actually collide.
        Row::range(
            "max_touching_pairs",
            collisions as f64,
            Some(1.0),
            None,
            "1",
        ),
    ])
}

/// A column of three spheres resting on a floor under gravity, started at the exact
/// static overlaps of the linear law (`δ_k = W_k/k_n`), with e = 0.5 and μ = 0.5, for
/// 10⁶ steps (quick: 2·10⁴): no drift (vertical positions within 10⁻¹² m of
/// equilibrium) and no creep (lateral positions exactly zero).
fn resting_column(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let steps = if ctx.full() { 1_000_000 } else { 20_000 };
    let k_n = 1.0e5;
    let mat = Material::new(1.0e9, 0.3, 2500.0)
        .and_then(|m| m.with_restitution(0.5))
        .and_then(|m| m.with_friction(0.5))
        .map_err(err("material"))?;
    let mut world = World::new(MaterialTable::new(vec![mat]).map_err(err("table"))?);
    world
        .add_wall(WallKind::Plane(
            PlaneWall::new(Point3::origin(), Vector3::z(), 0).map_err(err("plane"))?,
        ))
        .map_err(err("wall"))?;
    let r = 0.005;
    let g = 9.81;
    let m = 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    let mut z = r - 3.0 * m * g / k_n;
    let mut zs = vec![z];
    for k in 1..3 {
        z += 2.0 * r - (3 - k) as f64 * m * g / k_n;
        zs.push(z);
    }
    for &z in &zs {
        world
            .add_body(BodyBuilder::sphere(r).position(Point3::new(0.0, 0.0, z)))
            .map_err(err("sphere"))?;
    }
    let law = dem_core::LinearSpringDashpot::fixed(k_n, k_n).map_err(err("law"))?;
    let params = Params::new(1e-5, ContactModel::Linear(law))
        .and_then(|p| p.with_gravity(Vector3::new(0.0, 0.0, -g)))
        .and_then(|p| p.with_skin(0.0005))
        .map_err(err("params"))?;
    for _ in 0..steps {
        step(&params, &mut world).map_err(err("step"))?;
    }
    let b = world.bodies();
    let vertical = (0..3)
        .map(|i| (b.position(i).z - zs[i]).abs())
        .fold(0.0, f64::max);
    let lateral = (0..3)
        .map(|i| b.position(i).x.abs().max(b.position(i).y.abs()))
        .fold(0.0, f64::max);
    Ok(vec![
        Row::range("vertical_drift", vertical, None, Some(1e-12), "m"),
        Row::absolute("lateral_creep", lateral, 0.0, 0.0, "m"),
    ])
}

fn verify(name: &'static str, summary: &'static str, run: crate::case::CaseFn) -> Case {
    Case::verify("dem-core", name, summary, run)
}

/// The cases of `dem-core`.
pub fn cases() -> Vec<Case> {
    const S1: &str = "Chung & Ooi test 1: two identical spheres, R = 10 mm, ±10 m/s, Hertz; overlap, force, time against Hertz, e = 1.";
    const S2: &str = "Chung & Ooi test 2: sphere R = 0.1 m at 0.2 m/s on a plane 1000x stiffer; Hertz closed forms, e = 1.";
    const S3: &str = "Chung & Ooi test 3: sphere R = 2.5 mm at 3.9 m/s on a stiff plane with set restitution; e out = e in (Hertz closed forms when e = 1).";
    const S4: &str = "Chung & Ooi test 4: oblique impact at 3.9 m/s, mu = 0.092, e = 0.98, gross sliding; rigid-body tangential restitution and spin.";
    vec![
        verify("chung-ooi-1-glass", S1, co1_glass),
        verify("chung-ooi-1-limestone", S1, co1_limestone),
        verify("chung-ooi-2-al", S2, co2_al),
        verify("chung-ooi-2-mg", S2, co2_mg),
        verify("chung-ooi-3-alumina-e0.2", S3, co3_alumina_02),
        verify("chung-ooi-3-alumina-e0.4", S3, co3_alumina_04),
        verify("chung-ooi-3-alumina-e0.6", S3, co3_alumina_06),
        verify("chung-ooi-3-alumina-e0.8", S3, co3_alumina_08),
        verify("chung-ooi-3-alumina-e1.0", S3, co3_alumina_10),
        verify("chung-ooi-3-cast-iron-e0.2", S3, co3_iron_02),
        verify("chung-ooi-3-cast-iron-e0.4", S3, co3_iron_04),
        verify("chung-ooi-3-cast-iron-e0.6", S3, co3_iron_06),
        verify("chung-ooi-3-cast-iron-e0.8", S3, co3_iron_08),
        verify("chung-ooi-3-cast-iron-e1.0", S3, co3_iron_10),
        verify("chung-ooi-4-alumina-40deg", S4, co4_alumina_40),
        verify("chung-ooi-4-alumina-50deg", S4, co4_alumina_50),
        verify("chung-ooi-4-alumina-60deg", S4, co4_alumina_60),
        verify("chung-ooi-4-alumina-70deg", S4, co4_alumina_70),
        verify("chung-ooi-4-alumina-80deg", S4, co4_alumina_80),
        verify("chung-ooi-4-al-alloy-40deg", S4, co4_al_40),
        verify("chung-ooi-4-al-alloy-50deg", S4, co4_al_50),
        verify("chung-ooi-4-al-alloy-60deg", S4, co4_al_60),
        verify("chung-ooi-4-al-alloy-70deg", S4, co4_al_70),
        verify("chung-ooi-4-al-alloy-80deg", S4, co4_al_80),
        verify(
            "dem-energy-elastic-box",
            "1,000 elastic spheres in a closed box, 1e5 steps: total energy within 1e-3.",
            energy_box,
        ),
        verify(
            "dem-resting-column",
            "Three spheres at rest in contact on a floor for 1e6 steps: no drift, no creep.",
            resting_column,
        ),
        Case {
            name: "settle-30k",
            krate: "dem-core",
            kind: Kind::Bench,
            summary: "29,952 spheres (d = 2 mm) settle into a dense bed (Hooke, LIGGGHTS mapping), 20,000 steps, then 10,000 timed steps; LIGGGHTS side by side.",
            run: bench::settle_30k,
        },
        Case {
            name: "settle-pa016-spheres",
            krate: "dem-core",
            kind: Kind::Bench,
            summary: "About 20,000 spheres of the PA 0/16 gradation (2-22.4 mm, size ratio 11) settle in a 0.25 m box; timed steps on the bed.",
            run: bench::settle_pa016,
        },
        Case {
            name: "checkpoint-size-time",
            krate: "dem-core",
            kind: Kind::Bench,
            summary: "Binary and JSON checkpoints of the settle-30k bed and of 62,500 bonded four-pebble clumps (250,000 pebbles): file size, durable write and read time, in-memory encode and decode time (medians of 3), both restoring the state bitwise.",
            run: bench::checkpoint_size_time,
        },
        Case {
            name: "dem-speed-accuracy",
            krate: "dem-core",
            kind: Kind::Bench,
            summary: "Time step, mass scaling, linear vs Hertz-Mindlin, Verlet skin: error of coordination, bed height (settle scene) and restitution (Chung & Ooi impact) against the most accurate setting, beside the time.",
            run: accuracy::speed_accuracy,
        },
    ]
}
