//! `dem-speed-accuracy`: what each knob of the engine costs and what it changes.
//!
//! Knobs: the time step, mass scaling (with the step raised by `√s`), the contact law
//! (linear vs Hertz–Mindlin) and the Verlet skin. Each setting runs the settle scene of
//! `settle-30k` (full: its 24 × 24 × 52 lattice, 29,952 spheres, for 0.3 s of settling;
//! quick: 6 × 6 × 8) and the Chung & Ooi test-3 impact (alumina on a plane, e = 0.5);
//! rows give the error of the final mean coordination and bed height against the most
//! accurate setting (the smallest step), the restitution error against the input, and
//! the wall-clock time.

use super::bench::{bed_height, settle_scene};
use crate::case::{CaseError, Context, err};
use crate::record::Row;
use dem_core::na::{Point3, Vector3};
use dem_core::{
    BodyBuilder, ContactModel, HertzMindlin, LinearSpringDashpot, Material, MaterialTable, Params,
    PlaneWall, WallKind, World, step,
};
use std::time::Instant;

struct Setting {
    label: String,
    dt: f64,
    mass_scale: f64,
    hertz: bool,
    skin: f64,
}

struct Settled {
    warned: bool,
    coordination: f64,
    height: f64,
    seconds: f64,
}

fn settle(ctx: &Context, s: &Setting) -> Result<Settled, CaseError> {
    let (nx, nz) = if ctx.full() { (24, 52) } else { (6, 8) };
    let physical = if ctx.full() { 0.3 } else { 0.03 };
    let mut world = settle_scene(nx, nz, 15_485_863)?;
    world
        .set_mass_scale(s.mass_scale)
        .map_err(err("mass scale"))?;
    let model = if s.hertz {
        ContactModel::HertzMindlin(HertzMindlin::new())
    } else {
        ContactModel::Linear(LinearSpringDashpot::hooke(1.0).map_err(err("law"))?)
    };
    // Warn rather than refuse: the largest steps probe the price of running near the
    // (conservative) per-body bound, and the rows report whether it was exceeded.
    let params = Params::new(s.dt, model)
        .and_then(|p| p.with_gravity(Vector3::new(0.0, 0.0, -9.81)))
        .and_then(|p| p.with_skin(s.skin))
        .map_err(err("params"))?
        .with_policy(dem_core::TimeStepPolicy::Warn);
    // Mass scaling slows the motion by √s: run the same number of steps, i.e. the same
    // physical process, at the raised step.
    let steps = (physical * s.mass_scale.sqrt() / s.dt).round() as u64;
    let start = Instant::now();
    for _ in 0..steps {
        step(&params, &mut world).map_err(err("settling"))?;
    }
    Ok(Settled {
        warned: !world.warnings().is_empty(),
        coordination: world.mean_coordination(),
        height: bed_height(&world),
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// Restitution out of the Chung & Ooi test-3 impact (alumina, R = 2.5 mm, 3.9 m/s,
/// e = 0.5) with `per_contact` steps per Hertz contact time.
fn impact(per_contact: f64, hertz: bool) -> Result<(f64, f64), CaseError> {
    let (e, nu, rho, r, v, e_in) = (380.0e9, 0.23, 4000.0, 0.0025, 3.9, 0.5);
    let mat = Material::new(e, nu, rho)
        .and_then(|m| m.with_restitution(e_in))
        .map_err(err("material"))?;
    let wall = Material::new(1000.0 * e, nu, rho)
        .and_then(|m| m.with_restitution(e_in))
        .map_err(err("wall"))?;
    let mut w = World::new(MaterialTable::new(vec![mat, wall]).map_err(err("table"))?);
    w.add_wall(WallKind::Plane(
        PlaneWall::new(Point3::origin(), Vector3::z(), 1).map_err(err("plane"))?,
    ))
    .map_err(err("wall"))?;
    w.add_body(
        BodyBuilder::sphere(r)
            .position(Point3::new(0.0, 0.0, r))
            .velocity(Vector3::new(0.0, 0.0, -v)),
    )
    .map_err(err("sphere"))?;
    let m = rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let e_star = 1.0 / ((1.0 - nu * nu) / e * (1.0 + 1e-3));
    let d_max = (15.0 * m * v * v / (16.0 * e_star * r.sqrt())).powf(0.4);
    let t_c = 2.943_275 * d_max / v;
    let model = if hertz {
        ContactModel::HertzMindlin(HertzMindlin::new())
    } else {
        // The linear law with the Hooke stiffness at the impact speed.
        ContactModel::Linear(LinearSpringDashpot::hooke(v).map_err(err("law"))?)
    };
    let params = Params::new(t_c / per_contact, model).map_err(err("params"))?;
    let start = Instant::now();
    let mut touched = false;
    for _ in 0..(50.0 * per_contact) as u64 {
        step(&params, &mut w).map_err(err("impact"))?;
        let t = w.wall_contacts().touching() > 0;
        if touched && !t {
            break;
        }
        touched |= t;
    }
    let out = w.bodies().velocity(0).z / v;
    Ok(((out - e_in).abs() / e_in, start.elapsed().as_secs_f64()))
}

/// The rows of `dem-speed-accuracy`.
pub fn speed_accuracy(ctx: &Context) -> Result<Vec<Row>, CaseError> {
    let base = 1.0e-5;
    let mut settings = Vec::new();
    for dt in [2.5e-6, 5.0e-6, 1.0e-5, 2.0e-5, 4.0e-5] {
        settings.push(Setting {
            label: format!("dt={dt:.1e}s"),
            dt,
            mass_scale: 1.0,
            hertz: false,
            skin: 0.0004,
        });
    }
    for s in [10.0f64, 100.0] {
        settings.push(Setting {
            label: format!("mass_scale={s}"),
            dt: base * s.sqrt(),
            mass_scale: s,
            hertz: false,
            skin: 0.0004,
        });
    }
    settings.push(Setting {
        label: "hertz_mindlin".into(),
        dt: base,
        mass_scale: 1.0,
        hertz: true,
        skin: 0.0004,
    });
    for skin in [0.0001, 0.001] {
        settings.push(Setting {
            label: format!("skin={skin}m"),
            dt: base,
            mass_scale: 1.0,
            hertz: false,
            skin,
        });
    }
    let mut rows = Vec::new();
    let mut reference: Option<Settled> = None;
    for s in &settings {
        let r = settle(ctx, s)?;
        let (rc, rh) = reference
            .as_ref()
            .map(|x| (x.coordination, x.height))
            .unwrap_or((r.coordination, r.height));
        rows.push(Row::measured(
            &format!("{}: coordination_rel_err", s.label),
            (r.coordination - rc).abs() / rc,
            "1",
        ));
        rows.push(Row::measured(
            &format!("{}: bed_height_rel_err", s.label),
            (r.height - rh).abs() / rh,
            "1",
        ));
        rows.push(Row::measured(
            &format!("{}: settle_time", s.label),
            r.seconds,
            "s",
        ));
        rows.push(Row::measured(
            &format!("{}: above_critical_bound", s.label),
            if r.warned { 1.0 } else { 0.0 },
            "1",
        ));
        if reference.is_none() {
            rows.push(Row::measured(
                "reference: coordination",
                r.coordination,
                "1",
            ));
            rows.push(Row::measured("reference: bed_height", r.height, "m"));
            reference = Some(r);
        }
    }
    for hertz in [true, false] {
        for per in [20.0, 50.0, 200.0, 1000.0] {
            let (e, t) = impact(per, hertz)?;
            let law = if hertz { "hertz" } else { "linear" };
            rows.push(Row::measured(
                &format!("impact {law} {per} steps/contact: restitution_rel_err"),
                e,
                "1",
            ));
            rows.push(Row::measured(
                &format!("impact {law} {per} steps/contact: time"),
                t,
                "s",
            ));
        }
    }
    Ok(rows)
}
